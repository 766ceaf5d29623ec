add_library(medskel_tool_support STATIC tool_support.cpp)
target_link_libraries(medskel_tool_support PUBLIC medskel::common)
target_include_directories(medskel_tool_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(medskel_tool_support PRIVATE MEDSKEL_TOOLS_VERSION="${PROJECT_VERSION}")
target_compile_options(medskel_tool_support PRIVATE -Wall -Wextra)

function(medskel_add_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE medskel_tool_support ${ARGN})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# The options of the computing tools, from the configuration schema.
add_library(medskel_tool_config STATIC tool_config.cpp)
target_link_libraries(medskel_tool_config PUBLIC medskel_tool_support medskel::config)
target_compile_definitions(medskel_tool_config PRIVATE MEDSKEL_TOOLS_VERSION="${PROJECT_VERSION}")
target_compile_options(medskel_tool_config PRIVATE -Wall -Wextra)

medskel_add_tool(medskel_make_shape make_shape.cpp medskel::io)
medskel_add_tool(medskel_medial_axis medial_axis.cpp medskel_tool_config medskel::app)
medskel_add_tool(medskel_curve_skeleton curve_skeleton.cpp medskel_tool_config medskel::app)
medskel_add_tool(medskel_surface_skeleton curve_skeleton.cpp medskel_tool_config medskel::app)
target_compile_definitions(medskel_surface_skeleton PRIVATE MEDSKEL_TOOL_NAME="medskel_surface_skeleton"
                           MEDSKEL_LAST_STAGE=PipelineStage::SurfaceSkeleton)
medskel_add_tool(medskel_pipeline pipeline.cpp medskel_tool_config medskel::app)
medskel_add_tool(medskel_render render.cpp medskel::render medskel::io)
medskel_add_tool(medskel_convert convert.cpp medskel::io)
