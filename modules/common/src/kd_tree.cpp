#include "medskel/common/kd_tree.h"

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/matrix.h>
#include <flann/util/result_set.h>

#include <algorithm>
#include <cmath>

#include "medskel/common/error.h"

namespace medskel {

namespace {

using Index = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;

struct NearestSet final : flann::ResultSet<float> {
  explicit NearestSet(float bound, int skip_index) : best(bound), skip(skip_index) {}
  bool full() const override { return true; }
  void addPoint(float dist, std::size_t index) override {
    if (dist < best && static_cast<int>(index) != skip) {
      best = dist;
      found = static_cast<int>(index);
    }
  }
  float worstDist() const override { return best; }
  float best;
  int skip;
  int found = -1;
};

// Squared distance of two float points, in double (what the callers compare exactly).
double squaredDistance(const float* x, const float* y) {
  double s = 0;
  for (int d = 0; d < 3; ++d) {
    const double e = static_cast<double>(x[d]) - static_cast<double>(y[d]);
    s += e * e;
  }
  return s;
}

struct NearestApartSet final : flann::ResultSet<float> {
  NearestApartSet(const float* pts, const float* from, double apart2, float bound, int skip_index)
      : pts(pts), from(from), apart2(apart2), best(bound), skip(skip_index) {}
  bool full() const override { return true; }
  void addPoint(float dist, std::size_t index) override {
    if (!(dist < best) || static_cast<int>(index) == skip) return;
    if (squaredDistance(pts + 3 * index, from) <= apart2) return;
    best = dist;
    found = static_cast<int>(index);
  }
  float worstDist() const override { return best; }
  const float* pts;
  const float* from;
  double apart2;
  float best;
  int skip;
  int found = -1;
};

// NearestApartSet that also keeps every point it would consider within `collect` (>= bound) from
// the front and those within `outer` (>= collect) from the back of the caller's arrays of room
// for cap points, until there are more than cap.
struct CollectApartSet final : flann::ResultSet<float> {
  CollectApartSet(const float* pts, const float* from, double apart2, float bound, float collect,
                  float outer, int skip_index, int cap, float* xyz, int* ids)
      : pts(pts),
        from(from),
        apart2(apart2),
        best(bound),
        collect(collect),
        outer(outer),
        skip(skip_index),
        cap(cap),
        xyz(xyz),
        ids(ids) {}
  bool full() const override { return true; }
  void addPoint(float dist, std::size_t index) override {
    if (static_cast<int>(index) == skip || (overflow && !(dist < best))) return;
    const float* x = pts + 3 * index;
    if (squaredDistance(x, from) <= apart2) return;
    if (!overflow) {
      if (count + outer_count == cap) {
        overflow = true;
      } else {
        const int k = dist < collect ? count++ : cap - 1 - outer_count++;
        xyz[3 * k] = x[0];
        xyz[3 * k + 1] = x[1];
        xyz[3 * k + 2] = x[2];
        ids[k] = static_cast<int>(index);
      }
    }
    if (dist < best) {
      best = dist;
      found = static_cast<int>(index);
    }
  }
  float worstDist() const override { return overflow ? best : outer; }
  const float* pts;
  const float* from;
  double apart2;
  float best, collect, outer;
  int skip, cap;
  float* xyz;
  int* ids;
  int count = 0, outer_count = 0;
  bool overflow = false;
  int found = -1;
};

struct KnnSet final : flann::ResultSet<float> {
  KnnSet(int k, int* idx, float* d) : k(k), idx(idx), d(d) {}
  bool full() const override { return count == k; }
  void addPoint(float dist, std::size_t index) override {
    if (count == k && dist >= d[k - 1]) return;
    int j = count < k ? count++ : k - 1;
    while (j > 0 && d[j - 1] > dist) {
      d[j] = d[j - 1];
      idx[j] = idx[j - 1];
      --j;
    }
    d[j] = dist;
    idx[j] = static_cast<int>(index);
  }
  float worstDist() const override { return count == k ? d[k - 1] : 3.0e38f; }
  int k, count = 0;
  int* idx;
  float* d;
};

struct RadiusSet final : flann::ResultSet<float> {
  RadiusSet(float r2, std::vector<int>& idx, std::vector<float>& d) : r2(r2), idx(idx), d(d) {}
  bool full() const override { return true; }
  void addPoint(float dist, std::size_t index) override {
    if (dist <= r2) {
      idx.push_back(static_cast<int>(index));
      d.push_back(dist);
    }
  }
  // FLANN keeps points strictly below the worst distance: just above r2 keeps dist == r2.
  float worstDist() const override { return std::nextafter(r2, 3.0e38f); }
  float r2;
  std::vector<int>& idx;
  std::vector<float>& d;
};

// RadiusSet into caller arrays of room for cap points, with their coordinates; past cap it
// stops the search (worst distance 0).
struct CollectSet final : flann::ResultSet<float> {
  CollectSet(const float* pts, float r2, int cap, float* xyz, int* ids)
      : pts(pts), r2(r2), cap(cap), xyz(xyz), ids(ids) {}
  bool full() const override { return true; }
  void addPoint(float dist, std::size_t index) override {
    if (overflow || !(dist <= r2)) return;
    if (count == cap) {
      overflow = true;
      return;
    }
    const float* x = pts + 3 * index;
    xyz[3 * count] = x[0];
    xyz[3 * count + 1] = x[1];
    xyz[3 * count + 2] = x[2];
    ids[count++] = static_cast<int>(index);
  }
  float worstDist() const override { return overflow ? 0.0f : std::nextafter(r2, 3.0e38f); }
  const float* pts;
  float r2;
  int cap;
  float* xyz;
  int* ids;
  int count = 0;
  bool overflow = false;
};

struct FarthestInBallSet final : flann::ResultSet<float> {
  FarthestInBallSet(const float* pts, const float* from, const float* c, float r2, float from_c2,
                    int skip, double far2)
      : pts(pts),
        from(from),
        c(c),
        r2(r2),
        skip(skip),
        far2(far2),
        sum(2.0f * r2 + 2.0f * from_c2),
        slack(1e-4f * (r2 + from_c2)) {
    update();
  }
  bool full() const override { return true; }
  void addPoint(float, std::size_t index) override {
    if (static_cast<int>(index) == skip) return;
    const float* x = pts + 3 * index;
    const float cx = x[0] - c[0], cy = x[1] - c[1], cz = x[2] - c[2];
    if (cx * cx + cy * cy + cz * cz > r2) return;
    const double d2 = squaredDistance(x, from);
    if (d2 > far2) {
      far2 = d2;
      found = static_cast<int>(index);
      update();
    }
  }
  void update() { worst = std::max(0.0f, sum - static_cast<float>(far2)) + slack; }
  float worstDist() const override { return worst; }
  const float *pts, *from, *c;
  float r2;
  int skip;
  double far2;
  float sum, slack, worst = 0.0f;
  int found = -1;
};

}  // namespace

struct KdTree3f::Impl {
  std::vector<float> points;  // packed xyz of the finite points
  std::vector<int> ids;       // their indices in the caller's array; empty = identity
  std::unique_ptr<Index> index;
  flann::SearchParams params{-1, 0.0f, false};
  int id(int local) const { return local < 0 || ids.empty() ? local : ids[local]; }
  int local(int id) const {  // the tree's index of a caller's index (-1 if left out)
    if (id < 0 || ids.empty()) return id;
    const auto it = std::lower_bound(ids.begin(), ids.end(), id);
    return it != ids.end() && *it == id ? static_cast<int>(it - ids.begin()) : -1;
  }
};

KdTree3f::KdTree3f(const float* xyz, std::size_t count, std::size_t stride_floats, int leaf_size)
    : impl_(std::make_unique<Impl>()) {
  if (count == 0) throw Error("KdTree3f: no points");
  if (stride_floats < 3) throw Error("KdTree3f: stride below 3 floats");
  impl_->points.reserve(3 * count);
  for (std::size_t i = 0; i < count; ++i) {
    const float* x = xyz + i * stride_floats;
    if (std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2])) {
      impl_->points.insert(impl_->points.end(), x, x + 3);
      impl_->ids.push_back(static_cast<int>(i));
    }
  }
  count_ = impl_->ids.size();
  if (count_ == 0) throw Error("KdTree3f: no finite point");
  if (count_ == count) impl_->ids.clear();
  flann::Matrix<float> data(impl_->points.data(), count_, 3);
  impl_->index = std::make_unique<Index>(data, flann::KDTreeSingleIndexParams(leaf_size, true));
  impl_->index->buildIndex();
}

