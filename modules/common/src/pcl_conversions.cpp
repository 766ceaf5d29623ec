#include "medskel/common/pcl_conversions.h"

#include <pcl/conversions.h>

#include "medskel/common/error.h"
#include "medskel/common/surface_skeleton_mesh.h"

namespace medskel {

pcl::PolygonMesh SurfaceSkeletonMesh::toPolygonMesh() const { return medskel::toPolygonMesh(mesh); }

pcl::PointCloud<pcl::PointNormal>::Ptr toPointNormalCloud(const TriangleMesh& mesh) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  cloud->resize(mesh.vertices.size());
  const bool has_normals = mesh.normals.size() == mesh.vertices.size();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    pcl::PointNormal& p = (*cloud)[i];
    p.getVector3fMap() = mesh.vertices[i].cast<float>();
    if (has_normals)
      p.getNormalVector3fMap() = mesh.normals[i].cast<float>();
    else
      p.normal_x = p.normal_y = p.normal_z = 0.f;
    p.curvature = 0.f;
  }
  return cloud;
}

std::vector<pcl::Vertices> toPclPolygons(const TriangleMesh& mesh) {
  std::vector<pcl::Vertices> polygons(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    polygons[f].vertices.assign(mesh.faces[f].begin(), mesh.faces[f].end());
  return polygons;
}

pcl::PolygonMesh toPolygonMesh(const TriangleMesh& mesh) {
  pcl::PolygonMesh out;
  if (mesh.normals.size() == mesh.vertices.size()) {
    pcl::toPCLPointCloud2(*toPointNormalCloud(mesh), out.cloud);
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    cloud.resize(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      cloud[i].getVector3fMap() = mesh.vertices[i].cast<float>();
    pcl::toPCLPointCloud2(cloud, out.cloud);
  }
  out.polygons = toPclPolygons(mesh);
  return out;
}

TriangleMesh fromPolygonMesh(const pcl::PolygonMesh& in, const std::string& what) {
  TriangleMesh mesh;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(in.cloud, cloud);
  mesh.vertices.reserve(cloud.size());
  for (const auto& p : cloud) mesh.vertices.emplace_back(p.x, p.y, p.z);
  bool has_normals = false;
  for (const auto& field : in.cloud.fields) has_normals |= field.name == "normal_x";
  if (has_normals) {
    pcl::PointCloud<pcl::Normal> normals;
    pcl::fromPCLPointCloud2(in.cloud, normals);
    for (const auto& n : normals) mesh.normals.emplace_back(n.normal_x, n.normal_y, n.normal_z);
  }
  mesh.faces.reserve(in.polygons.size());
  for (std::size_t f = 0; f < in.polygons.size(); ++f) {
    const auto& v = in.polygons[f].vertices;
    if (v.size() != 3)
      throw Error(what + ": polygon " + std::to_string(f) + " has " + std::to_string(v.size()) +
                  " vertices; only triangles are supported");
    for (auto idx : v)
      if (idx < 0 || static_cast<std::size_t>(idx) >= mesh.vertices.size())
        throw Error(what + ": polygon " + std::to_string(f) + " references vertex " +
                    std::to_string(idx) + " of " + std::to_string(mesh.vertices.size()));
    mesh.faces.push_back({static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2])});
  }
  return mesh;
}

}  // namespace medskel
