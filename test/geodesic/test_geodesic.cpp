#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/pcl_conversions.h"
#include "medskel/common/shapes.h"
#include "medskel/geodesic/fast_marching.h"
#include "medskel/geodesic/geodesic_importance.h"
#include "medskel/geodesic/importance_kernels.h"
#include "medskel/medial/shrinking_ball_medial_axis.h"

using namespace medskel;

TEST(FmmKernel, PlaneWaveOnTinyTriangles) {
  // Right corner at A = origin, B = (1,0), C = (0,1); a wave travelling along -(1,1)/sqrt2
  // that reaches A at 1 passes B and C at 1 - 1/sqrt2.
  const double t = 1 - 1 / std::sqrt(2.0);
  EXPECT_NEAR(fmmTriangleUpdate(1, 0, 1, t, t), 1.0, 1e-12);
  // Equilateral corner, front along BC (tB = tC = 0): the height.
  EXPECT_NEAR(fmmTriangleUpdate(1, 0.5, 1, 0, 0), std::sqrt(3.0) / 2, 1e-12);
  // Wave along e1 (tC - tB = 0 - ... ) : tB = 0, tC = 1/2 at the equilateral corner? A wave along
  // the direction B->A reaches C at 1/2: T_A = 1.
  EXPECT_NEAR(fmmTriangleUpdate(1, 0.5, 1, 0, 0.5), 1.0, 1e-12);
  // Not upwind: the wave would enter from outside the angle, so the edge update wins.
  EXPECT_NEAR(fmmTriangleUpdate(1, 0, 1, 0, 5), 1.0, 1e-12);
  // One side unknown: edge update from the other.
  EXPECT_NEAR(fmmTriangleUpdate(4, 0, 1, std::numeric_limits<double>::infinity(), 2), 3.0, 1e-12);
}

namespace {
// Flat grid in z = 0 sheared so that every triangle is obtuse.
TriangleMesh shearedGrid(int n, double shear) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.vertices.emplace_back(double(i) / n + shear * double(j) / n, double(j) / n, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  computeVertexNormals(m);
  return m;
}
double maxPlanarError(const FastMarchingMesh::ConstPtr& fm, int source) {
  FastMarchingQuery q(fm);
  q.march(source, -1);
  double worst = 0;
  const auto& V = fm->mesh().vertices;
  for (std::size_t v = 0; v < V.size(); ++v)
    worst = std::max(worst, std::abs(q.distance(v) - (V[v] - V[source]).norm()));
  return worst;
}
}  // namespace

// On a flat mesh the geodesic distance is Euclidean. With obtuse triangles (a grid sheared by
// 1.5: corners up to ~150 degrees), splitting the obtuse corners by unfolding (Kimmel & Sethian)
// must beat the plain update clearly. Measured: worst error 0.46 plain, 0.15 split.
TEST(FastMarching, ObtuseTrianglesAreSplitByUnfolding) {
  const TriangleMesh grid = shearedGrid(30, 1.5);
  auto split = std::make_shared<FastMarchingMesh>(grid, 12);
  auto plain = std::make_shared<FastMarchingMesh>(grid, 0);
  EXPECT_GT(split->splitObtuseCorners(), grid.faces.size() / 2);
  const int source = 15 * 31 + 15;
  const double e_split = maxPlanarError(split, source), e_plain = maxPlanarError(plain, source);
  EXPECT_LT(e_split, 0.4 * e_plain);
  EXPECT_LT(e_split, 0.2);  // domain about 2.5 x 1 wide
}

