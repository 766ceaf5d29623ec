#include "medskel/cloud/cloud_surface.h"

#include <omp.h>
#include <pcl/conversions.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/poisson.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <queue>

#include "medskel/common/error.h"
#include "medskel/common/kd_tree.h"
#include "medskel/common/leaf_branch.h"
#include "medskel/common/shapes.h"
#include "medskel/common/stdout_capture.h"
#include "medskel/common/union_find.h"
#include "medskel/io/mesh_io.h"

namespace medskel {

namespace {

// repairGivenNormals: a link whose normals disagree and whose ends are offset along them by more
// than this x its length joins two sheets (the two sides of a thin solid, or of a narrow gap).
constexpr double kSheetOffset = 0.3;
// repairGivenNormals: two points join one region when their normals agree and each lies at most
// this x their distance off the other's tangent plane; agreeing links up to kSheetOffset say
// "same" between regions.
constexpr double kJoinSlope = 0.15;
// repairGivenNormals: the tangent-plane bounds are at least this x the points' RMS offset from
// their neighbours' tangent planes (noise).
constexpr double kNoiseBound = 2.0;
// ... and two regions whose links' offsets have a mean above this x their mean length lie on
// two sheets (back to back, or face to face).
constexpr double kSheetMeanOffset = 0.1;
// repairGivenNormals: a link at a crease tells the two normals' consistency when each end lies
// at least this x its length off the other's tangent plane.
constexpr double kCreaseSlope = 0.25;
// repairGivenNormals: a region is turned when its evidence says so by at least this many links
// net (and 3 to 1).
constexpr long kMinTurnVote = 2;
// repairGivenNormals: two normals agree, or disagree, clearly when their dot product is above
// this, or below minus it.
constexpr double kClearAgreement = 0.5;
constexpr int kSideNeighboursOfAPlace = 16;  // cutFusedLoops: the points that tell a place's side
// The open-surface shell: its grid has at most this many vertices (its cells grow to fit); a
// point's tangent disc is as wide as the distance to its kShellDiscNeighbour-th nearest, at most
// kShellWidestDisc x the median disc; a place's distance is to the discs of its
// kShellCandidates nearest points.
constexpr double kMaxShellGridVertices = 8e6;
constexpr int kShellDiscNeighbour = 8;
constexpr float kShellWidestDisc = 8.0f;  // x the median disc (a cloud 8x denser on one half: 2.8)
constexpr int kShellCandidates = 16;
constexpr double kShellVertexBudget = 16000;
constexpr double kShellVerticesPerCell = 4.6;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int threadCount(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

Eigen::Vector3d boxCentre(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 0.5 * (lo + hi);
}

// Removes the parts of `mesh` whose label (per vertex) is marked in `drop`, unless that would
// leave nothing. Returns the vertices removed.
long dropParts(TriangleMesh& mesh, const std::vector<int>& label, const std::vector<char>& drop) {
  std::vector<int> remap(mesh.vertices.size(), -1);
  TriangleMesh kept;
  long dropped = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (drop[label[v]]) {
      ++dropped;
      continue;
    }
    remap[v] = static_cast<int>(kept.vertices.size());
    kept.vertices.push_back(mesh.vertices[v]);
  }
  if (kept.vertices.empty() || dropped == 0) return 0;  // keep all rather than nothing
  for (const Face& f : mesh.faces)
    if (remap[f[0]] >= 0) kept.faces.push_back({remap[f[0]], remap[f[1]], remap[f[2]]});
  mesh = std::move(kept);
  return dropped;
}

// Marks the parts (labels 0 .. count - 1 per vertex of `mesh`) other than the largest whose
// median distance from a vertex to the nearest point of `tree` exceeds `ratio` x the largest
// part's. The tree holds the points in the frame centred on `origin`.
std::vector<char> unsupportedParts(const TriangleMesh& mesh, const std::vector<int>& label,
                                   int count, const KdTree3f& tree, const Eigen::Vector3d& origin,
                                   double ratio, int threads) {
  std::vector<char> drop(count, 0);
  if (count <= 1 || !(ratio > 0)) return drop;
  std::vector<float> dist(mesh.vertices.size(), 0.f);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long v = 0; v < static_cast<long>(mesh.vertices.size()); ++v) {
    const Eigen::Vector3f q = (mesh.vertices[v] - origin).cast<float>();
    float d2 = 0;
    tree.nearest(q.data(), &d2);
    dist[v] = std::sqrt(d2);
  }
  std::vector<std::vector<float>> part(count);
  for (std::size_t v = 0; v < label.size(); ++v) part[label[v]].push_back(dist[v]);
  std::vector<float> median(count, 0.f);
  int largest = 0;
  for (int l = 0; l < count; ++l) {
    auto& d = part[l];
    if (d.size() > part[largest].size()) largest = l;
    if (d.empty()) continue;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    median[l] = d[d.size() / 2];
  }
  for (int l = 0; l < count; ++l) drop[l] = l != largest && median[l] > ratio * median[largest];
  return drop;
}

// Drops, in one pass over one labelling, the parts of the Poisson surface with fewer than
// `min_vertices` vertices and the others the points do not support (unsupportedParts; `tree`:
// the cleaned cloud, in the frame centred on `origin`). Counts each kind in the report.
void dropSpuriousParts(TriangleMesh& mesh, const KdTree3f& tree, const Eigen::Vector3d& origin,
                       long min_vertices, double ratio, int threads, CloudSurfaceReport& R) {
  R.dropped_component_vertices = R.unsupported_part_vertices = 0;
  int count = 0;
  const std::vector<int> label = vertexComponents(mesh, &count);
  if (count <= 1) return;
  std::vector<long> size(count, 0);
  for (int l : label) ++size[l];
  // A part too small to keep counts as small, whether the points support it or not.
  std::vector<char> drop(count, 0);
  for (int l = 0; l < count; ++l) drop[l] = size[l] < min_vertices;
  const std::vector<char> unsupported =
      unsupportedParts(mesh, label, count, tree, origin, ratio, threads);
  long small = 0, unsupported_vertices = 0;
  for (int l = 0; l < count; ++l) {
    if (drop[l])
      small += size[l];
    else if (unsupported[l])
      unsupported_vertices += size[l];
    drop[l] = drop[l] || unsupported[l];
  }
  if (dropParts(mesh, label, drop) == 0) return;  // nothing would be left: all kept
  R.dropped_component_vertices = small;
  R.unsupported_part_vertices = unsupported_vertices;
}

}  // namespace

namespace detail {

long repairTreeCuts(std::vector<Eigen::Vector3d>& N, const std::vector<int>& offsets,
                    const std::vector<int>& adjacent, const std::vector<int>& parent,
                    const std::vector<int>& visit) {
  const int n = static_cast<int>(N.size());
  if (n < 3) return 0;
  // Depths, binary lifting and a preorder (subtree = a range of it).
  std::vector<int> depth(n, 0);
  for (int v : visit)
    if (parent[v] >= 0) depth[v] = depth[parent[v]] + 1;
  int levels = 1;
  while ((1 << levels) < n) ++levels;
  std::vector<std::vector<int>> up(levels, std::vector<int>(n));
  for (int v = 0; v < n; ++v) up[0][v] = parent[v] >= 0 ? parent[v] : v;
  for (int k = 1; k < levels; ++k)
    for (int v = 0; v < n; ++v) up[k][v] = up[k - 1][up[k - 1][v]];
  auto lca = [&](int a, int b) {
    if (depth[a] < depth[b]) std::swap(a, b);
    for (int k = levels - 1; k >= 0; --k)
      if (depth[a] - (1 << k) >= depth[b]) a = up[k][a];
    if (a == b) return a;
    for (int k = levels - 1; k >= 0; --k)
      if (up[k][a] != up[k][b]) {
        a = up[k][a];
        b = up[k][b];
      }
    return up[0][a];
  };
  std::vector<int> child_offsets(n + 1, 0), children(n), pre(n), size(n, 1);
  for (int v = 0; v < n; ++v)
    if (parent[v] >= 0) ++child_offsets[parent[v] + 1];
  for (int v = 0; v < n; ++v) child_offsets[v + 1] += child_offsets[v];
  {
    std::vector<int> fill(child_offsets.begin(), child_offsets.end() - 1);
    for (int v : visit)
      if (parent[v] >= 0) children[fill[parent[v]]++] = v;
  }
  for (auto it = visit.rbegin(); it != visit.rend(); ++it)
    if (parent[*it] >= 0) size[parent[*it]] += size[*it];
  {
    int next = 0;
    std::vector<int> stack;
    for (int r : visit) {
      if (parent[r] >= 0) continue;
      stack.push_back(r);
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        pre[v] = next++;
        for (int c = child_offsets[v]; c < child_offsets[v + 1]; ++c) stack.push_back(children[c]);
      }
    }
  }
  std::vector<int> by_pre(n);
  for (int v = 0; v < n; ++v) by_pre[pre[v]] = v;
  std::vector<int> meet;  // the lowest common ancestor of every link, once
  meet.reserve(adjacent.size() / 2);
  for (int i = 0; i < n; ++i)
    for (int a = offsets[i]; a < offsets[i + 1]; ++a)
      if (adjacent[a] > i) meet.push_back(lca(i, adjacent[a]));
  long flips = 0;
  std::vector<double> cut(n);
  for (int round = 0; round < 64; ++round) {
    std::fill(cut.begin(), cut.end(), 0.0);
    std::size_t e = 0;
    for (int i = 0; i < n; ++i)
      for (int a = offsets[i]; a < offsets[i + 1]; ++a) {
        const int j = adjacent[a];
        if (j <= i) continue;
        const double agree = N[i].dot(N[j]);
        cut[i] += agree;
        cut[j] += agree;
        cut[meet[e++]] -= 2 * agree;
      }
    for (auto it = visit.rbegin(); it != visit.rend(); ++it)
      if (parent[*it] >= 0) cut[parent[*it]] += cut[*it];
    int worst = -1;
    for (int v = 0; v < n; ++v)
      if (parent[v] >= 0 && cut[v] < -1.0 && (worst < 0 || cut[v] < cut[worst])) worst = v;
    if (worst < 0) break;
    for (int q = pre[worst]; q < pre[worst] + size[worst]; ++q) N[by_pre[q]] = -N[by_pre[q]];
    flips += size[worst];
  }
  return flips;
}

}  // namespace detail

namespace {

// The k = neighbours + 1 nearest of n float positions `local`, `stride` floats apart (the point
// itself among them), k per point (-1 where fewer); k is returned.
int nearestNeighbours(const float* local, std::size_t stride, std::size_t n, int neighbours,
                      int threads, std::vector<int>& nbr) {
  const KdTree3f tree(local, n, stride);
  const int k = std::min<int>(neighbours + 1, static_cast<int>(n));
  nbr.assign(n * k, -1);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    std::vector<float> d2(k);
    tree.knn(local + stride * i, k, &nbr[i * k], d2.data());
  }
  return k;
}

// The symmetric k-nearest-neighbour graph (j in knn(i) or i in knn(j)) of n float positions
// `local`, `stride` floats apart, as CSR rows.
void neighbourGraph(const float* local, std::size_t stride, std::size_t n, int neighbours,
                    int threads, std::vector<int>& offsets, std::vector<int>& adjacent) {
  std::vector<int> nbr;
  const int k = nearestNeighbours(local, stride, n, neighbours, threads, nbr);
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(2 * n * k);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < k; ++a) {
      const int j = nbr[i * k + a];
      if (j < 0 || j == static_cast<int>(i)) continue;
      pairs.emplace_back(static_cast<int>(i), j);
      pairs.emplace_back(j, static_cast<int>(i));
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  buildCsr(static_cast<int>(n), pairs, offsets, adjacent);
}

