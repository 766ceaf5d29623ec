medskel_add_module(geodesic
  SOURCES src/fast_marching.cpp src/geodesic_importance.cpp
  DEPENDS medskel::common pcl_common OpenMP::OpenMP_CXX)
