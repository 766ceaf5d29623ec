#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/shapes.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/ply.h"
#include "medskel/pipeline/pipeline.h"
#include "test_support.h"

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
// is a tree with one component; every node is within 0.03 of the segment (0.5% of the
// diagonal) and inside the shape, and the nodes cover at least 65% of the segment's length
// (measured 70%: the geodesic field's x component drains the tips inwards until the field
// turns singular, at |x| ~ 0.97).
TEST(CurveSkeleton, EllipsoidIsTheSegment) {
  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 4);
  const auto res = run(mesh);
  const CurveSkeleton& cs = res.curve_skeleton;
  EXPECT_EQ(cs.components(), 1);
  EXPECT_EQ(cs.cycles(), 0);
  double lo = 0, hi = 0;
  for (const auto& p : cs.nodes) {
    ASSERT_LT(std::hypot(p.y(), p.z()), 0.03);
    ASSERT_LE(std::abs(p.x()), 1.375 + 0.03);
    ASSERT_LE((p.array() / Eigen::Array3d(2, 1.2, 0.6)).matrix().norm(), 1.0);
    lo = std::min(lo, p.x());
    hi = std::max(hi, p.x());
  }
  EXPECT_GE(hi - lo, 0.65 * 2.75);
  // Node radius: the inscribed radius c*sqrt(1 - x^2/(a^2-c^2)) of the ball at the node,
  // within 0.05 (the graph's nodes sit on the axis, their radius is the distance to the mesh).
  for (std::size_t i = 0; i < cs.nodes.size(); ++i) {
    const double x = cs.nodes[i].x();
    EXPECT_NEAR(cs.radius[i], 0.6 * std::sqrt(1 - x * x / (4 - 0.36)), 0.05);
  }
}

// A flat box a x b x c (half-axes, a > b > 2c) is a sheet whose curve skeleton is its mid
// rectangle's medial axis: a segment along x with junctions near x = +-(a - b) and one branch
// from each to each of its two corners. Before leaf branches running along another were merged
// (curve.branch_overlap) the corners had fans of near-parallel branches: 17, 7, 10 and 6 leaves
// on these four boxes; now 4, one per quadrant, and two junctions of degree 3, one each side,
// on the axis, |x| within 0.11 of a - b (measured 0.005 to 0.107).
TEST(CurveSkeleton, FlatBoxIsASegmentWithACornerBranchEach) {
  struct Box {
    double a, b, c, cells;
  };
  for (const Box& box :
       {Box{1, 0.6, 0.3, 12}, Box{1, 0.6, 0.3, 20}, Box{1, 0.5, 0.25, 16}, Box{1, 0.8, 0.2, 16}}) {
    SCOPED_TRACE(testing::Message() << box.a << " x " << box.b << " x " << box.c << ", "
                                    << box.cells << " cells per unit");
    const CurveSkeleton cs = run(shapes::box(box.a, box.b, box.c, 1.0 / box.cells)).curve_skeleton;
    EXPECT_EQ(cs.components(), 1);
    EXPECT_EQ(cs.cycles(), 0);
    std::vector<int> degree(cs.nodes.size(), 0);
    for (const auto& [u, v] : cs.edges) ++degree[u], ++degree[v];
    int quadrant_leaves[4] = {0, 0, 0, 0}, junctions[2] = {0, 0};
    for (std::size_t i = 0; i < cs.nodes.size(); ++i) {
      const Eigen::Vector3d& p = cs.nodes[i];
      if (degree[i] == 1) ++quadrant_leaves[(p.x() > 0 ? 1 : 0) + (p.y() > 0 ? 2 : 0)];
      if (degree[i] >= 3) {
        EXPECT_EQ(degree[i], 3);
        ++junctions[p.x() > 0 ? 1 : 0];
        EXPECT_NEAR(std::abs(p.x()), box.a - box.b, 0.11);
        EXPECT_LT(std::hypot(p.y(), p.z()), 0.05);
      }
    }
    for (int q = 0; q < 4; ++q) EXPECT_EQ(quadrant_leaves[q], 1) << "quadrant " << q;
    EXPECT_EQ(junctions[0], 1);
    EXPECT_EQ(junctions[1], 1);
  }
}

// Advection keeps every vertex on the surface-skeleton mesh it started from: the distance of
// each advected vertex to the initial M_S (as a set of triangles) stays below 1% of the
// diagonal; the Laplacian passes are the only moves off the fans.
TEST(CurveSkeleton, AdvectionStaysOnTheSurfaceSkeleton) {
  const TriangleMesh mesh = shapes::torus(1.0, 0.35, 64, 24);
  const auto res = run(mesh);
  const TriangleMesh& before = res.surface_skeleton.mesh;
  const TriangleMesh& after = res.collapsed.mesh;
  const double diag = boundingBoxDiagonal(mesh.vertices);
  double worst = 0;
  for (const auto& p : after.vertices) {
    double best = 1e9;
    for (const Face& f : before.faces)
      best = std::min(best, (closestPointOnTriangle(p, before.vertices[f[0]], before.vertices[f[1]],
                                                    before.vertices[f[2]]) -
                             p)
                                .norm());
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.01 * diag);
}

