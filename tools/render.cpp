// medskel_render: the pictures of a medskel_pipeline / medskel_curve_skeleton output folder.
#include "medskel/common/error.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/ply.h"
#include "medskel/render/render.h"
#include "tool_support.h"

#include <cstdio>

using namespace medskel;

namespace {
std::vector<Eigen::Vector3d> positions(const PlyData& ply, const std::string& path) {
  const auto *x = ply.column("x"), *y = ply.column("y"), *z = ply.column("z");
  if (!x || !y || !z) throw Error(path + ": vertices lack x, y or z");
  std::vector<Eigen::Vector3d> v(ply.num_vertices);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Eigen::Vector3d(x->values[i], y->values[i], z->values[i]);
  return v;
}
std::vector<float> floats(const PlyData& ply, const char* name, const std::string& path) {
  const auto* c = ply.column(name);
  if (!c) throw Error(path + ": vertices lack the property '" + name + "'");
  return std::vector<float>(c->values.begin(), c->values.end());
}
}  // namespace

int main(int argc, char** argv) {
  return tools::runTool("medskel_render", [&] {
    tools::Arguments args("medskel_render", "OUT_DIR [options]",
                          "Renders surface_skeleton.png, medial_points.png and curve_skeleton.png from the PLY\n"
                          "files of a medskel_pipeline output folder (through X: without DISPLAY a private Xvfb is started).",
                          {"OUT_DIR"},
                          {{"width", "PIXELS", "image width", "1200"}, {"height", "PIXELS", "image height", "900"}});
    if (!args.parse(argc, argv)) return 0;
    const std::string dir = args.positional(0);
    RenderOptions opt;
    opt.width = args.getInt("width");
    opt.height = args.getInt("height");
    if (opt.width < 16 || opt.height < 16) throw tools::UsageError("--width and --height must be at least 16");
    const std::string surface_path = dir + "/surface.ply", ms_path = dir + "/surface_skeleton.ply",
                      cs_path = dir + "/curve_skeleton.ply";
    const PlyData surface_ply = PlyData::read(surface_path);
    TriangleMesh surface;
    surface.vertices = positions(surface_ply, surface_path);
    surface.faces = surface_ply.faces;
    const PlyData ms_ply = PlyData::read(ms_path);
    SurfaceSkeletonMesh ms;
    ms.mesh.vertices = positions(ms_ply, ms_path);
    ms.mesh.faces = ms_ply.faces;
    ms.importance = floats(ms_ply, "importance", ms_path);
    ms.radius = floats(ms_ply, "radius", ms_path);
    const auto medial = loadMedialPoints(dir + "/medial_points.ply");
    const PlyData cs_ply = PlyData::read(cs_path);
    CurveSkeleton cs;
    cs.nodes = positions(cs_ply, cs_path);
    const auto radius = floats(cs_ply, "radius", cs_path);
    cs.radius.assign(radius.begin(), radius.end());
    cs.edges = cs_ply.edges;
    for (const auto& e : cs.edges)
      if (e.first < 0 || e.second < 0 || e.first >= static_cast<int>(cs.nodes.size()) ||
          e.second >= static_cast<int>(cs.nodes.size()))
        throw Error(cs_path + ": an edge references a missing node");
    tools::StageTimer t;
    const auto files = renderPictures(dir, surface, ms, medial, cs, opt);
    tools::reportStage("render", t.seconds(), std::to_string(files.size()) + " picture(s) in " + dir);
    return 0;
  });
}
