#pragma once
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "medskel/common/geometry.h"  // mortonOrder
#include "medskel/common/kd_tree.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** Radius of the ball tangent at p (outward unit normal n, centre p - r n) whose sphere passes
 *  through q: r = |p - q|^2 / (2 n.(p - q)). Returns +infinity when n.(p - q) <= 0 (q is not on
 *  the inner side of the tangent plane, so no such inner ball exists). */
double shrinkingBallRadius(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           const Eigen::Vector3d& q);

/** Angle in radians between the spokes p - c and q - c of a ball centred at c. */
double separationAngle(const Eigen::Vector3d& c, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& q);

/** The nearest triangle to a ball centre `c` among the triangles around some samples. */
struct TriangleHit {
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest point of the triangle to c
  int face = -1;                                    ///< -1: none
  int vertex = -1;  ///< the face's vertex nearest to `point` (the first on ties)
};

/** Exact nearest-triangle queries for balls whose corners are known to lie outside: the
 *  triangles grouped by size, each group with a FLANN kd-tree over its triangles' centroids
 *  (docs/algorithms.md section 1). A triangle whose three corners are at least `clearance` from
 *  c and which lies within `rho` of its centroid (rho: the centroid's distance to its farthest
 *  corner) is no closer to c than sqrt(clearance^2 - rho^2): for x = sum l_i v_i,
 *  |x - c|^2 = sum l_i |v_i - c|^2 - sum l_i |v_i - x|^2, and the last sum is at most rho^2.
 *  So a query only visits the groups of triangles large against the ball, and none at all when
 *  the mesh is fine against it. Group k holds rho in [2^(k/2), 2^((k+1)/2)) x the smallest rho; a
 *  group's tree is built on its first query (thread-safe). */
class TriangleSizeClasses {
 public:
  /** `vertices` and `faces` are copied. */
  TriangleSizeClasses(std::vector<Eigen::Vector3d> vertices, std::vector<Face> faces);
  ~TriangleSizeClasses();

  /** The triangle nearest to c among those closer than `limit` and without the vertex
   *  `exclude` (hit.face = -1 when there is none), given that every corner of every triangle is
   *  at least `clearance` from c. */
  TriangleHit nearestWithin(const Eigen::Vector3d& c, double limit, double clearance,
                            int exclude) const;
  /** The distance from c to the nearest triangle holding the vertex v, with the point. */
  TriangleHit nearestAround(const Eigen::Vector3d& c, int v) const;

  std::size_t numFaces() const { return faces_.size(); }
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }

 private:
  struct Group;
  const KdTree3f& treeOf(const Group& group) const;
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Face> faces_;
  std::vector<double> rho_;
  std::vector<Eigen::Vector3f> centroid_;
  std::vector<std::unique_ptr<Group>> groups_;
  std::vector<int> face_offsets_, vertex_faces_;  // vertex -> faces (CSR)
};

}  // namespace medskel
