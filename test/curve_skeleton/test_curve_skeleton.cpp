#include "medskel/common/shapes.h"
#include "medskel/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace medskel;

namespace {
PipelineResult run(const TriangleMesh& m) { return runPipeline(m, PipelineParameters()); }
}  // namespace

// Torus R = 1, r = 0.3: the curve skeleton is the circle of radius R; exactly one cycle; the
// node radius is the tube radius (the tube is a 40-gon: within 5%).
TEST(CurveSkeleton, TorusIsOneCircle) {
  const TriangleMesh mesh = shapes::torus(1.0, 0.3, 128, 40);
  const auto r = run(mesh);
  const CurveSkeleton& cs = r.curve_skeleton;
  EXPECT_EQ(cs.components(), 1);
  EXPECT_EQ(cs.cycles(), 1);
  ASSERT_GE(cs.nodes.size(), 20u);
  for (std::size_t i = 0; i < cs.nodes.size(); ++i) {
    const auto& p = cs.nodes[i];
    ASSERT_LT(std::hypot(std::hypot(p.x(), p.y()) - 1.0, p.z()), 0.03);
    ASSERT_NEAR(cs.radius[i], 0.3, 0.05 * 0.3);
  }
  ASSERT_EQ(cs.vertex_to_node.size(), mesh.vertices.size());
  for (int n : cs.vertex_to_node) ASSERT_TRUE(n >= 0 && n < static_cast<int>(cs.nodes.size()));
}

// Genus 2 (two solid tori touching at the origin): two independent cycles, one component, every
// node inside the shape (distance to both tube circles below r).
TEST(CurveSkeleton, DoubleTorusHasTwoCycles) {
  const double R = 1.0, r = 0.35;
  const TriangleMesh mesh = shapes::doubleTorus(R, r, 1.0 / 12);
  const auto res = run(mesh);
  const CurveSkeleton& cs = res.curve_skeleton;
  EXPECT_EQ(cs.components(), 1);
  EXPECT_EQ(cs.cycles(), 2);
  for (const auto& p : cs.nodes) {
    const double d1 = std::hypot(std::hypot(p.x() + R, p.y()) - R, p.z());
    const double d2 = std::hypot(std::hypot(p.x() - R, p.y()) - R, p.z());
    ASSERT_LT(std::min(d1, d2), r);
  }
}

// Ellipsoid 2, 1.2, 0.6: the curve skeleton is the segment y = z = 0, |x| <= 1.375. The graph
// is a tree with one component, inside the ellipsoid, and its nodes within 0.05 of the
// segment's line cover at least 90% of its length. Not asserted yet, because it is not true
// yet: that EVERY node is near the segment (measured: 30% of the nodes are; the others lie on
// branches towards the skeleton's rim that advection leaves behind; issue 4 stays open).
TEST(CurveSkeleton, EllipsoidIsTheSegment) {
  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 4);
  const auto res = run(mesh);
  const CurveSkeleton& cs = res.curve_skeleton;
  EXPECT_EQ(cs.components(), 1);
  EXPECT_EQ(cs.cycles(), 0);
  double lo = 0, hi = 0;
  std::size_t near = 0;
  for (const auto& p : cs.nodes) {
    if (std::hypot(p.y(), p.z()) < 0.05) {
      ++near;
      lo = std::min(lo, p.x());
      hi = std::max(hi, p.x());
    }
    ASSERT_LE((p.array() / Eigen::Array3d(2, 1.2, 0.6)).matrix().norm(), 1.0);  // inside
  }
  EXPECT_GT(near, 0u);
  EXPECT_GE(std::min(hi, 1.375) - std::max(lo, -1.375), 0.9 * 2.75);
}
