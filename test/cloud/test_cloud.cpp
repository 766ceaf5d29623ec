// Point clouds through the whole pipeline: clouds sampled from shapes of known genus, in the
// failure classes of real scans (no normals, noise, uneven density, scanner shadows, map
// frames), must give the skeleton of the mesh they were sampled from.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <numeric>
#include <random>

#include "medskel/cloud/cloud_surface.h"
#include "medskel/common/curve_skeleton.h"
#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/shapes.h"
#include "medskel/curve_skeleton/curve_skeleton_graph.h"
#include "medskel/io/mesh_io.h"
#include "medskel/pipeline/pipeline.h"
#include "test_support.h"

using namespace medskel;

namespace {

// hausdorff: the bound on the distance to the mesh's own graph (x diagonal). The goal is 0.02
// for every shape, met by the torus, the ellipsoid and the capsule (measured at depth 6: <= 0.0052,
// <= 0.0151, <= 0.0134; before the advection left noise balls out and tips were trimmed, the
// capsule with uneven density gave 0.034) but for the noisy ellipsoid (0.176 with this sample:
// an extra branch towards a tip of the minor axis; over seven seeds it grew in two, with the
// statistical outlier filter alone as with its local test, 0.13 to 0.18, the others 0.010 to
// 0.025), whose hausdorff_noise is 0.2 while every variant must cover the mesh's own graph
// within `hausdorff` (directed distance; the noisy ellipsoid: 0.013). Not met: the double torus
// (0.023 to 0.030: its two junctions sit on a saddle of the surface skeleton, where the mesh's
// own graph and its mirror image in the symmetry plane are 3.7% of the diagonal apart, the
// clouds' 0.7% to 2.2%) and the box (0.053 to 0.16: the mesh's own
// graph is a segment with one branch to each of the four corners, since fans of parallel
// branches are merged (curve.branch_overlap); the clouds' graphs have three of the four). The
// capsule is meshed finely enough for its own graph to be a reference (4,034 vertices): the capsule
// of 994 vertices (8 rings per cap) gave a graph ending at |z| = 0.93 instead of 1 (at 4,034
// vertices 0.997), which the clouds, closer to 1, were then measured against (0.027 x diagonal on
// every variant).
struct Shape {
  const char* name;
  TriangleMesh (*make)();
  int genus;
  double hausdorff, hausdorff_noise;
};
const Shape kShapes[] = {
    {"torus", [] { return shapes::torus(1.0, 0.3, 96, 32); }, 1, 0.02, 0.02},
    {"double_torus", [] { return shapes::doubleTorus(1.0, 0.35, 1.0 / 16); }, 2, 0.035, 0.035},
    {"ellipsoid", [] { return shapes::ellipsoid(2, 1.2, 0.6, 4); }, 0, 0.02, 0.2},
    {"box", [] { return shapes::box(1.0, 0.6, 0.3, 1.0 / 12); }, 0, 0.2, 0.2},
    {"capsule", [] { return shapes::capsule(0.3, 1.0, 64, 16, 32); }, 0, 0.02, 0.02},
};

struct Variant {
  const char* name;
  shapes::CloudSampling sampling;
};
shapes::CloudSampling sampling(bool normals, double noise = 0, double dense = 1, double holes = 0,
                               Eigen::Vector3d offset = {0, 0, 0}, double outliers = 0) {
  shapes::CloudSampling s;
  s.points = 15000;
  s.normals = normals;
  s.noise = noise;
  s.dense_factor = dense;
  s.hole_fraction = holes;
  s.offset = offset;
  s.outlier_fraction = outliers;
  return s;
}
const Variant kVariants[] = {
    {"exact_normals", sampling(true)},
    {"no_normals", sampling(false)},
    {"noise", sampling(false, 0.005)},
    {"uneven_density", sampling(false, 0, 8)},
    {"holes", sampling(false, 0, 1, 0.10)},
    {"far_away", sampling(false, 0, 1, 0, {3e5, 5e6, 10})},
    {"stray_points", sampling(false, 0, 1, 0, {0, 0, 0}, 0.01)},
};

// The mesh's own graph, once per shape.
const CurveSkeleton& meshGraph(int shape) {
  static std::mutex mutex;
  static std::map<int, CurveSkeleton> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(shape);
  if (it == cache.end())
    it =
        cache
            .emplace(shape, runPipeline(kShapes[shape].make(), PipelineParameters()).curve_skeleton)
            .first;
  return it->second;
}

// The share of the graph's nodes, moved back by `shift`, inside the closed `mesh`.
double insideShare(const CurveSkeleton& g, const TriangleMesh& mesh,
                   const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  long inside = 0;
  for (const auto& n : g.nodes) inside += insideClosedMesh(n - shift, mesh) ? 1 : 0;
  return g.nodes.empty() ? 0 : double(inside) / g.nodes.size();
}

// Depth 6 (64 cells across; the default is 7) keeps the suite fast; the tube radii of these
// shapes span 4 to 8 cells at it.
constexpr int kTestDepth = 6;

class CloudVariants : public ::testing::TestWithParam<std::tuple<int, int>> {};

}  // namespace

// For every shape and variant: graph cycles = genus, one component, >= 98% of the nodes inside
// the true surface, and the graph near the mesh's own graph (symmetric Hausdorff on edges
// densified at 0.2% of the diagonal; bounds in kShapes).
TEST_P(CloudVariants, SkeletonMatchesTheMeshs) {
  const auto [si, vi] = GetParam();
  const Shape& shape = kShapes[si];
  const Variant& variant = kVariants[vi];
  const TriangleMesh mesh = shape.make();
  const double diag = boundingBoxDiagonal(mesh.vertices);
  const PointSet cloud = shapes::sampleCloud(mesh, variant.sampling);
  const auto t0 = std::chrono::steady_clock::now();
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const CurveSkeleton& g = run.result.curve_skeleton;
  const Eigen::Vector3d shift = variant.sampling.offset;
  const double inside_share = insideShare(g, mesh, shift);
  const auto a = densifySkeleton(g, 0.002 * diag, shift),
             b = densifySkeleton(meshGraph(si), 0.002 * diag);
  const double hausdorff = std::max(directedDistance(a, b), directedDistance(b, a)) / diag;
  std::printf(
      "cloud %-13s %-15s points %6zu surface V %6ld genus %d  cycles %d/%d  comps %d  "
      "inside %.1f%%  hausdorff %.4f diag  %.2f s\n",
      shape.name, variant.name, cloud.points.size(), run.cloud.surface_vertices,
      run.cloud.surface_genus, g.cycles(), shape.genus, g.components(), 100 * inside_share,
      hausdorff, seconds);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.98);
  EXPECT_LE(hausdorff, variant.sampling.noise > 0 ? shape.hausdorff_noise : shape.hausdorff);
  // The mesh's own graph is covered within the bound in every variant (a noisy cloud may add a
  // branch, not lose one).
  EXPECT_LE(directedDistance(b, a) / diag, shape.hausdorff);
  EXPECT_TRUE(run.cloud.encloses_volume);
  EXPECT_EQ(run.cloud.bridged_gaps, 0);  // no part is cut through (the holes leave strips)
  // A cloud's surface has the noise-ball rule on (cloud.noise_ratio); a noisy scan has some.
  if (variant.sampling.noise > 0) {
    EXPECT_GT(run.result.advection_stats.noise_points, 0u);
  }
  // Every input point maps to a node.
  ASSERT_EQ(run.point_node.size(), cloud.points.size());
  for (int node : run.point_node) {
    ASSERT_GE(node, 0);
    ASSERT_LT(node, static_cast<int>(g.nodes.size()));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, CloudVariants,
                         ::testing::Combine(::testing::Range(0, int(std::size(kShapes))),
                                            ::testing::Range(0, int(std::size(kVariants)))),
                         [](const ::testing::TestParamInfo<std::tuple<int, int>>& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) + "_" +
                                  kVariants[std::get<1>(info.param)].name;
                         });

// Outlier removal: pcl::StatisticalOutlierRemoval compares a point's mean distance to its 16
// nearest with the whole cloud's, so where the sampling is sparse it proposes clean points;
// the local test (outlier_local_ratio) keeps those whose neighbours are as sparse as they are.
// On the uneven clouds (one half 8x sparser) the filter alone drops 1% to 3% of the points,
// every one a sample of the surface; the local test keeps them all but a handful (measured:
// 0 to 7 of 30,000 on the shared meshes' clouds; knot.off's then keeps its genus, below).
// Stray points (1% of the cloud, 2% of the diagonal or more off the surface) are dropped.
TEST(CloudOutliers, SparseSamplesStayAndStrayPointsGo) {
  for (const Shape& shape : kShapes) {
    const TriangleMesh mesh = shape.make();
    CloudParameters alone;  // PCL's filter at its usual threshold, alone
    alone.outlier_stddev = 3;
    alone.outlier_local_ratio = 0;
    const PointSet uneven = shapes::sampleCloud(mesh, sampling(false, 0, 8));
    const std::size_t n = uneven.points.size();
    const auto by_filter = cloudOutliers(uneven.points, alone);
    const CloudParameters both;  // the defaults: proposed at 1 deviation, confirmed at ratio 2
    const auto by_both = cloudOutliers(uneven.points, both);
    shapes::CloudSampling s = sampling(false, 0, 1, 0, {0, 0, 0}, 0.01);
    const PointSet strays = shapes::sampleCloud(mesh, s);
    const std::size_t samples = static_cast<std::size_t>(s.points);
    ASSERT_EQ(strays.points.size(), samples + 150);  // the stray points come last
    long proposed = 0;
    const auto removed = cloudOutliers(strays.points, both, &proposed);
    const long strays_removed = std::count_if(
        removed.begin(), removed.end(), [&](int i) { return i >= static_cast<int>(samples); });
    std::printf(
        "outliers %-13s uneven: filter alone %zu, with the local test %zu of %zu; strays: %ld of "
        "150 removed, %ld samples removed, %ld proposed\n",
        shape.name, by_filter.size(), by_both.size(), n, strays_removed,
        static_cast<long>(removed.size()) - strays_removed, proposed);
    EXPECT_GT(by_filter.size(), n / 50);  // the filter alone takes 2% of clean samples ...
    EXPECT_LE(by_both.size(), n / 500);   // ... the local test gives all but 0.2% back
    EXPECT_GE(strays_removed, 128);       // 85% of the stray points go
    EXPECT_LE(static_cast<long>(removed.size()) - strays_removed, 8);  // and few samples
  }
}

// Scanned meshes are noisy too: the mesh of every shape with its vertices moved along their
// normals by Gaussian noise of 0.2% and 0.5% of the diagonal keeps the topology of the clean
// mesh's graph (cycles = genus, one component) and >= 98% of its nodes inside the clean surface.
// Its shape is not kept everywhere (a known gap, README): noise of a tenth of an edge stops
// most balls at a neighbouring vertex, and the surface skeleton becomes a field of small balls.
// Measured (Hausdorff to the clean graph, x diagonal, at 0.2% / 0.5%): torus 0.007 / 0.014,
// double torus 0.054 / 0.059, ellipsoid 0.21 / 0.21, box 0.18 / 0.17, capsule 0.015 / 0.099
// (curve.noise_ratio 0.3 changed none of them below 2%). Asserted: the torus's 2%.
class NoisyMeshes : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(NoisyMeshes, SkeletonMatchesTheCleanMeshs) {
  const auto [si, sigma] = GetParam();
  const Shape& shape = kShapes[si];
  const TriangleMesh clean = shape.make();
  const double diag = boundingBoxDiagonal(clean.vertices);
  const PipelineResult r = runPipeline(shapes::withNormalNoise(clean, sigma), PipelineParameters());
  const CurveSkeleton& g = r.curve_skeleton;
  const double inside_share = insideShare(g, clean);
  const auto a = densifySkeleton(g, 0.002 * diag), b = densifySkeleton(meshGraph(si), 0.002 * diag);
  const double hausdorff = std::max(directedDistance(a, b), directedDistance(b, a)) / diag;
  std::printf(
      "noisy mesh %-13s sigma %.3f  cycles %d/%d  comps %d  inside %.1f%%  hausdorff %.4f "
      "diag  noise balls %zu\n",
      shape.name, sigma, g.cycles(), shape.genus, g.components(), 100 * inside_share, hausdorff,
      r.advection_stats.noise_points);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.98);
  EXPECT_EQ(r.advection_stats.noise_points, 0u);  // off for meshes (curve.noise_ratio 0)
  if (std::string(shape.name) == "torus") {
    EXPECT_LE(hausdorff, 0.02);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, NoisyMeshes,
                         ::testing::Combine(::testing::Range(0, int(std::size(kShapes))),
                                            ::testing::Values(0.002, 0.005)),
                         [](const ::testing::TestParamInfo<std::tuple<int, double>>& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) + "_" +
                                  (std::get<1>(info.param) < 0.003 ? "0p2" : "0p5");
                         });

