#include "medskel/app/run.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <new>
#include <set>
#include <sstream>

#include "medskel/app/progress.h"
#include "medskel/app/report.h"
#include "medskel/common/error.h"
#include "medskel/common/file_input.h"
#include "medskel/common/sha256.h"
#include "medskel/io/cloud_io.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/ply.h"
#include "medskel/io/skeleton_export.h"
#include "medskel/render/render.h"

namespace medskel {
namespace app {

namespace {

class Timer {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void printStage(const std::string& stage, double seconds, const std::string& detail) {
  std::printf("  %-22s %8.3f s%s%s\n", (stage + ":").c_str(), seconds, detail.empty() ? "" : "  ",
              detail.c_str());
  std::fflush(stdout);
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}
bool isDirectory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
std::string stemOf(const std::string& path) {
  std::string name =
      path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

// A JSON number, the shortest text that reads back exactly; JSON has no infinity or NaN, so
// those are written as null.
std::string num(double v) { return std::isfinite(v) ? shortestNumber(v) : "null"; }

std::string absolutePath(const std::string& path) {
  char* real = ::realpath(path.c_str(), nullptr);
  if (!real) return path;
  const std::string out = real;
  std::free(real);
  return out;
}

std::string inputSha256(const std::string& input) {
  return sha256Hex(readRegularFile(input, "mesh file"));
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

std::string readFirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

// Every file a run may leave in its output folder. A new run removes them all (and the
// temporary files of a killed run) before it writes, so a folder never mixes two runs.
const std::vector<std::string>& outputFiles() {
  static const std::vector<std::string> files = [] {
    std::vector<std::string> f = {"report.json",          "error.txt",
                                  "surface.ply",          "medial_points.ply",
                                  "surface_skeleton.ply", "curve_skeleton_mesh.ply",
                                  "curve_skeleton.ply",   "cloud.ply",
                                  "surface_skeleton.png", "medial_points.png",
                                  "curve_skeleton.png"};
    for (const auto& format : exportFormats())
      for (const auto& name : exportFiles(format)) f.push_back(name);
    return f;
  }();
  return files;
}

void clearOutputs(const std::string& dir) {
  if (!isDirectory(dir)) return;
  // report.json first: from here on nothing in the folder claims to be a complete run.
  for (const auto& name : outputFiles()) {
    const std::string path = dir + "/" + name;
    if (std::remove(path.c_str()) != 0 && errno != ENOENT)
      throw Error(path + ": cannot remove the previous run's file: " + std::strerror(errno));
  }
  if (DIR* d = ::opendir(dir.c_str())) {
    std::vector<std::string> stale;
    while (dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      for (const auto& out : outputFiles()) {
        const std::string prefix = out + ".tmp";
        if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
            std::isdigit(static_cast<unsigned char>(name[prefix.size()])))
          stale.push_back(dir + "/" + name);
      }
    }
    ::closedir(d);
    for (const auto& path : stale) std::remove(path.c_str());
  }
}

// The output folder of a batch input: its file stem, with anything but letters, digits and
// ". _ + -" replaced by '_', and '_' put before a name that starts with '.' or is empty, so no
// folder is "", "." or "..", hidden, or outside OUT_ROOT.
std::string folderNameOf(const std::string& input) {
  std::string name;
  for (unsigned char c : stemOf(input))
    name += std::isalnum(c) || c == '.' || c == '_' || c == '+' || c == '-' ? static_cast<char>(c)
                                                                            : '_';
  if (name.empty() || name[0] == '.') name = "_" + name;
  return name;
}

// Output folders of the batch items, in manifest order: the folder name, and for the second,
// third, ... input with the same name "-2", "-3", ... appended.
std::vector<std::string> batchFolders(const std::vector<BatchItem>& items) {
  std::vector<std::string> folders;
  std::set<std::string> used;
  for (const auto& item : items) {
    const std::string base = folderNameOf(item.input);
    std::string name = base;
    for (int k = 2; used.count(name); ++k) name = base + "-" + std::to_string(k);
    used.insert(name);
    folders.push_back(name);
  }
  return folders;
}

// The effective configuration of a run: every parameter and the exports; a batch re-run redoes
// an item whose hash differs from its report's.
std::string configSha256(const PipelineConfig& config, const std::vector<std::string>& exports) {
  std::string text = toYaml(config) + "exports:";
  for (const auto& e : exports) text += " " + e;
  return sha256Hex(text);
}

void makeDirectories(const std::string& dir) {
  std::string partial;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!partial.empty() && ::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
        throw Error(dir + ": cannot create directory: " + std::strerror(errno));
    }
    if (i < dir.size()) partial += dir[i];
  }
  if (!isDirectory(dir)) throw Error(dir + ": not a directory");
}

namespace {

// What the report records of the input: where it came from, what it is, what cleaning did.
void recordInput(RunReport& rep, const std::string& input, std::size_t input_bytes,
                 const std::string& input_sha256, const TriangleMesh& mesh,
                 const MeshCleaningReport& cleaning, const MeshStatistics& stats) {
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  RunReport::Input& ri = rep.input;
  ri.path = input;
  ri.absolute_path = absolutePath(input);
  ri.size_bytes = static_cast<long>(input_bytes);
  ri.sha256 = input_sha256;
  ri.bbox_min = lo;
  ri.bbox_max = hi;
  ri.file_vertices = static_cast<long>(cleaning.input_vertices);
  ri.file_faces = static_cast<long>(cleaning.input_faces);
  ri.vertices = stats.vertices;
  ri.faces = stats.faces;
  ri.components = stats.components;
  ri.boundary_edges = stats.boundary_edges;
  ri.nonmanifold_edges = stats.nonmanifold_edges;
  ri.nonmanifold_vertices = stats.nonmanifold_vertices;
  ri.euler_characteristic = stats.euler_characteristic;
  ri.genus = stats.genus;
  RunReport::Cleaning& rc = rep.cleaning;
  rc.triangulated_polygons = static_cast<long>(cleaning.triangulated_polygons);
  rc.merged_vertices = static_cast<long>(cleaning.merged_vertices);
  rc.flipped_edges = static_cast<long>(cleaning.flipped_edges);
  rc.collapsed_vertices = static_cast<long>(cleaning.collapsed_vertices);
  rc.dropped_degenerate_faces = static_cast<long>(cleaning.dropped_degenerate_faces);
  rc.dropped_duplicate_faces = static_cast<long>(cleaning.dropped_duplicate_faces);
  rc.dropped_unused_vertices = static_cast<long>(cleaning.dropped_unused_vertices);
  rc.flipped_faces = static_cast<long>(cleaning.flipped_faces);
}

// What the report records of the computation: the stages' figures, timings, output counts and
// the graph's branches.
void recordResult(RunReport& rep, const PipelineResult& r, PipelineStage last, long valid) {
  const bool curve = last == PipelineStage::CurveSkeleton;
  const CurveSkeleton& cs = r.curve_skeleton;
  {
    const auto& m = r.medial_stats;
    const auto& g = r.geodesic_stats;
    const auto& a = r.advection_stats;
    const auto& k = r.graph_stats;
    RunReport::Figures& f = rep.figures;
    f.points = static_cast<long>(m.points);
    f.valid = static_cast<long>(m.valid);
    f.mean_iterations = m.mean_iterations;
    f.hit_max_iterations = static_cast<long>(m.hit_max_iterations);
    f.denoised = static_cast<long>(m.denoised);
    f.shrunk_against_triangles = static_cast<long>(m.face_shrunk);
    f.fan_clamped = static_cast<long>(m.fan_clamped);
    f.warm_restarts = static_cast<long>(m.warm_restarts);
    f.certified_queries = static_cast<long>(m.certified_queries);
    f.scanned_queries = static_cast<long>(m.scanned_queries);
    f.scanned_shells = static_cast<long>(m.scanned_shells);
    f.shared_queries = static_cast<long>(m.shared_queries);
    f.tie_queries = static_cast<long>(m.tie_queries);
    f.empty_balls = m.empty;
    f.has_geodesic = last >= PipelineStage::Importance;
    f.geodesic_mode = r.geodesic_mode;
    f.anchor_spacing = r.anchor_spacing;
    f.unique_pairs = static_cast<long>(g.unique_pairs);
    f.marched = static_cast<long>(g.marched_pairs);
    f.mean_visited_vertices = g.mean_visited_vertices;
    f.unreachable = static_cast<long>(g.unreachable);
    f.pruning_fallbacks = static_cast<long>(g.pruning_fallbacks);
    f.tied = static_cast<long>(g.tied);
    f.has_curve = curve;
    f.advection_iterations = a.iterations;
    f.blocked = static_cast<long>(a.blocked);
    f.last_max_move = a.last_max_move;
    f.noise_points = static_cast<long>(a.noise_points);
    f.stop = a.stop == AdvectionStats::Stop::AllBlocked  ? "all blocked"
             : a.stop == AdvectionStats::Stop::Converged ? "converged"
                                                         : "max iterations";
    f.collapsed_edges = static_cast<long>(k.collapsed_edges);
    f.spurious_cycles_removed = k.spurious_cycles_removed;
    f.branches_pruned = k.branches_pruned;
    f.bursts_pruned = k.bursts_pruned;
    f.tip_nodes_trimmed = k.tip_nodes_trimmed;
    f.redundant_branches = k.redundant_branches;
  }
  for (const auto& t : r.timings)
    rep.stages.push_back({t.stage, t.detail, t.seconds, t.peak_rss_mib});
  RunReport::Outputs& ro = rep.outputs;
  ro.medial_points = static_cast<long>(r.medial->size());
  ro.valid_medial_points = valid;
  ro.has_surface_skeleton = last >= PipelineStage::SurfaceSkeleton;
  ro.surface_skeleton_vertices = static_cast<long>(r.surface_skeleton.mesh.vertices.size());
  ro.surface_skeleton_faces = static_cast<long>(r.surface_skeleton.mesh.faces.size());
  ro.has_graph = curve;
  ro.graph_nodes = static_cast<long>(cs.nodes.size());
  ro.graph_edges = static_cast<long>(cs.edges.size());
  ro.graph_components = cs.components();
  ro.graph_cycles = cs.cycles();
  rep.has_branches = curve;
  if (curve) {
    const SkeletonBranches branches = skeletonBranches(cs);
    rep.junctions = static_cast<long>(branches.junctions.size());
    for (const auto& b : branches.branches) {
      rep.total_length += b.length;
      rep.branches.push_back({b.nodes.front(), b.nodes.back(), static_cast<long>(b.nodes.size()),
                              b.length, b.mean_radius, b.closed});
    }
  }
}

}  // namespace

namespace {

// One item's run, step by step: load, compute, save, export and render, check, report.
class ItemRun {
 public:
  ItemRun(const std::string& input, const std::string& out_dir, const PipelineConfig& config,
          const RunSettings& settings)
      : input_(input),
        out_dir_(out_dir),
        config_(config),
        settings_(settings),
        last_(settings.last_stage),
        curve_(last_ == PipelineStage::CurveSkeleton),
        single_file_(!settings.medial_points_path.empty()),
        exports_(curve_ ? settings.exports : std::vector<std::string>()),
        tool_(settings.tool.c_str()),
        report_path_(single_file_ ? settings.report_path : out_dir + "/report.json"),
        progress_(settings.quiet) {
    if (single_file_ && report_path_.empty())
      throw Error("runItem: a single-file run needs a report path");
  }