KdTree3f::~KdTree3f() = default;

int KdTree3f::nearest(const float* q, float* d2, int skip, float bound2) const {
  NearestSet rs(bound2, skip >= 0 ? impl_->local(skip) : -1);
  impl_->index->findNeighbors(rs, q, impl_->params);
  if (d2) *d2 = rs.best;
  return impl_->id(rs.found);
}

int KdTree3f::nearestApart(const float* q, int skip, const float* from, double apart2, float bound2,
                           float* d2) const {
  NearestApartSet rs(impl_->points.data(), from, apart2, bound2,
                     skip >= 0 ? impl_->local(skip) : -1);
  impl_->index->findNeighbors(rs, q, impl_->params);
  if (d2) *d2 = rs.best;
  return impl_->id(rs.found);
}

int KdTree3f::nearestApartCollect(const float* q, int skip, const float* from, double apart2,
                                  float bound2, float collect2, float outer2, int cap,
                                  std::vector<float>& xyz, std::vector<int>& ids, int* collected,
                                  int* outer, float* d2) const {
  cap = std::max(cap, 0);
  if (static_cast<int>(ids.size()) < cap) {
    xyz.resize(3 * static_cast<std::size_t>(cap));
    ids.resize(cap);
  }
  collect2 = std::max(bound2, collect2);
  CollectApartSet rs(impl_->points.data(), from, apart2, bound2, collect2,
                     std::max(collect2, outer2), skip >= 0 ? impl_->local(skip) : -1, cap,
                     xyz.data(), ids.data());
  impl_->index->findNeighbors(rs, q, impl_->params);
  *collected = rs.overflow ? -1 : rs.count;
  *outer = rs.overflow ? -1 : rs.outer_count;
  for (int k = 0; k < *collected; ++k) ids[k] = impl_->id(ids[k]);
  for (int k = cap - *outer; k<cap&& * outer> 0; ++k) ids[k] = impl_->id(ids[k]);
  if (d2) *d2 = rs.best;
  return impl_->id(rs.found);
}