// A grid's right angles are not obtuse, and neither are they after rounding: the box's mesh (a
// grid of right triangles) with every coordinate moved by up to 1e-10 (what a map frame's offset
// does) marches to the same distances. Before right angles within a millionth were counted as
// such, the rounding split some corners by unfolding and not others, and the distances
// between two vertices differed by 0.015 (1.4177 against 1.4330).
TEST(FastMarching, RoundedRightAnglesMarchAsRightAngles) {
  for (const double cells : {12.0, 20.0}) {  // grids of right triangles at two resolutions
    SCOPED_TRACE(cells);
    const TriangleMesh box = shapes::box(1.0, 0.6, 0.3, 1.0 / cells);
    TriangleMesh rounded = box;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1e-10, 1e-10);
    for (auto& v : rounded.vertices)
      for (int k = 0; k < 3; ++k) v[k] += u(rng);
    auto exact = std::make_shared<FastMarchingMesh>(box),
         moved = std::make_shared<FastMarchingMesh>(rounded);
    EXPECT_EQ(exact->splitObtuseCorners(), 0u);
    EXPECT_EQ(moved->splitObtuseCorners(), 0u);
    FastMarchingQuery a(exact), b(moved);
    double worst = 0;
    for (int source : {0, 300, 668}) {
      a.march(source, -1);
      b.march(source, -1);
      for (int v = 0; v < static_cast<int>(box.vertices.size()); ++v)
        worst = std::max(worst, std::abs(a.distance(v) - b.distance(v)));
    }
    std::printf(
        "box at %g cells per unit, coordinates moved by 1e-10: distances differ by at "
        "most %.2e\n",
        cells, worst);
    EXPECT_LT(worst, 1e-8);
  }
}

// Sphere of radius 1: geodesic between vertices u, w is acos(u.w). FMM is first order: the
// worst relative error over 40 random pairs is below 3% at 10242 vertices and shrinks when the
// resolution doubles.
TEST(FastMarching, SphereGeodesicsMatchGreatCircles) {
  std::mt19937 rng(7);
  double previous = 1e9;
  for (int subdivisions : {4, 5}) {
    const TriangleMesh sphere = shapes::sphere(1.0, subdivisions);
    auto fm = std::make_shared<FastMarchingMesh>(sphere);
    FastMarchingQuery q(fm);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(sphere.vertices.size()) - 1);
    double worst = 0;
    for (int k = 0; k < 40; ++k) {
      const int a = pick(rng), b = pick(rng);
      if (a == b) continue;
      const Eigen::Vector3d u = sphere.vertices[a], w = sphere.vertices[b];
      const double exact = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
      if (exact > 3.0) continue;  // near-antipodal pairs have no unique path
      const GeodesicPath path = q.path(a, b);
      worst = std::max(worst, std::abs(path.length - exact) / exact);
      // The path lies on the surface (chords sag by at most h^2/8 inside the unit sphere).
      for (const auto& x : path.polyline) ASSERT_NEAR(x.norm(), 1.0, 0.01);
      EXPECT_TRUE(path.traced);
      // Polyline length agrees with the marched length.
      double len = 0;
      for (std::size_t i = 1; i < path.polyline.size(); ++i)
        len += (path.polyline[i] - path.polyline[i - 1]).norm();
      EXPECT_NEAR(len, exact, 0.03 * exact + 0.02);
      // End tangents are tangent to the sphere and point along the great circle.
      const Eigen::Vector3d ts = (w - u.dot(w) * u).normalized(),
                            tt = (u - u.dot(w) * w).normalized();
      EXPECT_NEAR(path.source_tangent.dot(sphere.normals[a]), 0.0, 1e-9);
      EXPECT_NEAR(path.target_tangent.dot(sphere.normals[b]), 0.0, 1e-9);
      if (exact > 0.3) {
        EXPECT_GT(path.source_tangent.dot(ts), std::cos(0.2)) << a << " " << b;
        EXPECT_GT(path.target_tangent.dot(tt), std::cos(0.2)) << a << " " << b;
      }
    }
    SCOPED_TRACE(subdivisions);
    EXPECT_LT(worst, subdivisions == 4 ? 0.05 : 0.03);
    EXPECT_LT(worst, previous);
    previous = worst;
  }
}

