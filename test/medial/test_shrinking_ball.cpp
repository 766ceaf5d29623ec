#include <gtest/gtest.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/pcl_conversions.h"
#include "medskel/common/shapes.h"
#include "medskel/io/mesh_io.h"
#include "medskel/medial/shrinking_ball.h"
#include "medskel/medial/shrinking_ball_medial_axis.h"
#include "test_support.h"

using namespace medskel;

namespace {
pcl::PointCloud<MedialPoint> medialAxis(const TriangleMesh& mesh, unsigned threads = 0) {
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  sb.setInputCloud(toPointNormalCloud(mesh));
  sb.setNumberOfThreads(threads);
  pcl::PointCloud<MedialPoint> out;
  sb.compute(out);
  return out;
}
// The balls of `mesh` (with its triangles) by a stage as it comes (a) and by one that `vary`
// set up otherwise (b), with both stages' statistics.
struct TwoRuns {
  pcl::PointCloud<MedialPoint> a, b;
  ShrinkingBallStats stats_a, stats_b;
};
TwoRuns twoRuns(const TriangleMesh& mesh,
                const std::function<void(ShrinkingBallMedialAxis<pcl::PointNormal>&)>& vary) {
  const auto cloud = toPointNormalCloud(mesh);
  const auto polygons = std::make_shared<std::vector<pcl::Vertices>>(toPclPolygons(mesh));
  ShrinkingBallMedialAxis<pcl::PointNormal> first, second;
  first.setInputCloud(cloud);
  first.setInputPolygons(polygons);
  second.setInputCloud(cloud);
  second.setInputPolygons(polygons);
  vary(second);
  TwoRuns out;
  first.compute(out.a);
  second.compute(out.b);
  out.stats_a = first.getStats();
  out.stats_b = second.getStats();
  return out;
}
double fractionValid(const pcl::PointCloud<MedialPoint>& c) {
  return static_cast<double>(
             std::count_if(c.begin(), c.end(), [](const MedialPoint& p) { return p.isValid(); })) /
         c.size();
}
}  // namespace

TEST(ShrinkingBallKernel, ExactRadiusOnTinyInputs) {
  const Eigen::Vector3d p(0, 0, 1), n(0, 0, 1);
  EXPECT_DOUBLE_EQ(shrinkingBallRadius(p, n, {0, 0, -1}), 1.0);   // antipode of the unit ball
  EXPECT_DOUBLE_EQ(shrinkingBallRadius(p, n, {1, 0, 0}), 1.0);    // (1,0,0) is on the unit sphere
  EXPECT_DOUBLE_EQ(shrinkingBallRadius(p, n, {0, 2, 0}), 2.5);    // |p-q|^2 = 5, 2 n.(p-q) = 2
  EXPECT_TRUE(std::isinf(shrinkingBallRadius(p, n, {1, 0, 1})));  // on the tangent plane
  EXPECT_TRUE(std::isinf(shrinkingBallRadius(p, n, {0, 0, 2})));  // outside
  EXPECT_NEAR(separationAngle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), kPi / 2, 1e-12);
}

