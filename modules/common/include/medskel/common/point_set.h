#pragma once
#include <Eigen/Core>
#include <vector>

namespace medskel {

/** A point cloud in double precision (clouds in map frames sit 1e5 to 1e6 from the origin, where
 *  float32 rounds a coordinate by up to a tenth of a metre): positions, and unit normals or none.
 */
struct PointSet {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  ///< empty, or one per point
  bool hasNormals() const { return !points.empty() && normals.size() == points.size(); }
};

}  // namespace medskel
