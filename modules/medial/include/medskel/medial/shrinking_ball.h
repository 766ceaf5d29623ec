#pragma once
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace medskel {

/** Radius of the ball tangent at p (outward unit normal n, centre p - r n) whose sphere passes
 *  through q: r = |p - q|^2 / (2 n.(p - q)). Returns +infinity when n.(p - q) <= 0 (q is not on
 *  the inner side of the tangent plane, so no such inner ball exists). */
double shrinkingBallRadius(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           const Eigen::Vector3d& q);

/** Angle in radians between the spokes p - c and q - c of a ball centred at c. */
double separationAngle(const Eigen::Vector3d& c, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& q);

/** The visit order of the shrinking-ball stage: the points sorted (stably) by their Morton code
 *  in the bounding cube of the finite points, 21 bits per axis; a non-finite point has code 0.
 *  Neighbouring points come one after another, so a warm start can take its predecessor's
 *  radius, and the order does not depend on the number of threads. */
std::vector<int> mortonOrder(const std::vector<Eigen::Vector3d>& points);

/** The nearest triangle to a ball centre `c` among the triangles around some samples. */
struct TriangleHit {
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest point of the triangle to c
  int face = -1;                                    ///< -1: none
  int vertex = -1;  ///< the face's vertex nearest to `point` (the first on ties)
};

/** Among the triangles incident to samples[0..count) (CSR `face_offsets` / `vertex_faces` into
 *  `polygons`, each a list of three vertex indices), those without the vertex `exclude`, the
 *  one nearest to `c` (the first found on ties). `point(v)` gives vertex v's position. */
template <class Polygons, class PointAt>
TriangleHit nearestTriangleAround(const Eigen::Vector3d& c, const int* samples, int count,
                                  int exclude, const std::vector<int>& face_offsets,
                                  const std::vector<int>& vertex_faces, const Polygons& polygons,
                                  PointAt&& point);

}  // namespace medskel

#include "medskel/medial/impl/shrinking_ball.hpp"