  ReportSummary run() {
    load();
    compute();
    save();
    exportAndRender();
    check();
    return report();
  }

 private:
  void say(const std::string& stage, double s, const std::string& detail) const {
    if (!settings_.quiet) printStage(stage, s, detail);
  }
  void warn(const std::string& text) {
    std::fprintf(stderr, "%s: warning: %s: %s\n", tool_, input_.c_str(), text.c_str());
    warnings_.push_back(text);
  }

  // A mesh file becomes the Surface; a point cloud (.pcd, .xyz, .txt, a .ply without faces)
  // is read here and becomes a surface in compute().
  void load() {
    Timer t_load;
    is_cloud_ = isPointCloudFile(input_);
    std::string bytes;
    if (is_cloud_) {
      cloud_ = loadPointCloud(input_, &cloud_read_, &bytes);
      uses_given_normals_ = usesGivenNormals(cloud_, config_.params.cloud);
    } else {
      surface_ = Surface::create(loadSurfaceMesh(input_, &cleaning_, &bytes, config_.params.mesh));
    }
    input_bytes_ = bytes.size();
    input_sha256_ = sha256Hex(bytes);
    if (is_cloud_) {
      char text[160];
      std::snprintf(text, sizeof text, "%ld points, %ld non-finite dropped, normals %s",
                    cloud_read_.points_read, cloud_read_.non_finite_dropped,
                    !cloud_read_.normals_given ? "to estimate"
                    : uses_given_normals_      ? "given"
                                               : "given, left out (cloud.use_given_normals)");
      say("load", t_load.seconds(), text);
    } else {
      say("load", t_load.seconds(), cleaning_.toString());
    }
    for (const auto& w : is_cloud_ ? cloud_read_.warnings : cleaning_.warnings) warn(w);
  }

