#pragma once
#include <pcl/point_cloud.h>

#include <memory>

#include "medskel/common/parameters.h"
#include "medskel/common/point_types.h"
#include "medskel/common/progress.h"
#include "medskel/geodesic/geodesic_importance.h"
#include "medskel/surface_skeleton/surface_skeleton_reconstruction.h"

namespace medskel {

/** The advection direction at a skeleton point: -(t1 + t2), normalised (docs/algorithms.md section
 *  4: (t1 + t2)/2 points towards the nearest skeleton boundary; we move away from it). Zero
 *  when the tangents cancel (the point is on the curve skeleton already) or are missing. */
Eigen::Vector3f advectionDirection(const Eigen::Vector3f& t1, const Eigen::Vector3f& t2);

/** Closest point to p on the triangle fan of vertex v in `mesh` (faces `fan`). */
Eigen::Vector3d projectOntoFan(const Eigen::Vector3d& p, const TriangleMesh& mesh,
                               const int* fan_begin, const int* fan_end);

struct AdvectionStats {
  int iterations = 0;
  std::size_t blocked = 0;
  double last_max_move = 0;      ///< largest displacement in the last iteration
  std::size_t noise_points = 0;  ///< original points left out of the direction field as noise
  enum class Stop { AllBlocked, Converged, MaxIterations } stop = Stop::MaxIterations;
};

/** Parameters of the advection, with their defaults. */
struct CurveSkeletonAdvectionParameters {
  int max_iterations = 40;  ///< advection iterations at most, [0, 100000]
  double epsilon = 1e-5;    ///< a fan below this x scale^2 in area is collapsed, [0, 1]
  double thinness =
      0.1;  ///< ... as is one below this x the sum of its squared spokes, [0, 1]; 0 = off
  bool singular_only =
      true;  ///< block a collapsed vertex only where the direction field turns back
  int singular_neighbours = 8;  ///< ... judged among this many nearest original points, [2, 1000]
  double singular_cosine =
      0.0;  ///< ... two of which point against each other (dot below this), [-1, 1]
  double smoothing_weight = 0.1;  ///< Laplacian weight after each iteration, [0, 1]
  double tolerance = 1e-5;        ///< stop when no vertex moved more than this x scale, [0, 1]
  /// An original point below noise_importance x the largest rho AND below noise_ratio x the
  /// largest rho of the points whose feature point is a mesh neighbour of its own is the ball
  /// of a bump of surface noise: its direction does not steer the advection, [0, 1]; 0 = off.
  /// Off for meshes: on coarse ones most balls touch a neighbouring vertex (70% of hand.off's
  /// are below 0.1 x the largest rho) and are the only directions there are (leaving 39% out
  /// lost hand.off's wrist branch). A cloud's Poisson surface sets cloud.noise_ratio here.
  double noise_importance = 0.1;
  double noise_ratio = 0.0;  ///< ... see noise_importance, [0, 1]; 0 = off

  template <class V>
  static void describe(V&& v) {
    using P = CurveSkeletonAdvectionParameters;
    v("max_iterations", &P::max_iterations, 0, 100000, false);
    v("epsilon", &P::epsilon, 0, 1, false);
    v("thinness", &P::thinness, 0, 1, false);
    v("singular_only", &P::singular_only, 0, 1, false);
    v("singular_neighbours", &P::singular_neighbours, 2, 1000, false);
    v("singular_cosine", &P::singular_cosine, -1, 1, false);
    v("smoothing_weight", &P::smoothing_weight, 0, 1, false);
    v("tolerance", &P::tolerance, 0, 1, false);
    v("noise_importance", &P::noise_importance, 0, 1, false);
    v("noise_ratio", &P::noise_ratio, 0, 1, false);
  }
};

/** Curve skeleton by advecting the surface-skeleton mesh (Eqn 7 of the paper): every vertex
 *  moves by delta = half the mean length of its edges along the direction of its nearest
 *  ORIGINAL skeleton point (FLANN kd-tree over the stage-1 cloud), is projected back onto its
 *  triangle fan, in decreasing importance order, in place; one Laplacian pass (weight
 *  `smoothing_weight` towards the neighbours' mean) over the free vertices follows each
 *  iteration. A vertex whose fan area falls below epsilon * diagonal^2 (and below half its
 *  initial area, so that the folded rim of M_S is not mistaken for a collapsed fan) is blocked
 *  for good. A stronger Laplacian weight shrinks the branches' ends (measured on the ellipsoid:
 *  0.5 leaves 73% of the segment, 0.1 over 100%).
 *  Parameters [defaults]: max iterations [40], epsilon [1e-5], smoothing weight [0.1],
 *  convergence tolerance as a fraction of the diagonal [1e-5]. */
class CurveSkeletonAdvection {
 public:
  using Ptr = std::shared_ptr<CurveSkeletonAdvection>;
  using ConstPtr = std::shared_ptr<const CurveSkeletonAdvection>;

