#pragma once
#include <pcl/Vertices.h>
#include <pcl/common/io.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/search/search.h>

#include <memory>
#include <type_traits>

#include "medskel/common/geometry.h"
#include "medskel/common/kd_tree.h"
#include "medskel/common/parameters.h"
#include "medskel/common/point_types.h"
#include "medskel/common/surface.h"
#include "medskel/medial/shrinking_ball.h"

namespace medskel {

/** Counters of the last ShrinkingBallMedialAxis::compute(). */
struct ShrinkingBallStats {
  std::size_t points = 0;
  std::size_t valid = 0;
  std::size_t no_normal = 0;     ///< zero or non-finite normal
  std::size_t never_shrank = 0;  ///< the initial ball was already empty
  std::size_t denoised = 0;      ///< stopped by a separation-angle rule
  std::size_t below_min_radius = 0;
  std::size_t hit_max_iterations = 0;
  std::size_t warm_restarts = 0;  ///< warm starts redone from the initial radius (denoising)
  std::size_t certified_queries =
      0;  ///< nearest-sample queries answered by an earlier one's empty region
  std::size_t scanned_queries = 0;  ///< ... by a scan of the samples an earlier step collected
  std::size_t scanned_shells = 0;   ///< contact shells (f2) found among collected samples
  std::size_t shared_queries = 0;   ///< ... by a scan of samples an earlier ball collected
  std::size_t tie_queries = 0;      ///< scans whose float tie the tree decided (to the tie only)
  std::size_t contact_moved = 0;    ///< f2 replaced by a farther contact (contact tolerance)
  std::size_t face_shrunk = 0;      ///< balls shrunk further against a crossing triangle
  std::size_t fan_clamped = 0;      ///< radius cut to the distance of the faces around p
  /// With triangles: valid balls whose centre is at least kEmptyBallShare x radius from every
  /// point of every triangle (-1 without triangles).
  long empty = -1;
  double mean_iterations = 0.0;
};

/** A ball counts as empty of the surface when its centre is at least this share of its radius
 *  from every point of every triangle (ShrinkingBallStats::empty). */
constexpr double kEmptyBallShare = 0.97;

/** Surface-skeleton points by shrinking balls (Ma, Bae and Choi 2012), docs/algorithms.md
 * section 1.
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
 *  outside the shape) keeps shrinking against the closest point of the nearest such triangle,
 *  found exactly among all triangles (TriangleSizeClasses); triangles around p itself, and
 *  intrusions shallower than the contact tolerance, are ignored there. The faces around p
 *  then bound the radius: a ball tangent at p along the vertex normal dips into a face at
 *  angle theta to it by r (1 - cos theta), which no ball centred on that line avoids (a
 *  convex corner of a polyhedron touches no inscribed ball); where that is deeper than the
 *  contact tolerance, the radius becomes the centre's distance to those faces, so that every
 *  ball is empty of the whole surface. */
/** Parameters of the shrinking-ball stage, with their defaults (see config/default.yaml). */
struct ShrinkingBallParameters {
  double initial_radius = 0;  ///< initial ball radius; <= 0: the bounding-box diagonal
  int max_iterations = 30;    ///< cap of the shrinking loop per point, [1, 10000]
  double denoise_planar_deg =
      32;  ///< first shrink: reject spokes closer than this, [0, 180]; 0 = off
  double denoise_preserve_deg =
      20;                 ///< later shrinks: keep the previous ball below this, [0, 180]; 0 = off
  double min_radius = 0;  ///< smaller balls are invalid, >= 0
  double contact_tolerance = 0.01;  ///< f2 = the farthest sample within (1 + this) r, [0, 1]
  bool warm_start = true;           ///< Morton order, each ball from its predecessor's radius