// Map frames: the skeleton of a shape translated by (3e5, 5e6, 10) is the untranslated one's
// translated, to 1e-4 of the diagonal (symmetric Hausdorff on the densified edges). The stages
// compute in frames whose origins move with the shape (the cloud's box centre; the mesh
// stages' frameOrigin, that centre rounded to a power of two), so coordinates that the offset
// does not round reach the stages as the same numbers and the skeletons agree to the rounding
// of adding the offset back (measured 1e-10). Here those are coordinates on a fixed-point grid
// of 2^-29 units (a float32 coordinate of magnitude 2^-6 or more is on it). Coordinates the
// offset rounds (by up to 4.7e-10 at 5e6) give the pipeline's discrete choices (which of two
// near-equidistant samples becomes a ball's far contact, the smoothing's importance threshold,
// the graph's collapses) a different input, which they can turn into 1e-3 of the diagonal and
// more: the README's known gaps list what was measured.
constexpr double kMapGrid = 1.0 / (1 << 29);
std::pair<CurveSkeleton, CurveSkeleton> nearAndFar(const TriangleMesh& mesh,
                                                   const Eigen::Vector3d& offset, double grid) {
  TriangleMesh near = mesh;
  if (grid > 0)
    for (auto& v : near.vertices)
      for (int k = 0; k < 3; ++k) v[k] = grid * std::round(v[k] / grid);
  TriangleMesh far = near;
  for (auto& v : far.vertices) v += offset;
  for (std::size_t i = 0; grid > 0 && i < far.vertices.size(); ++i)  // the offset is exact
    EXPECT_EQ(far.vertices[i] - offset, near.vertices[i]);
  return {runPipeline(near, PipelineParameters()).curve_skeleton,
          runPipeline(far, PipelineParameters()).curve_skeleton};
}
double frameGap(const CurveSkeleton& near, const CurveSkeleton& far, const Eigen::Vector3d& offset,
                double diag) {
  const auto a = densifySkeleton(near, 0.002 * diag);
  const auto b = densifySkeleton(far, 0.002 * diag, offset);
  return std::max(directedDistance(a, b), directedDistance(b, a)) / diag;
}

class FarAway : public ::testing::TestWithParam<int> {};

TEST_P(FarAway, MeshGivesTheTranslatedSkeleton) {
  if (std::string(kShapes[GetParam()].name) == "double_torus")
    GTEST_SKIP() << "its mesh (27,544 vertices) takes 18 s; its cloud below covers genus 2";
  const TriangleMesh mesh = kShapes[GetParam()].make();
  const double diag = boundingBoxDiagonal(mesh.vertices);
  const Eigen::Vector3d offset(3e5, 5e6, 10);
  const auto [near, far] = nearAndFar(mesh, offset, kMapGrid);
  const double gap = frameGap(near, far, offset, diag);
  std::printf("far-away %s mesh: %.2e diag\n", kShapes[GetParam()].name, gap);
  EXPECT_EQ(near.nodes.size(), far.nodes.size());
  EXPECT_EQ(near.edges.size(), far.edges.size());
  EXPECT_LE(gap, 1e-4);
}

TEST_P(FarAway, CloudGivesTheTranslatedSkeleton) {
  const TriangleMesh mesh = kShapes[GetParam()].make();
  const double diag = boundingBoxDiagonal(mesh.vertices);
  const Eigen::Vector3d offset(3e5, 5e6, 10);
  shapes::CloudSampling s = sampling(false);
  s.grid = kMapGrid;
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult near = runCloudPipeline(shapes::sampleCloud(mesh, s), params);
  s.offset = offset;
  const CloudPipelineResult far = runCloudPipeline(shapes::sampleCloud(mesh, s), params);
  const double gap = frameGap(near.result.curve_skeleton, far.result.curve_skeleton, offset, diag);
  std::printf("far-away %s cloud: %.2e diag\n", kShapes[GetParam()].name, gap);
  EXPECT_EQ(near.cloud.surface_vertices, far.cloud.surface_vertices);
  EXPECT_EQ(near.result.curve_skeleton.nodes.size(), far.result.curve_skeleton.nodes.size());
  EXPECT_LE(gap, 1e-4);
  EXPECT_EQ(near.point_node, far.point_node);  // every point keeps its node
}

INSTANTIATE_TEST_SUITE_P(Shapes, FarAway, ::testing::Range(0, int(std::size(kShapes))),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(kShapes[info.param].name);
                         });

// A torus in double precision, whose coordinates the offset rounds (by up to 4.7e-10): its
// skeleton is still the translated one (measured 1.2e-10): on a tube every point opposite its
// feature point has two shortest geodesics of equal length, and the directions the advection
// follows are tie-aware (two equal paths cancel), so the rounding flips no choice (1.0e-3
// before). Other shapes are not there in double precision (measured: ellipsoid 8.8e-3, box
// 9.3e-3, capsule 1.2e-2, fertility 8.1e-2).
TEST(FarAway, TorusInDoublePrecision) {
  const TriangleMesh mesh = shapes::torus(1.0, 0.3, 96, 32);
  const Eigen::Vector3d offset(3e5, 5e6, 10);
  const auto [near, far] = nearAndFar(mesh, offset, 0);
  const double gap = frameGap(near, far, offset, boundingBoxDiagonal(mesh.vertices));
  std::printf("far-away torus in double precision: %.2e diag\n", gap);
  EXPECT_LE(gap, 1e-4);
}

// The shared meshes on the grid scaled like the offset: by the power of two nearest each
// mesh's diagonal (their sizes span 1 to 500 units).
TEST(FarAway, SharedMeshesGiveTheTranslatedSkeleton) {
  for (const char* file : {"fertility.obj", "hand.off", "cow.off", "armadillo.off"}) {
    MEDSKEL_SHARED_MESH_OR_SKIP(path, file);
    const TriangleMesh mesh = loadSurfaceMesh(path);
    const double diag = boundingBoxDiagonal(mesh.vertices);
    const double scale = std::exp2(std::round(std::log2(diag)));
    const Eigen::Vector3d offset = Eigen::Vector3d(3e5, 5e6, 10) * scale;
    const auto [near, far] = nearAndFar(mesh, offset, kMapGrid * scale);
    const double gap = frameGap(near, far, offset, diag);
    std::printf("far-away %s: %.2e diag\n", file, gap);
    EXPECT_EQ(near.nodes.size(), far.nodes.size());
    EXPECT_LE(gap, 1e-4);
  }
}

// One side of an object (the upper half of an ellipsoid, as a single view sees it): Poisson
// closes it, the coverage check finds much of that surface far from every point, and the run
// says so (a warning) but still gives a skeleton.
TEST(CloudCoverage, OneSidedCloudIsFlaggedButSkeletonised) {
  PointSet half;
  const PointSet all = shapes::sampleCloud(shapes::ellipsoid(2, 1.2, 0.6, 4), sampling(false));
  for (const auto& p : all.points)
    if (p.z() > 0.1) half.points.push_back(p);
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(half, params);
  std::printf("one-sided cloud: %.0f%% uncovered\n", 100 * run.cloud.uncovered_fraction);
  EXPECT_FALSE(run.cloud.encloses_volume);
  EXPECT_GT(run.cloud.uncovered_fraction, params.cloud.max_uncovered);
  bool warned = false;
  for (const auto& w : run.result.warnings)
    warned |= w.find("does not enclose") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_GT(run.result.curve_skeleton.nodes.size(), 0u);
  // A closed cloud is not flagged: the exact variants above assert encloses_volume.
}

// A flat patch (8,000 points uniform on a square, z = 0): Poisson's sheet through it cannot
// close, runs out to its cube and stays cut open there, and nearly no ball fits under it. The
// run says the cloud does not enclose a volume, thickens the points into a closed shell and
// gives that shell's skeleton; the patch's given normals, up or down, are left as they are (an
// open surface has no inside to tell them by).
TEST(CloudCoverage, FlatPatchIsFlaggedAndItsNormalsKept) {
  PointSet patch;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 8000; ++i) patch.points.emplace_back(U(rng), U(rng), 0);
  for (int normals : {0, -1}) {
    PointSet cloud = patch;
    if (normals) cloud.normals.assign(cloud.points.size(), Eigen::Vector3d(0, 0, normals));
    PipelineParameters params;
    params.cloud.poisson_depth = kTestDepth;
    const CloudPipelineResult run = runCloudPipeline(cloud, params);
    bool warned = false;
    for (const auto& w : run.result.warnings)
      warned |= w.find("does not enclose a volume: the surface reconstructed from it stays open") !=
                    std::string::npos &&
                w.find("thickened into a closed shell") != std::string::npos;
    EXPECT_FALSE(run.cloud.encloses_volume) << normals;
    EXPECT_TRUE(warned) << normals;
    EXPECT_GT(run.cloud.shell_half_thickness, 0) << normals;
    EXPECT_EQ(run.cloud.given_normals_inverted, 0) << normals;
    EXPECT_TRUE(run.turned_normals.empty()) << normals;
    EXPECT_EQ(run.point_node.size(), cloud.points.size());
  }
  // cloud.open_shell_cells 0: the open surface's own skeleton (at depth 7, where a few balls
  // fit under the sheet's folds; at depth 6 none does).
  PipelineParameters off;
  off.cloud.open_shell_cells = 0;
  const CloudPipelineResult run = runCloudPipeline(patch, off);
  bool warned = false;
  for (const auto& w : run.result.warnings)
    warned |= w.find("the skeleton is that of the open surface") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_EQ(run.cloud.shell_half_thickness, 0);
  EXPECT_FALSE(run.cloud.encloses_volume);
}

// Open sheets, the class: point clouds on flat regions (z = 0) that Poisson cannot close, each
// thickened into a shell (cloud.open_shell_cells) whose skeleton is the region's medial axis.
// Square [-1,1]^2: its two diagonals; 2 x 1 rectangle: the mid segment |x| <= 0.5 with two
// branches to the corners at each end; the square with a round hole of radius 0.4: a loop
// round the hole (genus 1, one cycle), no node inside it. Uniform, 8x denser on one half,
// Gaussian noise of 0.5% of the diagonal. Asserted: flagged, the shell's genus and the graph's
// cycles, one component, every node within the shell, and the medial axis (inset by 0.1 of its
// reach, where the shell's rounded rim ends it) covered within 0.15.
struct SheetCase {
  const char* name;
  double width, height, hole, dense, noise;
  int genus;
};
class OpenSheetClouds : public ::testing::TestWithParam<SheetCase> {};

