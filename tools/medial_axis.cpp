// medskel_medial_axis: stage 1, surface-skeleton points of a mesh by shrinking balls.
#include "medskel/common/error.h"
#include "medskel/common/pcl_conversions.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/medial/shrinking_ball_medial_axis.h"
#include "tool_support.h"

#include <cstdio>

using namespace medskel;

int main(int argc, char** argv) {
  return tools::runTool("medskel_medial_axis", [&] {
    tools::Arguments args(
        "medskel_medial_axis", "INPUT.{ply,obj,off,stl} OUTPUT.ply [options]",
        "Computes one surface-skeleton point per mesh vertex by shrinking balls (Ma et al. 2012)\n"
        "and writes them as PLY vertices with properties x y z radius importance f1 f2\n"
        "(f1, f2: vertex indices of the cleaned mesh; a vertex without a ball gets NaN and f2 = -1).",
        {"INPUT", "OUTPUT"},
        {{"initial-radius", "R", "initial ball radius; <= 0: bounding-box diagonal", "0"},
         {"max-iterations", "N", "cap of the shrinking loop", "30"},
         {"denoise-planar", "DEG", "first-shrink separation-angle threshold, 0 = off", "32"},
         {"denoise-preserve", "DEG", "later separation-angle threshold, 0 = off", "20"},
         {"min-radius", "R", "balls smaller than this are invalid", "0"},
         {"contact-tolerance", "T", "f2 = farthest sample within (1 + T) r of the centre, 0 = nearest", "0.01"},
         {"warm-start", "0|1", "start each ball from the previous point's radius (Morton order)", "1"},
         {"triangles", "0|1", "also shrink against the mesh's triangles, as the pipeline does", "1"},
         {"threads", "N", "threads, 0 = all cores", "0"}});
    if (!args.parse(argc, argv)) return 0;
    const std::string in = args.positional(0), out = args.positional(1);
    constexpr double kDeg = 3.14159265358979323846 / 180.0;

    ShrinkingBallMedialAxis<pcl::PointNormal> stage;
    stage.setInitialRadius(args.getDouble("initial-radius"));
    stage.setMaxIterations(args.getInt("max-iterations"));
    stage.setDenoisePlanarAngle(args.getDouble("denoise-planar") * kDeg);
    stage.setDenoisePreserveAngle(args.getDouble("denoise-preserve") * kDeg);
    stage.setMinRadius(args.getDouble("min-radius"));
    stage.setContactTolerance(args.getDouble("contact-tolerance"));
    stage.setWarmStart(args.getInt("warm-start") != 0);
    stage.setNumberOfThreads(static_cast<unsigned>(std::max(0, args.getInt("threads"))));

    tools::StageTimer t_load;
    MeshCleaningReport report;
    const TriangleMesh mesh = loadSurfaceMesh(in, &report);
    tools::reportStage("load", t_load.seconds(), report.toString());
    for (const auto& w : report.warnings) std::fprintf(stderr, "medskel_medial_axis: warning: %s\n", w.c_str());

    tools::StageTimer t_medial;
    pcl::PointCloud<MedialPoint> medial;
    // Far from the world origin the stage runs on a translated copy, as runPipeline does.
    const Eigen::Vector3d origin = localFrameOrigin(mesh.vertices);
    TriangleMesh local = mesh;
    for (auto& v : local.vertices) v -= origin;
    stage.setInputCloud(toPointNormalCloud(local));
    if (args.getInt("triangles") != 0)
      stage.setInputPolygons(std::make_shared<std::vector<pcl::Vertices>>(toPclPolygons(local)));
    try {
      stage.compute(medial);
    } catch (const Error& e) {
      throw Error(in + ": " + e.what());
    }
    const auto& st = stage.getStats();
    tools::reportStage("shrinking balls", t_medial.seconds(),
                       std::to_string(st.valid) + " of " + std::to_string(st.points) +
                           " points valid, mean " + std::to_string(st.mean_iterations) + " iterations");
    tools::StageTimer t_save;
    saveMedialPoints(out, medial, origin);
    tools::reportStage("save", t_save.seconds(), out);
    return 0;
  });
}
