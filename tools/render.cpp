// medskel_render: the pictures of a medskel_pipeline / medskel_curve_skeleton output folder.
#include "medskel/render/render.h"

#include "medskel/io/medial_io.h"
#include "medskel/io/skeleton_io.h"
#include "tool_support.h"

using namespace medskel;

int main(int argc, char** argv) {
  return tools::runTool("medskel_render", [&] {
    tools::Arguments args(
        "medskel_render", "OUT_DIR [options]",
        "Renders surface_skeleton.png, medial_points.png and curve_skeleton.png from the PLY\n"
        "files of a medskel_pipeline output folder (through X: without DISPLAY a private Xvfb is "
        "started).",
        {"OUT_DIR"},
        {{"width", "PIXELS", "image width", "1200"},
         {"height", "PIXELS", "image height", "900"},
         {"quiet", "", "no stage line", ""}});
    if (!args.parse(argc, argv)) return 0;
    const std::string dir = args.positional(0);
    RenderOptions opt;
    opt.width = args.getInt("width");
    opt.height = args.getInt("height");
    if (opt.width < 16 || opt.height < 16 || opt.width > 16384 || opt.height > 16384)
      throw tools::UsageError("--width and --height must be between 16 and 16384");
    const TriangleMesh surface = loadSurfaceWithMapping(dir + "/surface.ply");
    const SurfaceSkeletonMesh ms = loadSurfaceSkeleton(dir + "/surface_skeleton.ply");
    const auto medial = loadMedialPoints(dir + "/medial_points.ply");
    const CurveSkeleton cs = loadCurveSkeleton(dir + "/curve_skeleton.ply");
    tools::StageTimer t;
    const auto files = renderPictures(dir, surface, ms, medial, cs, opt);
    if (!args.flag("quiet"))
      tools::reportStage("render", t.seconds(),
                         std::to_string(files.size()) + " picture(s) in " + dir);
    return 0;
  });
}
