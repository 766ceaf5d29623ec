#include "medskel/medial/shrinking_ball.h"

#include <Eigen/Geometry>
#include <cmath>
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

}  // namespace medskel
