#pragma once
#include <pcl/Vertices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <memory>
#include <mutex>
#include <typeindex>
#include <unordered_map>
#include <vector>

#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** The input surface as every stage sees it: one closed triangle mesh with outward unit vertex
 *  normals, its vertex adjacency and vertex-face incidence (built once, here), and the views the
 *  PCL-style stages take (a PointNormal cloud, built here; the triangles as pcl::Vertices, built
 *  on the first call of polygons(): about 56 bytes per face that no stage of the pipeline needs).
 *  Stages take a Surface::ConstPtr; nothing they need is indexed twice.
 *
 *  Structures a stage derives from the surface (the fast-marching corner tables) are built on
 *  first use by derived<T>() and shared by every later caller. A Surface is immutable after
 *  create() and safe to share between threads. */
class Surface : public std::enable_shared_from_this<Surface> {
  struct Token {};

 public:
  using Ptr = std::shared_ptr<Surface>;
  using ConstPtr = std::shared_ptr<const Surface>;

  /** Takes the mesh; computes angle-weighted outward normals when it has none (or too few).
   *  Throws medskel::Error when a face references a vertex that does not exist. */
  static ConstPtr create(TriangleMesh mesh);

  Surface(Token, TriangleMesh mesh);
  Surface(const Surface&) = delete;
  Surface& operator=(const Surface&) = delete;

  const TriangleMesh& mesh() const { return mesh_; }
  const std::vector<Eigen::Vector3d>& vertices() const { return mesh_.vertices; }
  const std::vector<Face>& faces() const { return mesh_.faces; }
  const std::vector<Eigen::Vector3d>& normals() const { return mesh_.normals; }
  std::size_t numVertices() const { return mesh_.vertices.size(); }
  std::size_t numFaces() const { return mesh_.faces.size(); }
  const MeshAdjacency& adjacency() const { return adjacency_; }
  /** Bounding-box diagonal, the scale every relative parameter refers to. */
  double diagonal() const { return diagonal_; }

  /** The vertices with their normals as a PCL cloud (single precision), for the PCL stages. */
  const pcl::PointCloud<pcl::PointNormal>::ConstPtr& cloud() const { return cloud_; }
  /** The faces as PCL polygons (indices into cloud()), built on the first call and kept. */
  std::shared_ptr<const std::vector<pcl::Vertices>> polygons() const;

  /** The structure T built from this surface (T(const Surface&)) on the first call and shared by
   *  all later ones. T may keep a reference to the surface: the returned pointer keeps the surface
   *  alive as long as it lives. */
  template <class T>
  std::shared_ptr<const T> derived() const {
    std::shared_ptr<const void> held;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& slot = derived_[std::type_index(typeid(T))];
      if (!slot) slot = std::make_shared<const T>(*this);
      held = slot;
    }
    // Aliasing: shares ownership of the surface (which owns the derived object), points at T.
    return std::shared_ptr<const T>(shared_from_this(), static_cast<const T*>(held.get()));
  }
  /** Drops the shared T (freed once no caller holds it; the next derived<T>() builds it anew):
   *  the pipeline frees the fast-marching tables after the importance stage this way. */
  template <class T>
  void release() const {
    std::lock_guard<std::mutex> lock(mutex_);
    derived_.erase(std::type_index(typeid(T)));
  }

 private:
  TriangleMesh mesh_;
  MeshAdjacency adjacency_;
  double diagonal_ = 0;
  pcl::PointCloud<pcl::PointNormal>::ConstPtr cloud_;
  mutable std::shared_ptr<const std::vector<pcl::Vertices>> polygons_;  // by polygons()
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::type_index, std::shared_ptr<const void>> derived_;
};

}  // namespace medskel
