medskel_add_module(common
  SOURCES src/triangle_mesh.cpp src/geometry.cpp src/shapes.cpp src/pcl_conversions.cpp
          src/point_types.cpp src/kd_tree.cpp src/file_input.cpp src/curve_skeleton.cpp src/sha256.cpp src/surface.cpp
          src/stdout_capture.cpp
  DEPENDS Eigen3::Eigen pcl_common pcl_kdtree ${MEDSKEL_LZ4_LIBRARY})
