#pragma once
#include <pcl/PolygonMesh.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <memory>
#include <vector>

#include "medskel/common/parameters.h"
#include "medskel/common/point_types.h"
#include "medskel/common/surface.h"
#include "medskel/common/surface_skeleton_mesh.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** Constrained Laplacian smoothing of M_S (docs/algorithms.md section 3): `iterations` Jacobi
 * passes moving every vertex with importance < tau to the mean of its neighbours; vertices at or
 *  above tau are anchors. Returns how many vertices were free to move. */
std::size_t constrainedLaplacianSmoothing(SurfaceSkeletonMesh& ms, const MeshAdjacency& adjacency,
                                          double tau, int iterations);

/** Parameters of the surface-skeleton mesh stage, with their defaults. */
struct SurfaceSkeletonParameters {
  int smoothing_iterations = 3;       ///< constrained Laplacian passes, [0, 1000]; 0 = off
  double importance_threshold = 0.1;  ///< tau as a fraction of the largest rho, [0, 1]

  template <class V>
  static void describe(V&& v) {
    using P = SurfaceSkeletonParameters;
    v("smoothing_iterations", &P::smoothing_iterations, 0, 1000, false);
    v("importance_threshold", &P::importance_threshold, 0, 1, false);
  }
};

/** Builds M_S from the skeleton cloud (with importance) and the input surface it indexes.
 *  Parameters: smoothing iterations [3] (0 = off; the paper uses 2 to 5) and the importance
 *  threshold tau as a fraction of the largest rho [0.1]. An input vertex that no valid
 *  skeleton point references takes the point of its best neighbour and importance 0, so the
 *  smoothing pulls it between its neighbours. */
class SurfaceSkeletonReconstruction : public pcl::PCLBase<MedialPoint> {
 public:
  using Ptr = std::shared_ptr<SurfaceSkeletonReconstruction>;
  using ConstPtr = std::shared_ptr<const SurfaceSkeletonReconstruction>;

  void setSurface(const Surface::ConstPtr& surface) { surface_ = surface; }
  using Parameters = SurfaceSkeletonParameters;
  void setParameters(const Parameters& p) { params_ = p; }
  const Parameters& getParameters() const { return params_; }
  void setSmoothingIterations(int n) { params_.smoothing_iterations = n; }
  int getSmoothingIterations() const { return params_.smoothing_iterations; }
  void setImportanceThreshold(double fraction_of_max) {
    params_.importance_threshold = fraction_of_max;
  }
  double getImportanceThreshold() const { return params_.importance_threshold; }

  void reconstruct(SurfaceSkeletonMesh& output);
  void reconstruct(pcl::PolygonMesh& output);

  std::size_t filledVertices() const { return filled_; }
  std::size_t smoothedVertices() const { return smoothed_; }

 private:
  Surface::ConstPtr surface_;
  Parameters params_;
  std::size_t filled_ = 0, smoothed_ = 0;
};

}  // namespace medskel
