#pragma once
#include "medskel/common/point_types.h"
#include "medskel/common/surface_skeleton_mesh.h"
#include "medskel/common/triangle_mesh.h"

#include <pcl/PolygonMesh.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <memory>
#include <vector>

namespace medskel {


/** Constrained Laplacian smoothing of M_S (docs/algorithms.md section 3): `iterations` Jacobi passes
 *  moving every vertex with importance < tau to the mean of its neighbours; vertices at or
 *  above tau are anchors. Returns how many vertices were free to move. */
std::size_t constrainedLaplacianSmoothing(SurfaceSkeletonMesh& ms, const MeshAdjacency& adjacency,
                                          double tau, int iterations);

/** Builds M_S from the skeleton cloud (with importance) and the input surface it indexes.
 *  Parameters: smoothing iterations [3] (0 = off; the paper uses 2 to 5) and the importance
 *  threshold tau as a fraction of the largest rho [0.1]. An input vertex that no valid
 *  skeleton point references takes the point of its best neighbour and importance 0, so the
 *  smoothing pulls it between its neighbours. */
class SurfaceSkeletonReconstruction : public pcl::PCLBase<MedialPoint> {
public:
  using Ptr = std::shared_ptr<SurfaceSkeletonReconstruction>;
  using ConstPtr = std::shared_ptr<const SurfaceSkeletonReconstruction>;

  void setSurface(const std::shared_ptr<const TriangleMesh>& surface) { surface_ = surface; }
  void setSmoothingIterations(int n) { smoothing_iterations_ = n; }
  int getSmoothingIterations() const { return smoothing_iterations_; }
  void setImportanceThreshold(double fraction_of_max) { tau_fraction_ = fraction_of_max; }
  double getImportanceThreshold() const { return tau_fraction_; }

  void reconstruct(SurfaceSkeletonMesh& output);
  void reconstruct(pcl::PolygonMesh& output);

  std::size_t filledVertices() const { return filled_; }
  std::size_t smoothedVertices() const { return smoothed_; }

private:
  std::shared_ptr<const TriangleMesh> surface_;
  int smoothing_iterations_ = 3;
  double tau_fraction_ = 0.1;
  std::size_t filled_ = 0, smoothed_ = 0;
};

}  // namespace medskel
