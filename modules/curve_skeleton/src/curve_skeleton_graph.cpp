#include "medskel/curve_skeleton/curve_skeleton_graph.h"

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/leaf_branch.h"
#include "medskel/common/quaternary_heap.h"
#include "medskel/common/union_find.h"

namespace medskel {

int SkeletonGraph::components() const {
  return countComponents(static_cast<int>(pos.size()), edges);
}

std::vector<std::vector<int>> SkeletonGraph::adjacency() const {
  std::vector<std::vector<int>> adj(pos.size());
  for (const auto& e : edges) {
    adj[e.first].push_back(e.second);
    adj[e.second].push_back(e.first);
  }
  return adj;
}

void SkeletonGraph::contract(const std::vector<int>& into) {
  // into[n] = representative node of n (itself if kept).
  std::vector<int> index(pos.size(), -1);
  std::vector<Eigen::Vector3d> p;
  std::vector<double> w;
  for (std::size_t n = 0; n < pos.size(); ++n)
    if (into[n] == static_cast<int>(n)) {
      index[n] = static_cast<int>(p.size());
      p.push_back(Eigen::Vector3d::Zero());
      w.push_back(0);
    }
  for (std::size_t n = 0; n < pos.size(); ++n) {
    const int r = index[into[n]];
    p[r] += weight[n] * pos[n];
    w[r] += weight[n];
  }
  for (std::size_t r = 0; r < p.size(); ++r) p[r] /= std::max(w[r], 1e-300);
  std::set<std::pair<int, int>> unique;
  for (const auto& e : edges) {
    int a = index[into[e.first]], b = index[into[e.second]];
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    unique.emplace(a, b);
  }
  for (int& v : vertex_node) v = index[into[v]];
  pos.swap(p);
  weight.swap(w);
  edges.assign(unique.begin(), unique.end());
}

SkeletonGraph collapseFaces(const TriangleMesh& m, std::size_t* collapsed) {
  std::size_t collapsed_here = 0;
  if (!collapsed) collapsed = &collapsed_here;
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<Eigen::Vector3d> sum(m.vertices);
  std::vector<double> count(nv, 1.0);
  std::vector<std::vector<int>> vfaces(nv), nbrs(nv);
  std::vector<char> dead(m.faces.size(), 0);
  std::vector<std::size_t> compacted(nv, 0);
  for (int f = 0; f < static_cast<int>(m.faces.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      vfaces[m.faces[f][k]].push_back(f);
      nbrs[m.faces[f][k]].push_back(m.faces[f][(k + 1) % 3]);
      nbrs[m.faces[f][(k + 1) % 3]].push_back(m.faces[f][k]);
    }
  auto pos = [&](int r) { return Eigen::Vector3d(sum[r] / count[r]); };
  // Shortest edge first: (length, u, v) in a 4-ary min-heap, built in one pass. Lengths count in
  // steps of a millionth of the diagonal, and edges of one step go by their ends' numbers: the
  // collapsed mesh has many edges of (nearly) zero length, and their order must not be left to
  // rounding (a map frame's offset changed the graph otherwise).
  const double step = 1e-6 * boundingBoxDiagonal(m.vertices);
  const auto key = [step](double length) { return step > 0 ? std::floor(length / step) : length; };
  using Item = std::tuple<double, int, int>;
  std::vector<Item> pq;
  for (int v = 0; v < nv; ++v)
    for (int w : nbrs[v])
      if (v < w) pq.emplace_back(key((m.vertices[v] - m.vertices[w]).norm()), v, w);
  std::sort(pq.begin(), pq.end());  // a sorted array is a valid heap; every edge was listed twice
  pq.erase(std::unique(pq.begin(), pq.end()), pq.end());
  auto hasFace = [&](int a, int b) {
    auto& list = vfaces[a];
    bool found = false;
    std::size_t keep = 0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const int f = list[i];
      if (dead[f]) continue;
      const int x = findRoot(parent, m.faces[f][0]), y = findRoot(parent, m.faces[f][1]),
                z = findRoot(parent, m.faces[f][2]);
      if (x == y || y == z || x == z) {
        dead[f] = 1;
        continue;
      }
      list[keep++] = f;
      if (x == b || y == b || z == b) found = true;
    }
    list.resize(keep);
    return found;
  };
  *collapsed = 0;
  std::vector<int> fresh;
  while (!pq.empty()) {
    const auto [len, u, v] = quaternaryHeapPop(pq);
    const int ru = findRoot(parent, u), rv = findRoot(parent, v);
    if (ru == rv) continue;
    const double now = key((pos(ru) - pos(rv)).norm());
    if (now > len) {
      quaternaryHeapPush(pq, Item(now, ru, rv));
      continue;
    }
    const bool face = vfaces[ru].size() <= vfaces[rv].size() ? hasFace(ru, rv) : hasFace(rv, ru);
    if (!face) continue;  // a skeleton edge: kept
    const int keep = vfaces[ru].size() >= vfaces[rv].size() ? ru : rv, drop = keep == ru ? rv : ru;
    parent[drop] = keep;
    sum[keep] += sum[drop];
    count[keep] += count[drop];
    vfaces[keep].insert(vfaces[keep].end(), vfaces[drop].begin(), vfaces[drop].end());
    std::vector<int>().swap(vfaces[drop]);
    // New edges of `keep` come from `drop`'s neighbours; the lengths of its old edges changed
    // too, which the lazy re-check at pop time handles. Lists are compacted when they double.
    // A neighbour listed several times is queued once (its copies would pop as no-ops).
    const Eigen::Vector3d pk = pos(keep);
    auto& nk = nbrs[keep];
    fresh.clear();
    for (int w : nbrs[drop]) {
      const int rw = findRoot(parent, w);
      if (rw != keep) fresh.push_back(rw);
    }
    std::sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    for (int rw : fresh) {
      nk.push_back(rw);
      quaternaryHeapPush(pq, Item(key((pk - pos(rw)).norm()), keep, rw));
    }
    std::vector<int>().swap(nbrs[drop]);
    if (nk.size() > 2 * compacted[keep] + 16) {
      for (int& w : nk) w = findRoot(parent, w);
      std::sort(nk.begin(), nk.end());
      nk.erase(std::unique(nk.begin(), nk.end()), nk.end());
      nk.erase(std::remove(nk.begin(), nk.end(), keep), nk.end());
      compacted[keep] = nk.size();
    }
    ++*collapsed;
  }
  SkeletonGraph g;
  std::vector<int> index(nv, -1);
  for (int v = 0; v < nv; ++v) {
    const int r = findRoot(parent, v);
    if (index[r] < 0) {
      index[r] = static_cast<int>(g.pos.size());
      g.pos.push_back(pos(r));
      g.weight.push_back(count[r]);
    }
  }
  // A node sits on its member vertex nearest to the members' centroid: a cluster around a bend
  // has its centroid off the collapsed mesh, possibly outside the shape; its members are on it.
  // Members within a step of the nearest tie: the lowest-numbered of them.
  std::vector<double> best(g.pos.size(), std::numeric_limits<double>::infinity());
  std::vector<Eigen::Vector3d> medoid(g.pos.size());
  for (int v = 0; v < nv; ++v) {
    const int k = index[findRoot(parent, v)];
    const double d = (m.vertices[v] - g.pos[k]).norm();
    if (d < best[k] - step) {
      best[k] = d;
      medoid[k] = m.vertices[v];
    }
  }
  g.pos = medoid;
  std::set<std::pair<int, int>> unique;
  for (int v = 0; v < nv; ++v) {
    const int a = index[findRoot(parent, v)];
    for (int w : nbrs[v]) {
      const int b = index[findRoot(parent, w)];
      if (a != b) unique.emplace(std::min(a, b), std::max(a, b));
    }
  }
  g.edges.assign(unique.begin(), unique.end());
  g.vertex_node.resize(nv);
  for (int v = 0; v < nv; ++v) g.vertex_node[v] = index[findRoot(parent, v)];
  return g;
}

// Contracts the shortest fundamental cycle (of a minimum spanning forest) while there are
// more cycles than `target`.
int removeSpuriousCycles(SkeletonGraph& g, int target) {
  int removed = 0;
  while (g.cycles() > target) {
    const int n = static_cast<int>(g.pos.size());
    std::vector<int> order(g.edges.size());
    std::iota(order.begin(), order.end(), 0);
    auto length = [&](const std::pair<int, int>& e) {
      return (g.pos[e.first] - g.pos[e.second]).norm();
    };
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return length(g.edges[a]) < length(g.edges[b]); });
    std::vector<int> uf(n);
    std::iota(uf.begin(), uf.end(), 0);
    std::vector<std::vector<std::pair<int, double>>> tree(n);
    std::vector<int> non_tree;
    for (int i : order) {
      const auto& e = g.edges[i];
      const int a = findRoot(uf, e.first), b = findRoot(uf, e.second);
      if (a == b) {
        non_tree.push_back(i);
        continue;
      }
      uf[a] = b;
      tree[e.first].emplace_back(e.second, length(e));
      tree[e.second].emplace_back(e.first, length(e));
    }
    // Root each tree; depth and distance from root.
    std::vector<int> up(n, -1), depth(n, -1);
    std::vector<double> dist(n, 0);
    for (int r = 0; r < n; ++r) {
      if (depth[r] >= 0) continue;
      depth[r] = 0;
      std::vector<int> stack{r};
      while (!stack.empty()) {
        const int x = stack.back();
        stack.pop_back();
        for (auto [y, l] : tree[x])
          if (depth[y] < 0) {
            depth[y] = depth[x] + 1;
            dist[y] = dist[x] + l;
            up[y] = x;
            stack.push_back(y);
          }
      }
    }
    auto cyclePath = [&](int a, int b) {
      std::vector<int> left, right;
      while (a != b) {
        if (depth[a] >= depth[b]) {
          left.push_back(a);
          a = up[a];
        } else {
          right.push_back(b);
          b = up[b];
        }
      }
      left.push_back(a);
      left.insert(left.end(), right.rbegin(), right.rend());
      return left;
    };
    double best = std::numeric_limits<double>::infinity();
    std::vector<int> best_cycle;
    for (int i : non_tree) {
      const auto& e = g.edges[i];
      const auto cyc = cyclePath(e.first, e.second);
      double len = length(e);
      for (std::size_t k = 1; k < cyc.size(); ++k)
        len += (g.pos[cyc[k]] - g.pos[cyc[k - 1]]).norm();
      if (len < best) {
        best = len;
        best_cycle = cyc;
      }
    }
    if (best_cycle.empty()) break;
    std::vector<int> into(n);
    std::iota(into.begin(), into.end(), 0);
    for (int x : best_cycle) into[x] = best_cycle.front();
    g.contract(into);
    ++removed;
  }
  return removed;
}