// Cylinder (a prism of `segments` sides, so developable): between two side vertices away from
// the caps the geodesic is the straight line of the unrolled side.
TEST(FastMarching, CylinderMatchesUnrolledDistance) {
  const double r = 0.5, h = 1.5;
  const int segments = 96, rings = 96;
  const TriangleMesh cyl = shapes::cylinder(r, h, segments, rings, 4);
  auto fm = std::make_shared<FastMarchingMesh>(cyl);
  FastMarchingQuery q(fm);
  const double width = 2 * r * std::sin(kPi / segments);  // one side of the prism
  // Side vertices: rings from the revolve; find them by position.
  auto find = [&](int seg, double z) {
    int best = -1;
    double bd = 1e9;
    const Eigen::Vector3d target(r * std::cos(2 * kPi * seg / segments),
                                 r * std::sin(2 * kPi * seg / segments), z);
    for (std::size_t v = 0; v < cyl.vertices.size(); ++v) {
      const double d = (cyl.vertices[v] - target).norm();
      if (d < bd) {
        bd = d;
        best = static_cast<int>(v);
      }
    }
    return best;
  };
  double worst = 0;
  for (auto [s1, z1, s2, z2] :
       {std::make_tuple(0, -0.5, 20, 0.5), std::make_tuple(5, 0.0, 35, 0.2),
        std::make_tuple(10, -0.8, 12, 0.8), std::make_tuple(0, 0.0, 40, 0.0)}) {
    const int a = find(s1, z1), b = find(s2, z2);
    const Eigen::Vector3d pa = cyl.vertices[a], pb = cyl.vertices[b];
    const double unrolled = std::hypot((s2 - s1) * width, pb.z() - pa.z());
    const double d = q.march(a, b);
    worst = std::max(worst, std::abs(d - unrolled) / unrolled);
  }
  EXPECT_LT(worst, 0.02);
}

TEST(FastMarching, EuclideanGuidanceVisitsLessAndStaysClose) {
  const TriangleMesh sphere = shapes::sphere(1.0, 5);
  auto fm = std::make_shared<FastMarchingMesh>(sphere);
  FastMarchingQuery q(fm);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(sphere.vertices.size()) - 1);
  std::size_t exact_visits = 0, guided_visits = 0;
  double worst = 0;
  for (int k = 0; k < 30; ++k) {
    const int a = pick(rng), b = pick(rng);
    const double exact = q.march(a, b);
    exact_visits += q.visitedVertices();
    const double guided = q.march(a, b, true);
    guided_visits += q.visitedVertices();
    EXPECT_GE(guided, exact - 1e-9);  // A* order can only miss improvements, never invent them
    worst = std::max(worst, (guided - exact) / std::max(exact, 1e-9));
  }
  EXPECT_LT(guided_visits, exact_visits);
  // Measured on this sphere: about 15% of the visits, up to 6% longer rho. That is why the
  // option is off by default.
  EXPECT_LT(worst, 0.1);
  std::printf("guided/exact visits %.3f, worst relative rho change %.2e\n",
              double(guided_visits) / exact_visits, worst);
}

// Ellipsoid 2, 1.2, 0.6: rho grows from the skeleton's rim towards its centre. Binned by the
// elliptic radius e = sqrt(x^2/A^2 + y^2/B^2), the mean rho decreases from bin to bin.
TEST(GeodesicImportance, EllipsoidRhoGrowsInwards) {
  const double a = 2, b = 1.2, c = 0.6, A = (a * a - c * c) / a, B = (b * b - c * c) / b;
  const TriangleMesh mesh = shapes::ellipsoid(a, b, c, 4);
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  sb.setInputCloud(toPointNormalCloud(mesh));
  auto medial = pcl::make_shared<pcl::PointCloud<MedialPoint>>();
  sb.compute(*medial);
  GeodesicImportance gi;
  gi.setInputCloud(medial);
  gi.setSurface(Surface::create(mesh));
  pcl::PointCloud<MedialPoint> out;
  GeodesicTangents tangents;
  gi.compute(out, tangents);
  ASSERT_EQ(out.size(), medial->size());
  EXPECT_EQ(gi.getStats().valid, sb.getStats().valid);
  EXPECT_LT(gi.getStats().unique_pairs, out.size());  // mirror pairs are shared
  double sum[4] = {0}, count[4] = {0};
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& p = out[i];
    if (!p.isValid()) continue;
    // rho is at least the chord |f1 - f2| and at most half the ellipse's girth in x-z.
    const double chord = (mesh.vertices[p.f1] - mesh.vertices[p.f2]).norm();
    ASSERT_GE(p.importance, chord * 0.999);
    ASSERT_LE(p.importance,
              0.5 * kPi * (3 * (a + c) - std::sqrt((3 * a + c) * (a + 3 * c))) + 0.05);
    // tangents are unit and tangent at their feature points
    ASSERT_NEAR(tangents.t1[i].norm(), 1.0f, 1e-4);
    ASSERT_NEAR(tangents.t1[i].cast<double>().dot(mesh.normals[p.f1]), 0.0, 1e-4);
    ASSERT_NEAR(tangents.t2[i].cast<double>().dot(mesh.normals[p.f2]), 0.0, 1e-4);
    const double e = std::sqrt(p.x * p.x / (A * A) + p.y * p.y / (B * B));
    const int bin = std::min(3, static_cast<int>(e * 4));
    sum[bin] += p.importance;
    count[bin] += 1;
  }
  for (int k = 0; k + 1 < 4; ++k) {
    ASSERT_GT(count[k], 0);
    EXPECT_GT(sum[k] / count[k], sum[k + 1] / count[k + 1]) << "bin " << k;
  }
  // The centre's rho: the half-girth of the ellipse through f1 and f2 (around x = 0, over y):
  // at the centre, f1, f2 = (0, 0, +-c), and the shortest way over the rim goes through y = +-b.
  double centre_rho = 0;
  for (const auto& p : out)
    if (p.isValid() && std::hypot(p.x, p.y) < 0.05) {
      centre_rho = std::max(centre_rho, double(p.importance));
    }
  const double half_girth_yz = 0.5 * kPi * (3 * (b + c) - std::sqrt((3 * b + c) * (b + 3 * c)));
  EXPECT_NEAR(centre_rho, half_girth_yz, 0.04 * half_girth_yz);
}