  void setSkeletonCloud(const pcl::PointCloud<MedialPoint>::ConstPtr& cloud,
                        const std::shared_ptr<const GeodesicTangents>& tangents) {
    cloud_ = cloud;
    tangents_ = tangents;
  }
  /** The input surface the feature points index; optional: where the tangents cancel (short
   *  straight geodesics at the skeleton's rim) the direction falls back to s - (f1 + f2)/2. */
  void setSurface(const Surface::ConstPtr& surface) { surface_ = surface; }
  using Parameters = CurveSkeletonAdvectionParameters;
  void setParameters(const Parameters& p) { params_ = p; }
  const Parameters& getParameters() const { return params_; }
  void setMaxIterations(int n) { params_.max_iterations = n; }
  int getMaxIterations() const { return params_.max_iterations; }
  void setEpsilon(double relative_area) { params_.epsilon = relative_area; }
  double getEpsilon() const { return params_.epsilon; }
  void setSmoothingWeight(double w) { params_.smoothing_weight = w; }
  double getSmoothingWeight() const { return params_.smoothing_weight; }
  void setConvergenceTolerance(double fraction_of_scale) { params_.tolerance = fraction_of_scale; }
  /** A fan also counts as collapsed when its area is below `ratio` times the sum of its squared
   *  spoke lengths (0.43 for a regular fan, 0 on a line); 0 = off. */
  void setThinness(double ratio) { params_.thinness = ratio; }
  /** Block on area only where the direction field is singular: among the `neighbours` original
   *  points nearest to the vertex, two point against each other (dot below `cosine`). Off: the
   *  paper's area rule alone. */
  void setBlockOnlyWhereSingular(bool on, int neighbours = 8, double cosine = 0.0) {
    params_.singular_only = on;
    params_.singular_neighbours = neighbours;
    params_.singular_cosine = cosine;
  }
  /** Length scale for epsilon and the tolerance; <= 0 [default]: the bounding-box diagonal of
   *  the surface given to setSurface(), or of M_S without one. */
  void setScale(double s) { scale_ = s; }

  void setProgressCallback(ProgressCallback progress) { progress_ = std::move(progress); }

  /** Advects `mesh` (M_S) in place into the collapsed curve-skeleton mesh: begin(), then step()
   *  until done(). */
  void extract(SurfaceSkeletonMesh& mesh);

  /** One iteration at a time (the same result as extract()): begin() checks the inputs and
   *  prepares `mesh`, which must stay alive and untouched between steps; each step() advects
   *  every free vertex once, blocks the collapsed ones, smooths, and returns how many it blocked;
   *  done() is true once every vertex is blocked, no vertex moved more than the tolerance, or
   *  max_iterations steps ran. getStats() is current after every step. */
  void begin(SurfaceSkeletonMesh& mesh);
  std::size_t step();
  bool done() const;

  const AdvectionStats& getStats() const { return stats_; }

 private:
  pcl::PointCloud<MedialPoint>::ConstPtr cloud_;
  std::shared_ptr<const GeodesicTangents> tangents_;
  Surface::ConstPtr surface_;
  ProgressCallback progress_;
  Parameters params_;
  double scale_ = 0;
  struct Run;
  std::shared_ptr<Run> run_;  // between begin() and the last step
  AdvectionStats stats_;
};

}  // namespace medskel
