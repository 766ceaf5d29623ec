#pragma once
#include <Eigen/Core>
#include <vector>

namespace medskel {

/** pi, and one degree in radians: the one definition every module and test uses. */
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

/** Area of triangle (a, b, c). */
inline double triangleArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

/** Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
 *  Works for degenerate triangles too (then it returns a point of the segment/vertex). */
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/** Closest point to p on segment [a, b]. */
Eigen::Vector3d closestPointOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b);

/** Interior angle at vertex a of triangle (a, b, c), in radians, robust near 0 and pi. */
double cornerAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/** The points sorted (stably) by their Morton code in the bounding cube of the finite points,
 *  21 bits per axis; a non-finite point has code 0. Neighbouring points come one after another:
 *  the shrinking-ball stage visits them in this order (a warm start takes its predecessor's
 *  radius, and the order does not depend on the number of threads), and fast marching lays out
 *  its vertices in it (a march then reads memory that lies together). */
std::vector<int> mortonOrder(const std::vector<Eigen::Vector3d>& points);

}  // namespace medskel
