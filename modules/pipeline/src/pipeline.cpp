#include "medskel/pipeline/pipeline.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/medial/shrinking_ball_medial_axis.h"

namespace medskel {

namespace {
class Clock {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// A cloud's noise estimate (x diagonal) for its stage line, two significant digits.
std::string noiseText(double noise) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", noise);
  return text;
}
}  // namespace

double effectiveAnchorSpacing(const PipelineParameters& P, double estimated_visits) {
  if (P.geodesic.anchor_spacing > 0 || P.geodesic.exact_max_mvisits <= 0 ||
      estimated_visits <= P.geodesic.exact_max_mvisits * 1e6)
    return P.geodesic.anchor_spacing;
  return kAutoAnchorSpacing;
}

PipelineResult runPipeline(const TriangleMesh& surface, const PipelineParameters& P,
                           PipelineStage last,
                           const std::function<void(const PipelineResult::Timing&)>& on_stage,
                           const std::function<void(const std::string&, double)>& progress) {
  if (surface.normals.size() != surface.vertices.size())
    throw Error("runPipeline: the surface has no vertex normals");
  return runPipeline(Surface::create(surface), P, last, on_stage, progress);
}

PipelineResult runPipeline(const Surface::ConstPtr& input, const PipelineParameters& P,
                           PipelineStage last,
                           const std::function<void(const PipelineResult::Timing&)>& on_stage,
                           const std::function<void(const std::string&, double)>& progress) {
  if (!input) throw Error("runPipeline: no surface");
  PipelineResult R;
  // The stages compute in a frame centred on the surface: far from the world origin their
  // float32 positions would lose digits (a unit sphere at x = 1e7 lost 144 of its 642 vertices
  // to rounding), and a frame whose origin moves with the shape (frameOrigin) gives a
  // translated copy the same numbers, so the same skeleton.
  bool far = false;
  const Eigen::Vector3d frame = frameOrigin(input->vertices(), &far);
  const bool translated = !frame.isZero();
  // Only far from the origin does the float medial cloud stay in the frame (PipelineResult).
  if (far) R.origin = frame;
  Surface::ConstPtr surface = input;
  if (translated) {
    TriangleMesh local = input->mesh();
    for (auto& v : local.vertices) v -= frame;
    surface = Surface::create(std::move(local));
  }
  // Every result goes back to world coordinates (double: exact), the medial cloud too unless
  // it is kept relative to R.origin.
  auto finish = [&]() -> PipelineResult& {
    if (translated) {
      for (auto* points :
           {&R.surface_skeleton.mesh.vertices, &R.collapsed.mesh.vertices, &R.curve_skeleton.nodes})
        for (auto& p : *points) p += frame;
      if (R.origin.isZero() && R.medial)
        for (auto& m : *R.medial)
          m.getVector3fMap() = (m.getVector3fMap().cast<double>() + frame).cast<float>();
    }
    return R;
  };
  auto done = [&](const std::string& stage, const Clock& c, const std::string& detail) {
    struct rusage usage;
    ::getrusage(RUSAGE_SELF, &usage);
    R.timings.push_back({stage, c.seconds(), detail, usage.ru_maxrss / 1024.0});
    if (on_stage) on_stage(R.timings.back());
  };
  {
    Clock c;
    ShrinkingBallMedialAxis<pcl::PointNormal> sb;
    sb.setParameters(P.medial);
    sb.setNumberOfThreads(static_cast<unsigned>(std::max(0, P.threads)));
    sb.setSurface(surface);
    if (!P.medial.triangles) sb.setInputPolygons(nullptr);
    R.medial = pcl::make_shared<pcl::PointCloud<MedialPoint>>();
    sb.compute(*R.medial);
    R.medial_stats = sb.getStats();
    done("shrinking balls", c,
         std::to_string(sb.getStats().valid) + " of " + std::to_string(sb.getStats().points) +
             " valid, " + std::to_string(sb.getStats().face_shrunk) + " shrunk against triangles");
  }
  if (last == PipelineStage::Medial) return finish();
  {
    Clock c;
    GeodesicImportance gi;
    gi.setInputCloud(R.medial);
    gi.setSurface(surface);
    gi.setParameters(P.geodesic);
    const double estimate =
        P.geodesic.anchor_spacing > 0 ? 0 : estimateExactVisits(surface->mesh(), *R.medial);
    const double spacing = effectiveAnchorSpacing(P, estimate);
    if (spacing != P.geodesic.anchor_spacing) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "geodesic: the exact stage would visit about %.0f million vertices (> "
                    "exact_max_mvisits %g): "
                    "approximate anchors at %g of the diagonal instead "
                    "(geodesic.exact_max_mvisits=0 keeps it exact)",
                    estimate / 1e6, P.geodesic.exact_max_mvisits, spacing);
      R.warnings.push_back(text);
    }
    gi.setAnchorSpacing(spacing);
    R.anchor_spacing = spacing;
    R.geodesic_mode = spacing > 0                     ? "anchors"
                      : P.geodesic.euclidean_guidance ? "euclidean guidance"
                                                      : "exact";
    gi.setNumberOfThreads(static_cast<unsigned>(std::max(0, P.threads)));
    if (progress) gi.setProgressCallback([&](double f) { progress("geodesic importance", f); });
    R.tangents = std::make_shared<GeodesicTangents>();
    gi.compute(*R.medial, *R.tangents);    // in place: no second cloud while the marches run
    surface->release<FastMarchingMesh>();  // no later stage marches: its tables go now
    const auto& s = R.geodesic_stats = gi.getStats();
    done("geodesic importance", c,
         std::to_string(s.marched_pairs) + " of " + std::to_string(s.unique_pairs) +
             " pairs marched, " + std::to_string(static_cast<long>(s.mean_visited_vertices)) +
             " vertices per march");
  }
  if (last == PipelineStage::Importance) return finish();
  {
    Clock c;
    SurfaceSkeletonReconstruction rec;
    rec.setInputCloud(R.medial);
    rec.setSurface(surface);
    rec.setParameters(P.surface);
    rec.reconstruct(R.surface_skeleton);
    done("surface skeleton", c, std::to_string(rec.smoothedVertices()) + " vertices smoothed");
  }
  if (last == PipelineStage::SurfaceSkeleton) return finish();
  {
    Clock c;
    CurveSkeletonAdvection adv;
    adv.setSkeletonCloud(R.medial, R.tangents);
    adv.setSurface(surface);
    adv.setParameters(P.curve);  // scale: the surface's diagonal, the class's default
    if (progress) adv.setProgressCallback([&](double f) { progress("advection", f); });
    R.collapsed = R.surface_skeleton;
    adv.extract(R.collapsed);
    R.advection_stats = adv.getStats();
    done("advection", c,
         std::to_string(adv.getStats().iterations) + " iterations, " +
             std::to_string(adv.getStats().blocked) + " blocked, " +
             std::to_string(adv.getStats().noise_points) + " noise balls left out");
  }
  {
    Clock c;
    CurveSkeletonGraph graph;
    graph.setParameters(P.curve);
    graph.setSurface(surface);
    graph.extract(R.collapsed.mesh, R.curve_skeleton);
    R.graph_stats = graph.getStats();
    done("skeleton graph", c,
         std::to_string(R.curve_skeleton.nodes.size()) + " nodes, " +
             std::to_string(R.curve_skeleton.cycles()) + " cycles");
  }
  return finish();
}