// Real meshes: one component, as many cycles as the genus, and at least 98% of the nodes inside
// the surface (measured with the tie-aware directions: every node inside, hand 177, elk 332,
// knot 300, elephant 318; before them elk had 4 of 325 outside, on resampled chords of long
// graph edges).
TEST(CurveSkeleton, RealMeshesHaveTheirGenusInCycles) {
  for (const char* file : {"hand.off", "elk.off", "knot.off", "elephant.off"}) {
    MEDSKEL_SHARED_MESH_OR_SKIP(path, file);
    const TriangleMesh mesh = loadSurfaceMesh(path);
    const auto res = run(mesh);
    const CurveSkeleton& cs = res.curve_skeleton;
    EXPECT_EQ(cs.components(), 1);
    EXPECT_EQ(cs.cycles(), test::sharedMeshGenus(file));
    std::size_t inside = 0;
    for (const auto& p : cs.nodes) inside += insideClosedMesh(p, mesh) ? 1 : 0;
    EXPECT_GE(inside, 0.98 * cs.nodes.size());
  }
}

// The graph's nodes are evenly spaced along branches (node_spacing x diagonal: every edge at
// most twice that, the median within 20% of it) and no leaf branch is shorter than
// min_branch_length x diagonal.
TEST(CurveSkeleton, NodesAreEvenlySpacedAndShortBranchesPruned) {
  const TriangleMesh mesh = shapes::doubleTorus(1.0, 0.35, 1.0 / 12);
  PipelineParameters p;
  const auto res = runPipeline(mesh, p);
  const CurveSkeleton& cs = res.curve_skeleton;
  const double diag = boundingBoxDiagonal(mesh.vertices), spacing = p.curve.node_spacing * diag;
  std::vector<double> lengths;
  std::vector<std::vector<int>> adj(cs.nodes.size());
  for (const auto& e : cs.edges) {
    lengths.push_back((cs.nodes[e.first] - cs.nodes[e.second]).norm());
    adj[e.first].push_back(e.second);
    adj[e.second].push_back(e.first);
  }
  ASSERT_FALSE(lengths.empty());
  for (double l : lengths) ASSERT_LE(l, 2 * spacing);
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  EXPECT_NEAR(lengths[lengths.size() / 2], spacing, 0.2 * spacing);
  for (std::size_t leaf = 0; leaf < adj.size(); ++leaf) {
    if (adj[leaf].size() != 1) continue;
    double len = 0;
    int prev = static_cast<int>(leaf), cur = adj[leaf][0];
    len += (cs.nodes[prev] - cs.nodes[cur]).norm();
    while (adj[cur].size() == 2) {
      const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
      len += (cs.nodes[cur] - cs.nodes[next]).norm();
      prev = cur;
      cur = next;
    }
    if (adj[cur].size() >= 3) {
      EXPECT_GE(len, p.curve.min_branch_length * diag);
    }
  }
}

// When the exact stage's estimated work exceeds exact_max_mvisits the pipeline uses anchors (and
// says so); below it, or with the limit off, it stays exact; an explicit spacing is kept.
TEST(Pipeline, CostlyExactStagesSwitchToAnchorsWithAWarning) {
  PipelineParameters p;  // 100 million visits
  EXPECT_EQ(effectiveAnchorSpacing(p, 1e8), 0.0);
  EXPECT_EQ(effectiveAnchorSpacing(p, 1.01e8), kAutoAnchorSpacing);
  p.geodesic.anchor_spacing = 0.01;
  EXPECT_EQ(effectiveAnchorSpacing(p, 1e12), 0.01);
  p.geodesic.anchor_spacing = 0;
  p.geodesic.exact_max_mvisits = 0;
  EXPECT_EQ(effectiveAnchorSpacing(p, 1e12), 0.0);

  // The estimate: on a torus (R 1, r 0.3) every pair spans about the tube's diameter 2r, so each
  // counts pi (2r)^2 over the area per vertex 4 pi^2 R r / V.
  const TriangleMesh torus = shapes::torus(1.0, 0.3, 96, 32);
  PipelineParameters exact;
  exact.geodesic.exact_max_mvisits = 0;
  const auto medial = runPipeline(torus, exact, PipelineStage::Medial).medial;
  int pairs = 0;
  for (const auto& q : *medial) pairs += q.isValid();
  const double per_pair = kPi * 0.36 / (4 * kPi * kPi * 0.3 / torus.vertices.size());
  const double estimate = estimateExactVisits(torus, *medial);
  EXPECT_GT(estimate, 0.3 * pairs * per_pair);  // mutual pairs count once
  EXPECT_LT(estimate, 1.05 * pairs * per_pair);

  const TriangleMesh mesh = shapes::ellipsoid(2, 1.2, 0.6, 4);  // 2,562 vertices
  p.geodesic.exact_max_mvisits = 1e-3;                          // 1,000 visits: exceeded
  const auto approx = runPipeline(mesh, p, PipelineStage::Importance);
  ASSERT_EQ(approx.warnings.size(), 1u);
  EXPECT_NE(approx.warnings[0].find("anchors"), std::string::npos) << approx.warnings[0];
  p.geodesic.exact_max_mvisits = 100;
  const auto exact_run = runPipeline(mesh, p, PipelineStage::Importance);
  EXPECT_TRUE(exact_run.warnings.empty());
  // The anchors march fewer pairs: "<marched> of <unique> pairs marched".
  const auto marched = [](const PipelineResult& r) { return std::stol(r.timings.at(1).detail); };
  EXPECT_LT(marched(approx), marched(exact_run));
}