TEST_P(OpenSheetClouds, GiveTheMedialAxisOfTheSheet) {
  const SheetCase& c = GetParam();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  const double diag = std::hypot(2 * c.width, 2 * c.height);
  std::normal_distribution<double> noise(0, c.noise * diag);
  PointSet cloud;
  while (cloud.points.size() < 8000) {
    const Eigen::Vector3d p(c.width * U(rng), c.height * U(rng), 0);
    if (p.head<2>().norm() < c.hole) continue;
    if (c.dense > 1 && p.x() > 0 && U01(rng) > 1 / c.dense) continue;
    cloud.points.push_back(
        c.noise > 0 ? Eigen::Vector3d(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))) : p);
  }
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  const double half = run.cloud.shell_half_thickness * boundingBoxDiagonal(cloud.points);
  // The medial axis, inset: the square's diagonals, or the rectangle's segment and corner
  // branches; the holed square's loop has no closed form (it is asserted by its cycle).
  std::vector<Eigen::Vector3d> axis;
  const double m = std::min(c.width, c.height), reach = 0.9;
  for (int k = 0; k <= 100; ++k) {
    const double t = reach * k / 100.0;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        if (c.hole == 0) axis.emplace_back(sx * (c.width - m + t * m), sy * t * m, 0);
    if (c.hole == 0 && c.width > m) axis.emplace_back((c.width - m) * (2 * k / 100.0 - 1), 0, 0);
  }
  double off_shell = 0, in_hole = 1e9;
  std::array<bool, 8> sectors{};  // eighths of the turn round the centre holding a node
  for (const auto& n : g.nodes) {
    off_shell = std::max({off_shell, std::abs(n.z()) - half, std::abs(n.x()) - c.width - half,
                          std::abs(n.y()) - c.height - half});
    in_hole = std::min(in_hole, n.head<2>().norm());
    sectors[std::min(7, static_cast<int>(4 * (std::atan2(n.y(), n.x()) / M_PI + 1)))] = true;
  }
  const double covered = directedDistance(axis, densifySkeleton(g, 0.002 * diag));
  double seconds = 0;
  for (const auto& t : run.result.timings) seconds += t.seconds;
  std::printf(
      "open sheet %s: shell %.4f x diagonal each side, genus %d, %ld vertices; graph %zu nodes, "
      "%d cycles, %d components; nodes past the shell %.3f, nearest the centre %.3f; medial "
      "axis covered within %.3f; %d loops cut; %.1f s\n",
      c.name, run.cloud.shell_half_thickness, run.cloud.surface_genus, run.cloud.surface_vertices,
      g.nodes.size(), g.cycles(), g.components(), off_shell, in_hole, covered, run.cloud.cut_loops,
      seconds);
  EXPECT_FALSE(run.cloud.encloses_volume);
  EXPECT_GT(run.cloud.shell_half_thickness, 0);
  EXPECT_EQ(run.cloud.surface_components, 1);
  EXPECT_EQ(run.cloud.surface_genus, c.genus);
  EXPECT_EQ(g.cycles(), c.genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_LE(off_shell, 3 * c.noise * diag + 1e-9);
  if (c.hole > 0) {  // the loop goes round the hole
    EXPECT_GE(in_hole, c.hole - half);
    EXPECT_EQ(std::count(sectors.begin(), sectors.end(), true), 8);
  }
  EXPECT_LE(covered, 0.15);
}

INSTANTIATE_TEST_SUITE_P(Sheets, OpenSheetClouds,
                         ::testing::Values(SheetCase{"square", 1, 1, 0, 1, 0, 0},
                                           SheetCase{"rectangle", 1, 0.5, 0, 1, 0, 0},
                                           SheetCase{"holed_square", 1, 1, 0.4, 1, 0, 1},
                                           SheetCase{"uneven_square", 1, 1, 0, 8, 0, 0},
                                           SheetCase{"noisy_square", 1, 1, 0, 1, 0.005, 0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(CloudCoverage, TooFewPointsOrNoExtentAreRefused) {
  PointSet few;
  for (int i = 0; i < 5; ++i) few.points.emplace_back(i, i * i, 1);
  EXPECT_THROW(runCloudPipeline(few, PipelineParameters()), Error);
  PointSet flat;
  for (int i = 0; i < 100; ++i) flat.points.emplace_back(1, 2, 3);
  EXPECT_THROW(runCloudPipeline(flat, PipelineParameters()), Error);
}

// A second part of the surface that the points do not support (a Poisson bubble) is dropped; a
// second object that the points cover is kept. Two spheres of radius 1, 3 apart (642 vertices
// each): points on both keep both; points on the first and on a sphere of radius 1.2 around the
// second (every vertex of the second 0.2 from the nearest point, the first's 0) drop the second.
TEST(CloudSurface, PartsThePointsDoNotSupportAreDropped) {
  TriangleMesh two = shapes::sphere(1.0, 3);
  const long one = static_cast<long>(two.vertices.size());
  {
    const TriangleMesh b = shapes::sphere(1.0, 3);
    for (const auto& v : b.vertices) two.vertices.push_back(v + Eigen::Vector3d(3, 0, 0));
    for (const Face& f : b.faces)
      two.faces.push_back({f[0] + static_cast<int>(one), f[1] + static_cast<int>(one),
                           f[2] + static_cast<int>(one)});
  }
  std::vector<Eigen::Vector3d> covered = two.vertices, shifted = two.vertices;
  for (long i = one; i < static_cast<long>(shifted.size()); ++i)
    shifted[i] = Eigen::Vector3d(3, 0, 0) + 1.2 * (shifted[i] - Eigen::Vector3d(3, 0, 0));
  TriangleMesh a = two;
  EXPECT_EQ(dropUnsupportedParts(a, covered, 3.0), 0);
  EXPECT_EQ(a.vertices.size(), two.vertices.size());
  TriangleMesh b = two;
  EXPECT_EQ(dropUnsupportedParts(b, shifted, 0.0), 0);  // off
  EXPECT_EQ(dropUnsupportedParts(b, shifted, 3.0), one);
  ASSERT_EQ(static_cast<long>(b.vertices.size()), one);
  for (const auto& v : b.vertices) EXPECT_LT(v.x(), 1.5);  // the first sphere is left
  EXPECT_EQ(computeStatistics(b).genus, 0);
  EXPECT_EQ(computeStatistics(b).components, 1);
}

// The orientation tree's repair, on a tree with a wrong link planted: points of a sphere with
// their outward normals, the 10-nearest-neighbour graph, a breadth-first tree; flipping a
// subtree is what one wrong link of the propagation does. A consistent orientation is left
// alone; one wrong link, behind it 5% to 30% of the points or a single leaf, is undone exactly.
// (Several planted at once can stop the greedy repair short: three of these together left 867
// of the 2,562 signs wrong. Real clouds have not shown it: see docs/algorithms.md.)
TEST(CloudNormals, TreeCutRepairUndoesAWrongLink) {
  const TriangleMesh sphere = shapes::sphere(1.0, 4);
  const std::vector<Eigen::Vector3d>& P = sphere.vertices;
  const int n = static_cast<int>(P.size());
  ASSERT_GT(n, 2000);
  std::vector<std::vector<int>> rows(n);
  for (int i = 0; i < n; ++i) {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.push_back({(P[i] - P[j]).squaredNorm(), j});
    std::partial_sort(d.begin(), d.begin() + 10, d.end());
    for (int k = 0; k < 10; ++k) {
      rows[i].push_back(d[k].second);
      rows[d[k].second].push_back(i);
    }
  }
  std::vector<int> offsets(1, 0), adjacent;
  for (auto& r : rows) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    adjacent.insert(adjacent.end(), r.begin(), r.end());
    offsets.push_back(static_cast<int>(adjacent.size()));
  }
  std::vector<int> parent(n, -1), visit{0}, size(n, 1);
  std::vector<char> seen(n, 0);
  seen[0] = 1;
  for (std::size_t q = 0; q < visit.size(); ++q)
    for (int a = offsets[visit[q]]; a < offsets[visit[q] + 1]; ++a)
      if (!seen[adjacent[a]]) {
        seen[adjacent[a]] = 1;
        parent[adjacent[a]] = visit[q];
        visit.push_back(adjacent[a]);
      }
  ASSERT_EQ(static_cast<int>(visit.size()), n);
  for (auto it = visit.rbegin(); it != visit.rend(); ++it)
    if (parent[*it] >= 0) size[parent[*it]] += size[*it];
  auto inside = [&](int v, int root) {  // v in root's subtree
    for (; v >= 0; v = parent[v])
      if (v == root) return true;
    return false;
  };
  // Two subtrees of 5% to 30% of the points (disjoint), and one lone point.
  std::vector<int> planted;
  for (int v : visit) {
    if (size[v] < n / 20 || size[v] > 3 * n / 10) continue;
    if (!planted.empty() && (inside(v, planted[0]) || inside(planted[0], v))) continue;
    planted.push_back(v);
    if (planted.size() == 2) break;
  }
  ASSERT_EQ(planted.size(), 2u);
  int lone = -1;
  for (auto it = visit.rbegin(); it != visit.rend() && lone < 0; ++it)
    if (!inside(*it, planted[0]) && !inside(*it, planted[1])) lone = *it;
  ASSERT_EQ(size[lone], 1);
  planted.push_back(lone);

  std::vector<Eigen::Vector3d> N = P;  // the outward normals of a unit sphere
  EXPECT_EQ(detail::repairTreeCuts(N, offsets, adjacent, parent, visit), 0);
  auto plant = [&](std::vector<int> roots) {
    long wrong = 0;
    for (int v = 0; v < n; ++v)
      for (int r : roots)
        if (inside(v, r)) {
          N[v] = -N[v];
          ++wrong;
        }
    return wrong;
  };
  auto outward = [&] {
    int count = 0;
    for (int v = 0; v < n; ++v) count += N[v].dot(P[v]) > 0;
    return count;
  };
  for (int r : planted) {
    const long wrong = plant({r});
    EXPECT_EQ(detail::repairTreeCuts(N, offsets, adjacent, parent, visit), wrong) << r;
    EXPECT_EQ(outward(), n) << r;
  }
}

// The Poisson depth follows the cloud's noise: cells at least poisson_cell_noise (1.5) x the
// noise estimate wide. A torus sampled exactly (15,000 points) measures a noise of 0.0004 x
// its diagonal (its curvature over a neighbourhood) and keeps depth 7; with Gaussian noise of
// 0.5% of the diagonal per coordinate, 0.0044 (estimateCloudScale), and gets depth 6. The cow's
// noisy cloud at depth 7 had genus 12 (measured), at the depth chosen 0.
TEST(CloudSurface, NoiseSetsThePoissonDepth) {
  const TriangleMesh torus = shapes::torus(1.0, 0.3, 96, 32);
  for (const double noise : {0.0, 0.005}) {
    SCOPED_TRACE(noise);
    shapes::CloudSampling s;
    s.points = 15000;
    s.normals = false;
    s.noise = noise;
    CloudParameters P;
    ASSERT_EQ(P.poisson_depth, 7);
    CloudSurfaceReport R;
    const TriangleMesh surface = reconstructCloudSurface(shapes::sampleCloud(torus, s), P, &R);
    std::printf("torus cloud, noise %.3f: estimate %.5f x diagonal, depth %d, genus %d\n", noise,
                R.noise, R.poisson_depth, R.surface_genus);
    EXPECT_EQ(R.surface_genus, 1);
    if (noise == 0) {
      EXPECT_LT(R.noise, 0.0005);
      EXPECT_EQ(R.poisson_depth, 7);
    } else {
      EXPECT_GT(R.noise, 0.5 * noise);
      EXPECT_LT(R.noise, noise);
      EXPECT_EQ(R.poisson_depth, 6);
      P.poisson_cell_noise = 0;  // off: the depth asked for
      reconstructCloudSurface(shapes::sampleCloud(torus, s), P, &R);
      EXPECT_EQ(R.poisson_depth, 7);
    }
  }
  MEDSKEL_SHARED_MESH_OR_SKIP(path, "cow.off");
  shapes::CloudSampling s;
  s.points = 30000;
  s.normals = false;
  s.noise = 0.005;
  CloudSurfaceReport R;
  reconstructCloudSurface(shapes::sampleCloud(loadSurfaceMesh(path), s), CloudParameters(), &R);
  EXPECT_EQ(R.poisson_depth, 6);
  EXPECT_EQ(R.surface_genus, 0);
  EXPECT_EQ(R.surface_components, 1);
}

// The noise estimate does not fall as the sampling gets denser (estimateCloudScale). Sampled
// with Gaussian noise of 0.5% of the diagonal per coordinate, 15,000 and 100,000 points of each
// generated shape measure 0.0042 to 0.0050 of the diagonal; with the normal_neighbours (16)
// points alone, 0.0037 to 0.0042 at 15,000 and 0.0022 to 0.0029 at 100,000 (16 points span no
// more than the noise, and their best plane runs through it), and the Poisson depth chosen from
// that followed the noise with handles (below). A clean cloud stays at 16 neighbours and
// measures its curvature only.
TEST(CloudScale, NoiseEstimateHoldsAtEveryDensity) {
  for (int si = 0; si < int(std::size(kShapes)); ++si) {
    const TriangleMesh mesh = kShapes[si].make();
    const double diag = boundingBoxDiagonal(mesh.vertices);
    for (const long points : {15000L, 100000L}) {
      for (const double noise : {0.0, 0.005}) {
        SCOPED_TRACE(std::string(kShapes[si].name) + " " + std::to_string(points) + " " +
                     std::to_string(noise));
        shapes::CloudSampling s = sampling(false, noise);
        s.points = points;
        const PointSet cloud = shapes::sampleCloud(mesh, s);
        const CloudScale scale = estimateCloudScale(cloud.points, CloudParameters());
        CloudParameters fixed;
        fixed.noise_span = 0;
        const CloudScale at16 = estimateCloudScale(cloud.points, fixed);
        std::printf("%-13s %6ld points, noise %.3f: estimate %.5f (k %d), at k 16 %.5f\n",
                    kShapes[si].name, points, noise, scale.noise / diag, scale.normal_neighbours,
                    at16.noise / diag);
        EXPECT_EQ(at16.normal_neighbours, 16);
        if (noise == 0) {
          EXPECT_EQ(scale.normal_neighbours, 16);
          EXPECT_EQ(scale.noise, at16.noise);
          EXPECT_LT(scale.noise / diag, 0.1 * 0.005);
        } else {
          EXPECT_GT(scale.noise / diag, 0.8 * noise);
          EXPECT_LT(scale.noise / diag, 1.2 * noise);
        }
      }
    }
  }
}

// Dense noisy clouds keep their topology at the default depth: 100,000 points with 0.5% noise,
// evenly sampled and with one half 8x denser. With the noise measured by 16 points (0.0021 to
// 0.0024 x diagonal) and cells of at least 2.5 x that, as before, depth 7 was kept and followed
// the noise: the double torus's surface had genus 11 and its graph 6 cycles, the ellipsoid's
// surface was open and its graph had 17 cycles (56.9% of the nodes inside), the uneven torus's
// open with 27 (63.9%) (measured).
TEST(DenseNoisyClouds, KeepTheirTopology) {
  for (const auto& [si, dense] : {std::pair{1, 1.0}, {2, 1.0}, {0, 8.0}}) {
    const Shape& shape = kShapes[si];
    SCOPED_TRACE(std::string(shape.name) + (dense > 1 ? " uneven" : ""));
    const TriangleMesh mesh = shape.make();
    shapes::CloudSampling s = sampling(false, 0.005, dense);
    s.points = 100000;
    const CloudPipelineResult run =
        runCloudPipeline(shapes::sampleCloud(mesh, s), PipelineParameters());
    const CurveSkeleton& g = run.result.curve_skeleton;
    const double inside_share = insideShare(g, mesh);
    std::printf(
        "dense noisy %-13s dense %.0f: depth %d surface genus %d cycles %d/%d comps %d inside "
        "%.1f%%\n",
        shape.name, dense, run.cloud.poisson_depth, run.cloud.surface_genus, g.cycles(),
        shape.genus, g.components(), 100 * inside_share);
    EXPECT_EQ(run.cloud.surface_genus, shape.genus);
    EXPECT_EQ(g.cycles(), shape.genus);
    EXPECT_EQ(g.components(), 1);
    EXPECT_GE(inside_share, 0.98);
  }
}

// A lattice of `nodes` a side (bars of radius 0.12), its genus and its own graph, made once
// per size (the parameterised tests share it).
struct LatticeCase {
  TriangleMesh mesh;
  int genus = 0;
  CurveSkeleton own;
  double diag = 0;
};
const LatticeCase& latticeCase(int nodes) {
  static std::mutex mutex;
  static std::map<int, LatticeCase> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(nodes);
  if (it == cache.end()) {
    LatticeCase c;
    c.mesh = shapes::lattice(nodes, 0.12, 1.0 / 12, &c.genus);
    c.own = runPipeline(c.mesh, PipelineParameters()).curve_skeleton;
    c.diag = boundingBoxDiagonal(c.mesh.vertices);
    it = cache.emplace(nodes, std::move(c)).first;
  }
  return it->second;
}

// Distances (x diag) from the graph `g`, moved back by `shift`, to `own` and from `own` to it,
// on edges densified at 0.2% of the diagonal.
std::pair<double, double> graphDistances(const CurveSkeleton& g, const CurveSkeleton& own,
                                         double diag,
                                         const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  const auto a = densifySkeleton(g, 0.002 * diag, shift), b = densifySkeleton(own, 0.002 * diag);
  return {directedDistance(a, b) / diag, directedDistance(b, a) / diag};
}

// Many thin handles: a cubic lattice of 3 x 3 x 3 nodes joined by 54 bars of radius 0.12
// (2.6% of the diagonal; genus 28), 30,000 points, default depth (7). Every variant but the
// holes keeps the 28 handles with the graph within 2% of the mesh's own graph both ways
// (measured: 0.016 to 0.019), the noisy cloud (depth 6) within 2.5% (0.0204 from the cloud's
// graph to the mesh's); at 15,000 points and depth 6 the uneven cloud's sparse half, about 7
// points round a bar, came out open with 27 cycles. The holes (10% of the points, 3 balls of
// nearest points) take two of the lattice's nodes with the stubs of their bars: the surface has
// genus 22; the caps around each void are joined at the meeting point of their bars' axes
// (bridgeCutEnds): 27 cycles (22 without), the cloud's graph within 2% of the mesh's (0.0169), the
// mesh's to it 0.125 (the sixth cut's cap spreads 0.35 wide along the long cut, three times
// its bar's radius, and is not linked with the others). Left out of the sanitizer run.
class LatticeClouds : public ::testing::TestWithParam<int> {};

TEST_P(LatticeClouds, KeepTheirHandles) {
  const Variant& variant = kVariants[GetParam()];
  const LatticeCase& lattice = latticeCase(3);
  const TriangleMesh& mesh = lattice.mesh;
  const int genus = lattice.genus;
  ASSERT_EQ(genus, 28);
  ASSERT_EQ(lattice.own.cycles(), genus);
  shapes::CloudSampling s = variant.sampling;
  s.points = 30000;
  const CloudPipelineResult run =
      runCloudPipeline(shapes::sampleCloud(mesh, s), PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  const Eigen::Vector3d shift = s.offset;
  const double inside_share = insideShare(g, mesh, shift);
  const auto [to_mesh, from_mesh] = graphDistances(g, lattice.own, lattice.diag, shift);
  std::printf(
      "lattice cloud %-15s depth %d surface genus %d cycles %d/%d comps %d inside %.1f%% "
      "cloud->mesh %.4f mesh->cloud %.4f diag\n",
      variant.name, run.cloud.poisson_depth, run.cloud.surface_genus, g.cycles(), genus,
      g.components(), 100 * inside_share, to_mesh, from_mesh);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.98);
  const double bound = variant.sampling.noise > 0 ? 0.025 : 0.02;
  EXPECT_LE(to_mesh, bound);
  if (variant.sampling.hole_fraction > 0) {
    EXPECT_LE(g.cycles(), genus);  // a hole cuts bars; it adds no handle
    EXPECT_LT(run.cloud.surface_genus, genus);
    EXPECT_GE(g.cycles(), run.cloud.surface_genus + 5);  // the joins restore 5 of the 6
    return;
  }
  EXPECT_EQ(run.cloud.surface_genus, genus);
  EXPECT_EQ(g.cycles(), genus);
  EXPECT_LE(from_mesh, bound);
}

INSTANTIATE_TEST_SUITE_P(Variants, LatticeClouds, ::testing::Range(0, int(std::size(kVariants))),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(kVariants[info.param].name);
                         });

// Scan lines (shapes::CloudSampling::scan_spacing: the profiles of a sweeping line scanner, a
// stack of slice contours): 30,000 points within 1/40 of the spacing of parallel planes 2% or
// 3% of the diagonal apart, dense along each line, no normals, default depth. A point's 16
// nearest then lie along its own line and fix no plane; cloud.normal_breadth doubles the
// normals' k until the neighbourhoods span neighbouring lines (32 at 2%, 64 at 3%). With it off
// (normal_breadth 0, k 16; make_shape's versions of these shapes, measured): every surface
// wrong, the torus's open with 10 and 19 cycles, the double torus's open in two parts with 16
// cycles and genus 47 with 22, the ellipsoid's genus 23 and 24 (6 and 13 cycles), the box's
// genus 6 and open with 13 cycles, the capsule's genus 3. With it, the graphs' Hausdorff
// distance to the meshes' own (not asserted; measured): torus 0.0034 and 0.0052, double torus
// 0.026 and 0.024, capsule 0.011 and 0.022, ellipsoid 0.17 and 0.087, box 0.165 and 0.165.
// All but the torus at 2% are left out of the sanitizer run.
class ScanLineClouds : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(ScanLineClouds, KeepTheirTopology) {
  const auto [si, percent] = GetParam();
  const Shape& shape = kShapes[si];
  const TriangleMesh mesh = shape.make();
  shapes::CloudSampling s = sampling(false);
  s.points = 30000;
  s.scan_spacing = 0.01 * percent;
  const CloudPipelineResult run =
      runCloudPipeline(shapes::sampleCloud(mesh, s), PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  const double inside_share = insideShare(g, mesh);
  std::printf(
      "scan lines %-13s %d%%: normals k %d depth %d surface genus %d cycles %d/%d comps %d "
      "inside %.1f%%\n",
      shape.name, percent, run.cloud.normal_neighbours, run.cloud.poisson_depth,
      run.cloud.surface_genus, g.cycles(), shape.genus, g.components(), 100 * inside_share);
  EXPECT_GT(run.cloud.normal_neighbours, 16);
  EXPECT_EQ(run.cloud.surface_genus, shape.genus);
  EXPECT_EQ(run.cloud.surface_components, 1);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.98);
}

INSTANTIATE_TEST_SUITE_P(Shapes, ScanLineClouds,
                         ::testing::Combine(::testing::Range(0, int(std::size(kShapes))),
                                            ::testing::Values(2, 3)),
                         [](const ::testing::TestParamInfo<std::tuple<int, int>>& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) + "_" +
                                  std::to_string(std::get<1>(info.param)) + "pct";
                         });

