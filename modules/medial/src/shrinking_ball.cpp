#include "medskel/medial/shrinking_ball.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "medskel/common/geometry.h"

namespace medskel {

double shrinkingBallRadius(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           const Eigen::Vector3d& q) {
  const Eigen::Vector3d d = p - q;
  const double denom = 2.0 * n.dot(d);
  if (!(denom > 0.0)) return std::numeric_limits<double>::infinity();
  return d.squaredNorm() / denom;
}

double separationAngle(const Eigen::Vector3d& c, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& q) {
  const Eigen::Vector3d u = p - c, v = q - c;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

struct TriangleSizeClasses::Group {
  double rho_max = 0;
  std::vector<int> faces;
  mutable std::vector<float> xyz;  // the faces' centroids
  mutable std::once_flag built;
  mutable std::unique_ptr<KdTree3f> tree;
};

TriangleSizeClasses::TriangleSizeClasses(std::vector<Eigen::Vector3d> vertices,
                                         std::vector<Face> faces)
    : vertices_(std::move(vertices)), faces_(std::move(faces)) {
  const std::size_t nf = faces_.size();
  rho_.resize(nf);
  centroid_.resize(nf);
  double rho_min = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < nf; ++f) {
    const Face& F = faces_[f];
    const Eigen::Vector3d g = (vertices_[F[0]] + vertices_[F[1]] + vertices_[F[2]]) / 3.0;
    double rho = 0;
    for (int v : F) rho = std::max(rho, (vertices_[v] - g).norm());
    // The centroid is stored in single precision: the bound widens by its rounding.
    centroid_[f] = g.cast<float>();
    rho_[f] = rho + (centroid_[f].cast<double>() - g).norm();
    if (rho_[f] > 0) rho_min = std::min(rho_min, rho_[f]);
  }
  if (!std::isfinite(rho_min)) rho_min = 1.0;
  for (std::size_t f = 0; f < nf; ++f) {
    // Groups a factor sqrt 2 apart: a query searches the groups above its threshold, so the
    // group that straddles it should hold few triangles below it.
    const int k =
        rho_[f] > rho_min ? static_cast<int>(std::floor(2.0 * std::log2(rho_[f] / rho_min))) : 0;
    while (static_cast<int>(groups_.size()) <= k) groups_.push_back(std::make_unique<Group>());
    Group& g = *groups_[k];
    g.faces.push_back(static_cast<int>(f));
    g.rho_max = std::max(g.rho_max, rho_[f]);
  }
  std::vector<std::pair<int, int>> vf;
  vf.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f)
    for (int v : faces_[f]) vf.emplace_back(v, static_cast<int>(f));
  buildCsr(static_cast<int>(vertices_.size()), vf, face_offsets_, vertex_faces_);
}

TriangleSizeClasses::~TriangleSizeClasses() = default;

const KdTree3f& TriangleSizeClasses::treeOf(const Group& group) const {
  std::call_once(group.built, [&] {
    group.xyz.reserve(3 * group.faces.size());
    for (int f : group.faces)
      group.xyz.insert(group.xyz.end(), centroid_[f].data(), centroid_[f].data() + 3);
    group.tree = std::make_unique<KdTree3f>(group.xyz.data(), group.faces.size(), 3, 16);
  });
  return *group.tree;
}

namespace {
void consider(TriangleHit& hit, const Eigen::Vector3d& c, const std::vector<Eigen::Vector3d>& v,
              const Face& F, int f) {
  const Eigen::Vector3d x = closestPointOnTriangle(c, v[F[0]], v[F[1]], v[F[2]]);
  const double d = (x - c).norm();
  if (d < hit.distance || (d == hit.distance && f < hit.face)) {
    hit.distance = d;
    hit.point = x;
    hit.face = f;
  }
}
void nearestCorner(TriangleHit& hit, const std::vector<Eigen::Vector3d>& v, const Face& F) {
  int closest = F[0];
  for (int w : F)
    if ((v[w] - hit.point).squaredNorm() < (v[closest] - hit.point).squaredNorm()) closest = w;
  hit.vertex = closest;
}
}  // namespace

TriangleHit TriangleSizeClasses::nearestWithin(const Eigen::Vector3d& c, double limit,
                                               double clearance, int exclude) const {
  TriangleHit hit;
  hit.distance = limit;
  if (!(limit > 0)) return TriangleHit();
  // Only triangles with rho^2 > clearance^2 - limit^2 can come closer than limit.
  const double need2 = clearance > limit ? clearance * clearance - limit * limit : -1.0;
  thread_local std::vector<int> idx;
  thread_local std::vector<float> d2;
  const float q[3] = {static_cast<float>(c.x()), static_cast<float>(c.y()),
                      static_cast<float>(c.z())};
  for (const auto& group : groups_) {
    if (group->faces.empty() || group->rho_max * group->rho_max <= need2) continue;
    const double reach = hit.distance + group->rho_max;
    treeOf(*group).radius(q, static_cast<float>(reach * reach * (1 + 1e-6)), idx, d2);
    for (int j : idx) {
      const int f = group->faces[j];
      if (rho_[f] * rho_[f] <= need2) continue;
      const Face& F = faces_[f];
      if (F[0] == exclude || F[1] == exclude || F[2] == exclude) continue;
      if ((centroid_[f].cast<double>() - c).norm() - rho_[f] >= hit.distance) continue;
      consider(hit, c, vertices_, F, f);
    }
  }
  if (hit.face < 0) return TriangleHit();
  nearestCorner(hit, vertices_, faces_[hit.face]);
  return hit;
}

TriangleHit TriangleSizeClasses::nearestAround(const Eigen::Vector3d& c, int v) const {
  TriangleHit hit;
  if (v < 0 || v + 1 >= static_cast<int>(face_offsets_.size())) return hit;
  for (int e = face_offsets_[v]; e < face_offsets_[v + 1]; ++e)
    consider(hit, c, vertices_, faces_[vertex_faces_[e]], vertex_faces_[e]);
  if (hit.face >= 0) nearestCorner(hit, vertices_, faces_[hit.face]);
  return hit;
}

}  // namespace medskel
