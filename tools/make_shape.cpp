// medskel_make_shape: closed meshes of shapes with closed-form skeletons (samples, tests,
// benchmarks).
#include <cmath>
#include <cstdio>

#include "medskel/common/error.h"
#include "medskel/common/shapes.h"
#include "medskel/io/cloud_io.h"
#include "medskel/io/mesh_io.h"
#include "tool_support.h"

using namespace medskel;

int main(int argc, char** argv) {
  return tools::runTool("medskel_make_shape", [&] {
    tools::Arguments args(
        "medskel_make_shape", "SHAPE OUTPUT.{ply,obj,off} [options]",
        "Writes a closed, outward-oriented triangle mesh. SHAPE is one of: sphere, ellipsoid, "
        "torus,\ncapsule, cylinder, box, double_torus (genus 2), split_ring (a torus cut across by "
        "a gap of\n--gap), lattice (--nodes a side, bars of "
        "radius --r;\ngenus 28 for 3 nodes). --resolution sets the detail: icosphere subdivisions "
        "for\nsphere/ellipsoid, segments around for the others (box: cells per unit length,\n"
        "double_torus: grid cells per unit length, lattice: 4 x that). SHAPE may also be a mesh "
        "file (.ply, .obj, .off,\n.stl): with --cloud, a cloud sampled from its surface; else "
        "--noise or --decimate applied to it.",
        {"SHAPE", "OUTPUT"},
        {{"a", "A", "ellipsoid/box half-axis x", "2"},
         {"b", "B", "ellipsoid/box half-axis y", "1.2"},
         {"c", "C", "ellipsoid/box half-axis z", "0.6"},
         {"R", "R", "sphere radius, torus major radius", "1"},
         {"r", "R", "torus/capsule/cylinder tube radius, lattice bar radius", "0.3"},
         {"h", "H", "capsule/cylinder half length", "1"},
         {"resolution", "N", "detail level (see above)", "4"},
         {"nodes", "N", "lattice: nodes a side (one apart)", "3"},
         {"gap", "G", "split_ring: the gap's width across the tube's centre line", "0.01"},
         {"uv", "SEGMENTS", "ellipsoid as a revolution grid with this many segments (any size)",
          ""},
         {"cloud", "POINTS", "write a point cloud of this many points instead (.pcd, .ply, .xyz)",
          ""},
         {"no-normals", "", "cloud: leave the normals out", ""},
         {"noise", "F",
          "Gaussian noise, F x diagonal: a cloud's positions, a mesh's vertices along their "
          "normals",
          "0"},
         {"dense", "F", "cloud: the half x < centre F times denser", "1"},
         {"holes", "F", "cloud: remove this share of the points in 3 holes", "0"},
         {"scan", "F", "cloud: only points near parallel planes F x diagonal apart (scan lines)",
          "0"},
         {"outliers", "F",
          "cloud: add this share of stray points (box grown by 10%, >= 2% of the diagonal off "
          "the surface)",
          "0"},
         {"flip", "F",
          "cloud: turn the normals of this share of the points, a patch round the one of "
          "largest x, around (normals that disagree)",
          "0"},
         {"normal-noise", "DEG",
          "cloud: tilt each normal by Gaussian noise of this many degrees (an estimate's error)",
          "0"},
         {"offset", "X,Y,Z", "cloud: translate by this vector (map frames)", "0,0,0"},
         {"seed", "N", "random seed (a cloud's samples, a mesh's --noise)", "1"},
         {"raw", "", "double_torus: the marching-tetrahedra triangles as they come (no relaxation)",
          ""},
         {"grading", "G", "torus: the longest major segment G times the shortest (irregular)", "1"},
         {"decimate", "F", "coarsen to this share of the faces (quadric edge collapse, genus kept)",
          "1"}});
    if (!args.parse(argc, argv)) return 0;
    const std::string shape = args.positional(0), out = args.positional(1);
    const double a = args.getDouble("a"), b = args.getDouble("b"), c = args.getDouble("c");
    const double R = args.getDouble("R"), r = args.getDouble("r"), h = args.getDouble("h");
    const int n = args.getInt("resolution");
    if (n < 1) throw tools::UsageError("--resolution must be >= 1");
    TriangleMesh mesh;
    if (shape == "sphere")
      mesh = shapes::sphere(R, n);
    else if (shape == "ellipsoid" && args.has("uv")) {
      const int seg = args.getInt("uv");
      if (seg < 3) throw tools::UsageError("--uv must be >= 3");
      mesh = shapes::ellipsoidUV(a, b, c, seg, seg / 2);
    } else if (shape == "ellipsoid")
      mesh = shapes::ellipsoid(a, b, c, n);
    else if (shape == "torus")
      mesh = shapes::torus(R, r, 4 * n * 4, n * 4, args.getDouble("grading"));
    else if (shape == "capsule")
      mesh = shapes::capsule(r, h, 8 * n, 2 * n, 4 * n);
    else if (shape == "cylinder")
      mesh = shapes::cylinder(r, h, 8 * n, 4 * n, n);
    else if (shape == "box")
      mesh = shapes::box(a, b, c, 1.0 / n);
    else if (shape == "double_torus")
      mesh = shapes::doubleTorus(R, r, 1.0 / n, args.has("raw") ? 0 : 5);
    else if (shape == "split_ring") {
      const double gap = args.getDouble("gap");
      if (!(gap > 0 && gap < 2 * R)) throw tools::UsageError("--gap must be in (0, 2 R)");
      mesh = shapes::splitRing(R, r, gap, 64 * n, 8 * n, 2 * n);
    } else if (shape == "lattice") {
      const int nodes = args.getInt("nodes");
      if (nodes < 2 || nodes > 12) throw tools::UsageError("--nodes must be in [2, 12]");
      if (!(r > 0 && r < 0.5)) throw tools::UsageError("--r must be in (0, 0.5) for a lattice");
      mesh = shapes::lattice(nodes, r, 1.0 / (4 * n));
    } else if (isMeshFileName(shape))
      mesh = loadSurfaceMesh(shape);
    else
      throw tools::UsageError("unknown shape '" + shape +
                              "' (sphere, ellipsoid, torus, capsule, cylinder, box, double_torus, "
                              "split_ring, lattice, or "
                              "a mesh "
                              "file)");
    const double keep = args.getDouble("decimate");
    if (!(keep > 0 && keep <= 1)) throw tools::UsageError("--decimate must be in (0, 1]");
    if (keep < 1)
      mesh = shapes::decimate(mesh, static_cast<long>(std::ceil(keep * mesh.faces.size())));
    if (args.has("cloud")) {
      shapes::CloudSampling cs;
      cs.points = args.getInt("cloud");
      if (cs.points < 1) throw tools::UsageError("--cloud must be >= 1");
      cs.normals = !args.has("no-normals");
      cs.noise = args.getDouble("noise");
      cs.dense_factor = args.getDouble("dense");
      cs.hole_fraction = args.getDouble("holes");
      cs.scan_spacing = args.getDouble("scan");
      if (!(cs.scan_spacing >= 0 && cs.scan_spacing <= 1))
        throw tools::UsageError("--scan must be in [0, 1]");
      cs.outlier_fraction = args.getDouble("outliers");
      if (!(cs.outlier_fraction >= 0 && cs.outlier_fraction <= 1))
        throw tools::UsageError("--outliers must be in [0, 1]");
      cs.flip_fraction = args.getDouble("flip");
      if (!(cs.flip_fraction >= 0 && cs.flip_fraction <= 1))
        throw tools::UsageError("--flip must be in [0, 1]");
      cs.normal_noise = args.getDouble("normal-noise");
      if (!(cs.normal_noise >= 0 && cs.normal_noise <= 90))
        throw tools::UsageError("--normal-noise must be in [0, 90]");
      cs.seed = static_cast<unsigned>(args.getInt("seed"));
      const std::string offset = args.get("offset");
      if (std::sscanf(offset.c_str(), "%lf,%lf,%lf", &cs.offset.x(), &cs.offset.y(),
                      &cs.offset.z()) != 3)
        throw tools::UsageError("--offset must be X,Y,Z");
      const PointSet cloud = shapes::sampleCloud(mesh, cs);
      savePointCloud(out, cloud);
      std::printf("%s: %zu points%s\n", out.c_str(), cloud.points.size(),
                  cloud.hasNormals() ? " with normals" : "");
      return 0;
    }
    const double noise = args.getDouble("noise");
    if (!(noise >= 0)) throw tools::UsageError("--noise must be >= 0");
    if (noise > 0)
      mesh = shapes::withNormalNoise(mesh, noise, static_cast<unsigned>(args.getInt("seed")));
    saveMesh(out, mesh);
    const MeshStatistics s = computeStatistics(mesh);
    std::printf("%s: %s\n", out.c_str(), s.toString().c_str());
    return 0;
  });
}
