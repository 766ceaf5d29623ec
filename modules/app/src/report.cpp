#include "medskel/app/report.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "medskel/common/error.h"
#include "medskel/common/file_input.h"
#include "medskel/io/skeleton_export.h"

namespace medskel {
namespace app {

std::string jsonString(const std::string& s) {
  std::ostringstream o;
  o << '"';
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c == '"' || c == '\\')
        o << '\\' << c;
      else if (c == '\n')
        o << "\\n";
      else if (c < 0x20 || c == 0x7f)
        o << "\\u" << std::hex << std::setw(4) << std::setfill('0') << int(c) << std::dec;
      else
        o << c;
      ++i;
      continue;
    }
    // Length of a well-formed UTF-8 sequence starting here, or 0.
    int len = c >= 0xC2 && c <= 0xDF   ? 2
              : c >= 0xE0 && c <= 0xEF ? 3
              : c >= 0xF0 && c <= 0xF4 ? 4
                                       : 0;
    if (len && i + len <= n) {
      const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
      bool ok = (c1 & 0xC0) == 0x80;
      if (c == 0xE0) ok = ok && c1 >= 0xA0;  // overlong
      if (c == 0xED) ok = ok && c1 < 0xA0;   // surrogates
      if (c == 0xF0) ok = ok && c1 >= 0x90;  // overlong
      if (c == 0xF4) ok = ok && c1 < 0x90;   // beyond U+10FFFF
      for (int k = 2; k < len; ++k)
        ok = ok && (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
      if (!ok) len = 0;
    } else {
      len = 0;
    }
    if (len) {
      o.write(s.data() + i, len);
      i += len;
    } else {
      o << "\\ufffd";
      ++i;
    }
  }
  o << '"';
  return o.str();
}

namespace {

// A JSON number, the shortest text that reads back exactly; JSON has no infinity or NaN, so
// those are written as null.
std::string num(double v) { return std::isfinite(v) ? shortestNumber(v) : "null"; }
std::string vec(const Eigen::Vector3d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}
template <class List, class Each>
std::string list(const List& items, Each each, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + each(items[i]);
  return out;
}
std::string strings(const std::vector<std::string>& v) { return list(v, jsonString); }

// The words of a list value "[a, b]".
std::vector<std::string> words(const std::string& v) {
  std::vector<std::string> out;
  std::string word;
  for (char c : v.substr(1)) {
    if (c == ',' || c == ']') {
      if (!word.empty()) out.push_back(word);
      word.clear();
    } else if (c != ' ') {
      word += c;
    }
  }
  return out;
}

}  // namespace

