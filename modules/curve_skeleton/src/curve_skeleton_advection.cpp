#include "medskel/curve_skeleton/curve_skeleton_advection.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <memory>
#include <numeric>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/kd_tree.h"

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
    const Eigen::Vector3d q =
        closestPointOnTriangle(p, mesh.vertices[F[0]], mesh.vertices[F[1]], mesh.vertices[F[2]]);
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

namespace {
// The original points that are balls of surface noise (see noise_importance): low importance
// overall and a small fraction of the importance found one mesh edge away. A bump of noise
// makes a small ball between two nearby samples, whose short geodesic points the advection
// anywhere; its mesh neighbours' balls span the shape. A thin limb, unimportant overall, is
// kept: its neighbours are as unimportant as it is. Needs the surface (its adjacency).
std::vector<char> noiseBalls(const pcl::PointCloud<MedialPoint>& cloud, const Surface* surface,
                             double noise_importance, double noise_ratio) {
  std::vector<char> noise(cloud.size(), 0);
  if (!surface || noise_importance <= 0 || noise_ratio <= 0) return noise;
  const int nv = static_cast<int>(surface->numVertices());
  float rho_max = 0;
  std::vector<float> at_vertex(nv, -1.f);  // the largest rho of the points with f1 = v
  for (const MedialPoint& p : cloud) {
    if (!p.isValid() || p.f1 < 0 || p.f1 >= nv) continue;
    rho_max = std::max(rho_max, p.importance);
    at_vertex[p.f1] = std::max(at_vertex[p.f1], p.importance);
  }
  const MeshAdjacency& adj = surface->adjacency();
  const float low = static_cast<float>(noise_importance) * rho_max;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const MedialPoint& p = cloud[i];
    if (!p.isValid() || p.f1 < 0 || p.f1 >= nv || !(p.importance < low)) continue;
    float around = 0;
    for (int j = adj.neighbour_offsets[p.f1]; j < adj.neighbour_offsets[p.f1 + 1]; ++j)
      around = std::max(around, at_vertex[adj.neighbours[j]]);
    noise[i] = p.importance < static_cast<float>(noise_ratio) * around;
  }
  return noise;
}

double fanArea(const TriangleMesh& m, const MeshAdjacency& adj, int v) {
  double area = 0;
  for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
    const Face& F = m.faces[adj.vertex_faces[k]];
    area += triangleArea(m.vertices[F[0]], m.vertices[F[1]], m.vertices[F[2]]);
  }
  return area;
}
}  // namespace

// The state of one advection between steps.
struct CurveSkeletonAdvection::Run {
  SurfaceSkeletonMesh* ms = nullptr;
  const MeshAdjacency* adj = nullptr;  // the surface's, when M_S has its faces; else own_adj
  MeshAdjacency own_adj;
  std::vector<Eigen::Vector3f> points,
      direction;           // valid original skeleton points, their directions
  std::vector<char> tied;  // ... and whether two shortest geodesics join their feature points
  std::unique_ptr<KdTree3f> tree;
  double scale = 0, tol = 0;
  std::vector<int> order;  // vertices by decreasing importance
  std::vector<char> blocked;
  std::vector<double> min_area;
  std::vector<Eigen::Vector3d> next;
  std::vector<int> nearest, around;
  std::vector<float> around_d2;
  bool done = false;
};

