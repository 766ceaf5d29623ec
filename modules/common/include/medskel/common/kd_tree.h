#pragma once
#include <cstddef>
#include <memory>
#include <vector>

namespace medskel {

/** A FLANN kd-tree (single index, exact) over 3D float points, queried without the per-query
 *  overhead of pcl::search::KdTree (a vector copy of the query and an OpenMP region inside
 *  FLANN's knnSearch for every query). All queries are const and safe from several threads.
 *  Distances are squared Euclidean, in float. */
class KdTree3f {
 public:
  /** Points at xyz, xyz + stride, ... (stride in floats, >= 3); the tree keeps its own copy.
   *  Points with a non-finite coordinate are left out (never returned); indices stay the
   *  caller's. Throws medskel::Error when no point is finite. */
  KdTree3f(const float* xyz, std::size_t count, std::size_t stride_floats = 3, int leaf_size = 10);
  ~KdTree3f();
  KdTree3f(const KdTree3f&) = delete;
  KdTree3f& operator=(const KdTree3f&) = delete;

  /** Number of (finite) points in the tree. */
  std::size_t size() const { return count_; }

  /** Nearest point to q with squared distance < bound2 (default: any), skipping index `skip`;
   *  -1 when there is none. */
  int nearest(const float* q, float* d2 = nullptr, int skip = -1, float bound2 = 3.0e38f) const;

  /** Nearest point to q with squared distance < bound2, skipping index `skip` and every point
   *  within squared distance apart2 of `from` (compared in double: duplicates of a sample);
   *  -1 when there is none. The first such point of knn()'s order, without its k - 1 others. */
  int nearestApart(const float* q, int skip, const float* from, double apart2, float bound2,
                   float* d2 = nullptr) const;

  /** nearestApart(), and in the same search every point it would skip neither as `skip` nor as
   *  a duplicate of `from` with squared distance < outer2: their coordinates in `xyz` (3
   *  floats each) and their indices in `ids` (both grown to room for `cap`, never shrunk), in
   *  the search's order, those closer than collect2 (>= bound2) from the front (their number in
   *  *collected), the others (up to outer2 >= collect2) from the back (slots cap - 1, cap - 2,
   *  ...; their number in *outer), unless more than `cap` are in all (then the search goes on
   *  as nearestApart() and both counts are -1).
   *  What a later nearestApart() whose ball lies inside this one would return, a scan of the
   *  collected points with the same float distance returns too (up to ties of equal float
   *  distance, met in another order). */
  int nearestApartCollect(const float* q, int skip, const float* from, double apart2, float bound2,
                          float collect2, float outer2, int cap, std::vector<float>& xyz,
                          std::vector<int>& ids, int* collected, int* outer,
                          float* d2 = nullptr) const;

  /** Every point within float distance^2 r2 of q (as radius() finds them), their coordinates
   *  and indices into xyz and ids (resized to room for cap points); the count, or -1 when
   *  there are more than cap (the search then stops early). */
  int collect(const float* q, float r2, int cap, std::vector<float>& xyz,
              std::vector<int>& ids) const;

  /** The squared float distance the tree compares (FLANN's L2, summed in this order). */
  static float distance2(const float* a, const float* b) {
    float s = 0.0f;
    for (int d = 0; d < 3; ++d) {
      const float e = a[d] - b[d];
      s += e * e;
    }
    return s;
  }

  /** The k nearest points in increasing distance; returns how many were found (<= k). */
  int knn(const float* q, int k, int* indices, float* d2) const;

  /** All points with squared distance <= r2, unsorted. */
  void radius(const float* q, float r2, std::vector<int>& indices, std::vector<float>& d2) const;

  /** Among the points within squared distance ball_r2 of ball_centre (other than `skip`), the
   *  one farthest from `from` and farther than sqrt(*far2); updates *far2, -1 if none. Exact: it
   *  searches around the reflection a = 2 centre - from, since |x - from|^2 = 2 |x - centre|^2 +
   *  2 |from - centre|^2 - |x - a|^2, so it is fast when a good candidate is already known.
   *  Distances from `from` are compared in double. */
  int farthestInBall(const float* from, const float* ball_centre, float ball_r2, int skip,
                     double* far2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::size_t count_ = 0;
};

}  // namespace medskel
