# libFuzzer harnesses for every reader and the YAML configuration: a project of its own, built
# with clang (scripts/fuzz.sh), compiling only the sources the readers need.
cmake_minimum_required(VERSION 3.16)
project(medskel_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzzers need clang (libFuzzer): configure with CXX=clang++-14")
endif()
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search)  # headers only, for config.h
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined,float-cast-overflow -fno-sanitize-recover=all -g -O1)

add_library(fuzz_readers STATIC
  ${ROOT}/modules/common/src/triangle_mesh.cpp ${ROOT}/modules/common/src/geometry.cpp
  ${ROOT}/modules/common/src/file_input.cpp ${ROOT}/modules/common/src/curve_skeleton.cpp
  ${ROOT}/modules/io/src/mesh_io.cpp ${ROOT}/modules/io/src/ply.cpp ${ROOT}/modules/io/src/skeleton_export.cpp
  ${ROOT}/modules/io/src/skeleton_io.cpp ${ROOT}/modules/io/src/cloud_io.cpp)
target_include_directories(fuzz_readers PUBLIC ${ROOT}/modules/common/include ${ROOT}/modules/io/include)
target_include_directories(fuzz_readers PUBLIC ${PCL_INCLUDE_DIRS})  # cloud_io.cpp: PCD reader
target_link_libraries(fuzz_readers PUBLIC Eigen3::Eigen pcl_io pcl_common)
target_compile_options(fuzz_readers PUBLIC -fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
                       -fno-sanitize-recover=all -g -O1)

# One libFuzzer binary per format: `source` is the harness, MEDSKEL_FUZZ_FORMAT the format.
function(add_reader_fuzzer format source)
  add_executable(fuzz_${format} ${source})
  target_compile_definitions(fuzz_${format} PRIVATE MEDSKEL_FUZZ_FORMAT="${format}")
  target_compile_options(fuzz_${format} PRIVATE ${FUZZ_FLAGS})
  target_link_options(fuzz_${format} PRIVATE ${FUZZ_FLAGS})
  target_link_libraries(fuzz_${format} PRIVATE fuzz_readers)
endfunction()
foreach(format ply obj off stl)
  add_reader_fuzzer(${format} fuzz_mesh.cpp)
endforeach()
# The cloud formats (PCD: medskel's header check, then PCL's decoder of the body).
foreach(format xyz plycloud pcd)
  add_reader_fuzzer(${format} fuzz_cloud.cpp)
endforeach()

file(READ ${ROOT}/config/default.yaml MEDSKEL_DEFAULT_YAML)
file(READ ${ROOT}/config/fast.yaml MEDSKEL_FAST_YAML)
file(READ ${ROOT}/config/precise.yaml MEDSKEL_PRECISE_YAML)
configure_file(${ROOT}/modules/config/src/default_yaml.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_yaml.cpp @ONLY)
add_executable(fuzz_config fuzz_config.cpp ${ROOT}/modules/config/src/config.cpp
               ${CMAKE_CURRENT_BINARY_DIR}/default_yaml.cpp)
target_include_directories(fuzz_config PRIVATE ${ROOT}/modules/config/include ${ROOT}/modules/pipeline/include
  ${ROOT}/modules/medial/include ${ROOT}/modules/geodesic/include ${ROOT}/modules/surface_skeleton/include
  ${ROOT}/modules/curve_skeleton/include ${ROOT}/modules/cloud/include ${PCL_INCLUDE_DIRS})
target_compile_options(fuzz_config PRIVATE ${FUZZ_FLAGS})
target_link_options(fuzz_config PRIVATE ${FUZZ_FLAGS})
target_link_libraries(fuzz_config PRIVATE fuzz_readers yaml-cpp)
