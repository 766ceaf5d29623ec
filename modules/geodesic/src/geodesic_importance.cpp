#include "medskel/geodesic/geodesic_importance.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/geodesic/importance_kernels.h"

namespace medskel {

namespace importance_kernels {

PairTable uniquePairs(const pcl::PointCloud<MedialPoint>& cloud, const std::vector<int>& indices,
                      int nv) {
  PairTable t;
  for (int idx : indices) {
    const MedialPoint& p = cloud[idx];
    if (!p.isValid()) continue;
    if (p.f1 < 0 || p.f1 >= nv || p.f2 < 0 || p.f2 >= nv)
      throw Error("GeodesicImportance: point " + std::to_string(idx) + " has feature points (" +
                  std::to_string(p.f1) + ", " + std::to_string(p.f2) + ") outside the surface's " +
                  std::to_string(nv) + " vertices");
    const long long a = std::min(p.f1, p.f2), b = std::max(p.f1, p.f2);
    t.keyed.emplace_back(a * nv + b, idx);
  }
  std::sort(t.keyed.begin(), t.keyed.end());
  t.pair_of.resize(t.keyed.size());
  for (std::size_t i = 0; i < t.keyed.size(); ++i) {
    if (i == 0 || t.keyed[i].first != t.keyed[i - 1].first)
      t.pairs.push_back(
          {static_cast<int>(t.keyed[i].first / nv), static_cast<int>(t.keyed[i].first % nv)});
    t.pair_of[i] = static_cast<int>(t.pairs.size()) - 1;
  }
  return t;
}

CellCover coverPairsByCells(const std::vector<FeaturePair>& pairs,
                            const std::vector<Eigen::Vector3d>& V, double cell) {
  // Cells of both ends of every pair; then a greedy cover of the pairs by cells (the cell
  // holding an end of the most uncovered pairs first): a cell's march serves its pairs in
  // either orientation, so a cell pair (A, B) costs one march, not one from each side.
  std::map<std::array<long, 3>, int> cell_id;
  auto cellOf = [&](int v) {
    std::array<long, 3> key;
    for (int d = 0; d < 3; ++d) key[d] = static_cast<long>(std::floor(V[v][d] / cell));
    return cell_id.emplace(key, static_cast<int>(cell_id.size())).first->second;
  };
  std::vector<int> cell_a(pairs.size()), cell_b(pairs.size());
  for (std::size_t j = 0; j < pairs.size(); ++j) {
    cell_a[j] = cellOf(pairs[j].a);
    cell_b[j] = cellOf(pairs[j].b);
  }
  const int ncells = static_cast<int>(cell_id.size());
  std::vector<int> offset, incident;  // cell -> the pairs with an end in it
  {
    std::vector<std::pair<int, int>> cell_pair;
    for (std::size_t j = 0; j < pairs.size(); ++j) {
      cell_pair.emplace_back(cell_a[j], static_cast<int>(j));
      if (cell_b[j] != cell_a[j]) cell_pair.emplace_back(cell_b[j], static_cast<int>(j));
    }
    buildCsr(ncells, cell_pair, offset, incident);
  }
  std::vector<int> count(ncells);
  int max_count = 0;
  for (int c = 0; c < ncells; ++c)
    max_count = std::max(max_count, count[c] = offset[c + 1] - offset[c]);
  std::vector<std::vector<int>> bucket(max_count + 1);
  for (int c = 0; c < ncells; ++c)
    if (count[c] > 0) bucket[count[c]].push_back(c);
  CellCover result;
  result.a_near.assign(pairs.size(), 1);
  std::vector<char> covered(pairs.size(), 0);
  std::vector<std::vector<int>>& groups = result.groups;
  std::vector<char>& a_near = result.a_near;
  for (int k = max_count; k >= 1;) {
    if (bucket[k].empty()) {
      --k;
      continue;
    }
    const int c = bucket[k].back();
    bucket[k].pop_back();
    if (count[c] != k) continue;  // stale
    std::vector<int> group;
    for (int e = offset[c]; e < offset[c + 1]; ++e) {
      const int j = incident[e];
      if (covered[j]) continue;
      covered[j] = 1;
      group.push_back(j);
      a_near[j] = cell_a[j] == c;
      const int other = cell_a[j] == c ? cell_b[j] : cell_a[j];
      if (other != c && --count[other] > 0) bucket[count[other]].push_back(other);
    }
    count[c] = 0;
    if (!group.empty()) groups.push_back(std::move(group));
  }
  return result;
}

std::size_t marchAnchored(const MarchContext& context, const std::vector<FeaturePair>& pairs,
                          const CellCover& cover, PairResults& out) {
  const auto& V = context.surface->mesh().vertices;
  const auto& N = context.surface->mesh().normals;
  const auto& groups = cover.groups;
  const auto& a_near = cover.a_near;
  std::atomic<long> finished{0};
  auto nearEnd = [&](int j) { return a_near[j] ? pairs[j].a : pairs[j].b; };
  auto farEnd = [&](int j) { return a_near[j] ? pairs[j].b : pairs[j].a; };
  const long total = static_cast<long>(groups.size());
  auto tangentAt = [&](const Eigen::Vector3d& t, int v) {
    Eigen::Vector3d u = t;
    if (!N.empty()) u -= u.dot(N[v]) * N[v];
    const double len = u.norm();
    return len > 1e-9 ? Eigen::Vector3f((u / len).cast<float>()) : Eigen::Vector3f::Zero();
  };
  // The groups in the marching layout's (Morton) order of a near end: consecutive marches
  // cover overlapping patches, whose tables are then still in the cache.
  std::vector<long> order(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) order[g] = static_cast<long>(g);
  std::sort(order.begin(), order.end(), [&](long x, long y) {
    return context.surface->local(nearEnd(groups[x][0])) <
           context.surface->local(nearEnd(groups[y][0]));
  });
#pragma omp parallel num_threads(context.threads)
  {
    FastMarchingQuery query(context.surface);
    std::vector<int> targets;
#pragma omp for schedule(dynamic, 4)
    for (long g = 0; g < total; ++g) {
      const auto& group = groups[order[g]];
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (int j : group) centroid += V[nearEnd(j)] / static_cast<double>(group.size());
      int source = nearEnd(group[0]);
      for (int j : group)
        if ((V[nearEnd(j)] - centroid).squaredNorm() < (V[source] - centroid).squaredNorm())
          source = nearEnd(j);
      // A pair with an end at the source is marched exactly to its other end: at the source
      // itself the transported start direction is undefined.
      auto targetOf = [&](int j) { return farEnd(j) == source ? nearEnd(j) : farEnd(j); };
      targets.clear();
      for (int j : group) targets.push_back(targetOf(j));
      std::size_t visits = 0;
      // First the guessed bound: each pair's guess plus 1.5 x its near end's offset from the
      // source (the way there is nearly straight), kept when every target is no farther.
      // (No bound to try when some pair of the group has no guess.)
      bool have_guess = context.pruning && !context.guess.empty();
      double guess = 0;
      for (int j : group) {
        if (!have_guess) break;
        have_guess = context.guess[j] > 0;
        guess = std::max(guess, context.guess[j] + 1.5 * (V[nearEnd(j)] - V[source]).norm());
      }
      bool guessed = false;
      if (have_guess && guess > 0) {
        query.marchToAll(source, targets, guess + context.margin);
        guessed = true;
        for (int t : targets) guessed = guessed && query.distance(t) <= guess;
        visits += query.visitedVertices();
      }
      double bound = std::numeric_limits<double>::infinity();
      if (!guessed) {
        if (context.pruning) {
          bound = query.edgePathBound(source, targets) + context.margin;
          visits += query.visitedVertices();
        }
        query.marchToAll(source, targets, bound);
        visits += query.visitedVertices();
      }
      bool reached = true;
      for (int t : targets) reached = reached && std::isfinite(query.distance(t));
      if (!reached && std::isfinite(bound)) {  // cannot happen (FMM <= any edge path)
        query.marchToAll(source, targets);
        visits += query.visitedVertices();
        for (int j : group) out.fallback[j] = 1;
      }
      for (int j : group) {
        const int a = nearEnd(j), b = farEnd(j), target = targetOf(j);
        const double t_target = query.distance(target);
        out.visited[j] = 0;
        if (!std::isfinite(t_target)) {
          out.length[j] = t_target;
          continue;
        }
        const GeodesicPath path = query.traceTo(source, target);
        Eigen::Vector3f t_near, t_far;
        if (a == source || b == source) {  // exact: the march ran from one end to the other
          out.length[j] = std::max(t_target, (V[a] - V[b]).norm());
          t_near = (a == source ? path.source_tangent : path.target_tangent).cast<float>();
          t_far = (a == source ? path.target_tangent : path.source_tangent).cast<float>();
        } else {
          const Eigen::Vector3d t = query.initialDirection(b);
          out.length[j] = std::max(t_target - t.dot(V[a] - V[source]), (V[a] - V[b]).norm());
          t_near = tangentAt(t, a);
          t_far = path.target_tangent.cast<float>();
        }
        out.ta[j] = a_near[j] ? t_near : t_far;
        out.tb[j] = a_near[j] ? t_far : t_near;
        out.traced[j] = path.traced;
        out.tied[j] = path.tied;
      }
      out.visited[group[0]] = visits;
      const long done = ++finished;
      if (context.progress && omp_get_thread_num() == 0 && (done & 63) == 0)
        context.progress(double(done) / total);
    }
  }
  if (context.progress) context.progress(1.0);
  return groups.size();
}

std::vector<SourceGroup> groupPairsBySource(const std::vector<FeaturePair>& pairs) {
  std::vector<SourceGroup> groups;
  for (std::size_t j = 0; j < pairs.size(); ++j) {
    if (j == 0 || pairs[j].a != pairs[j - 1].a) groups.push_back({pairs[j].a, {}});
    groups.back().pairs.push_back(static_cast<int>(j));
  }
  // Largest groups first: better load balance at the end of the loop.
  std::stable_sort(groups.begin(), groups.end(), [](const SourceGroup& x, const SourceGroup& y) {
    return x.pairs.size() > y.pairs.size();
  });
  return groups;
}

std::size_t marchSharedSources(const MarchContext& context, const std::vector<FeaturePair>& pairs,
                               const std::vector<SourceGroup>& groups, PairResults& out) {
  std::atomic<long> finished{0};
  const long total = static_cast<long>(groups.size());
#pragma omp parallel num_threads(context.threads)
  {
    FastMarchingQuery query(context.surface);
    std::vector<int> targets;
    std::vector<double> uppers;
#pragma omp for schedule(dynamic, 4)
    for (long gi = 0; gi < total; ++gi) {
      const SourceGroup& g = groups[gi];
      const int s = g.source;
      const auto other = [&](int j) { return pairs[j].a == s ? pairs[j].b : pairs[j].a; };
      const auto store = [&](int j, const GeodesicPath& path) {
        out.length[j] = path.length;
        const bool from_a = pairs[j].a == s;
        out.ta[j] = (from_a ? path.source_tangent : path.target_tangent).cast<float>();
        out.tb[j] = (from_a ? path.target_tangent : path.source_tangent).cast<float>();
        out.traced[j] = path.traced;
        out.tied[j] = path.tied;
      };
      std::size_t visits = 0;
      if (g.pairs.size() == 1) {
        const int j = g.pairs[0], t = other(j);
        GeodesicPath path;
        if (context.pruning) {
          const double upper = query.edgePathLength(s, t);
          visits += query.visitedVertices();
          path = query.path(s, t, false, upper + context.margin);
          if (!(path.length <= upper)) {
            visits += query.visitedVertices();
            path = query.path(s, t, false);
            out.fallback[j] = 1;
          }
        } else {
          path = query.path(s, t, false);
        }
        visits += query.visitedVertices();
        store(j, path);
      } else {
        targets.clear();
        uppers.clear();
        double bound = std::numeric_limits<double>::infinity();
        if (context.pruning) {
          bound = 0;
          for (int j : g.pairs) {
            uppers.push_back(query.edgePathLength(s, other(j)));
            visits += query.visitedVertices();
            bound = std::max(bound, uppers.back() + context.margin);
          }
        }
        for (int j : g.pairs) targets.push_back(other(j));
        query.marchToTargets(s, targets, bound);
        visits += query.visitedVertices();
        bool exact = true;
        for (std::size_t k = 0; k < g.pairs.size() && context.pruning; ++k)
          exact = exact && query.distance(targets[k]) <= uppers[k];
        if (!exact) {  // cannot happen (FMM <= any edge path); stay exact anyway
          query.marchToTargets(s, targets);
          visits += query.visitedVertices();
          for (int j : g.pairs) out.fallback[j] = 1;
        }
        for (int j : g.pairs) {
          const int t = other(j);
          if (!std::isfinite(query.distance(t))) {
            out.length[j] = query.distance(t);
            continue;
          }
          store(j, query.traceTo(s, t));
        }
      }
      out.visited[g.pairs[0]] = visits;
      const long done = ++finished;
      if (context.progress && omp_get_thread_num() == 0 && (done & 255) == 0)
        context.progress(double(done) / total);
    }
  }
  if (context.progress) context.progress(1.0);
  return groups.size();
}

std::size_t marchEachPair(const MarchContext& context, const std::vector<FeaturePair>& pairs,
                          bool euclidean_guidance, PairResults& out) {
  std::atomic<long> finished{0};
  const long total = static_cast<long>(pairs.size());
#pragma omp parallel num_threads(context.threads)
  {
    FastMarchingQuery query(context.surface);
#pragma omp for schedule(dynamic, 8)
    for (long j = 0; j < total; ++j) {
      GeodesicPath path;
      std::size_t visits = 0;
      if (context.pruning && !euclidean_guidance) {
        const double upper = query.edgePathLength(pairs[j].a, pairs[j].b);
        visits += query.visitedVertices();
        path = query.path(pairs[j].a, pairs[j].b, false, upper + context.margin);
        if (!(path.length <= upper)) {  // cannot happen (FMM <= any edge path); stay exact anyway
          visits += query.visitedVertices();
          path = query.path(pairs[j].a, pairs[j].b, false);
          out.fallback[j] = 1;
        }
      } else {
        path = query.path(pairs[j].a, pairs[j].b, euclidean_guidance);
      }
      visits += query.visitedVertices();
      out.length[j] = path.length;
      out.ta[j] = path.source_tangent.cast<float>();
      out.tb[j] = path.target_tangent.cast<float>();
      out.traced[j] = path.traced;
      out.tied[j] = path.tied;
      out.visited[j] = visits;
      const long done = ++finished;
      if (context.progress && omp_get_thread_num() == 0 && (done & 255) == 0)
        context.progress(double(done) / total);
    }
  }
  if (context.progress) context.progress(1.0);
  return pairs.size();
}

}  // namespace importance_kernels

void GeodesicImportance::compute(PointCloud& output, GeodesicTangents& tangents) {
  using namespace importance_kernels;
  if (!input_) throw Error("GeodesicImportance: no input cloud");
  if (!surface_) throw Error("GeodesicImportance: no surface mesh");
  if (!initCompute()) throw Error("GeodesicImportance: invalid input cloud or indices");
  const FastMarchingMesh::ConstPtr fmm = surface_->derived<FastMarchingMesh>();
  const int nv = static_cast<int>(surface_->numVertices());
  if (&output != input_.get()) output = *input_;  // in place otherwise: only output is read below
  const std::size_t n = output.size();
  tangents.t1.assign(n, Eigen::Vector3f::Zero());
  tangents.t2.assign(n, Eigen::Vector3f::Zero());
  tangents.tied.assign(n, 0);
  stats_ = GeodesicImportanceStats();
  stats_.points = n;

  // Unordered feature pairs, each measured once (from its smaller index unless grouped).
  const PairTable table = uniquePairs(output, *indices_, nv);
  const std::vector<FeaturePair>& pairs = table.pairs;
  stats_.unique_pairs = pairs.size();
  PairResults results(pairs.size());
  MarchContext context;
  context.surface = fmm;
  context.pruning = params_.pruning;
  // 2 longest edges: rho bit-identical to unpruned marches on every shared mesh (as with 4, which
  // visited 20% more; the pruning tests hold it on three more shapes).
  context.margin = 2.0 * fmm->maxEdgeLength();
  context.threads = threads_ ? static_cast<int>(threads_) : omp_get_max_threads();
  context.progress = progress_;
  if (params_.pruning && params_.anchor_spacing > 0) {  // arcs on the balls (see MarchContext)
    const auto& V = surface_->vertices();
    context.guess.assign(pairs.size(), 0.0);
    for (std::size_t i = 0; i < table.keyed.size(); ++i) {
      const int j = table.pair_of[i];
      if (i > 0 && table.pair_of[i - 1] == j) continue;
      const MedialPoint& m = output[table.keyed[i].second];
      const Eigen::Vector3d c(m.x, m.y, m.z);
      const Eigen::Vector3d &a = V[pairs[j].a], &b = V[pairs[j].b];
      const double arc = 0.5 * ((a - c).norm() + (b - c).norm()) * cornerAngle(c, a, b);
      if (std::isfinite(arc) && arc > 0) context.guess[j] = 1.05 * arc;
    }
  }
  std::size_t marches = 0;
  if (params_.anchor_spacing > 0) {
    const double cell = params_.anchor_spacing * surface_->diagonal();
    marches = marchAnchored(context, pairs, coverPairsByCells(pairs, surface_->vertices(), cell),
                            results);
  } else if (params_.shared_sources && !params_.euclidean_guidance) {
    marches = marchSharedSources(context, pairs, groupPairsBySource(pairs), results);
  } else {
    marches = marchEachPair(context, pairs, params_.euclidean_guidance, results);
  }

  stats_.marched_pairs = marches;
  double visited_sum = 0;
  for (std::size_t j = 0; j < pairs.size(); ++j) {
    visited_sum += static_cast<double>(results.visited[j]);
    stats_.traced += results.traced[j] ? 1 : 0;
    stats_.pruning_fallbacks += results.fallback[j];
  }
  stats_.mean_visited_vertices = marches ? visited_sum / marches : 0;
  for (std::size_t i = 0; i < table.keyed.size(); ++i) {
    const int idx = table.keyed[i].second, j = table.pair_of[i];
    MedialPoint& p = output[idx];
    if (!std::isfinite(results.length[j])) {
      ++stats_.unreachable;
      p = MedialPoint::invalid(p.f1);
      continue;
    }
    p.importance = static_cast<float>(results.length[j]);
    const bool forward = p.f1 == pairs[j].a;  // the march ran from f1
    tangents.t1[idx] = forward ? results.ta[j] : results.tb[j];
    tangents.t2[idx] = forward ? results.tb[j] : results.ta[j];
    tangents.tied[idx] = results.tied[j];
    stats_.tied += results.tied[j] ? 1 : 0;
    ++stats_.valid;
  }
  output.is_dense = stats_.valid == n;
  deinitCompute();
}

double estimateExactVisits(const TriangleMesh& surface,
                           const pcl::PointCloud<MedialPoint>& medial) {
  const auto& V = surface.vertices;
  double area = 0;
  for (const Face& F : surface.faces) area += triangleArea(V[F[0]], V[F[1]], V[F[2]]);
  if (V.empty() || !(area > 0)) return 0;
  const double per_vertex = area / static_cast<double>(V.size());
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(medial.size());
  const int nv = static_cast<int>(V.size());
  for (const auto& p : medial)
    if (p.isValid() && p.f1 >= 0 && p.f1 < nv && p.f2 >= 0 && p.f2 < nv)
      pairs.emplace_back(std::min(p.f1, p.f2), std::max(p.f1, p.f2));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  double visits = 0;
  for (const auto& [a, b] : pairs)
    visits += std::min(static_cast<double>(nv), kPi * (V[a] - V[b]).squaredNorm() / per_vertex);
  return visits;
}

}  // namespace medskel
