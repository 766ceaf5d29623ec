# Skeletonising a point cloud held in memory, as robotics perception code has it: a
# pcl::PointCloud<pcl::PointXYZ> (no normals) in map coordinates, no files.
cmake_minimum_required(VERSION 3.16)
project(medskel_embed_cloud LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(medskel REQUIRED)
add_executable(embed_cloud main.cpp)
target_link_libraries(embed_cloud PRIVATE medskel::pipeline)
