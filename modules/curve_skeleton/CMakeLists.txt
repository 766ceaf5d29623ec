medskel_add_module(curve_skeleton
  SOURCES src/curve_skeleton_advection.cpp src/curve_skeleton_graph.cpp
  DEPENDS medskel::surface_skeleton medskel::geodesic medskel::common pcl_common pcl_kdtree pcl_search
          OpenMP::OpenMP_CXX)
