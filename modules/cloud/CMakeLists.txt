# Point clouds to closed surfaces: PCL's filters, normal estimation and Poisson reconstruction.
medskel_add_module(cloud
  SOURCES src/cloud_surface.cpp
  DEPENDS medskel::common medskel::io OpenMP::OpenMP_CXX)
target_link_libraries(medskel_module_cloud PRIVATE ${MEDSKEL_PCL_filters} ${MEDSKEL_PCL_features}
                      ${MEDSKEL_PCL_surface} pcl_search pcl_kdtree ${MEDSKEL_PCL_octree} ${MEDSKEL_PCL_sample_consensus})
