// Uses the installed medskel: the medial axis of a unit sphere is its centre, radius 1.
#include <medskel/common/pcl_conversions.h>
#include <medskel/common/shapes.h>
#include <medskel/medial/shrinking_ball_medial_axis.h>

#include <cmath>
#include <cstdio>

int main() {
  const medskel::TriangleMesh sphere = medskel::shapes::sphere(1.0, 3);
  medskel::ShrinkingBallMedialAxis<pcl::PointNormal> medial;
  medial.setInputCloud(medskel::toPointNormalCloud(sphere));
  pcl::PointCloud<medskel::MedialPoint> points;
  medial.compute(points);
  double worst = 0;
  for (const auto& p : points) worst = std::max(worst, std::abs(p.radius - 1.0));
  std::printf("consumer: %zu medial points, worst radius error %.2e\n", points.size(), worst);
  return worst < 0.1 ? 0 : 1;  // vertex-normal error shrinks balls by O(h)
}