// Prim's minimum spanning tree over the graph, per part, each part rooted at its highest point
// (edge weight 1 - |n_i . n_j| + |n_i . d_ij|, d_ij the unit direction between the points),
// each root's normal turned up and every normal reached turned to agree with its parent's
// (the count is returned).
struct SpanningTree {
  std::vector<int> part, parent, visit;  // visit: every parent before its children
  int parts = 0;
};
long spanningTree(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& N,
                  const std::vector<int>& offsets, const std::vector<int>& adjacent,
                  SpanningTree& T) {
  const std::size_t n = points.size();
  auto weight = [&](int i, int j) {
    const Eigen::Vector3d d = (points[j] - points[i]).normalized();
    return 1.0 - std::abs(N[i].dot(N[j])) + std::abs(N[i].dot(d));
  };
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return points[a].z() > points[b].z(); });
  std::vector<char> done(n, 0);
  T.part.assign(n, -1);
  T.parent.assign(n, -1);
  T.visit.clear();
  T.visit.reserve(n);
  T.parts = 0;
  long flips = 0;
  using Item = std::pair<double, std::pair<int, int>>;  // weight, (from, to)
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (int root : order) {
    if (done[root]) continue;
    if (N[root].z() < 0) N[root] = -N[root];
    heap.push({0.0, {root, root}});
    while (!heap.empty()) {
      const auto [w, edge] = heap.top();
      heap.pop();
      const int from = edge.first, v = edge.second;
      if (done[v]) continue;
      done[v] = 1;
      T.part[v] = T.parts;
      T.visit.push_back(v);
      if (v != from) T.parent[v] = from;
      if (v != from && N[from].dot(N[v]) < 0) {
        N[v] = -N[v];
        ++flips;
      }
      for (int a = offsets[v]; a < offsets[v + 1]; ++a) {
        const int u = adjacent[a];
        if (!done[u]) heap.push({weight(v, u), {v, u}});
      }
    }
    ++T.parts;
  }
  return flips;
}

// The cloud's positions centred on its box, as floats 4 apart (x y z and padding).
pcl::PointCloud<pcl::PointXYZ>::Ptr centredFloats(const std::vector<Eigen::Vector3d>& points) {
  const Eigen::Vector3d centre = boxCentre(points);
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    (*out)[i].getVector3fMap() = (points[i] - centre).cast<float>();
  return out;
}

}  // namespace

long estimateOrientedNormals(PointSet& cloud, int normal_neighbours, int orientation_neighbours,
                             int threads, int* parts_out) {
  const std::size_t n = cloud.points.size();
  // PCA normals in a frame centred on the cloud (float keeps the digits there).
  const Eigen::Vector3d centre = boxCentre(cloud.points);
  auto pcl_cloud = centredFloats(cloud.points);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNumberOfThreads(static_cast<unsigned>(threadCount(threads)));
  ne.setInputCloud(pcl_cloud);
  ne.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setKSearch(normal_neighbours);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  cloud.normals.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d v(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    if (v.allFinite() && v.norm() > 1e-6) cloud.normals[i] = v.normalized();
  }

  // Orientation: Prim's minimum spanning tree over the k-nearest-neighbour graph, per part,
  // each part rooted at its highest point with its normal turned up.
  std::vector<int> offsets, adjacent;
  neighbourGraph(&(*pcl_cloud)[0].x, sizeof(pcl::PointXYZ) / sizeof(float), n,
                 orientation_neighbours, threads, offsets, adjacent);
  auto& N = cloud.normals;
  SpanningTree T;
  long flips = spanningTree(cloud.points, N, offsets, adjacent, T);
  flips += detail::repairTreeCuts(N, offsets, adjacent, T.parent, T.visit);
  // Outward per part: normals point away from the part's centroid on the whole.
  const int parts = T.parts;
  const auto& part = T.part;
  std::vector<Eigen::Vector3d> centroid(parts, Eigen::Vector3d::Zero());
  std::vector<long> count(parts, 0);
  for (std::size_t i = 0; i < n; ++i) {
    centroid[part[i]] += cloud.points[i] - centre;
    ++count[part[i]];
  }
  std::vector<double> outward(parts, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    outward[part[i]] += N[i].dot(cloud.points[i] - centre - centroid[part[i]] / count[part[i]]);
  for (std::size_t i = 0; i < n; ++i)
    if (outward[part[i]] < 0) N[i] = -N[i];
  if (parts_out) *parts_out = parts;
  return flips;
}

long repairGivenNormals(const std::vector<Eigen::Vector3d>& points,
                        std::vector<Eigen::Vector3d>& normals, int orientation_neighbours,
                        int threads) {
  const int n = static_cast<int>(points.size());
  if (n < 3 || static_cast<int>(normals.size()) != n) return 0;
  for (const auto& p : points)
    if (!p.allFinite()) return 0;
  auto local = centredFloats(points);
  // Each point's k nearest; a link (j among i's, or i among j's) counts once.
  std::vector<int> nbr;
  const int k = nearestNeighbours(&(*local)[0].x, sizeof(pcl::PointXYZ) / sizeof(float), n,
                                  orientation_neighbours, threads, nbr);
  const auto counted_from = [&](int i, int j) {  // true for one end of each link
    if (j > i) return true;
    const int* row = &nbr[static_cast<std::size_t>(j) * k];
    return std::find(row, row + k, i) == row + k;
  };
  const auto& N = normals;
  // The noise across the sheet: the median over the points of the RMS offset d . n_i of their
  // neighbours whose normals agree clearly (the other side of a thin part, or a turned patch,
  // left out). The tangent-plane bounds below are at least kNoiseBound x it.
  double noise = 0;
  {
    std::vector<double> rms(n, 0.0);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
    for (int i = 0; i < n; ++i) {
      double sum = 0;
      int count = 0;
      for (int a = 0; a < k; ++a) {
        const int j = nbr[static_cast<std::size_t>(i) * k + a];
        if (j < 0 || j == i || !(N[i].dot(N[j]) > kClearAgreement)) continue;
        const double o = (points[j] - points[i]).dot(N[i]);
        sum += o * o;
        ++count;
      }
      rms[i] = count > 0 ? std::sqrt(sum / count) : -1.0;  // -1: no neighbour agrees
    }
    // The median over the points with an agreeing neighbour (a point without one says nothing
    // of the noise; counted as 0 it lowered the bound).
    rms.erase(std::remove(rms.begin(), rms.end(), -1.0), rms.end());
    if (!rms.empty()) {
      std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
      noise = kNoiseBound * rms[rms.size() / 2];
    }
  }
  // Regions: parts of the graph whose links agree clearly (n_i . n_j > 0.5: a nearly tangent
  // normal agrees a little with both sides of a patch) and run along the sheet (d . n_i and
  // d . n_j at most 0.15 |d|: across a part thinner than the spacing whose one side is turned,
  // links agree too, and one such link would merge the patch with the rest).
  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < k; ++a) {
      const int j = nbr[static_cast<std::size_t>(i) * k + a];
      if (j < 0 || j == i || !(N[i].dot(N[j]) > kClearAgreement)) continue;
      const Eigen::Vector3d d = points[j] - points[i];
      const double limit = std::max(kJoinSlope * d.norm(), noise);
      if (std::abs(d.dot(N[i])) <= limit && std::abs(d.dot(N[j])) <= limit) {
        const int ri = findRoot(root, i), rj = findRoot(root, j);
        if (ri != rj) root[ri] = rj;
      }
    }
  std::vector<int> region(n, -1), id(n, -1), size;  // id: a root's region
  for (int i = 0; i < n; ++i) {
    int& r = id[findRoot(root, i)];
    if (r < 0) {
      r = static_cast<int>(size.size());
      size.push_back(0);
    }
    region[i] = r;
    ++size[r];
  }
  const int regions = static_cast<int>(size.size());
  if (regions < 2) return 0;
  // Evidence between two regions, from their links:
  // - on one sheet, a link that disagrees clearly (n_i . n_j < -0.5) says "opposite" where its
  //   ends lie on one sheet: a link across a solid thinner than the spacing (outward normals
  //   back to back) or across a gap between two parts (face to face) is offset along the
  //   normals, and there the disagreement is right. A turned patch's offsets on one sheet have
  //   either sign and cancel (to second order in the curvature); across a thin sheet they are
  //   all its thickness: such links count when they are each offset by at most 0.3 x their
  //   length, and their offsets' mean is within 0.1 of their mean length;
  // - at a crease (|n_i . n_j| <= 0.5: a box's edge, where the faces' regions meet), each end
  //   lies behind the other's tangent plane (a convex crease) or both in front (a concave
  //   one) when the normals are consistent, and one behind, one in front when one is turned:
  //   d . n_i and d . n_j (d from i to j, both at least 0.25 of |d|) of opposite signs say
  //   "same", of one sign "opposite";
  // - a link that agrees clearly along the sheet (d . n_i and d . n_j at most 0.3 |d|), but
  //   not closely enough to join the regions, says "same".
  struct Between {
    long sheet = 0, same = 0, opposite = 0;
    double offset = 0, length = 0;
  };
  std::map<std::pair<int, int>, Between> between;
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < k; ++a) {
      const int j = nbr[static_cast<std::size_t>(i) * k + a];
      if (j < 0 || j == i || region[i] == region[j] || !counted_from(i, j)) continue;
      const Eigen::Vector3d d = points[j] - points[i];
      const double length = d.norm(), agree = N[i].dot(N[j]);
      if (!(length > 0)) continue;
      if (agree > kClearAgreement) {  // along a sheet, but less so than within a region
        const double limit = std::max(kSheetOffset * length, noise);
        if (std::abs(d.dot(N[i])) <= limit && std::abs(d.dot(N[j])) <= limit)
          ++between[std::minmax(region[i], region[j])].same;
      } else if (agree < -kClearAgreement) {
        const double offset = 0.5 * (d.dot(N[i]) - d.dot(N[j]));
        if (std::abs(offset) > std::max(kSheetOffset * length, noise)) continue;
        Between& b = between[std::minmax(region[i], region[j])];
        ++b.sheet;
        b.offset += offset;
        b.length += length;
      } else if (std::abs(agree) <= kClearAgreement) {  // a crease (false only for NaN)
        const double si = d.dot(N[i]) / length, sj = d.dot(N[j]) / length;
        if (std::abs(si) < kCreaseSlope || std::abs(sj) < kCreaseSlope) continue;
        Between& b = between[std::minmax(region[i], region[j])];
        ++(si * sj < 0 ? b.same : b.opposite);
      }
    }
  struct Link {
    int to;
    long same, opposite;
  };
  std::vector<std::vector<Link>> links(regions);
  for (const auto& [ab, b] : between) {
    const long sheet = std::abs(b.offset) <= kSheetMeanOffset * b.length ? b.sheet : 0;
    if (b.same + b.opposite + sheet == 0) continue;
    links[ab.first].push_back({ab.second, b.same, b.opposite + sheet});
    links[ab.second].push_back({ab.first, b.same, b.opposite + sheet});
  }
  // From the largest region not yet reached, its signs kept, regions are reached along the
  // most evidence first (a maximum spanning tree of the region graph), each turned when its
  // evidence towards the regions already decided says so clearly: by at least 2 links net
  // and 3 to 1 (a point or two at a mesh's fold, with a few links either way, stay).
  std::vector<int> order(regions);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return size[x] > size[y]; });
  std::vector<int> turn(regions, -1);  // -1: undecided, 0 kept, 1 turned
  using Item = std::pair<long, int>;   // evidence towards a decided region, region
  for (int start : order) {
    if (turn[start] >= 0) continue;
    turn[start] = 0;
    std::priority_queue<Item> heap;
    for (const Link& l : links[start]) heap.push({l.same + l.opposite, l.to});
    while (!heap.empty()) {
      const int r = heap.top().second;
      heap.pop();
      if (turn[r] >= 0) continue;
      long vote = 0, evidence = 0;  // vote > 0: for turning
      for (const Link& l : links[r])
        if (turn[l.to] >= 0) {
          vote += (turn[l.to] == 0 ? 1 : -1) * (l.opposite - l.same);
          evidence += l.opposite + l.same;
        }
      turn[r] = vote >= kMinTurnVote && 2 * vote >= evidence ? 1 : 0;
      for (const Link& l : links[r])
        if (turn[l.to] < 0) heap.push({l.same + l.opposite, l.to});
    }
  }
  long turned = 0;
  for (int i = 0; i < n; ++i)
    if (turn[region[i]] == 1) {
      normals[i] = -normals[i];
      ++turned;
    }
  return turned;
}

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

