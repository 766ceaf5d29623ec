medskel_add_module(surface_skeleton
  SOURCES src/surface_skeleton_reconstruction.cpp
  DEPENDS medskel::common pcl_common)