namespace {
// Merges every node along its chain of into[] links to the chain's end (a node merged into one
// that was itself merged later passes its vertices on), contracts, and gives the merged nodes,
// whose weights were zeroed so the kept positions do not move, a positive weight again.
void contractMerged(SkeletonGraph& g, std::vector<int>& into) {
  for (std::size_t x = 0; x < into.size(); ++x) {
    int r = static_cast<int>(x);
    while (into[r] != r) r = into[r];
    into[x] = r;
  }
  g.contract(into);
  for (auto& w : g.weight) w = std::max(w, 1e-12);
}

// The radius of a node of `g` (positions fixed meanwhile), computed once, when first asked.
class NodeRadii {
 public:
  NodeRadii(const SkeletonGraph& g, const std::function<double(const Eigen::Vector3d&)>& radius)
      : g_(g), radius_(radius), r_(g.pos.size(), -1.0) {}
  double operator()(int x) {
    if (r_[x] < 0) r_[x] = radius_(g_.pos[x]);
    return r_[x];
  }

 private:
  const SkeletonGraph& g_;
  const std::function<double(const Eigen::Vector3d&)>& radius_;
  std::vector<double> r_;
};
}  // namespace

// The shortest leaf branch kept at a junction at position p is max(floor, extra(p)); extra (a
// surface distance, costly) is evaluated only for branches at least `floor` long.
int pruneBranches(SkeletonGraph& g, double floor,
                  const std::function<double(const Eigen::Vector3d&)>& extra) {
  // Rounds of: every leaf branch (leaf to its junction, in node order) shorter than the
  // threshold at its junction goes, one per junction per round, until a round prunes nothing.
  // The graph is edited in place between rounds (node ids fixed, one contraction at the end),
  // and only leaves are visited: pruning never makes a new leaf (a junction keeps >= 2 edges),
  // and the rounds can be many (thousands at 1M vertices) on a fuzzy collapsed graph.
  const int n = static_cast<int>(g.pos.size());
  auto adj = g.adjacency();
  std::vector<int> leaves, into(n);
  std::iota(into.begin(), into.end(), 0);
  for (int x = 0; x < n; ++x)
    if (adj[x].size() == 1) leaves.push_back(x);
  std::vector<double> extra_at(n, -1.0);  // junctions do not move: one surface distance each
  std::vector<unsigned> taken(n, 0);      // = round number when edited in that round
  std::vector<std::pair<int, int>> cut;   // (junction, branch end) edges removed after the round
  std::vector<int> branch, dropped;
  const auto at = [&g](int x) -> const Eigen::Vector3d& { return g.pos[x]; };
  int pruned = 0;
  for (unsigned round = 1;; ++round) {
    cut.clear();
    dropped.clear();
    for (int leaf : leaves) {
      if (adj[leaf].size() != 1 || taken[leaf] == round) continue;
      double len = 0;
      const int cur = walkLeafBranch(adj, at, leaf, branch, nullptr, &len);
      if (adj[cur].size() < 3 || taken[cur] == round)
        continue;  // a bare path, or a junction already edited
      if (len >= floor) {
        if (extra_at[cur] < 0) extra_at[cur] = extra(g.pos[cur]);
        if (len >= extra_at[cur]) continue;
      }
      // Pruned nodes carry their vertices to the junction without moving it.
      for (int x : branch) {
        into[x] = cur;
        taken[x] = round;
        g.weight[x] = 0;
      }
      dropped.insert(dropped.end(), branch.begin(), branch.end());
      taken[cur] = round;
      cut.emplace_back(cur, branch.back());
      ++pruned;
    }
    if (cut.empty()) break;
    for (const auto& [junction, end] : cut) {
      auto& list = adj[junction];
      list.erase(std::find(list.begin(), list.end(), end));
    }
    for (int x : dropped) adj[x].clear();
  }
  if (pruned > 0) contractMerged(g, into);  // a junction pruned later passes its branches on
  return pruned;
}

