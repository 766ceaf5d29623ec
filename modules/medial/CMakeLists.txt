medskel_add_module(medial
  SOURCES src/shrinking_ball.cpp src/shrinking_ball_medial_axis.cpp
  DEPENDS medskel::common pcl_common pcl_kdtree pcl_search OpenMP::OpenMP_CXX)
