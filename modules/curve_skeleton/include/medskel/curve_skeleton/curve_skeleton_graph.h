#pragma once
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/kd_tree.h"
#include "medskel/common/parameters.h"
#include "medskel/common/surface.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {

struct CurveSkeletonGraphStats {
  std::size_t collapsed_edges = 0;
  int spurious_cycles_removed = 0;
  int branches_pruned = 0;
  int bursts_pruned = 0;       ///< leaf branches removed to bring junctions to max_junction_degree
  int tip_nodes_trimmed = 0;   ///< leaf end nodes whose balls were not maximal (tip_containment)
  int redundant_branches = 0;  ///< leaf branches that ran along another branch (branch_overlap)
  std::size_t nodes_before_resampling = 0;
};

/** The graph between the steps of CurveSkeletonGraph: node positions, node weights (how many
 *  input vertices each stands for), undirected edges (smaller index first after contract()),
 *  and the node of every input vertex. */
struct SkeletonGraph {
  std::vector<Eigen::Vector3d> pos;
  std::vector<double> weight;
  std::vector<std::pair<int, int>> edges;
  std::vector<int> vertex_node;

  int components() const;
  /** Independent cycles: E - V + C. */
  int cycles() const {
    return static_cast<int>(edges.size()) - static_cast<int>(pos.size()) + components();
  }
  std::vector<std::vector<int>> adjacency() const;
  /** Merges every node n into node into[n] (into[r] == r for the nodes kept) at the weighted
   *  mean position, drops the edges inside a merged group and duplicates, renumbers the nodes
   *  kept in order, and maps vertex_node along. */
  void contract(const std::vector<int>& into);
};

/** Step 1: the graph of a collapsed mesh: edges are collapsed shortest first while they still
 *  bound a face, so every face vanishes; each node sits on its member vertex nearest to the
 *  members' centroid, weighs its member count, and the remaining edges are the graph's.
 *  `collapsed_edges` (optional) receives the number of edges merged. */
SkeletonGraph collapseFaces(const TriangleMesh& collapsed, std::size_t* collapsed_edges = nullptr);

/** Step 2: while `g` has more independent cycles than `target`, contracts the shortest
 *  fundamental cycle of its minimum spanning forest into one node. Returns how many it
 *  contracted. */
int removeSpuriousCycles(SkeletonGraph& g, int target);

/** Step 3: in rounds, every leaf branch (leaf to its junction) shorter than max(floor,
 *  extra(junction position)) is merged into its junction, one per junction per round, until a
 *  round prunes nothing; extra is evaluated only for branches at least `floor` long. A
 *  component that is one path is never pruned away. Returns the branches pruned. */
int pruneBranches(SkeletonGraph& g, double floor,
                  const std::function<double(const Eigen::Vector3d&)>& extra);

/** Step 3b: at every junction with more than `max_degree` branches (>= 3; less: off), its leaf
 *  branches that reach least beyond the junction's ball (max over the branch's nodes x of
 *  |x - J| + radius(x)) are merged into it until it has `max_degree` branches (or 2, if all its
 *  branches are leaves). Branches between junctions, and so cycles, are never cut. Returns how
 *  many leaf branches it merged. */
int capJunctionDegree(SkeletonGraph& g, int max_degree,
                      const std::function<double(const Eigen::Vector3d&)>& radius);

/** Step 4: the graph resampled with nodes about `spacing` apart along every branch (junctions
 *  and leaves kept); vertex_node follows each old node to the nearest new node of its branch. */
SkeletonGraph resampleBranches(const SkeletonGraph& g, double spacing);

/** Step 5: from every leaf, while the end node's ball B(x, r(x)) lies inside the ball of a
 *  node y further along its branch, r(y) - |x - y| - r(x) >= -tolerance * r(x), the end node
 *  goes (into its neighbour; the node positions kept do not move). A medial ball is maximal:
 *  one inside another is the trace of a degenerate contact set (a hemispherical cap, touched
 *  everywhere by one ball, makes the branch end in a hook that wanders into the cap). A branch
 *  keeps at least its far end and one node. Returns the nodes trimmed. */
int trimNonMaximalTips(SkeletonGraph& g,
                       const std::function<double(const Eigen::Vector3d&)>& radius,
                       double tolerance);