  void compute() {
    try {
      const auto on_stage = [&](const PipelineResult::Timing& t) {
        progress_.finish();
        say(t.stage, t.seconds, t.detail);
      };
      const auto on_progress = [&](const std::string& stage, double f) {
        progress_.update(stage, f);
      };
      if (is_cloud_) {
        // PCL's Poisson prints diagnostics on standard output, where the tools print their
        // stage lines: they are counted in report.json and said in one warning instead.
        setCapturePoissonOutput(true);
        cloud_run_ = runCloudPipeline(cloud_, config_.params, last_, on_stage, on_progress);
        r_ = std::move(cloud_run_.result);
        surface_ = Surface::create(std::move(cloud_run_.surface));
      } else {
        r_ = runPipeline(surface_, config_.params, last_, on_stage, on_progress);
      }
    } catch (const Error& e) {
      progress_.finish();
      throw Error(input_ + ": " + e.what());  // name the file the stage could not handle
    } catch (const std::bad_alloc&) {
      progress_.finish();
      throw Error(input_ + ": out of memory while computing the skeleton");
    }
    progress_.finish();
    stats_ = computeStatistics(surface_->mesh());
    for (const auto& w : r_.warnings) warn(w);
  }

  void save() {
    Timer t_save;
    const TriangleMesh& mesh = surface_->mesh();
    if (single_file_) {
      // Only this run's two files are touched: the report first, so none claims a complete run.
      for (const std::string& path : {report_path_, settings_.medial_points_path})
        if (std::remove(path.c_str()) != 0 && errno != ENOENT)
          throw Error(path + ": cannot remove the previous run's file: " + std::strerror(errno));
      saveMedialPoints(settings_.medial_points_path, *r_.medial, r_.origin);
      written_.push_back(settings_.medial_points_path);
      say("save", t_save.seconds(), settings_.medial_points_path);
      return;
    }
    // The folder is made only now: a run that fails before leaves nothing behind.
    makeDirectories(out_dir_);
    clearOutputs(out_dir_);
    saveMedialPoints(out_dir_ + "/medial_points.ply", *r_.medial, r_.origin);
    written_.push_back("medial_points.ply");
    if (last_ >= PipelineStage::SurfaceSkeleton) {
      saveSurfaceSkeleton(out_dir_ + "/surface_skeleton.ply", r_.surface_skeleton);
      written_.push_back("surface_skeleton.ply");
    }
    if (curve_) {
      saveSurfaceWithMapping(out_dir_ + "/surface.ply", mesh, &r_.curve_skeleton.vertex_to_node);
      saveSurfaceSkeleton(out_dir_ + "/curve_skeleton_mesh.ply", r_.collapsed);
      saveCurveSkeleton(out_dir_ + "/curve_skeleton.ply", r_.curve_skeleton);
      written_.insert(written_.end(),
                      {"surface.ply", "curve_skeleton_mesh.ply", "curve_skeleton.ply"});
      if (is_cloud_) {
        // Every input point with its normal (given, with the patches the repair turned, or the
        // surface's at its nearest vertex) and its skeleton node.
        if (!cloud_run_.turned_normals.empty())
          cloud_.normals = std::move(cloud_run_.turned_normals);
        if (!uses_given_normals_) {
          cloud_.normals.resize(cloud_.points.size());
          for (std::size_t i = 0; i < cloud_.points.size(); ++i) {
            const int v = cloud_run_.point_vertex[i];
            cloud_.normals[i] = v >= 0 ? mesh.normals[v] : Eigen::Vector3d::Zero();
          }
        }
        savePointCloud(out_dir_ + "/cloud.ply", cloud_, &cloud_run_.point_node);
        written_.push_back("cloud.ply");
      }
    }
    say("save", t_save.seconds(), out_dir_);
  }