int capJunctionDegree(SkeletonGraph& g, int max_degree,
                      const std::function<double(const Eigen::Vector3d&)>& radius) {
  // A junction with more branches than a body has limbs is the trace of a sheet that did not
  // contract to a curve (a flat part's leftover disc, collapsed into spokes). Its leaf branches
  // are ranked by how far their balls reach beyond the junction's (max over the branch's
  // nodes x of |x - J| + r(x)): the spokes of a disc reach little beyond it, a limb far. The
  // least reaching go until the junction has max_degree branches, or two if all are leaves.
  if (max_degree < 3) return 0;
  const int n = static_cast<int>(g.pos.size());
  auto adj = g.adjacency();
  std::vector<int> into(n);
  std::iota(into.begin(), into.end(), 0);
  NodeRadii radiusAt(g, radius);
  int pruned = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j < n; ++j) {
      if (static_cast<int>(adj[j].size()) <= max_degree) continue;
      struct Leaf {
        double reach;
        int first;
        std::vector<int> nodes;
      };
      std::vector<Leaf> leaves;
      for (int first : adj[j]) {
        Leaf leaf{0.0, first, {}};
        int prev = j, cur = first;
        while (adj[cur].size() == 2) {
          leaf.nodes.push_back(cur);
          const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
          prev = cur;
          cur = next;
        }
        if (adj[cur].size() != 1 || cur == j) continue;  // ends at a junction (or loops back)
        leaf.nodes.push_back(cur);
        for (int x : leaf.nodes)
          leaf.reach = std::max(leaf.reach, (g.pos[x] - g.pos[j]).norm() + radiusAt(x));
        leaves.push_back(std::move(leaf));
      }
      const int degree = static_cast<int>(adj[j].size());
      const int others = degree - static_cast<int>(leaves.size());
      const int keep_leaves = std::max(max_degree - others, others >= 2 ? 0 : 2 - others);
      const int cut = static_cast<int>(leaves.size()) - std::max(0, keep_leaves);
      if (cut <= 0) continue;
      std::stable_sort(leaves.begin(), leaves.end(),
                       [](const Leaf& a, const Leaf& b) { return a.reach < b.reach; });
      for (int k = 0; k < cut; ++k) {
        for (int x : leaves[k].nodes) {
          into[x] = j;
          g.weight[x] = 0;
          adj[x].clear();
        }
        auto& list = adj[j];
        list.erase(std::find(list.begin(), list.end(), leaves[k].first));
        ++pruned;
      }
      changed = true;
    }
  }
  if (pruned > 0) contractMerged(g, into);
  return pruned;
}