// Of the points pcl::StatisticalOutlierRemoval proposes, those that are outliers by their own
// neighbours' standard too: the mean distance to their k nearest points exceeds `ratio` x the
// median of their k nearest points' own mean distances. The statistical filter compares every
// point with the whole cloud's mean, so on a cloud sampled unevenly it proposes the sparse
// parts' points (clouds of the shared meshes with one half 8x sparser: 184 to 1,257 of some
// 27,000 points, 3%, all clean samples of the surface; on knot.off those from its thinnest
// stretch of tube, which Poisson then pinched off: genus 0 instead of 1). A point in a sparse
// part has neighbours as sparse as itself (ratio near 1; at an abrupt 8x change of density
// about sqrt(8) = 2.8); a stray point off the surface has neighbours on the surface, packed
// as tightly as the sampling (ratio: its distance over the spacing).
std::vector<char> localOutliers(const Cloud& cloud, const pcl::Indices& proposed, int k,
                                double ratio, int threads) {
  const KdTree3f tree(&cloud[0].x, cloud.size(), sizeof(pcl::PointNormal) / sizeof(float));
  // A point's k nearest others (into `out`, k slots, -1 past the found) and its mean distance.
  auto neighbours = [&](int i, int* out) {
    std::vector<int> idx(k + 1);
    std::vector<float> d2(k + 1);
    const int found = tree.knn(&cloud[i].x, k + 1, idx.data(), d2.data());
    double sum = 0;
    int n = 0;
    for (int j = 0; j < found && n < k; ++j) {
      if (idx[j] == i) continue;
      sum += std::sqrt(static_cast<double>(d2[j]));
      out[n++] = idx[j];
    }
    for (int j = n; j < k; ++j) out[j] = -1;
    return n > 0 ? sum / n : 0.0;
  };
  // Three passes, each parallel and independent of the thread count: the proposed points'
  // neighbours, the mean distance of every point among them, the decisions.
  const long np = static_cast<long>(proposed.size());
  std::vector<int> around(static_cast<std::size_t>(np) * k);
  std::vector<double> own(np);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long j = 0; j < np; ++j)
    own[j] = neighbours(static_cast<int>(proposed[j]), &around[static_cast<std::size_t>(j) * k]);
  std::vector<double> mean_distance(cloud.size(), -1.0);
  std::vector<int> needed;
  {
    std::vector<char> mark(cloud.size(), 0);
    for (int q : around)
      if (q >= 0 && !mark[q]) mark[q] = 1, needed.push_back(q);
  }
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long t = 0; t < static_cast<long>(needed.size()); ++t) {
    std::vector<int> unused(k);
    mean_distance[needed[t]] = neighbours(needed[t], unused.data());
  }
  std::vector<char> confirmed(proposed.size(), 0);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long j = 0; j < np; ++j) {
    std::vector<double> theirs;
    for (int m = 0; m < k; ++m) {
      const int q = around[static_cast<std::size_t>(j) * k + m];
      if (q >= 0) theirs.push_back(mean_distance[q]);
    }
    if (theirs.empty()) continue;
    std::nth_element(theirs.begin(), theirs.begin() + theirs.size() / 2, theirs.end());
    confirmed[j] = own[j] > ratio * theirs[theirs.size() / 2];
  }
  return confirmed;
}

// The outliers of `cloud` (ascending indices): proposed by the statistical filter, confirmed
// by localOutliers (outlier_local_ratio > 0).
std::vector<int> outlierIndices(const Cloud::ConstPtr& cloud, const CloudParameters& P,
                                long* proposed_count, int threads) {
  *proposed_count = 0;
  if (P.outlier_neighbours <= 0 || static_cast<int>(cloud->size()) <= P.outlier_neighbours + 1)
    return {};
  pcl::StatisticalOutlierRemoval<pcl::PointNormal> sor(true);  // true: removed indices kept
  sor.setMeanK(P.outlier_neighbours);
  sor.setStddevMulThresh(P.outlier_stddev);
  sor.setInputCloud(cloud);
  pcl::Indices kept;
  sor.filter(kept);
  const auto& proposed = *sor.getRemovedIndices();
  *proposed_count = static_cast<long>(proposed.size());
  std::vector<int> out;
  if (proposed.empty()) return out;
  std::vector<char> confirmed(proposed.size(), 1);
  if (P.outlier_local_ratio > 0)
    confirmed =
        localOutliers(*cloud, proposed, P.outlier_neighbours, P.outlier_local_ratio, threads);
  for (std::size_t j = 0; j < proposed.size(); ++j)
    if (confirmed[j]) out.push_back(static_cast<int>(proposed[j]));
  std::sort(out.begin(), out.end());
  return out;
}

// Voxel grid, then outlier removal (statistical, confirmed locally); `cloud` is replaced.
void cleanUp(Cloud::Ptr& cloud, const CloudParameters& P, double diag, bool given, int threads,
             CloudSurfaceReport& R) {
  if (P.voxel_size > 0) {
    pcl::VoxelGrid<pcl::PointNormal> grid;
    const float leaf = static_cast<float>(P.voxel_size * diag);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.setInputCloud(cloud);
    auto down = pcl::make_shared<Cloud>();
    grid.filter(*down);
    if (given)  // averaged normals, made unit again
      for (auto& q : *down) {
        const float len = q.getNormalVector3fMap().norm();
        if (len > 1e-6f) q.getNormalVector3fMap() /= len;
      }
    cloud = down;
  }
  R.after_voxel_grid = static_cast<long>(cloud->size());
  long proposed = 0;
  const std::vector<int> out = outlierIndices(cloud, P, &proposed, threads);
  R.outliers_proposed = proposed;
  R.outliers_removed = static_cast<long>(out.size());
  if (out.empty()) return;
  std::vector<char> drop(cloud->size(), 0);
  for (int i : out) drop[i] = 1;
  auto kept = pcl::make_shared<Cloud>();
  kept->reserve(cloud->size() - out.size());
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (!drop[i]) kept->push_back((*cloud)[i]);
  cloud = kept;
}

// Estimated, oriented normals; points without one are dropped.
void addNormals(Cloud::Ptr& cloud, const CloudParameters& P, int k, int threads,
                CloudSurfaceReport& R) {
  PointSet work;
  work.points.reserve(cloud->size());
  for (const auto& q : *cloud) work.points.push_back(q.getVector3fMap().cast<double>());
  R.normals_estimated = true;
  R.normals_flipped =
      estimateOrientedNormals(work, k, P.orientation_neighbours, threads, &R.orientation_parts);
  auto with = pcl::make_shared<Cloud>();
  for (std::size_t i = 0; i < work.points.size(); ++i) {
    if (work.normals[i].squaredNorm() == 0) {
      ++R.without_normal;
      continue;
    }
    pcl::PointNormal q = (*cloud)[i];
    q.getNormalVector3fMap() = work.normals[i].cast<float>();
    with->push_back(q);
  }
  cloud = with;
}

// The shape of the cloud's k-nearest neighbourhoods (`tree`: the cloud's points), over (at
// most about 20,000 of) the points: the median RMS distance of a point's k nearest points to
// the plane through their centroid that fits them best (the square root of their covariance's
// smallest eigenvalue), and the median distance to the k-th of them. A smooth surface sampled
// without noise gives a thickness of a small fraction of the radius (its curvature over the
// neighbourhood); a noisy one, up to the noise once the radius is several times wider.
struct Neighbourhoods {
  double thickness = 0;  ///< median RMS distance to the best plane
  double radius = 0;     ///< median distance to the k-th nearest
  double breadth = 0;    ///< median of the RMS distance along the second principal axis over radius
};

Neighbourhoods neighbourhoodShape(const Cloud& cloud, const KdTree3f& tree, int k, int threads) {
  Neighbourhoods out;
  const std::size_t n = cloud.size();
  if (n < 4) return out;
  k = std::max(3, std::min<int>(k, static_cast<int>(n)));
  const std::size_t step = std::max<std::size_t>(1, n / 20000);
  const long queries = static_cast<long>((n + step - 1) / step);
  std::vector<double> rms(queries, 0.0), far(queries, 0.0), breadth(queries, 0.0);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long q = 0; q < queries; ++q) {
    std::vector<int> idx(k);
    std::vector<float> d2(k);
    const int found = tree.knn(cloud[q * step].data, k, idx.data(), d2.data());
    if (found < 3) continue;
    far[q] = std::sqrt(static_cast<double>(d2[found - 1]));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < found; ++j) mean += cloud[idx[j]].getVector3fMap().cast<double>();
    mean /= found;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j = 0; j < found; ++j) {
      const Eigen::Vector3d d = cloud[idx[j]].getVector3fMap().cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / found, Eigen::EigenvaluesOnly);
    rms[q] = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
    breadth[q] = far[q] > 0 ? std::sqrt(std::max(0.0, eig.eigenvalues()[1])) / far[q] : 0.0;
  }
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  out.thickness = median(rms);
  out.radius = median(far);
  out.breadth = median(breadth);
  return out;
}

// estimateCloudScale on the cloud's kd-tree. A neighbourhood's span: its radius over its
// thickness. It first rises with k as the neighbourhoods outgrow the noise (below, a plane
// through k points runs through the noise and their thickness underestimates it), then falls
// as they take in the surface's curvature; the noise is the thickness where it peaks or
// reaches noise_span.
CloudScale cloudScale(const Cloud& cloud, const KdTree3f& tree, const CloudParameters& P,
                      int threads) {
  std::vector<std::pair<int, Neighbourhoods>> seen;
  const auto span = [](const Neighbourhoods& g) {
    return g.radius / std::max(g.thickness, 1e-300);
  };
  bool rose = false;
  for (int k = P.normal_neighbours;; k *= 2) {
    seen.emplace_back(k, neighbourhoodShape(cloud, tree, k, threads));
    const Neighbourhoods& h = seen.back().second;
    if (seen.size() > 1) {
      const bool falls = span(h) < span(seen[seen.size() - 2].second);
      if (falls && rose) {
        seen.pop_back();  // wider is thicker again: the surface's curvature, not the noise
        break;
      }
      rose = rose || !falls;
    }
    if (!(P.noise_span > 0) || span(h) >= P.noise_span || 2 * k > P.normal_max_neighbours) break;
  }
  CloudScale out;
  out.noise = seen.back().second.thickness;
  out.normal_neighbours = seen.back().first;
  for (const auto& [k, h] : seen)
    if (h.radius >= P.normal_span * out.noise) {
      out.normal_neighbours = k;
      break;
    }
  // Scan lines (a sweeping scanner's profiles, a stack of slice contours): points dense along
  // lines farther apart than k nearest points reach. Such neighbourhoods lie along a line and
  // fix no plane (PCA then picks any direction across the line); k doubles until they span
  // lines side by side. The breadth of a neighbourhood of a surface sampled evenly is about
  // 0.4 (the RMS distance along the second axis of a disc, half its radius), of one along a line
  // under 0.1.
  const auto shapeAt = [&](int k) {
    for (const auto& [kk, h] : seen)
      if (kk == k) return h;
    seen.emplace_back(k, neighbourhoodShape(cloud, tree, k, threads));
    return seen.back().second;
  };
  if (P.normal_breadth > 0) {
    int k = out.normal_neighbours;
    while (shapeAt(k).breadth < P.normal_breadth && 2 * k <= P.normal_max_neighbours) k *= 2;
    out.normal_neighbours = k;
  }
  return out;
}

// The depth whose cells (pcl::Poisson's cube: 1.1 x the largest extent) are at least
// `cell_noise` x `noise` wide, at most `depth`, at least 4.
int poissonDepth(const Cloud& cloud, int depth, double noise, double cell_noise) {
  if (!(cell_noise > 0) || !(noise > 0) || cloud.empty()) return depth;
  Eigen::Vector3f lo = cloud[0].getVector3fMap(), hi = lo;
  for (const auto& q : cloud) {
    lo = lo.cwiseMin(q.getVector3fMap());
    hi = hi.cwiseMax(q.getVector3fMap());
  }
  const double cube = 1.1 * static_cast<double>((hi - lo).maxCoeff());
  while (depth > 4 && cube / std::ldexp(1.0, depth) < cell_noise * noise) --depth;
  return depth;
}

std::atomic<bool> g_capture_poisson{false};

