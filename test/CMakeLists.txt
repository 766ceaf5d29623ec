find_package(GTest REQUIRED)
include(GoogleTest)

set(MEDSKEL_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/data/meshes" CACHE PATH
    "Folder of the shared real test meshes")

add_library(medskel_test_main STATIC test_main.cpp)
target_link_libraries(medskel_test_main PUBLIC GTest::gtest)
target_include_directories(medskel_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# medskel_add_test(<name> <source> <libraries...>): one gtest binary, each case a ctest test.
function(medskel_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE medskel_test_main ${ARGN})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  gtest_discover_tests(${name} EXTRA_ARGS --mesh-dir=${MEDSKEL_MESH_DIR}
                       DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900)
endfunction()

medskel_add_test(test_common common/test_common.cpp medskel::common)
medskel_add_test(test_io io/test_io.cpp medskel::io)
target_compile_definitions(test_io PRIVATE MEDSKEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
medskel_add_test(test_medial medial/test_shrinking_ball.cpp medskel::medial medskel::io)


add_test(NAME consumer_sample COMMAND ${CMAKE_COMMAND}
         -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer "-DFLAGS=${MEDSKEL_SANITIZE_FLAGS}"
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/consumer.cmake)
set_tests_properties(consumer_sample PROPERTIES TIMEOUT 600)
medskel_add_test(test_geodesic geodesic/test_geodesic.cpp medskel::geodesic medskel::medial)
medskel_add_test(test_curve_skeleton curve_skeleton/test_curve_skeleton.cpp medskel::pipeline)
medskel_add_test(test_hard_shapes curve_skeleton/test_hard_shapes.cpp medskel::pipeline medskel::io)
medskel_add_test(test_surface_skeleton surface_skeleton/test_surface_skeleton.cpp medskel::pipeline)
medskel_add_test(test_config config/test_config.cpp medskel::config)
medskel_add_test(test_app app/test_report.cpp medskel::app)
target_compile_definitions(test_config PRIVATE MEDSKEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(VTK REQUIRED COMPONENTS IOImage IOXML CommonDataModel)
medskel_add_test(test_export io/test_export.cpp medskel::io ${VTK_LIBRARIES})
add_executable(test_render render/test_render.cpp)
target_link_libraries(test_render PRIVATE medskel_test_main medskel::render medskel::pipeline ${VTK_LIBRARIES})
# No xvfb-run: without DISPLAY the renderer starts a private Xvfb itself (ensureXDisplay), and
# the tests run that way.
set(render_test_properties TIMEOUT 300 ENVIRONMENT_MODIFICATION "DISPLAY=unset:")
if(MEDSKEL_SANITIZE)
  # Mesa's software GL driver, which VTK's context loads and unloads, keeps two 56-byte blocks
  # to the end; after the unload LeakSanitizer can neither name nor suppress them. ASan and
  # UBSan stay on for these tests; only the leak check at exit is off.
  list(APPEND render_test_properties ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
gtest_discover_tests(test_render DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES ${render_test_properties})

# The command-line tools end to end (a build with MEDSKEL_BUILD_TOOLS=OFF has none).
if(MEDSKEL_BUILD_TOOLS)
  add_test(NAME tools_bad_input COMMAND ${CMAKE_COMMAND}
           -DMAKE_SHAPE=$<TARGET_FILE:medskel_make_shape>
           -DMEDIAL_AXIS=$<TARGET_FILE:medskel_medial_axis>
           -DCURVE_SKELETON=$<TARGET_FILE:medskel_curve_skeleton>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/tools_bad_input
           -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/bad_input.cmake)
  add_test(NAME tools_pipeline COMMAND ${CMAKE_COMMAND}
           -DMAKE_SHAPE=$<TARGET_FILE:medskel_make_shape> -DPIPELINE=$<TARGET_FILE:medskel_pipeline>
           -DCONVERT=$<TARGET_FILE:medskel_convert>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/tools_pipeline -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/pipeline.cmake)
  set_tests_properties(tools_pipeline PROPERTIES TIMEOUT 600)
  add_test(NAME tools_stage_options COMMAND ${CMAKE_COMMAND}
           -DMAKE_SHAPE=$<TARGET_FILE:medskel_make_shape> -DPIPELINE=$<TARGET_FILE:medskel_pipeline>
           -DMEDIAL_AXIS=$<TARGET_FILE:medskel_medial_axis> -DSURFACE_SKELETON=$<TARGET_FILE:medskel_surface_skeleton>
           -DCURVE_SKELETON=$<TARGET_FILE:medskel_curve_skeleton>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/tools_stage_options -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/stage_tools.cmake)
  set_tests_properties(tools_stage_options PROPERTIES TIMEOUT 600)
endif()

# The library alone configures: no tools (their tests are left out).
add_test(NAME configure_without_tools COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}
         -B ${CMAKE_CURRENT_BINARY_DIR}/configure_without_tools -DMEDSKEL_BUILD_TOOLS=OFF -DMEDSKEL_BUILD_TESTS=ON)
set_tests_properties(configure_without_tools PROPERTIES TIMEOUT 300)
medskel_add_test(test_cloud cloud/test_cloud.cpp medskel::pipeline)
