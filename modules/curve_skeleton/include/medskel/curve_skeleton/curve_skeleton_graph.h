#pragma once
#include "medskel/common/parameters.h"
#include "medskel/common/curve_skeleton.h"
#include "medskel/common/triangle_mesh.h"

#include <pcl/point_types.h>
#include "medskel/common/kd_tree.h"

#include <memory>
#include <utility>
#include <vector>

namespace medskel {

struct CurveSkeletonGraphStats {
  std::size_t collapsed_edges = 0;
  int spurious_cycles_removed = 0;
  int branches_pruned = 0;
  std::size_t nodes_before_resampling = 0;
};

/** Parameters of the graph, with their defaults (lengths x the surface's diagonal). */
struct CurveSkeletonGraphParameters {
  double min_branch_length = 0.03;    ///< prune leaf branches shorter than this, [0, 1] ...
  double branch_radius_factor = 1.0;  ///< ... or shorter than this x their junction's radius, [0, 100]
  double node_spacing = 0.01;         ///< node spacing along branches, (0, 1]

  template <class V>
  static void describe(V&& v) {
    using P = CurveSkeletonGraphParameters;
    v("min_branch_length", &P::min_branch_length, 0, 1, false);
    v("branch_radius_factor", &P::branch_radius_factor, 0, 100, false);
    v("node_spacing", &P::node_spacing, 0, 1, true);
  }
};

/** Turns the collapsed mesh of CurveSkeletonAdvection into a graph (beyond the paper):
 *  1. edge collapse, shortest edge first, of every edge that still bounds a face, until no face
 *     is left (mesh contraction's connectivity surgery); merged nodes sit at the centroid of
 *     their vertices, and every vertex keeps the node it collapsed into;
 *  2. loops that a sheet left behind when its faces vanished before its boundary contracted
 *     are contracted, shortest first, while the graph has more independent cycles than the
 *     surface's genus (the skeleton of a solid of genus g has exactly g);
 *  3. leaf branches shorter than max(min_branch_length * diagonal, branch_radius_factor *
 *     junction radius) are pruned into their junction, repeatedly;
 *  4. every branch is resampled with nodes `node_spacing * diagonal` apart.
 *  Parameters [defaults]: min branch length [0.03], branch radius factor [1.0], node spacing
 *  [0.01], all relative to the surface's bounding-box diagonal. */
class CurveSkeletonGraph {
public:
  using Ptr = std::shared_ptr<CurveSkeletonGraph>;

  using Parameters = CurveSkeletonGraphParameters;
  void setParameters(const Parameters& p) { params_ = p; }
  const Parameters& getParameters() const { return params_; }
  void setMinBranchLength(double fraction) { params_.min_branch_length = fraction; }
  double getMinBranchLength() const { return params_.min_branch_length; }
  void setBranchRadiusFactor(double f) { params_.branch_radius_factor = f; }
  double getBranchRadiusFactor() const { return params_.branch_radius_factor; }
  void setNodeSpacing(double fraction) { params_.node_spacing = fraction; }
  double getNodeSpacing() const { return params_.node_spacing; }

  /** `collapsed`: the advected M_S (same connectivity as `surface`); `surface`: the input mesh
   *  (radii and genus). */
  void extract(const TriangleMesh& collapsed, const TriangleMesh& surface, CurveSkeleton& out);

  const CurveSkeletonGraphStats& getStats() const { return stats_; }

private:
  Parameters params_;
  CurveSkeletonGraphStats stats_;
};

/** Distance from a point to the surface: the nearest triangle among those around the 8 nearest
 *  vertices (FLANN kd-tree, built once). */
class SurfaceDistance {
public:
  explicit SurfaceDistance(const TriangleMesh& surface);
  double operator()(const Eigen::Vector3d& p) const;

private:
  const TriangleMesh& surface_;
  MeshAdjacency adjacency_;
  std::shared_ptr<const KdTree3f> tree_;
};

/** Winding-number inside test (robust for closed meshes). */
bool insideClosedMesh(const Eigen::Vector3d& p, const TriangleMesh& surface);

}  // namespace medskel