// Cut limbs (a scanner's shadow across a thin part): a thin torus (R 1, tube radius 0.06 and
// 0.08, 2% and 2.6% of the diagonal), 15,000 points without normals, 10% of them removed in
// three holes (balls of nearest points, which here take the tube's whole cross-section),
// default depth. Poisson caps each cut: its surface falls into two or three parts of genus 0
// (measured: every seed at 0.06; seeds 1, 3 and 5 at 0.08, whose other seeds' holes leave a
// strip of the tube). bridgeCutEnds joins the capped ends across the cuts: asserted, one
// cycle and one component, every node inside the torus and within 2% of the diagonal of its
// closed-form skeleton (the circle of radius 1), and the circle covered to 2% by the graph;
// with cloud.bridge_gap 0 the cut clouds give no cycle. Where the tube is not cut through, no
// bridge. Not here: seed 1 at 0.06, whose three cuts leave two ends joined and one cut open
// (0 cycles): a tube this thin (radius about 5 point spacings) caps a cut so close to the
// points that one of its two caps looks supported (seeds 2 to 10 at 0.06: all joined).
class CutLimbClouds : public ::testing::TestWithParam<std::tuple<double, int>> {};

TEST_P(CutLimbClouds, AreBridged) {
  const auto [r, seed] = GetParam();
  const TriangleMesh mesh = shapes::torus(1.0, r, 64, 16);
  const double diag = boundingBoxDiagonal(mesh.vertices);
  shapes::CloudSampling s = sampling(false, 0, 1, 0.10);
  s.seed = seed;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  const CloudPipelineResult run = runCloudPipeline(cloud, PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  double off_circle = 0;
  for (const auto& n : g.nodes)
    off_circle = std::max(off_circle, std::hypot(std::hypot(n.x(), n.y()) - 1.0, n.z()));
  std::vector<Eigen::Vector3d> circle;
  for (int k = 0; k < 720; ++k)
    circle.emplace_back(std::cos(k * kPi / 360), std::sin(k * kPi / 360), 0.0);
  const double uncovered = directedDistance(circle, densifySkeleton(g, 0.002 * diag)) / diag;
  const double inside_share = insideShare(g, mesh);
  std::printf(
      "cut limb r %.2f seed %d: surface parts %d genus %d, bridged %d, cycles %d comps %d "
      "inside %.1f%% off the circle %.4f, circle to graph %.4f diag\n",
      r, seed, run.cloud.surface_components, run.cloud.surface_genus, run.cloud.bridged_gaps,
      g.cycles(), g.components(), 100 * inside_share, off_circle / diag, uncovered);
  EXPECT_EQ(g.cycles(), 1);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.98);
  EXPECT_LE(off_circle / diag, 0.02);
  EXPECT_LE(uncovered, 0.02);
  if (run.cloud.surface_genus == 1) {
    EXPECT_EQ(run.cloud.bridged_gaps, 0);
    return;
  }
  EXPECT_GE(run.cloud.bridged_gaps, run.cloud.surface_components);
  PipelineParameters off;
  off.cloud.bridge_gap = 0;
  const CloudPipelineResult open_run = runCloudPipeline(cloud, off);
  EXPECT_EQ(open_run.result.curve_skeleton.cycles(), 0);
  // The step called on its own gives the pipeline's graph: with its own tree of the points,
  // with one built by the caller, and with a tree of other points (ignored).
  const PipelineParameters P;
  const double spacing = P.curve.node_spacing * boundingBoxDiagonal(open_run.surface.vertices);
  const CloudPointTree tree(cloud.points);
  const std::vector<Eigen::Vector3d> fewer(cloud.points.begin(), cloud.points.end() - 1);
  const CloudPointTree other(fewer);
  for (const CloudPointTree* t : {static_cast<const CloudPointTree*>(nullptr), &tree, &other}) {
    CurveSkeleton h = open_run.result.curve_skeleton;
    EXPECT_EQ(
        bridgeCutEnds(h, open_run.surface, cloud.points, P.cloud.bridge_gap, spacing, P.threads, t),
        run.cloud.bridged_gaps);
    EXPECT_EQ(h.nodes, g.nodes);
    EXPECT_EQ(h.edges, g.edges);
    EXPECT_EQ(h.vertex_to_node, g.vertex_to_node);
  }
}