// PCL's default cube: 1.1 x the points' largest side.
constexpr double kPoissonScale = 1.1;

// Whether `mesh` (Poisson's, in the cloud's local frame plus `origin`) is cut open at the faces
// of the cube PCL's Poisson solves in: the cube centred on the points' bounding box, `scale` x
// its largest side (PoissonRecon's setTree), split 2^depth times. Where a misoriented patch of
// normals lets the indicator function leak, the iso-surface runs out to that cube and is cut
// there (elk.off's noisy cloud: a hole 1.4 x the diagonal round, all its 92 edges on the
// cube's faces): an open surface, whose balls then leak out of it. Poisson's surface is
// otherwise closed (setManifold), so a boundary edge with both ends within a cell of one face
// tells.
bool cutOpenByCube(const TriangleMesh& mesh, const Cloud& cloud, const Eigen::Vector3d& origin,
                   double scale, int depth) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : cloud) {
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>();
    if (!q.allFinite()) continue;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (!(hi.x() >= lo.x())) return false;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double half = 0.5 * scale * (hi - lo).maxCoeff();
  const double cell = 2 * half / std::ldexp(1.0, depth);
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * mesh.faces.size());
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k)
      edges.emplace_back(std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  const auto onFace = [&](int v, int axis, int side) {
    const double x = mesh.vertices[v][axis] - origin[axis] - centre[axis];
    return side > 0 ? x >= half - cell : x <= -half + cell;
  };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1)
      for (int axis = 0; axis < 3; ++axis)
        for (int side : {-1, 1})
          if (onFace(edges[i].first, axis, side) && onFace(edges[i].second, axis, side))
            return true;
    i = j;
  }
  return false;
}

TriangleMesh poissonSurface(const Cloud::Ptr& cloud, const CloudParameters& P, int depth,
                            double scale, const Eigen::Vector3d& origin, long& messages) {
  pcl::Poisson<pcl::PointNormal> poisson;
  poisson.setDepth(depth);
  poisson.setScale(static_cast<float>(scale));
  poisson.setSamplesPerNode(static_cast<float>(P.poisson_samples_per_node));
  // One thread: PCL's Poisson solver sums in a thread-dependent order, and two threads gave two
  // different surfaces for the same cloud; the result must not depend on the machine.
  poisson.setThreads(1);
  poisson.setManifold(true);
  poisson.setOutputPolygons(false);
  poisson.setInputCloud(cloud);
  pcl::PolygonMesh poly;
  {
    StdoutCapture capture(g_capture_poisson.load());
    poisson.reconstruct(poly);
    messages += capture.finish();
  }
  pcl::PointCloud<pcl::PointXYZ> verts;
  pcl::fromPCLPointCloud2(poly.cloud, verts);
  TriangleMesh mesh;
  mesh.vertices.reserve(verts.size());
  for (const auto& v : verts) mesh.vertices.push_back(v.getVector3fMap().cast<double>() + origin);
  const int nv = static_cast<int>(verts.size());
  for (const auto& p : poly.polygons) {
    if (p.vertices.size() != 3) continue;
    const Face f = {static_cast<int>(p.vertices[0]), static_cast<int>(p.vertices[1]),
                    static_cast<int>(p.vertices[2])};
    if (f[0] >= 0 && f[1] >= 0 && f[2] >= 0 && f[0] < nv && f[1] < nv && f[2] < nv)
      mesh.faces.push_back(f);
  }
  return mesh;
}

// The share of the surface's vertices farther than coverage_distance from every point.
double uncoveredFraction(const TriangleMesh& mesh, const KdTree3f& tree, double distance,
                         const Eigen::Vector3d& origin, int threads) {
  const float limit2 = static_cast<float>(distance * distance);
  long far = 0;
#pragma omp parallel for num_threads(threadCount(threads)) reduction(+ : far)
  for (long v = 0; v < static_cast<long>(mesh.vertices.size()); ++v) {
    const Eigen::Vector3f q = (mesh.vertices[v] - origin).cast<float>();
    float d2 = 0;
    if (tree.nearest(q.data(), &d2) < 0 || d2 > limit2) ++far;
  }
  return static_cast<double>(far) / std::max<std::size_t>(1, mesh.vertices.size());
}

// The points thickened into a closed shell: the zero set of the distance to the nearest of
// their tangent discs (centred at each point, across its normal, as wide as the distance to its
// kShellDiscNeighbour-th nearest point, so that they cover the sheet's gaps however unevenly it
// is sampled), minus `half` = `cells` x the grid's cell; by marching tetrahedra on a grid of
// Poisson's cells at `depth` (its cube is kPoissonScale x the largest extent), coarser where the
// shell would have more than kShellVertexBudget vertices or the grid more than
// kMaxShellGridVertices. Local frame in, world frame out.
TriangleMesh shellSurface(const Cloud& cloud, const KdTree3f& tree, int depth, double cells,
                          const Eigen::Vector3d& origin, int threads, double& half) {
  const long n = static_cast<long>(cloud.size());
  std::vector<float> disc(n, 0.0f);
#pragma omp parallel for num_threads(threadCount(threads))
  for (long i = 0; i < n; ++i) {
    int idx[kShellDiscNeighbour + 1];
    float d2[kShellDiscNeighbour + 1];
    const int found = tree.knn(cloud[i].data, kShellDiscNeighbour + 1, idx, d2);
    disc[i] = found > 1 ? std::sqrt(d2[found - 1]) : 0.0f;
  }
  // A point far from the rest (a stray the outlier filter kept) would otherwise spread a disc
  // as wide as that gap, and the grid with it.
  std::vector<float> sorted = disc;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const float widest_allowed = kShellWidestDisc * sorted[n / 2];
  for (float& r : disc) r = std::min(r, widest_allowed);
  const float widest = *std::max_element(disc.begin(), disc.end());
  // The sheet's area (kShellDiscNeighbour points in a disc of radius disc[i] round each), and
  // the cells that keep the shell's two sides within kShellVertexBudget vertices (marching
  // tetrahedra make about kShellVerticesPerCell of them per cell's square of surface).
  double area = 0;
  for (float r : disc) area += M_PI * double(r) * r / kShellDiscNeighbour;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : cloud) {
    lo = lo.cwiseMin(p.getVector3fMap().cast<double>());
    hi = hi.cwiseMax(p.getVector3fMap().cast<double>());
  }
  double cell = kPoissonScale * (hi - lo).maxCoeff() / std::ldexp(1.0, depth);
  cell = std::max(cell, std::sqrt(kShellVerticesPerCell * 2 * area / kShellVertexBudget));
  half = cells * cell;
  const auto vertices = [&](double c) {
    const Eigen::Vector3d g = ((hi - lo).array() + 2 * (widest + half + 2 * c)) / c + 2;
    return g.x() * g.y() * g.z();
  };
  while (vertices(cell) > kMaxShellGridVertices) half = cells * (cell *= 1.25);
  const double reach = half + 2 * cell;
  const auto distance = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3f q = x.cast<float>();
    int idx[kShellCandidates];
    float d2[kShellCandidates];
    const int found = tree.knn(q.data(), kShellCandidates, idx, d2);
    double best = reach;
    for (int c = 0; c < found; ++c) {
      const auto& p = cloud[idx[c]];
      const Eigen::Vector3d v = x - p.getVector3fMap().cast<double>();
      const Eigen::Vector3d nrm = p.getNormalVector3fMap().cast<double>();
      const double along = v.dot(nrm), across = (v - along * nrm).norm();
      const double out = std::max(0.0, across - disc[idx[c]]);
      best = std::min(best, std::sqrt(out * out + along * along));
    }
    return best - half;
  };
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(widest + reach);
  TriangleMesh mesh = shapes::implicitSurface(distance, lo - margin, hi + margin, cell);
  for (auto& v : mesh.vertices) v += origin;
  return mesh;
}

// The winding number of the closed triangles `faces` of `mesh` round p (the solid angles they
// subtend, over 4 pi: +-1 inside, 0 outside; Van Oosterom and Strackee's formula).
double windingNumber(const Eigen::Vector3d& p, const TriangleMesh& mesh,
                     const std::vector<int>& faces) {
  double total = 0;
  for (int f : faces) {
    const Eigen::Vector3d a = mesh.vertices[mesh.faces[f][0]] - p,
                          b = mesh.vertices[mesh.faces[f][1]] - p,
                          c = mesh.vertices[mesh.faces[f][2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    total += 2 * std::atan2(a.dot(b.cross(c)),
                            la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return total / (4 * M_PI);
}

// Drops the parts of a shell that lie inside another of its parts: the inner walls of a shell
// round points that enclose a volume (what is left is their surface dilated by the shell's
// thickness). Returns the parts dropped.
int dropInnerWalls(TriangleMesh& mesh) {
  int parts = 0;
  const std::vector<int> label = vertexComponents(mesh, &parts);
  if (parts < 2) return 0;
  std::vector<std::vector<int>> faces(parts);
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f)
    faces[label[mesh.faces[f][0]]].push_back(f);
  std::vector<int> first(parts, -1);
  for (int v = static_cast<int>(mesh.vertices.size()) - 1; v >= 0; --v) first[label[v]] = v;
  std::vector<char> drop(parts, 0);
  int dropped = 0;
  for (int a = 0; a < parts; ++a)
    for (int b = 0; b < parts && !drop[a]; ++b)
      if (b != a && first[a] >= 0 &&
          std::abs(windingNumber(mesh.vertices[first[a]], mesh, faces[b])) > 0.5) {
        drop[a] = 1;
        ++dropped;
      }
  if (dropped > 0) dropParts(mesh, label, drop);
  return dropped;
}

// A kd-tree of `points` (not empty) in the frame centred at `origin`: float keeps the digits
// there that a map frame's offset would take.
std::unique_ptr<KdTree3f> localFrameTree(const std::vector<Eigen::Vector3d>& points,
                                         const Eigen::Vector3d& origin) {
  std::vector<float> xyz;
  xyz.reserve(3 * points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d l = p - origin;
    xyz.insert(xyz.end(), {float(l.x()), float(l.y()), float(l.z())});
  }
  return std::make_unique<KdTree3f>(xyz.data(), points.size());
}

}  // namespace

CloudPointTree::CloudPointTree(const std::vector<Eigen::Vector3d>& points)
    : origin_(points.empty() ? Eigen::Vector3d::Zero() : boxCentre(points)), size_(points.size()) {
  if (points.empty()) throw Error("CloudPointTree: no points");
  tree_ = localFrameTree(points, origin_);
}

CloudPointTree::~CloudPointTree() = default;

namespace {
// `points` (and `normals`, if given; else zero) as a float cloud in the frame centred at `origin`.
Cloud::Ptr centredCloud(const std::vector<Eigen::Vector3d>& points,
                        const std::vector<Eigen::Vector3d>* normals,
                        const Eigen::Vector3d& origin) {
  auto cloud = pcl::make_shared<Cloud>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    pcl::PointNormal& q = (*cloud)[i];
    q.getVector3fMap() = (points[i] - origin).cast<float>();
    q.getNormalVector3fMap() =
        normals ? (*normals)[i].cast<float>() : Eigen::Vector3f::Zero().eval();
    q.curvature = 0;
  }
  return cloud;
}
}  // namespace

std::vector<int> cloudOutliers(const std::vector<Eigen::Vector3d>& points, const CloudParameters& P,
                               long* proposed, int threads) {
  long here = 0;
  if (!proposed) proposed = &here;
  *proposed = 0;
  if (points.empty()) return {};
  const Eigen::Vector3d origin = boxCentre(points);
  return outlierIndices(centredCloud(points, nullptr, origin), P, proposed, threads);
}

CloudScale estimateCloudScale(const std::vector<Eigen::Vector3d>& points, const CloudParameters& P,
                              int threads) {
  if (points.size() < 4) return {};
  const Cloud::Ptr cloud = centredCloud(points, nullptr, boxCentre(points));
  const KdTree3f tree((*cloud)[0].data, cloud->size(), sizeof(pcl::PointNormal) / sizeof(float));
  return cloudScale(*cloud, tree, P, threads);
}

void setCapturePoissonOutput(bool capture) { g_capture_poisson.store(capture); }
bool capturePoissonOutput() { return g_capture_poisson.load(); }

namespace {
// Per component of `surface` (labels `label`, `parts` of them): whether the points whose
// nearest vertex lies on it (`point_vertex`) have normals pointing into it (n . the vertex
// normal < 0) at least twice as often as out of it. Only closed components count (an open
// one, such as Poisson's sheet through a flat patch, has no inside: its orientation is the
// rounding's). All zero when the sizes do not match.
std::vector<char> invertedParts(const TriangleMesh& surface, const std::vector<int>& label,
                                int parts, const std::vector<int>& point_vertex,
                                const std::vector<Eigen::Vector3d>& normals) {
  std::vector<char> turn(parts, 0);
  if (point_vertex.size() != normals.size() || surface.normals.size() != surface.vertices.size())
    return turn;
  std::vector<char> open(parts, 0);  // a component with an edge of one face
  {
    std::vector<std::pair<int, int>> edges;
    edges.reserve(3 * surface.faces.size());
    for (const auto& f : surface.faces)
      for (int k = 0; k < 3; ++k) edges.emplace_back(std::minmax(f[k], f[(k + 1) % 3]));
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      if (j - i == 1) open[label[edges[i].first]] = 1;
      i = j;
    }
  }
  std::vector<long> in(parts, 0), out(parts, 0);
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const int v = point_vertex[i];
    if (v < 0) continue;
    const double d = normals[i].dot(surface.normals[v]);
    if (d < 0) ++in[label[v]];
    if (d > 0) ++out[label[v]];
  }
  for (int c = 0; c < parts; ++c) turn[c] = !open[c] && in[c] > 0 && in[c] >= 2 * out[c];
  return turn;
}
}  // namespace