// Ellipsoid a,b,c = 2,1.2,0.6 (docs/algorithms.md): skeleton in z = 0 inside x^2/A^2 + y^2/B^2 <=
// 1, radius c*sqrt(1 - x^2/(a^2-c^2) - y^2/(b^2-c^2)). Tolerances are multiples of the mean edge
// length h, so they tighten with resolution: |z| <= 0.1 h, region excess <= 0.15 h / B,
// radius error <= 0.05 h, for every valid point; at least 99.5% of the points valid.
TEST(ShrinkingBallMedialAxis, EllipsoidMatchesClosedForm) {
  const double a = 2, b = 1.2, c = 0.6;
  const double A = (a * a - c * c) / a, B = (b * b - c * c) / b;
  double previous_h = 1e9;
  for (int subdivisions : {4, 5}) {
    SCOPED_TRACE(subdivisions);
    const TriangleMesh mesh = shapes::ellipsoid(a, b, c, subdivisions);
    const double h = meanEdgeLength(mesh);
    ASSERT_LT(h, previous_h);
    previous_h = h;
    const auto cloud = medialAxis(mesh);
    ASSERT_EQ(cloud.size(), mesh.vertices.size());
    EXPECT_GE(fractionValid(cloud), 0.995);
    double max_z = 0, max_region = 0, max_radius_err = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const MedialPoint& p = cloud[i];
      if (!p.isValid()) continue;
      EXPECT_EQ(p.f1, static_cast<int>(i));
      max_z = std::max(max_z, std::abs(double(p.z)));
      max_region = std::max(max_region, p.x * p.x / (A * A) + p.y * p.y / (B * B));
      const double inside = 1 - p.x * p.x / (a * a - c * c) - p.y * p.y / (b * b - c * c);
      max_radius_err =
          std::max(max_radius_err, std::abs(p.radius - c * std::sqrt(std::max(0.0, inside))));
    }
    EXPECT_LE(max_z, 0.1 * h);
    EXPECT_LE(std::sqrt(max_region), 1.0 + 0.15 * h / B);
    EXPECT_LE(max_radius_err, 0.05 * h);
  }
}

// Torus R = 1, r = 0.3: every ball centre on the circle of radius R in z = 0, radius r.
TEST(ShrinkingBallMedialAxis, TorusCentresOnCircle) {
  const double R = 1.0, r = 0.3;
  const TriangleMesh mesh = shapes::torus(R, r, 128, 40);
  const double h = meanEdgeLength(mesh);
  const auto cloud = medialAxis(mesh);
  EXPECT_GE(fractionValid(cloud), 0.999);
  for (const auto& p : cloud) {
    if (!p.isValid()) continue;
    const double d = std::hypot(std::hypot(p.x, p.y) - R, double(p.z));
    ASSERT_LE(d, 0.1 * h);
    ASSERT_NEAR(p.radius, r, 0.1 * h);
  }
}

// Capsule (r, h): centres on the segment x = y = 0, |z| <= h, radius r. The mesh is a polygon
// of `segments` sides around, and the fan-shaped poles bias the vertex normals there, which
// moves cap centres along the axis (and shrinks their balls) by up to a third of an edge:
// tolerance 0.35 h there.
TEST(ShrinkingBallMedialAxis, CapsuleCentresOnSegment) {
  const double r = 0.3, hl = 1.0;
  const TriangleMesh mesh = shapes::capsule(r, hl, 64, 16, 64);
  const double h = meanEdgeLength(mesh);
  const auto cloud = medialAxis(mesh);
  EXPECT_GE(fractionValid(cloud), 0.999);
  for (const auto& p : cloud) {
    if (!p.isValid()) continue;
    ASSERT_LE(std::hypot(p.x, p.y), 0.2 * h);
    ASSERT_LE(std::abs(p.z), hl + 0.35 * h);
    ASSERT_NEAR(p.radius, r, 0.35 * h);
  }
}

// Box: a skeleton point's two smallest face distances are equal; for a vertex inside a face
// (axis-aligned normal) they also equal its radius. At edge and corner vertices the ball passes
// through the sharp vertex and is larger than the inscribed ball at its centre, as sampled balls
// are at sharp features, so only the centre is checked there.
TEST(ShrinkingBallMedialAxis, BoxTwoSmallestFaceDistancesEqual) {
  const double a = 1.0, b = 0.7, c = 0.4, spacing = 0.05;
  const TriangleMesh mesh = shapes::box(a, b, c, spacing);
  const auto cloud = medialAxis(mesh);
  int checked = 0, face_interior = 0;
  for (const auto& p : cloud) {
    if (!p.isValid()) continue;
    double d[6] = {a - p.x, a + p.x, b - p.y, b + p.y, c - p.z, c + p.z};
    std::sort(d, d + 6);
    ASSERT_GE(d[0], -1e-6);
    ASSERT_NEAR(d[0], d[1], 1e-4) << p.x << " " << p.y << " " << p.z;
    if (mesh.normals[p.f1].cwiseAbs().maxCoeff() > 1 - 1e-9) {
      ASSERT_NEAR(p.radius, d[0], 1e-4);
      ++face_interior;
    }
    ++checked;
  }
  EXPECT_GE(face_interior, static_cast<int>(0.8 * cloud.size()));
  // Edge and corner vertices have no inner tangent ball direction that is unique; most are valid.
  EXPECT_GE(checked, static_cast<int>(0.9 * cloud.size()));
}