INSTANTIATE_TEST_SUITE_P(Tori, CutLimbClouds,
                         ::testing::Values(std::make_tuple(0.06, 2), std::make_tuple(0.06, 3),
                                           std::make_tuple(0.06, 4), std::make_tuple(0.06, 5),
                                           std::make_tuple(0.06, 6), std::make_tuple(0.06, 7),
                                           std::make_tuple(0.08, 1), std::make_tuple(0.08, 2),
                                           std::make_tuple(0.08, 3), std::make_tuple(0.08, 4),
                                           std::make_tuple(0.08, 5), std::make_tuple(0.08, 6)),
                         [](const ::testing::TestParamInfo<std::tuple<double, int>>& info) {
                           return "r" + std::to_string(int(100 * std::get<0>(info.param) + 0.5)) +
                                  "_seed" + std::to_string(std::get<1>(info.param));
                         });

// A void that takes a frame's node: the cube frame of 2 x 2 x 2 nodes (12 bars of radius 0.12,
// 5.6% of the diagonal; genus 5), 15,000 points without normals, 10% of them removed in three
// holes, default depth. The holes take whole nodes with the stubs of their three bars, or cut
// bars through: the surface keeps at most 4 of the 5 handles in every seed here. Where no leaf's
// end faces another, the caps (patches where the points stop) whose parts' axes meet in the void
// are joined at their meeting point (bridgeCutEnds, second pass). Measured here: 5 cycles in
// every seed (the graph within 2% to 3.3% of the mesh's own both ways; in seed 6 one part of the
// graph lies 6% from the mesh's). Seed 4's last cut was open (4 cycles, 10% from the mesh's)
// until two caps facing each other whose axes' lines cross just behind one of them were taken
// as meeting where their rays overlap. Asserted: never a handle the frame does not have, one
// component, every node inside, 5 cycles, every bar of the mesh's graph within 4% of the
// diagonal of the cloud's graph (a missing bar is 10% or more) and the cloud's graph within 10%
// of the mesh's.
class FrameVoidClouds : public ::testing::TestWithParam<int> {};

TEST_P(FrameVoidClouds, AreJoinedAtTheNode) {
  const int seed = GetParam();
  const LatticeCase& frame = latticeCase(2);
  const TriangleMesh& mesh = frame.mesh;
  const int genus = frame.genus;
  ASSERT_EQ(genus, 5);
  ASSERT_EQ(frame.own.cycles(), genus);
  shapes::CloudSampling s = sampling(false, 0, 1, 0.10);
  s.seed = seed;
  const CloudPipelineResult run =
      runCloudPipeline(shapes::sampleCloud(mesh, s), PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  const auto [to_mesh, from_mesh] = graphDistances(g, frame.own, frame.diag);
  const double inside_share = insideShare(g, mesh);
  std::printf(
      "frame void seed %d: surface genus %d parts %d, bridged %d, cycles %d/%d comps %d inside "
      "%.1f%% cloud->mesh %.4f mesh->cloud %.4f diag\n",
      seed, run.cloud.surface_genus, run.cloud.surface_components, run.cloud.bridged_gaps,
      g.cycles(), genus, g.components(), 100 * inside_share, to_mesh, from_mesh);
  EXPECT_LT(run.cloud.surface_genus, genus);  // the holes took handles
  EXPECT_LE(g.cycles(), genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.98);
  EXPECT_EQ(g.cycles(), genus);
  EXPECT_GE(run.cloud.bridged_gaps, 1);
  EXPECT_LE(from_mesh, 0.04);
  EXPECT_LE(to_mesh, 0.10);
}

INSTANTIATE_TEST_SUITE_P(Seeds, FrameVoidClouds, ::testing::Values(1, 2, 3, 4, 5, 6, 7, 8),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return "seed" + std::to_string(info.param);
                         });

// Fused parts (two parts of an object closer than Poisson's cells resolve: a tail hanging by a
// leg, fingers side by side): a torus (R 1, tube radius 0.3) cut across by a gap, the chord
// between its flat end faces 0.01 or 0.025 at the tube's centre line (a cell at the default
// depth 7 is 0.022, the points' spacing about 0.017), genus 0, 40,000 points with exact normals
// or none. Poisson joins the two end faces across the gap with one to a dozen handles (a
// sieve; surface genus 1 to 11 measured), and the graph has loops through the gap, where the
// points' tangent planes all face them. cutFusedLoops cuts them: asserted, no cycle, one
// component, every loop cut (with cloud.fused_loop_share 0 the graph keeps at least one), no
// join across the gap (its end faces are sampled: no cap the points leave open), at least 98%
// of the nodes inside, and the mesh's own graph within 3% of the diagonal of the cloud's
// (measured 0.0014 to 0.011). The other way, the cloud's graph reaches 0.06 to 0.11 of the
// diagonal from the mesh's: it runs on to the gap, where the mesh's own graph stops 0.3 and 0.5
// short of the two flat faces (not asserted). A gap of 0.04 is not fused (genus 0, nothing
// cut). Measured, not asserted: gaps 0.015 and 0.02 behave the same, but at 0.015 with exact
// normals Poisson also closes a sheet inside the gap as a part of its own (a second graph
// component, 86% of the nodes inside); at 0.005, below the spacing, the no-normals cloud keeps
// one loop (the two faces' points interleave; with exact normals: cut).
class FusedPartsClouds : public ::testing::TestWithParam<std::tuple<double, bool>> {};

// The split ring's mesh and its own graph, once per gap.
const std::pair<TriangleMesh, CurveSkeleton>& splitRingCase(double gap) {
  static std::mutex mutex;
  static std::map<double, std::pair<TriangleMesh, CurveSkeleton>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(gap);
  if (it == cache.end()) {
    TriangleMesh mesh = shapes::splitRing(1.0, 0.3, gap, 256, 32, 8);
    CurveSkeleton own = runPipeline(mesh, PipelineParameters()).curve_skeleton;
    it = cache.emplace(gap, std::make_pair(std::move(mesh), std::move(own))).first;
  }
  return it->second;
}

TEST_P(FusedPartsClouds, LoopsAreCut) {
  const auto [gap, normals] = GetParam();
  const auto& [mesh, own] = splitRingCase(gap);
  const double diag = boundingBoxDiagonal(mesh.vertices);
  ASSERT_EQ(own.cycles(), 0);
  shapes::CloudSampling s = sampling(normals);
  s.points = 40000;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  const CloudPipelineResult run = runCloudPipeline(cloud, PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  const auto [to_mesh, from_mesh] = graphDistances(g, own, diag);
  const double inside_share = insideShare(g, mesh);
  std::printf(
      "fused parts gap %.3f %s: surface genus %d, cut %d, bridged %d, cycles %d comps %d inside "
      "%.1f%% cloud->mesh %.4f mesh->cloud %.4f diag\n",
      gap, normals ? "normals" : "no normals", run.cloud.surface_genus, run.cloud.cut_loops,
      run.cloud.bridged_gaps, g.cycles(), g.components(), 100 * inside_share, to_mesh, from_mesh);
  EXPECT_EQ(g.cycles(), 0);
  EXPECT_EQ(g.components(), 1);
  EXPECT_EQ(run.cloud.bridged_gaps, 0);
  EXPECT_GE(inside_share, 0.98);
  EXPECT_LE(from_mesh, 0.03);
  if (gap > 0.035) {
    EXPECT_EQ(run.cloud.surface_genus, 0);
    EXPECT_EQ(run.cloud.cut_loops, 0);
    return;
  }
  EXPECT_GE(run.cloud.surface_genus, 1);  // the class: Poisson fused the end faces
  EXPECT_GE(run.cloud.cut_loops, 1);
  // Without the step (and without the joins) the graph keeps loops; the steps called on their
  // own on that graph (each building its own tree of the points) give the pipeline's.
  PipelineParameters off;
  off.cloud.fused_loop_share = 0;
  off.cloud.bridge_gap = 0;
  const CloudPipelineResult raw = runCloudPipeline(cloud, off);
  EXPECT_GE(raw.result.curve_skeleton.cycles(), 1);
  const PipelineParameters P;
  const double surface_diag = boundingBoxDiagonal(raw.surface.vertices);
  std::vector<Eigen::Vector3d> side = cloud.normals;
  if (!normals)
    for (int v : nearestVertices(raw.surface, cloud.points)) side.push_back(raw.surface.normals[v]);
  CurveSkeleton h = raw.result.curve_skeleton;
  EXPECT_EQ(cutFusedLoops(h, cloud.points, side, P.cloud.fused_loop_share, P.curve.tip_containment,
                          P.curve.min_branch_length * surface_diag, P.curve.branch_radius_factor),
            run.cloud.cut_loops);
  EXPECT_EQ(bridgeCutEnds(h, raw.surface, cloud.points, P.cloud.bridge_gap,
                          P.curve.node_spacing * surface_diag),
            0);
  EXPECT_EQ(h.nodes, g.nodes);
  EXPECT_EQ(h.edges, g.edges);
  EXPECT_EQ(h.vertex_to_node, g.vertex_to_node);
}

INSTANTIATE_TEST_SUITE_P(Gaps, FusedPartsClouds,
                         ::testing::Values(std::make_tuple(0.01, true),
                                           std::make_tuple(0.01, false),
                                           std::make_tuple(0.025, true),
                                           std::make_tuple(0.025, false),
                                           std::make_tuple(0.04, true)),
                         [](const ::testing::TestParamInfo<std::tuple<double, bool>>& info) {
                           return "gap" +
                                  std::to_string(int(1000 * std::get<0>(info.param) + 0.5)) +
                                  (std::get<1>(info.param) ? "_normals" : "_no_normals");
                         });

// The genus check (cloud.genus_check) reconstructs one depth lower and warns when the topology
// differs. A clean torus cloud has genus 1 at depths 7 and 6: no warning. The cow's cloud with
// exact normals (30,000 points) has genus 2 at depth 7 (1 with the statistical outlier filter
// alone, which took 84 of its sparsest points; loops at its rear, where the tail hangs close to
// the body) and genus 0 at depth 6, as the mesh: warned, and the surface stays depth 7's. Off: no
// second surface, no warning.
TEST(CloudSurface, GenusCheckWarnsWhenTheDepthDecidesTheTopology) {
  const auto warned = [](const CloudSurfaceReport& R) {
    for (const auto& w : R.warnings)
      if (w.find("depends on the Poisson depth") != std::string::npos) return true;
    return false;
  };
  shapes::CloudSampling s;
  s.points = 15000;
  s.normals = false;
  CloudSurfaceReport R;
  reconstructCloudSurface(shapes::sampleCloud(shapes::torus(1.0, 0.3, 96, 32), s),
                          CloudParameters(), &R);
  EXPECT_EQ(R.poisson_depth, 7);
  EXPECT_EQ(R.check_depth, 6);
  EXPECT_EQ(R.surface_genus, 1);
  EXPECT_EQ(R.check_genus, 1);
  EXPECT_EQ(R.check_components, 1);
  EXPECT_FALSE(warned(R));
  MEDSKEL_SHARED_MESH_OR_SKIP(path, "cow.off");
  s.points = 30000;
  s.normals = true;
  const PointSet cow = shapes::sampleCloud(loadSurfaceMesh(path), s);
  reconstructCloudSurface(cow, CloudParameters(), &R);
  std::printf("cow cloud: genus %d at depth %d, %d at depth %d\n", R.surface_genus, R.poisson_depth,
              R.check_genus, R.check_depth);
  EXPECT_GE(R.surface_genus, 1);
  EXPECT_EQ(R.check_depth, 6);
  EXPECT_EQ(R.check_genus, 0);
  EXPECT_TRUE(warned(R));
  CloudParameters off;
  off.genus_check = false;
  reconstructCloudSurface(cow, off, &R);
  EXPECT_GE(R.surface_genus, 1);
  EXPECT_EQ(R.check_depth, 0);
  EXPECT_FALSE(warned(R));
}

// A scan of several objects: one graph component per object, each object's cycles. A torus
// (genus 1), a capsule and a double torus (genus 2), apart by about a torus' width, sampled
// without normals into one cloud: 3 components, 3 cycles, every node inside one of the meshes,
// and each object's points mapped to nodes near that object.
TEST(CloudComponents, EveryObjectOfAScanGetsItsOwnSkeleton) {
  TriangleMesh parts[3] = {shapes::torus(1.0, 0.3, 96, 32), shapes::capsule(0.3, 1.0, 64, 16, 32),
                           shapes::doubleTorus(1.0, 0.35, 1.0 / 16)};
  const Eigen::Vector3d shift[3] = {{0, 0, 0}, {3.5, 0, 0}, {7.5, 0, 0}};
  const int genus[3] = {1, 0, 2};
  PointSet cloud;
  std::vector<int> object;
  for (int k = 0; k < 3; ++k) {
    for (auto& v : parts[k].vertices) v += shift[k];
    shapes::CloudSampling s = sampling(false);
    s.seed = 11 + k;
    const PointSet c = shapes::sampleCloud(parts[k], s);
    cloud.points.insert(cloud.points.end(), c.points.begin(), c.points.end());
    object.insert(object.end(), c.points.size(), k);
  }
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth + 1;  // the scene is ~3x wider than one object
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  std::printf(
      "three objects: surface V %ld, components %d, genus %d; graph %zu nodes, %d "
      "components, %d cycles\n",
      run.cloud.surface_vertices, run.cloud.surface_components, run.cloud.surface_genus,
      g.nodes.size(), g.components(), g.cycles());
  EXPECT_EQ(run.cloud.surface_components, 3);
  EXPECT_EQ(run.cloud.surface_genus, 3);
  EXPECT_EQ(g.components(), 3);
  EXPECT_EQ(g.cycles(), genus[0] + genus[1] + genus[2]);
  long inside = 0;
  for (const auto& n : g.nodes)
    inside += insideClosedMesh(n, parts[0]) || insideClosedMesh(n, parts[1]) ||
              insideClosedMesh(n, parts[2]);
  EXPECT_GE(inside, static_cast<long>(0.98 * g.nodes.size()));
  // Each point's node lies in its own object's bounding box (grown by a tube radius).
  Eigen::Vector3d lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = Eigen::Vector3d::Constant(1e9), hi[k] = -lo[k];
    for (const auto& v : parts[k].vertices) lo[k] = lo[k].cwiseMin(v), hi[k] = hi[k].cwiseMax(v);
  }
  ASSERT_EQ(run.point_node.size(), cloud.points.size());
  long wrong = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& n = g.nodes[run.point_node[i]];
    const int k = object[i];
    wrong += (n.array() < lo[k].array() - 0.3).any() || (n.array() > hi[k].array() + 0.3).any();
  }
  EXPECT_EQ(wrong, 0);
}

