// medskel_curve_skeleton / medskel_surface_skeleton: stages 1-4 (or 1-3) on one mesh, with the
// pipeline's options and report.json (medskel::app runs them).
#include "medskel/app/run.h"
#include "tool_config.h"
#include "tool_support.h"

using namespace medskel;

#ifndef MEDSKEL_TOOL_NAME
#define MEDSKEL_TOOL_NAME "medskel_curve_skeleton"
#define MEDSKEL_LAST_STAGE PipelineStage::CurveSkeleton
#endif

int main(int argc, char** argv) {
  const std::string tool = MEDSKEL_TOOL_NAME;
  const bool curve = MEDSKEL_LAST_STAGE == PipelineStage::CurveSkeleton;
  return tools::runTool(tool, [&] {
    std::vector<tools::Shortcut> shortcuts = {
        {"denoise-planar", "medial.denoise_planar_deg", "DEG",
         "stage 1: first-shrink separation-angle threshold"},
        {"denoise-preserve", "medial.denoise_preserve_deg", "DEG",
         "stage 1: later separation-angle threshold"},
        {"contact-tolerance", "medial.contact_tolerance", "F",
         "stage 1: farthest contact within (1+F) r becomes f2"},
        {"euclidean-guidance", "geodesic.euclidean_guidance", "",
         "stage 2: A* order (approximate, faster)"},
        {"smoothing-iterations", "surface.smoothing_iterations", "N",
         "stage 3: constrained Laplacian passes"},
        {"importance-threshold", "surface.importance_threshold", "F",
         "stage 3: tau as a fraction of the largest rho"}};
    if (curve)
      shortcuts.insert(shortcuts.end(), {{"advection-iterations", "curve.max_iterations", "N",
                                          "stage 4: max advection iterations"},
                                         {"epsilon", "curve.epsilon", "E",
                                          "stage 4: blocking fan area / diagonal^2"},
                                         {"advection-smoothing", "curve.smoothing_weight", "W",
                                          "stage 4: Laplacian weight after each iteration"},
                                         {"min-branch-length", "curve.min_branch_length", "F",
                                          "stage 4: prune leaf branches shorter (x diagonal)"},
                                         {"node-spacing", "curve.node_spacing", "F",
                                          "stage 4: node spacing along branches (x diagonal)"}});
    tools::Arguments args(
        tool, "INPUT.{ply,obj,off,stl} OUT_DIR [options]",
        curve ? "Computes the surface skeleton and the curve skeleton of a closed mesh and writes\n"
                "OUT_DIR/medial_points.ply, surface_skeleton.ply, curve_skeleton_mesh.ply,\n"
                "curve_skeleton.ply (nodes x y z radius, edges), surface.ply (the cleaned\n"
                "mesh with the vertex property skeleton_node) and report.json; no pictures\n"
                "(medskel_render OUT_DIR draws them)."
              : "Computes the surface skeleton of a closed mesh and writes\n"
                "OUT_DIR/medial_points.ply (x y z radius importance f1 f2),\n"
                "OUT_DIR/surface_skeleton.ply (x y z radius importance, faces) and report.json.",
        {"INPUT", "OUT_DIR"}, tools::configOptions(shortcuts));
    if (!args.parse(argc, argv)) return 0;
    PipelineConfig config = tools::toolConfig(args, shortcuts);
    config.render = false;
    if (tools::printConfigIfAsked(args, config)) return 0;
    app::RunSettings settings;
    settings.tool = tool;
    settings.version = tools::version();
    settings.last_stage = MEDSKEL_LAST_STAGE;
    settings.quiet = args.flag("quiet");
    settings.command_line.assign(argv, argv + argc);
    app::runItem(args.positional(0), args.positional(1), config, settings);
    return 0;
  });
}