// Shared collections (a ball's query collects out to a tenth of its radius beyond it, later
// balls of the block scan that) are a speed-up only: every ball, contact and radius bit for
// bit as without them, on a smooth shape, a tube and a raw marching-tetrahedra shape with
// noisy normals; on the latter two most balls are answered from an earlier ball's samples.
// And on the armadillo, whose large balls' collections overflow (a collection that overflows
// leaves nothing behind).
TEST(ShrinkingBallMedialAxis, SharedCollectionsKeepEveryBit) {
  std::vector<TriangleMesh> meshes = {shapes::ellipsoid(2, 1.2, 0.6, 4),
                                      shapes::torus(1.0, 0.3, 192, 48),
                                      shapes::doubleTorus(1.0, 0.35, 0.08, 0)};
  const std::string armadillo = test::sharedMesh("armadillo.off");
  if (!armadillo.empty()) meshes.push_back(loadSurfaceMesh(armadillo));
  int shape = 0;
  for (const auto& mesh : meshes) {
    const TwoRuns run = twoRuns(mesh, [](auto& off) { off.setSharedCollection(false); });
    const auto &a = run.a, &b = run.b;
    const ShrinkingBallStats &on = run.stats_a, &off = run.stats_b;
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(MedialPoint)), 0) << shape;
    EXPECT_EQ(off.shared_queries, 0u);
    if (shape > 0) {
      EXPECT_GT(on.shared_queries, on.points / 4) << shape;
    }
    std::printf("shape %d: %zu queries answered by shared samples (%zu balls), %zu ties\n", shape,
                on.shared_queries, on.points, on.tie_queries);
    ++shape;
  }
}

TEST(ShrinkingBallMedialAxis, ResultDoesNotDependOnThreadCount) {
  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 4);
  const auto one = medialAxis(mesh, 1), two = medialAxis(mesh, 2), four = medialAxis(mesh, 4);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(MedialPoint)), 0);
  EXPECT_EQ(std::memcmp(one.data(), four.data(), one.size() * sizeof(MedialPoint)), 0);
}