// Clouds sampled from the shared meshes (real shapes, thin parts): 30,000 points without
// normals, exact and with noise of 0.5% of the diagonal, Poisson depth 6. Asserted: graph
// cycles = the mesh's genus, one component, >= 95% of the nodes inside the mesh. Before the
// orientation's tree cuts were repaired (estimateOrientedNormals), the noisy fertility cloud's
// surface had genus 7 and its graph 6 cycles with 85.5% inside, the noisy elephant's surface
// was open (4 cycles, 78.6% inside). Before parts far from the points were dropped
// (dropUnsupportedParts), both cow clouds' graphs had two components. Not asserted, measured and
// printed: the Hausdorff distance to the mesh's own graph (0.01 to 0.12 of the diagonal; README
// Known gaps lists every shared mesh and variant, with the ones whose topology the cloud path still
// loses).
class SharedMeshClouds : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(SharedMeshClouds, KeepTheMeshsTopology) {
  const auto& [file, noise] = GetParam();
  MEDSKEL_SHARED_MESH_OR_SKIP(path, file);
  const int genus = test::sharedMeshGenus(file);
  const TriangleMesh mesh = loadSurfaceMesh(path);
  shapes::CloudSampling s = sampling(false, noise);
  s.points = 30000;
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(shapes::sampleCloud(mesh, s), params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  const double inside_share = insideShare(g, mesh);
  const double diag = boundingBoxDiagonal(mesh.vertices);
  const CurveSkeleton own = runPipeline(mesh, PipelineParameters()).curve_skeleton;
  const auto a = densifySkeleton(g, 0.002 * diag), b = densifySkeleton(own, 0.002 * diag);
  std::printf(
      "shared cloud %-14s noise %.3f  surface V %ld genus %d  cycles %d/%d  comps %d  inside "
      "%.1f%%  hausdorff %.4f diag\n",
      file.c_str(), noise, run.cloud.surface_vertices, run.cloud.surface_genus, g.cycles(), genus,
      g.components(), 100 * inside_share,
      std::max(directedDistance(a, b), directedDistance(b, a)) / diag);
  EXPECT_EQ(g.cycles(), genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside_share, 0.95);
}

// Poisson's cube, on a generated cloud (shapes::CloudSampling::flip_fraction): the torus (R 1,
// r 0.3) sampled with exact normals, 15,000 points, the normals of the 3% nearest the sample
// of largest x (on the torus's outer rim) turned around, depth 6. At PCL's cube the surface leaks
// out there to the cube's face and is cut open (measured 2026-12-21: 28 boundary edges); in the
// doubled cube it is closed (genus 9: the flipped patch itself is a cavity with handles, which no
// cube mends; the normals were given). Asserted: open without the doublings, closed with one.
// The given normals' repair (cloud.repair_given_normals, FlippedPatchClouds) turns the patch
// back and the surface never leaks: it is off here.
TEST(CloudSurface, ASurfaceCutOpenAtPoissonsCubeIsMadeAgain) {
  shapes::CloudSampling s = sampling(true);
  s.flip_fraction = 0.03;
  const PointSet cloud = shapes::sampleCloud(shapes::torus(1.0, 0.3, 96, 32), s);
  CloudParameters P;
  P.poisson_depth = kTestDepth;
  P.repair_given_normals = false;
  CloudSurfaceReport closed_report;
  const MeshStatistics closed =
      computeStatistics(reconstructCloudSurface(cloud, P, &closed_report));
  P.poisson_cube_doublings = 0;
  P.open_shell_cells = 0;  // the open surface itself, not the shell that would replace it
  CloudSurfaceReport open_report;
  const MeshStatistics open = computeStatistics(reconstructCloudSurface(cloud, P, &open_report));
  std::printf("flipped patch: open %ld boundary edges; doubled %d time(s): %ld, genus %d\n",
              open.boundary_edges, closed_report.poisson_cube_doublings, closed.boundary_edges,
              closed.genus);
  EXPECT_TRUE(open_report.poisson_cut_open);
  EXPECT_EQ(open_report.poisson_cube_doublings, 0);
  EXPECT_GT(open.boundary_edges, 0);
  EXPECT_EQ(closed_report.poisson_cube_doublings, 1);
  EXPECT_FALSE(closed_report.poisson_cut_open);
  EXPECT_EQ(closed.boundary_edges, 0);
  // The warning names it.
  bool warned = false;
  for (const auto& w : closed_report.warnings)
    warned = warned || w.find("Poisson's cube") != std::string::npos;
  EXPECT_TRUE(warned);
}

// A closed cloud whose surface stays open (the torus above, its 3% patch of turned normals taken
// as given, Poisson's cube not doubled): the shell round its points has an outer and an inner
// wall; the inner one is dropped, and the skeleton is that of the torus dilated by the shell's
// thickness: one cycle on the core circle, its radius the tube's plus the thickness.
TEST(CloudSurface, ALeakingClosedCloudGivesItsSurfaceDilated) {
  shapes::CloudSampling s = sampling(true);
  s.flip_fraction = 0.03;
  const PointSet cloud = shapes::sampleCloud(shapes::torus(1.0, 0.3, 96, 32), s);
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  params.cloud.repair_given_normals = false;
  params.cloud.poisson_cube_doublings = 0;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  const double diag = boundingBoxDiagonal(cloud.points);
  const double half = run.cloud.shell_half_thickness * diag;
  bool warned = false;
  for (const auto& w : run.result.warnings)
    warned |= w.find(
                  "but its points enclose a volume: the skeleton is that of their surface "
                  "dilated") != std::string::npos;
  double off_circle = 0, radius_error = 0;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const Eigen::Vector3d& n = g.nodes[i];
    off_circle = std::max(off_circle, std::hypot(n.head<2>().norm() - 1, n.z()));
    radius_error = std::max(radius_error, std::abs(g.radius[i] - (0.3 + half)));
  }
  const std::vector<Eigen::Vector3d> mesh_graph = densifySkeleton(meshGraph(0), 0.002 * diag);
  const double to_mesh = directedDistance(densifySkeleton(g, 0.002 * diag), mesh_graph) / diag;
  std::printf(
      "leaking torus: shell %.4f x diagonal, %d part(s), genus %d; %d cycle(s), %d "
      "component(s), nodes off the core circle %.4f, radii off 0.3 + shell %.4f; %.4f "
      "x diagonal from the mesh's graph\n",
      run.cloud.shell_half_thickness, run.cloud.surface_components, run.cloud.surface_genus,
      g.cycles(), g.components(), off_circle, radius_error, to_mesh);
  EXPECT_TRUE(warned);
  EXPECT_TRUE(run.cloud.encloses_volume);
  EXPECT_GT(run.cloud.shell_half_thickness, 0);
  EXPECT_EQ(run.cloud.surface_components, 1);
  EXPECT_EQ(run.cloud.surface_genus, 1);
  EXPECT_EQ(g.cycles(), 1);
  EXPECT_EQ(g.components(), 1);
  EXPECT_LE(off_circle, 0.05);
  EXPECT_LE(radius_error, 0.05);
  EXPECT_LE(to_mesh, 0.02);
}

// Given normals that disagree over a patch (shapes::CloudSampling::flip_fraction: the normals of
// 3% or 6% of the points, round the sample of largest x, turned around), the five shapes with
// exact normals otherwise, 15,000 points, depth 6. Taken as given, Poisson's indicator leaks at
// the patch (measured 2026-12-21: the torus, ellipsoid, double torus and box cut open at
// Poisson's cube, genus 0 to 14 after doubling it; the capsule genus 2 and 8).
// cloud.repair_given_normals turns exactly the patch back (the turned normals are the unflipped
// cloud's), and the graph is the exact-normals cloud's: cycles = genus, one component, within
// the shape's bound of the mesh's own graph. Without it the surface is wrong (its genus, or a
// surface cut open at the cube).
class FlippedPatchClouds : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(FlippedPatchClouds, AreTurnedBack) {
  const auto [si, fraction] = GetParam();
  const Shape& shape = kShapes[si];
  const TriangleMesh mesh = shape.make();
  const double diag = boundingBoxDiagonal(mesh.vertices);
  shapes::CloudSampling s = sampling(true);
  const PointSet exact = shapes::sampleCloud(mesh, s);
  s.flip_fraction = fraction;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  ASSERT_EQ(cloud.points.size(), exact.points.size());
  long flipped = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    ASSERT_EQ(cloud.points[i], exact.points[i]);
    flipped += cloud.normals[i].dot(exact.normals[i]) < 0 ? 1 : 0;
  }
  ASSERT_GT(flipped, 0);
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  const auto a = densifySkeleton(g, 0.002 * diag), b = densifySkeleton(meshGraph(si), 0.002 * diag);
  const double hausdorff = std::max(directedDistance(a, b), directedDistance(b, a)) / diag;
  CloudParameters off = params.cloud;
  off.repair_given_normals = false;
  CloudSurfaceReport off_report;
  reconstructCloudSurface(cloud, off, &off_report);
  std::printf(
      "flipped %-13s %.2f: %ld flipped, %ld turned; surface genus %d, cycles %d/%d, comps %d, "
      "hausdorff %.4f; as given: genus %d, cube doublings %d\n",
      shape.name, fraction, flipped, run.cloud.given_normals_turned, run.cloud.surface_genus,
      g.cycles(), shape.genus, g.components(), hausdorff, off_report.surface_genus,
      off_report.poisson_cube_doublings);
  EXPECT_EQ(run.cloud.given_normals_turned, flipped);
  EXPECT_EQ(run.turned_normals, exact.normals);
  EXPECT_EQ(run.cloud.surface_genus, shape.genus);
  EXPECT_EQ(run.cloud.poisson_cube_doublings, 0);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(insideShare(g, mesh), 0.98);
  EXPECT_LE(hausdorff, shape.hausdorff);
  EXPECT_TRUE(off_report.surface_genus != shape.genus || off_report.poisson_cube_doublings > 0);
}

