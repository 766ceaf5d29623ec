#pragma once
#include <functional>
#include <string>
#include <vector>

#include "medskel/cloud/cloud_surface.h"
#include "medskel/common/point_types.h"
#include "medskel/common/surface.h"
#include "medskel/common/triangle_mesh.h"
#include "medskel/curve_skeleton/curve_skeleton_advection.h"
#include "medskel/curve_skeleton/curve_skeleton_graph.h"
#include "medskel/geodesic/geodesic_importance.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/skeleton_io.h"  // saving and loading the outputs
#include "medskel/medial/shrinking_ball_medial_axis.h"
#include "medskel/surface_skeleton/surface_skeleton_reconstruction.h"

namespace medskel {

/** Every parameter of every stage: the stages' own Parameters structs (each field, default and
 *  range defined once, in its stage's header), plus the few the pipeline adds. */
struct PipelineParameters {
  /// Stage 1, and whether it also shrinks against the mesh's triangles (not only its vertices).
  struct Medial : ShrinkingBallParameters {
    bool triangles = true;
    template <class V>
    static void describe(V&& v) {
      ShrinkingBallParameters::describe(v);
      v("triangles", &Medial::triangles, 0, 1, false);
    }
  } medial;
  /// Stage 2, and when the exact stage hands over to anchors: if its estimated work (million
  /// visits) exceeds exact_max_mvisits, anchors at kAutoAnchorSpacing replace it, with a
  /// warning; 0 = never.
  struct Geodesic : GeodesicImportanceParameters {
    double exact_max_mvisits = 100;
    template <class V>
    static void describe(V&& v) {
      GeodesicImportanceParameters::describe(v);
      v("exact_max_mvisits", &Geodesic::exact_max_mvisits, 0, kUnbounded, false);
    }
  } geodesic;
  /// Stage 3.
  SurfaceSkeletonParameters surface;
  /// Stage 4: the advection and the graph.
  struct Curve : CurveSkeletonAdvectionParameters, CurveSkeletonGraphParameters {
    template <class V>
    static void describe(V&& v) {
      CurveSkeletonAdvectionParameters::describe(v);
      CurveSkeletonGraphParameters::describe(v);
    }
  } curve;
  /// Point clouds only: how the cloud becomes a closed surface.
  CloudParameters cloud;
  /// Mesh files: how loading cleans them (holes filled up to a size).
  MeshCleaningParameters mesh;
  int threads = 0;  ///< worker threads, 0 = all cores
};

/** Anchor spacing used for large meshes when anchor_spacing is 0. */
constexpr double kAutoAnchorSpacing = 0.02;

/** The anchor spacing the pipeline uses (0 = exact) for an exact-work estimate in visits. */
double effectiveAnchorSpacing(const PipelineParameters& params, double estimated_visits);

/** All outputs of the four stages, for one mesh. */
struct PipelineResult {
  std::vector<std::string> warnings;  ///< e.g. the automatic switch to anchors
  /// The stages run in a frame centred on the surface (frameOrigin(surface.vertices)). Zero
  /// unless the surface lies far from the world origin (localFrameOrigin() not zero); then it
  /// is that frame's origin and the medial cloud (single precision) is stored relative to it,
  /// world = point + origin. Every other result is in world coordinates.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  pcl::PointCloud<MedialPoint>::Ptr medial;    ///< stage 1+2: with importance, relative to origin
  std::shared_ptr<GeodesicTangents> tangents;  ///< stage 2
  SurfaceSkeletonMesh surface_skeleton;        ///< stage 3 (smoothed)
  SurfaceSkeletonMesh collapsed;               ///< stage 4: advected M_S
  CurveSkeleton curve_skeleton;                ///< stage 4: graph
  struct Timing {
    std::string stage;
    double seconds;
    std::string detail;
    double peak_rss_mib = 0;  ///< peak resident memory of the process after the stage
  };
  std::vector<Timing> timings;
  /// What each stage did, as numbers (report.json's "figures"): the stages' own statistics,
  /// and the mode the importance stage ran in: "exact", "anchors" (with anchor_spacing, a
  /// fraction of the diagonal) or "euclidean guidance".
  ShrinkingBallStats medial_stats;
  GeodesicImportanceStats geodesic_stats;
  std::string geodesic_mode;
  double anchor_spacing = 0;
  AdvectionStats advection_stats;
  CurveSkeletonGraphStats graph_stats;
};

enum class PipelineStage { Medial = 1, Importance = 2, SurfaceSkeleton = 3, CurveSkeleton = 4 };

/** Runs stages 1..`last` on a cleaned surface (closed, outward unit normals). `on_stage`
 *  (optional) is called after each stage with its timing. Throws medskel::Error. Every stage
 *  shares `surface` (no copy, unless frameOrigin(surface) is not zero: see PipelineResult::origin).
 */
PipelineResult runPipeline(
    const Surface::ConstPtr& surface, const PipelineParameters& params,
    PipelineStage last = PipelineStage::CurveSkeleton,
    const std::function<void(const PipelineResult::Timing&)>& on_stage = {},
    const std::function<void(const std::string& stage, double fraction)>& progress = {});

/** The same from a mesh, which must have unit vertex normals (it is copied into a Surface). */
PipelineResult runPipeline(
    const TriangleMesh& surface, const PipelineParameters& params,
    PipelineStage last = PipelineStage::CurveSkeleton,
    const std::function<void(const PipelineResult::Timing&)>& on_stage = {},
    const std::function<void(const std::string& stage, double fraction)>& progress = {});

/** A point cloud through the whole pipeline: its closed surface (reconstructCloudSurface), the
 *  stages on that surface, and each input point's skeleton node. */
struct CloudPipelineResult {
  TriangleMesh surface;      ///< the reconstructed surface the stages ran on (world coordinates)
  CloudSurfaceReport cloud;  ///< what the clean-up and the reconstruction did
  PipelineResult result;     ///< the stages' outputs; result.timings starts with the cloud steps
  /** Per input point: the curve-skeleton node of its nearest surface vertex (-1 when stage 4
   *  did not run). */
  std::vector<int> point_node;
  std::vector<int> point_vertex;  ///< per input point: its nearest surface vertex
  /** The given normals as used: with the patches cloud.repair_given_normals turned and the
   *  parts whose normals pointed into the surface turned (empty when none was turned, or the
   *  cloud has no normals). */
  std::vector<Eigen::Vector3d> turned_normals;
};

/** Runs the cloud steps, then stages 1..`last`. Throws medskel::Error (a cloud with fewer than
 *  kMinCloudPoints points or no extent, a failed reconstruction). */
CloudPipelineResult runCloudPipeline(
    const PointSet& cloud, const PipelineParameters& params,
    PipelineStage last = PipelineStage::CurveSkeleton,
    const std::function<void(const PipelineResult::Timing&)>& on_stage = {},
    const std::function<void(const std::string& stage, double fraction)>& progress = {});

/** The same from PCL clouds in memory (single precision; normals estimated for PointXYZ). */
CloudPipelineResult runCloudPipeline(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                     const PipelineParameters& params,
                                     PipelineStage last = PipelineStage::CurveSkeleton);
CloudPipelineResult runCloudPipeline(const pcl::PointCloud<pcl::PointNormal>& cloud,
                                     const PipelineParameters& params,
                                     PipelineStage last = PipelineStage::CurveSkeleton);

}  // namespace medskel