SkeletonGraph resampleBranches(const SkeletonGraph& g, double spacing) {
  const auto adj = g.adjacency();
  const int n = static_cast<int>(g.pos.size());
  SkeletonGraph out;
  std::vector<int> key_index(n, -1);
  auto isKey = [&](int x) { return adj[x].size() != 2; };
  auto addNode = [&](const Eigen::Vector3d& p) {
    out.pos.push_back(p);
    out.weight.push_back(1);
    return static_cast<int>(out.pos.size()) - 1;
  };
  std::vector<int> node_map(n, -1);
  for (int x = 0; x < n; ++x)
    if (isKey(x)) node_map[x] = key_index[x] = addNode(g.pos[x]);
  std::set<std::pair<int, int>> used;  // directed edges walked
  std::set<std::pair<int, int>> edges;
  auto walk = [&](int start, int first) {
    std::vector<int> chain{start};
    int prev = start, cur = first;
    used.emplace(start, first);
    while (!isKey(cur) && cur != start) {
      chain.push_back(cur);
      const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
      used.emplace(cur, next);
      prev = cur;
      cur = next;
    }
    used.emplace(cur, prev);
    chain.push_back(cur);
    std::vector<double> arc(chain.size(), 0);
    for (std::size_t i = 1; i < chain.size(); ++i)
      arc[i] = arc[i - 1] + (g.pos[chain[i]] - g.pos[chain[i - 1]]).norm();
    const double L = arc.back();
    const bool loop = chain.front() == chain.back();
    int m = std::max(1, static_cast<int>(std::lround(L / spacing)));
    m = std::max(m, loop ? 3 : 2);
    std::vector<int> ids(m + 1);
    ids[0] = key_index[chain.front()];
    ids[m] = key_index[chain.back()];
    std::size_t seg = 1;
    for (int k = 1; k < m; ++k) {
      const double s = L * k / m;
      while (seg + 1 < chain.size() && arc[seg] < s) ++seg;
      const double t = arc[seg] > arc[seg - 1] ? (s - arc[seg - 1]) / (arc[seg] - arc[seg - 1]) : 0;
      ids[k] = addNode((1 - t) * g.pos[chain[seg - 1]] + t * g.pos[chain[seg]]);
    }
    for (int k = 0; k < m; ++k)
      edges.emplace(std::min(ids[k], ids[k + 1]), std::max(ids[k], ids[k + 1]));
    for (std::size_t i = 1; i + 1 < chain.size(); ++i)
      node_map[chain[i]] = ids[std::clamp(static_cast<int>(std::lround(arc[i] / (L / m))), 0, m)];
  };
  for (int x = 0; x < n; ++x)
    if (isKey(x))
      for (int y : adj[x])
        if (!used.count({x, y})) walk(x, y);
  // Pure cycles (components without a key node).
  for (int x = 0; x < n; ++x)
    if (node_map[x] < 0) {
      key_index[x] = node_map[x] = addNode(g.pos[x]);
      walk(x, adj[x][0]);
    }
  out.edges.assign(edges.begin(), edges.end());
  out.vertex_node.resize(g.vertex_node.size());
  for (std::size_t v = 0; v < g.vertex_node.size(); ++v)
    out.vertex_node[v] = node_map[g.vertex_node[v]];
  return out;
}

