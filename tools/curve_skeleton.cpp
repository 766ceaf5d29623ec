// medskel_curve_skeleton / medskel_surface_skeleton: stages 1-4 (or 1-3) on one mesh.
#include "medskel/common/error.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/pipeline/pipeline.h"
#include "tool_support.h"

#include <cstdio>

using namespace medskel;

#ifndef MEDSKEL_TOOL_NAME
#define MEDSKEL_TOOL_NAME "medskel_curve_skeleton"
#define MEDSKEL_LAST_STAGE PipelineStage::CurveSkeleton
#endif

int main(int argc, char** argv) {
  const std::string tool = MEDSKEL_TOOL_NAME;
  const bool curve = MEDSKEL_LAST_STAGE == PipelineStage::CurveSkeleton;
  return tools::runTool(tool, [&] {
    const PipelineParameters d;
    auto str = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%g", v); return std::string(b); };
    std::vector<tools::OptionSpec> options = {
        {"denoise-planar", "DEG", "stage 1: first-shrink separation-angle threshold", str(d.medial.denoise_planar_deg)},
        {"denoise-preserve", "DEG", "stage 1: later separation-angle threshold", str(d.medial.denoise_preserve_deg)},
        {"contact-tolerance", "F", "stage 1: farthest contact within (1+F) r becomes f2", str(d.medial.contact_tolerance)},
        {"euclidean-guidance", "", "stage 2: A* order (approximate, faster)", ""},
        {"smoothing-iterations", "N", "stage 3: constrained Laplacian passes", std::to_string(d.surface.smoothing_iterations)},
        {"importance-threshold", "F", "stage 3: tau as a fraction of the largest rho", str(d.surface.importance_threshold)},
        {"threads", "N", "threads, 0 = all cores", "0"}};
    if (curve) {
      options.push_back({"advection-iterations", "N", "stage 4: max advection iterations", std::to_string(d.curve.max_iterations)});
      options.push_back({"epsilon", "E", "stage 4: blocking fan area / diagonal^2", str(d.curve.epsilon)});
      options.push_back({"advection-smoothing", "W", "stage 4: Laplacian weight after each iteration", str(d.curve.smoothing_weight)});
      options.push_back({"min-branch-length", "F", "stage 4: prune leaf branches shorter (x diagonal)", str(d.curve.min_branch_length)});
      options.push_back({"node-spacing", "F", "stage 4: node spacing along branches (x diagonal)", str(d.curve.node_spacing)});
    }
    tools::Arguments args(tool, "INPUT.{ply,obj,off,stl} OUT_DIR [options]",
                          curve ? "Computes the surface skeleton and the curve skeleton of a closed mesh and writes\n"
                                  "OUT_DIR/medial_points.ply, surface_skeleton.ply, curve_skeleton_mesh.ply,\n"
                                  "curve_skeleton.ply (nodes x y z radius, edges) and surface.ply (the cleaned\n"
                                  "mesh with the vertex property skeleton_node)."
                                : "Computes the surface skeleton of a closed mesh and writes\n"
                                  "OUT_DIR/medial_points.ply (x y z radius importance f1 f2) and\n"
                                  "OUT_DIR/surface_skeleton.ply (x y z radius importance, faces).",
                          {"INPUT", "OUT_DIR"}, options);
    if (!args.parse(argc, argv)) return 0;
    PipelineParameters p;
    p.medial.denoise_planar_deg = args.getDouble("denoise-planar");
    p.medial.denoise_preserve_deg = args.getDouble("denoise-preserve");
    p.medial.contact_tolerance = args.getDouble("contact-tolerance");
    p.geodesic.euclidean_guidance = args.flag("euclidean-guidance");
    p.surface.smoothing_iterations = args.getInt("smoothing-iterations");
    p.surface.importance_threshold = args.getDouble("importance-threshold");
    p.threads = std::max(0, args.getInt("threads"));
    if (curve) {
      p.curve.max_iterations = args.getInt("advection-iterations");
      p.curve.epsilon = args.getDouble("epsilon");
      p.curve.smoothing_weight = args.getDouble("advection-smoothing");
      p.curve.min_branch_length = args.getDouble("min-branch-length");
      p.curve.node_spacing = args.getDouble("node-spacing");
    }
    const std::string in = args.positional(0), out = args.positional(1);
    tools::StageTimer t_load;
    MeshCleaningReport report;
    const TriangleMesh mesh = loadSurfaceMesh(in, &report);
    tools::reportStage("load", t_load.seconds(), report.toString());
    for (const auto& w : report.warnings) std::fprintf(stderr, "%s: warning: %s\n", tool.c_str(), w.c_str());
    PipelineResult r;
    try {
      r = runPipeline(mesh, p, MEDSKEL_LAST_STAGE, [](const PipelineResult::Timing& t) {
        tools::reportStage(t.stage, t.seconds, t.detail);
      });
    } catch (const Error& e) {
      throw Error(in + ": " + e.what());  // name the file the stage could not handle
    }
    tools::StageTimer t_save;
    tools::makeDirectories(out);  // only now: a stage that fails leaves no folder behind
    saveMedialPoints(out + "/medial_points.ply", *r.medial, r.origin);
    saveSurfaceSkeleton(out + "/surface_skeleton.ply", r.surface_skeleton);
    if (curve) {
      saveSurfaceSkeleton(out + "/curve_skeleton_mesh.ply", r.collapsed);
      saveCurveSkeleton(out + "/curve_skeleton.ply", r.curve_skeleton);
      saveSurfaceWithMapping(out + "/surface.ply", mesh, &r.curve_skeleton.vertex_to_node);
    }
    tools::reportStage("save", t_save.seconds(), out);
    return 0;
  });
}
