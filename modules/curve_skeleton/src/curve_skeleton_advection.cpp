#include "medskel/curve_skeleton/curve_skeleton_advection.h"

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"

#include "medskel/common/kd_tree.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>

namespace medskel {

Eigen::Vector3f advectionDirection(const Eigen::Vector3f& t1, const Eigen::Vector3f& t2) {
  const Eigen::Vector3f g = -(t1 + t2);
  const float len = g.norm();
  return len > 1e-3f ? Eigen::Vector3f(g / len) : Eigen::Vector3f::Zero();
}

Eigen::Vector3d projectOntoFan(const Eigen::Vector3d& p, const TriangleMesh& mesh, const int* begin,
                               const int* end) {
  Eigen::Vector3d best = p;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const int* f = begin; f != end; ++f) {
    const Face& F = mesh.faces[*f];
    const Eigen::Vector3d q = closestPointOnTriangle(p, mesh.vertices[F[0]], mesh.vertices[F[1]], mesh.vertices[F[2]]);
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

void CurveSkeletonAdvection::extract(SurfaceSkeletonMesh& ms) {
  if (!cloud_ || !tangents_) throw Error("CurveSkeletonAdvection: no skeleton cloud or tangents");
  if (tangents_->t1.size() != cloud_->size() || tangents_->t2.size() != cloud_->size())
    throw Error("CurveSkeletonAdvection: tangents do not match the skeleton cloud");
  if (params_.max_iterations < 0) throw Error("CurveSkeletonAdvection: max iterations must be >= 0");
  auto& X = ms.mesh.vertices;
  const int nv = static_cast<int>(X.size());
  const MeshAdjacency adj = buildAdjacency(ms.mesh);

  // Kd-tree over the original (valid) skeleton points, with their directions.
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> direction;
  for (std::size_t i = 0; i < cloud_->size(); ++i) {
    const MedialPoint& p = (*cloud_)[i];
    if (!p.isValid()) continue;
    points.emplace_back(p.x, p.y, p.z);
    Eigen::Vector3f g = advectionDirection(tangents_->t1[i], tangents_->t2[i]);
    if (g.squaredNorm() == 0 && surface_) {
      // A short, straight geodesic has t1 = -t2 (the skeleton's rim): there the spokes show
      // the way in, the skeleton point lies inwards of its feature points' midpoint.
      const Eigen::Vector3f mid = 0.5f * (surface_->vertices[p.f1] + surface_->vertices[p.f2]).cast<float>();
      const Eigen::Vector3f in = Eigen::Vector3f(p.x, p.y, p.z) - mid;
      if (in.norm() > 1e-6f * p.radius) g = in.normalized();
    }
    direction.push_back(g);
  }
  if (points.empty()) throw Error("CurveSkeletonAdvection: the skeleton cloud has no valid point");
  const KdTree3f tree(points[0].data(), points.size(), sizeof(Eigen::Vector3f) / sizeof(float));

  const double scale = scale_ > 0 ? scale_ : surface_ ? boundingBoxDiagonal(surface_->vertices) : boundingBoxDiagonal(X);
  const double tol = params_.tolerance * scale;
  std::vector<int> order(nv);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ms.importance[a] > ms.importance[b]; });
  std::vector<char> blocked(nv, 0);
  const int* fan = adj.vertex_faces.data();
  auto fanArea = [&](int v) {
    double area = 0;
    for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
      const Face& F = ms.mesh.faces[adj.vertex_faces[k]];
      area += triangleArea(X[F[0]], X[F[1]], X[F[2]]);
    }
    return area;
  };
  std::vector<double> min_area(nv);
  // A fan that starts below the threshold (M_S is folded and compressed along the skeleton's
  // rim) has not collapsed onto the curve skeleton: it must first halve its area.
  for (int v = 0; v < nv; ++v) {
    const double initial = fanArea(v);
    min_area[v] = std::min(params_.epsilon * scale * scale, 0.5 * initial);
  }
  // A fan also gets thin where M_S folds over at the surface skeleton's rim; the curve skeleton
  // is where the direction field breaks: some nearby original points point against others.
  std::vector<int> around(std::max(1, params_.singular_neighbours));
  std::vector<float> around_d2(around.size());
  auto fieldIsSingular = [&](const Eigen::Vector3d& x) {
    const float q[3] = {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())};
    const int found = tree.knn(q, params_.singular_neighbours, around.data(), around_d2.data());
    for (int a = 0; a < found; ++a)
      for (int b = a + 1; b < found; ++b)
        if (direction[around[a]].dot(direction[around[b]]) < params_.singular_cosine) return true;
    return false;
  };
  stats_ = AdvectionStats();
  std::vector<Eigen::Vector3d> next(nv);
  std::vector<int> nearest(nv, -1);
  for (int it = 0; it < params_.max_iterations; ++it) {
    double max_move = 0;
    // A vertex keeps its position until its own turn in the sweep, so the nearest original
    // point of every free vertex can be looked up up front, in parallel, with the same answer.
#pragma omp parallel for schedule(dynamic, 256)
    for (int v = 0; v < nv; ++v) {
      nearest[v] = -1;
      if (blocked[v] || adj.degree(v) == 0) continue;
      const float q[3] = {static_cast<float>(X[v].x()), static_cast<float>(X[v].y()), static_cast<float>(X[v].z())};
      nearest[v] = tree.nearest(q);
    }
    for (int v : order) {
      if (blocked[v] || adj.degree(v) == 0) continue;
      double mean_edge = 0;
      for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j)
        mean_edge += (X[adj.neighbours[j]] - X[v]).norm();
      const double delta = 0.5 * mean_edge / adj.degree(v);
      if (nearest[v] < 0) continue;
      const Eigen::Vector3d g = direction[nearest[v]].cast<double>();
      if (g.squaredNorm() > 0) {
        const Eigen::Vector3d moved = projectOntoFan(X[v] + delta * g, ms.mesh, fan + adj.face_offsets[v], fan + adj.face_offsets[v + 1]);
        max_move = std::max(max_move, (moved - X[v]).norm());
        X[v] = moved;
      }
      const double area = fanArea(v);
      double spokes2 = 0;
      for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j)
        spokes2 += (X[adj.neighbours[j]] - X[v]).squaredNorm();
      const bool collapsed = area < min_area[v] || area < params_.thinness * spokes2;
      if (collapsed && (!params_.singular_only || fieldIsSingular(X[v]))) {
        blocked[v] = 1;
        ++stats_.blocked;
      }
    }
    // One Laplacian pass over the free vertices (Jacobi: reads X, writes next).
#pragma omp parallel for schedule(static)
    for (int v = 0; v < nv; ++v) {
      next[v] = X[v];
      if (blocked[v] || adj.degree(v) == 0) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j) mean += X[adj.neighbours[j]];
      next[v] = (1 - params_.smoothing_weight) * X[v] + params_.smoothing_weight * mean / adj.degree(v);
    }
    X.swap(next);
    stats_.iterations = it + 1;
    if (progress_) progress_(double(it + 1) / params_.max_iterations);
    stats_.last_max_move = max_move;
    if (stats_.blocked == static_cast<std::size_t>(nv)) {
      stats_.stop = AdvectionStats::Stop::AllBlocked;
      break;
    }
    if (max_move < tol) {
      stats_.stop = AdvectionStats::Stop::Converged;
      break;
    }
  }
}

}  // namespace medskel
