#pragma once
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "medskel/common/parameters.h"
#include "medskel/common/point_types.h"
#include "medskel/common/progress.h"
#include "medskel/common/triangle_mesh.h"
#include "medskel/geodesic/fast_marching.h"

namespace medskel {

/** The end tangents of each skeleton point's shortest geodesic (stage 4 needs them): t1 at f1
 *  and t2 at f2, unit, tangent to the surface, both pointing INTO the path (away from their
 *  feature point). (t1 + t2)/2 then points towards the nearest skeleton boundary, so the
 *  advection direction is -(t1 + t2). Zero vectors for points without a geodesic. */
struct GeodesicTangents {
  std::vector<Eigen::Vector3f> t1, t2;
  /** Per point, 1 where its feature points are joined by two shortest geodesics from opposite
   *  sides (see GeodesicPath::tied): the point lies on the curve skeleton, and t1, t2 are those
   *  of one of the paths. Empty: no point is known to be tied. */
  std::vector<std::uint8_t> tied;
};

struct GeodesicImportanceStats {
  std::size_t points = 0, valid = 0;
  std::size_t unique_pairs = 0;       ///< distinct feature pairs ((a,b) and (b,a) once)
  std::size_t marched_pairs = 0;      ///< marches run (one per pair, or one per anchor cell)
  std::size_t traced = 0;             ///< paths traced across faces to the source
  std::size_t tied = 0;               ///< points whose feature points two shortest paths join
  std::size_t unreachable = 0;        ///< feature points in different components
  double mean_visited_vertices = 0;   ///< vertices accepted per pair (all its marches)
  std::size_t pruning_fallbacks = 0;  ///< pruned marches that missed the target and were redone
};

/** Parameters of the importance stage, with their defaults. */
struct GeodesicImportanceParameters {
  bool euclidean_guidance = false;  ///< A* order: fewer visits, rho up to ~6% longer (approximate)
  bool pruning = true;              ///< exact speed-up: the edge-path bound prunes the march
  bool shared_sources = true;       ///< exact speed-up: pairs from one vertex share one march
  double anchor_spacing =
      0;  ///< approximate: one march per cell of this x diagonal, [0, 0.5]; 0 = exact

  template <class V>
  static void describe(V&& v) {
    using P = GeodesicImportanceParameters;
    v("euclidean_guidance", &P::euclidean_guidance, 0, 1, false);
    v("pruning", &P::pruning, 0, 1, false);
    v("shared_sources", &P::shared_sources, 0, 1, false);
    v("anchor_spacing", &P::anchor_spacing, 0, 0.5, false);
  }
};

/** Importance rho of every surface-skeleton point (docs/algorithms.md section 2): the geodesic
 *  length on the input mesh between its feature points f1 and f2, by fast marching from one
 *  and tracing back from the other, with the path's end tangents.
 *
 *  Exact by default: each march runs in distance order and stops as soon as the other feature
 *  point is accepted; each unordered pair is marched once; marches run in parallel over pairs
 *  with one reusable workspace per thread. With pruning (default on), the shortest path along
 *  mesh edges (A* on the edge graph, cheap) first gives an upper bound U (fast marching never
 *  exceeds an edge path), then the exact march skips every vertex whose distance plus
 *  Euclidean distance to the target exceeds U plus four edge lengths: such vertices lie off
 *  every path that short, so rho is unchanged (tests compare it with unpruned marches bit for
 *  bit). Euclidean guidance alone
 *  (A* order for the answer itself) is an option that visits fewer vertices but can change rho
 *  slightly (measured in test_geodesic). */
class GeodesicImportance : public pcl::PCLBase<MedialPoint> {
 public:
  using Ptr = std::shared_ptr<GeodesicImportance>;
  using ConstPtr = std::shared_ptr<const GeodesicImportance>;
  using PointCloud = pcl::PointCloud<MedialPoint>;

  /** The surface the feature points index (its vertices, with unit normals); its fast-marching
   *  tables are built on the first compute() and kept by the surface for later ones. */
  void setSurface(const Surface::ConstPtr& surface) { surface_ = surface; }
  const Surface::ConstPtr& getSurface() const { return surface_; }
  using Parameters = GeodesicImportanceParameters;
  void setParameters(const Parameters& p) { params_ = p; }
  const Parameters& getParameters() const { return params_; }
  void setEuclideanGuidance(bool on) { params_.euclidean_guidance = on; }
  bool getEuclideanGuidance() const { return params_.euclidean_guidance; }
  void setNumberOfThreads(unsigned n) { threads_ = n; }
  unsigned getNumberOfThreads() const { return threads_; }
  void setPruning(bool on) { params_.pruning = on; }
  /** Approximation, off by default (0): the pairs whose first vertex lies in one cell of size
   *  `fraction` x diagonal share one march from a vertex s of the cell to all their second
   *  vertices b, which carries each geodesic's direction t at s; rho(a, b) = T_s(b) - t.(a - s)
   *  (the first variation of its length). Error measured in test_geodesic. */
  void setAnchorSpacing(double fraction) { params_.anchor_spacing = fraction; }
  double getAnchorSpacing() const { return params_.anchor_spacing; }
  bool getPruning() const { return params_.pruning; }
  /** Shared sources [on] (exact mode): the pairs that start at the same vertex (each pair
   *  starts at its smaller vertex index) share one march, stopped when the last is accepted and
   *  pruned by the largest of their edge-path bounds; a vertex with one pair marches it alone.
   *  rho is the same, bit for bit, as without sharing. */
  void setSharedSources(bool on) { params_.shared_sources = on; }
  bool getSharedSources() const { return params_.shared_sources; }
  void setProgressCallback(ProgressCallback progress) { progress_ = std::move(progress); }

  /** output = input with importance filled (points without a geodesic keep 0 and are marked
   *  invalid); tangents sized like output. `output` may be the input cloud itself (filled in
   *  place: the pipeline's way, one cloud fewer in memory). Throws medskel::Error if it cannot
   *  run. */
  void compute(PointCloud& output, GeodesicTangents& tangents);

  const GeodesicImportanceStats& getStats() const { return stats_; }

 private:
  Surface::ConstPtr surface_;
  Parameters params_;
  unsigned threads_ = 0;
  ProgressCallback progress_;
  GeodesicImportanceStats stats_;
};

/** Estimated vertex visits of the exact importance stage (GeodesicImportance without anchors): over
 * the distinct feature pairs, pi |f1 - f2|^2 over the mean surface area per vertex (the disc a
 * pruned march covers, at least; tubes' geodesics are longer), each at most the vertex count. */
double estimateExactVisits(const TriangleMesh& surface, const pcl::PointCloud<MedialPoint>& medial);

}  // namespace medskel