  void exportAndRender() {
    if (!exports_.empty()) {
      Timer t_export;
      for (const auto& format : exports_) {
        const ExportResult e = exportOutputs(out_dir_, format);
        exported_.insert(exported_.end(), e.files.begin(), e.files.end());
        if (format == "swc") swc_cut_edges_ = e.swc_cut_edges;
      }
      if (!swc_cut_edges_.empty())
        warnings_.push_back(
            "curve_skeleton.swc: SWC holds trees; " + std::to_string(swc_cut_edges_.size()) +
            " edge(s) closing the graph's cycles are left out (listed in report.json)");
      say("export", t_export.seconds(), std::to_string(exported_.size()) + " file(s)");
    }
    if (!config_.render || !curve_) return;
    Timer t_render;
    try {
      pcl::PointCloud<MedialPoint> medial_world;  // world positions: pictures need no more
      if (!r_.origin.isZero()) {                  // than float
        medial_world = *r_.medial;
        for (auto& p : medial_world) p.getVector3fMap() += r_.origin.cast<float>();
      }
      pictures_ = renderPictures(out_dir_, surface_->mesh(), r_.surface_skeleton,
                                 r_.origin.isZero() ? *r_.medial : medial_world, r_.curve_skeleton);
    } catch (const Error& e) {
      warnings_.push_back(std::string("no pictures: ") + e.what());
      std::fprintf(stderr, "%s: warning: no pictures: %s\n", tool_, e.what());
    }
    render_seconds_ = t_render.seconds();
    say("render", render_seconds_, std::to_string(pictures_.size()) + " picture(s)");
  }

