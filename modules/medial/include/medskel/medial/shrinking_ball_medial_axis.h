#pragma once
#include "medskel/common/kd_tree.h"
#include "medskel/common/geometry.h"
#include "medskel/common/point_types.h"

#include <pcl/Vertices.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/search/search.h>

#include <memory>

namespace medskel {

/** Counters of the last ShrinkingBallMedialAxis::compute(). */
struct ShrinkingBallStats {
  std::size_t points = 0;
  std::size_t valid = 0;
  std::size_t no_normal = 0;       ///< zero or non-finite normal
  std::size_t never_shrank = 0;    ///< the initial ball was already empty
  std::size_t denoised = 0;        ///< stopped by a separation-angle rule
  std::size_t below_min_radius = 0;
  std::size_t hit_max_iterations = 0;
  std::size_t warm_restarts = 0;   ///< warm starts redone from the initial radius (denoising)
  std::size_t contact_moved = 0;   ///< f2 replaced by a farther contact (contact tolerance)
  std::size_t face_shrunk = 0;     ///< balls shrunk further against a crossing triangle
  double mean_iterations = 0.0;
};

/** Surface-skeleton points by shrinking balls (Ma, Bae and Choi 2012), docs/algorithms.md section 1.
 *
 *  Input: a cloud with consistent OUTWARD unit normals (a mesh's vertex normals). For every
 *  input point p (or every index of setIndices) a ball tangent at p is shrunk until no other
 *  sample lies strictly inside it; the output point is its centre, with radius, f1 = index of p
 *  and f2 = index of the second contact. A point that yields no ball is MedialPoint::invalid(p)
 *  (NaN position, f2 = -1) and the output cloud has is_dense = false.
 *
 *  Parameters (defaults in brackets):
 *  - initial radius [<= 0: the bounding-box diagonal of the input]: larger than any thickness;
 *  - max iterations [30]: cap of the shrinking loop;
 *  - denoise planar angle [32 degrees]: at the first shrink, a candidate ball whose spokes
 *    p-c, q-c are closer than this is rejected (p lies on a flat region facing nothing);
 *  - denoise preserve angle [20 degrees]: later, a candidate whose spokes are closer than this
 *    and whose radius exceeds |p - q| stops the shrinking at the previous ball (noise balls);
 *  - min radius [0]: balls smaller than this are marked invalid;
 *  - contact tolerance [0.01]: once the ball is final, f2 is the sample FARTHEST from p among
 *    those within (1 + tolerance) * r of the centre. A ball can touch a whole circle of samples
 *    (a tube's cross-section); then a tiny normal error decides which one stopped the shrinking,
 *    and the farthest contact is the one whose geodesic measures the skeleton's importance.
 *    0 keeps the sample that stopped the shrinking;
 *  - number of threads [0 = OpenMP default]. The result does not depend on it.
 *
 *  With the mesh's triangles (setInputPolygons), a ball that is empty of samples but crosses a
 *  triangle (a thin part sampled more coarsely than its thickness: the centre would land
 *  outside the shape) keeps shrinking against the closest point of that triangle; triangles
 *  around p itself, and intrusions shallower than the contact tolerance, are ignored. */
template <typename PointNT>
class ShrinkingBallMedialAxis : public pcl::PCLBase<PointNT> {
public:
  using Ptr = std::shared_ptr<ShrinkingBallMedialAxis<PointNT>>;
  using ConstPtr = std::shared_ptr<const ShrinkingBallMedialAxis<PointNT>>;
  using PointCloudIn = pcl::PointCloud<PointNT>;
  using PointCloudOut = pcl::PointCloud<MedialPoint>;
  using SearchPtr = typename pcl::search::Search<PointNT>::Ptr;

  ShrinkingBallMedialAxis() = default;
  ~ShrinkingBallMedialAxis() override = default;

  /** Optional search method; by default the stage queries a FLANN kd-tree directly (faster). */
  void setSearchMethod(const SearchPtr& search) { search_ = search; }
  /** Optional triangles over the input points (indices into the input cloud). */
  void setInputPolygons(const std::shared_ptr<const std::vector<pcl::Vertices>>& polygons) { polygons_ = polygons; }
  SearchPtr getSearchMethod() const { return search_; }

  void setInitialRadius(double r) { initial_radius_ = r; }
  double getInitialRadius() const { return initial_radius_; }
  void setMaxIterations(int n) { max_iterations_ = n; }
  int getMaxIterations() const { return max_iterations_; }
  void setDenoisePlanarAngle(double radians) { denoise_planar_angle_ = radians; }
  double getDenoisePlanarAngle() const { return denoise_planar_angle_; }
  void setDenoisePreserveAngle(double radians) { denoise_preserve_angle_ = radians; }
  double getDenoisePreserveAngle() const { return denoise_preserve_angle_; }
  void setContactTolerance(double fraction) { contact_tolerance_ = fraction; }
  double getContactTolerance() const { return contact_tolerance_; }
  /** Warm start [on]: points are visited in Morton order and each ball starts at 1.5 times the
   *  previous point's radius instead of the initial radius (grown while it is empty). */
  void setWarmStart(bool on) { warm_start_ = on; }
  bool getWarmStart() const { return warm_start_; }
  void setMinRadius(double r) { min_radius_ = r; }
  double getMinRadius() const { return min_radius_; }
  void setNumberOfThreads(unsigned n) { threads_ = n; }
  unsigned getNumberOfThreads() const { return threads_; }

  /** Fills `output` with one MedialPoint per input point (per index). Throws medskel::Error
   *  when the stage cannot run (no input, bad parameters). */
  void compute(PointCloudOut& output);

  const ShrinkingBallStats& getStats() const { return stats_; }

protected:
  using pcl::PCLBase<PointNT>::input_;
  using pcl::PCLBase<PointNT>::indices_;
  bool initCompute();

private:
  virtual void computeImpl(PointCloudOut& output);

  SearchPtr search_;                        // set by the user: queries go through PCL
  std::shared_ptr<const KdTree3f> tree_;    // otherwise: FLANN directly
  std::shared_ptr<const std::vector<pcl::Vertices>> polygons_;
  std::vector<int> face_offsets_, vertex_faces_;  // CSR vertex -> polygons, built in initCompute
  double initial_radius_ = 0.0;
  int max_iterations_ = 30;
  double denoise_planar_angle_ = 32.0 * kPi / 180.0;
  double denoise_preserve_angle_ = 20.0 * kPi / 180.0;
  double min_radius_ = 0.0;
  double contact_tolerance_ = 0.01;
  unsigned threads_ = 0;
  bool warm_start_ = true;
  double effective_initial_radius_ = 0.0;
  double scale_ = 0.0;
  ShrinkingBallStats stats_;
};

}  // namespace medskel

#ifdef MEDSKEL_NO_PRECOMPILE
#include "medskel/medial/impl/shrinking_ball_medial_axis.hpp"
#endif
