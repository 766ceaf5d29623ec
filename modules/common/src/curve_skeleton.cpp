#include "medskel/common/curve_skeleton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "medskel/common/union_find.h"

namespace medskel {

namespace {
// Neighbour lists with the edge index of every entry, sorted by neighbour.
std::vector<std::vector<std::pair<int, int>>> incidence(const CurveSkeleton& s) {
  std::vector<std::vector<std::pair<int, int>>> adj(s.nodes.size());
  for (int e = 0; e < static_cast<int>(s.edges.size()); ++e) {
    adj[s.edges[e].first].emplace_back(s.edges[e].second, e);
    adj[s.edges[e].second].emplace_back(s.edges[e].first, e);
  }
  for (auto& a : adj) std::sort(a.begin(), a.end());
  return adj;
}
}  // namespace

int CurveSkeleton::components() const {
  return countComponents(static_cast<int>(nodes.size()), edges);
}

int CurveSkeleton::cycles() const {
  return static_cast<int>(edges.size()) - static_cast<int>(nodes.size()) + components();
}

SkeletonBranches skeletonBranches(const CurveSkeleton& s) {
  const auto adj = incidence(s);
  const int n = static_cast<int>(s.nodes.size());
  SkeletonBranches out;
  std::vector<char> used(s.edges.size(), 0);
  auto degree = [&](int v) { return static_cast<int>(adj[v].size()); };
  auto finish = [&](SkeletonBranch& b) {
    double weighted = 0;
    for (std::size_t i = 1; i < b.nodes.size(); ++i) {
      const int p = b.nodes[i - 1], q = b.nodes[i];
      const double len = (s.nodes[p] - s.nodes[q]).norm();
      b.length += len;
      if (!s.radius.empty()) weighted += 0.5 * (s.radius[p] + s.radius[q]) * len;
    }
    if (!s.radius.empty())
      b.mean_radius = b.length > 0 ? weighted / b.length : s.radius[b.nodes.front()];
    out.branches.push_back(std::move(b));
  };
  // Walks from `start` along edge `e` until a node of degree != 2 (or back at start).
  auto walk = [&](int start, int e) {
    SkeletonBranch b;
    b.nodes.push_back(start);
    int at = start;
    for (;;) {
      used[e] = 1;
      const auto& edge = s.edges[e];
      at = edge.first == at ? edge.second : edge.first;
      b.nodes.push_back(at);
      if (at == start) {
        b.closed = true;
        break;
      }
      if (degree(at) != 2) break;
      int next = -1;
      for (const auto& [w, f] : adj[at])
        if (!used[f]) next = f;
      if (next < 0) break;
      e = next;
    }
    finish(b);
  };
  for (int v = 0; v < n; ++v) {
    if (degree(v) == 0) out.isolated.push_back(v);
    if (degree(v) >= 3) out.junctions.push_back(v);
    if (degree(v) == 2) continue;
    for (const auto& [w, e] : adj[v])
      if (!used[e]) walk(v, e);
  }
  // What is left are cycles through degree-2 nodes only.
  for (int v = 0; v < n; ++v)
    for (const auto& [w, e] : adj[v])
      if (!used[e]) walk(v, e);
  return out;
}

SkeletonForest skeletonForest(const CurveSkeleton& s) {
  const auto adj = incidence(s);
  const int n = static_cast<int>(s.nodes.size());
  SkeletonForest f;
  f.parent.assign(n, -2);  // -2: not reached yet
  std::vector<char> tree_edge(s.edges.size(), 0);
  for (int root = 0; root < n; ++root) {
    if (f.parent[root] != -2) continue;
    ++f.trees;
    f.parent[root] = -1;
    std::size_t head = f.order.size();
    f.order.push_back(root);
    while (head < f.order.size()) {
      const int v = f.order[head++];
      for (const auto& [w, e] : adj[v])
        if (f.parent[w] == -2) {
          f.parent[w] = v;
          tree_edge[e] = 1;
          f.order.push_back(w);
        }
    }
  }
  for (std::size_t e = 0; e < s.edges.size(); ++e)
    if (!tree_edge[e]) f.cut_edges.push_back(s.edges[e]);
  return f;
}

std::vector<Eigen::Vector3d> densifySkeleton(const CurveSkeleton& skeleton, double step,
                                             const Eigen::Vector3d& shift) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& n : skeleton.nodes) out.push_back(n - shift);
  for (const auto& [a, b] : skeleton.edges) {
    const Eigen::Vector3d p = skeleton.nodes[a] - shift, q = skeleton.nodes[b] - shift;
    const int k = static_cast<int>(std::ceil((q - p).norm() / step));
    for (int i = 1; i < k; ++i) out.push_back(p + (q - p) * (double(i) / k));
  }
  return out;
}

double directedDistance(const std::vector<Eigen::Vector3d>& from,
                        const std::vector<Eigen::Vector3d>& to) {
  double worst = 0;
  for (const auto& p : from) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : to) best = std::min(best, (p - q).squaredNorm());
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

}  // namespace medskel