INSTANTIATE_TEST_SUITE_P(Shapes, FlippedPatchClouds,
                         ::testing::Combine(::testing::Range(0, int(std::size(kShapes))),
                                            ::testing::Values(0.03, 0.06)),
                         [](const ::testing::TestParamInfo<std::tuple<int, double>>& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) +
                                  (std::get<1>(info.param) < 0.05 ? "_3pct" : "_6pct");
                         });

// The same with noise of 0.5% of the diagonal on the positions (the normals exact but for the
// patch): the repair's tangent-plane bounds grow with the noise across the sheet (measured
// 2026-12-21, before they did: 387 to 676 of 900 turned, the torus's graph without its cycle,
// the double torus's surface genus 9). Asserted: at least 98% of the patch turned, no other
// normal, the surface's genus and the graph's cycles the shape's.
class NoisyFlippedPatchClouds : public ::testing::TestWithParam<int> {};

TEST_P(NoisyFlippedPatchClouds, AreTurnedBack) {
  const Shape& shape = kShapes[GetParam()];
  const TriangleMesh mesh = shape.make();
  shapes::CloudSampling s = sampling(true, 0.005);
  const PointSet exact = shapes::sampleCloud(mesh, s);
  s.flip_fraction = 0.06;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  ASSERT_EQ(cloud.points.size(), exact.points.size());
  long flipped = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    flipped += cloud.normals[i].dot(exact.normals[i]) < 0 ? 1 : 0;
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  long wrong = 0;  // turned normals that differ from the unflipped cloud's
  ASSERT_EQ(run.turned_normals.size(), cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    wrong += run.turned_normals[i].dot(exact.normals[i]) < 0 ? 1 : 0;
  std::printf(
      "noisy flipped %-13s: %ld flipped, %ld turned, %ld left wrong; genus %d, cycles %d/%d\n",
      shape.name, flipped, run.cloud.given_normals_turned, wrong, run.cloud.surface_genus,
      g.cycles(), shape.genus);
  EXPECT_GE(run.cloud.given_normals_turned, 0.98 * flipped);
  EXPECT_LE(wrong, 0.02 * flipped);
  EXPECT_EQ(run.cloud.surface_genus, shape.genus);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
}

INSTANTIATE_TEST_SUITE_P(Shapes, NoisyFlippedPatchClouds,
                         ::testing::Range(0, int(std::size(kShapes))),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(kShapes[info.param].name);
                         });

// Given normals with an estimate's error (each tilted by Gaussian noise of 10, 20 or 30 degrees
// per coordinate: RMS tilts of about 14, 28 and 40 degrees) and a 6% patch of them turned
// around. At 10 and 20 degrees the repair turns the patch back (measured 2026-12-21: 900 to 919
// turned, 0 to 33 of the 15,000 normals left wrong, single points) and turns at most 0.5% of the
// points of the same clouds without a patch; the surfaces' genus and the graphs' cycles are
// right. At 30 degrees the regions of agreeing normals fall apart (181 to 1,057 turned, 221 to
// 1,085 left wrong, three of the five surfaces of genus 7 to 10): such normals are for
// cloud.use_given_normals false, which estimates them and gets every genus right.
class NoisyNormalPatchClouds : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(NoisyNormalPatchClouds, AreTurnedBackOrLeftOut) {
  const auto [si, degrees] = GetParam();
  const Shape& shape = kShapes[si];
  const TriangleMesh mesh = shape.make();
  shapes::CloudSampling s = sampling(true);
  s.normal_noise = degrees;
  const PointSet noisy = shapes::sampleCloud(mesh, s);  // the patch's normals not turned
  s.flip_fraction = 0.06;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  ASSERT_EQ(cloud.points.size(), noisy.points.size());
  long flipped = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    flipped += cloud.normals[i].dot(noisy.normals[i]) < 0 ? 1 : 0;
  ASSERT_EQ(flipped, static_cast<long>(0.06 * cloud.points.size()));
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  params.cloud.use_given_normals = degrees < 25;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  const auto& used = run.turned_normals.empty() ? cloud.normals : run.turned_normals;
  long wrong = 0;  // normals as used that differ from the unflipped noisy cloud's
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    wrong += used[i].dot(noisy.normals[i]) < 0 ? 1 : 0;
  std::vector<Eigen::Vector3d> alone = noisy.normals;
  const long turned_alone = repairGivenNormals(noisy.points, alone, 10);
  std::printf(
      "noisy normals %-13s %2.0f deg%s: %ld flipped, %ld turned (%ld without the patch), %ld "
      "left wrong; genus %d, cycles %d/%d, comps %d\n",
      shape.name, degrees, params.cloud.use_given_normals ? "" : " (left out)", flipped,
      run.cloud.given_normals_turned, turned_alone, wrong, run.cloud.surface_genus, g.cycles(),
      shape.genus, g.components());
  EXPECT_EQ(run.cloud.surface_genus, shape.genus);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
  if (params.cloud.use_given_normals) {
    EXPECT_GE(run.cloud.given_normals_turned, 0.98 * flipped);
    EXPECT_LE(wrong, 0.05 * flipped);
    EXPECT_LE(turned_alone, 0.005 * cloud.points.size());
    EXPECT_FALSE(run.cloud.normals_estimated);
  } else {
    EXPECT_TRUE(run.cloud.normals_estimated);
    EXPECT_EQ(run.cloud.given_normals_turned, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, NoisyNormalPatchClouds,
                         ::testing::Combine(::testing::Range(0, int(std::size(kShapes))),
                                            ::testing::Values(10.0, 20.0, 30.0)),
                         [](const ::testing::TestParamInfo<std::tuple<int, double>>& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) + "_" +
                                  std::to_string(int(std::get<1>(info.param))) + "deg";
                         });

// Given normals inverted as a whole (all pointing in: a scanner's normals turned towards a
// viewpoint inside the object, PCL's default of the origin). Poisson's indicator only changes
// sign, so the surface is right, but the normals say inside for outside to the steps that use
// them (cutFusedLoops cut the torus's loop: 0 cycles, measured 2026-12-21 before this check).
// Every point's normal is turned back to the exact one, alone and with a 6% patch that agreed
// with the exact normals (the repair turns it to agree with the rest first), and the surface is
// made again from them: the graph is the exact-normals cloud's, node for node (from the
// inverted normals' own surface, measured before it was made again: 0.002 to 0.018 of the
// diagonal from it, the box's 0.13).
class InvertedNormalClouds : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(InvertedNormalClouds, AreTurnedOutward) {
  const auto [si, patch] = GetParam();
  const Shape& shape = kShapes[si];
  const TriangleMesh mesh = shape.make();
  const double diag = boundingBoxDiagonal(mesh.vertices);
  shapes::CloudSampling s = sampling(true);
  const PointSet exact = shapes::sampleCloud(mesh, s);
  if (patch) s.flip_fraction = 0.06;
  PointSet cloud = shapes::sampleCloud(mesh, s);
  for (auto& n : cloud.normals) n = -n;
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  const CloudPipelineResult reference = runCloudPipeline(exact, params);
  const CurveSkeleton& g = run.result.curve_skeleton;
  const auto a = densifySkeleton(g, 0.002 * diag),
             b = densifySkeleton(reference.result.curve_skeleton, 0.002 * diag);
  const double to_exact = std::max(directedDistance(a, b), directedDistance(b, a)) / diag;
  bool warned = false;
  for (const auto& w : run.result.warnings)
    warned |= w.find("pointed into the reconstructed surface") != std::string::npos;
  std::printf(
      "inverted %-13s%s: %ld turned, %ld inverted; genus %d, cycles %d/%d, to the exact "
      "normals' graph %.4f\n",
      shape.name, patch ? " with a patch" : "", run.cloud.given_normals_turned,
      run.cloud.given_normals_inverted, run.cloud.surface_genus, g.cycles(), shape.genus, to_exact);
  EXPECT_EQ(run.cloud.given_normals_inverted, static_cast<long>(cloud.points.size()));
  EXPECT_EQ(run.turned_normals, exact.normals);
  EXPECT_TRUE(warned);
  EXPECT_EQ(run.cloud.surface_genus, shape.genus);
  EXPECT_EQ(g.cycles(), shape.genus);
  EXPECT_EQ(g.components(), 1);
  EXPECT_EQ(g.nodes, reference.result.curve_skeleton.nodes);  // the surface made again
  EXPECT_EQ(run.point_vertex, reference.point_vertex);
  EXPECT_EQ(to_exact, 0.0);
  EXPECT_EQ(reference.cloud.given_normals_inverted, 0);
  EXPECT_TRUE(reference.turned_normals.empty());
  EXPECT_EQ(run.point_vertex.size(), cloud.points.size());
}

INSTANTIATE_TEST_SUITE_P(Shapes, InvertedNormalClouds,
                         ::testing::Combine(::testing::Range(0, int(std::size(kShapes))),
                                            ::testing::Bool()),
                         [](const ::testing::TestParamInfo<std::tuple<int, bool>>& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) +
                                  (std::get<1>(info.param) ? "_with_patch" : "");
                         });

// Per part: a scan of a torus whose normals point in and a capsule whose normals point out
// turns the torus's points only; one side of an ellipsoid (a single view) keeps its exact
// normals, and has them turned back when they are inverted.
TEST(InvertedNormalClouds, OnlyTheInvertedPartIsTurned) {
  TriangleMesh torus = shapes::torus(1.0, 0.3, 96, 32),
               capsule = shapes::capsule(0.3, 1.0, 64, 16, 32);
  for (auto& v : capsule.vertices) v += Eigen::Vector3d(3.5, 0, 0);
  PointSet cloud = shapes::sampleCloud(torus, sampling(true));
  const long torus_points = static_cast<long>(cloud.points.size());
  for (auto& n : cloud.normals) n = -n;
  shapes::CloudSampling s = sampling(true);
  s.seed = 12;
  const PointSet c = shapes::sampleCloud(capsule, s);
  cloud.points.insert(cloud.points.end(), c.points.begin(), c.points.end());
  cloud.normals.insert(cloud.normals.end(), c.normals.begin(), c.normals.end());
  PipelineParameters params;
  params.cloud.poisson_depth = kTestDepth + 1;
  const CloudPipelineResult run = runCloudPipeline(cloud, params);
  std::printf("torus in, capsule out: %ld inverted of %ld torus points; cycles %d, comps %d\n",
              run.cloud.given_normals_inverted, torus_points, run.result.curve_skeleton.cycles(),
              run.result.curve_skeleton.components());
  EXPECT_EQ(run.cloud.given_normals_inverted, torus_points);
  ASSERT_EQ(run.turned_normals.size(), cloud.points.size());
  for (long i = 0; i < static_cast<long>(cloud.points.size()); ++i)
    ASSERT_EQ(run.turned_normals[i],
              i < torus_points ? Eigen::Vector3d(-cloud.normals[i]) : cloud.normals[i])
        << i;
  EXPECT_EQ(run.result.curve_skeleton.cycles(), 1);
  EXPECT_EQ(run.result.curve_skeleton.components(), 2);

  PointSet half;
  const PointSet all = shapes::sampleCloud(shapes::ellipsoid(2, 1.2, 0.6, 4), sampling(true));
  for (std::size_t i = 0; i < all.points.size(); ++i)
    if (all.points[i].z() > 0.1) {
      half.points.push_back(all.points[i]);
      half.normals.push_back(all.normals[i]);
    }
  params.cloud.poisson_depth = kTestDepth;
  const CloudPipelineResult one_side = runCloudPipeline(half, params);
  EXPECT_FALSE(one_side.cloud.encloses_volume);
  EXPECT_EQ(one_side.cloud.given_normals_inverted, 0);
  for (auto& n : half.normals) n = -n;
  const CloudPipelineResult one_side_inverted = runCloudPipeline(half, params);
  EXPECT_EQ(one_side_inverted.cloud.given_normals_inverted, static_cast<long>(half.points.size()));
}

