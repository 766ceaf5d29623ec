#pragma once
// The report of one run (report.json) as a type: runItem() fills it and writes toJson(); the
// batch driver reads previous runs back with fromJson(); a test round-trips it.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "medskel/common/curve_skeleton.h"

namespace medskel {
namespace app {

struct RunReport {
  std::string tool, version, status = "ok";
  std::string last_stage;  ///< medial, importance, surface_skeleton or curve_skeleton
  std::vector<std::string> command_line;

  struct Input {
    std::string path, absolute_path, sha256;
    long size_bytes = 0;
    Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
    long file_vertices = 0, file_faces = 0, vertices = 0, faces = 0;
    long components = 0, boundary_edges = 0, nonmanifold_edges = 0, nonmanifold_vertices = 0;
    long euler_characteristic = 0, genus = -1;
  } input;

  struct Cleaning {
    long triangulated_polygons = 0, merged_vertices = 0, flipped_edges = 0, collapsed_vertices = 0;
    long dropped_degenerate_faces = 0, dropped_duplicate_faces = 0, dropped_unused_vertices = 0;
    long flipped_faces = 0;
  } cleaning;

  /// Point-cloud inputs only: what was read, cleaned, estimated and reconstructed.
  struct Cloud {
    bool present = false;
    std::string format;
    long points_read = 0, non_finite_dropped = 0, points = 0, after_voxel_grid = 0;
    long outliers_proposed = 0, outliers_removed = 0, without_normal = 0, normals_flipped = 0;
    long given_normals_turned = 0, given_normals_inverted = 0;
    bool normals_given = false, encloses_volume = true;
    int orientation_parts = 0;
    int normal_neighbours = 0;  ///< k of the estimated normals (0: given)
    std::string surface;        ///< how the surface was made, e.g. "poisson depth 7"
    long surface_vertices = 0, surface_faces = 0, dropped_component_vertices = 0;
    long unsupported_part_vertices = 0;  ///< in surface parts far from the points
    long poisson_messages = 0;           ///< lines PCL's Poisson printed (captured)
    long poisson_cube_doublings = 0;     ///< Poisson's cube doubled: the surface reached it
    long surface_components = 0, surface_genus = -1;
    double uncovered_fraction = 0;
    long bridged_gaps = 0;  ///< cut ends the graph joined across gaps in the points
    long cut_loops = 0;     ///< graph loops cut where they pass outside the points
    /// An open surface replaced by a shell round the points: its half-thickness, x diagonal
    /// (0: no shell; cloud.open_shell_cells).
    double shell_half_thickness = 0;
    double noise = 0;  ///< the noise estimate, x diagonal (sets the Poisson depth)
    long check_depth = 0, check_genus = -1, check_components = 0;  ///< cloud.genus_check's surface
  } cloud;
  /// Every parameter in effect: (section, key, value as text: a number, true/false, or a list
  /// "[a, b]" of words).
  struct Parameter {
    std::string section, key, value;
  };
  std::vector<Parameter> parameters;
  std::string config_sha256;

  struct Figures {
    long points = 0, valid = 0;
    double mean_iterations = 0;
    long hit_max_iterations = 0, denoised = 0, shrunk_against_triangles = 0;
    long fan_clamped = 0;        ///< radii bound by the faces around their own vertex
    long warm_restarts = 0;      ///< warm starts redone cold (the preserve rule met on a warm run)
    long certified_queries = 0;  ///< sample queries answered by an earlier query's empty region
    long scanned_queries = 0;    ///< ... by a scan of the samples an earlier step collected
    long scanned_shells = 0;     ///< contact shells found among collected samples
    long shared_queries = 0;     ///< ... by a scan of samples an earlier ball collected
    long tie_queries = 0;        ///< scans whose float tie the tree decided
    long empty_balls = -1;       ///< valid balls empty of every triangle; -1: not measured
    bool has_geodesic = false;
    std::string geodesic_mode;
    double anchor_spacing = 0, mean_visited_vertices = 0;
    long unique_pairs = 0, marched = 0, unreachable = 0, pruning_fallbacks = 0;
    long tied = 0;  ///< skeleton points joined to their feature points by two shortest paths
    bool has_curve = false;  ///< advection and graph
    long advection_iterations = 0, blocked = 0;
    double last_max_move = 0;
    long noise_points = 0;
    std::string stop;
    long collapsed_edges = 0, spurious_cycles_removed = 0, branches_pruned = 0, bursts_pruned = 0,
         tip_nodes_trimmed = 0, redundant_branches = 0;
  } figures;

  struct Stage {
    std::string name, detail;
    double seconds = 0, peak_rss_mib = 0;
  };
  std::vector<Stage> stages;
  double render_seconds = 0;

  struct Outputs {
    std::vector<std::string> files, pictures;
    long medial_points = 0, valid_medial_points = 0;
    bool has_surface_skeleton = false;
    long surface_skeleton_vertices = 0, surface_skeleton_faces = 0;
    bool has_graph = false;
    long graph_nodes = 0, graph_edges = 0, graph_components = 0, graph_cycles = 0;
  } outputs;

  struct Branch {
    long from = 0, to = 0, nodes = 0;
    double length = 0, mean_radius = 0;
    bool closed = false;
  };
  bool has_branches = false;  ///< branches and exports (curve skeleton runs)
  long junctions = 0;
  double total_length = 0;
  std::vector<Branch> branches;
  std::vector<std::string> exported;
  std::vector<std::pair<int, int>> swc_cut_edges;

  std::vector<std::string> warnings;
  double total_seconds = 0;

  /** report.json's text: UTF-8 safe strings, shortest round-trip numbers, null for non-finite. */
  std::string toJson() const;
  /** Parses a report.json text; throws medskel::Error naming `origin` when it is not one. */
  static RunReport fromJson(const std::string& text, const std::string& origin);
};

/** A JSON string of `s`: control characters escaped, bytes that are not UTF-8 as U+FFFD. */
std::string jsonString(const std::string& s);

/** The numbers of a finished run a batch needs, read back from its report.json. */
struct ReportSummary {
  bool ok = false;
  long vertices = 0, faces = 0;
  int genus = -1;
  long medial_points = 0, graph_nodes = 0;
  int graph_cycles = 0;
  double seconds = 0;
  std::string input_sha256;   ///< content hash of the input the run read
  std::string config_sha256;  ///< hash of the effective configuration (and exports) it ran with
};
/** Reads `path` (a report.json); ok = false if it is missing, unreadable or not ok. */
ReportSummary readReportSummary(const std::string& path);

}  // namespace app
}  // namespace medskel
