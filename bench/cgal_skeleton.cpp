// Reference for the benchmark only: CGAL's mean-curvature-flow skeletonisation of the same mesh
// (Debian libcgal-dev). Not part of medskel's library code path.
#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/extract_mean_curvature_flow_skeleton.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>

#include "medskel/common/error.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/ply.h"

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh>;
using Skeleton = Skeletonization::Skeleton;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: medskel_bench_cgal INPUT_MESH OUTPUT_SKELETON.ply\n");
    return 2;
  }
  try {
    const medskel::TriangleMesh in = medskel::loadSurfaceMesh(argv[1]);
    Mesh mesh;
    std::vector<Mesh::Vertex_index> vid;
    for (const auto& v : in.vertices) vid.push_back(mesh.add_vertex(Point(v.x(), v.y(), v.z())));
    for (const auto& f : in.faces)
      if (mesh.add_face(vid[f[0]], vid[f[1]], vid[f[2]]) == Mesh::null_face())
        throw medskel::Error(std::string(argv[1]) + ": CGAL refused a face (non-manifold)");
    const auto t0 = std::chrono::steady_clock::now();
    Skeleton skeleton;
    CGAL::extract_mean_curvature_flow_skeleton(mesh, skeleton);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    medskel::PlyData ply;
    ply.num_vertices = boost::num_vertices(skeleton);
    std::vector<double> x, y, z;
    for (auto v : CGAL::make_range(vertices(skeleton))) {
      x.push_back(skeleton[v].point.x());
      y.push_back(skeleton[v].point.y());
      z.push_back(skeleton[v].point.z());
    }
    ply.addColumn("x", medskel::PlyData::Type::Float32, x);
    ply.addColumn("y", medskel::PlyData::Type::Float32, y);
    ply.addColumn("z", medskel::PlyData::Type::Float32, z);
    for (auto e : CGAL::make_range(edges(skeleton)))
      ply.edges.emplace_back(static_cast<int>(source(e, skeleton)),
                             static_cast<int>(target(e, skeleton)));
    ply.write(argv[2]);
    struct rusage usage;
    ::getrusage(RUSAGE_SELF, &usage);
    std::printf("{\"seconds\": %.4f, \"peak_rss_mib\": %.1f, \"nodes\": %zu, \"edges\": %zu}\n",
                seconds, usage.ru_maxrss / 1024.0, ply.num_vertices, ply.edges.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "medskel_bench_cgal: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
