#pragma once
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace medskel {

/** The 1D curve skeleton: nodes with position and radius (distance to the input surface),
 *  edges, and for every input-mesh vertex the node it belongs to. */
struct CurveSkeleton {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<double> radius;
  std::vector<std::pair<int, int>> edges;
  std::vector<int> vertex_to_node;

  int components() const;
  /** Independent cycles: E - V + C. */
  int cycles() const;
};

/** A branch of a curve skeleton: a path whose inner nodes have degree 2 and whose ends are
 *  junctions (degree >= 3) or leaves (degree 1); a cycle without a junction is one closed
 *  branch (its first node repeated at the end). */
struct SkeletonBranch {
  std::vector<int> nodes;  ///< in order along the branch
  double length = 0;       ///< sum of its edge lengths
  double mean_radius = 0;  ///< radius averaged along its length (by the edges' lengths)
  bool closed = false;
};

/** The branches and junctions of a curve skeleton. */
struct SkeletonBranches {
  std::vector<SkeletonBranch> branches;
  std::vector<int> junctions;  ///< nodes of degree >= 3, ascending
  std::vector<int> isolated;   ///< nodes without edges
};

/** Decomposes `skeleton` into branches: every edge belongs to exactly one branch. Branches are
 *  listed from the lowest node index, each walked starting at its lower-index end. */
SkeletonBranches skeletonBranches(const CurveSkeleton& skeleton);

/** A spanning forest of the graph, for formats without cycles (SWC): the parent of every node
 *  (-1 at the root of each component, the lowest-index node), nodes listed so that parents
 *  come before their children (breadth first), and the edges left out: E - V + C of them, the
 *  fewest that make every component a tree. */
struct SkeletonForest {
  std::vector<int> order;
  std::vector<int> parent;
  std::vector<std::pair<int, int>> cut_edges;
  int trees = 0;
};
SkeletonForest skeletonForest(const CurveSkeleton& skeleton);

/** The graph as points, for comparing two graphs: its nodes and points every `step` (or less)
 *  along each edge, all minus `shift`. */
std::vector<Eigen::Vector3d> densifySkeleton(
    const CurveSkeleton& skeleton, double step,
    const Eigen::Vector3d& shift = Eigen::Vector3d::Zero());

/** The largest distance from a point of `from` to its nearest point of `to` (exact, in double
 *  precision, by comparing every pair: for graphs of some thousand points). 0 when `from` is
 *  empty, infinity when only `to` is. */
double directedDistance(const std::vector<Eigen::Vector3d>& from,
                        const std::vector<Eigen::Vector3d>& to);

}  // namespace medskel