/** Step 6: a leaf branch (leaf to its junction) every node x of which lies within
 *  `ratio` * r(x) of the rest of the graph (its edges as segments) describes nothing the rest
 *  does not: it is merged into its junction (positions kept). Repeatedly, the redundant branch
 *  whose balls reach least beyond its junction (max over its nodes of |x - J| + r(x)) first,
 *  so of a fan of near-parallel branches (the leftover of a sheet that contracted to several
 *  curves) the one reaching furthest stays. Branches between junctions, and so cycles, and a
 *  component that is one path are never cut. ratio <= 0: off. Returns the branches merged. */
int mergeRedundantBranches(SkeletonGraph& g,
                           const std::function<double(const Eigen::Vector3d&)>& radius,
                           double ratio);

/** Parameters of the graph, with their defaults (lengths x the surface's diagonal). */
struct CurveSkeletonGraphParameters {
  double min_branch_length = 0.03;  ///< prune leaf branches shorter than this, [0, 1] ...
  double branch_radius_factor =
      1.0;                      ///< ... or shorter than this x their junction's radius, [0, 100]
  double node_spacing = 0.01;   ///< node spacing along branches, (0, 1]
  int max_junction_degree = 6;  ///< junctions keep at most this many branches, [0, 64]; < 3 off
  /// A leaf's end node whose ball lies inside another ball of its branch, to within this x its
  /// radius, is trimmed (a ball that is not maximal is not medial), [0, 1]; 0 = off.
  double tip_containment = 0.02;
  /// A leaf branch every node of which lies within this x its radius of the rest of the graph
  /// is merged into its junction (fans of near-parallel branches), [0, 1]; 0 = off.
  double branch_overlap = 0.5;

  template <class V>
  static void describe(V&& v) {
    using P = CurveSkeletonGraphParameters;
    v("min_branch_length", &P::min_branch_length, 0, 1, false);
    v("branch_radius_factor", &P::branch_radius_factor, 0, 100, false);
    v("node_spacing", &P::node_spacing, 0, 1, true);
    v("max_junction_degree", &P::max_junction_degree, 0, 64, false);
    v("tip_containment", &P::tip_containment, 0, 1, false);
    v("branch_overlap", &P::branch_overlap, 0, 1, false);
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
 *     junction radius) are pruned into their junction, repeatedly; then a junction with more
 *     than max_junction_degree branches (a flat part's leftover disc, collapsed into spokes)
 *     loses the leaf branches that reach least beyond its ball (capJunctionDegree);
 *  4. every branch is resampled with nodes `node_spacing * diagonal` apart;
 *  5. leaf end nodes whose balls are not maximal are trimmed (trimNonMaximalTips);
 *  6. leaf branches running within branch_overlap radii of the rest of the graph are merged
 *     into their junctions (mergeRedundantBranches).
 *  Parameters [defaults]: min branch length [0.03], branch radius factor [1.0], node spacing
 *  [0.01], all relative to the surface's bounding-box diagonal; max junction degree [6]. */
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
  void setMaxJunctionDegree(int n) { params_.max_junction_degree = n; }
  int getMaxJunctionDegree() const { return params_.max_junction_degree; }

  /** The input surface: its genus bounds the cycles kept, its distance gives the radii. */
  void setSurface(const Surface::ConstPtr& surface) { surface_ = surface; }
  /** `collapsed`: the advected M_S (the surface's connectivity). Throws medskel::Error without
   *  a surface or when the connectivity differs. */
  void extract(const TriangleMesh& collapsed, CurveSkeleton& out);

  const CurveSkeletonGraphStats& getStats() const { return stats_; }

 private:
  Surface::ConstPtr surface_;
  Parameters params_;
  CurveSkeletonGraphStats stats_;
};

/** Distance from a point to the surface: the nearest triangle among those around the 8 nearest
 *  vertices (FLANN kd-tree, built once). */
class SurfaceDistance {
 public:
  /** Refers to `surface`, which must outlive it. */
  explicit SurfaceDistance(const Surface& surface);
  double operator()(const Eigen::Vector3d& p) const;

 private:
  const Surface& surface_;
  std::shared_ptr<const KdTree3f> tree_;
};

/** Winding-number inside test (robust for closed meshes). */
bool insideClosedMesh(const Eigen::Vector3d& p, const TriangleMesh& surface);

}  // namespace medskel
