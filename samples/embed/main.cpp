// The four stages from C++ on a pcl::PointCloud<pcl::PointNormal> plus a pcl::PolygonMesh held in
// memory, as perception code has them: no file is read or written.
#include <medskel/common/pcl_conversions.h>
#include <medskel/common/shapes.h>
#include <medskel/curve_skeleton/curve_skeleton_advection.h>
#include <medskel/curve_skeleton/curve_skeleton_graph.h>
#include <medskel/geodesic/geodesic_importance.h>
#include <medskel/medial/shrinking_ball_medial_axis.h>
#include <medskel/surface_skeleton/surface_skeleton_reconstruction.h>

#include <cstdio>

int main() {
  // Stand-in for a perception pipeline's output: a torus (R = 1, r = 0.3) as PCL data.
  const medskel::TriangleMesh generated = medskel::shapes::torus(1.0, 0.3, 96, 32);
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud = medskel::toPointNormalCloud(generated);
  const pcl::PolygonMesh polygons = medskel::toPolygonMesh(generated);

  // The medskel view of the same data: positions, faces and the cloud's normals.
  auto surface = std::make_shared<medskel::TriangleMesh>(
      medskel::fromPolygonMesh(polygons, "perception mesh"));
  surface->normals.clear();
  for (const auto& p : *cloud) surface->normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);

  // Stage 1: shrinking balls on the cloud (FLANN kd-tree by default), triangles for thin parts.
  medskel::ShrinkingBallMedialAxis<pcl::PointNormal> medial;
  medial.setInputCloud(cloud);
  medial.setInputPolygons(std::make_shared<std::vector<pcl::Vertices>>(polygons.polygons));
  auto points = pcl::make_shared<pcl::PointCloud<medskel::MedialPoint>>();
  medial.compute(*points);

  // Stage 2: importance and geodesic end tangents.
  medskel::GeodesicImportance importance;
  importance.setInputCloud(points);
  importance.setSurface(std::make_shared<medskel::FastMarchingMesh>(*surface));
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
  advection.setScale(medskel::boundingBoxDiagonal(surface->vertices));
  medskel::SurfaceSkeletonMesh collapsed = ms;
  advection.extract(collapsed);
  medskel::CurveSkeletonGraph graph;
  medskel::CurveSkeleton skeleton;
  graph.extract(collapsed.mesh, *surface, skeleton);

  double worst = 0;
  for (const auto& n : skeleton.nodes)
    worst = std::max(worst, std::abs(std::hypot(n.x(), n.y()) - 1.0));
  std::printf(
      "embed: %zu medial points, M_S with %zu triangles, graph %zu nodes, %d cycle(s), "
      "worst distance to the core circle %.4f\n",
      ranked->size(), ms_pcl.polygons.size(), skeleton.nodes.size(), skeleton.cycles(), worst);
  return skeleton.cycles() == 1 && worst < 0.05 ? 0 : 1;
}