namespace {
// A fingerprint of every output of the pipeline, bit for bit (FNV-1a over the raw bytes).
std::uint64_t fingerprint(const PipelineResult& r) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const auto& p : *r.medial) {
    const float v[5] = {p.x, p.y, p.z, p.radius, p.importance};
    add(v, sizeof v);
    add(&p.f1, sizeof p.f1);
    add(&p.f2, sizeof p.f2);
  }
  for (const auto* t : {&r.tangents->t1, &r.tangents->t2})
    for (const auto& v : *t) add(v.data(), sizeof(float) * 3);
  for (const auto* m : {&r.surface_skeleton, &r.collapsed})
    for (const auto& v : m->mesh.vertices) add(v.data(), sizeof(double) * 3);
  const CurveSkeleton& cs = r.curve_skeleton;
  for (const auto& v : cs.nodes) add(v.data(), sizeof(double) * 3);
  add(cs.radius.data(), cs.radius.size() * sizeof(double));
  add(cs.edges.data(), cs.edges.size() * sizeof(cs.edges[0]));
  add(cs.vertex_to_node.data(), cs.vertex_to_node.size() * sizeof(int));
  return h;
}
}  // namespace

// Same input, same bytes: every mode, exact and approximate, gives identical outputs for 1, 2
// and 4 threads and over two runs. Anchors once depended on the thread count (elk: three
// different curve skeletons for 1, 2 and all threads): a pair whose far end was the march's
// source read a start direction left over from the thread's previous march.
TEST(Determinism, EveryModeIsIdenticalForAnyThreadCountAndRun) {
  struct Mode {
    const char* name;
    std::function<void(PipelineParameters&)> set;
  };
  const Mode modes[] = {
      {"exact", [](PipelineParameters&) {}},
      {"anchors 0.02", [](PipelineParameters& p) { p.geodesic.anchor_spacing = 0.02; }},
      {"anchors 0.05", [](PipelineParameters& p) { p.geodesic.anchor_spacing = 0.05; }},
      {"euclidean guidance", [](PipelineParameters& p) { p.geodesic.euclidean_guidance = true; }},
      {"one march per pair, unpruned",
       [](PipelineParameters& p) {
         p.geodesic.shared_sources = false;
         p.geodesic.pruning = false;
       }},
  };
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  meshes.emplace_back("double torus", shapes::doubleTorus(1.0, 0.35, 0.1));
  if (!test::sharedMesh("elk.off").empty())
    meshes.emplace_back("elk", loadSurfaceMesh(test::sharedMesh("elk.off")));
  for (const auto& [mesh_name, mesh] : meshes)
    for (const Mode& mode : modes) {
      SCOPED_TRACE(mesh_name + ", " + mode.name);
      std::vector<std::uint64_t> prints;
      for (int threads : {1, 2, 4, 2}) {
        PipelineParameters p;
        mode.set(p);
        p.threads = threads;
        prints.push_back(fingerprint(runPipeline(mesh, p)));
      }
      for (std::size_t i = 1; i < prints.size(); ++i)
        EXPECT_EQ(prints[i], prints[0]) << "run " << i;
    }
}

namespace {
// Largest distance from a node of `a` to the nearest edge (or lone node) of `b`.
double directedGraphDistance(const CurveSkeleton& a, const CurveSkeleton& b) {
  double worst = 0;
  for (const auto& p : a.nodes) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& e : b.edges)
      best = std::min(best,
                      (p - closestPointOnSegment(p, b.nodes[e.first], b.nodes[e.second])).norm());
    for (const auto& q : b.nodes) best = std::min(best, (p - q).norm());
    worst = std::max(worst, best);
  }
  return worst;
}
TriangleMesh translated(TriangleMesh m, const Eigen::Vector3d& t) {
  for (auto& v : m.vertices) v += t;
  return m;
}
}  // namespace

