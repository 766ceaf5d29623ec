#pragma once
#include "medskel/common/point_types.h"
#include "medskel/common/progress.h"
#include "medskel/geodesic/geodesic_importance.h"
#include "medskel/surface_skeleton/surface_skeleton_reconstruction.h"

#include <pcl/point_cloud.h>

#include <memory>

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
  double last_max_move = 0;  ///< largest displacement in the last iteration
  enum class Stop { AllBlocked, Converged, MaxIterations } stop = Stop::MaxIterations;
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
  void setSurface(const std::shared_ptr<const TriangleMesh>& surface) { surface_ = surface; }
  void setMaxIterations(int n) { max_iterations_ = n; }
  int getMaxIterations() const { return max_iterations_; }
  void setEpsilon(double relative_area) { epsilon_ = relative_area; }
  double getEpsilon() const { return epsilon_; }
  void setSmoothingWeight(double w) { smoothing_weight_ = w; }
  double getSmoothingWeight() const { return smoothing_weight_; }
  void setConvergenceTolerance(double fraction_of_diagonal) { tolerance_ = fraction_of_diagonal; }
  /** Block on area only where the direction field is singular: among the `neighbours` original
   *  points nearest to the vertex, two point against each other (dot < -0.2). Off: the paper's
   *  area rule alone. */
  /** A fan also counts as collapsed when its area is below `ratio` times the sum of its squared
   *  spoke lengths (0.43 for a regular fan, 0 on a line); 0 = off. */
  void setThinness(double ratio) { thinness_ = ratio; }
  void setBlockOnlyWhereSingular(bool on, int neighbours = 8, float cosine = 0.0f) {
    singular_only_ = on;
    singular_neighbours_ = neighbours;
    singular_cosine_ = cosine;
  }
  /** Length scale for epsilon and the tolerance; <= 0: the bounding-box diagonal of M_S. */
  void setScale(double s) { scale_ = s; }

  void setProgressCallback(ProgressCallback progress) { progress_ = std::move(progress); }

  /** Advects `mesh` (M_S) in place into the collapsed curve-skeleton mesh. */
  void extract(SurfaceSkeletonMesh& mesh);

  const AdvectionStats& getStats() const { return stats_; }

private:
  pcl::PointCloud<MedialPoint>::ConstPtr cloud_;
  std::shared_ptr<const GeodesicTangents> tangents_;
  std::shared_ptr<const TriangleMesh> surface_;
  ProgressCallback progress_;
  int max_iterations_ = 40;
  double epsilon_ = 1e-5, smoothing_weight_ = 0.1, tolerance_ = 1e-5, scale_ = 0;
  bool singular_only_ = true;
  int singular_neighbours_ = 8;
  double thinness_ = 0.1;
  float singular_cosine_ = 0.0f;
  AdvectionStats stats_;
};

}  // namespace medskel