int trimNonMaximalTips(SkeletonGraph& g,
                       const std::function<double(const Eigen::Vector3d&)>& radius,
                       double tolerance) {
  if (!(tolerance > 0)) return 0;
  const int n = static_cast<int>(g.pos.size());
  const auto adj = g.adjacency();
  std::vector<int> into(n);
  std::iota(into.begin(), into.end(), 0);
  NodeRadii radiusAt(g, radius);
  std::vector<char> trimmed(n, 0);
  std::vector<int> branch;
  int count = 0;
  for (int leaf = 0; leaf < n; ++leaf) {
    if (adj[leaf].size() != 1 || trimmed[leaf]) continue;
    branch.assign(1, leaf);
    for (int prev = leaf, cur = adj[leaf][0];;) {
      branch.push_back(cur);
      if (adj[cur].size() != 2) break;
      const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
      prev = cur;
      cur = next;
    }
    // A path's two ends trim towards each other: nodes the other end took are not balls here.
    std::size_t end = branch.size();
    while (end > 0 && trimmed[branch[end - 1]]) --end;
    for (std::size_t t = 0; t + 2 < end; ++t) {
      const int x = branch[t];
      const double rx = radiusAt(x);
      double slack = -std::numeric_limits<double>::infinity();
      for (std::size_t j = t + 1; j < end && slack < -tolerance * rx; ++j)
        slack = std::max(slack, radiusAt(branch[j]) - (g.pos[branch[j]] - g.pos[x]).norm() - rx);
      if (slack < -tolerance * rx) break;
      into[x] = branch[t + 1];
      trimmed[x] = 1;
      g.weight[x] = 0;  // the kept nodes do not move
      ++count;
    }
  }
  if (count > 0) contractMerged(g, into);  // a trimmed node passes its vertices along
  return count;
}

