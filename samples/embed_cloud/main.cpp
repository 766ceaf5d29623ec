// A depth sensor's merged scan stand-in: points on a torus (R = 1, r = 0.3), no normals, as a
// pcl::PointCloud<pcl::PointXYZ>. medskel estimates and orients the normals, reconstructs a
// closed surface, runs the four stages, and maps every point to a skeleton node.
#include <medskel/common/shapes.h>
#include <medskel/pipeline/pipeline.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>

int main() {
  medskel::shapes::CloudSampling sampling;
  sampling.points = 20000;
  sampling.normals = false;
  const medskel::PointSet scan =
      medskel::shapes::sampleCloud(medskel::shapes::torus(1.0, 0.3, 96, 32), sampling);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const auto& p : scan.points) cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));

  medskel::PipelineParameters params;  // defaults; params.cloud.* tune the surface step
  const medskel::CloudPipelineResult run = medskel::runCloudPipeline(cloud, params);
  const medskel::CurveSkeleton& skeleton = run.result.curve_skeleton;

  double worst = 0;
  for (const auto& n : skeleton.nodes)
    worst = std::max(worst, std::abs(std::hypot(n.x(), n.y()) - 1.0));
  long mapped = 0;
  for (int node : run.point_node) mapped += node >= 0 ? 1 : 0;
  std::printf(
      "embed_cloud: %zu points, surface %ld vertices (genus %d), graph %zu nodes, %d cycle(s), "
      "worst distance to the core circle %.4f, %ld points mapped to nodes\n",
      cloud.size(), run.cloud.surface_vertices, run.cloud.surface_genus, skeleton.nodes.size(),
      skeleton.cycles(), worst, mapped);
  return skeleton.cycles() == 1 && worst < 0.05 && mapped == static_cast<long>(cloud.size()) ? 0
                                                                                             : 1;
}