TEST(GeodesicImportance, ThreadCountInvariant) {
  const TriangleMesh mesh = shapes::torus(1.0, 0.3, 128, 40);
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  sb.setInputCloud(toPointNormalCloud(mesh));
  auto medial = pcl::make_shared<pcl::PointCloud<MedialPoint>>();
  sb.compute(*medial);
  const Surface::ConstPtr surface = Surface::create(mesh);
  pcl::PointCloud<MedialPoint> out1, out2;
  GeodesicTangents t1, t2;
  GeodesicImportance gi;
  gi.setInputCloud(medial);
  gi.setSurface(surface);
  gi.setNumberOfThreads(1);
  gi.compute(out1, t1);
  gi.setNumberOfThreads(2);
  gi.compute(out2, t2);
  ASSERT_EQ(t1.tied.size(), out1.size());
  std::size_t tied = 0;
  for (std::size_t i = 0; i < out1.size(); ++i) {
    ASSERT_EQ(out1[i].importance, out2[i].importance);
    ASSERT_EQ(t1.t1[i], t2.t1[i]);
    ASSERT_EQ(t1.tied[i], t2.tied[i]);
    tied += t1.tied[i];
  }
  EXPECT_GT(tied, 0u);
  // Torus: every ball touches a whole cross-section circle; with the farthest contact as f2,
  // every geodesic goes half around the tube: rho = pi r, the contact at most one of the
  // tube's 40 segments (5% of pi r) short of the antipode, plus 1% for the polygon.
  for (const auto& p : out1) {
    if (p.isValid()) {
      ASSERT_NEAR(p.importance, kPi * 0.3, 0.06 * kPi * 0.3);
    }
  }
}

namespace {
pcl::PointCloud<MedialPoint> importance(const TriangleMesh& mesh,
                                        const pcl::PointCloud<MedialPoint>::Ptr& medial,
                                        bool pruning, double anchors,
                                        GeodesicImportanceStats* stats = nullptr,
                                        bool shared = true) {
  GeodesicImportance gi;
  gi.setInputCloud(medial);
  gi.setSurface(Surface::create(mesh));
  gi.setPruning(pruning);
  gi.setAnchorSpacing(anchors);
  gi.setSharedSources(shared);
  pcl::PointCloud<MedialPoint> out;
  GeodesicTangents t;
  gi.compute(out, t);
  if (stats) *stats = gi.getStats();
  return out;
}
pcl::PointCloud<MedialPoint>::Ptr medialOf(const TriangleMesh& mesh) {
  ShrinkingBallMedialAxis<pcl::PointNormal> sb;
  sb.setInputCloud(toPointNormalCloud(mesh));
  auto medial = pcl::make_shared<pcl::PointCloud<MedialPoint>>();
  sb.compute(*medial);
  return medial;
}
}  // namespace