// The warm start, the direct kd-tree and its scans of collected samples change the cost, not
// the balls: every radius equals
// the cold start's through PCL's search (r* = min over samples of r(q) does not depend on the
// start), up to the few points that a denoising rule treats differently. This holds with the
// tree's certified empty regions in use (the torus's ring-mates) and with warm runs redone cold
// (the raw marching-tetrahedra shape's noisy normals).
TEST(ShrinkingBallMedialAxis, WarmStartAndDirectTreeKeepTheBalls) {
  int shape = 0;
  for (const auto& mesh : {shapes::ellipsoid(2, 1.2, 0.6, 4), shapes::torus(1.0, 0.3, 192, 48),
                           shapes::doubleTorus(1.0, 0.35, 0.08, 0)}) {
    const TwoRuns run = twoRuns(mesh, [](auto& cold) {
      cold.setWarmStart(false);
      cold.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointNormal>>(false));
    });
    const auto &a = run.a, &b = run.b;
    const ShrinkingBallStats &warm = run.stats_a, &cold = run.stats_b;
    ASSERT_EQ(a.size(), b.size());
    EXPECT_LT(warm.mean_iterations, cold.mean_iterations);
    int both = 0, same_f2 = 0, apart = 0;
    double worst = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (!a[k].isValid() || !b[k].isValid()) continue;
      ++both;
      const double d = std::abs(a[k].radius - b[k].radius);
      worst = std::max(worst, d);
      apart += d >= 1e-6;
      same_f2 += a[k].f2 == b[k].f2;
    }
    EXPECT_GE(both, static_cast<int>(0.995 * a.size()));
    if (shape < 2) {
      EXPECT_LT(worst, 1e-6);
    } else {  // noisy normals: the angle tests see other paths on a few balls
      EXPECT_LE(apart, static_cast<int>(0.005 * both));
    }
    EXPECT_GE(same_f2, static_cast<int>(0.99 * both));
    if (shape == 1) {
      EXPECT_GT(warm.certified_queries, 0u);  // 24 (and 78,648 at 200K)
    }
    if (shape == 2) {
      EXPECT_GT(warm.warm_restarts, 0u);
      // Noisy normals: the shell is not found around the antipode but among collected samples.
      EXPECT_GT(warm.scanned_shells, warm.points / 4);
    }
    EXPECT_EQ(cold.certified_queries, 0u);  // PCL's search: every query is run
    EXPECT_EQ(cold.scanned_queries, 0u);
    // The later steps of a ball scan what its first small query, or an earlier ball's,
    // collected.
    EXPECT_GT(warm.scanned_queries + warm.shared_queries, warm.points / 4);
    ++shape;
  }
}

TEST(ShrinkingBallMedialAxis, IndicesAndInvalidMarkers) {
  TriangleMesh mesh = shapes::sphere(1.0, 3);
  mesh.normals[5] = Eigen::Vector3d::Zero();  // no normal: no ball
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  sb.setInputCloud(toPointNormalCloud(mesh));
  auto indices = pcl::make_shared<pcl::Indices>(pcl::Indices{5, 7, 11});
  sb.setIndices(indices);
  pcl::PointCloud<MedialPoint> out;
  sb.compute(out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FALSE(out.is_dense);
  EXPECT_FALSE(out[0].isValid());
  EXPECT_TRUE(std::isnan(out[0].x));
  EXPECT_EQ(out[0].f1, 5);
  EXPECT_EQ(out[0].f2, -1);
  EXPECT_EQ(sb.getStats().no_normal, 1u);
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(out[k].f1, (*indices)[k]);
    EXPECT_LT(Eigen::Vector3f(out[k].x, out[k].y, out[k].z).norm(), 0.02f);  // centre of the sphere
    EXPECT_NEAR(out[k].radius, 1.0, 0.01);
  }
}

TEST(ShrinkingBallMedialAxis, RefusesToRunWithoutInputOrWithBadParameters) {
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  pcl::PointCloud<MedialPoint> out;
  EXPECT_THROW(sb.compute(out), Error);
  sb.setInputCloud(toPointNormalCloud(shapes::sphere(1.0, 1)));
  sb.setMaxIterations(0);
  EXPECT_THROW(sb.compute(out), Error);
}

// On every shared real mesh nearly every vertex gets a ball, and every ball is inside the
// bounding box with a radius below half the diagonal.
TEST(ShrinkingBallMedialAxis, RealMeshesGiveBallsForNearlyEveryVertex) {
  for (const char* name : {"hand.off", "elk.off", "bob_tri.obj"}) {
    MEDSKEL_SHARED_MESH_OR_SKIP(path, name);
    const TriangleMesh mesh = loadSurfaceMesh(path);
    const double diag = boundingBoxDiagonal(mesh.vertices);
    const auto cloud = medialAxis(mesh);
    EXPECT_GE(fractionValid(cloud), 0.98);
    for (const auto& p : cloud) {
      if (p.isValid()) {
        ASSERT_LT(p.radius, 0.5 * diag);
      }
    }
  }
}

