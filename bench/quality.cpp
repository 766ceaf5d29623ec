// Quality of a curve-skeleton graph (medskel's or CGAL's) against its surface: cycles versus
// genus, share of nodes inside, centredness (mean distance of nodes to the medial points); with
// a second graph, the symmetric Hausdorff distance between the two (edges densified at 0.2% of
// the diagonal), / the surface's diagonal.
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/error.h"
#include "medskel/curve_skeleton/curve_skeleton_graph.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/skeleton_io.h"

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr,
                 "usage: medskel_bench_quality SURFACE_MESH SKELETON.ply MEDIAL_POINTS.ply "
                 "[OTHER_SKELETON.ply]\n");
    return 2;
  }
  try {
    const medskel::TriangleMesh surface = medskel::loadSurfaceMesh(argv[1]);
    const medskel::CurveSkeleton cs =
        medskel::loadCurveSkeleton(argv[2]);  // radius may be absent (CGAL's)
    const auto medial = medskel::loadMedialPoints(argv[3]);
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : medial)
      if (p.isValid()) cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    pcl::search::KdTree<pcl::PointXYZ> tree;
    tree.setInputCloud(cloud);
    const double diag = medskel::boundingBoxDiagonal(surface.vertices);
    std::size_t inside = 0;
    double centred = 0;
    pcl::Indices nn;
    std::vector<float> d2;
    for (const auto& n : cs.nodes) {
      inside += medskel::insideClosedMesh(n, surface) ? 1 : 0;
      tree.nearestKSearch(pcl::PointXYZ(n.x(), n.y(), n.z()), 1, nn, d2);
      centred += std::sqrt(d2[0]);
    }
    double hausdorff = -1;
    if (argc == 5) {
      const medskel::CurveSkeleton other = medskel::loadCurveSkeleton(argv[4]);
      if (cs.nodes.empty() || other.nodes.empty())
        throw medskel::Error(std::string(argv[4]) + ": a graph without nodes");
      const auto a = medskel::densifySkeleton(cs, 0.002 * diag),
                 b = medskel::densifySkeleton(other, 0.002 * diag);
      hausdorff = std::max(medskel::directedDistance(a, b), medskel::directedDistance(b, a)) / diag;
    }
    const auto stats = medskel::computeStatistics(surface);
    std::printf(
        "{\"genus\": %d, \"nodes\": %zu, \"edges\": %zu, \"components\": %d, \"cycles\": %d, "
        "\"inside_share\": %.4f, \"mean_distance_to_medial_rel\": %.5f, "
        "\"hausdorff_to_other_rel\": %.5f}\n",
        stats.genus, cs.nodes.size(), cs.edges.size(), cs.components(), cs.cycles(),
        cs.nodes.empty() ? 0.0 : double(inside) / cs.nodes.size(),
        cs.nodes.empty() ? 0.0 : centred / cs.nodes.size() / diag, hausdorff);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "medskel_bench_quality: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