  // Plausibility of the result: the graph's cycles against the genus, the share of balls.
  void check() {
    const CurveSkeleton& cs = r_.curve_skeleton;
    if (curve_ && stats_.genus >= 0 && cs.cycles() != stats_.genus)
      warnings_.push_back("the curve skeleton has " + std::to_string(cs.cycles()) +
                          " cycle(s) but the surface has genus " + std::to_string(stats_.genus));
    for (const auto& p : *r_.medial) valid_ += p.isValid() ? 1 : 0;
    // Most vertices of a closed, outward-oriented mesh give a ball; many that do not point at
    // inverted normals, holes or a surface sampled far too coarsely.
    const long points = static_cast<long>(r_.medial->size());
    if (points > 0 && valid_ < 0.95 * points) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "%ld of %ld shrinking balls (%.1f%%) are invalid (no empty ball found)",
                    points - valid_, points, 100.0 * (points - valid_) / points);
      warn(text);
    }
  }

  void recordCloud(RunReport& rep) const {
    const CloudSurfaceReport& c = cloud_run_.cloud;
    RunReport::Cloud& k = rep.cloud;
    k.present = true;
    k.format = cloud_read_.format;
    k.points_read = cloud_read_.points_read;
    k.non_finite_dropped = cloud_read_.non_finite_dropped;
    k.normals_given = uses_given_normals_;
    k.points = c.points;
    k.after_voxel_grid = c.after_voxel_grid;
    k.outliers_proposed = c.outliers_proposed;
    k.outliers_removed = c.outliers_removed;
    k.without_normal = c.without_normal;
    k.normals_flipped = c.normals_flipped;
    k.given_normals_turned = c.given_normals_turned;
    k.given_normals_inverted = c.given_normals_inverted;
    k.orientation_parts = c.orientation_parts;
    k.normal_neighbours = c.normal_neighbours;
    k.surface = "poisson depth " + std::to_string(c.poisson_depth);
    if (c.poisson_cube_doublings > 0)
      k.surface += ", cube " + std::to_string(1 << c.poisson_cube_doublings) + "x (depth " +
                   std::to_string(c.poisson_depth + c.poisson_cube_doublings) + ")";
    if (c.shell_half_thickness > 0) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "shell %.4g x diagonal to each side of the points (%s: open)",
                    c.shell_half_thickness, k.surface.c_str());
      k.surface = text;
    }
    k.noise = c.noise;
    k.surface_vertices = c.surface_vertices;
    k.surface_faces = c.surface_faces;
    k.surface_components = c.surface_components;
    k.surface_genus = c.surface_genus;
    k.check_depth = c.check_depth;
    k.check_genus = c.check_genus;
    k.check_components = c.check_components;
    k.dropped_component_vertices = c.dropped_component_vertices;
    k.unsupported_part_vertices = c.unsupported_part_vertices;
    k.poisson_messages = c.poisson_messages;
    k.poisson_cube_doublings = c.poisson_cube_doublings;
    k.uncovered_fraction = c.uncovered_fraction;
    k.encloses_volume = c.encloses_volume;
    k.bridged_gaps = c.bridged_gaps;
    k.cut_loops = c.cut_loops;
    k.shell_half_thickness = c.shell_half_thickness;
    rep.input.file_vertices = cloud_read_.points_read;
    rep.input.file_faces = 0;
  }

