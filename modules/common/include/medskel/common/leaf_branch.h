#pragma once
#include <vector>

namespace medskel {

/** The walk from a leaf of an undirected graph along its nodes of degree 2: the branch that a
 *  pruning or trimming step weighs (the graph's leaf pruning, the cloud path's stub pruning
 *  and its cut ends). `adj`: adjacency lists, adj[leaf] of size 1. `pos(node)`: the node's
 *  position (an Eigen vector). `go_on(node, arc)` is asked before each degree-2 node is
 *  passed, with the arc length from the leaf to that node, and ends the walk when false.
 *  Fills `branch` with the leaf and the nodes passed, in order, and returns the node where the
 *  walk stopped (a junction, the far end of a bare path, or the node go_on refused), with
 *  *before the node before it and *length the arc length from the leaf to it (both optional). */
template <class Position, class GoOn>
int walkLeafBranch(const std::vector<std::vector<int>>& adj, const Position& pos, int leaf,
                   std::vector<int>& branch, int* before, double* length, GoOn&& go_on) {
  branch.assign(1, leaf);
  int prev = leaf, cur = adj[leaf][0];
  double arc = (pos(leaf) - pos(cur)).norm();
  while (adj[cur].size() == 2 && go_on(cur, arc)) {
    branch.push_back(cur);
    const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
    arc += (pos(cur) - pos(next)).norm();
    prev = cur;
    cur = next;
  }
  if (before) *before = prev;
  if (length) *length = arc;
  return cur;
}

/** walkLeafBranch() to the first node whose degree is not 2. */
template <class Position>
int walkLeafBranch(const std::vector<std::vector<int>>& adj, const Position& pos, int leaf,
                   std::vector<int>& branch, int* before = nullptr, double* length = nullptr) {
  return walkLeafBranch(adj, pos, leaf, branch, before, length, [](int, double) { return true; });
}

}  // namespace medskel