std::string RunReport::toJson() const {
  std::ostringstream o;
  const Input& in = input;
  const Cleaning& c = cleaning;
  const Figures& f = figures;
  o << "{\n  \"tool\": " << jsonString(tool) << ",\n  \"version\": " << jsonString(version)
    << ",\n  \"status\": " << jsonString(status)
    << ",\n  \"last_stage\": " << jsonString(last_stage) << ",\n";
  o << "  \"command_line\": [" << strings(command_line) << "],\n";
  o << "  \"input\": {\"path\": " << jsonString(in.path)
    << ", \"absolute_path\": " << jsonString(in.absolute_path)
    << ", \"size_bytes\": " << in.size_bytes << ", \"sha256\": " << jsonString(in.sha256)
    << ", \"bounding_box\": {\"min\": " << vec(in.bbox_min) << ", \"max\": " << vec(in.bbox_max)
    << "}"
    << ", \"file_vertices\": " << in.file_vertices << ", \"file_faces\": " << in.file_faces
    << ", \"vertices\": " << in.vertices << ", \"faces\": " << in.faces
    << ", \"components\": " << in.components << ", \"boundary_edges\": " << in.boundary_edges
    << ", \"nonmanifold_edges\": " << in.nonmanifold_edges
    << ", \"nonmanifold_vertices\": " << in.nonmanifold_vertices
    << ", \"euler_characteristic\": " << in.euler_characteristic << ", \"genus\": " << in.genus
    << "},\n";
  o << "  \"cleaning\": {\"triangulated_polygons\": " << c.triangulated_polygons
    << ", \"merged_vertices\": " << c.merged_vertices << ", \"flipped_edges\": " << c.flipped_edges
    << ", \"collapsed_vertices\": " << c.collapsed_vertices
    << ", \"dropped_degenerate_faces\": " << c.dropped_degenerate_faces
    << ", \"dropped_duplicate_faces\": " << c.dropped_duplicate_faces
    << ", \"dropped_unused_vertices\": " << c.dropped_unused_vertices
    << ", \"flipped_faces\": " << c.flipped_faces << "},\n";
  if (cloud.present) {
    const Cloud& k = cloud;
    o << "  \"cloud\": {\"format\": " << jsonString(k.format)
      << ", \"points_read\": " << k.points_read
      << ", \"non_finite_dropped\": " << k.non_finite_dropped << ", \"points\": " << k.points
      << ", \"after_voxel_grid\": " << k.after_voxel_grid
      << ", \"outliers_proposed\": " << k.outliers_proposed
      << ", \"outliers_removed\": " << k.outliers_removed
      << ", \"normals\": " << jsonString(k.normals_given ? "given" : "estimated")
      << ", \"normal_neighbours\": " << k.normal_neighbours
      << ", \"without_normal\": " << k.without_normal
      << ", \"normals_flipped\": " << k.normals_flipped
      << ", \"given_normals_turned\": " << k.given_normals_turned
      << ", \"given_normals_inverted\": " << k.given_normals_inverted
      << ", \"orientation_parts\": " << k.orientation_parts << ", \"noise\": " << num(k.noise)
      << ", \"surface\": " << jsonString(k.surface)
      << ", \"surface_vertices\": " << k.surface_vertices
      << ", \"surface_faces\": " << k.surface_faces
      << ", \"surface_components\": " << k.surface_components
      << ", \"surface_genus\": " << k.surface_genus;
    if (k.check_depth > 0)
      o << ", \"genus_check\": {\"depth\": " << k.check_depth << ", \"genus\": " << k.check_genus
        << ", \"components\": " << k.check_components << "}";
    o << ", \"dropped_component_vertices\": " << k.dropped_component_vertices
      << ", \"unsupported_part_vertices\": " << k.unsupported_part_vertices
      << ", \"poisson_messages\": " << k.poisson_messages
      << ", \"poisson_cube_doublings\": " << k.poisson_cube_doublings
      << ", \"uncovered_fraction\": " << num(k.uncovered_fraction)
      << ", \"encloses_volume\": " << (k.encloses_volume ? "true" : "false")
      << ", \"shell_half_thickness\": " << num(k.shell_half_thickness)
      << ", \"bridged_gaps\": " << k.bridged_gaps << ", \"cut_loops\": " << k.cut_loops << "},\n";
  }
  o << "  \"parameters\": {";
  std::string section;
  for (const Parameter& p : parameters) {
    if (p.section != section) {
      o << (section.empty() ? "" : "}, ") << jsonString(p.section) << ": {";
      section = p.section;
    } else {
      o << ", ";
    }
    o << jsonString(p.key) << ": ";
    if (!p.value.empty() && p.value[0] == '[')
      o << "[" << strings(words(p.value)) << "]";
    else if (p.value == "true" || p.value == "false")
      o << p.value;
    else
      o << num(std::stod(p.value));
  }
  o << (section.empty() ? "}" : "}}") << ",\n  \"config_sha256\": " << jsonString(config_sha256)
    << ",\n";
  o << "  \"figures\": {\"medial\": {\"points\": " << f.points << ", \"valid\": " << f.valid
    << ", \"invalid\": " << f.points - f.valid
    << ", \"mean_iterations\": " << num(f.mean_iterations)
    << ", \"hit_max_iterations\": " << f.hit_max_iterations << ", \"denoised\": " << f.denoised
    << ", \"shrunk_against_triangles\": " << f.shrunk_against_triangles
    << ", \"radius_bound_by_own_faces\": " << f.fan_clamped
    << ", \"warm_restarts\": " << f.warm_restarts
    << ", \"certified_queries\": " << f.certified_queries
    << ", \"scanned_queries\": " << f.scanned_queries
    << ", \"scanned_shells\": " << f.scanned_shells << ", \"shared_queries\": " << f.shared_queries
    << ", \"tie_queries\": " << f.tie_queries;
  // The share of valid balls empty of every triangle (centre >= 0.97 r from each); null when
  // the stage ran without triangles.
  o << ", \"empty_ball_share\": "
    << (f.empty_balls >= 0 && f.valid > 0 ? num(double(f.empty_balls) / double(f.valid))
                                          : std::string("null"))
    << "}";
  if (f.has_geodesic)
    o << ",\n    \"geodesic\": {\"mode\": " << jsonString(f.geodesic_mode)
      << ", \"anchor_spacing\": " << num(f.anchor_spacing)
      << ", \"unique_pairs\": " << f.unique_pairs << ", \"marched\": " << f.marched
      << ", \"mean_visited_vertices\": " << num(f.mean_visited_vertices)
      << ", \"unreachable\": " << f.unreachable
      << ", \"pruning_fallbacks\": " << f.pruning_fallbacks << ", \"tied\": " << f.tied << "}";
  if (f.has_curve)
    o << ",\n    \"advection\": {\"iterations\": " << f.advection_iterations
      << ", \"blocked\": " << f.blocked << ", \"last_max_move\": " << num(f.last_max_move)
      << ", \"stop\": " << jsonString(f.stop) << ", \"noise_points\": " << f.noise_points
      << "},\n    \"graph\": {\"collapsed_edges\": " << f.collapsed_edges
      << ", \"spurious_cycles_removed\": " << f.spurious_cycles_removed
      << ", \"branches_pruned\": " << f.branches_pruned
      << ", \"bursts_pruned\": " << f.bursts_pruned
      << ", \"tip_nodes_trimmed\": " << f.tip_nodes_trimmed
      << ", \"redundant_branches\": " << f.redundant_branches << "}";
  o << "},\n";
  o << "  \"stages\": [";
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const Stage& t = stages[i];
    o << (i ? ",\n    " : "\n    ") << "{\"name\": " << jsonString(t.name)
      << ", \"seconds\": " << num(t.seconds) << ", \"peak_rss_mib\": " << num(t.peak_rss_mib)
      << ", \"detail\": " << jsonString(t.detail) << "}";
  }
  o << "\n  ],\n  \"render_seconds\": " << num(render_seconds) << ",\n";
  const Outputs& out = outputs;
  o << "  \"outputs\": {\"files\": [" << strings(out.files)
    << "], \"medial_points\": " << out.medial_points
    << ", \"valid_medial_points\": " << out.valid_medial_points;
  if (out.has_surface_skeleton)
    o << ", \"surface_skeleton_vertices\": " << out.surface_skeleton_vertices
      << ", \"surface_skeleton_faces\": " << out.surface_skeleton_faces;
  if (out.has_graph)
    o << ", \"graph_nodes\": " << out.graph_nodes << ", \"graph_edges\": " << out.graph_edges
      << ", \"graph_components\": " << out.graph_components
      << ", \"graph_cycles\": " << out.graph_cycles;
  o << ", \"pictures\": [" << strings(out.pictures) << "]},\n";
  if (has_branches) {
    o << "  \"branches\": {\"count\": " << branches.size() << ", \"junctions\": " << junctions
      << ", \"total_length\": " << num(total_length) << ", \"list\": [";
    for (std::size_t i = 0; i < branches.size(); ++i) {
      const Branch& b = branches[i];
      o << (i ? ",\n    " : "\n    ") << "{\"from\": " << b.from << ", \"to\": " << b.to
        << ", \"nodes\": " << b.nodes << ", \"length\": " << num(b.length)
        << ", \"mean_radius\": " << num(b.mean_radius)
        << ", \"closed\": " << (b.closed ? "true" : "false") << "}";
    }
    o << "]},\n  \"exports\": {\"files\": [" << strings(exported) << "], \"swc_cut_edges\": ["
      << list(swc_cut_edges,
              [](const std::pair<int, int>& e) {
                return "[" + std::to_string(e.first) + ", " + std::to_string(e.second) + "]";
              })
      << "]},\n";
  }
  o << "  \"warnings\": [" << strings(warnings) << "],\n  \"total_seconds\": " << num(total_seconds)
    << "\n}\n";
  return o.str();
}

