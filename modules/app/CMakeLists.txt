# The application the tools wrap: one run into a folder with report.json, and batches.
medskel_add_module(app
  SOURCES src/run.cpp src/report.cpp src/progress.cpp
  DEPENDS medskel::config medskel::render medskel::io medskel::pipeline)
find_package(yaml-cpp REQUIRED)
target_link_libraries(medskel_module_app PRIVATE yaml-cpp)
