#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/kd_tree.h"
#include "medskel/common/quaternary_heap.h"
#include "medskel/common/sha256.h"
#include "medskel/common/shapes.h"
#include "medskel/common/stdout_capture.h"
#include "medskel/common/surface.h"
#include "medskel/common/triangle_mesh.h"

using namespace medskel;

TEST(Geometry, ClosestPointOnTriangleRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  // Interior: straight down onto the plane.
  EXPECT_TRUE(
      closestPointOnTriangle({0.25, 0.25, 3}, a, b, c).isApprox(Eigen::Vector3d(0.25, 0.25, 0)));
  // Vertex regions.
  EXPECT_TRUE(closestPointOnTriangle({-1, -1, 0}, a, b, c).isApprox(a));
  EXPECT_TRUE(closestPointOnTriangle({2, -0.5, 1}, a, b, c).isApprox(b));
  // Edge region of the hypotenuse: (1,1,0) projects to (0.5,0.5,0).
  EXPECT_TRUE(closestPointOnTriangle({1, 1, 0}, a, b, c).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  // Edge ab.
  EXPECT_TRUE(closestPointOnTriangle({0.3, -2, 0}, a, b, c).isApprox(Eigen::Vector3d(0.3, 0, 0)));
  // Degenerate (collinear) triangle falls back to its segments.
  EXPECT_TRUE(closestPointOnTriangle({0.5, 1, 0}, a, b, Eigen::Vector3d(2, 0, 0))
                  .isApprox(Eigen::Vector3d(0.5, 0, 0)));
}

TEST(Geometry, CornerAngle) {
  EXPECT_NEAR(cornerAngle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), kPi / 2, 1e-12);
  EXPECT_NEAR(cornerAngle({0, 0, 0}, {1, 0, 0}, {1, std::sqrt(3.0), 0}), kPi / 3, 1e-12);
}

TEST(TriangleMesh, TetrahedronTopology) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const auto s = computeStatistics(m);
  EXPECT_EQ(s.edges, 6);
  EXPECT_EQ(s.euler_characteristic, 2);
  EXPECT_EQ(s.genus, 0);
  EXPECT_EQ(s.boundary_edges, 0);
  EXPECT_NEAR(signedVolume(m), 1.0 / 6.0, 1e-12);
  const auto adj = buildAdjacency(m);
  for (int v = 0; v < 4; ++v) {
    EXPECT_EQ(adj.degree(v), 3);
    EXPECT_EQ(adj.face_offsets[v + 1] - adj.face_offsets[v], 3);
  }
  // An open tetrahedron (one face removed) has 3 boundary edges and no genus.
  m.faces.pop_back();
  const auto open = computeStatistics(m);
  EXPECT_EQ(open.boundary_edges, 3);
  EXPECT_EQ(open.genus, -1);
}

struct ShapeCase {
  const char* name;
  TriangleMesh mesh;
  int genus;
  double volume;   // closed form
  double rel_tol;  // polyhedral volume is below the smooth one by O(h^2)
};

// The stages' frame: the box centre rounded to h = 2^floor(log2(diagonal / 8)). A centred
// shape is not moved; a translate by a multiple of h gets the origin moved by exactly that,
// also when the centre sits on a tie (c / h = k + 1/2), where round() would pick differently
// for negative and positive k.
TEST(TriangleMesh, FrameOriginMovesExactlyWithTheShape) {
  const std::vector<Eigen::Vector3d> box = {{-1, -0.5, -0.25}, {1, 0.5, 0.25}};  // diag 2.29
  EXPECT_TRUE(frameOrigin(box).isZero());                                        // h = 0.25
  EXPECT_TRUE(frameOrigin({}).isZero());
  EXPECT_TRUE(frameOrigin({{3, 4, 5}, {3, 4, 5}}).isZero());                   // no extent
  const std::vector<Eigen::Vector3d> tie = {{-1.125, -1, -1}, {0.875, 0, 0}};  // centre -0.125
  ASSERT_EQ(frameOrigin(tie), Eigen::Vector3d(0, -0.5, -0.5));                 // -0.5 h -> 0
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(3e5, 5e6, 10), Eigen::Vector3d(-7e6, 0.25, -1e5)}) {
    for (const auto& shape : {box, tie}) {
      std::vector<Eigen::Vector3d> moved = shape;
      for (auto& p : moved) p += t;
      EXPECT_EQ(frameOrigin(moved), frameOrigin(shape) + t) << t.transpose();
    }
  }
  // Off-centre by more than h / 2: moved to the nearest multiple of h.
  const std::vector<Eigen::Vector3d> off = {{9.9, 0, 0}, {11.9, 1, 0.5}};  // centre 10.9, h 0.25
  EXPECT_EQ(frameOrigin(off), Eigen::Vector3d(11.0, 0.5, 0.25));
  // `far` says what localFrameOrigin says: beyond 100 diagonals (here 2.29) from the origin.
  for (const Eigen::Vector3d& t : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 228, 0),
                                   Eigen::Vector3d(0, 230, 0), Eigen::Vector3d(3e5, 5e6, 10)}) {
    std::vector<Eigen::Vector3d> moved = box;
    for (auto& p : moved) p += t;
    bool far = true;
    frameOrigin(moved, &far);
    EXPECT_EQ(far, !localFrameOrigin(moved).isZero()) << t.transpose();
    EXPECT_EQ(far, t.norm() > 229) << t.transpose();
  }
}