// Pruning by the edge-path upper bound is an exact speed-up: rho is the same, bit for bit. So is a
// multi-target march with anchor cells too small to hold two sources.
TEST(GeodesicImportance, PruningDoesNotChangeRho) {
  for (const TriangleMesh& mesh :
       {shapes::ellipsoid(2, 1.2, 0.6, 4), shapes::torus(1.0, 0.3, 96, 32),
        shapes::doubleTorus(1.0, 0.35, 0.1)}) {
    const auto medial = medialOf(mesh);
    GeodesicImportanceStats pruned_stats, plain_stats;
    const auto plain = importance(mesh, medial, false, 0, &plain_stats);
    const auto pruned = importance(mesh, medial, true, 0, &pruned_stats);
    for (std::size_t i = 0; i < plain.size(); ++i)
      ASSERT_EQ(plain[i].importance, pruned[i].importance) << i;
    EXPECT_EQ(pruned_stats.pruning_fallbacks, 0u);
    // Without shared sources (every pair from its smaller vertex), pruned or not, and as anchors.
    const auto one_by_one = importance(mesh, medial, false, 0, nullptr, false);
    const auto one_by_one_pruned = importance(mesh, medial, true, 0, nullptr, false);
    for (std::size_t i = 0; i < plain.size(); ++i) {
      ASSERT_EQ(one_by_one[i].importance, one_by_one_pruned[i].importance) << i;
      ASSERT_EQ(one_by_one[i].importance, plain[i].importance) << i;
    }
    // Anchors: pruning their multi-target marches changes nothing either.
    const auto anchors = importance(mesh, medial, false, 0.02),
               anchors_pruned = importance(mesh, medial, true, 0.02);
    for (std::size_t i = 0; i < plain.size(); ++i)
      ASSERT_EQ(anchors[i].importance, anchors_pruned[i].importance) << i;
  }
}

// Shared sources: one march serves every pair that starts at its vertex. rho is the same, bit
// for bit, and there are fewer marches.
TEST(GeodesicImportance, SharedSourcesKeepRhoWithFewerMarches) {
  for (const TriangleMesh& mesh :
       {shapes::ellipsoid(2, 1.2, 0.6, 4), shapes::doubleTorus(1.0, 0.35, 0.1)}) {
    const auto medial = medialOf(mesh);
    GeodesicImportanceStats shared_stats, alone_stats;
    const auto shared = importance(mesh, medial, true, 0, &shared_stats, true);
    const auto alone = importance(mesh, medial, true, 0, &alone_stats, false);
    EXPECT_LT(shared_stats.marched_pairs, alone_stats.marched_pairs);
    EXPECT_EQ(shared_stats.pruning_fallbacks, 0u);
    EXPECT_EQ(shared_stats.valid, alone_stats.valid);
    for (std::size_t i = 0; i < alone.size(); ++i)
      ASSERT_EQ(shared[i].importance, alone[i].importance) << i;
  }
}

// Anchors are an approximation: on the ellipsoid at 10K vertices with cells of 1% of the
// diagonal, measured errors relative to the largest rho: max 0.73%, mean 0.036% (3,694 marches for
// 10,232 pairs; a cell serves its pairs from either end, so part of it is the FMM's asymmetry).
TEST(GeodesicImportance, AnchorApproximationErrorIsSmall) {
  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 5);
  const auto medial = medialOf(mesh);
  const auto exact =
      importance(mesh, medial, true, 0, nullptr, false);  // each pair from its first vertex
  GeodesicImportanceStats stats;
  const auto approx = importance(mesh, medial, true, 0.01, &stats);
  EXPECT_LT(stats.marched_pairs, stats.unique_pairs);
  double max_rho = 0, worst = 0, mean = 0;
  for (const auto& p : exact) max_rho = std::max(max_rho, double(p.importance));
  for (std::size_t i = 0; i < exact.size(); ++i) {
    const double e = std::abs(approx[i].importance - exact[i].importance) / max_rho;
    worst = std::max(worst, e);
    mean += e / exact.size();
  }
  std::printf("anchors 0.01: %zu of %zu pairs marched, max %.4f mean %.6f of the largest rho\n",
              stats.marched_pairs, stats.unique_pairs, worst, mean);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(mean, 5e-4);
}