namespace {
double number(const YAML::Node& n) {
  // JSON null (a non-finite number when written) reads back as NaN.
  if (!n || n.IsNull()) return std::nan("");
  return n.as<double>();
}
std::vector<std::string> stringList(const YAML::Node& n) {
  std::vector<std::string> out;
  if (n)
    for (const auto& x : n) out.push_back(x.as<std::string>());
  return out;
}
Eigen::Vector3d vector3(const YAML::Node& n) {
  return Eigen::Vector3d(number(n[0]), number(n[1]), number(n[2]));
}
}  // namespace

RunReport RunReport::fromJson(const std::string& text, const std::string& origin) {
  RunReport r;
  try {
    const YAML::Node j = YAML::Load(text);
    if (!j.IsMap() || !j["tool"] || !j["status"]) throw Error("not a medskel report");
    r.tool = j["tool"].as<std::string>();
    r.version = j["version"].as<std::string>("");
    r.status = j["status"].as<std::string>();
    r.last_stage = j["last_stage"].as<std::string>("curve_skeleton");
    r.command_line = stringList(j["command_line"]);
    const YAML::Node in = j["input"];
    Input& i = r.input;
    i.path = in["path"].as<std::string>();
    i.absolute_path = in["absolute_path"].as<std::string>("");
    i.sha256 = in["sha256"].as<std::string>("");
    i.size_bytes = in["size_bytes"].as<long>(0);
    if (in["bounding_box"]) {
      i.bbox_min = vector3(in["bounding_box"]["min"]);
      i.bbox_max = vector3(in["bounding_box"]["max"]);
    }
    i.file_vertices = in["file_vertices"].as<long>(0);
    i.file_faces = in["file_faces"].as<long>(0);
    i.vertices = in["vertices"].as<long>();
    i.faces = in["faces"].as<long>();
    i.components = in["components"].as<long>(0);
    i.boundary_edges = in["boundary_edges"].as<long>(0);
    i.nonmanifold_edges = in["nonmanifold_edges"].as<long>(0);
    i.nonmanifold_vertices = in["nonmanifold_vertices"].as<long>(0);
    i.euler_characteristic = in["euler_characteristic"].as<long>(0);
    i.genus = in["genus"].as<long>(-1);
    const YAML::Node cl = j["cleaning"];
    Cleaning& c = r.cleaning;
    if (cl) {
      c.triangulated_polygons = cl["triangulated_polygons"].as<long>(0);
      c.merged_vertices = cl["merged_vertices"].as<long>(0);
      c.flipped_edges = cl["flipped_edges"].as<long>(0);
      c.collapsed_vertices = cl["collapsed_vertices"].as<long>(0);
      c.dropped_degenerate_faces = cl["dropped_degenerate_faces"].as<long>(0);
      c.dropped_duplicate_faces = cl["dropped_duplicate_faces"].as<long>(0);
      c.dropped_unused_vertices = cl["dropped_unused_vertices"].as<long>(0);
      c.flipped_faces = cl["flipped_faces"].as<long>(0);
    }
    if (const YAML::Node k = j["cloud"]) {
      Cloud& c = r.cloud;
      c.present = true;
      c.format = k["format"].as<std::string>("");
      c.points_read = k["points_read"].as<long>(0);
      c.non_finite_dropped = k["non_finite_dropped"].as<long>(0);
      c.points = k["points"].as<long>(0);
      c.after_voxel_grid = k["after_voxel_grid"].as<long>(0);
      c.outliers_proposed = k["outliers_proposed"].as<long>(0);
      c.outliers_removed = k["outliers_removed"].as<long>(0);
      c.normals_given = k["normals"].as<std::string>("") == "given";
      c.normal_neighbours = k["normal_neighbours"].as<int>(0);
      c.without_normal = k["without_normal"].as<long>(0);
      c.normals_flipped = k["normals_flipped"].as<long>(0);
      c.given_normals_turned = k["given_normals_turned"].as<long>(0);
      c.given_normals_inverted = k["given_normals_inverted"].as<long>(0);
      c.orientation_parts = k["orientation_parts"].as<int>(0);
      c.noise = k["noise"].as<double>(0);
      c.surface = k["surface"].as<std::string>("");
      c.surface_vertices = k["surface_vertices"].as<long>(0);
      c.surface_faces = k["surface_faces"].as<long>(0);
      c.surface_components = k["surface_components"].as<long>(0);
      c.surface_genus = k["surface_genus"].as<long>(-1);
      if (const auto g = k["genus_check"]) {
        c.check_depth = g["depth"].as<long>(0);
        c.check_genus = g["genus"].as<long>(-1);
        c.check_components = g["components"].as<long>(0);
      }
      c.dropped_component_vertices = k["dropped_component_vertices"].as<long>(0);
      c.unsupported_part_vertices = k["unsupported_part_vertices"].as<long>(0);
      c.poisson_messages = k["poisson_messages"].as<long>(0);
      c.poisson_cube_doublings = k["poisson_cube_doublings"].as<long>(0);
      c.uncovered_fraction = k["uncovered_fraction"].as<double>(0);
      c.encloses_volume = k["encloses_volume"].as<bool>(true);
      c.bridged_gaps = k["bridged_gaps"].as<long>(0);
      c.cut_loops = k["cut_loops"].as<long>(0);
      c.shell_half_thickness = k["shell_half_thickness"].as<double>(0);
    }
    for (const auto& section : j["parameters"])
      for (const auto& kv : section.second) {
        Parameter p{section.first.as<std::string>(), kv.first.as<std::string>(), ""};
        if (kv.second.IsSequence()) {
          p.value = "[";
          for (std::size_t k = 0; k < kv.second.size(); ++k)
            p.value += (k ? ", " : "") + kv.second[k].as<std::string>();
          p.value += "]";
        } else {
          const std::string v = kv.second.as<std::string>();
          p.value = v == "true" || v == "false" ? v : shortestNumber(kv.second.as<double>());
        }
        r.parameters.push_back(p);
      }
    r.config_sha256 = j["config_sha256"].as<std::string>("");
    const YAML::Node fig = j["figures"];
    Figures& f = r.figures;
    if (fig && fig["medial"]) {
      const YAML::Node m = fig["medial"];
      f.points = m["points"].as<long>(0);
      f.valid = m["valid"].as<long>(0);
      f.mean_iterations = number(m["mean_iterations"]);
      f.hit_max_iterations = m["hit_max_iterations"].as<long>(0);
      f.denoised = m["denoised"].as<long>(0);
      f.shrunk_against_triangles = m["shrunk_against_triangles"].as<long>(0);
      f.fan_clamped = m["radius_bound_by_own_faces"].as<long>(0);
      f.warm_restarts = m["warm_restarts"].as<long>(0);
      f.certified_queries = m["certified_queries"].as<long>(0);
      f.scanned_queries = m["scanned_queries"].as<long>(0);
      f.scanned_shells = m["scanned_shells"].as<long>(0);
      f.shared_queries = m["shared_queries"].as<long>(0);
      f.tie_queries = m["tie_queries"].as<long>(0);
      const YAML::Node share = m["empty_ball_share"];
      f.empty_balls =
          share && !share.IsNull() ? std::lround(number(share) * static_cast<double>(f.valid)) : -1;
    }
    if (fig && fig["geodesic"]) {
      const YAML::Node g = fig["geodesic"];
      f.has_geodesic = true;
      f.geodesic_mode = g["mode"].as<std::string>("");
      f.anchor_spacing = number(g["anchor_spacing"]);
      f.unique_pairs = g["unique_pairs"].as<long>(0);
      f.marched = g["marched"].as<long>(0);
      f.mean_visited_vertices = number(g["mean_visited_vertices"]);
      f.unreachable = g["unreachable"].as<long>(0);
      f.pruning_fallbacks = g["pruning_fallbacks"].as<long>(0);
      f.tied = g["tied"].as<long>(0);
    }
    if (fig && fig["advection"]) {
      const YAML::Node a = fig["advection"], k = fig["graph"];
      f.has_curve = true;
      f.advection_iterations = a["iterations"].as<long>(0);
      f.blocked = a["blocked"].as<long>(0);
      f.last_max_move = number(a["last_max_move"]);
      f.stop = a["stop"].as<std::string>("");
      f.noise_points = a["noise_points"].as<long>(0);
      if (k) {
        f.collapsed_edges = k["collapsed_edges"].as<long>(0);
        f.spurious_cycles_removed = k["spurious_cycles_removed"].as<long>(0);
        f.branches_pruned = k["branches_pruned"].as<long>(0);
        f.bursts_pruned = k["bursts_pruned"].as<long>(0);
        f.tip_nodes_trimmed = k["tip_nodes_trimmed"].as<long>(0);
        f.redundant_branches = k["redundant_branches"].as<long>(0);
      }
    }
    for (const auto& s : j["stages"])
      r.stages.push_back({s["name"].as<std::string>(), s["detail"].as<std::string>(""),
                          number(s["seconds"]), number(s["peak_rss_mib"])});
    r.render_seconds = j["render_seconds"] ? number(j["render_seconds"]) : 0.0;
    const YAML::Node out = j["outputs"];
    Outputs& o = r.outputs;
    o.files = stringList(out["files"]);
    o.pictures = stringList(out["pictures"]);
    o.medial_points = out["medial_points"].as<long>(0);
    o.valid_medial_points = out["valid_medial_points"].as<long>(0);
    if (out["surface_skeleton_faces"]) {
      o.has_surface_skeleton = true;
      o.surface_skeleton_vertices = out["surface_skeleton_vertices"].as<long>(0);
      o.surface_skeleton_faces = out["surface_skeleton_faces"].as<long>(0);
    }
    if (out["graph_nodes"]) {
      o.has_graph = true;
      o.graph_nodes = out["graph_nodes"].as<long>(0);
      o.graph_edges = out["graph_edges"].as<long>(0);
      o.graph_components = out["graph_components"].as<long>(0);
      o.graph_cycles = out["graph_cycles"].as<long>(0);
    }
    if (const YAML::Node b = j["branches"]) {
      r.has_branches = true;
      r.junctions = b["junctions"].as<long>(0);
      r.total_length = number(b["total_length"]);
      for (const auto& x : b["list"])
        r.branches.push_back({x["from"].as<long>(), x["to"].as<long>(), x["nodes"].as<long>(),
                              number(x["length"]), number(x["mean_radius"]),
                              x["closed"].as<bool>(false)});
      if (const YAML::Node e = j["exports"]) {
        r.exported = stringList(e["files"]);
        for (const auto& c : e["swc_cut_edges"])
          r.swc_cut_edges.emplace_back(c[0].as<int>(), c[1].as<int>());
      }
    }
    r.warnings = stringList(j["warnings"]);
    r.total_seconds = number(j["total_seconds"]);
  } catch (const Error& e) {
    throw Error(origin + ": " + e.what());
  } catch (const std::exception& e) {
    throw Error(origin + ": not a medskel report: " + e.what());
  }
  return r;
}

ReportSummary readReportSummary(const std::string& path) {
  ReportSummary s;
  try {
    const RunReport r =
        RunReport::fromJson(readRegularFile(path, "report", std::size_t(1) << 26), path);
    s.vertices = r.input.vertices;
    s.faces = r.input.faces;
    s.genus = static_cast<int>(r.input.genus);
    s.medial_points = r.outputs.valid_medial_points;
    s.graph_nodes = r.outputs.graph_nodes;
    s.graph_cycles = static_cast<int>(r.outputs.graph_cycles);
    s.seconds = r.total_seconds;
    s.input_sha256 = r.input.sha256;
    s.config_sha256 = r.config_sha256;
    s.ok = r.status == "ok";
  } catch (const std::exception&) {
    s.ok = false;
  }
  return s;
}

}  // namespace app
}  // namespace medskel
