#pragma once
#include <numeric>
#include <utility>
#include <vector>

namespace medskel {

/** Root of x in the union-find forest `parent` (parent[r] == r at a root), halving the path on
 *  the way: every visited node is pointed at its grandparent. */
inline int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

/** Connected components of the graph with nodes 0..n-1 and these undirected edges. */
inline int countComponents(int n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  int c = n;
  for (const auto& e : edges) {
    const int a = findRoot(parent, e.first), b = findRoot(parent, e.second);
    if (a != b) {
      parent[a] = b;
      --c;
    }
  }
  return c;
}

}  // namespace medskel