// Morton order on a few points: the four corners of a square come in Z order, a non-finite
// point (code 0) first, and equal codes keep their input order.
TEST(ShrinkingBallKernels, MortonOrderIsZOrder) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::Vector3d> pts = {{1, 1, 0}, {0, 1, 0},   {1, 0, 0},
                                            {0, 0, 0}, {nan, 0, 0}, {0, 0, 0}};
  EXPECT_EQ(mortonOrder(pts), (std::vector<int>{3, 4, 5, 2, 1, 0}));
  EXPECT_TRUE(mortonOrder({}).empty());
}

// The exact nearest-triangle query against brute force over every triangle, on a mesh whose
// triangles vary in size 100:1 (a fine sphere and six huge triangles across it): for query centres
// with the true vertex clearance, random limits and an excluded vertex, the same face (or none) and
// the same distance. A small exact case checks the hit's fields: two parallel triangles at heights
// 1 and 2 above the centre give the lower; with its corner excluded, the upper, with the corner
// nearest the hit.
TEST(ShrinkingBallKernels, TriangleSizeClassesMatchBruteForce) {
  {
    const std::vector<Eigen::Vector3d> V = {{-1, -1, 1}, {1, -1, 1}, {0, 2, 1},
                                            {-1, -1, 2}, {1, -1, 2}, {0.1, 0.2, 2}};
    const TriangleSizeClasses t(V, {{0, 1, 2}, {3, 4, 5}});
    TriangleHit hit = t.nearestWithin(Eigen::Vector3d::Zero(), 10, 1.4, -1);
    EXPECT_EQ(hit.face, 0);
    EXPECT_NEAR(hit.distance, 1.0, 1e-12);
    EXPECT_NEAR((hit.point - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
    hit = t.nearestWithin(Eigen::Vector3d::Zero(), 10, 1.4, 1);
    EXPECT_EQ(hit.face, 1);
    EXPECT_NEAR(hit.distance, 2.0, 1e-12);
    EXPECT_EQ(hit.vertex, 5);  // (0.1, 0.2, 2) is nearest to (0, 0, 2)
    EXPECT_EQ(t.nearestWithin(Eigen::Vector3d::Zero(), 0.9, 1.4, -1).face, -1);  // beyond limit
    EXPECT_EQ(t.nearestAround(Eigen::Vector3d::Zero(), 5).face, 1);
  }
  TriangleMesh m = shapes::sphere(1.0, 4);
  std::vector<Face> faces = m.faces;
  // Six huge triangles (100 times the sphere's edges) through and around the sphere.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.2, 1.2), lim(0.0, 1.0);
  for (int k = 0; k < 6; ++k) {
    const int base = static_cast<int>(m.vertices.size());
    for (int j = 0; j < 3; ++j) m.vertices.emplace_back(3 * u(rng), 3 * u(rng), 3 * u(rng));
    faces.push_back({base, base + 1, base + 2});
  }
  const TriangleSizeClasses t(m.vertices, faces);
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    double clearance = std::numeric_limits<double>::infinity();
    for (const Face& f : faces)
      for (int v : f) clearance = std::min(clearance, (m.vertices[v] - c).norm());
    const double limit = clearance * lim(rng);
    const int exclude = k % 3 == 0 ? faces[k % faces.size()][0] : -1;
    int best = -1;
    double best_d = limit;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Face& F = faces[f];
      if (F[0] == exclude || F[1] == exclude || F[2] == exclude) continue;
      const double d =
          (closestPointOnTriangle(c, m.vertices[F[0]], m.vertices[F[1]], m.vertices[F[2]]) - c)
              .norm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(f);
      }
    }
    const TriangleHit hit = t.nearestWithin(c, limit, clearance, exclude);
    ASSERT_EQ(hit.face, best) << k;
    if (best >= 0) {
      EXPECT_DOUBLE_EQ(hit.distance, best_d);
      ++hits;
    }
  }
  EXPECT_GT(hits, 40);  // the huge triangles come close to centres far from every corner
}