// invertedNormalPoints on its own: two spheres (642 vertices each, the second moved by 3 along x),
// the points their vertices (each its own nearest vertex). Normals pointing out: nothing
// marked. The first sphere's normals pointing in: exactly its 642 points, ascending, and
// vertex_turned marks its vertices only. Two thirds pointing in (the first sphere's, every
// third normal left pointing out): marked; one third: not (the rule: at least twice as many in
// as out).
// An open surface (the first sphere without its faces above z = 0.5) is never marked: it has
// no inside.
TEST(InvertedNormalClouds, InvertedNormalPointsMarksWholeClosedParts) {
  TriangleMesh two = shapes::sphere(1.0, 3);
  const int n = static_cast<int>(two.vertices.size());
  ASSERT_EQ(n, 642);
  TriangleMesh second = two;
  for (auto& v : second.vertices) v += Eigen::Vector3d(3, 0, 0);
  for (const auto& v : second.vertices) two.vertices.push_back(v);
  for (const auto& f : second.faces) two.faces.push_back({f[0] + n, f[1] + n, f[2] + n});
  computeVertexNormals(two);  // the rule reads the surface's vertex normals
  std::vector<int> self(two.vertices.size());
  std::iota(self.begin(), self.end(), 0);
  std::vector<Eigen::Vector3d> out(two.vertices.size());
  for (int v = 0; v < 2 * n; ++v)
    out[v] = (two.vertices[v] - Eigen::Vector3d(v < n ? 0 : 3, 0, 0)).normalized();
  std::vector<char> turned;
  EXPECT_TRUE(invertedNormalPoints(two, self, out, &turned).empty());
  ASSERT_EQ(turned.size(), two.vertices.size());
  EXPECT_EQ(std::count(turned.begin(), turned.end(), 1), 0);
  std::vector<Eigen::Vector3d> in = out;
  for (int v = 0; v < n; ++v) in[v] = -in[v];
  const std::vector<int> marked = invertedNormalPoints(two, self, in, &turned);
  ASSERT_EQ(static_cast<int>(marked.size()), n);
  for (int i = 0; i < n; ++i) EXPECT_EQ(marked[i], i);
  for (int v = 0; v < 2 * n; ++v) ASSERT_EQ(turned[v], v < n ? 1 : 0) << v;
  std::vector<Eigen::Vector3d> most = out, few = out;
  for (int v = 0; v < n; ++v) {
    if (v % 3 != 0) most[v] = -most[v];  // 428 in, 214 out: twice as many
    if (v % 3 == 0) few[v] = -few[v];    // 214 in, 428 out
  }
  EXPECT_EQ(static_cast<int>(invertedNormalPoints(two, self, most).size()), n);
  EXPECT_TRUE(invertedNormalPoints(two, self, few).empty());
  TriangleMesh open = shapes::sphere(1.0, 3);
  std::vector<Face> kept;
  for (const auto& f : open.faces)
    if (open.vertices[f[0]].z() < 0.5 && open.vertices[f[1]].z() < 0.5 &&
        open.vertices[f[2]].z() < 0.5)
      kept.push_back(f);
  ASSERT_LT(kept.size(), open.faces.size());
  open.faces.assign(kept.begin(), kept.end());
  computeVertexNormals(open);
  std::vector<int> self_open(open.vertices.size());
  std::iota(self_open.begin(), self_open.end(), 0);
  const std::vector<Eigen::Vector3d> open_in(in.begin(), in.begin() + n);
  EXPECT_TRUE(invertedNormalPoints(open, self_open, open_in).empty());
}

// Normals that agree are left as they are by the repair: the five shapes' exact normals, and a
// plate thinner than the point spacing (1 x 0.6 x 0.01 and x 0.005 half-axes, 15,000 points:
// its two sides' normals disagree across it, back to back, and its rim's are at right angles to
// both), where turning one side would make Poisson close a slab that is not there.
TEST(CloudNormals, RepairLeavesConsistentNormalsAndThinPlates) {
  for (const Shape& shape : kShapes) {
    PointSet cloud = shapes::sampleCloud(shape.make(), sampling(true));
    EXPECT_EQ(repairGivenNormals(cloud.points, cloud.normals, 10), 0) << shape.name;
  }
  for (double c : {0.01, 0.005}) {
    PointSet cloud = shapes::sampleCloud(shapes::box(1.0, 0.6, c, 1.0 / 40), sampling(true));
    const auto given = cloud.normals;
    EXPECT_EQ(repairGivenNormals(cloud.points, cloud.normals, 10), 0) << c;
    EXPECT_EQ(cloud.normals, given);
  }
}

// Poisson's cube (cloud.poisson_cube_doublings): elk.off's clouds with noise of 0.5% of the
// diagonal and with one half 8x sparser (30,000 points, no normals, defaults), whose estimated
// normals disagree on the antlers. In PCL's cube (1.1 x the cloud's extent) the surface leaked
// out to the cube and was cut open at its faces (92 and 137 boundary edges, every one within a
// cell of a face); the balls then leaked out of it too: a graph hub 0.23 and 0.16 of the
// diagonal from the elk's nearest vertex, 62.9% and 54.2% of the nodes inside it, 0.321 and
// 0.247 of the diagonal from the mesh's own graph (measured 2026-12-21). Made again in a cube
// twice as large, one depth deeper (the same cells): closed (genus 6 and 4: the antlers' webs
// stay), the nodes outside the elk within 0.058 and 0.050 of the diagonal of it, 71.3% and
// 77.8% inside, 0.149 and 0.142 from the mesh's graph. Asserted: the surface is closed, it took
// a doubling, no node lies farther than 0.08 of the diagonal outside the elk, and without the
// doublings the surface is open.
class PoissonCubeClouds : public ::testing::TestWithParam<int> {};

TEST_P(PoissonCubeClouds, ASurfaceCutOpenAtTheCubeIsMadeClosed) {
  MEDSKEL_SHARED_MESH_OR_SKIP(path, "elk.off");
  const TriangleMesh mesh = loadSurfaceMesh(path);
  const double diag = boundingBoxDiagonal(mesh.vertices);
  shapes::CloudSampling s = GetParam() == 0 ? sampling(false, 0.005) : sampling(false, 0, 8);
  s.points = 30000;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  const CloudPipelineResult run = runCloudPipeline(cloud, PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  const MeshStatistics stats = computeStatistics(run.surface);
  const Surface::ConstPtr elk = Surface::create(mesh);
  const SurfaceDistance to_elk(*elk);
  double farthest = 0;
  for (const auto& n : g.nodes)
    if (!insideClosedMesh(n, mesh)) farthest = std::max(farthest, to_elk(n) / diag);
  std::printf(
      "elk %s: cube doublings %d, surface boundary edges %ld genus %d, cycles %d, inside %.1f%%, "
      "farthest node outside %.4f diag\n",
      GetParam() == 0 ? "noise" : "uneven", run.cloud.poisson_cube_doublings, stats.boundary_edges,
      stats.genus, g.cycles(), 100 * insideShare(g, mesh), farthest);
  EXPECT_GE(run.cloud.poisson_cube_doublings, 1);
  EXPECT_FALSE(run.cloud.poisson_cut_open);
  EXPECT_EQ(stats.boundary_edges, 0);
  EXPECT_GE(stats.genus, 1);
  EXPECT_LE(farthest, 0.08);
  CloudParameters off;
  off.poisson_cube_doublings = 0;
  off.open_shell_cells = 0;  // the open surface itself, not the shell that would replace it
  CloudSurfaceReport report;
  const TriangleMesh open = reconstructCloudSurface(cloud, off, &report);
  EXPECT_TRUE(report.poisson_cut_open);
  EXPECT_GT(computeStatistics(open).boundary_edges, 0);
}

INSTANTIATE_TEST_SUITE_P(Elk, PoissonCubeClouds, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return info.param == 0 ? std::string("noise") : std::string("uneven");
                         });

// knot.off sampled with one half 8x sparser, at the default depth: its thinnest stretch of tube
// (radius 1.5% of the diagonal) lies in the sparse half, and the statistical filter alone took
// 817 of its 27,206 points (3%), after which Poisson pinched the tube off (surface genus 0,
// graph cycles 0); with the local test 6 go and the genus stays.
TEST(SharedMeshClouds, UnevenKnotKeepsItsHandle) {
  MEDSKEL_SHARED_MESH_OR_SKIP(path, "knot.off");
  const TriangleMesh mesh = loadSurfaceMesh(path);
  shapes::CloudSampling s = sampling(false, 0, 8);
  s.points = 30000;
  const CloudPipelineResult run =
      runCloudPipeline(shapes::sampleCloud(mesh, s), PipelineParameters());
  const CurveSkeleton& g = run.result.curve_skeleton;
  long inside = 0;
  for (const auto& n : g.nodes) inside += insideClosedMesh(n, mesh) ? 1 : 0;
  std::printf(
      "uneven knot: %ld of %ld points proposed as outliers, %ld removed; surface genus %d, "
      "cycles %d, inside %ld of %zu\n",
      run.cloud.outliers_proposed, run.cloud.after_voxel_grid, run.cloud.outliers_removed,
      run.cloud.surface_genus, g.cycles(), inside, g.nodes.size());
  EXPECT_LE(run.cloud.outliers_removed, run.cloud.after_voxel_grid / 1000);
  EXPECT_EQ(run.cloud.surface_genus, 1);
  EXPECT_EQ(g.cycles(), 1);
  EXPECT_EQ(g.components(), 1);
  EXPECT_GE(inside, static_cast<long>(0.98 * g.nodes.size()));
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, SharedMeshClouds,
    ::testing::Combine(::testing::Values<std::string>("knot.off", "bob_tri.obj", "elephant.off",
                                                      "fertility.obj", "armadillo.off", "cow.off"),
                       ::testing::Values(0.0, 0.005)),
    [](const ::testing::TestParamInfo<std::tuple<std::string, double>>& info) {
      std::string name = std::get<0>(info.param);
      name = name.substr(0, name.find('.'));
      return name + (std::get<1>(info.param) > 0 ? "_noise" : "_exact");
    });

// PCL's Poisson prints "Vertex pair not in list ..." on standard output where its marching
// cubes cannot pair an iso-surface edge (cow.off's uneven cloud at depth 7: one such line).
// With capture on (as the tools run) the line is counted and warned about, not printed; the
// surface is the same either way.
TEST(SharedMeshClouds, PoissonMessagesAreCapturedNotPrinted) {
  MEDSKEL_SHARED_MESH_OR_SKIP(path, "cow.off");
  const TriangleMesh mesh = loadSurfaceMesh(path);
  shapes::CloudSampling s = sampling(false, 0, 8);
  s.points = 30000;
  const PointSet cloud = shapes::sampleCloud(mesh, s);
  CloudParameters params;
  params.genus_check = false;
  const bool before = capturePoissonOutput();
  CloudSurfaceReport shown, captured;
  setCapturePoissonOutput(false);
  ::testing::internal::CaptureStdout();
  const TriangleMesh a = reconstructCloudSurface(cloud, params, &shown);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  setCapturePoissonOutput(true);
  ::testing::internal::CaptureStdout();
  const TriangleMesh b = reconstructCloudSurface(cloud, params, &captured);
  const std::string left = ::testing::internal::GetCapturedStdout();
  setCapturePoissonOutput(before);
  std::printf("cow uneven: %ld line(s) captured; printed without capture: %s",
              captured.poisson_messages, printed.c_str());
  EXPECT_NE(printed.find("Vertex pair not in list"), std::string::npos);
  EXPECT_EQ(shown.poisson_messages, 0);
  EXPECT_GE(captured.poisson_messages, 1);
  EXPECT_EQ(left, "");
  bool warned = false;
  for (const auto& w : captured.warnings) warned |= w.find("PCL's Poisson reported") == 0;
  EXPECT_TRUE(warned);
  EXPECT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(a.faces, b.faces);
}