// Map frames put shapes 1e5 to 1e7 away from the origin, where float32 loses digits (a unit
// sphere at x = 1e7 lost 144 of its 642 vertices to rounding and got radius 0.5). The stages
// run in a local frame: the skeleton of a translated shape is the skeleton translated. (Not bit
// for bit: translating in double moves a vertex by up to 1e-9, which flips a few float32
// roundings, and on a symmetric torus the graph's tie-breaks amplify that to ~1e-3 of the
// diagonal; without the local frame the positions are quantised to whole units at 1e7.)
TEST(LocalFrame, FarAwayShapesGiveTheTranslatedSkeleton) {
  const Eigen::Vector3d offsets[] = {{3e5, 5e6, 10}, {1e7, 0, 0}, {-2e6, 1e5, -7e6}};
  const TriangleMesh torus = shapes::torus(1.0, 0.3, 48, 16);
  const PipelineResult home = run(torus);
  EXPECT_TRUE(home.origin.isZero());
  const double diagonal = boundingBoxDiagonal(torus.vertices);
  for (const auto& t : offsets) {
    SCOPED_TRACE(t.transpose());
    const PipelineResult away = run(translated(torus, t));
    EXPECT_LT((away.origin - t).norm(), 1e-6);
    EXPECT_EQ(away.curve_skeleton.cycles(), 1);
    CurveSkeleton back = away.curve_skeleton;
    for (auto& n : back.nodes) n -= t;
    EXPECT_LT(directedGraphDistance(back, home.curve_skeleton), 2e-3 * diagonal);
    EXPECT_LT(directedGraphDistance(home.curve_skeleton, back), 2e-3 * diagonal);
    ASSERT_EQ(away.medial->size(), home.medial->size());
    int close = 0, valid = 0;
    for (std::size_t i = 0; i < home.medial->size(); ++i) {
      const MedialPoint &a = (*away.medial)[i], &h = (*home.medial)[i];
      if (!h.isValid() || !a.isValid()) continue;
      ++valid;
      const Eigen::Vector3d pa = a.getVector3fMap().cast<double>() + away.origin - t;
      close += (pa - h.getVector3fMap().cast<double>()).norm() < 1e-4 * diagonal &&
               std::abs(a.radius - h.radius) < 1e-4 * diagonal;
    }
    EXPECT_GE(close, 0.97 * valid);  // the rest are ties between equally near contacts
  }
  // A unit sphere at x = 1e7: every ball as at home, centred on (1e7, 0, 0).
  const TriangleMesh sphere = shapes::sphere(1.0, 3);
  const PipelineResult s0 = runPipeline(sphere, PipelineParameters(), PipelineStage::Medial);
  const PipelineResult s = runPipeline(translated(sphere, Eigen::Vector3d(1e7, 0, 0)),
                                       PipelineParameters(), PipelineStage::Medial);
  int valid = 0;
  for (std::size_t i = 0; i < s.medial->size(); ++i) {
    const MedialPoint& p = (*s.medial)[i];
    if (!p.isValid()) continue;
    ++valid;
    EXPECT_NEAR(p.radius, (*s0.medial)[i].radius, 1e-5);
    EXPECT_LT((p.getVector3fMap().cast<double>() + s.origin - Eigen::Vector3d(1e7, 0, 0)).norm(),
              0.05);
  }
  EXPECT_GT(valid, 600);
  // Saved positions are world positions in double precision.
  const std::string path = test::tempDir() + "/far_medial.ply";
  saveMedialPoints(path, *s.medial, s.origin);
  const PlyData ply = PlyData::read(path);
  ASSERT_NE(ply.column("x"), nullptr);
  EXPECT_EQ(ply.column("x")->type, PlyData::Type::Float64);
  for (std::size_t i = 0; i < ply.num_vertices; ++i) {
    if ((*s.medial)[i].isValid()) {
      EXPECT_NEAR(ply.column("x")->values[i], 1e7, 0.05);
    }
  }
}

// Shapes of genus 1, 2 and 5 with hundreds of zero-area slivers (as CAD exports and marching
// cubes make them) keep their tunnels through cleaning, and the graph has a cycle for each.
TEST(CurveSkeleton, SliversDoNotCostTheGraphItsCycles) {
  struct Case {
    const char* name;
    TriangleMesh mesh;
    int genus;
  };
  const Case cases[] = {{"torus", shapes::torus(1.0, 0.3, 48, 16), 1},
                        {"double torus", shapes::doubleTorus(1.0, 0.35, 0.1), 2},
                        {"plate with 5 holes", shapes::holedPlate(5, 0.35, 0.3, 0.06), 5}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    TriangleMesh m = shapes::withZeroAreaFaces(c.mesh, 300, 0.3, 11);
    MeshCleaningReport report;
    cleanMesh(m, report, c.name);
    ASSERT_EQ(computeStatistics(m).genus, c.genus);
    const PipelineResult r = run(m);
    EXPECT_EQ(r.curve_skeleton.cycles(), c.genus);
    EXPECT_EQ(r.curve_skeleton.components(), 1);
  }
}