int mergeRedundantBranches(SkeletonGraph& g,
                           const std::function<double(const Eigen::Vector3d&)>& radius,
                           double ratio) {
  if (!(ratio > 0)) return 0;
  const int n = static_cast<int>(g.pos.size());
  auto adj = g.adjacency();
  std::vector<int> into(n);
  std::iota(into.begin(), into.end(), 0);
  NodeRadii radiusAt(g, radius);
  std::vector<char> gone(n, 0), in_branch(n, 0);
  struct Branch {
    double reach;
    int junction;
    std::vector<int> nodes;  // leaf first, the junction's neighbour last
  };
  int merged = 0;
  std::vector<std::pair<int, int>> live;
  for (;;) {
    live.clear();
    for (int a = 0; a < n; ++a)
      for (int b : adj[a])
        if (a < b) live.emplace_back(a, b);
    // The redundant leaf branch reaching least, checked from its tip (where a branch that is not
    // redundant fails at once) towards its junction.
    Branch best{std::numeric_limits<double>::infinity(), -1, {}};
    for (int leaf = 0; leaf < n; ++leaf) {
      if (gone[leaf] || adj[leaf].size() != 1) continue;
      Branch b{0.0, -1, {leaf}};
      int prev = leaf, cur = adj[leaf][0];
      while (adj[cur].size() == 2) {
        b.nodes.push_back(cur);
        const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
        prev = cur;
        cur = next;
      }
      if (adj[cur].size() < 3) continue;  // a path (or a leaf's twin end): never cut
      b.junction = cur;
      for (int x : b.nodes) in_branch[x] = 1;
      bool redundant = true;
      for (int x : b.nodes) {
        const double limit = ratio * radiusAt(x);
        bool covered = false;
        for (const auto& [u, v] : live)
          if (!in_branch[u] && !in_branch[v] &&
              (closestPointOnSegment(g.pos[x], g.pos[u], g.pos[v]) - g.pos[x]).norm() <= limit) {
            covered = true;
            break;
          }
        if (!covered) {
          redundant = false;
          break;
        }
      }
      for (int x : b.nodes) in_branch[x] = 0;
      if (!redundant) continue;
      for (int x : b.nodes)
        b.reach = std::max(b.reach, (g.pos[x] - g.pos[b.junction]).norm() + radiusAt(x));
      if (b.reach < best.reach) best = std::move(b);
    }
    if (best.junction < 0) break;
    for (int x : best.nodes) {
      into[x] = best.junction;
      g.weight[x] = 0;  // the junction does not move
      gone[x] = 1;
      adj[x].clear();
    }
    auto& list = adj[best.junction];
    list.erase(std::find(list.begin(), list.end(), best.nodes.back()));
    ++merged;
  }
  if (merged > 0) contractMerged(g, into);
  return merged;
}