TriangleMesh reconstructCloudSurface(const PointSet& input, const CloudParameters& P,
                                     CloudSurfaceReport* report_out, int threads,
                                     const std::string& what,
                                     std::vector<Eigen::Vector3d>* turned_normals,
                                     std::vector<int>* point_vertex) {
  CloudSurfaceReport local_report;
  CloudSurfaceReport& R = report_out ? *report_out : local_report;
  R = CloudSurfaceReport();
  R.points = static_cast<long>(input.points.size());
  if (static_cast<long>(input.points.size()) < kMinCloudPoints)
    throw Error(what + ": only " + std::to_string(input.points.size()) +
                " points (a cloud needs at least " + std::to_string(kMinCloudPoints) + ")");
  const double diag = boundingBoxDiagonal(input.points);
  if (!(diag > 0) || !std::isfinite(diag)) throw Error(what + ": the points have no extent");
  const Eigen::Vector3d origin = boxCentre(input.points);
  const bool given = usesGivenNormals(input, P);

  // Given normals turned where a patch disagrees, before the voxel grid averages them (across
  // a patch's rim into nearly tangent normals).
  auto t0 = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3d> repaired;
  if (given && P.repair_given_normals) {
    repaired = input.normals;
    R.given_normals_turned =
        repairGivenNormals(input.points, repaired, P.orientation_neighbours, threads);
  }
  const double seconds_repair = secondsSince(t0);
  // Everything runs in a frame centred on the cloud: float keeps the digits there.
  t0 = std::chrono::steady_clock::now();
  Cloud::Ptr cloud = centredCloud(
      input.points, given ? (R.given_normals_turned > 0 ? &repaired : &input.normals) : nullptr,
      origin);
  if (turned_normals) turned_normals->clear();
  if (point_vertex) point_vertex->clear();
  if (R.given_normals_turned == 0) std::vector<Eigen::Vector3d>().swap(repaired);
  cleanUp(cloud, P, diag, given, threads, R);
  if (static_cast<long>(cloud->size()) < kMinCloudPoints)
    throw Error(what + ": only " + std::to_string(cloud->size()) +
                " points left after downsampling and outlier removal");
  // The noise and the normals' neighbourhood size, on the cleaned points (counted with the
  // clean-up's seconds: it is done whether or not the normals are given).
  auto tree = std::make_unique<KdTree3f>((*cloud)[0].data, cloud->size(),
                                         sizeof(pcl::PointNormal) / sizeof(float));
  const CloudScale scale = cloudScale(*cloud, *tree, P, threads);
  R.noise = scale.noise / diag;
  R.seconds_cleanup = secondsSince(t0);

  t0 = std::chrono::steady_clock::now();
  if (!given) {
    R.normal_neighbours = scale.normal_neighbours;
    tree.reset();  // the normals build their own; freed first, it would raise the peak memory
    addNormals(cloud, P, R.normal_neighbours, threads, R);
    if (static_cast<long>(cloud->size()) < kMinCloudPoints)
      throw Error(what + ": only " + std::to_string(cloud->size()) +
                  " points have a normal (their neighbourhoods are degenerate)");
    tree = std::make_unique<KdTree3f>((*cloud)[0].data, cloud->size(),
                                      sizeof(pcl::PointNormal) / sizeof(float));
  }
  R.seconds_normals = secondsSince(t0) + seconds_repair;

  // Surface: Poisson, the parts worth keeping, cleaned like a mesh file. Given normals that
  // point into it as a whole (Poisson's surface is then the same up to rounding: its indicator
  // changes sign, and the cleaning turns its faces outward) are turned on the parts where they
  // do, and the surface is made again from them (the result is that of the normals turned).
  TriangleMesh mesh;
  std::vector<int> nearest, inverted;
  const std::size_t warnings_before = R.warnings.size();
  const long messages_before = R.poisson_messages;
  long open_edges = 0;            // the surface stays open: its boundary edges
  const auto makeSurface = [&] {  // the surface, its report fields and warnings
    t0 = std::chrono::steady_clock::now();
    R.warnings.resize(warnings_before);
    R.poisson_messages = messages_before;
    R.encloses_volume = true;
    open_edges = 0;
    R.poisson_depth = poissonDepth(*cloud, P.poisson_depth, scale.noise, P.poisson_cell_noise);
    // Poisson at a depth, its small and unsupported parts dropped, cleaned like a mesh file.
    // A surface cut open at Poisson's cube that the cleaning does not close (a hole larger than
    // mesh.max_hole_perimeter) is made again in a cube twice as large, one level deeper (the
    // same cells), up to poisson_cube_doublings times.
    const auto surfaceAt = [&](int depth, CloudSurfaceReport& into, MeshCleaningReport& cleaning) {
      TriangleMesh m;
      into.poisson_cube_doublings = 0;
      long messages = 0;  // the surface kept's
      for (double scale = kPoissonScale;; scale *= 2, ++into.poisson_cube_doublings) {
        const int d = depth + into.poisson_cube_doublings;
        messages = 0;
        m = poissonSurface(cloud, P, d, scale, origin, messages);
        const bool cut = cutOpenByCube(m, *cloud, origin, scale, d);
        cleaning = MeshCleaningReport();
        if (!m.faces.empty()) {
          dropSpuriousParts(
              m, *tree, origin,
              static_cast<long>(std::ceil(P.min_component_fraction * m.vertices.size())),
              P.unsupported_part_ratio, threads, into);
          cleanMesh(m, cleaning, what + " (reconstructed surface)");
        }
        into.poisson_cut_open = cut && computeStatistics(m).boundary_edges > 0;
        if (!into.poisson_cut_open || into.poisson_cube_doublings >= P.poisson_cube_doublings)
          break;
      }
      R.poisson_messages += messages;
      return m;
    };
    MeshCleaningReport cleaning;
    mesh = surfaceAt(R.poisson_depth, R, cleaning);
    if (mesh.faces.empty())
      throw Error(what + ": the surface reconstruction produced no triangles");
    if (R.poisson_cube_doublings > 0) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "the reconstructed surface ran out to the faces of Poisson's cube and was cut "
                    "open there, a hole the cleaning does not fill (normals that disagree let it "
                    "leak); made again in a cube %d x as large at depth %d%s",
                    1 << R.poisson_cube_doublings, R.poisson_depth + R.poisson_cube_doublings,
                    R.poisson_cut_open ? ", still cut open" : ", closed");
      R.warnings.push_back(text);
    }
    for (const auto& w : cleaning.warnings) R.warnings.push_back("reconstructed surface: " + w);
    const MeshStatistics stats = computeStatistics(mesh);
    R.surface_vertices = stats.vertices;
    R.surface_faces = stats.faces;
    R.surface_components = stats.components;
    R.surface_genus = stats.genus;
    if (P.genus_check && R.poisson_depth > 4) {
      CloudSurfaceReport coarse_report;
      MeshCleaningReport coarse_cleaning;
      const TriangleMesh coarse = surfaceAt(R.poisson_depth - 1, coarse_report, coarse_cleaning);
      const MeshStatistics coarse_stats = computeStatistics(coarse);
      R.check_depth = R.poisson_depth - 1;
      R.check_genus = coarse_stats.genus;
      R.check_components = coarse_stats.components;
      if (R.check_genus != R.surface_genus || R.check_components != R.surface_components) {
        char text[400];
        std::snprintf(
            text, sizeof text,
            "the reconstructed surface's topology depends on the Poisson depth (depth %d: "
            "genus %d, %d part(s); depth %d: genus %d, %d part(s)): parts closer than a "
            "cell, thinner than one, or sampled too sparsely; the graph's cycles and "
            "components follow depth %d's surface",
            R.poisson_depth, R.surface_genus, R.surface_components, R.check_depth, R.check_genus,
            R.check_components, R.poisson_depth);
        R.warnings.push_back(text);
      }
    }
    R.seconds_surface += secondsSince(t0);
    if (R.poisson_messages > 0)
      R.warnings.push_back("PCL's Poisson reported " + std::to_string(R.poisson_messages) +
                           " marching-cubes edge(s) it could not pair (its messages were "
                           "captured); a hole this leaves is filled like a mesh file's, up to "
                           "mesh.max_hole_perimeter");

    R.uncovered_fraction =
        uncoveredFraction(mesh, *tree, P.coverage_distance * diag, origin, threads);
    // A cloud that does not enclose a volume: flagged once. A surface that stays open is said
    // below, with what is made of it; a closed one much of which is far from the points, here.
    if (stats.boundary_edges > 0) {
      open_edges = static_cast<long>(stats.boundary_edges);
    } else if (R.uncovered_fraction > P.max_uncovered) {
      R.encloses_volume = false;
      char text[320];
      std::snprintf(text, sizeof text,
                    "the cloud does not enclose a volume: %.0f%% of the reconstructed surface lies "
                    "farther than %g of the diagonal from every point (one side of an object?); "
                    "the skeleton is that of the closed surface Poisson completed",
                    100 * R.uncovered_fraction, P.coverage_distance);
      R.warnings.push_back(text);
    }
  };
  makeSurface();
  if (given) {
    auto t_inverted = std::chrono::steady_clock::now();
    nearest = nearestVertices(mesh, input.points);
    std::vector<char> turn;  // per surface vertex: on a part whose normals are turned
    inverted = invertedNormalPoints(mesh, nearest,
                                    R.given_normals_turned > 0 ? repaired : input.normals, &turn);
    if (!inverted.empty()) {
      // The cleaned points' normals on those parts turned (the voxel grid's averages of the
      // turned normals are the turned averages), and the surface made again from them.
      std::vector<Eigen::Vector3d> cleaned(cloud->size());
      for (std::size_t i = 0; i < cloud->size(); ++i)
        cleaned[i] = (*cloud)[i].getVector3fMap().cast<double>() + origin;
      const std::vector<int> cleaned_vertex = nearestVertices(mesh, cleaned);
      for (std::size_t i = 0; i < cloud->size(); ++i)
        if (cleaned_vertex[i] >= 0 && turn[cleaned_vertex[i]])
          (*cloud)[i].getNormalVector3fMap() = -(*cloud)[i].getNormalVector3fMap();
      R.seconds_normals += secondsSince(t_inverted);
      makeSurface();
      t_inverted = std::chrono::steady_clock::now();
      nearest = nearestVertices(mesh, input.points);
    }
    R.seconds_normals += secondsSince(t_inverted);
  }
  if (open_edges > 0) {
    // An open surface (nothing of it is turned: an open part has no inside) has nearly no
    // balls under it; the shell round the points has, and its skeleton is the sheet's.
    R.encloses_volume = false;
    char text[640];
    if (P.open_shell_cells > 0) {
      t0 = std::chrono::steady_clock::now();
      double half = 0;
      mesh =
          shellSurface(*cloud, *tree, R.poisson_depth, P.open_shell_cells, origin, threads, half);
      MeshCleaningReport cleaning;
      cleanMesh(mesh, cleaning, what + " (shell round the points)");
      for (const auto& w : cleaning.warnings) R.warnings.push_back("shell: " + w);
      if (mesh.faces.empty()) throw Error(what + ": the shell round the points has no triangles");
      const int inner = dropInnerWalls(mesh);
      const MeshStatistics stats = computeStatistics(mesh);
      R.surface_vertices = stats.vertices;
      R.surface_faces = stats.faces;
      R.surface_components = stats.components;
      R.surface_genus = stats.genus;
      R.shell_half_thickness = half / diag;
      R.seconds_surface += secondsSince(t0);
      if (!nearest.empty()) nearest = nearestVertices(mesh, input.points);
      // Parts inside others: the points enclose a volume after all, and the surface left is
      // theirs dilated (a sheet beside such a part is not told apart: the flag follows it).
      R.encloses_volume = inner > 0;
      if (inner > 0)
        std::snprintf(text, sizeof text,
                      "the surface reconstructed from the cloud stays open (%ld boundary edges; "
                      "normals that disagree let Poisson's surface leak?), but its points "
                      "enclose a volume: the skeleton is that of their surface dilated by %.3g "
                      "of the diagonal (a shell round the points, cloud.open_shell_cells, whose "
                      "inner walls were dropped), a best effort",
                      open_edges, R.shell_half_thickness);
      else
        std::snprintf(text, sizeof text,
                      "the cloud does not enclose a volume: the surface reconstructed from it "
                      "stays open (%ld boundary edges; a flat patch, or an open sheet?); the "
                      "skeleton is that of the points thickened into a closed shell (%.3g of the "
                      "diagonal to each side, cloud.open_shell_cells), a best effort",
                      open_edges, R.shell_half_thickness);
    } else {
      std::snprintf(text, sizeof text,
                    "the cloud does not enclose a volume: the surface reconstructed from it stays "
                    "open (%ld boundary edges; a flat patch, or an open sheet?); the skeleton is "
                    "that of the open surface, a best effort",
                    open_edges);
    }
    R.warnings.push_back(text);
  }
  R.given_normals_inverted = static_cast<long>(inverted.size());
  if (!inverted.empty()) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "the given normals of %ld of the %ld points pointed into the reconstructed "
                  "surface (a part whose normals are inverted as a whole); they were turned and "
                  "the surface made again",
                  R.given_normals_inverted, R.points);
    R.warnings.push_back(text);
    if (repaired.empty()) repaired = input.normals;
    for (int i : inverted) repaired[i] = -repaired[i];
  }
  if (turned_normals && (R.given_normals_turned > 0 || !inverted.empty()))
    turned_normals->swap(repaired);
  if (point_vertex) point_vertex->swap(nearest);
  return mesh;
}

