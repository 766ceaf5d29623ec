// medskel_pipeline: stages 1-4 on one mesh or on a batch, configured by YAML, with a report
// and pictures. The work is medskel::app's (modules/app); this is its command line.
#include <algorithm>
#include <cstdio>

#include "medskel/app/run.h"
#include "medskel/io/skeleton_export.h"
#include "tool_config.h"
#include "tool_support.h"

using namespace medskel;

int main(int argc, char** argv) {
  return tools::runTool("medskel_pipeline", [&] {
    std::vector<tools::OptionSpec> options = tools::configOptions();
    options.insert(
        options.end(),
        {{"batch", "", "batch mode: INPUT is a manifest or a folder, OUT_DIR the output root", ""},
         {"force", "", "batch: redo items whose outputs are complete", ""},
         {"shard", "K/N", "batch: run only the K-th of N disjoint slices of the items", ""},
         {"no-render", "", "skip the pictures (same as --set run.render=false)", ""},
         {"export", "FORMAT", "also write the outputs as vtp, swc, graphml or polyline; repeatable",
          ""}});
    tools::Arguments args(
        "medskel_pipeline",
        "INPUT OUT_DIR [options]\n       medskel_pipeline --batch MANIFEST_OR_DIR OUT_ROOT "
        "[options]",
        "Runs the four stages (shrinking balls, geodesic importance, surface-skeleton mesh, curve\n"
        "skeleton) and writes into OUT_DIR: surface.ply, medial_points.ply, surface_skeleton.ply,\n"
        "curve_skeleton_mesh.ply, curve_skeleton.ply, report.json and PNG pictures.\n"
        "With --batch, every mesh of a manifest (a YAML list of paths or {input, set} maps) or of "
        "a\n"
        "folder runs into OUT_ROOT/<file stem>/, past failures, with OUT_ROOT/summary.csv.\n"
        "Parameters: config/default.yaml (compiled in), then --config FILE, then each --set.",
        {"INPUT", "OUT_DIR"}, options);
    if (!args.parse(argc, argv)) return 0;
    PipelineConfig config = tools::toolConfig(args);
    if (args.flag("no-render")) config.render = false;
    if (tools::printConfigIfAsked(args, config)) return 0;
    app::RunSettings settings;
    settings.tool = "medskel_pipeline";
    settings.version = tools::version();
    settings.quiet = args.flag("quiet");
    settings.command_line.assign(argv, argv + argc);
    settings.exports = config.exports;
    for (const auto& format : args.getAll("export")) {
      const auto& known = exportFormats();
      if (std::find(known.begin(), known.end(), format) == known.end())
        throw tools::UsageError("--export " + format +
                                ": unknown format (known: vtp, swc, graphml, polyline)");
      if (std::find(settings.exports.begin(), settings.exports.end(), format) ==
          settings.exports.end())
        settings.exports.push_back(format);
    }
    if (args.flag("batch")) {
      app::BatchSettings batch;
      batch.force = args.flag("force");
      if (args.has("shard")) {
        const std::string s = args.get("shard");
        char tail = 0;
        if (std::sscanf(s.c_str(), "%d/%d%c", &batch.shard, &batch.shards, &tail) != 2 ||
            batch.shards < 1 || batch.shard < 1 || batch.shard > batch.shards)
          throw tools::UsageError("--shard needs K/N with 1 <= K <= N, got '" + s + "'");
      }
      return app::runBatch(args.positional(0), args.positional(1), config, settings, batch);
    }
    if (args.has("shard") || args.flag("force"))
      throw tools::UsageError("--shard and --force go with --batch");
    app::runItem(args.positional(0), args.positional(1), config, settings);
    return 0;
  });
}
