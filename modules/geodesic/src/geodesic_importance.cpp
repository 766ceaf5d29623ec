#include "medskel/geodesic/geodesic_importance.h"

#include "medskel/common/error.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <atomic>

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
      jobs.push_back({static_cast<int>(keyed[i].first / nv), static_cast<int>(keyed[i].first % nv)});
    job_of[i] = static_cast<int>(jobs.size()) - 1;
  }
  stats_.unique_pairs = jobs.size();
  std::vector<double> length(jobs.size());
  std::vector<Eigen::Vector3f> ta(jobs.size()), tb(jobs.size());
  std::vector<char> traced(jobs.size());
  std::vector<std::size_t> visited(jobs.size());
  std::vector<char> fallback(jobs.size(), 0);
  const double margin = 4.0 * surface_->maxEdgeLength();
  // With anchors, only one pair per cell of (f1, f2) positions is marched; the others follow
  // from it by the first variation of arc length below.
  std::vector<int> anchor_of(jobs.size());
  std::vector<int> to_march;
  if (anchor_spacing_ > 0) {
    const double cell = anchor_spacing_ * boundingBoxDiagonal(surface_->mesh().vertices);
    std::map<std::array<long, 6>, int> cells;
    const auto& V = surface_->mesh().vertices;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      std::array<long, 6> key;
      for (int d = 0; d < 3; ++d) {
        key[d] = static_cast<long>(std::floor(V[jobs[j].a][d] / cell));
        key[3 + d] = static_cast<long>(std::floor(V[jobs[j].b][d] / cell));
      }
      auto it = cells.emplace(key, static_cast<int>(j)).first;
      anchor_of[j] = it->second;
      if (it->second == static_cast<int>(j)) to_march.push_back(static_cast<int>(j));
    }
  } else {
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      anchor_of[j] = static_cast<int>(j);
      to_march.push_back(static_cast<int>(j));
    }
  }
  stats_.marched_pairs = to_march.size();
  std::atomic<long> finished{0};
  const long total = static_cast<long>(to_march.size());

#pragma omp parallel num_threads(threads_ ? threads_ : omp_get_max_threads())
  {
    FastMarchingQuery query(surface_);
#pragma omp for schedule(dynamic, 8)
    for (long m = 0; m < static_cast<long>(to_march.size()); ++m) {
      const int j = to_march[m];
      GeodesicPath path;
      std::size_t visits = 0;
      if (pruning_ && !euclidean_guidance_) {
        const double upper = query.march(jobs[j].a, jobs[j].b, true);
        visits += query.visitedVertices();
        path = query.path(jobs[j].a, jobs[j].b, false, upper + margin);
        if (!(path.length <= upper)) {  // cannot happen if A* bounds hold; stay exact anyway
          visits += query.visitedVertices();
          path = query.path(jobs[j].a, jobs[j].b, false);
          fallback[j] = 1;
        }
      } else {
        path = query.path(jobs[j].a, jobs[j].b, euclidean_guidance_);
      }
      visits += query.visitedVertices();
      length[j] = path.length;
      ta[j] = path.source_tangent.cast<float>();
      tb[j] = path.target_tangent.cast<float>();
      traced[j] = path.traced;
      visited[j] = visits;
      const long done = ++finished;
      if (progress_ && omp_get_thread_num() == 0 && (done & 255) == 0) progress_(double(done) / total);
    }
  }

  if (progress_) progress_(1.0);
  if (anchor_spacing_ > 0) {
    const auto& V = surface_->mesh().vertices;
    const auto& N = surface_->mesh().normals;
    auto tangentAt = [&](const Eigen::Vector3f& t, int v) {
      Eigen::Vector3f u = t;
      if (!N.empty()) u -= u.dot(N[v].cast<float>()) * N[v].cast<float>();
      const float len = u.norm();
      return len > 1e-6f ? Eigen::Vector3f(u / len) : t;
    };
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const int A = anchor_of[j];
      if (A == static_cast<int>(j) || !std::isfinite(length[A])) continue;
      const Eigen::Vector3d da = V[jobs[j].a] - V[jobs[A].a], db = V[jobs[j].b] - V[jobs[A].b];
      const double rho = length[A] - ta[A].cast<double>().dot(da) - tb[A].cast<double>().dot(db);
      length[j] = std::max(rho, (V[jobs[j].a] - V[jobs[j].b]).norm());
      ta[j] = tangentAt(ta[A], jobs[j].a);
      tb[j] = tangentAt(tb[A], jobs[j].b);
      traced[j] = traced[A];
      visited[j] = 0;
    }
  }
  double visited_sum = 0;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    visited_sum += static_cast<double>(visited[j]);
    stats_.traced += traced[j] ? 1 : 0;
    stats_.pruning_fallbacks += fallback[j];
  }
  stats_.mean_visited_vertices = to_march.empty() ? 0 : visited_sum / to_march.size();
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

}  // namespace medskel
