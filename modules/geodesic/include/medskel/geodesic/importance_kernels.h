#pragma once
// The kernels GeodesicImportance::compute() drives (docs/algorithms.md section 2): the feature
// pairs to measure, how they are grouped into marches, the three ways of marching them, and
// each pair's result. Public so each is tested on a few points.
#include <pcl/point_cloud.h>

#include <Eigen/Core>
#include <cstddef>
#include <utility>
#include <vector>

#include "medskel/common/point_types.h"
#include "medskel/common/progress.h"
#include "medskel/geodesic/fast_marching.h"

namespace medskel {
namespace importance_kernels {

/** A feature pair, smaller vertex first. */
struct FeaturePair {
  int a, b;
};

/** The distinct feature pairs of the valid points among `indices` ((f1, f2) and (f2, f1) once),
 *  sorted by (a, b), and for every valid point (sorted by its pair) the pair it reads. Throws
 *  medskel::Error when a feature point is not a vertex of the `num_vertices` of the surface. */
struct PairTable {
  std::vector<FeaturePair> pairs;
  std::vector<std::pair<long long, int>> keyed;  ///< (pair key a * nv + b, point index), sorted
  std::vector<int> pair_of;                      ///< per keyed entry: index into pairs
};
PairTable uniquePairs(const pcl::PointCloud<MedialPoint>& cloud, const std::vector<int>& indices,
                      int num_vertices);

/** What the marches found, per pair: length (infinite when unreachable), end tangents at a and
 *  b, whether the path was traced across faces, the vertices its march(es) visited (counted
 *  once per march, on its first pair) and whether a pruned march had to be redone. */
struct PairResults {
  explicit PairResults(std::size_t n)
      : length(n), ta(n), tb(n), traced(n), tied(n, 0), fallback(n, 0), visited(n) {}
  std::vector<double> length;
  std::vector<Eigen::Vector3f> ta, tb;
  std::vector<char> traced, tied, fallback;
  std::vector<std::size_t> visited;
};

/** How every march runs. */
struct MarchContext {
  FastMarchingMesh::ConstPtr surface;
  bool pruning = true;  ///< bound each march by an edge path (+ margin) first
  double margin = 0;    ///< slack added to the edge-path bound (2 x the longest edge)
  /** Anchors only: per pair, a first bound to try before the edge path (0: none), the arc
   *  between its two feature points on their ball (r x the spokes' angle) x 1.05, which a
   *  tube's geodesic follows while the shortest edge path runs some 5 to 8% longer. A march
   *  bounded by it (plus the margin) is kept only when every target comes out no farther than
   *  it, the condition under which the edge-path bound is exact; otherwise the edge path is
   *  computed and the group marched again, so the lengths are those of the edge-path bound.
   *  (Exact modes do without: on the shared meshes the failed first marches cost more than the
   *  tighter bound saved.) */
  std::vector<double> guess;
  int threads = 1;
  ProgressCallback progress;
};

/** Greedy cover of the pairs by grid cells of size `cell`: repeatedly the cell holding an end of
 *  the most uncovered pairs takes them all (a cell pair costs one march, not one per side).
 *  Returns the groups in cover order; a_near[j]: pair j's end a is the one in its group's cell. */
struct CellCover {
  std::vector<std::vector<int>> groups;
  std::vector<char> a_near;
};
CellCover coverPairsByCells(const std::vector<FeaturePair>& pairs,
                            const std::vector<Eigen::Vector3d>& vertices, double cell);

/** The pairs grouped by their first vertex (the pairs are sorted by it), largest group first
 *  (stable), for one march per group from that vertex. */
struct SourceGroup {
  int source;
  std::vector<int> pairs;
};
std::vector<SourceGroup> groupPairsBySource(const std::vector<FeaturePair>& pairs);

/** Approximate (anchors): per group one march from the group's near end closest to their
 *  centroid to all its far ends; rho(a, b) = T_s(b) - t.(a - s) (first variation), at least
 *  |a - b|; a pair with an end at the source is exact. Returns the marches run. */
std::size_t marchAnchored(const MarchContext& context, const std::vector<FeaturePair>& pairs,
                          const CellCover& cover, PairResults& out);

/** Exact, shared sources: one march per group from its source to all its targets, stopped
 *  when the last is accepted; a group of one pair marches it alone. Returns the marches. */
std::size_t marchSharedSources(const MarchContext& context, const std::vector<FeaturePair>& pairs,
                               const std::vector<SourceGroup>& groups, PairResults& out);

/** One march per pair from a to b; with `euclidean_guidance` in A* order (approximate) and
 *  without pruning. Returns the marches. */
std::size_t marchEachPair(const MarchContext& context, const std::vector<FeaturePair>& pairs,
                          bool euclidean_guidance, PairResults& out);

}  // namespace importance_kernels
}  // namespace medskel