TEST(Shapes, TopologyAndVolumeMatchClosedForms) {
  const double a = 2, b = 1.2, c = 0.6;
  std::vector<ShapeCase> cases;
  cases.push_back({"sphere", shapes::sphere(1.0, 4), 0, 4.0 / 3 * kPi, 0.005});
  cases.push_back(
      {"ellipsoid", shapes::ellipsoid(a, b, c, 4), 0, 4.0 / 3 * kPi * a * b * c, 0.005});
  cases.push_back(
      {"ellipsoidUV", shapes::ellipsoidUV(a, b, c, 96, 48), 0, 4.0 / 3 * kPi * a * b * c, 0.005});
  cases.push_back({"torus", shapes::torus(1.0, 0.3, 96, 32), 1, 2 * kPi * kPi * 1.0 * 0.09, 0.01});
  cases.push_back({"capsule", shapes::capsule(0.3, 1.0, 48, 12, 24), 0,
                   kPi * 0.09 * 2.0 + 4.0 / 3 * kPi * 0.027, 0.01});
  cases.push_back({"cylinder", shapes::cylinder(0.5, 1.0, 64, 16, 4), 0, kPi * 0.25 * 2.0, 0.005});
  cases.push_back({"box", shapes::box(1.0, 0.7, 0.4, 0.1), 0, 8 * 1.0 * 0.7 * 0.4, 1e-9});
  // Two solid tori of tube radius r touching at the origin: volume of two tori minus the overlap,
  // so only bounded above here; the genus is the point.
  cases.push_back({"double_torus", shapes::doubleTorus(1.0, 0.35, 0.05), 2,
                   2 * 2 * kPi * kPi * 1.0 * 0.35 * 0.35, 0.10});
  // Failure-class generators keep the shape: the raw marching-tetrahedra genus 2, a torus with
  // ring segments varying 100:1 (coarse ones cut the tube's volume a little more).
  cases.push_back({"raw double_torus", shapes::doubleTorus(1.0, 0.35, 0.05, 0), 2,
                   2 * 2 * kPi * kPi * 1.0 * 0.35 * 0.35, 0.10});
  cases.push_back(
      {"graded torus", shapes::torus(1.0, 0.3, 400, 32, 100), 1, 2 * kPi * kPi * 1.0 * 0.09, 0.01});
  for (auto& sc : cases) {
    SCOPED_TRACE(sc.name);
    const auto s = computeStatistics(sc.mesh);
    EXPECT_EQ(s.components, 1);
    EXPECT_EQ(s.boundary_edges, 0);
    EXPECT_EQ(s.nonmanifold_edges, 0);
    EXPECT_EQ(s.genus, sc.genus);
    const double vol = signedVolume(sc.mesh);
    EXPECT_GT(vol, 0.0) << "outward orientation";
    EXPECT_NEAR(vol, sc.volume, sc.rel_tol * sc.volume);
    ASSERT_EQ(sc.mesh.normals.size(), sc.mesh.vertices.size());
    for (const auto& n : sc.mesh.normals) ASSERT_NEAR(n.norm(), 1.0, 1e-9);
  }
}