std::vector<int> invertedNormalPoints(const TriangleMesh& surface,
                                      const std::vector<int>& point_vertex,
                                      const std::vector<Eigen::Vector3d>& normals,
                                      std::vector<char>* vertex_turned) {
  int parts = 0;
  const std::vector<int> label = vertexComponents(surface, &parts);
  const std::vector<char> turn = invertedParts(surface, label, parts, point_vertex, normals);
  std::vector<int> out;
  for (std::size_t i = 0; i < point_vertex.size(); ++i)
    if (point_vertex[i] >= 0 && turn[label[point_vertex[i]]]) out.push_back(static_cast<int>(i));
  if (vertex_turned) {
    vertex_turned->assign(surface.vertices.size(), 0);
    for (std::size_t v = 0; v < surface.vertices.size(); ++v) (*vertex_turned)[v] = turn[label[v]];
  }
  return out;
}

long dropUnsupportedParts(TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                          double ratio, int threads) {
  if (!(ratio > 0) || points.empty()) return 0;
  int count = 0;
  const std::vector<int> label = vertexComponents(mesh, &count);
  if (count <= 1) return 0;
  const Eigen::Vector3d origin = boxCentre(points);
  const auto tree = localFrameTree(points, origin);
  return dropParts(mesh, label,
                   unsupportedParts(mesh, label, count, *tree, origin, ratio, threads));
}

std::vector<int> nearestVertices(const TriangleMesh& mesh,
                                 const std::vector<Eigen::Vector3d>& points) {
  std::vector<int> out(points.size(), -1);
  if (mesh.vertices.empty()) return out;
  const Eigen::Vector3d origin = boxCentre(mesh.vertices);
  const auto tree = localFrameTree(mesh.vertices, origin);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(points.size()); ++i) {
    const Eigen::Vector3f q = (points[i] - origin).cast<float>();
    out[i] = tree->nearest(q.data());
  }
  return out;
}

namespace {
// The edges of `edges` (over n nodes) that lie on no cycle (bridges, Tarjan's low-link; an
// iterative depth-first search).
std::vector<char> bridgeEdges(int n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<std::vector<std::pair<int, int>>> adj(n);  // (neighbour, edge)
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    adj[edges[e].first].emplace_back(edges[e].second, e);
    adj[edges[e].second].emplace_back(edges[e].first, e);
  }
  std::vector<int> entered(n, -1), low(n, 0);
  std::vector<char> bridge(edges.size(), 0);
  struct Frame {
    int node, via;  // via: the edge it was reached by (-1 at a root)
    std::size_t next;
  };
  std::vector<Frame> stack;
  int clock = 0;
  for (int root = 0; root < n; ++root) {
    if (entered[root] >= 0) continue;
    entered[root] = low[root] = clock++;
    stack.push_back({root, -1, 0});
    while (!stack.empty()) {
      Frame& f = stack.back();
      if (f.next < adj[f.node].size()) {
        const auto [w, e] = adj[f.node][f.next++];
        if (e == f.via) continue;
        if (entered[w] < 0) {
          entered[w] = low[w] = clock++;
          stack.push_back({w, e, 0});
        } else {
          low[f.node] = std::min(low[f.node], entered[w]);
        }
        continue;
      }
      const Frame done = f;
      stack.pop_back();
      if (stack.empty()) break;
      const int parent = stack.back().node;
      low[parent] = std::min(low[parent], low[done.node]);
      if (low[done.node] > entered[parent]) bridge[done.via] = 1;
    }
  }
  return bridge;
}
}  // namespace