int KdTree3f::collect(const float* q, float r2, int cap, std::vector<float>& xyz,
                      std::vector<int>& ids) const {
  cap = std::max(cap, 0);
  if (static_cast<int>(ids.size()) < cap) {
    xyz.resize(3 * static_cast<std::size_t>(cap));
    ids.resize(cap);
  }
  CollectSet rs(impl_->points.data(), r2, cap, xyz.data(), ids.data());
  impl_->index->findNeighbors(rs, q, impl_->params);
  if (rs.overflow) return -1;
  for (int k = 0; k < rs.count; ++k) ids[k] = impl_->id(ids[k]);
  return rs.count;
}

int KdTree3f::knn(const float* q, int k, int* indices, float* d2) const {
  if (k <= 0) return 0;
  KnnSet rs(k, indices, d2);
  impl_->index->findNeighbors(rs, q, impl_->params);
  for (int j = 0; j < rs.count; ++j) indices[j] = impl_->id(indices[j]);
  return rs.count;
}

void KdTree3f::radius(const float* q, float r2, std::vector<int>& indices,
                      std::vector<float>& d2) const {
  indices.clear();
  d2.clear();
  RadiusSet rs(r2, indices, d2);
  impl_->index->findNeighbors(rs, q, impl_->params);
  for (auto& j : indices) j = impl_->id(j);
}

int KdTree3f::farthestInBall(const float* from, const float* ball_centre, float ball_r2, int skip,
                             double* far2) const {
  float a[3], from_c2 = 0.0f;
  for (int d = 0; d < 3; ++d) {
    a[d] = 2.0f * ball_centre[d] - from[d];
    from_c2 += (from[d] - ball_centre[d]) * (from[d] - ball_centre[d]);
  }
  FarthestInBallSet rs(impl_->points.data(), from, ball_centre, ball_r2, from_c2,
                       skip >= 0 ? impl_->local(skip) : -1, *far2);
  impl_->index->findNeighbors(rs, a, impl_->params);
  *far2 = rs.far2;
  return impl_->id(rs.found);
}

}  // namespace medskel