void CurveSkeletonAdvection::begin(SurfaceSkeletonMesh& ms) {
  if (!cloud_ || !tangents_) throw Error("CurveSkeletonAdvection: no skeleton cloud or tangents");
  if (tangents_->t1.size() != cloud_->size() || tangents_->t2.size() != cloud_->size() ||
      (!tangents_->tied.empty() && tangents_->tied.size() != cloud_->size()))
    throw Error("CurveSkeletonAdvection: tangents do not match the skeleton cloud");
  if (params_.max_iterations < 0)
    throw Error("CurveSkeletonAdvection: max iterations must be >= 0");
  run_ = std::make_shared<Run>();
  Run& R = *run_;
  R.ms = &ms;
  auto& X = ms.mesh.vertices;
  const int nv = static_cast<int>(X.size());
  // M_S is built on the input's triangles: then its adjacency is the surface's, indexed once.
  if (surface_ && surface_->numVertices() == X.size() && surface_->faces() == ms.mesh.faces) {
    R.adj = &surface_->adjacency();
  } else {
    R.own_adj = buildAdjacency(ms.mesh);
    R.adj = &R.own_adj;
  }
  const MeshAdjacency& adj = *R.adj;

  // Kd-tree over the original (valid) skeleton points, with their directions; the balls of
  // surface noise are left out (their nearest neighbours in the tree steer instead).
  stats_ = AdvectionStats();
  const std::vector<char> noise =
      noiseBalls(*cloud_, surface_.get(), params_.noise_importance, params_.noise_ratio);
  for (std::size_t i = 0; i < cloud_->size(); ++i) {
    const MedialPoint& p = (*cloud_)[i];
    if (!p.isValid()) continue;
    if (noise[i]) {
      ++stats_.noise_points;
      continue;
    }
    R.points.emplace_back(p.x, p.y, p.z);
    // Two shortest geodesics from opposite sides: the point lies on the curve skeleton, and the
    // march's tangents are those of whichever path it traced (a tie, decided by rounding).
    const bool tied = !tangents_->tied.empty() && tangents_->tied[i];
    R.tied.push_back(tied);
    Eigen::Vector3f g =
        tied ? Eigen::Vector3f::Zero() : advectionDirection(tangents_->t1[i], tangents_->t2[i]);
    if (!tied && g.squaredNorm() == 0 && surface_) {
      // A short, straight geodesic has t1 = -t2 (the skeleton's rim): there the spokes show
      // the way in, the skeleton point lies inwards of its feature points' midpoint.
      const Eigen::Vector3f mid =
          0.5f * (surface_->vertices()[p.f1] + surface_->vertices()[p.f2]).cast<float>();
      const Eigen::Vector3f in = Eigen::Vector3f(p.x, p.y, p.z) - mid;
      if (in.norm() > 1e-6f * p.radius) g = in.normalized();
    }
    R.direction.push_back(g);
  }
  if (R.points.empty())
    throw Error("CurveSkeletonAdvection: the skeleton cloud has no valid point");
  R.tree = std::make_unique<KdTree3f>(R.points[0].data(), R.points.size(),
                                      sizeof(Eigen::Vector3f) / sizeof(float));
  // A tied point takes the direction of its nearest untied neighbour among the original
  // points (none within the singular_neighbours nearest: zero, it stays): its own would point
  // along one of the two paths, and which one is a matter of rounding. (Zero for every tied
  // point instead kept whole stretches of M_S from advecting: on elk.off 34 of 330 graph nodes
  // then lay outside the surface, 0 with the neighbour's direction.)
  {
    const int k = std::max(1, params_.singular_neighbours) + 1;
    std::vector<int> nn(k);
    std::vector<float> nd(k);
    for (std::size_t i = 0; i < R.points.size(); ++i) {
      if (!R.tied[i]) continue;
      const int found = R.tree->knn(R.points[i].data(), k, nn.data(), nd.data());
      for (int a = 0; a < found; ++a)
        if (!R.tied[nn[a]]) {
          R.direction[i] = R.direction[nn[a]];
          break;
        }
    }
  }

  R.scale = scale_ > 0 ? scale_ : surface_ ? surface_->diagonal() : boundingBoxDiagonal(X);
  R.tol = params_.tolerance * R.scale;
  R.order.resize(nv);
  std::iota(R.order.begin(), R.order.end(), 0);
  std::stable_sort(R.order.begin(), R.order.end(),
                   [&](int a, int b) { return ms.importance[a] > ms.importance[b]; });
  R.blocked.assign(nv, 0);
  R.min_area.resize(nv);
  // A fan that starts below the threshold (M_S is folded and compressed along the skeleton's
  // rim) has not collapsed onto the curve skeleton: it must first halve its area.
  for (int v = 0; v < nv; ++v) {
    const double initial = fanArea(ms.mesh, adj, v);
    R.min_area[v] = std::min(params_.epsilon * R.scale * R.scale, 0.5 * initial);
  }
  R.around.resize(std::max(1, params_.singular_neighbours));
  R.around_d2.resize(R.around.size());
  R.next.resize(nv);
  R.nearest.assign(nv, -1);
  R.done = params_.max_iterations == 0;
}

bool CurveSkeletonAdvection::done() const { return !run_ || run_->done; }

