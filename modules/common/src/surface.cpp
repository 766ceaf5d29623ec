#include "medskel/common/surface.h"

#include "medskel/common/error.h"
#include "medskel/common/pcl_conversions.h"

namespace medskel {

Surface::ConstPtr Surface::create(TriangleMesh mesh) {
  return std::make_shared<const Surface>(Token{}, std::move(mesh));
}

Surface::Surface(Token, TriangleMesh mesh) : mesh_(std::move(mesh)) {
  const long nv = static_cast<long>(mesh_.vertices.size());
  for (const Face& f : mesh_.faces)
    for (int v : f)
      if (v < 0 || v >= nv)
        throw Error("Surface: a face references vertex " + std::to_string(v) + " of " +
                    std::to_string(nv));
  if (mesh_.normals.size() != mesh_.vertices.size()) computeVertexNormals(mesh_);
  adjacency_ = buildAdjacency(mesh_);
  diagonal_ = boundingBoxDiagonal(mesh_.vertices);
  cloud_ = toPointNormalCloud(mesh_);
}

std::shared_ptr<const std::vector<pcl::Vertices>> Surface::polygons() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!polygons_)
    polygons_ = std::make_shared<const std::vector<pcl::Vertices>>(toPclPolygons(mesh_));
  return polygons_;
}

}  // namespace medskel
