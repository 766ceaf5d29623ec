#pragma once
#include <vector>

namespace medskel {

/** Root of x in the union-find forest `parent` (parent[r] == r at a root), halving the path on
 *  the way: every visited node is pointed at its grandparent. */
inline int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace medskel
