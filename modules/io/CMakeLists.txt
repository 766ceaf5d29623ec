medskel_add_module(io
  SOURCES src/mesh_io.cpp src/ply.cpp src/medial_io.cpp src/skeleton_export.cpp src/skeleton_io.cpp
  DEPENDS medskel::common)