// The advection's default length scale is the input surface's diagonal, as in the pipeline
// (it was M_S's diagonal in the class): a class left at its defaults gives the pipeline's mesh.
TEST(CurveSkeletonAdvection, DefaultScaleIsTheSurfaceDiagonal) {
  const TriangleMesh shape = shapes::ellipsoid(2, 1.2, 0.6, 3);
  const PipelineResult r = runPipeline(shape, PipelineParameters());
  const Surface::ConstPtr surface = Surface::create(shape);
  auto advect = [&](double scale) {
    CurveSkeletonAdvection a;
    a.setSkeletonCloud(r.medial, r.tangents);
    a.setSurface(surface);
    if (scale > 0) a.setScale(scale);
    SurfaceSkeletonMesh m = r.surface_skeleton;
    a.extract(m);
    return m.mesh.vertices;
  };
  const auto by_default = advect(0);
  EXPECT_EQ(by_default, r.collapsed.mesh.vertices);
  EXPECT_EQ(by_default, advect(boundingBoxDiagonal(shape.vertices)));
  // The scale matters (so the equalities above can fail): at 100 diagonals every fan counts as
  // collapsed at once and nothing moves.
  EXPECT_NE(by_default, advect(100 * boundingBoxDiagonal(shape.vertices)));
}

namespace {
SkeletonGraph graphOf(const std::vector<Eigen::Vector3d>& pos,
                      const std::vector<std::pair<int, int>>& edges) {
  SkeletonGraph g;
  g.pos = pos;
  g.weight.assign(pos.size(), 1.0);
  g.edges = edges;
  for (int i = 0; i < static_cast<int>(pos.size()); ++i) g.vertex_node.push_back(i);
  return g;
}
}  // namespace

// Step 1 on one triangle: its shortest edge collapses into one node, which sits on the member
// nearest the members' centroid (a tie here: the first); the face is gone, so the other edge
// stays a skeleton edge.
TEST(GraphSteps, CollapseFacesMergesTheShortestEdgeOfAFace) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 3, 0}};
  m.faces = {{0, 1, 2}};
  std::size_t collapsed = 0;
  const SkeletonGraph g = collapseFaces(m, &collapsed);
  EXPECT_EQ(collapsed, 1u);
  ASSERT_EQ(g.pos.size(), 2u);
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.vertex_node[0], g.vertex_node[1]);
  EXPECT_NE(g.vertex_node[0], g.vertex_node[2]);
  EXPECT_EQ(g.pos[g.vertex_node[0]], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(g.pos[g.vertex_node[2]], Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(g.weight[g.vertex_node[0]], 2.0);
  EXPECT_EQ(g.cycles(), 0);
}

// Step 2 on two squares sharing a chord (2 cycles, lengths 3 and 5): with a target of 1 the
// shorter one is contracted into one node at its centre.
TEST(GraphSteps, RemoveSpuriousCyclesContractsTheShortestCycle) {
  SkeletonGraph g = graphOf({{0, 0, 0}, {0.5, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0.5, 1, 0}, {0, 1, 0}},
                            {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 0}, {1, 4}});
  ASSERT_EQ(g.cycles(), 2);
  EXPECT_EQ(removeSpuriousCycles(g, 1), 1);
  EXPECT_EQ(g.cycles(), 1);
  ASSERT_EQ(g.pos.size(), 3u);  // the left square's 4 nodes became 1
  const int centre = g.vertex_node[0];
  EXPECT_NEAR((g.pos[centre] - Eigen::Vector3d(0.25, 0.5, 0)).norm(), 0, 1e-15);
  for (int v : {1, 4, 5}) EXPECT_EQ(g.vertex_node[v], centre);
  EXPECT_EQ(removeSpuriousCycles(g, 1), 0);  // at the target: nothing to do
  EXPECT_EQ(removeSpuriousCycles(g, 0), 1);
  EXPECT_EQ(g.cycles(), 0);
}

// Step 3 on a star: of three arms (1, 1 and 0.1 long) the short one goes into the centre,
// which does not move; a bare path is never pruned.
TEST(GraphSteps, PruneBranchesRemovesShortLeavesOnly) {
  SkeletonGraph g =
      graphOf({{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {0, 0.5, 0}, {0, 1, 0}, {0, 0, 0.1}},
              {{0, 1}, {1, 2}, {0, 3}, {3, 4}, {0, 5}});
  int extra_calls = 0;
  const auto none = [&](const Eigen::Vector3d&) {
    ++extra_calls;
    return 0.0;
  };
  EXPECT_EQ(pruneBranches(g, 0.2, none), 1);
  EXPECT_EQ(g.pos.size(), 5u);
  EXPECT_EQ(g.edges.size(), 4u);
  EXPECT_EQ(g.vertex_node[5], g.vertex_node[0]);
  EXPECT_NEAR(g.pos[g.vertex_node[0]].norm(), 0, 1e-15);
  EXPECT_EQ(extra_calls, 1);  // the long arms, at their one junction
  // Now a path 2 long: with any threshold nothing goes.
  EXPECT_EQ(pruneBranches(g, 10, none), 0);
  EXPECT_EQ(g.pos.size(), 5u);
  // The threshold at the junction can come from extra(): 1.5 there prunes both long arms of a
  // fresh star, one per round.
  SkeletonGraph h = graphOf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 2}}, {{0, 1}, {0, 2}, {0, 3}});
  EXPECT_EQ(pruneBranches(h, 0.2, [](const Eigen::Vector3d&) { return 1.5; }), 1);
  EXPECT_EQ(h.pos.size(), 3u);  // one arm of length 1 went; the rest is a path
}