// The triangle kernel on a tiny exact input: a sample p at the origin facing down (inward +z)
// under a large triangle at z = 1 whose vertices are far apart. Against the samples alone the
// ball grows to r = 50.5 (it touches (0, 10, 1)); the triangle crosses that ball, and shrinking
// against the triangle's nearest point (0, 0, 1) gives the exact answer r = 0.5, centre
// (0, 0, 0.5), with the triangle's nearest vertex as the contact.
TEST(ShrinkingBallKernels, TrianglesShrinkASampleEmptyBall) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  auto add = [&](double x, double y, double z, double nz) {
    pcl::PointNormal q;
    q.x = float(x), q.y = float(y), q.z = float(z);
    q.normal_x = q.normal_y = 0.f, q.normal_z = float(nz);
    cloud->push_back(q);
  };
  add(0, 0, 0, -1);  // the sample under test
  add(-10, -10, 0, -1), add(10, -10, 0, -1), add(0, 10, 0, -1);
  add(-10, -10, 1, 1), add(10, -10, 1, 1), add(0, 10, 1, 1);
  auto polygons = std::make_shared<std::vector<pcl::Vertices>>(2);
  (*polygons)[0].vertices = {1, 3, 2};
  (*polygons)[1].vertices = {4, 5, 6};
  for (bool triangles : {false, true}) {
    ShrinkingBallMedialAxis<pcl::PointNormal> sb;
    sb.setInputCloud(cloud);
    sb.setInitialRadius(200);
    sb.setDenoisePlanarAngle(0);
    sb.setDenoisePreserveAngle(0);
    sb.setContactTolerance(0);
    if (triangles) sb.setInputPolygons(polygons);
    pcl::PointCloud<MedialPoint> out;
    sb.compute(out);
    const MedialPoint& m = out[0];
    ASSERT_TRUE(m.isValid()) << triangles;
    if (triangles) {
      EXPECT_NEAR(m.radius, 0.5, 1e-6);
      EXPECT_NEAR(m.z, 0.5, 1e-6);
      EXPECT_NEAR(std::hypot(m.x, m.y), 0.0, 1e-6);
      EXPECT_GE(sb.getStats().face_shrunk, 1u);
      EXPECT_GE(m.f2, 4);  // a vertex of the upper triangle
    } else {
      EXPECT_NEAR(m.radius, 50.5, 1e-4);
      EXPECT_EQ(m.f2, 6);
      EXPECT_EQ(sb.getStats().face_shrunk, 0u);
    }
  }
}

// A Surface gives the stage its triangles without a pcl::Vertices copy: on a coarse box (long
// thin triangles, balls empty of vertices that cross faces) the balls shrink against the faces
// and every centre lies inside; setInputPolygons(nullptr) after setSurface() drops them.
TEST(ShrinkingBall, SurfaceTrianglesShrinkTheBallsAndCanBeDropped) {
  const TriangleMesh box = shapes::box(1.0, 0.6, 0.3, 1.0);
  const Surface::ConstPtr surface = Surface::create(box);
  std::size_t shrunk[2] = {0, 0};
  double largest[2] = {0, 0};
  for (int drop = 0; drop < 2; ++drop) {
    ShrinkingBallMedialAxis<pcl::PointNormal> sb;
    sb.setSurface(surface);
    if (drop) sb.setInputPolygons(nullptr);
    pcl::PointCloud<MedialPoint> out;
    sb.compute(out);
    shrunk[drop] = sb.getStats().face_shrunk;
    for (const MedialPoint& m : out)
      if (m.isValid()) largest[drop] = std::max<double>(largest[drop], m.radius);
  }
  std::printf(
      "box with %zu vertices: %zu balls shrunk against faces, largest radius %.3f (%.3f "
      "without faces)\n",
      box.vertices.size(), shrunk[0], largest[0], largest[1]);
  EXPECT_GT(shrunk[0], 0u);
  EXPECT_EQ(shrunk[1], 0u);
  EXPECT_LE(largest[0], 0.3 + 1e-6);  // the half thickness: no ball crosses a face
  EXPECT_EQ(surface.use_count(), 1);  // the stage kept no reference
}
