#include "medskel/medial/shrinking_ball.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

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

std::vector<int> mortonOrder(const std::vector<Eigen::Vector3d>& points) {
  const int n = static_cast<int>(points.size());
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = k;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& x : points)
    if (x.allFinite()) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-300);
  std::vector<std::uint64_t> code(n, 0);
  const auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& x = points[k];
    if (!x.allFinite()) continue;
    const Eigen::Vector3d u = (x - lo) / extent * 2097151.0;
    code[k] = spread(static_cast<std::uint64_t>(u.x())) |
              spread(static_cast<std::uint64_t>(u.y())) << 1 |
              spread(static_cast<std::uint64_t>(u.z())) << 2;
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return code[a] < code[b]; });
  return order;
}

}  // namespace medskel