// The kernels of the importance stage on a few points.
TEST(ImportanceKernels, UniquePairsCountEachUnorderedPairOnce) {
  pcl::PointCloud<MedialPoint> cloud;
  auto point = [](int f1, int f2) {
    MedialPoint p;
    p.x = p.y = p.z = 0;
    p.radius = 1;
    p.f1 = f1;
    p.f2 = f2;
    return p;
  };
  cloud.push_back(point(5, 2));
  cloud.push_back(point(2, 5));
  cloud.push_back(point(1, 3));
  cloud.push_back(MedialPoint::invalid(4));
  const std::vector<int> all = {0, 1, 2, 3};
  const importance_kernels::PairTable t = importance_kernels::uniquePairs(cloud, all, 6);
  ASSERT_EQ(t.pairs.size(), 2u);
  EXPECT_EQ(t.pairs[0].a, 1);
  EXPECT_EQ(t.pairs[0].b, 3);
  EXPECT_EQ(t.pairs[1].a, 2);
  EXPECT_EQ(t.pairs[1].b, 5);
  ASSERT_EQ(t.keyed.size(), 3u);  // the invalid point reads nothing
  EXPECT_EQ(t.pair_of, (std::vector<int>{0, 1, 1}));
  EXPECT_THROW(importance_kernels::uniquePairs(cloud, all, 5), Error);  // vertex 5 of 5
}

TEST(ImportanceKernels, GroupsBySourceLargestFirst) {
  const std::vector<importance_kernels::FeaturePair> pairs = {{0, 4}, {1, 2}, {1, 3},
                                                              {1, 5}, {2, 3}, {2, 6}};
  const auto groups = importance_kernels::groupPairsBySource(pairs);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0].source, 1);
  EXPECT_EQ(groups[0].pairs, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(groups[1].source, 2);  // stable: 2 before 0 by size, 0 last
  EXPECT_EQ(groups[2].source, 0);
}

// Two clusters of ends 10 apart, cells of 1: all pairs between them are one march, however
// they are oriented; a pair inside one cell is covered too.
TEST(ImportanceKernels, CellCoverGroupsPairsByTheirCells) {
  const std::vector<Eigen::Vector3d> V = {
      {0.1, 0.1, 0.1}, {0.2, 0.3, 0.1}, {10.1, 0.1, 0.1}, {10.3, 0.2, 0.4}, {0.4, 0.4, 0.4}};
  const std::vector<importance_kernels::FeaturePair> pairs = {{0, 2}, {1, 3}, {2, 1}, {0, 4}};
  const importance_kernels::CellCover c = importance_kernels::coverPairsByCells(pairs, V, 1.0);
  ASSERT_EQ(c.groups.size(), 1u);  // the cell near the origin holds an end of all four
  EXPECT_EQ(c.groups[0].size(), 4u);
  EXPECT_TRUE(c.a_near[0]);
  EXPECT_FALSE(c.a_near[2]);  // pair (2, 1): its end b = 1 is the one in the group's cell
  // With tiny cells a cell is one vertex: pairs that share an end share a march (vertex 0 has
  // pairs 0 and 3, vertex 1 pairs 1 and 2).
  EXPECT_EQ(importance_kernels::coverPairsByCells(pairs, V, 1e-3).groups.size(), 2u);
}

// The trace's kernels on a flat grid (unsheared, 20 x 20 cells of 0.05): the geodesic between
// two vertices is their segment. The face walk must reach the source (traced), stay within an
// edge length of the segment, run from target to source, and both end tangents must
// point along the chord (into the path).
TEST(FastMarching, TraceOnAPlaneFollowsTheSegment) {
  const TriangleMesh grid = shearedGrid(20, 0.0);
  auto fm = std::make_shared<FastMarchingMesh>(grid);
  FastMarchingQuery q(fm);
  const int source = 2 * 21 + 3, target = 17 * 21 + 15;  // not along a grid line or diagonal
  const GeodesicPath path = q.path(source, target);
  ASSERT_TRUE(path.traced);
  const Eigen::Vector3d a = grid.vertices[source], b = grid.vertices[target];
  EXPECT_NEAR(path.length, (b - a).norm(), 0.02 * (b - a).norm());
  ASSERT_GE(path.polyline.size(), 3u);
  EXPECT_EQ(path.polyline.front(), b);
  EXPECT_EQ(path.polyline.back(), a);
  const Eigen::Vector3d u = (b - a).normalized();
  double worst = 0;
  for (const auto& p : path.polyline) {
    const Eigen::Vector3d d = p - a;
    worst = std::max(worst, (d - d.dot(u) * u).norm());
  }
  EXPECT_LT(worst, 0.05);  // one edge length (measured 0.027: first-order FMM)
  EXPECT_GT(path.source_tangent.dot(u), 0.99);
  EXPECT_GT(path.target_tangent.dot(-u), 0.99);
  // The descent never climbs: the polyline's distance to the source shrinks along it (to the
  // segment's projection, up to the walk's wobble across edges).
  for (std::size_t i = 1; i < path.polyline.size(); ++i)
    EXPECT_LE((path.polyline[i] - a).dot(u), (path.polyline[i - 1] - a).dot(u) + 0.01);
}