  template <class V>
  static void describe(V&& v) {
    using P = ShrinkingBallParameters;
    v("initial_radius", &P::initial_radius, -kUnbounded, kUnbounded, false);
    v("max_iterations", &P::max_iterations, 1, 10000, false);
    v("denoise_planar_deg", &P::denoise_planar_deg, 0, 180, false);
    v("denoise_preserve_deg", &P::denoise_preserve_deg, 0, 180, false);
    v("min_radius", &P::min_radius, 0, kUnbounded, false);
    v("contact_tolerance", &P::contact_tolerance, 0, 1, false);
    v("warm_start", &P::warm_start, 0, 1, false);
  }
};

template <typename PointNT>
class ShrinkingBallMedialAxis : public pcl::PCLBase<PointNT> {
 public:
  using Ptr = std::shared_ptr<ShrinkingBallMedialAxis<PointNT>>;
  using ConstPtr = std::shared_ptr<const ShrinkingBallMedialAxis<PointNT>>;
  using PointCloudIn = pcl::PointCloud<PointNT>;
  using PointCloudOut = pcl::PointCloud<MedialPoint>;
  using SearchPtr = typename pcl::search::Search<PointNT>::Ptr;

  using Parameters = ShrinkingBallParameters;

  ShrinkingBallMedialAxis() { setParameters(Parameters()); }
  ~ShrinkingBallMedialAxis() override = default;

  /** Optional search method; by default the stage queries a FLANN kd-tree directly (faster). */
  void setSearchMethod(const SearchPtr& search) { search_ = search; }
  /** Optional triangles over the input points (indices into the input cloud). */
  void setInputPolygons(const std::shared_ptr<const std::vector<pcl::Vertices>>& polygons) {
    polygons_ = polygons;
    surface_faces_ = false;
  }
  SearchPtr getSearchMethod() const { return search_; }
  /** The input as one Surface: its vertices and normals as the input cloud, its triangles as
   *  the polygons (read from the surface's faces; setInputPolygons() afterwards replaces them,
   *  nullptr drops them). */
  void setSurface(const Surface::ConstPtr& surface) {
    if constexpr (std::is_same_v<PointNT, pcl::PointNormal>) {
      this->setInputCloud(surface->cloud());
    } else {
      auto converted = pcl::make_shared<PointCloudIn>();
      pcl::copyPointCloud(*surface->cloud(), *converted);
      this->setInputCloud(converted);
    }
    polygons_.reset();
    surface_faces_ = true;
    surface_ = surface;
  }

  /** All parameters at once (the pipeline's way); the setters below change one each. */
  void setParameters(const Parameters& p) {
    params_ = p;
    denoise_planar_angle_ = p.denoise_planar_deg * kDegree;
    denoise_preserve_angle_ = p.denoise_preserve_deg * kDegree;
  }
  const Parameters& getParameters() const { return params_; }

