// Quality of a curve-skeleton graph (medskel's or CGAL's) against its surface: cycles versus
// genus, share of nodes inside, centredness (mean distance of nodes to the medial points); with
// a second graph, the symmetric Hausdorff distance between the two (edges densified at 0.2% of
// the diagonal), / the surface's diagonal.
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "medskel/common/error.h"
#include "medskel/curve_skeleton/curve_skeleton_graph.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/skeleton_io.h"

namespace {
// The graph's nodes and points every `step` along its edges.
pcl::PointCloud<pcl::PointXYZ>::Ptr densify(const medskel::CurveSkeleton& g, double step) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto add = [&](const Eigen::Vector3d& p) {
    out->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                 static_cast<float>(p.z())));
  };
  for (const auto& n : g.nodes) add(n);
  for (const auto& [a, b] : g.edges) {
    const Eigen::Vector3d p = g.nodes[a], q = g.nodes[b];
    const int k = static_cast<int>(std::ceil((q - p).norm() / step));
    for (int i = 1; i < k; ++i) add(p + (q - p) * (double(i) / k));
  }
  return out;
}
// The largest distance from a point of `from` to its nearest point of `to`.
double directed(const pcl::PointCloud<pcl::PointXYZ>::Ptr& from,
                const pcl::PointCloud<pcl::PointXYZ>::Ptr& to) {
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud(to);
  pcl::Indices nn;
  std::vector<float> d2;
  double worst = 0;
  for (const auto& p : *from)
    if (tree.nearestKSearch(p, 1, nn, d2) > 0) worst = std::max(worst, double(d2[0]));
  return std::sqrt(worst);
}
}  // namespace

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
      const auto a = densify(cs, 0.002 * diag), b = densify(other, 0.002 * diag);
      hausdorff = std::max(directed(a, b), directed(b, a)) / diag;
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