// Step 3b on a burst: a junction at the origin with eight leaf spokes of lengths 1..8 along
// directions in the plane z = 0 and a loop through (0, 0, +-1) (two branches to one other
// junction): degree 10. With a cap of 6 the four shortest spokes go (radius 0: reach = length),
// the loop stays, every vertex keeps a node; a cap of 3 keeps the loop's two branches (never
// cut) and the longest spoke; off (< 3) nothing changes.
TEST(GraphSteps, CapJunctionDegreeMergesTheLeastReachingLeaves) {
  const auto burst = [] {
    std::vector<Eigen::Vector3d> pos = {{0, 0, 0}};
    std::vector<std::pair<int, int>> edges;
    for (int k = 1; k <= 8; ++k) {
      const double a = 0.7 * k;
      pos.emplace_back(k * std::cos(a), k * std::sin(a), 0);
      edges.emplace_back(0, k);
    }
    pos.push_back({0, 0, 1});   // 9
    pos.push_back({0, 0, -1});  // 10
    pos.push_back({0, 0, 2});   // 11: the loop's other junction, with a leaf 12
    pos.push_back({0, 0, 3});
    edges.insert(edges.end(), {{0, 9}, {9, 11}, {0, 10}, {10, 11}, {11, 12}});
    return graphOf(pos, edges);
  };
  const auto zero = [](const Eigen::Vector3d&) { return 0.0; };
  SkeletonGraph g = burst();
  ASSERT_EQ(g.adjacency()[0].size(), 10u);
  EXPECT_EQ(capJunctionDegree(g, 6, zero), 4);
  EXPECT_EQ(g.pos.size(), 13u - 4u);
  EXPECT_EQ(g.cycles(), 1);
  EXPECT_EQ(g.components(), 1);
  int max_degree = 0;
  for (const auto& a : g.adjacency()) max_degree = std::max(max_degree, int(a.size()));
  EXPECT_EQ(max_degree, 6);
  for (int k = 1; k <= 4; ++k) EXPECT_EQ(g.vertex_node[k], g.vertex_node[0]);  // merged
  for (int k = 5; k <= 8; ++k) EXPECT_NE(g.vertex_node[k], g.vertex_node[0]);  // kept
  SkeletonGraph h = burst();
  EXPECT_EQ(capJunctionDegree(h, 3, zero), 7);  // the loop's two branches and the longest spoke
  EXPECT_EQ(h.cycles(), 1);
  EXPECT_EQ(h.vertex_node[7], h.vertex_node[0]);
  EXPECT_NE(h.vertex_node[8], h.vertex_node[0]);
  SkeletonGraph off = burst();
  EXPECT_EQ(capJunctionDegree(off, 2, zero), 0);
  EXPECT_EQ(off.pos.size(), 13u);
}

