#pragma once
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace medskel {

/** A 4-ary min-heap on a std::vector, ordered by T's operator<. Half as deep as a binary heap
 *  and with a node's four children side by side, so a pop costs fewer cache misses on the large
 *  queues of the fast marches and the edge collapse. For keys that are totally ordered (ties
 *  broken inside T) the pops come in the same order as from any other priority queue. */
template <typename T>
void quaternaryHeapPush(std::vector<T>& h, T item) {
  std::size_t i = h.size();
  h.push_back(std::move(item));
  while (i > 0) {
    const std::size_t parent = (i - 1) / 4;
    if (!(h[i] < h[parent])) break;
    std::swap(h[i], h[parent]);
    i = parent;
  }
}

/** Removes and returns the smallest item; the heap must not be empty. */
template <typename T>
T quaternaryHeapPop(std::vector<T>& h) {
  T top = std::move(h.front());
  h.front() = std::move(h.back());
  h.pop_back();
  const std::size_t n = h.size();
  std::size_t i = 0;
  for (;;) {
    const std::size_t first = 4 * i + 1;
    if (first >= n) break;
    std::size_t best = first;
    const std::size_t last = std::min(first + 4, n);
    for (std::size_t c = first + 1; c < last; ++c)
      if (h[c] < h[best]) best = c;
    if (!(h[best] < h[i])) break;
    std::swap(h[i], h[best]);
    i = best;
  }
  return top;
}

}  // namespace medskel