// The graded torus's ring segments: the longest 100 times the shortest (within the sampling of
// the cosine by 400 segments).
TEST(Shapes, GradedTorusSegmentsSpanTheRatio) {
  const TriangleMesh m = shapes::torus(1.0, 0.3, 400, 8, 100);
  double lo = 1e9, hi = 0;
  for (int i = 0; i < 400; ++i) {
    const double d = (m.vertices[((i + 1) % 400) * 8] - m.vertices[i * 8]).norm();
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_NEAR(hi / lo, 100, 5);
}

TEST(Shapes, SphereNormalsPointOutward) {
  const auto m = shapes::sphere(2.0, 3);
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    EXPECT_NEAR(m.vertices[i].norm(), 2.0, 1e-12);
    EXPECT_GT(m.normals[i].dot(m.vertices[i].normalized()), 0.999);
  }
}

TEST(Shapes, IcosphereVertexCount) {
  for (int k = 0; k <= 4; ++k)
    EXPECT_EQ(shapes::sphere(1, k).vertices.size(), 10u * (1u << (2 * k)) + 2u);
}

// The kd-tree's queries against brute force on random points, some of them non-finite.
TEST(KdTree3f, QueriesMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> xyz;
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    const float v[3] = {u(rng), u(rng), 0.3f * u(rng)};
    xyz.insert(xyz.end(), v, v + 3);
    xyz.push_back(0.f);  // stride 4
  }
  xyz[4 * 17] = std::numeric_limits<float>::quiet_NaN();
  xyz[4 * 99 + 2] = std::numeric_limits<float>::infinity();
  const KdTree3f tree(xyz.data(), n, 4);
  EXPECT_EQ(tree.size(), static_cast<std::size_t>(n - 2));
  const auto d2 = [&](int i, const float* q) {
    const float* x = &xyz[4 * i];
    return (x[0] - q[0]) * (x[0] - q[0]) + (x[1] - q[1]) * (x[1] - q[1]) +
           (x[2] - q[2]) * (x[2] - q[2]);
  };
  const auto d2d = [&](int i, const float* q) {  // in double, as nearestApart compares
    double s = 0;
    for (int d = 0; d < 3; ++d)
      s += (static_cast<double>(xyz[4 * i + d]) - q[d]) *
           (static_cast<double>(xyz[4 * i + d]) - q[d]);
    return s;
  };
  const auto finite = [&](int i) { return std::isfinite(d2(i, &xyz[0])); };
  for (int t = 0; t < 200; ++t) {
    const float q[3] = {1.2f * u(rng), 1.2f * u(rng), 0.5f * u(rng)};
    std::vector<std::pair<float, int>> all;
    for (int i = 0; i < n; ++i)
      if (finite(i)) all.emplace_back(d2(i, q), i);
    std::sort(all.begin(), all.end());
    float best;
    EXPECT_EQ(tree.nearest(q, &best), all[0].second);
    EXPECT_EQ(tree.nearest(q, nullptr, all[0].second), all[1].second);  // skip
    EXPECT_EQ(tree.nearest(q, nullptr, -1, 0.5f * all[0].first), -1);   // bound
    // Apart from a sample: the nearest itself, and every point within 2 of its distance to the
    // third nearest, are passed over; the bound still holds.
    const float* x0 = &xyz[4 * all[0].second];
    EXPECT_EQ(tree.nearestApart(q, -1, x0, 1e-12, 3e38f), all[1].second);
    EXPECT_EQ(tree.nearestApart(q, all[1].second, x0, 1e-12, 3e38f), all[2].second);
    EXPECT_EQ(tree.nearestApart(q, -1, x0, 1e-12, all[1].first), -1);
    {
      double apart2 = 0;
      for (int j = 1; j < 4; ++j) apart2 = std::max(apart2, d2d(all[j].second, x0));
      int want = -1;
      for (const auto& [d, i] : all)
        if (d2d(i, x0) > apart2) {
          want = i;
          break;
        }
      EXPECT_EQ(tree.nearestApart(q, -1, x0, apart2, 3e38f), want);
      // The same search collecting: the same nearest, and exactly the points (other than the
      // skipped one and x0's duplicates) closer than the collect bound from the front, those
      // up to the outer bound from the back, when at most `cap` in all.
      const int skip = all[5].second;
      const float bound2 = all[12].first, collect2 = all[40].first, outer2 = all[70].first;
      std::vector<int> expect, expect_outer;
      for (const auto& [d, i] : all)
        if (i != skip && d2d(i, x0) > apart2 && d < outer2)
          (d < collect2 ? expect : expect_outer).push_back(i);
      int want_near = -1;
      for (const auto& [d, i] : all)
        if (d < bound2 && i != skip && d2d(i, x0) > apart2) {
          want_near = i;
          break;
        }
      std::vector<float> cx;
      std::vector<int> ci;
      int collected = 0, outer = 0;
      float cd2 = 0;
      const int cap = static_cast<int>(expect.size() + expect_outer.size());
      EXPECT_EQ(tree.nearestApartCollect(q, skip, x0, apart2, bound2, collect2, outer2, cap, cx, ci,
                                         &collected, &outer, &cd2),
                want_near);
      ASSERT_EQ(collected, static_cast<int>(expect.size()));
      ASSERT_EQ(outer, static_cast<int>(expect_outer.size()));
      std::vector<int> got(ci.begin(), ci.begin() + collected);
      std::vector<int> got_outer(ci.begin() + cap - outer, ci.begin() + cap);
      std::sort(got.begin(), got.end());
      std::sort(got_outer.begin(), got_outer.end());
      std::sort(expect.begin(), expect.end());
      std::sort(expect_outer.begin(), expect_outer.end());
      EXPECT_EQ(got, expect);
      EXPECT_EQ(got_outer, expect_outer);
      for (int k = 0; k < cap; ++k)  // the coordinates come with them
        EXPECT_EQ(KdTree3f::distance2(q, &cx[3 * k]), d2(ci[k], q));
      // One point fewer room: no collection, the nearest all the same.
      EXPECT_EQ(tree.nearestApartCollect(q, skip, x0, apart2, bound2, collect2, outer2, cap - 1, cx,
                                         ci, &collected, &outer, &cd2),
                want_near);
      EXPECT_EQ(collected, -1);
      EXPECT_EQ(outer, -1);
    }
    int idx[8];
    float dd[8];
    ASSERT_EQ(tree.knn(q, 8, idx, dd), 8);
    for (int j = 0; j < 8; ++j) {
      EXPECT_EQ(idx[j], all[j].second);
      EXPECT_FLOAT_EQ(dd[j], all[j].first);
    }
    const float r2 = all[25].first;
    std::vector<int> in;
    std::vector<float> ind2;
    tree.radius(q, r2, in, ind2);
    std::sort(in.begin(), in.end());
    std::vector<int> want;
    for (const auto& [d, i] : all)
      if (d <= r2) want.push_back(i);
    std::sort(want.begin(), want.end());
    EXPECT_EQ(in, want);
    // In a ball around c: the farthest from q.
    const float c[3] = {u(rng), u(rng), 0.f}, ball_r2 = 0.09f;
    int far_want = -1;
    double far_d = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!finite(i) || d2(i, c) > ball_r2) continue;
      const double e2 = d2d(i, q);
      if (e2 > far_d) {
        far_d = e2;
        far_want = i;
      }
    }
    double far2 = 0.0;
    EXPECT_EQ(tree.farthestInBall(q, c, ball_r2, -1, &far2), far_want);
    if (far_want >= 0) {
      EXPECT_DOUBLE_EQ(far2, far_d);
    }
    far2 = far_d;  // nothing is farther than the farthest
    EXPECT_EQ(tree.farthestInBall(q, c, ball_r2, -1, &far2), -1);
  }
  const float nan3[3] = {std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f};
  EXPECT_THROW(KdTree3f(nan3, 1), Error);
}

