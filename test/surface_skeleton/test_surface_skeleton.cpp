#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "medskel/common/geometry.h"
#include "medskel/common/shapes.h"
#include "medskel/pipeline/pipeline.h"
#include "medskel/surface_skeleton/surface_skeleton_reconstruction.h"

using namespace medskel;

TEST(ConstrainedSmoothing, MovesOnlyLowImportanceVertices) {
  // A hexagon fan: centre 0 at height 1, ring in z = 0.
  SurfaceSkeletonMesh ms;
  ms.mesh.vertices.emplace_back(0, 0, 1);
  for (int k = 0; k < 6; ++k)
    ms.mesh.vertices.emplace_back(std::cos(k * kPi / 3), std::sin(k * kPi / 3), 0);
  for (int k = 0; k < 6; ++k) ms.mesh.faces.push_back({0, 1 + k, 1 + (k + 1) % 6});
  ms.importance = {0.1f, 1, 1, 1, 1, 1, 1};
  ms.radius.assign(7, 1.f);
  const auto adj = buildAdjacency(ms.mesh);
  EXPECT_EQ(constrainedLaplacianSmoothing(ms, adj, 0.5, 2), 1u);
  EXPECT_NEAR(ms.mesh.vertices[0].norm(), 0.0, 1e-12);  // pulled onto its anchors' plane
  EXPECT_NEAR(ms.mesh.vertices[1].x(), 1.0, 1e-12);     // anchors stay
  // tau at or below every importance: nothing moves.
  ms.mesh.vertices[0] = {0, 0, 1};
  EXPECT_EQ(constrainedLaplacianSmoothing(ms, adj, 0.1, 3), 0u);
  EXPECT_EQ(ms.mesh.vertices[0].z(), 1.0);
}

// Ellipsoid a, b, c = 2, 1.2, 0.6: M_S has one triangle per input triangle and the input's Euler
// characteristic; its vertices lie within 0.1 h of z = 0 and inside the elliptic region
// x^2/A^2 + y^2/B^2 <= 1 (+ 0.15 h / B), h the mean edge length.
TEST(SurfaceSkeletonReconstruction, EllipsoidMeshLiesInTheMedialRegion) {
  const double a = 2, b = 1.2, c = 0.6, A = (a * a - c * c) / a, B = (b * b - c * c) / b;
  const TriangleMesh mesh = shapes::ellipsoid(a, b, c, 4);
  const double h = meanEdgeLength(mesh);
  const auto r = runPipeline(mesh, PipelineParameters(), PipelineStage::SurfaceSkeleton);
  const TriangleMesh& ms = r.surface_skeleton.mesh;
  EXPECT_EQ(ms.faces.size(), mesh.faces.size());
  EXPECT_EQ(ms.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(computeStatistics(ms).euler_characteristic,
            computeStatistics(mesh).euler_characteristic);
  for (const auto& p : ms.vertices) {
    ASSERT_LE(std::abs(p.z()), 0.1 * h);
    ASSERT_LE(std::sqrt(p.x() * p.x() / (A * A) + p.y() * p.y() / (B * B)), 1.0 + 0.15 * h / B);
  }
  // Eqn 4: each vertex carries the importance of the point chosen for it, the largest among
  // the points that have it as a feature point.
  for (std::size_t v = 0; v < ms.vertices.size(); ++v) {
    const int s = r.surface_skeleton.source_point[v];
    ASSERT_GE(s, 0);
    for (const auto& p : *r.medial)
      if (p.isValid() && (p.f1 == static_cast<int>(v) || p.f2 == static_cast<int>(v))) {
        ASSERT_LE(p.importance, r.surface_skeleton.importance[v]);
      }
  }
}

// A noisy ellipsoid (vertices moved along their normals by Gaussian noise of 0.2 h) has a
// noisy M_S; five constrained smoothing passes must halve its mean distance to z = 0.
TEST(SurfaceSkeletonReconstruction, SmoothingReducesNoise) {
  TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 4);
  const double h = meanEdgeLength(mesh);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.2 * h);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    mesh.vertices[i] += noise(rng) * mesh.normals[i];
  computeVertexNormals(mesh);
  auto meanAbsZ = [&](int iterations) {
    PipelineParameters p;
    p.surface.smoothing_iterations = iterations;
    const auto r = runPipeline(mesh, p, PipelineStage::SurfaceSkeleton);
    double sum = 0;
    for (const auto& v : r.surface_skeleton.mesh.vertices) sum += std::abs(v.z());
    return sum / r.surface_skeleton.mesh.vertices.size();
  };
  const double raw = meanAbsZ(0), smoothed = meanAbsZ(5);
  std::printf("mean |z| of M_S: raw %.5f, smoothed %.5f (h = %.4f)\n", raw, smoothed, h);
  EXPECT_LT(smoothed, 0.5 * raw);  // measured: 0.150 -> 0.050
}
