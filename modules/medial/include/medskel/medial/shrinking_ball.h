#pragma once
#include <Eigen/Core>

namespace medskel {

/** Radius of the ball tangent at p (outward unit normal n, centre p - r n) whose sphere passes
 *  through q: r = |p - q|^2 / (2 n.(p - q)). Returns +infinity when n.(p - q) <= 0 (q is not on
 *  the inner side of the tangent plane, so no such inner ball exists). */
double shrinkingBallRadius(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           const Eigen::Vector3d& q);

/** Angle in radians between the spokes p - c and q - c of a ball centred at c. */
double separationAngle(const Eigen::Vector3d& c, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& q);

}  // namespace medskel