int cutFusedLoops(CurveSkeleton& skeleton, const std::vector<Eigen::Vector3d>& points,
                  const std::vector<Eigen::Vector3d>& normals, double outside_share,
                  double containment, double min_branch, double branch_radius_factor, int threads,
                  const CloudPointTree* shared) {
  const int n = static_cast<int>(skeleton.nodes.size());
  if (!(outside_share > 0) || n == 0 || normals.size() != points.size() ||
      points.size() < static_cast<std::size_t>(kSideNeighboursOfAPlace) || skeleton.cycles() == 0)
    return 0;
  std::vector<char> bridge = bridgeEdges(n, skeleton.edges);
  std::vector<int> candidates;
  for (int e = 0; e < static_cast<int>(skeleton.edges.size()); ++e)
    if (!bridge[e]) candidates.push_back(e);
  if (candidates.empty()) return 0;
  // The side of a place m: the share of its nearest points p whose tangent plane it lies in
  // front of, n(p) . (m - p) > 0. Inside a part the nearest points are where the largest ball
  // around m touches the surface, their planes tangent to it, m behind every one (share 0);
  // between two parts that Poisson fused, the nearest points are on both parts' facing sides,
  // m in front of every one (share 1), however narrow the gap. An edge's side is that of the
  // most outside of kEdgeSamples places along it (a gap narrower than an edge is crossed
  // between its nodes); ties go to the mean cosine between the normals and the directions to
  // the points (lower: more outside).
  constexpr int kEdgeSamples = 5;
  std::unique_ptr<CloudPointTree> own;
  if (!shared || shared->size() != points.size())
    shared = (own = std::make_unique<CloudPointTree>(points)).get();
  const Eigen::Vector3d origin = shared->origin();
  const KdTree3f* tree = &shared->tree();
  std::vector<double> share(skeleton.edges.size(), 0.0), cosine(skeleton.edges.size(), 1.0);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (long k = 0; k < static_cast<long>(candidates.size()); ++k) {
    const int e = candidates[k];
    const Eigen::Vector3d &a = skeleton.nodes[skeleton.edges[e].first],
                          &b = skeleton.nodes[skeleton.edges[e].second];
    for (int s = 0; s < kEdgeSamples; ++s) {
      const Eigen::Vector3d m = a + (s + 0.5) / kEdgeSamples * (b - a);
      const Eigen::Vector3f q = (m - origin).cast<float>();
      int idx[kSideNeighboursOfAPlace];
      float d2[kSideNeighboursOfAPlace];
      const int found = tree->knn(q.data(), kSideNeighboursOfAPlace, idx, d2);
      double sum = 0;
      int used = 0, facing = 0;
      for (int j = 0; j < found; ++j) {
        const Eigen::Vector3d d = points[idx[j]] - m;
        if (!(d.norm() > 0)) continue;
        const double c = normals[idx[j]].dot(d.normalized());
        sum += c;
        facing += c < 0;
        ++used;
      }
      if (used == 0) continue;
      const double f = static_cast<double>(facing) / used, mean = sum / used;
      if (f > share[e] || (f == share[e] && mean < cosine[e])) {
        share[e] = f;
        cosine[e] = mean;
      }
    }
  }
  // Cut the most outside loop edge while one's share exceeds outside_share; a cut edge's loop
  // is gone, so the others' bridges are found again.
  const auto moreOutside = [&](int a, int b) {
    return share[a] != share[b] ? share[a] > share[b] : cosine[a] < cosine[b];
  };
  std::vector<char> cut(skeleton.edges.size(), 0);
  int cuts = 0;
  for (;;) {
    int best = -1;
    for (int e : candidates)
      if (!cut[e] && !bridge[e] && share[e] > outside_share && (best < 0 || moreOutside(e, best)))
        best = e;
    if (best < 0) break;
    cut[best] = 1;
    ++cuts;
    std::vector<std::pair<int, int>> kept;
    std::vector<int> index;
    for (int e = 0; e < static_cast<int>(skeleton.edges.size()); ++e)
      if (!cut[e]) {
        kept.push_back(skeleton.edges[e]);
        index.push_back(e);
      }
    const std::vector<char> b = bridgeEdges(n, kept);
    for (std::size_t i = 0; i < kept.size(); ++i) bridge[index[i]] = b[i];
  }
  if (cuts == 0) return 0;
  std::vector<std::pair<int, int>> kept;
  std::vector<int> cut_ends;
  for (int e = 0; e < static_cast<int>(skeleton.edges.size()); ++e)
    if (!cut[e])
      kept.push_back(skeleton.edges[e]);
    else
      cut_ends.insert(cut_ends.end(), {skeleton.edges[e].first, skeleton.edges[e].second});
  skeleton.edges = std::move(kept);

  // The graph of the fused surface runs on through the gap, past where each part ends: there
  // a part's own ball (radius: the distance to the nearest point) shrinks towards the end
  // face, each inside the next one's along the branch. From each end a cut left, nodes whose
  // ball lies within the next node's (to `containment` x its radius) are trimmed, their
  // vertices mapped to the node where the trimming stops.
  std::vector<std::vector<int>> adj(n);
  for (const auto& [a, b] : skeleton.edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  const auto ball = [&](int i) {
    const Eigen::Vector3f q = (skeleton.nodes[i] - origin).cast<float>();
    float d2 = 0;
    return tree->nearest(q.data(), &d2) >= 0 ? std::sqrt(static_cast<double>(d2)) : 0.0;
  };
  const auto node_at = [&skeleton](int i) -> const Eigen::Vector3d& { return skeleton.nodes[i]; };
  std::vector<int> moved_to(n, -1);
  for (int t : cut_ends) {
    while (moved_to[t] < 0 && adj[t].size() == 1) {
      const int u = adj[t][0];
      const double ru = ball(u);
      if (!((skeleton.nodes[t] - skeleton.nodes[u]).norm() + ball(t) <= (1 + containment) * ru))
        break;
      moved_to[t] = u;
      adj[t].clear();
      adj[u].erase(std::find(adj[u].begin(), adj[u].end(), t));
      t = u;
    }
  }
  // What is left of a cut end's branch, when it ends at a junction, is pruned as the graph
  // prunes its leaf branches (shorter than min_branch or branch_radius_factor x the
  // junction's radius): the stubs the fused surface's sheet left at the other part.
  for (int t : cut_ends) {
    while (moved_to[t] >= 0) t = moved_to[t];
    if (adj[t].size() != 1) continue;
    std::vector<int> branch;
    int prev = -1;
    double length = 0;
    const int cur = walkLeafBranch(adj, node_at, t, branch, &prev, &length);
    if (adj[cur].size() < 3) continue;  // a path: the component's only branch stays
    const double r = cur < static_cast<int>(skeleton.radius.size()) ? skeleton.radius[cur] : 0.0;
    if (!(length < std::max(min_branch, branch_radius_factor * r))) continue;
    for (int x : branch) moved_to[x] = cur;
    for (int x : branch) adj[x].clear();
    adj[cur].erase(std::find(adj[cur].begin(), adj[cur].end(), prev));
  }
  const auto target = [&](int i) {
    while (moved_to[i] >= 0) i = moved_to[i];
    return i;
  };
  std::vector<int> index(n, -1);
  CurveSkeleton trimmed;
  for (int i = 0; i < n; ++i)
    if (moved_to[i] < 0) {
      index[i] = static_cast<int>(trimmed.nodes.size());
      trimmed.nodes.push_back(skeleton.nodes[i]);
      if (i < static_cast<int>(skeleton.radius.size()))
        trimmed.radius.push_back(skeleton.radius[i]);
    }
  for (const auto& [a, b] : skeleton.edges)
    if (moved_to[a] < 0 && moved_to[b] < 0) trimmed.edges.emplace_back(index[a], index[b]);
  trimmed.vertex_to_node = skeleton.vertex_to_node;
  for (int& v : trimmed.vertex_to_node)
    if (v >= 0 && v < n) v = index[target(v)];
  skeleton = std::move(trimmed);
  return cuts;
}

int bridgeCutEnds(CurveSkeleton& skeleton, const TriangleMesh& surface,
                  const std::vector<Eigen::Vector3d>& points, double max_gap, double spacing,
                  int threads, const CloudPointTree* shared) {
  const int n = static_cast<int>(skeleton.nodes.size());
  if (!(max_gap > 0) || !(spacing > 0) || n == 0 || points.size() < 10 ||
      surface.vertices.empty() || skeleton.vertex_to_node.size() != surface.vertices.size() ||
      skeleton.radius.size() != skeleton.nodes.size())
    return 0;
  std::vector<std::vector<int>> adj(n);
  for (const auto& [a, b] : skeleton.edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  // Each leaf's end: from the tip back along its branch while within twice the largest radius
  // met, short of a junction.
  struct End {
    int tip = -1;
    std::vector<int> nodes;
    double radius = 0;
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();
    bool open = false;
  };
  std::vector<End> ends;
  std::vector<int> end_of(n, -1);
  const auto node_at = [&skeleton](int i) -> const Eigen::Vector3d& { return skeleton.nodes[i]; };
  for (int t = 0; t < n; ++t) {
    if (adj[t].size() != 1) continue;
    End e;
    e.tip = t;
    e.radius = skeleton.radius[t];
    walkLeafBranch(adj, node_at, t, e.nodes, nullptr, nullptr, [&](int x, double arc) {
      if (!(arc <= 2 * std::max(e.radius, skeleton.radius[x]))) return false;
      e.radius = std::max(e.radius, skeleton.radius[x]);
      return true;
    });
    // The end's far node (its direction runs from there to the tip): the last node passed.
    const int far = e.nodes.size() > 1 ? e.nodes.back() : adj[t][0];
    const Eigen::Vector3d d = skeleton.nodes[t] - skeleton.nodes[far];
    if (!(d.norm() > 0) || !(e.radius > 0)) continue;
    e.direction = d.normalized();
    for (int x : e.nodes) end_of[x] = static_cast<int>(ends.size());
    ends.push_back(std::move(e));
  }

  // Support of the surface's vertices: the nearest point, against that point's local spacing.
  std::unique_ptr<CloudPointTree> own;
  if (!shared || shared->size() != points.size())
    shared = (own = std::make_unique<CloudPointTree>(points)).get();
  const Eigen::Vector3d origin = shared->origin();
  const KdTree3f* tree = &shared->tree();
  constexpr int kSpacingNeighbour = 8;  // the local spacing: distance to the 8th nearest
  constexpr double kSupport = 1.5;      // unsupported beyond 1.5 x that (about 5 spacings)
  // A point's local spacing squared (its kSpacingNeighbour-th nearest other point), computed
  // once for every point a surface vertex has nearest or among its kSideNeighbours nearest
  // (the cap test below weighs those by it); -1 where not needed, or the cloud too small.
  constexpr int kSideNeighbours = 16;
  const auto spacing2Of = [&](int i) {
    const Eigen::Vector3f at = (points[i] - origin).cast<float>();
    int idx[kSpacingNeighbour + 1];
    float nd2[kSpacingNeighbour + 1];
    const int found = tree->knn(at.data(), kSpacingNeighbour + 1, idx, nd2);
    return found == kSpacingNeighbour + 1 ? static_cast<double>(nd2[kSpacingNeighbour]) : -1.0;
  };
  const int nv = static_cast<int>(surface.vertices.size());
  std::vector<int> nearest(nv, -1);
  std::vector<float> nearest_d2(nv, 0.0f);
  std::vector<int> side(static_cast<std::size_t>(nv) * kSideNeighbours, -1);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3f q = (surface.vertices[v] - origin).cast<float>();
    nearest[v] = tree->nearest(q.data(), &nearest_d2[v]);
    float d2[kSideNeighbours];
    int* row = &side[static_cast<std::size_t>(v) * kSideNeighbours];
    const int found = tree->knn(q.data(), kSideNeighbours, row, d2);
    for (int j = std::max(found, 0); j < kSideNeighbours; ++j) row[j] = -1;
  }
  std::vector<double> spacing2(points.size(), -1.0);
  {
    std::vector<int> needed;
    std::vector<char> mark(points.size(), 0);
    const auto need = [&](int i) {
      if (i >= 0 && !mark[i]) {
        mark[i] = 1;
        needed.push_back(i);
      }
    };
    for (int i : nearest) need(i);
    for (int i : side) need(i);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
    for (long k = 0; k < static_cast<long>(needed.size()); ++k)
      spacing2[needed[k]] = spacing2Of(needed[k]);
  }
  const auto unsupportedGiven = [&](int p, float d2, double s2) {
    return p >= 0 && s2 >= 0 && std::sqrt(d2) > kSupport * std::sqrt(s2);
  };
  const auto isUnsupported = [&](const Eigen::Vector3d& x) {  // anywhere, not only a vertex
    const Eigen::Vector3f q = (x - origin).cast<float>();
    float d2 = 0;
    const int p = tree->nearest(q.data(), &d2);
    return p >= 0 && unsupportedGiven(p, d2, spacing2[p] >= 0 ? spacing2[p] : spacing2Of(p));
  };
  std::vector<char> unsupported(nv, 0);
  for (int v = 0; v < nv; ++v)
    unsupported[v] =
        unsupportedGiven(nearest[v], nearest_d2[v], nearest[v] >= 0 ? spacing2[nearest[v]] : -1.0);
  std::vector<int> unsupported_count(ends.size(), 0);
  for (int v = 0; v < nv; ++v) {
    const int node = skeleton.vertex_to_node[v];
    if (unsupported[v] && node >= 0 && node < n && end_of[node] >= 0)
      ++unsupported_count[end_of[node]];
  }
  constexpr int kOpenVertices = 3;
  for (std::size_t e = 0; e < ends.size(); ++e)
    ends[e].open = unsupported_count[e] >= kOpenVertices;

  // Pairs of open ends facing each other, closest (relative to their radii) first.
  struct Pair {
    double rank;
    int a, b;
  };
  std::vector<Pair> pairs;
  for (std::size_t a = 0; a < ends.size(); ++a)
    for (std::size_t b = a + 1; b < ends.size(); ++b) {
      const End &A = ends[a], &B = ends[b];
      if (!A.open || !B.open) continue;
      const Eigen::Vector3d g = skeleton.nodes[B.tip] - skeleton.nodes[A.tip];
      const double len = g.norm(), radii = A.radius + B.radius;
      if (!(len > 0) || len > max_gap * radii) continue;
      const double ca = A.direction.dot(g) / len, cb = -B.direction.dot(g) / len;
      if (ca < 0 || cb < 0 || ca + cb < 1) continue;
      pairs.push_back({len / radii, static_cast<int>(a), static_cast<int>(b)});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.rank != y.rank ? x.rank < y.rank : std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });
  // A straight run of nodes at most `spacing` apart from node `from` through `via` to node
  // `to`, radii linear in the arc length from r_from to r_to.
  const auto addPath = [&](int from, const std::vector<Eigen::Vector3d>& via, int to, double r_from,
                           double r_to) {
    std::vector<Eigen::Vector3d> corners{skeleton.nodes[from]};
    corners.insert(corners.end(), via.begin(), via.end());
    corners.push_back(skeleton.nodes[to]);
    double total = 0;
    for (std::size_t k = 1; k < corners.size(); ++k) total += (corners[k] - corners[k - 1]).norm();
    double arc = 0;
    int prev = from;
    for (std::size_t k = 1; k < corners.size(); ++k) {
      const Eigen::Vector3d a = corners[k - 1], b = corners[k];
      const double len = (b - a).norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(len / spacing)));
      const int last = k + 1 == corners.size() ? steps - 1 : steps;  // `to` ends the run
      for (int j = 1; j <= last; ++j) {
        const double t = static_cast<double>(j) / steps;
        const double u = total > 0 ? (arc + t * len) / total : 0.5;
        skeleton.nodes.push_back(a + t * (b - a));
        skeleton.radius.push_back((1 - u) * r_from + u * r_to);
        const int id = static_cast<int>(skeleton.nodes.size()) - 1;
        skeleton.edges.emplace_back(prev, id);
        prev = id;
      }
      arc += len;
    }
    skeleton.edges.emplace_back(std::min(prev, to), std::max(prev, to));
  };

  std::vector<char> used(ends.size(), 0);
  int bridged = 0;
  for (const Pair& p : pairs) {
    if (used[p.a] || used[p.b]) continue;
    used[p.a] = used[p.b] = 1;
    const End &A = ends[p.a], &B = ends[p.b];
    addPath(A.tip, {}, B.tip, A.radius, B.radius);
    ++bridged;
  }

  // Caps where no leaf's end is: the cut runs close to a junction (whose stub was pruned), the
  // graph runs on past it, or several parts end at one void (a node of a frame taken away with
  // the stubs of its bars). A vertex is at the points' edge when it is unsupported or when the
  // points nearest it lie to one side (the mean of their unit directions in its tangent plane,
  // weighted by each point's share (below), is longer than kOneSided: 0 among points all round,
  // 2/pi = 0.64 at a straight edge). A cap is a connected patch of at least kCapVertices such
  // vertices; it faces along their mean normal from their centroid and stands for the node
  // most of them map to.
  constexpr double kOneSided = 0.6;
  constexpr int kCapVertices = 8;
  constexpr double kRadiusRatio = 0.5;
  constexpr double kLoop = 4;  // a join closes a loop at least kLoop + 1 times its length
  std::vector<Eigen::Vector3d> normal(nv, Eigen::Vector3d::Zero());
  if (surface.normals.size() == surface.vertices.size()) {
    normal = surface.normals;
  } else {
    for (const Face& f : surface.faces) {
      const Eigen::Vector3d fn = (surface.vertices[f[1]] - surface.vertices[f[0]])
                                     .cross(surface.vertices[f[2]] - surface.vertices[f[0]]);
      for (int k = 0; k < 3; ++k) normal[f[k]] += fn;
    }
    for (auto& x : normal)
      if (x.norm() > 0) x.normalize();
  }
  // Each point's share of the surface is its local spacing squared (spacing2 above): a denser
  // half's many points weigh as much as a sparser half's few, so a step in density is not an
  // edge.
  std::vector<char> edge(nv, 0);