// Interleaved pushes and pops, with repeated keys, come out exactly as from std::priority_queue
// (the orders are total on (key, id)), and the drained tail is sorted.
TEST(QuaternaryHeap, PopsInTheOrderOfAPriorityQueue) {
  using Item = std::pair<double, int>;
  std::vector<Item> heap;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> reference;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> key(0, 99), op(0, 2);
  int pops = 0;
  for (int step = 0; step < 20000; ++step) {
    if (op(rng) > 0 || heap.empty()) {
      const Item item(0.5 * key(rng), step % 37);
      quaternaryHeapPush(heap, item);
      reference.push(item);
    } else {
      ASSERT_EQ(quaternaryHeapPop(heap), reference.top()) << "pop " << pops;
      reference.pop();
      ++pops;
    }
  }
  EXPECT_GT(pops, 5000);
  std::vector<Item> tail;
  while (!heap.empty()) tail.push_back(quaternaryHeapPop(heap));
  EXPECT_EQ(tail.size(), reference.size());
  EXPECT_TRUE(std::is_sorted(tail.begin(), tail.end()));
}

namespace {
CurveSkeleton graphOf(const std::vector<Eigen::Vector3d>& nodes,
                      const std::vector<std::pair<int, int>>& edges) {
  CurveSkeleton s;
  s.nodes = nodes;
  s.radius.assign(nodes.size(), 0.5);
  s.edges = edges;
  return s;
}
}  // namespace