CloudPipelineResult runCloudPipeline(
    const PointSet& cloud, const PipelineParameters& P, PipelineStage last,
    const std::function<void(const PipelineResult::Timing&)>& on_stage,
    const std::function<void(const std::string&, double)>& progress) {
  CloudPipelineResult out;
  out.surface = reconstructCloudSurface(cloud, P.cloud, &out.cloud, P.threads, "point cloud",
                                        &out.turned_normals, &out.point_vertex);
  const std::vector<Eigen::Vector3d>& given_normals =
      out.turned_normals.empty() ? cloud.normals : out.turned_normals;
  const CloudSurfaceReport& c = out.cloud;
  struct rusage usage;
  ::getrusage(RUSAGE_SELF, &usage);
  const double rss = usage.ru_maxrss / 1024.0;
  std::vector<PipelineResult::Timing> cloud_steps = {
      {"cloud clean-up", c.seconds_cleanup,
       std::to_string(c.points) + " points, " + std::to_string(c.after_voxel_grid) +
           " after the voxel grid, " + std::to_string(c.outliers_removed) +
           " outliers removed (of " + std::to_string(c.outliers_proposed) + " proposed), noise " +
           noiseText(c.noise) + " x diagonal",
       rss},
      {"cloud normals", c.seconds_normals,
       c.normals_estimated
           ? "estimated from " + std::to_string(c.normal_neighbours) + " neighbours, " +
                 std::to_string(c.normals_flipped) + " flipped, " +
                 std::to_string(c.orientation_parts) + " part(s)"
           : "given" +
                 (c.given_normals_turned > 0
                      ? ", " + std::to_string(c.given_normals_turned) + " turned"
                      : std::string()) +
                 (c.given_normals_inverted > 0
                      ? ", " + std::to_string(c.given_normals_inverted) + " inverted"
                      : std::string()),
       rss},
      {"surface reconstruction", c.seconds_surface,
       std::to_string(c.surface_vertices) + " vertices, genus " + std::to_string(c.surface_genus) +
           (c.poisson_cube_doublings > 0
                ? ", Poisson's cube doubled " + std::to_string(c.poisson_cube_doublings) + "x"
                : std::string()) +
           (c.shell_half_thickness > 0 ? ", a shell round the points (Poisson's stayed open)"
                                       : std::string()),
       rss}};
  if (on_stage)
    for (const auto& t : cloud_steps) on_stage(t);
  PipelineParameters surface_params = P;  // a scan's surface: its noise balls do not steer
  if (P.cloud.noise_ratio > 0) surface_params.curve.noise_ratio = P.cloud.noise_ratio;
  out.result = runPipeline(Surface::create(out.surface), surface_params, last, on_stage, progress);
  // Not on a shell round an open sheet's points (open_shell_cells): the points lie inside it,
  // not on it, so their sides and gaps tell nothing of its graph's loops and ends.
  if (!out.result.curve_skeleton.nodes.empty() && out.cloud.shell_half_thickness == 0 &&
      (P.cloud.bridge_gap > 0 || P.cloud.fused_loop_share > 0)) {
    const auto t0 = std::chrono::steady_clock::now();
    CurveSkeleton& g = out.result.curve_skeleton;
    const CloudPointTree point_tree(cloud.points);  // one tree for both steps
    // Fused loops first, so that no join across a gap in the points (closing a loop by
    // design) is taken for one. The loops' side: from the points' own normals where the
    // cloud has them, else from the surface's at each point's nearest vertex (the estimated
    // normals' signs err on sheets thinner than the spacing; the surface is oriented as a
    // whole).
    if (P.cloud.fused_loop_share > 0 && g.cycles() > 0) {
      if (out.point_vertex.size() != cloud.points.size())
        out.point_vertex = nearestVertices(out.surface, cloud.points);
      std::vector<Eigen::Vector3d> surface_normals;
      const bool given = usesGivenNormals(cloud, P.cloud);
      if (!given) {
        surface_normals.reserve(cloud.points.size());
        for (int v : out.point_vertex)
          surface_normals.push_back(v >= 0 ? out.surface.normals[v] : Eigen::Vector3d::Zero());
      }
      out.cloud.cut_loops =
          cutFusedLoops(g, cloud.points, given ? given_normals : surface_normals,
                        P.cloud.fused_loop_share, P.curve.tip_containment,
                        P.curve.min_branch_length * boundingBoxDiagonal(out.surface.vertices),
                        P.curve.branch_radius_factor, P.threads, &point_tree);
    }
    out.cloud.bridged_gaps = bridgeCutEnds(
        g, out.surface, cloud.points, P.cloud.bridge_gap,
        P.curve.node_spacing * boundingBoxDiagonal(out.surface.vertices), P.threads, &point_tree);
    ::getrusage(RUSAGE_SELF, &usage);
    out.result.timings.push_back(
        {"cut ends", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
         std::to_string(out.cloud.bridged_gaps) + " joined across gaps in the points, " +
             std::to_string(out.cloud.cut_loops) + " loops cut outside them, " +
             std::to_string(g.cycles()) + " cycles",
         usage.ru_maxrss / 1024.0});
    if (on_stage) on_stage(out.result.timings.back());
  }
  out.result.timings.insert(out.result.timings.begin(), cloud_steps.begin(), cloud_steps.end());
  for (const auto& w : c.warnings) out.result.warnings.insert(out.result.warnings.begin(), w);
  out.point_node.assign(cloud.points.size(), -1);
  if (out.point_vertex.size() != cloud.points.size())
    out.point_vertex = nearestVertices(out.surface, cloud.points);
  const auto& map = out.result.curve_skeleton.vertex_to_node;
  if (map.size() == out.surface.vertices.size())
    for (std::size_t i = 0; i < out.point_vertex.size(); ++i)
      if (out.point_vertex[i] >= 0) out.point_node[i] = map[out.point_vertex[i]];
  return out;
}

namespace {
template <class PointT>
PointSet toPointSet(const pcl::PointCloud<PointT>& cloud, bool normals) {
  PointSet s;
  for (const auto& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    s.points.emplace_back(p.x, p.y, p.z);
    if constexpr (std::is_same_v<PointT, pcl::PointNormal>)
      if (normals) s.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  }
  if (normals) {
    bool ok = s.normals.size() == s.points.size();
    for (auto& n : s.normals) {
      if (!n.allFinite() || !(n.norm() > 1e-12))
        ok = false;
      else
        n.normalize();
    }
    if (!ok) s.normals.clear();
  }
  return s;
}
}  // namespace

CloudPipelineResult runCloudPipeline(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                     const PipelineParameters& P, PipelineStage last) {
  return runCloudPipeline(toPointSet(cloud, false), P, last);
}

CloudPipelineResult runCloudPipeline(const pcl::PointCloud<pcl::PointNormal>& cloud,
                                     const PipelineParameters& P, PipelineStage last) {
  return runCloudPipeline(toPointSet(cloud, true), P, last);
}

}  // namespace medskel
