#include "medskel/surface_skeleton/surface_skeleton_reconstruction.h"

#include <algorithm>
#include <deque>

#include "medskel/common/error.h"
#include "medskel/common/pcl_conversions.h"

namespace medskel {

std::size_t constrainedLaplacianSmoothing(SurfaceSkeletonMesh& ms, const MeshAdjacency& adj,
                                          double tau, int iterations) {
  auto& X = ms.mesh.vertices;
  std::vector<int> free_vertices;
  for (int v = 0; v < static_cast<int>(X.size()); ++v)
    if (ms.importance[v] < tau && adj.degree(v) > 0) free_vertices.push_back(v);
  std::vector<Eigen::Vector3d> next(free_vertices.size());
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t k = 0; k < free_vertices.size(); ++k) {
      const int v = free_vertices[k];
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j)
        mean += X[adj.neighbours[j]];
      next[k] = mean / adj.degree(v);
    }
    for (std::size_t k = 0; k < free_vertices.size(); ++k) X[free_vertices[k]] = next[k];
  }
  return free_vertices.size();
}

void SurfaceSkeletonReconstruction::reconstruct(SurfaceSkeletonMesh& out) {
  if (!input_) throw Error("SurfaceSkeletonReconstruction: no skeleton cloud");
  if (!surface_) throw Error("SurfaceSkeletonReconstruction: no surface mesh");
  if (params_.smoothing_iterations < 0)
    throw Error("SurfaceSkeletonReconstruction: smoothing iterations must be >= 0");
  if (!(params_.importance_threshold >= 0 && params_.importance_threshold <= 1))
    throw Error("SurfaceSkeletonReconstruction: importance threshold must be in [0, 1]");
  if (!initCompute()) throw Error("SurfaceSkeletonReconstruction: invalid input");
  const auto& cloud = *input_;
  const int nv = static_cast<int>(surface_->numVertices());
  // Eqn 4: per vertex, the feature-sharing skeleton point of largest importance.
  std::vector<int> best(nv, -1);
  auto consider = [&](int v, int point) {
    if (v < 0 || v >= nv) return;
    if (best[v] < 0 || cloud[point].importance > cloud[best[v]].importance) best[v] = point;
  };
  double max_rho = 0;
  for (int idx : *indices_) {
    const MedialPoint& p = cloud[idx];
    if (!p.isValid()) continue;
    consider(p.f1, idx);
    consider(p.f2, idx);
    max_rho = std::max(max_rho, double(p.importance));
  }
  const MeshAdjacency& adj = surface_->adjacency();
  out.mesh.faces = surface_->faces();
  out.mesh.vertices.assign(nv, Eigen::Vector3d::Zero());
  out.mesh.normals.clear();
  out.source_point = best;
  out.importance.assign(nv, 0.f);
  out.radius.assign(nv, 0.f);
  // Vertices no point references: breadth-first from assigned ones.
  std::deque<int> queue;
  std::vector<int> chosen = best;
  for (int v = 0; v < nv; ++v)
    if (chosen[v] >= 0) queue.push_back(v);
  filled_ = 0;
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j) {
      const int w = adj.neighbours[j];
      if (chosen[w] < 0) {
        chosen[w] = chosen[v];
        ++filled_;
        queue.push_back(w);
      }
    }
  }
  for (int v = 0; v < nv; ++v) {
    if (chosen[v] < 0)
      throw Error(
          "SurfaceSkeletonReconstruction: a component of the surface has no valid skeleton point");
    const MedialPoint& p = cloud[chosen[v]];
    out.mesh.vertices[v] = Eigen::Vector3d(p.x, p.y, p.z);
    out.radius[v] = p.radius;
    out.importance[v] = best[v] >= 0 ? p.importance : 0.f;
  }
  smoothed_ = params_.smoothing_iterations > 0
                  ? constrainedLaplacianSmoothing(out, adj, params_.importance_threshold * max_rho,
                                                  params_.smoothing_iterations)
                  : 0;
  deinitCompute();
}

void SurfaceSkeletonReconstruction::reconstruct(pcl::PolygonMesh& output) {
  SurfaceSkeletonMesh ms;
  reconstruct(ms);
  output = ms.toPolygonMesh();
}

}  // namespace medskel
