find_package(yaml-cpp REQUIRED)
# config/default.yaml is compiled in, so the tools run with no file at all. An edit of a preset
# re-runs CMake (file(READ) alone reads it once, and the compiled-in text went stale).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/config/default.yaml ${PROJECT_SOURCE_DIR}/config/fast.yaml
  ${PROJECT_SOURCE_DIR}/config/precise.yaml)
file(READ ${PROJECT_SOURCE_DIR}/config/default.yaml MEDSKEL_DEFAULT_YAML)
file(READ ${PROJECT_SOURCE_DIR}/config/fast.yaml MEDSKEL_FAST_YAML)
file(READ ${PROJECT_SOURCE_DIR}/config/precise.yaml MEDSKEL_PRECISE_YAML)
configure_file(src/default_yaml.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_yaml.cpp @ONLY)
medskel_add_module(config
  SOURCES src/config.cpp src/batch.cpp ${CMAKE_CURRENT_BINARY_DIR}/default_yaml.cpp
  DEPENDS medskel::pipeline)
target_link_libraries(medskel_module_config PRIVATE yaml-cpp)
# The presets are compiled in (--config fast) and installed for users to copy and edit.
install(FILES ${PROJECT_SOURCE_DIR}/config/default.yaml ${PROJECT_SOURCE_DIR}/config/fast.yaml
              ${PROJECT_SOURCE_DIR}/config/precise.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/medskel/config)