  ReportSummary report() const {
    const CurveSkeleton& cs = r_.curve_skeleton;
    ReportSummary summary;
    summary.ok = true;
    summary.vertices = stats_.vertices;
    summary.faces = stats_.faces;
    summary.genus = stats_.genus;
    summary.medial_points = valid_;
    summary.graph_nodes = static_cast<long>(cs.nodes.size());
    summary.graph_cycles = cs.cycles();
    summary.seconds = total_.seconds();

    static const char* const stage_names[] = {"", "medial", "importance", "surface_skeleton",
                                              "curve_skeleton"};
    RunReport rep;
    rep.tool = settings_.tool;
    rep.version = settings_.version;
    rep.last_stage = stage_names[static_cast<int>(last_)];
    rep.command_line = settings_.command_line;
    recordInput(rep, input_, input_bytes_, input_sha256_, surface_->mesh(), cleaning_, stats_);
    if (is_cloud_) recordCloud(rep);
    forEachParameter(config_,
                     [&](const std::string& s, const std::string& k, const std::string& v) {
                       rep.parameters.push_back({s, k, v});
                     });
    rep.config_sha256 = configSha256(config_, exports_);
    recordResult(rep, r_, last_, valid_);
    rep.render_seconds = render_seconds_;
    RunReport::Outputs& ro = rep.outputs;
    ro.files = written_;
    for (const auto& p : pictures_) ro.pictures.push_back(p.substr(out_dir_.size() + 1));
    if (curve_) {
      rep.exported = exported_;
      rep.swc_cut_edges = swc_cut_edges_;
    }
    rep.warnings = warnings_;
    rep.total_seconds = summary.seconds;
    const std::string text = rep.toJson();
    writeFileAtomically(report_path_, [&](std::ostream& out) { out << text; });
    return summary;
  }

  const std::string& input_;
  const std::string& out_dir_;
  const PipelineConfig& config_;
  const RunSettings& settings_;
  const PipelineStage last_;
  const bool curve_, single_file_;
  const std::vector<std::string> exports_;
  const char* tool_;
  const std::string report_path_;
  Timer total_;
  ProgressReporter progress_;
  // load()
  bool is_cloud_ = false;
  bool uses_given_normals_ = false;  ///< a cloud's own normals are used (usesGivenNormals)
  PointSet cloud_;
  CloudReadReport cloud_read_;
  MeshCleaningReport cleaning_;
  Surface::ConstPtr surface_;
  std::size_t input_bytes_ = 0;
  std::string input_sha256_;
  // compute()
  PipelineResult r_;
  CloudPipelineResult cloud_run_;
  MeshStatistics stats_;
  // save() .. check()
  std::vector<std::string> warnings_, written_, exported_, pictures_;
  std::vector<std::pair<int, int>> swc_cut_edges_;
  double render_seconds_ = 0;
  long valid_ = 0;
};

}  // namespace

ReportSummary runItem(const std::string& input, const std::string& out_dir,
                      const PipelineConfig& config, const RunSettings& settings) {
  return ItemRun(input, out_dir, config, settings).run();
}

