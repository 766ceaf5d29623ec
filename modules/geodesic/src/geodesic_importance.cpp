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

namespace medskel {

void GeodesicImportance::compute(PointCloud& output, GeodesicTangents& tangents) {
  if (!input_) throw Error("GeodesicImportance: no input cloud");
  if (!surface_) throw Error("GeodesicImportance: no surface mesh");
  if (!initCompute()) throw Error("GeodesicImportance: invalid input cloud or indices");
  const int nv = static_cast<int>(surface_->mesh().vertices.size());
  output = *input_;
  const std::size_t n = output.size();
  tangents.t1.assign(n, Eigen::Vector3f::Zero());
  tangents.t2.assign(n, Eigen::Vector3f::Zero());
  stats_ = GeodesicImportanceStats();
  stats_.points = n;

  // Unordered feature pairs, each marched once from its smaller index.
  struct Job {
    int a, b;
  };
  std::vector<std::pair<long long, int>> keyed;  // (pair key, point)
  for (int idx : *indices_) {
    const MedialPoint& p = output[idx];
    if (!p.isValid()) continue;
    if (p.f1 < 0 || p.f1 >= nv || p.f2 < 0 || p.f2 >= nv)
      throw Error("GeodesicImportance: point " + std::to_string(idx) + " has feature points (" +
                  std::to_string(p.f1) + ", " + std::to_string(p.f2) + ") outside the surface's " +
                  std::to_string(nv) + " vertices");
    const long long a = std::min(p.f1, p.f2), b = std::max(p.f1, p.f2);
    keyed.emplace_back(a * nv + b, idx);
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Job> jobs;
  std::vector<int> job_of(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first)
      jobs.push_back(
          {static_cast<int>(keyed[i].first / nv), static_cast<int>(keyed[i].first % nv)});
    job_of[i] = static_cast<int>(jobs.size()) - 1;
  }
  stats_.unique_pairs = jobs.size();
  std::vector<double> length(jobs.size());
  std::vector<Eigen::Vector3f> ta(jobs.size()), tb(jobs.size());
  std::vector<char> traced(jobs.size());
  std::vector<std::size_t> visited(jobs.size());
  std::vector<char> fallback(jobs.size(), 0);
  const double margin = 4.0 * surface_->maxEdgeLength();
  std::atomic<long> finished{0};
  const int threads = threads_ ? static_cast<int>(threads_) : omp_get_max_threads();
  std::size_t marches = 0;

  if (params_.anchor_spacing > 0) {
    // Approximation: the pairs with a near end a in one cell (anchor_spacing x diagonal) share
    // one march from the cell's vertex s nearest to their centroid, to all of their far ends b
    // at once. The march carries, along each characteristic, the direction t in which the
    // geodesic leaves s; then rho(a, b) = T_s(b) - t(b).(a - s), the first variation of the
    // length when its start moves from s to a. b's end is exact.
    const double cell = params_.anchor_spacing * boundingBoxDiagonal(surface_->mesh().vertices);
    const auto& V = surface_->mesh().vertices;
    const auto& N = surface_->mesh().normals;
    // Cells of both ends of every pair; then a greedy cover of the pairs by cells (the cell
    // holding an end of the most uncovered pairs first): a cell's march serves its pairs in
    // either orientation, so a cell pair (A, B) costs one march, not one from each side.
    std::map<std::array<long, 3>, int> cell_id;
    auto cellOf = [&](int v) {
      std::array<long, 3> key;
      for (int d = 0; d < 3; ++d) key[d] = static_cast<long>(std::floor(V[v][d] / cell));
      return cell_id.emplace(key, static_cast<int>(cell_id.size())).first->second;
    };
    std::vector<int> cell_a(jobs.size()), cell_b(jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      cell_a[j] = cellOf(jobs[j].a);
      cell_b[j] = cellOf(jobs[j].b);
    }
    const int ncells = static_cast<int>(cell_id.size());
    std::vector<int> offset(ncells + 1, 0);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      ++offset[cell_a[j] + 1];
      if (cell_b[j] != cell_a[j]) ++offset[cell_b[j] + 1];
    }
    for (int c = 0; c < ncells; ++c) offset[c + 1] += offset[c];
    std::vector<int> incident(offset[ncells]);
    {
      std::vector<int> cursor(offset.begin(), offset.end() - 1);
      for (std::size_t j = 0; j < jobs.size(); ++j) {
        incident[cursor[cell_a[j]]++] = static_cast<int>(j);
        if (cell_b[j] != cell_a[j]) incident[cursor[cell_b[j]]++] = static_cast<int>(j);
      }
    }
    std::vector<int> count(ncells);
    int max_count = 0;
    for (int c = 0; c < ncells; ++c)
      max_count = std::max(max_count, count[c] = offset[c + 1] - offset[c]);
    std::vector<std::vector<int>> bucket(max_count + 1);
    for (int c = 0; c < ncells; ++c)
      if (count[c] > 0) bucket[count[c]].push_back(c);
    std::vector<char> covered(jobs.size(), 0), a_near(jobs.size(), 1);
    std::vector<std::vector<int>> groups;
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
    auto nearEnd = [&](int j) { return a_near[j] ? jobs[j].a : jobs[j].b; };
    auto farEnd = [&](int j) { return a_near[j] ? jobs[j].b : jobs[j].a; };
    marches = groups.size();
    const long total = static_cast<long>(groups.size());
    auto tangentAt = [&](const Eigen::Vector3d& t, int v) {
      Eigen::Vector3d u = t;
      if (!N.empty()) u -= u.dot(N[v]) * N[v];
      const double len = u.norm();
      return len > 1e-9 ? Eigen::Vector3f((u / len).cast<float>()) : Eigen::Vector3f::Zero();
    };
#pragma omp parallel num_threads(threads)
    {
      FastMarchingQuery query(surface_);
      std::vector<int> targets;
#pragma omp for schedule(dynamic, 4)
      for (long g = 0; g < total; ++g) {
        const auto& group = groups[g];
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
        double bound = std::numeric_limits<double>::infinity();
        if (params_.pruning) {
          bound = query.edgePathBound(source, targets) + margin;
          visits += query.visitedVertices();
        }
        query.marchToAll(source, targets, bound);
        visits += query.visitedVertices();
        bool reached = true;
        for (int t : targets) reached = reached && std::isfinite(query.distance(t));
        if (!reached && std::isfinite(bound)) {  // cannot happen (FMM <= any edge path)
          query.marchToAll(source, targets);
          visits += query.visitedVertices();
          for (int j : group) fallback[j] = 1;
        }
        for (int j : group) {
          const int a = nearEnd(j), b = farEnd(j), target = targetOf(j);
          const double t_target = query.distance(target);
          visited[j] = 0;
          if (!std::isfinite(t_target)) {
            length[j] = t_target;
            continue;
          }
          const GeodesicPath path = query.traceTo(source, target);
          Eigen::Vector3f t_near, t_far;
          if (a == source || b == source) {  // exact: the march ran from one end to the other
            length[j] = std::max(t_target, (V[a] - V[b]).norm());
            t_near = (a == source ? path.source_tangent : path.target_tangent).cast<float>();
            t_far = (a == source ? path.target_tangent : path.source_tangent).cast<float>();
          } else {
            const Eigen::Vector3d t = query.initialDirection(b);
            length[j] = std::max(t_target - t.dot(V[a] - V[source]), (V[a] - V[b]).norm());
            t_near = tangentAt(t, a);
            t_far = path.target_tangent.cast<float>();
          }
          ta[j] = a_near[j] ? t_near : t_far;
          tb[j] = a_near[j] ? t_far : t_near;
          traced[j] = path.traced;
        }
        visited[group[0]] = visits;
        const long done = ++finished;
        if (progress_ && omp_get_thread_num() == 0 && (done & 63) == 0)
          progress_(double(done) / total);
      }
    }
  } else if (params_.shared_sources && !params_.euclidean_guidance) {
    // The pairs are sorted by their first (smaller) vertex: each run of pairs with the same first
    // vertex is one group, marched from that vertex, as every pair is marched without sharing.
    // (A greedy cover by either end needs fewer marches, but the FMM is not symmetric on poor
    // meshes: from the other end rho can differ by up to 2x where needle triangles defeat the
    // triangle update, e.g. on elk.off.)
    struct Group {
      int source;
      std::vector<int> pairs;
    };
    std::vector<Group> groups;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      if (j == 0 || jobs[j].a != jobs[j - 1].a) groups.push_back({jobs[j].a, {}});
      groups.back().pairs.push_back(static_cast<int>(j));
    }
    // Largest groups first: better load balance at the end of the loop.
    std::stable_sort(groups.begin(), groups.end(), [](const Group& x, const Group& y) {
      return x.pairs.size() > y.pairs.size();
    });
    marches = groups.size();
    const long total = static_cast<long>(groups.size());
#pragma omp parallel num_threads(threads)
    {
      FastMarchingQuery query(surface_);
      std::vector<int> targets;
      std::vector<double> uppers;
#pragma omp for schedule(dynamic, 4)
      for (long gi = 0; gi < total; ++gi) {
        const Group& g = groups[gi];
        const int s = g.source;
        const auto other = [&](int j) { return jobs[j].a == s ? jobs[j].b : jobs[j].a; };
        const auto store = [&](int j, const GeodesicPath& path) {
          length[j] = path.length;
          const bool from_a = jobs[j].a == s;
          ta[j] = (from_a ? path.source_tangent : path.target_tangent).cast<float>();
          tb[j] = (from_a ? path.target_tangent : path.source_tangent).cast<float>();
          traced[j] = path.traced;
        };
        std::size_t visits = 0;
        if (g.pairs.size() == 1) {
          const int j = g.pairs[0], t = other(j);
          GeodesicPath path;
          if (params_.pruning) {
            const double upper = query.edgePathLength(s, t);
            visits += query.visitedVertices();
            path = query.path(s, t, false, upper + margin);
            if (!(path.length <= upper)) {
              visits += query.visitedVertices();
              path = query.path(s, t, false);
              fallback[j] = 1;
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
          if (params_.pruning) {
            bound = 0;
            for (int j : g.pairs) {
              uppers.push_back(query.edgePathLength(s, other(j)));
              visits += query.visitedVertices();
              bound = std::max(bound, uppers.back() + margin);
            }
          }
          for (int j : g.pairs) targets.push_back(other(j));
          query.marchToTargets(s, targets, bound);
          visits += query.visitedVertices();
          bool exact = true;
          for (std::size_t k = 0; k < g.pairs.size() && params_.pruning; ++k)
            exact = exact && query.distance(targets[k]) <= uppers[k];
          if (!exact) {  // cannot happen (FMM <= any edge path); stay exact anyway
            query.marchToTargets(s, targets);
            visits += query.visitedVertices();
            for (int j : g.pairs) fallback[j] = 1;
          }
          for (int j : g.pairs) {
            const int t = other(j);
            if (!std::isfinite(query.distance(t))) {
              length[j] = query.distance(t);
              continue;
            }
            store(j, query.traceTo(s, t));
          }
        }
        visited[g.pairs[0]] = visits;
        const long done = ++finished;
        if (progress_ && omp_get_thread_num() == 0 && (done & 255) == 0)
          progress_(double(done) / total);
      }
    }
  } else {
    marches = jobs.size();
    const long total = static_cast<long>(jobs.size());
#pragma omp parallel num_threads(threads)
    {
      FastMarchingQuery query(surface_);
#pragma omp for schedule(dynamic, 8)
      for (long j = 0; j < total; ++j) {
        GeodesicPath path;
        std::size_t visits = 0;
        if (params_.pruning && !params_.euclidean_guidance) {
          const double upper = query.edgePathLength(jobs[j].a, jobs[j].b);
          visits += query.visitedVertices();
          path = query.path(jobs[j].a, jobs[j].b, false, upper + margin);
          if (!(path.length <= upper)) {  // cannot happen (FMM <= any edge path); stay exact anyway
            visits += query.visitedVertices();
            path = query.path(jobs[j].a, jobs[j].b, false);
            fallback[j] = 1;
          }
        } else {
          path = query.path(jobs[j].a, jobs[j].b, params_.euclidean_guidance);
        }
        visits += query.visitedVertices();
        length[j] = path.length;
        ta[j] = path.source_tangent.cast<float>();
        tb[j] = path.target_tangent.cast<float>();
        traced[j] = path.traced;
        visited[j] = visits;
        const long done = ++finished;
        if (progress_ && omp_get_thread_num() == 0 && (done & 255) == 0)
          progress_(double(done) / total);
      }
    }
  }
  if (progress_) progress_(1.0);
  stats_.marched_pairs = marches;
  double visited_sum = 0;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    visited_sum += static_cast<double>(visited[j]);
    stats_.traced += traced[j] ? 1 : 0;
    stats_.pruning_fallbacks += fallback[j];
  }
  stats_.mean_visited_vertices = marches ? visited_sum / marches : 0;
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    const int idx = keyed[i].second, j = job_of[i];
    MedialPoint& p = output[idx];
    if (!std::isfinite(length[j])) {
      ++stats_.unreachable;
      p = MedialPoint::invalid(p.f1);
      continue;
    }
    p.importance = static_cast<float>(length[j]);
    const bool forward = p.f1 == jobs[j].a;  // the march ran from f1
    tangents.t1[idx] = forward ? ta[j] : tb[j];
    tangents.t2[idx] = forward ? tb[j] : ta[j];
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