std::size_t CurveSkeletonAdvection::step() {
  if (!run_) throw Error("CurveSkeletonAdvection: step() before begin()");
  Run& R = *run_;
  if (R.done) return 0;
  SurfaceSkeletonMesh& ms = *R.ms;
  auto& X = ms.mesh.vertices;
  const int nv = static_cast<int>(X.size());
  const MeshAdjacency& adj = *R.adj;
  const int* fan = adj.vertex_faces.data();
  // A fan also gets thin where M_S folds over at the surface skeleton's rim; the curve skeleton
  // is where the direction field breaks: some nearby original points point against others, or
  // are tied (on the curve skeleton themselves).
  auto fieldIsSingular = [&](const Eigen::Vector3d& x) {
    const float q[3] = {static_cast<float>(x.x()), static_cast<float>(x.y()),
                        static_cast<float>(x.z())};
    const int found =
        R.tree->knn(q, params_.singular_neighbours, R.around.data(), R.around_d2.data());
    for (int a = 0; a < found; ++a)
      if (R.tied[R.around[a]]) return true;
    for (int a = 0; a < found; ++a)
      for (int b = a + 1; b < found; ++b)
        if (R.direction[R.around[a]].dot(R.direction[R.around[b]]) < params_.singular_cosine)
          return true;
    return false;
  };
  const std::size_t blocked_before = stats_.blocked;
  double max_move = 0;
  // A vertex keeps its position until its own turn in the sweep, so the nearest original
  // point of every free vertex can be looked up up front, in parallel, with the same answer.
#pragma omp parallel for schedule(dynamic, 256)
  for (int v = 0; v < nv; ++v) {
    R.nearest[v] = -1;
    if (R.blocked[v] || adj.degree(v) == 0) continue;
    const float q[3] = {static_cast<float>(X[v].x()), static_cast<float>(X[v].y()),
                        static_cast<float>(X[v].z())};
    R.nearest[v] = R.tree->nearest(q);
  }
  for (int v : R.order) {
    if (R.blocked[v] || adj.degree(v) == 0) continue;
    double mean_edge = 0;
    for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j)
      mean_edge += (X[adj.neighbours[j]] - X[v]).norm();
    const double delta = 0.5 * mean_edge / adj.degree(v);
    if (R.nearest[v] < 0) continue;
    const Eigen::Vector3d g = R.direction[R.nearest[v]].cast<double>();
    if (g.squaredNorm() > 0) {
      const Eigen::Vector3d moved = projectOntoFan(
          X[v] + delta * g, ms.mesh, fan + adj.face_offsets[v], fan + adj.face_offsets[v + 1]);
      max_move = std::max(max_move, (moved - X[v]).norm());
      X[v] = moved;
    }
    const double area = fanArea(ms.mesh, adj, v);
    double spokes2 = 0;
    for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j)
      spokes2 += (X[adj.neighbours[j]] - X[v]).squaredNorm();
    const bool collapsed = area < R.min_area[v] || area < params_.thinness * spokes2;
    if (collapsed && (!params_.singular_only || fieldIsSingular(X[v]))) {
      R.blocked[v] = 1;
      ++stats_.blocked;
    }
  }
  // One Laplacian pass over the free vertices (Jacobi: reads X, writes next).
#pragma omp parallel for schedule(static)
  for (int v = 0; v < nv; ++v) {
    R.next[v] = X[v];
    if (R.blocked[v] || adj.degree(v) == 0) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = adj.neighbour_offsets[v]; j < adj.neighbour_offsets[v + 1]; ++j)
      mean += X[adj.neighbours[j]];
    R.next[v] =
        (1 - params_.smoothing_weight) * X[v] + params_.smoothing_weight * mean / adj.degree(v);
  }
  X.swap(R.next);
  const int it = stats_.iterations++;
  if (progress_) progress_(double(it + 1) / params_.max_iterations);
  stats_.last_max_move = max_move;
  if (stats_.blocked == static_cast<std::size_t>(nv)) {
    stats_.stop = AdvectionStats::Stop::AllBlocked;
    R.done = true;
  } else if (max_move < R.tol) {
    stats_.stop = AdvectionStats::Stop::Converged;
    R.done = true;
  } else if (stats_.iterations >= params_.max_iterations) {
    R.done = true;
  }
  return stats_.blocked - blocked_before;
}

void CurveSkeletonAdvection::extract(SurfaceSkeletonMesh& ms) {
  begin(ms);
  while (!done()) step();
  run_.reset();
}

}  // namespace medskel