// Ties: two shortest geodesics of equal length join a point's feature points exactly where the
// point lies on the curve skeleton (the paths then loop around the shape). On a torus, a ball
// whose far contact is the opposite point of the tube has two, one each way round. An
// ellipsoid's sheet has its curve skeleton on the major axis (y = 0): points off it have one
// shortest path, over the nearer half of the rim, and are not tied.
TEST(GeodesicImportance, TiesMarkTheCurveSkeleton) {
  auto importance = [](const TriangleMesh& mesh, pcl::PointCloud<MedialPoint>& out,
                       double anchors = 0) {
    GeodesicImportance gi;
    gi.setInputCloud(medialOf(mesh));
    gi.setSurface(Surface::create(mesh));
    gi.setAnchorSpacing(anchors);
    GeodesicTangents tangents;
    gi.compute(out, tangents);
    EXPECT_EQ(tangents.tied.size(), out.size());
    std::size_t tied = 0;
    for (auto t : tangents.tied) tied += t;
    EXPECT_EQ(gi.getStats().tied, tied);
    return tangents;
  };
  {
    // The 96 x 32 torus: a ball centred on the core circle touches its whole 32-gon ring, and
    // the farthest contact is the opposite vertex (rho = half the ring's perimeter, 0.941); on
    // the inner side the adjacent rings, tilted, cut the ball smaller, its far contact is not
    // opposite (rho 0.47 to 0.76), and one path is the shorter.
    const TriangleMesh torus = shapes::torus(1.0, 0.3, 96, 32);
    pcl::PointCloud<MedialPoint> out;
    const GeodesicTangents t = importance(torus, out);
    const double half_ring = 32 * 0.3 * std::sin(kPi / 32);
    std::size_t valid = 0, tied = 0, opposite = 0, mismatched = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!out[i].isValid()) continue;
      ++valid;
      tied += t.tied[i];
      const bool is_opposite = out[i].importance > 0.99 * half_ring;
      opposite += is_opposite;
      mismatched += is_opposite != bool(t.tied[i]);
    }
    std::printf("torus: %zu of %zu points tied, %zu with opposite feature points\n", tied, valid,
                opposite);
    EXPECT_EQ(mismatched, 0u);
    EXPECT_GE(opposite, valid / 4);
    // Anchors: the march to the far end starts at the anchor, not at the near end, and its
    // field's ridge passes near, not through, the far end.
    pcl::PointCloud<MedialPoint> approx;
    const GeodesicTangents ta = importance(torus, approx, 0.01);
    std::size_t same = 0, tied_approx = 0;
    for (std::size_t i = 0; i < out.size(); ++i)
      if (out[i].isValid()) {
        same += ta.tied[i] == t.tied[i];
        tied_approx += ta.tied[i];
      }
    std::printf("torus, anchors 0.01: %zu tied, %zu of %zu points as exact\n", tied_approx, same,
                valid);
    EXPECT_GE(same, 0.99 * valid);  // measured: all 3,072
  }
  {
    const TriangleMesh ellipsoid = shapes::ellipsoid(2, 1.2, 0.6, 4);
    pcl::PointCloud<MedialPoint> out;
    const GeodesicTangents t = importance(ellipsoid, out);
    std::size_t tied = 0, central = 0;
    double worst_y = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!out[i].isValid()) continue;
      if (std::abs(out[i].x) < 0.5 && std::abs(out[i].y) < 0.02) ++central;
      if (!t.tied[i]) continue;
      ++tied;
      worst_y = std::max(worst_y, double(std::abs(out[i].y)));
    }
    std::printf(
        "ellipsoid: %zu tied (%zu points within 0.02 of the axis, |x| < 0.5), |y| <= %.4f\n", tied,
        central, worst_y);
    EXPECT_GT(tied, 0.5 * central);
    EXPECT_LE(worst_y, 0.1);  // about 1.5 edge lengths of the 2,562-vertex mesh
  }
}
