medskel_add_module(io
  SOURCES src/mesh_io.cpp src/ply.cpp src/medial_io.cpp src/skeleton_export.cpp src/skeleton_io.cpp
          src/cloud_io.cpp
  DEPENDS medskel::common)
# PCL's PCD reader (ascii, binary, binary_compressed).
target_link_libraries(medskel_module_io PRIVATE ${MEDSKEL_PCL_io})