  void setInitialRadius(double r) { params_.initial_radius = r; }
  double getInitialRadius() const { return params_.initial_radius; }
  void setMaxIterations(int n) { params_.max_iterations = n; }
  int getMaxIterations() const { return params_.max_iterations; }
  void setDenoisePlanarAngle(double radians) {
    denoise_planar_angle_ = radians;
    params_.denoise_planar_deg = radians / kDegree;
  }
  double getDenoisePlanarAngle() const { return denoise_planar_angle_; }
  void setDenoisePreserveAngle(double radians) {
    denoise_preserve_angle_ = radians;
    params_.denoise_preserve_deg = radians / kDegree;
  }
  double getDenoisePreserveAngle() const { return denoise_preserve_angle_; }
  void setContactTolerance(double fraction) { params_.contact_tolerance = fraction; }
  double getContactTolerance() const { return params_.contact_tolerance; }
  /** Warm start [on]: points are visited in Morton order and each ball starts at 1.5 times the
   *  previous point's radius instead of the initial radius (grown while it is empty). */
  void setWarmStart(bool on) { params_.warm_start = on; }
  /** Shared collections [on]: a query near the end of a ball collects the samples out to a
   *  tenth of its radius beyond it, and later balls of its block whose balls lie inside scan
   *  them instead of searching the tree. A speed-up only: the balls are the same bit for bit
   *  (the tests compare); off, every such query searches the tree. */
  void setSharedCollection(bool on) { shared_collection_ = on; }
  bool getWarmStart() const { return params_.warm_start; }
  void setMinRadius(double r) { params_.min_radius = r; }
  double getMinRadius() const { return params_.min_radius; }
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
  enum Outcome : unsigned char { kValid, kNoNormal, kNeverShrank, kDenoised, kTooSmall, kMaxIter };
  /** One thread's query buffers. */
  struct Workspace {
    pcl::Indices nn = pcl::Indices(8), shell;
    std::vector<float> nn_d2 = std::vector<float>(8), shell_d2;
    PointNT query;
    /** Empty regions found by the queries of this block's recent balls: no sample other than
     *  (duplicates of) `p` lies closer than `radius` to `c`. The balls of one cross-section of a
     *  tube share their centre and radius, and their last query (the one that visits the whole
     *  ring) is then answered by a certificate of an earlier one. */
    struct Certificate {
      Eigen::Vector3d c, p;
      double radius;
    };
    static constexpr int kCertificates = 16;
    Certificate certificates[kCertificates];
    int certificate_count = 0, certificate_next = 0;
    std::size_t certified = 0;  // queries answered by a certificate
    /** The samples (other than p and its duplicates) within `reach` of `inside_c`, collected
     *  by one of this ball's queries: a later step of the same ball, whose ball lies inside,
     *  scans them instead of searching the tree (valid: they are all there). */
    std::vector<float> inside_xyz;
    std::vector<int> inside_ids;
    int inside_count = -1;  // -1: none collected for this ball
    /** ... and in slots cap - inside_outer .. cap - 1 those farther, within `outer_reach` of
     *  `inside_c`: the contact shell of the ball's end (see farthestContact). */
    int inside_outer = 0;
    double outer_reach = 0;
    /** Whether to collect out to the shell: the previous ball's shell was not found around its
     *  antipode (on a clean tube it is, and the wider collection would only overflow). */
    bool outer_wanted = false;
    Eigen::Vector3d inside_c = Eigen::Vector3d::Zero();
    double inside_reach = 0;
    /** Every sample (p's own and its duplicates too) within `shared_reach` of `shared_c`,
     *  collected by a query of an earlier ball of this block with room around its ball: a
     *  step of a later ball whose ball lies inside scans them (a tube's balls of neighbouring
     *  cross-sections lie inside one another's collection; their own query would visit the
     *  ring again). -1: none. */
    std::vector<float> shared_xyz;
    std::vector<int> shared_ids;
    int shared_count = -1;
    Eigen::Vector3d shared_c = Eigen::Vector3d::Zero();
    double shared_reach = 0;
    double share_room = 0;  // the room of the next shared collection, x r (0: none)
    /** The shared samples ordered by their distance from shared_c in kShells equal shells
     *  from shared_lo on: shell k holds slots shared_shell[k] .. shared_shell[k + 1] - 1. */
    static constexpr int kShells = 64;
    int shared_shell[kShells + 1] = {};
    double shared_lo = 0, shared_width = 0;
    std::vector<float> sort_xyz;
    std::vector<int> sort_ids, sort_shell;
    std::vector<double> sort_dist;
    std::size_t shared_scans = 0;  // queries answered by a scan of the shared samples
    std::size_t tie_queries = 0;   // ties of a scan the tree decided, searching to the tie
    std::size_t scanned = 0;       // queries answered by a scan of collected samples
    std::size_t shell_scans = 0;   // contact shells found among collected samples
  };
  /** One point's ball: centre c = p - r n, its contact sample, and how the shrinking ended. */
  struct Ball {
    double r = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int contact = -1;
    Outcome outcome = kMaxIter;
    int iterations = 0;
    bool warm_restarted = false;  // a warm start met a denoising rule and was redone
    bool face_shrunk = false;     // a triangle shrank the ball further
  };
  /** Distances are compared in double from float coordinates: this absorbs the float noise. */
  double tolerance() const { return 1e-6 * scale_; }
  /** A float distance near `radius` from a query at c is within this of the true one (10x
   *  the query point's rounding plus that of the squared sum). */
  static double floatMargin(const Eigen::Vector3d& c, double radius) {
    return 1e-6 * (c.norm() + radius);
  }
  /** Orders the shared samples by shells of distance from the collection's centre cf. */
  static void sortShared(Workspace& ws, const float* cf, double reach);
  /** How many of the ordered shared samples can lie nearer than `limit` to its centre. */
  static int sharedWithin(const Workspace& ws, double limit);
  /** Room a shared collection leaves around its ball at first, x the radius. */
  static constexpr double shareRoom() { return 0.1; }
  /** Most samples a shared collection holds (a band of a tube some rings wide). */
  int sharedCap() const {
    return std::max(2048, static_cast<int>(16.0 * std::sqrt(static_cast<double>(input_->size()))));
  }
  /** Most samples one query collects: a few times a tube's ring of contacts (~sqrt(N)). */
  int collectCap() const {
    return std::max(512, static_cast<int>(3.0 * std::sqrt(static_cast<double>(input_->size()))));
  }
  /** The k nearest samples to x by increasing distance (the kd-tree, or the user's search). */
  int knnAt(const Eigen::Vector3d& x, int k, pcl::Indices& idx, std::vector<float>& d2,
            PointNT& query) const;
  /** Shrinks point i's ball (at p, inward normal -nrm) against the samples, from the initial
   *  radius or, warm, from 1.5 x `hint` (the previous point's radius; 0 = none). */
  Ball shrinkAgainstSamples(int i, const Eigen::Vector3d& p, const Eigen::Vector3d& nrm,
                            double hint, bool warm_ok, Workspace& ws) const;
  /** Shrinks a sample-empty ball further while a triangle near its centre crosses it. */
  void shrinkAgainstTriangles(int i, const Eigen::Vector3d& p, const Eigen::Vector3d& nrm,
                              Ball& ball) const;
  /** With triangles: cuts the radius to the distance of the faces around p when they cross the
   *  ball deeper than the contact tolerance; returns whether the ball is empty of the surface
   *  (kEmptyBallShare). */
  bool boundByFan(int i, const Ball& ball, MedialPoint& result, bool& clamped) const;
  void tallyStats(const PointCloudOut& output, const std::vector<unsigned char>& outcome,
                  const std::vector<int>& iterations, const std::vector<char>& moved,
                  const std::vector<char>& face_shrunk, const std::vector<char>& warm_restarts,
                  const std::vector<char>& clamped, const std::vector<char>& empty);
  virtual void computeImpl(PointCloudOut& output);
  /** The contact f2 of point i's ball (centre c, stored as `result`): the sample farthest from p
   *  within `shell_r` of the centre, starting from q_idx. */
  int farthestContact(int i, const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                      const MedialPoint& result, double shell_r, int q_idx, Workspace& ws) const;

  SearchPtr search_;                      // set by the user: queries go through PCL
  std::shared_ptr<const KdTree3f> tree_;  // otherwise: FLANN directly
  std::shared_ptr<const std::vector<pcl::Vertices>> polygons_;
  bool surface_faces_ = false;  // the triangles are surface_'s faces (setSurface)
  std::shared_ptr<const TriangleSizeClasses>
      triangles_;              // by initCompute(), when triangles are set
  Surface::ConstPtr surface_;  // set by setSurface(): kept alive with its views
  Parameters params_;
  double denoise_planar_angle_ = 0, denoise_preserve_angle_ = 0;  // params_'s angles in radians
  unsigned threads_ = 0;
  double effective_initial_radius_ = 0.0;
  double scale_ = 0.0;
  ShrinkingBallStats stats_;
  bool shared_collection_ = true;
};

}  // namespace medskel

#ifdef MEDSKEL_NO_PRECOMPILE
#include "medskel/medial/impl/shrinking_ball_medial_axis.hpp"
#endif
