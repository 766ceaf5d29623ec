medskel_add_module(io
  SOURCES src/mesh_io.cpp src/ply.cpp src/medial_io.cpp
  DEPENDS medskel::common)
