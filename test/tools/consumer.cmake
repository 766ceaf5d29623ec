# Installs medskel into a private prefix, then configures, builds and runs samples/consumer,
# samples/embed and samples/embed_cloud against it: find_package(medskel) works for another project.
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed")
endif()
# samples/consumer uses medskel::medial and medskel::common only: it must configure and build
# without yaml-cpp and VTK, the private dependencies of config, render and app.
set(hide_consumer -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON -DCMAKE_DISABLE_FIND_PACKAGE_VTK=ON)
set(hide_embed "")
set(hide_embed_cloud "")
foreach(sample consumer embed embed_cloud)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE}/samples/${sample} -B ${WORK}/${sample}
                  -DCMAKE_PREFIX_PATH=${WORK}/prefix -DCMAKE_BUILD_TYPE=Release ${hide_${sample}}
                  "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${sample}: configure failed: ${out} ${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/${sample} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${sample}: build failed: ${out} ${err}")
  endif()
  execute_process(COMMAND ${WORK}/${sample}/${sample} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${sample} failed: ${rc}")
  endif()
endforeach()
