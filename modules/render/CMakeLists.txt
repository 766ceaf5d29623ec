find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersGeneral
             FiltersSources IOImage RenderingAnnotation RenderingCore RenderingFreeType RenderingOpenGL2)
medskel_add_module(render
  SOURCES src/render.cpp src/x_display.cpp
  DEPENDS medskel::common)
target_link_libraries(medskel_module_render PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS medskel_module_render MODULES ${VTK_LIBRARIES})
