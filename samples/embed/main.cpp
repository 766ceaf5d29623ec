// The four stages from C++ on a pcl::PolygonMesh with normals held in memory, as perception code
// has it: no file is read or written.
#include <medskel/common/pcl_conversions.h>
#include <medskel/common/shapes.h>
#include <medskel/curve_skeleton/curve_skeleton_advection.h>
#include <medskel/curve_skeleton/curve_skeleton_graph.h>
#include <medskel/geodesic/geodesic_importance.h>
#include <medskel/medial/shrinking_ball_medial_axis.h>
#include <medskel/surface_skeleton/surface_skeleton_reconstruction.h>

#include <cstdio>

int main() {
  // Stand-in for a perception pipeline's output: a torus (R = 1, r = 0.3) as a pcl::PolygonMesh
  // whose cloud carries x y z and normal_x normal_y normal_z.
  const pcl::PolygonMesh input = medskel::toPolygonMesh(medskel::shapes::torus(1.0, 0.3, 96, 32));

  // One Surface, shared by every stage: the mesh, its normals and connectivity, indexed once.
  const medskel::Surface::ConstPtr surface =
      medskel::Surface::create(medskel::fromPolygonMesh(input, "perception mesh"));

  // Stage 1: shrinking balls on the surface's points (FLANN kd-tree), triangles for thin parts.
  medskel::ShrinkingBallMedialAxis<pcl::PointNormal> medial;
  medial.setSurface(surface);
  auto points = pcl::make_shared<pcl::PointCloud<medskel::MedialPoint>>();
  medial.compute(*points);

  // Stage 2: importance and geodesic end tangents (fast marching on the surface).
  medskel::GeodesicImportance importance;
  importance.setInputCloud(points);
  importance.setSurface(surface);
  auto ranked = pcl::make_shared<pcl::PointCloud<medskel::MedialPoint>>();
  auto tangents = std::make_shared<medskel::GeodesicTangents>();
  importance.compute(*ranked, *tangents);

  // Stage 3: surface-skeleton mesh, smoothed.
  medskel::SurfaceSkeletonReconstruction reconstruction;
  reconstruction.setInputCloud(ranked);
  reconstruction.setSurface(surface);
  medskel::SurfaceSkeletonMesh ms;
  reconstruction.reconstruct(ms);
  pcl::PolygonMesh ms_pcl = ms.toPolygonMesh();  // for PCL consumers

  // Stage 4: advection, then the graph with radii and the vertex-to-node map.
  medskel::CurveSkeletonAdvection advection;
  advection.setSkeletonCloud(ranked, tangents);
  advection.setSurface(surface);
  medskel::SurfaceSkeletonMesh collapsed = ms;
  advection.extract(collapsed);
  medskel::CurveSkeletonGraph graph;
  graph.setSurface(surface);
  medskel::CurveSkeleton skeleton;
  graph.extract(collapsed.mesh, skeleton);

  double worst = 0;
  for (const auto& n : skeleton.nodes)
    worst = std::max(worst, std::abs(std::hypot(n.x(), n.y()) - 1.0));
  std::printf(
      "embed: %zu medial points, M_S with %zu triangles, graph %zu nodes, %d cycle(s), "
      "worst distance to the core circle %.4f\n",
      ranked->size(), ms_pcl.polygons.size(), skeleton.nodes.size(), skeleton.cycles(), worst);
  return skeleton.cycles() == 1 && worst < 0.05 ? 0 : 1;
}