#pragma omp parallel for num_threads(threadCount(threads)) schedule(static)
  for (int v = 0; v < nv; ++v) {
    if (unsupported[v]) {
      edge[v] = 1;
      continue;
    }
    const Eigen::Vector3d& nrm = normal[v];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double weight = 0;
    for (int j = 0; j < kSideNeighbours; ++j) {
      const int i = side[static_cast<std::size_t>(v) * kSideNeighbours + j];
      if (i < 0) continue;
      Eigen::Vector3d t = points[i] - surface.vertices[v];
      t -= t.dot(nrm) * nrm;
      const double len = t.norm();
      if (!(len > 0)) continue;
      const double share = std::max(spacing2[i], 0.0);
      sum += share * t / len;
      weight += share;
    }
    edge[v] = weight > 0 && sum.norm() > kOneSided * weight;
  }
  std::vector<std::vector<int>> around(nv);
  for (const Face& f : surface.faces)
    for (int k = 0; k < 3; ++k)
      if (edge[f[k]] && edge[f[(k + 1) % 3]]) {
        around[f[k]].push_back(f[(k + 1) % 3]);
        around[f[(k + 1) % 3]].push_back(f[k]);
      }
  struct Cap {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    int node = -1;
    // The cut part's radius: that of the disc whose RMS distance from its centre equals the
    // vertices' RMS distance from the line through the centre along the normal.
    double radius = 0;
  };
  std::vector<Cap> caps;
  {
    std::vector<char> seen(nv, 0);
    std::vector<int> stack, members;
    std::map<int, int> votes;
    for (int v = 0; v < nv; ++v) {
      if (!edge[v] || seen[v]) continue;
      members.clear();
      stack.assign(1, v);
      seen[v] = 1;
      while (!stack.empty()) {
        const int x = stack.back();
        stack.pop_back();
        members.push_back(x);
        for (int y : around[x])
          if (!seen[y]) {
            seen[y] = 1;
            stack.push_back(y);
          }
      }
      if (static_cast<int>(members.size()) < kCapVertices) continue;
      Cap cap;
      votes.clear();
      for (int x : members) {
        cap.centre += surface.vertices[x];
        cap.normal += normal[x];
        const int node = skeleton.vertex_to_node[x];
        if (node >= 0 && node < n) ++votes[node];
      }
      int best = 0;
      for (const auto& [node, count] : votes)  // most votes; ties: the lowest node
        if (count > best) {
          best = count;
          cap.node = node;
        }
      cap.centre /= static_cast<double>(members.size());
      if (cap.node < 0 || !(cap.normal.norm() > 0)) continue;
      cap.normal.normalize();
      // The cap at a leaf end's tip (its normal within 60 degrees of the end's direction; a cut
      // at a slant tilts a cap, not the part): the part's axis is the end's direction, and an
      // end joined above is done. A cap on that end's nodes facing elsewhere is another cut (a
      // node's side, where the bar of another direction was cut flush with it).
      const int end = end_of[cap.node];
      const bool at_tip = end >= 0 && ends[end].direction.dot(cap.normal) >= 0.5;
      if (at_tip && used[end]) continue;  // joined above
      double lateral2 = 0;
      for (int x : members) {
        const Eigen::Vector3d o = surface.vertices[x] - cap.centre;
        lateral2 += (o - o.dot(cap.normal) * cap.normal).squaredNorm();
      }
      cap.radius = std::sqrt(2 * lateral2 / static_cast<double>(members.size()));
      if (!(cap.radius > 0)) continue;
      cap.axis = at_tip ? ends[end].direction : cap.normal;
      caps.push_back(cap);
    }
  }

  // Caps whose axes meet in a void: the rays from their centres along their axes pass within
  // the two radii summed of each other, each at most max_gap x the two radii summed ahead of its
  // cap, and the points leave the place where they meet unsupported. Linked caps form groups; a
  // group meets at the point nearest all its rays (meetRays), which must be unsupported and, for
  // each cap it joins, within its reach ahead and at most its radius behind it.
  //
  // meetRays: the point nearest the rays of `members` in the least-squares sense, drawn a little
  // (kPull) towards their centres (which settles coaxial rays): that of the axes' lines when it
  // is ahead of every cap; else the rays' own (the distance to a ray is convex; averaged
  // projections onto the rays converge to it). Two caps facing each other across a cut have
  // nearly opposed axes, and when one tilts (a cap's normal, an oblique cut) their lines cross
  // behind one of them while the rays still overlap between the caps.
  constexpr double kPull = 0.01;
  const auto meetRays = [&](const std::vector<int>& members) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero(), centres = Eigen::Vector3d::Zero();
    for (int i : members) {
      const Cap& C = caps[i];
      const Eigen::Matrix3d Pn = Eigen::Matrix3d::Identity() - C.axis * C.axis.transpose();
      M += Pn + kPull * Eigen::Matrix3d::Identity();
      rhs += (Pn + kPull * Eigen::Matrix3d::Identity()) * C.centre;
      centres += C.centre;
    }
    Eigen::Vector3d X = M.ldlt().solve(rhs);
    const auto behind = [&](const Eigen::Vector3d& x) {
      for (int i : members)
        if ((x - caps[i].centre).dot(caps[i].axis) < 0) return true;
      return false;
    };
    if (!X.allFinite() || !behind(X)) return X;
    const double m = static_cast<double>(members.size()), tol = 1e-9 * max_gap * spacing;
    for (int iteration = 0; iteration < 1000; ++iteration) {
      Eigen::Vector3d next = kPull * centres;
      for (int i : members) {
        const Cap& C = caps[i];
        next += C.centre + std::max(0.0, (X - C.centre).dot(C.axis)) * C.axis;
      }
      next /= m * (1 + kPull);
      const double moved = (next - X).norm();
      X = next;
      if (!(moved > tol)) break;
    }
    return X;
  };
  const int nc = static_cast<int>(caps.size());
  std::vector<int> group(nc);
  std::iota(group.begin(), group.end(), 0);
  for (int i = 0; i < nc; ++i)
    for (int j = i + 1; j < nc; ++j) {
      const Cap &A = caps[i], &B = caps[j];
      if (A.node == B.node) continue;
      // The two sides of a cut are one part: radii within a factor of kRadiusRatio.
      if (std::min(A.radius, B.radius) < kRadiusRatio * std::max(A.radius, B.radius)) continue;
      const double radii = A.radius + B.radius, reach = max_gap * radii;
      if ((B.centre - A.centre).norm() > 2 * reach) continue;
      // Nearest points of the rays c_a + s n_a, c_b + t n_b (s, t >= 0).
      const Eigen::Vector3d w = A.centre - B.centre;
      const double b = A.axis.dot(B.axis), d = A.axis.dot(w), e = B.axis.dot(w);
      const double den = 1 - b * b;
      double s_ray, t_ray;
      if (den > 1e-4) {
        s_ray = (b * e - d) / den;
        t_ray = (e - b * d) / den;
      } else {  // (anti)parallel: meet halfway between the centres, along the axis
        s_ray = std::max(0.0, -d) / 2;
        t_ray = std::max(0.0, e) / 2;
      }
      Eigen::Vector3d pa = A.centre + s_ray * A.axis, pb = B.centre + t_ray * B.axis;
      Eigen::Vector3d between = 0.5 * (pa + pb);
      if (!(s_ray >= 0) || !(t_ray >= 0)) {  // the lines cross behind a cap: the rays' point
        between = meetRays({i, j});
        if (!between.allFinite()) continue;
        s_ray = std::max(0.0, (between - A.centre).dot(A.axis));
        t_ray = std::max(0.0, (between - B.centre).dot(B.axis));
        pa = A.centre + s_ray * A.axis;
        pb = B.centre + t_ray * B.axis;
      }
      if (!(s_ray >= 0) || !(t_ray >= 0) || s_ray > reach || t_ray > reach) continue;
      if ((pa - pb).norm() > radii) continue;
      if ((B.centre - A.centre).dot(A.axis) < 0 || (A.centre - B.centre).dot(B.axis) < 0)
        continue;  // each must look towards the other
      if (!isUnsupported(between)) continue;
      group[findRoot(group, i)] = findRoot(group, j);
    }
  std::map<int, std::vector<int>> groups;
  for (int i = 0; i < nc; ++i) groups[findRoot(group, i)].push_back(i);
  // Graph distances from a node over the skeleton's links (`base`, built once per group: the
  // skeleton grows only after a group's joins are chosen) plus `extra` links to its meeting point.
  using Links = std::vector<std::vector<std::pair<int, double>>>;
  const auto graphDistance = [&](const Links& base, int from, int to,
                                 const std::vector<std::pair<int, std::pair<int, double>>>& extra) {
    const int m = static_cast<int>(base.size());
    std::vector<std::vector<std::pair<int, double>>> more(m);
    for (const auto& [a, bl] : extra) {
      more[a].emplace_back(bl.first, bl.second);
      more[bl.first].emplace_back(a, bl.second);
    }
    std::vector<double> dist(m, std::numeric_limits<double>::infinity());
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    dist[from] = 0;
    heap.emplace(0.0, from);
    while (!heap.empty()) {
      const auto [dd, x] = heap.top();
      heap.pop();
      if (x == to) break;
      if (dd > dist[x]) continue;
      const auto relax = [&](const std::vector<std::pair<int, double>>& list) {
        for (const auto& [y, len] : list)
          if (dd + len < dist[y]) {
            dist[y] = dd + len;
            heap.emplace(dist[y], y);
          }
      };
      relax(base[x]);
      relax(more[x]);
    }
    return dist[to];
  };
  for (const auto& [root, members] : groups) {
    if (members.size() < 2) continue;
    const Eigen::Vector3d X = meetRays(members);
    if (!X.allFinite() || !isUnsupported(X)) continue;
    double r_mean = 0, reach_mean = 0;
    for (int i : members) {
      r_mean += skeleton.radius[caps[i].node];
      reach_mean += caps[i].radius;
    }
    r_mean /= static_cast<double>(members.size());
    reach_mean /= static_cast<double>(members.size());
    // Caps nearest the meeting point first; a cap joins when the graph (with the joins so far)
    // does not already reach the meeting point from its node within kLoop x its join's length.
    std::vector<int> order;
    for (int i : members) {
      const Cap& C = caps[i];
      const double ahead = (X - C.centre).dot(C.axis);
      if (ahead >= -C.radius && ahead <= max_gap * (C.radius + reach_mean)) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](int x, int y) {
      const double dx = (X - caps[x].centre).norm(), dy = (X - caps[y].centre).norm();
      return dx != dy ? dx < dy : x < y;
    });
    const int meet = static_cast<int>(skeleton.nodes.size());  // X's id, if it is made
    Links base(skeleton.nodes.size() + 1);                     // + the meeting point
    for (const auto& [a, b] : skeleton.edges) {
      const double len = (skeleton.nodes[a] - skeleton.nodes[b]).norm();
      base[a].emplace_back(b, len);
      base[b].emplace_back(a, len);
    }
    std::vector<std::pair<int, std::pair<int, double>>> joins;
    std::vector<int> joined;
    for (int i : order) {
      const Cap& C = caps[i];
      const double length = (skeleton.nodes[C.node] - C.centre).norm() + (C.centre - X).norm();
      if (!joins.empty() && graphDistance(base, C.node, meet, joins) <= kLoop * length) continue;
      joins.push_back({C.node, {meet, length}});
      joined.push_back(i);
    }
    if (joined.size() < 2) continue;
    skeleton.nodes.push_back(X);
    skeleton.radius.push_back(r_mean);
    for (int i : joined) {
      const Cap& C = caps[i];
      addPath(C.node, {C.centre}, meet, skeleton.radius[C.node], r_mean);
    }
    bridged += static_cast<int>(joined.size()) - 1;
  }
  return bridged;
}

}  // namespace medskel