SurfaceDistance::SurfaceDistance(const Surface& surface) : surface_(surface) {
  // The surface's PointNormal cloud: x y z lead each point, 8 floats apart.
  const auto& cloud = *surface.cloud();
  if (cloud.empty()) return;
  tree_ = std::make_shared<KdTree3f>(&cloud[0].x, cloud.size(),
                                     sizeof(pcl::PointNormal) / sizeof(float));
}

double SurfaceDistance::operator()(const Eigen::Vector3d& p) const {
  int nn[8];
  float d2[8];
  const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
  if (!tree_) return std::numeric_limits<double>::infinity();
  const int found = tree_->knn(q, 8, nn, d2);
  double best = std::numeric_limits<double>::infinity();
  const MeshAdjacency& adjacency = surface_.adjacency();
  const auto& V = surface_.vertices();
  for (int j = 0; j < found; ++j) {
    const int v = nn[j];
    for (int k = adjacency.face_offsets[v]; k < adjacency.face_offsets[v + 1]; ++k) {
      const Face& F = surface_.faces()[adjacency.vertex_faces[k]];
      best = std::min(best, (closestPointOnTriangle(p, V[F[0]], V[F[1]], V[F[2]]) - p).norm());
    }
  }
  return best;
}

bool insideClosedMesh(const Eigen::Vector3d& p, const TriangleMesh& surface) {
  double omega = 0;  // solid angle sum (Van Oosterom & Strackee)
  for (const Face& F : surface.faces) {
    const Eigen::Vector3d a = surface.vertices[F[0]] - p, b = surface.vertices[F[1]] - p,
                          c = surface.vertices[F[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    omega += 2 * std::atan2(num, den);
  }
  return omega / (4 * kPi) > 0.5;
}

void CurveSkeletonGraph::extract(const TriangleMesh& collapsed, CurveSkeleton& out) {
  if (!surface_) throw Error("CurveSkeletonGraph: no surface");
  const Surface& surface = *surface_;
  if (collapsed.vertices.size() != surface.numVertices() ||
      collapsed.faces.size() != surface.numFaces())
    throw Error("CurveSkeletonGraph: the collapsed mesh does not have the surface's connectivity");
  if (!(params_.node_spacing > 0)) throw Error("CurveSkeletonGraph: node spacing must be > 0");
  stats_ = CurveSkeletonGraphStats();
  const double diag = surface.diagonal();
  const SurfaceDistance distance(surface);
  SkeletonGraph g = collapseFaces(collapsed, &stats_.collapsed_edges);
  const MeshStatistics topo = computeStatistics(surface.mesh());
  if (topo.genus >= 0) stats_.spurious_cycles_removed = removeSpuriousCycles(g, topo.genus);
  stats_.branches_pruned =
      pruneBranches(g, params_.min_branch_length * diag, [&](const Eigen::Vector3d& junction) {
        return params_.branch_radius_factor > 0 ? params_.branch_radius_factor * distance(junction)
                                                : 0.0;
      });
  stats_.bursts_pruned = capJunctionDegree(g, params_.max_junction_degree, distance);
  stats_.nodes_before_resampling = g.pos.size();
  SkeletonGraph r = resampleBranches(g, params_.node_spacing * diag);
  stats_.tip_nodes_trimmed = trimNonMaximalTips(r, distance, params_.tip_containment);
  stats_.redundant_branches = mergeRedundantBranches(r, distance, params_.branch_overlap);
  out.nodes = r.pos;
  out.edges = r.edges;
  out.vertex_to_node = r.vertex_node;
  out.radius.resize(out.nodes.size());
  for (std::size_t i = 0; i < out.nodes.size(); ++i) out.radius[i] = distance(out.nodes[i]);
}

}  // namespace medskel