int runBatch(const std::string& source, const std::string& root, const PipelineConfig& base,
             const RunSettings& settings, const BatchSettings& batch) {
  const std::vector<std::string>& exports = settings.exports;
  std::vector<BatchItem> items =
      isDirectory(source) ? scanMeshDirectory(source) : loadBatchManifest(source);
  if (items.empty()) throw Error(source + ": no inputs");
  // Validate everything before any work: per-item overrides and output folder names.
  std::vector<PipelineConfig> configs;
  const std::vector<std::string> folders = batchFolders(items);
  for (const auto& item : items) {
    PipelineConfig c = base;
    for (const auto& o : item.overrides) {
      try {
        applyConfigOverride(c, o);
      } catch (const Error& e) {
        throw Error(source + ": item " + item.input + ": " + e.what());
      }
    }
    configs.push_back(c);
  }
  const int shard = batch.shard, shards = batch.shards;
  if (shards < 1 || shard < 1 || shard > shards)
    throw Error("runBatch: shard " + std::to_string(shard) + " of " + std::to_string(shards) +
                " does not exist");
  const bool force = batch.force, quiet = settings.quiet;
  makeDirectories(root);
  int failed = 0, ran = 0, skipped = 0;
  // summary.csv grows by one appended line per item handled (one write: shards may append to
  // the same file); a re-run appends again, so the last row of an input is its state.
  const std::string summary_path = root + "/summary.csv";
  if (!exists(summary_path))
    writeFileAtomically(summary_path, [&](std::ostream& out) {
      out << "input,folder,status,error,vertices,faces,genus,medial_points,graph_nodes,graph_"
             "cycles,seconds,note\n";
    });
  auto appendRow = [&](std::size_t i, const std::string& note) {
    const std::string dir = root + "/" + folders[i];
    const ReportSummary s = readReportSummary(dir + "/report.json");
    std::string status = "pending", error;
    if (s.ok)
      status = "ok";
    else if (exists(dir + "/error.txt")) {
      status = "failed";
      error = readFirstLine(dir + "/error.txt");
    }
    std::ostringstream row;
    row << csvField(items[i].input) << "," << csvField(folders[i]) << "," << status << ","
        << csvField(error) << ",";
    if (s.ok)
      row << s.vertices << "," << s.faces << "," << s.genus << "," << s.medial_points << ","
          << s.graph_nodes << "," << s.graph_cycles << "," << num(s.seconds);
    else
      row << ",,,,,,";
    row << "," << csvField(note) << "\n";
    const std::string text = row.str();
    const int fd = ::open(summary_path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0 || ::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size())) {
      if (fd >= 0) ::close(fd);
      throw Error(summary_path + ": cannot append: " + std::strerror(errno));
    }
    ::close(fd);
  };
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (static_cast<int>(i % shards) != shard - 1) continue;
    const std::string dir = root + "/" + folders[i];
    // Skip only a complete run of the same input bytes with the same configuration.
    std::string why;
    if (!force) {
      const ReportSummary previous = readReportSummary(dir + "/report.json");
      if (previous.ok) {
        std::string current_input;
        try {
          current_input = inputSha256(items[i].input);
        } catch (const Error&) {
        }
        if (previous.input_sha256 != current_input)
          why = "the input changed since its last run";
        else if (previous.config_sha256 != configSha256(configs[i], exports))
          why = "the configuration changed since its last run";
        else {
          ++skipped;
          if (!quiet)
            std::printf("== %s: complete and unchanged, skipped (--force redoes it)\n",
                        items[i].input.c_str());
          appendRow(i, "skipped: complete and unchanged");
          continue;
        }
      }
    }
    if (!quiet)
      std::printf("== %s -> %s%s\n", items[i].input.c_str(), dir.c_str(),
                  why.empty() ? "" : (" (" + why + ")").c_str());
    std::fflush(stdout);
    ++ran;
    try {
      // Nothing of an earlier run survives beside this one's outputs or its error.txt.
      clearOutputs(dir);
      runItem(items[i].input, dir, configs[i], settings);
    } catch (const std::exception& e) {
      ++failed;
      std::fprintf(stderr, "%s: error: %s\n", settings.tool.c_str(), e.what());
      try {
        makeDirectories(dir);
        clearOutputs(dir);
        writeFileAtomically(dir + "/error.txt",
                            [&](std::ostream& out) { out << e.what() << "\n"; });
      } catch (const std::exception&) {
      }
    }
    appendRow(i, why.empty() ? (force ? "redone (--force)" : "") : "redone: " + why);
  }
  std::printf(
      "batch: %d run, %d failed, %d skipped as complete and unchanged; summary in %s/summary.csv\n",
      ran, failed, skipped, root.c_str());
  return failed ? 1 : 0;
}

}  // namespace app
}  // namespace medskel