// Branches: paths between junctions and leaves, each edge in exactly one; closed loops whole.
TEST(SkeletonBranches, StarSquareWithChordAndLoop) {
  // A star: centre 0, arms of 2, 1 and 3 unit edges.
  const CurveSkeleton star =
      graphOf({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 2}, {0, 0, 3}},
              {{0, 1}, {1, 2}, {0, 3}, {0, 4}, {4, 5}, {5, 6}});
  const SkeletonBranches b = skeletonBranches(star);
  ASSERT_EQ(b.branches.size(), 3u);
  EXPECT_EQ(b.junctions, std::vector<int>{0});
  std::vector<double> lengths;
  for (const auto& br : b.branches) {
    EXPECT_EQ(br.nodes.front(), 0);
    EXPECT_FALSE(br.closed);
    EXPECT_DOUBLE_EQ(br.mean_radius, 0.5);
    lengths.push_back(br.length);
  }
  std::sort(lengths.begin(), lengths.end());
  EXPECT_EQ(lengths, (std::vector<double>{1, 2, 3}));
  // A unit square with a chord (0, 2): two junctions, three branches of lengths 2, 2, sqrt 2.
  const CurveSkeleton square = graphOf({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                                       {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}});
  const SkeletonBranches q = skeletonBranches(square);
  EXPECT_EQ(q.junctions, (std::vector<int>{0, 2}));
  ASSERT_EQ(q.branches.size(), 3u);
  double total = 0;
  for (const auto& br : q.branches) total += br.length;
  EXPECT_NEAR(total, 4 + std::sqrt(2.0), 1e-12);
  const SkeletonForest f = skeletonForest(square);
  EXPECT_EQ(f.trees, 1);
  EXPECT_EQ(f.cut_edges.size(), 2u);  // E - V + C = 5 - 4 + 1
  EXPECT_EQ(f.parent[0], -1);
  for (std::size_t k = 1; k < f.order.size(); ++k) {
    const int v = f.order[k];
    const auto at = std::find(f.order.begin(), f.order.end(), f.parent[v]);
    EXPECT_LT(at - f.order.begin(), static_cast<long>(k));  // parents first
  }
  // A loop of degree-2 nodes is one closed branch; an isolated node is listed.
  const CurveSkeleton loop = graphOf({{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {5, 5, 5}},
                                     {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  const SkeletonBranches l = skeletonBranches(loop);
  ASSERT_EQ(l.branches.size(), 1u);
  EXPECT_TRUE(l.branches[0].closed);
  EXPECT_EQ(l.branches[0].nodes.size(), 5u);
  EXPECT_NEAR(l.branches[0].length, 4 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(l.isolated, std::vector<int>{4});
  EXPECT_EQ(skeletonForest(loop).trees, 2);
  EXPECT_EQ(loop.cycles(), 1);
}

// FIPS 180-4 test vectors, and the padding's block boundaries (55, 56, 64 bytes).
TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_NE(sha256Hex(std::string(55, 'x')), sha256Hex(std::string(56, 'x')));
  EXPECT_NE(sha256Hex(std::string(63, 'x')), sha256Hex(std::string(64, 'x')));
}

// The one CSR builder: values grouped by key, each key's in the pairs' order; empty keys have
// empty ranges.
TEST(Csr, GroupsValuesByKeyInOrder) {
  std::vector<int> offsets, values;
  buildCsr(4, {{2, 10}, {0, 11}, {2, 12}, {0, 13}, {3, 14}}, offsets, values);
  EXPECT_EQ(offsets, (std::vector<int>{0, 2, 2, 4, 5}));
  EXPECT_EQ(values, (std::vector<int>{11, 13, 10, 12, 14}));
  buildCsr(2, {}, offsets, values);
  EXPECT_EQ(offsets, (std::vector<int>{0, 0, 0}));
  EXPECT_TRUE(values.empty());
}

namespace {
// A derived structure that counts how often it is built.
struct CountedDerived {
  static int built;
  explicit CountedDerived(const Surface& s) : vertices(s.numVertices()) { ++built; }
  std::size_t vertices;
};
int CountedDerived::built = 0;
}  // namespace

// One Surface: the views and the incidence are built once and equal the free functions';
// derived structures are built on first use, shared after, and keep the surface alive.
TEST(Surface, BuildsEachViewOnceAndSharesDerivedStructures) {
  TriangleMesh torus = shapes::torus(1.0, 0.3, 24, 12);
  torus.normals.clear();  // the surface computes them
  Surface::ConstPtr s = Surface::create(torus);
  ASSERT_EQ(s->normals().size(), torus.vertices.size());
  TriangleMesh with_normals = torus;
  computeVertexNormals(with_normals);
  EXPECT_EQ(s->normals(), with_normals.normals);
  const MeshAdjacency adj = buildAdjacency(torus);
  EXPECT_EQ(s->adjacency().neighbours, adj.neighbours);
  EXPECT_EQ(s->adjacency().vertex_faces, adj.vertex_faces);
  EXPECT_DOUBLE_EQ(s->diagonal(), boundingBoxDiagonal(torus.vertices));
  ASSERT_EQ(s->cloud()->size(), torus.vertices.size());
  ASSERT_EQ(s->polygons()->size(), torus.faces.size());
  EXPECT_EQ((*s->polygons())[7].vertices[2], static_cast<std::uint32_t>(torus.faces[7][2]));
  EXPECT_FLOAT_EQ((*s->cloud())[5].normal_y, static_cast<float>(with_normals.normals[5].y()));

  CountedDerived::built = 0;
  std::shared_ptr<const CountedDerived> first = s->derived<CountedDerived>();
  std::shared_ptr<const CountedDerived> second = s->derived<CountedDerived>();
  EXPECT_EQ(CountedDerived::built, 1);
  EXPECT_EQ(first.get(), second.get());
  EXPECT_EQ(first->vertices, torus.vertices.size());
  // The derived pointer shares the surface's ownership: 1 (s) + 2 (first, second).
  EXPECT_EQ(s.use_count(), 3);
  std::weak_ptr<const Surface> weak = s;
  s.reset();
  EXPECT_FALSE(weak.expired());  // first and second still hold it
  first.reset();
  second.reset();
  EXPECT_TRUE(weak.expired());
}

TEST(Surface, RejectsFacesOutsideTheVertices) {
  TriangleMesh m = shapes::sphere(1.0, 1);
  m.faces.push_back({0, 1, static_cast<int>(m.vertices.size())});
  EXPECT_THROW(Surface::create(m), Error);
}

// What is printed while a capture lives is counted and does not reach standard output; after
// finish() standard output is back.
TEST(StdoutCapture, CountsAndHidesWhatIsPrinted) {
  ::testing::internal::CaptureStdout();
  long lines = 0;
  {
    StdoutCapture capture;
    EXPECT_TRUE(capture.active());
    std::printf("one\ntwo\n");
    std::fflush(stdout);
    std::printf("three\n");
    lines = capture.finish();
    EXPECT_FALSE(capture.active());
    EXPECT_EQ(capture.finish(), 0);  // once
  }
  std::printf("after\n");
  {
    StdoutCapture off(false);
    EXPECT_FALSE(off.active());
    std::printf("shown\n");
    EXPECT_EQ(off.finish(), 0);
  }
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(lines, 3);
  EXPECT_EQ(out, "after\nshown\n");
}
