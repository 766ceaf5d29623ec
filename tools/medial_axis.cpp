// medskel_medial_axis: stage 1, surface-skeleton points of a mesh by shrinking balls, with the
// pipeline's options and a report (medskel::app runs it).
#include "medskel/app/run.h"
#include "tool_config.h"
#include "tool_support.h"

using namespace medskel;

int main(int argc, char** argv) {
  return tools::runTool("medskel_medial_axis", [&] {
    const std::vector<tools::Shortcut> shortcuts = {
        {"initial-radius", "medial.initial_radius", "R",
         "initial ball radius; <= 0: bounding-box diagonal"},
        {"max-iterations", "medial.max_iterations", "N", "cap of the shrinking loop"},
        {"denoise-planar", "medial.denoise_planar_deg", "DEG",
         "first-shrink separation-angle threshold, 0 = off"},
        {"denoise-preserve", "medial.denoise_preserve_deg", "DEG",
         "later separation-angle threshold, 0 = off"},
        {"min-radius", "medial.min_radius", "R", "balls smaller than this are invalid"},
        {"contact-tolerance", "medial.contact_tolerance", "T",
         "f2 = farthest sample within (1 + T) r of the centre, 0 = nearest"},
        {"warm-start", "medial.warm_start", "0|1",
         "start each ball from the previous point's radius (Morton order)"},
        {"triangles", "medial.triangles", "0|1", "also shrink against the mesh's triangles"}};
    std::vector<tools::OptionSpec> options = tools::configOptions(shortcuts);
    options.push_back({"report", "FILE.json",
                       "where the report goes; default: OUTPUT with .ply replaced by .report.json",
                       ""});
    tools::Arguments args(
        "medskel_medial_axis", "INPUT.{ply,obj,off,stl} OUTPUT.ply [options]",
        "Computes one surface-skeleton point per mesh vertex by shrinking balls (Ma et al. 2012)\n"
        "and writes them as PLY vertices with properties x y z radius importance f1 f2\n"
        "(f1, f2: vertex indices of the cleaned mesh; a vertex without a ball gets NaN and f2 = "
        "-1),\n"
        "and a report.json-style report beside them.",
        {"INPUT", "OUTPUT"}, options);
    if (!args.parse(argc, argv)) return 0;
    PipelineConfig config = tools::toolConfig(args, shortcuts);
    config.render = false;
    if (tools::printConfigIfAsked(args, config)) return 0;
    app::RunSettings settings;
    settings.tool = "medskel_medial_axis";
    settings.version = tools::version();
    settings.last_stage = PipelineStage::Medial;
    settings.quiet = args.flag("quiet");
    settings.command_line.assign(argv, argv + argc);
    settings.medial_points_path = args.positional(1);
    std::string report = args.get("report");
    if (report.empty()) {
      const std::string& out = settings.medial_points_path;
      const bool ply = out.size() > 4 && out.compare(out.size() - 4, 4, ".ply") == 0;
      report = (ply ? out.substr(0, out.size() - 4) : out) + ".report.json";
    }
    if (report == settings.medial_points_path)
      throw tools::UsageError("--report must differ from OUTPUT");
    settings.report_path = report;
    app::runItem(args.positional(0), "", config, settings);
    return 0;
  });
}
