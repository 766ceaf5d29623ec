#pragma once
#include <pcl/PolygonMesh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** Vertices and normals of `mesh` as a PCL cloud (the input the PCL-style stages take). */
pcl::PointCloud<pcl::PointNormal>::Ptr toPointNormalCloud(const TriangleMesh& mesh);

/** The faces of `mesh` as PCL polygons (no vertex data is converted). */
std::vector<pcl::Vertices> toPclPolygons(const TriangleMesh& mesh);

/** `mesh` as a pcl::PolygonMesh with x y z (and normal_x.. when normals are present). */
pcl::PolygonMesh toPolygonMesh(const TriangleMesh& mesh);

/** Back from a pcl::PolygonMesh (x y z fields required, polygons must be triangles) and an
 *  optional cloud of normals; throws medskel::Error naming `what` otherwise. */
TriangleMesh fromPolygonMesh(const pcl::PolygonMesh& mesh, const std::string& what = "mesh");

}  // namespace medskel