// Step 5 on a capsule's axis (radius 0.3 around the segment z in [0, 1], r(x) = 0.3 - the
// distance to the segment): nodes 0.1 apart from z = 0 to the cap's centre z = 1, then a hook
// of four nodes wandering into the cap, whose balls all lie inside the cap centre's (r(x) =
// 0.3 - |x - c|: slack 0). The hook goes, into the node at the cap's centre, which does not
// move; the other end (the next ball 0.1 along is no larger: slack -0.1) stays, as does a
// tapering tip (r falls by half the distance: slack -0.5 x the spacing); 0 = off.
TEST(GraphSteps, TrimNonMaximalTipsRemovesHooksInsideACapsBall) {
  const auto capsule = [](const Eigen::Vector3d& x) {
    const double z = std::clamp(x.z(), 0.0, 1.0);
    return 0.3 - (x - Eigen::Vector3d(0, 0, z)).norm();
  };
  const auto hooked = [] {
    std::vector<Eigen::Vector3d> pos;
    std::vector<std::pair<int, int>> edges;
    for (int k = 0; k <= 10; ++k) pos.emplace_back(0, 0, 0.1 * k);
    for (int k = 1; k <= 4; ++k) pos.emplace_back(0.03 * k, 0.02 * k, 1 + 0.02 * k);
    for (int k = 0; k + 1 < static_cast<int>(pos.size()); ++k) edges.emplace_back(k, k + 1);
    return graphOf(pos, edges);
  };
  SkeletonGraph g = hooked();
  EXPECT_EQ(trimNonMaximalTips(g, capsule, 0.02), 4);
  ASSERT_EQ(g.pos.size(), 11u);
  EXPECT_EQ(g.edges.size(), 10u);
  const int tip = g.vertex_node[10];
  EXPECT_NEAR((g.pos[tip] - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-15);
  for (int v = 11; v <= 14; ++v) EXPECT_EQ(g.vertex_node[v], tip);
  EXPECT_NE(g.vertex_node[0], g.vertex_node[1]);  // the blunt end stays
  SkeletonGraph off = hooked();
  EXPECT_EQ(trimNonMaximalTips(off, capsule, 0), 0);
  EXPECT_EQ(off.pos.size(), 15u);
  // A cone's axis: r = 0.5 (1 - z) on nodes 0.1 apart, nothing is inside another ball.
  SkeletonGraph cone = graphOf({{0, 0, 0}, {0, 0, 0.1}, {0, 0, 0.2}, {0, 0, 0.3}, {0, 0, 0.4}},
                               {{0, 1}, {1, 2}, {2, 3}, {3, 4}});
  EXPECT_EQ(trimNonMaximalTips(
                cone, [](const Eigen::Vector3d& x) { return 0.5 * (1 - x.z()); }, 0.02),
            0);
}

// Step 6 on a fan: a junction at the origin with three leaf branches to (1, 0.05, 0), (1, 0, 0)
// and (1, -0.04, 0) (nodes 0.1 apart; at most 0.05 from each other), one to (0, 1, 0) and one to
// (-2, 0, 0); radius 0.3 everywhere, so a node within 0.15 of the rest is covered. Two fan
// branches go, the least reaching first: the one to (1, 0.05, 0) reaches furthest and stays; the
// junction does not move and takes their vertices. Two parallel paths 0.05 apart, each its own
// component, are never cut; 0 = off.
TEST(GraphSteps, MergeRedundantBranchesKeepsOneOfAFan) {
  const auto fan = [] {
    std::vector<Eigen::Vector3d> pos{{0, 0, 0}};
    std::vector<std::pair<int, int>> edges;
    const auto arm = [&](const Eigen::Vector3d& tip, int steps) {
      int prev = 0;
      for (int k = 1; k <= steps; ++k) {
        pos.push_back(tip * (double(k) / steps));
        edges.emplace_back(prev, static_cast<int>(pos.size()) - 1);
        prev = static_cast<int>(pos.size()) - 1;
      }
      return prev;
    };
    arm({1, 0.05, 0}, 10);         // nodes 1..10
    arm({1, 0, 0}, 10);            // 11..20
    arm({1, -0.04, 0}, 10);        // 21..30
    arm({0, 1, 0}, 10);            // 31..40
    arm({-2, 0, 0}, 20);           // 41..60
    for (int p = 0; p < 2; ++p) {  // 61..65 and 66..70
      for (int k = 0; k < 5; ++k) pos.emplace_back(0.2 * k, 5 + 0.05 * p, 0);
      for (int k = 0; k < 4; ++k) edges.emplace_back(61 + 5 * p + k, 62 + 5 * p + k);
    }
    return graphOf(pos, edges);
  };
  const auto radius = [](const Eigen::Vector3d&) { return 0.3; };
  SkeletonGraph g = fan();
  EXPECT_EQ(mergeRedundantBranches(g, radius, 0.5), 2);
  EXPECT_EQ(g.pos.size(), 71u - 20u);
  EXPECT_EQ(g.cycles(), 0);
  EXPECT_EQ(g.components(), 3);
  const int junction = g.vertex_node[0];
  EXPECT_EQ(g.pos[junction], Eigen::Vector3d(0, 0, 0));
  for (int v = 11; v <= 30; ++v) EXPECT_EQ(g.vertex_node[v], junction) << v;
  EXPECT_NEAR((g.pos[g.vertex_node[10]] - Eigen::Vector3d(1, 0.05, 0)).norm(), 0, 1e-12);
  for (int v : {40, 60, 65, 70}) EXPECT_NE(g.vertex_node[v], junction);
  SkeletonGraph off = fan();
  EXPECT_EQ(mergeRedundantBranches(off, radius, 0), 0);
  EXPECT_EQ(off.pos.size(), 71u);
  // Radius 0.05: the fan's tips are 0.04 and 0.05 apart, beyond 0.025; nothing is redundant.
  SkeletonGraph thin = fan();
  EXPECT_EQ(mergeRedundantBranches(
                thin, [](const Eigen::Vector3d&) { return 0.05; }, 0.5),
            0);
}

// Step 4 on a straight path 2 long: nodes 0.25 apart, the ends kept, every vertex on a node.
TEST(GraphSteps, ResampleBranchesSpacesNodesEvenly) {
  const SkeletonGraph g = graphOf({{0, 0, 0}, {0.3, 0, 0}, {2, 0, 0}}, {{0, 1}, {1, 2}});
  const SkeletonGraph r = resampleBranches(g, 0.25);
  ASSERT_EQ(r.pos.size(), 9u);
  EXPECT_EQ(r.edges.size(), 8u);
  for (const auto& e : r.edges) EXPECT_NEAR((r.pos[e.first] - r.pos[e.second]).norm(), 0.25, 1e-12);
  EXPECT_EQ(r.pos[r.vertex_node[0]], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(r.pos[r.vertex_node[2]], Eigen::Vector3d(2, 0, 0));
  EXPECT_NEAR(r.pos[r.vertex_node[1]].x(), 0.25, 1e-12);  // 0.3 lies nearest the node at 0.25
}

// The projection of the advection on a flat fan: a point above the fan lands on the plane
// below it, one beyond the rim on the nearest rim edge.
TEST(GraphSteps, ProjectOntoAFlatFan) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  const int fan[4] = {0, 1, 2, 3};
  EXPECT_NEAR(
      (projectOntoFan({0.2, 0.1, 0.7}, m, fan, fan + 4) - Eigen::Vector3d(0.2, 0.1, 0)).norm(), 0,
      1e-12);
  EXPECT_NEAR((projectOntoFan({1, 1, 0}, m, fan, fan + 4) - Eigen::Vector3d(0.5, 0.5, 0)).norm(), 0,
              1e-12);
  EXPECT_NEAR(
      (projectOntoFan({0.3, 0.2, -2}, m, fan, fan + 2) - Eigen::Vector3d(0.3, 0.2, 0)).norm(), 0,
      1e-12);
}

// Advection one iteration at a time gives extract()'s mesh bit for bit; the steps' blocked
// counts add up to the total, and the last step reports why it stopped.
TEST(GraphSteps, AdvectionStepByStepIsExtract) {
  const TriangleMesh shape = shapes::ellipsoid(2, 1.2, 0.6, 3);
  const PipelineResult r = runPipeline(shape, PipelineParameters());
  const Surface::ConstPtr surface = Surface::create(shape);
  CurveSkeletonAdvection a;
  a.setSkeletonCloud(r.medial, r.tangents);
  a.setSurface(surface);
  SurfaceSkeletonMesh m = r.surface_skeleton;
  EXPECT_THROW(a.step(), Error);
  a.begin(m);
  std::size_t blocked = 0;
  int steps = 0;
  while (!a.done()) {
    blocked += a.step();
    ++steps;
    EXPECT_EQ(a.getStats().iterations, steps);
  }
  EXPECT_EQ(a.step(), 0u);  // done: nothing more
  EXPECT_EQ(m.mesh.vertices, r.collapsed.mesh.vertices);
  EXPECT_EQ(blocked, a.getStats().blocked);
  EXPECT_EQ(a.getStats().iterations, r.advection_stats.iterations);
  EXPECT_GT(steps, 1);
}

// The graph of a collapsed mesh does not depend on rounding. A collapsed mesh has many edges of
// (nearly) zero length, and the order in which they collapse was decided by their lengths'
// last bits: elk.off's and armadillo.off's collapsed meshes with every coordinate moved by up to
// 1e-10 (a map frame's rounding) gave graphs 0.014 and 1.0e-3 of the diagonal from their own.
// Lengths now count in steps of 1e-6 of the diagonal, ties by the edges' ends.
TEST(CurveSkeleton, GraphOfACollapsedMeshIgnoresRounding) {
  for (const char* file : {"elk.off", "armadillo.off"}) {
    SCOPED_TRACE(file);
    MEDSKEL_SHARED_MESH_OR_SKIP(path, file);
    const TriangleMesh mesh = loadSurfaceMesh(path);
    const PipelineResult home = run(mesh);
    TriangleMesh moved = home.collapsed.mesh;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1e-10, 1e-10);
    for (auto& v : moved.vertices)
      for (int k = 0; k < 3; ++k) v[k] += u(rng);
    CurveSkeletonGraph graph;
    graph.setParameters(PipelineParameters().curve);
    graph.setSurface(Surface::create(mesh));
    CurveSkeleton g;
    graph.extract(moved, g);
    const double diagonal = boundingBoxDiagonal(mesh.vertices);
    const double gap = std::max(directedGraphDistance(g, home.curve_skeleton),
                                directedGraphDistance(home.curve_skeleton, g));
    std::printf("%s: graph of the rounded collapsed mesh %.2e diag from the graph\n", file,
                gap / diagonal);
    EXPECT_EQ(g.nodes.size(), home.curve_skeleton.nodes.size());
    EXPECT_LT(gap, 1e-6 * diagonal);
  }
}
