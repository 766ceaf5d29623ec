medskel_add_module(common
  SOURCES src/triangle_mesh.cpp src/geometry.cpp src/shapes.cpp src/pcl_conversions.cpp
          src/point_types.cpp
  DEPENDS Eigen3::Eigen pcl_common)
