#pragma once
#include <omp.h>
#include <pcl/search/search.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/common/triangle_mesh.h"
#include "medskel/medial/shrinking_ball.h"
#include "medskel/medial/shrinking_ball_medial_axis.h"

namespace medskel {

template <typename PointNT>
bool ShrinkingBallMedialAxis<PointNT>::initCompute() {
  if (!input_ || input_->empty()) throw Error("ShrinkingBallMedialAxis: the input cloud is empty");
  if (!pcl::PCLBase<PointNT>::initCompute())
    throw Error("ShrinkingBallMedialAxis: invalid input cloud or indices");
  if (params_.max_iterations < 1)
    throw Error("ShrinkingBallMedialAxis: max iterations must be >= 1, got " +
                std::to_string(params_.max_iterations));
  tree_.reset();
  if (search_)
    search_->setInputCloud(input_);
  else
    tree_ = std::make_shared<KdTree3f>(&(*input_)[0].x, input_->size(),
                                       sizeof(PointNT) / sizeof(float), 16);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : *input_)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      lo = lo.cwiseMin(p.getVector3fMap());
      hi = hi.cwiseMax(p.getVector3fMap());
    }
  scale_ = (hi - lo).cast<double>().norm();
  if (!(scale_ > 0.0)) throw Error("ShrinkingBallMedialAxis: the input has no extent");
  effective_initial_radius_ = params_.initial_radius > 0.0 ? params_.initial_radius : scale_;
  // The triangles (checked: three corners inside the cloud), for exact ball-triangle queries;
  // a cloud with no finite coordinate there keeps NaN corners, which no query returns.
  triangles_.reset();
  if (polygons_ || (surface_faces_ && surface_)) {
    const std::size_t nv = input_->size();
    std::vector<Face> faces;
    if (polygons_) {
      faces.resize(polygons_->size());
      for (std::size_t f = 0; f < faces.size(); ++f) {
        const auto& poly = (*polygons_)[f];
        if (poly.vertices.size() != 3)
          throw Error("ShrinkingBallMedialAxis: polygons must be triangles");
        for (int k = 0; k < 3; ++k) {
          if (static_cast<std::size_t>(poly.vertices[k]) >= nv)
            throw Error("ShrinkingBallMedialAxis: a polygon references a point outside the cloud");
          faces[f][k] = static_cast<int>(poly.vertices[k]);
        }
      }
    } else {
      if (surface_->numVertices() != nv)
        throw Error("ShrinkingBallMedialAxis: the input cloud is not the surface's");
      faces = surface_->faces();  // checked by the Surface
    }
    std::vector<Eigen::Vector3d> at(nv);
    for (std::size_t v = 0; v < nv; ++v)
      at[v] = Eigen::Vector3d((*input_)[v].x, (*input_)[v].y, (*input_)[v].z);
    triangles_ = std::make_shared<TriangleSizeClasses>(std::move(at), std::move(faces));
  }
  return true;
}

template <typename PointNT>
void ShrinkingBallMedialAxis<PointNT>::compute(PointCloudOut& output) {
  initCompute();
  output.clear();
  output.resize(indices_->size());
  output.width = static_cast<std::uint32_t>(indices_->size());
  output.height = 1;
  output.header = input_->header;
  computeImpl(output);
  this->deinitCompute();
}

template <typename PointNT>
int ShrinkingBallMedialAxis<PointNT>::farthestContact(int i, const Eigen::Vector3d& p,
                                                      const Eigen::Vector3d& c,
                                                      const MedialPoint& result, double shell_r,
                                                      int q_idx, Workspace& ws) const {
  pcl::Indices& shell = ws.shell;
  std::vector<float>& shell_d2 = ws.shell_d2;
  PointNT& query = ws.query;
  // f2 = the sample farthest from p within (1 + tolerance) r of the centre (exact either way). A
  // tube's ball touches a whole circle: there the sample nearest to the antipode 2c - p is a
  // contact, and a search around the antipode visits a few samples instead of the circle;
  // elsewhere the contacts are few and a radius search is cheap.
  const auto& cloud = *input_;
  const auto pointAt = [&](int idx) {
    return Eigen::Vector3d(cloud[idx].x, cloud[idx].y, cloud[idx].z);
  };
  int f2 = q_idx;
  double far2 = (pointAt(q_idx) - p).squaredNorm();
  const float cf[3] = {result.x, result.y, result.z};
  if (tree_) {
    const float pf[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z())};
    const Eigen::Vector3d a = 2.0 * c - p;
    const float af[3] = {static_cast<float>(a.x()), static_cast<float>(a.y()),
                         static_cast<float>(a.z())};
    const int xa = tree_->nearest(af, nullptr, i);
    if (xa >= 0 && (pointAt(xa) - c).norm() <= shell_r) {
      const double d2 = (pointAt(xa) - p).squaredNorm();
      if (d2 > far2) {
        far2 = d2;
        f2 = xa;
      }
      double far2d = far2;
      const int f = tree_->farthestInBall(pf, cf, static_cast<float>(shell_r * shell_r), i, &far2d);
      if (f >= 0 && (pointAt(f) - p).squaredNorm() > far2) f2 = f;
      ws.outer_wanted = false;
      return f2;
    }
    ws.outer_wanted = true;
    // The samples this ball's steps collected hold the shell: the farthest of them, unless two
    // tie (the radius search's order would pick one).
    const bool in_shared =
        ws.shared_count >= 0 &&
        (c - ws.shared_c).norm() + shell_r + floatMargin(c, shell_r) <= ws.shared_reach;
    if (in_shared ||
        (ws.inside_count >= 0 &&
         (c - ws.inside_c).norm() + shell_r + floatMargin(c, shell_r) <= ws.outer_reach)) {
      const float r2 = static_cast<float>(shell_r * shell_r);
      int best = f2;
      double best2 = far2;
      bool tie = false;
      const auto consider = [&](const float* x, int j) {
        if (KdTree3f::distance2(cf, x) > r2) return;
        const double d2 = (pointAt(j) - p).squaredNorm();
        if (d2 > best2) {
          best2 = d2;
          best = j;
          tie = false;
        } else if (d2 == best2 && j != best) {
          tie = true;
        }
      };
      if (in_shared) {
        const int within =
            sharedWithin(ws, (c - ws.shared_c).norm() + shell_r + 2 * floatMargin(c, shell_r));
        for (int k = 0; k < within; ++k)
          if (ws.shared_ids[k] != i) consider(&ws.shared_xyz[3 * k], ws.shared_ids[k]);
      } else {
        for (int k = 0; k < ws.inside_count; ++k) consider(&ws.inside_xyz[3 * k], ws.inside_ids[k]);
        const int cap = collectCap();
        for (int k = cap - ws.inside_outer; k < cap; ++k)
          consider(&ws.inside_xyz[3 * k], ws.inside_ids[k]);
      }
      if (!tie || best2 == far2) {
        ++ws.shell_scans;
        return best;
      }
    }
    tree_->radius(cf, static_cast<float>(shell_r * shell_r), shell, shell_d2);
  } else {
    query.x = result.x;
    query.y = result.y;
    query.z = result.z;
    search_->radiusSearch(query, shell_r, shell, shell_d2);
  }
  for (const auto j : shell) {
    const double d2 = (pointAt(j) - p).squaredNorm();
    if (j != i && d2 > far2) {
      far2 = d2;
      f2 = j;
    }
  }
  return f2;
}

template <typename PointNT>
int ShrinkingBallMedialAxis<PointNT>::knnAt(const Eigen::Vector3d& x, int k, pcl::Indices& idx,
                                            std::vector<float>& d2, PointNT& query) const {
  idx.resize(k);
  d2.resize(k);
  if (tree_) {
    const float qf[3] = {static_cast<float>(x.x()), static_cast<float>(x.y()),
                         static_cast<float>(x.z())};
    return tree_->knn(qf, k, idx.data(), d2.data());
  }
  query.x = static_cast<float>(x.x());
  query.y = static_cast<float>(x.y());
  query.z = static_cast<float>(x.z());
  return search_->nearestKSearch(query, k, idx, d2);
}

template <typename PointNT>
void ShrinkingBallMedialAxis<PointNT>::sortShared(Workspace& ws, const float* cf, double reach) {
  const int n = ws.shared_count;
  ws.sort_xyz.resize(ws.shared_xyz.size());
  ws.sort_ids.resize(ws.shared_ids.size());
  ws.sort_shell.resize(ws.shared_ids.size());
  ws.sort_dist.resize(ws.shared_ids.size());
  double lo = reach;
  for (int j = 0; j < n; ++j) {
    ws.sort_dist[j] =
        std::sqrt(static_cast<double>(KdTree3f::distance2(cf, &ws.shared_xyz[3 * j])));
    lo = std::min(lo, ws.sort_dist[j]);
  }
  ws.shared_lo = lo;
  ws.shared_width = std::max(reach - lo, 1e-300) / Workspace::kShells;
  int* start = ws.shared_shell;
  std::fill(start, start + Workspace::kShells + 1, 0);
  for (int j = 0; j < n; ++j) {
    const int k = std::min(Workspace::kShells - 1,
                           std::max(0, static_cast<int>((ws.sort_dist[j] - lo) / ws.shared_width)));
    ws.sort_shell[j] = k;
    ++start[k + 1];
  }
  for (int k = 0; k < Workspace::kShells; ++k) start[k + 1] += start[k];
  int cursor[Workspace::kShells];
  std::copy(start, start + Workspace::kShells, cursor);
  for (int j = 0; j < n; ++j) {
    const int slot = cursor[ws.sort_shell[j]]++;
    std::copy(&ws.shared_xyz[3 * j], &ws.shared_xyz[3 * j] + 3, &ws.sort_xyz[3 * slot]);
    ws.sort_ids[slot] = ws.shared_ids[j];
  }
  ws.shared_xyz.swap(ws.sort_xyz);
  ws.shared_ids.swap(ws.sort_ids);
}

template <typename PointNT>
int ShrinkingBallMedialAxis<PointNT>::sharedWithin(const Workspace& ws, double limit) {
  // Every sample nearer than `limit` to shared_c (as a float distance, up to its rounding) lies
  // in the shells up to limit's, and one more for the shells' own rounding.
  const double k = std::floor((limit - ws.shared_lo) / ws.shared_width) + 1;
  if (!(k < Workspace::kShells)) return ws.shared_count;
  return k < 0 ? 0 : ws.shared_shell[static_cast<int>(k) + 1];
}

template <typename PointNT>
typename ShrinkingBallMedialAxis<PointNT>::Ball
ShrinkingBallMedialAxis<PointNT>::shrinkAgainstSamples(int i, const Eigen::Vector3d& p,
                                                       const Eigen::Vector3d& nrm, double hint,
                                                       bool warm_ok, Workspace& ws) const {
  const auto& cloud = *input_;
  const auto point = [&](int idx) {
    return Eigen::Vector3d(cloud[idx].x, cloud[idx].y, cloud[idx].z);
  };
  const double tol = tolerance();
  const double coincident2 = (1e-9 * scale_) * (1e-9 * scale_);
  // Warm start: the maximal ball is r* = min over samples q of r(q), whatever the start radius
  // r0 >= r*; a start ball found empty means r0 <= r*, so it grows until it holds a sample. A
  // warm run that meets a denoising rule is redone from the initial radius, so that the rules
  // (which depend on the path of the shrinking) act exactly as without a warm start.
  Ball ball;
  ws.inside_count = -1;
  // With triangles, 8: a closed mesh keeps coincident vertices apart, and they must not hide the
  // nearest other sample (only for a caller's search method; the own tree skips them exactly).
  const int k_query = triangles_ ? 8 : 4;
  const float pf[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z())};
  constexpr double kWarm = 1.5;  // start radius / previous radius
  bool warm =
      warm_ok && params_.warm_start && hint > 0.0 && kWarm * hint < effective_initial_radius_;
  // A query also collects the samples near its ball when that ball is not much larger than the
  // previous point's (or, with no previous point, after the first step): the later steps of
  // the ball, the last one (that visits a tube's whole ring) among them, then scan those.
  constexpr double kCollectRatio = 1.25;
  const int collect_cap = collectCap();
  for (bool again = true; again;) {
    again = false;
    const bool started_warm = warm;
    double r = warm ? kWarm * hint : effective_initial_radius_;
    Eigen::Vector3d c = p - r * nrm;
    ball.contact = -1;
    ball.outcome = kMaxIter;
    int it = 0;
    for (it = 0; it < params_.max_iterations; ++it) {
      // The nearest sample to c other than p and its duplicates. With the stage's own tree, only
      // samples that may lie strictly inside the ball are searched for (the bound is r - tol
      // with room for float rounding; the test below is in double): none found means empty, and
      // a tube's ring at distance r no longer has to be visited for the k - 1 others of a kNN.
      int cand = -1;
      bool far = false;  // no sample within the bound: the ball is empty
      if (tree_) {
        // Inside a certified empty region (and p's own duplicates aside, the certificate's
        // sample outside the ball): the query below would find nothing strictly inside.
        const double inner = r - tol;
        for (int k = 0; k < ws.certificate_count && !far; ++k) {
          const auto& cert = ws.certificates[k];
          far = (c - cert.c).norm() + inner <= cert.radius &&
                ((cert.p - c).norm() >= inner || (cert.p - p).squaredNorm() <= coincident2);
        }
        if (far) {
          ++ws.certified;
        } else {
          const float cf[3] = {static_cast<float>(c.x()), static_cast<float>(c.y()),
                               static_cast<float>(c.z())};
          const double slack = 1e-5 * (r + c.norm() + scale_);
          const double bound = inner + slack;
          const float bound2 = static_cast<float>(bound * bound);
          float d2f = bound2;
          bool searched = false;
          // The nearest of n collected samples (p's duplicates and i left out when `filter`)
          // strictly within bound2, as the tree would find it: into cand and d2f.
          const auto scan = [&](const float* xyz, const int* ids, std::size_t n, bool filter) {
            const auto skip = [&](std::size_t j) {
              if (!filter) return false;
              if (ids[j] == i) return true;
              double s2 = 0;
              for (int d = 0; d < 3; ++d) {
                const double e = static_cast<double>(xyz[3 * j + d]) - static_cast<double>(pf[d]);
                s2 += e * e;
              }
              return s2 <= coincident2;
            };
            float best = bound2;
            int found = -1;
            bool tie = false;
            for (std::size_t j = 0; j < n; ++j) {
              const float d2 = KdTree3f::distance2(cf, &xyz[3 * j]);
              if (d2 > best || (d2 == best && found < 0) || skip(j)) continue;
              if (d2 < best) {
                best = d2;
                found = ids[j];
                tie = false;
              } else {
                tie = true;
              }
            }
            // The tree's pick does not matter when every sample at that distance is outside
            // the ball in double (the proof of an empty ball, where a tube's ring ties).
            bool inside = false;
            for (std::size_t j = 0; tie && !inside && j < n; ++j)
              inside = KdTree3f::distance2(cf, &xyz[3 * j]) == best && !skip(j) &&
                       (c - point(ids[j])).norm() < r - tol;
            if (inside) {
              // The tree decides, searching no farther than the tie: it visits its cells in
              // the same order as with the full bound and keeps the first of the tied samples
              // it meets, as the full search would.
              cand =
                  tree_->nearestApart(cf, i, pf, coincident2, std::nextafter(best, 3.0e38f), &d2f);
              ++ws.tie_queries;
              return;
            }
            cand = found;
            d2f = best;
          };
          if (ws.shared_count >= 0 &&
              (c - ws.shared_c).norm() + bound + floatMargin(c, bound) <= ws.shared_reach) {
            const double limit = (c - ws.shared_c).norm() + bound + 2 * floatMargin(c, bound);
            scan(ws.shared_xyz.data(), ws.shared_ids.data(),
                 static_cast<std::size_t>(sharedWithin(ws, limit)), true);
            searched = true;
            ++ws.shared_scans;
          }
          if (!searched && ws.inside_count >= 0 &&
              (c - ws.inside_c).norm() + bound + floatMargin(c, bound) <= ws.inside_reach) {
            // Every sample the tree would find is among this ball's collected ones.
            scan(ws.inside_xyz.data(), ws.inside_ids.data(),
                 static_cast<std::size_t>(ws.inside_count), false);
            searched = true;
            ++ws.scanned;
          }
          if (!searched && ws.share_room > 0.0 &&
              (hint > 0.0 ? r <= kCollectRatio * hint : it > 0)) {
            // Room around this ball for the balls of the next cross-sections: collect every
            // sample out to a share of the radius beyond it, for this block's later balls (half
            // the room after an overflow; none below a 64th).
            const double reach = bound + slack + ws.share_room * r;
            const int count = tree_->collect(cf, static_cast<float>(reach * reach), sharedCap(),
                                             ws.shared_xyz, ws.shared_ids);
            ws.shared_count = -1;  // an overflowing collection wrote over the buffers too
            if (count < 0) {
              ws.share_room *= 0.5;
              if (ws.share_room < shareRoom() / 64) ws.share_room = 0.0;
            } else {
              ws.shared_count = count;
              ws.shared_c = c;
              ws.shared_reach = reach - floatMargin(c, reach);
              sortShared(ws, cf, reach);
              scan(ws.shared_xyz.data(), ws.shared_ids.data(),
                   static_cast<std::size_t>(sharedWithin(ws, bound + 2 * floatMargin(c, bound))),
                   true);
              searched = true;
              ++ws.shared_scans;
            }
          }
          if (!searched && (hint > 0.0 ? r <= kCollectRatio * hint : it > 0)) {
            // The same query, which also collects the samples of a slightly larger ball, if
            // few: the later steps of this ball then need no search.
            // Out to the contact shell of this ball too, which holds those of the later ones.
            const double collect = bound + slack;
            const double outer =
                params_.contact_tolerance > 0.0 && ws.outer_wanted
                    ? std::max(collect, (1.0 + params_.contact_tolerance) * r + tol + slack)
                    : collect;
            cand = tree_->nearestApartCollect(
                cf, i, pf, coincident2, bound2, static_cast<float>(collect * collect),
                static_cast<float>(outer * outer), collect_cap, ws.inside_xyz, ws.inside_ids,
                &ws.inside_count, &ws.inside_outer, &d2f);
            ws.inside_c = c;
            ws.inside_reach = collect - floatMargin(c, collect);
            ws.outer_reach = outer - floatMargin(c, outer);
          } else if (!searched) {
            cand = tree_->nearestApart(cf, i, pf, coincident2, bound2, &d2f);
          }
          far = cand < 0;
          // What the query proved: every other sample at least this far (a float distance
          // near r is within 6e-8 |c| + 1.5e-7 r of the true one: the query point's rounding,
          // then about 3e-7 relative on the squared sum).
          const double proved =
              (far ? bound : std::sqrt(static_cast<double>(d2f))) - 3e-7 * (c.norm() + bound);
          if (proved >= inner) {
            ws.certificates[ws.certificate_next] = {c, p, proved};
            ws.certificate_next = (ws.certificate_next + 1) % Workspace::kCertificates;
            ws.certificate_count = std::min(ws.certificate_count + 1, Workspace::kCertificates);
          }
        }
      } else {
        const int found = knnAt(c, k_query, ws.nn, ws.nn_d2, ws.query);
        for (int j = 0; j < found; ++j)
          if (ws.nn[j] != i && (point(ws.nn[j]) - p).squaredNorm() > coincident2) {
            cand = ws.nn[j];
            break;
          }
      }
      if (cand < 0 && !far) {
        ball.outcome = kNeverShrank;
        break;
      }
      const Eigen::Vector3d q = far ? Eigen::Vector3d::Zero() : point(cand);
      const bool empty = far || (c - q).norm() >= r - tol;  // no sample strictly inside
      if (warm && ball.contact < 0 && empty) {              // empty start ball: grow it
        r = std::min(effective_initial_radius_, 4.0 * r);
        warm = r < effective_initial_radius_;
        c = p - r * nrm;
        --it;
        continue;
      }
      if (empty) {  // maximal
        ball.outcome = ball.contact >= 0 ? kValid : kNeverShrank;
        break;
      }
      const double r_next = shrinkingBallRadius(p, nrm, q);
      if (!std::isfinite(r_next)) {
        ball.outcome = ball.contact >= 0 ? kValid : kNeverShrank;
        break;
      }
      const Eigen::Vector3d c_next = p - r_next * nrm;
      const double angle = separationAngle(c_next, p, q);
      // The planar rule judges the first shrink from the initial radius, so a warm run skips it;
      // every warm shrink is a later one, and one that meets the preserve rule is redone.
      const bool close = denoise_preserve_angle_ > 0.0 && angle < denoise_preserve_angle_ &&
                         r_next > (q - p).norm();
      const bool planar =
          !started_warm && it == 0 && denoise_planar_angle_ > 0.0 && angle < denoise_planar_angle_;
      const bool preserve = it > 0 && close;
      if (started_warm && close) {
        again = true;  // redo from the initial radius
        warm = false;
        ball.warm_restarted = true;
        break;
      }
      if (planar) {
        ball.outcome = kDenoised;
        break;
      }
      if (preserve) {
        ball.outcome = ball.contact >= 0 ? kDenoised : kNeverShrank;
        break;
      }
      r = r_next;
      c = c_next;
      ball.contact = cand;
    }
    ball.r = r;
    ball.c = c;
    ball.iterations = it;
  }
  if (ball.outcome == kDenoised && ball.iterations > 0 && ball.contact >= 0)
    ball.outcome = kValid;  // kept the previous ball
  return ball;
}

template <typename PointNT>
void ShrinkingBallMedialAxis<PointNT>::shrinkAgainstTriangles(int i, const Eigen::Vector3d& p,
                                                              const Eigen::Vector3d& nrm,
                                                              Ball& ball) const {
  const double tol = tolerance();
  for (int refine = 0; refine < params_.max_iterations; ++refine) {
    // Every vertex is outside the ball (it is empty of samples, and shrinking along the normal
    // keeps it inside the previous one), so only triangles large against it can cross it.
    const TriangleHit hit = triangles_->nearestWithin(
        ball.c, (1.0 - params_.contact_tolerance) * ball.r - tol, ball.r - tol, i);
    if (hit.face < 0) break;
    const double r_next = shrinkingBallRadius(p, nrm, hit.point);
    if (!(r_next < ball.r) || !(r_next > 0)) break;
    ball.r = r_next;
    ball.c = p - ball.r * nrm;
    ball.contact = hit.vertex;
    ball.face_shrunk = true;
  }
}

template <typename PointNT>
bool ShrinkingBallMedialAxis<PointNT>::boundByFan(int i, const Ball& ball, MedialPoint& result,
                                                  bool& clamped) const {
  const double tol = tolerance();
  double r = ball.r;
  const TriangleHit fan = triangles_->nearestAround(ball.c, i);
  clamped = fan.face >= 0 && fan.distance < (1.0 - params_.contact_tolerance) * r - tol;
  if (clamped) {
    r = fan.distance;
    result.radius = static_cast<float>(r);
  }
  return triangles_->nearestWithin(ball.c, kEmptyBallShare * r, ball.r - tol, -1).face < 0;
}

template <typename PointNT>
void ShrinkingBallMedialAxis<PointNT>::computeImpl(PointCloudOut& output) {
  const auto& cloud = *input_;
  const int n = static_cast<int>(indices_->size());
  std::vector<unsigned char> outcome(n);
  std::vector<int> iterations(n, 0);
  std::vector<char> moved(n, 0), face_shrunk(n, 0), warm_restarts(n, 0), clamped(n, 0), empty(n, 0);

  // Visit order: Morton order of the points, in fixed blocks, so that a warm start can take the
  // previous point's radius and the result does not depend on the number of threads.
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = k;
  if (params_.warm_start) {
    std::vector<Eigen::Vector3d> at(n);
    for (int k = 0; k < n; ++k) {
      const PointNT& q = cloud[(*indices_)[k]];
      at[k] = Eigen::Vector3d(q.x, q.y, q.z);
    }
    order = mortonOrder(at);
  }
  constexpr int kBlock = 128;
  std::size_t certified = 0, scanned = 0, shell_scans = 0, shared_scans = 0, tie_queries = 0;
  const int blocks = (n + kBlock - 1) / kBlock;

#pragma omp parallel num_threads(threads_ ? threads_ : omp_get_max_threads())
  {
    Workspace ws;
#pragma omp for schedule(dynamic, 1)
    for (int b = 0; b < blocks; ++b) {
      double hint = 0.0;  // final radius of the previous point of this block, 0 = none
      // A warm run that meets the preserve rule is redone cold, so where the rule fires on
      // ball after ball (noisy normals: a raw marching-cubes tube), the warm runs are wasted.
      // After such a redo the next balls start cold, 1, 2, 4, ... 64 of them while the redos
      // go on; a warm run that holds sets the count back to 1. Cold is the reference.
      int cold_left = 0, backoff = 1;
      ws.certificate_count = ws.certificate_next = 0;
      ws.outer_wanted = false;
      ws.shared_count = -1;
      ws.share_room = shared_collection_ ? shareRoom() : 0.0;
      for (int kk = b * kBlock; kk < std::min(n, (b + 1) * kBlock); ++kk) {
        const int k = order[kk];
        const int i = (*indices_)[k];
        const PointNT& src = cloud[i];
        MedialPoint result = MedialPoint::invalid(i);
        Eigen::Vector3d nrm(src.normal_x, src.normal_y, src.normal_z);
        const Eigen::Vector3d p(src.x, src.y, src.z);
        if (!p.allFinite() || !nrm.allFinite() || nrm.norm() < 1e-12) {
          outcome[k] = kNoNormal;
          output[k] = result;
          continue;
        }
        nrm.normalize();
        const bool try_warm = cold_left == 0;
        if (!try_warm) --cold_left;
        Ball ball = shrinkAgainstSamples(i, p, nrm, hint, try_warm, ws);
        if (ball.warm_restarted) {
          cold_left = backoff;
          backoff = std::min(2 * backoff, 64);
        } else if (try_warm && hint > 0.0) {
          backoff = 1;
        }
        iterations[k] = ball.iterations;
        warm_restarts[k] = ball.warm_restarted;
        Outcome& out = ball.outcome;
        // Shrink further against triangles that cross the sample-empty ball.
        if (triangles_ && (out == kValid || out == kMaxIter) && ball.contact >= 0)
          shrinkAgainstTriangles(i, p, nrm, ball);
        face_shrunk[k] = ball.face_shrunk;
        if ((out == kValid || out == kMaxIter) && ball.r < params_.min_radius) out = kTooSmall;
        if ((out == kValid || out == kMaxIter) && ball.contact >= 0) {
          result.x = static_cast<float>(ball.c.x());
          result.y = static_cast<float>(ball.c.y());
          result.z = static_cast<float>(ball.c.z());
          result.radius = static_cast<float>(ball.r);
          result.f2 = ball.contact;
          if (params_.contact_tolerance > 0.0) {
            const double shell_r = (1.0 + params_.contact_tolerance) * ball.r + tolerance();
            result.f2 = farthestContact(i, p, ball.c, result, shell_r, ball.contact, ws);
            moved[k] = result.f2 != ball.contact;
          }
          if (triangles_) {
            bool cut = false;
            empty[k] = boundByFan(i, ball, result, cut);
            clamped[k] = cut;
          }
        }
        outcome[k] = static_cast<unsigned char>(out);
        output[k] = result;
        hint = result.isValid() ? result.radius : 0.0;
      }
    }
#pragma omp atomic
    certified += ws.certified;
#pragma omp atomic
    scanned += ws.scanned;
#pragma omp atomic
    shell_scans += ws.shell_scans;
#pragma omp atomic
    shared_scans += ws.shared_scans;
#pragma omp atomic
    tie_queries += ws.tie_queries;
  }
  tallyStats(output, outcome, iterations, moved, face_shrunk, warm_restarts, clamped, empty);
  stats_.certified_queries = certified;
  stats_.scanned_queries = scanned;
  stats_.scanned_shells = shell_scans;
  stats_.shared_queries = shared_scans;
  stats_.tie_queries = tie_queries;
  output.is_dense = stats_.valid == stats_.points;
}

template <typename PointNT>
void ShrinkingBallMedialAxis<PointNT>::tallyStats(
    const PointCloudOut& output, const std::vector<unsigned char>& outcome,
    const std::vector<int>& iterations, const std::vector<char>& moved,
    const std::vector<char>& face_shrunk, const std::vector<char>& warm_restarts,
    const std::vector<char>& clamped, const std::vector<char>& empty) {
  const std::size_t n = outcome.size();
  stats_ = ShrinkingBallStats();
  stats_.points = n;
  if (triangles_) stats_.empty = 0;
  double iter_sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    iter_sum += iterations[k];
    stats_.contact_moved += moved[k];
    stats_.face_shrunk += face_shrunk[k];
    stats_.warm_restarts += warm_restarts[k];
    stats_.fan_clamped += clamped[k];
    if (triangles_ && output[k].isValid()) stats_.empty += empty[k];
    switch (outcome[k]) {
      case kValid:
        ++stats_.valid;
        break;
      case kNoNormal:
        ++stats_.no_normal;
        break;
      case kNeverShrank:
        ++stats_.never_shrank;
        break;
      case kDenoised:
        ++stats_.denoised;
        break;
      case kTooSmall:
        ++stats_.below_min_radius;
        break;
      case kMaxIter:
        ++stats_.hit_max_iterations;
        if (output[k].isValid()) ++stats_.valid;
        break;
    }
  }
  stats_.mean_iterations = n ? iter_sum / static_cast<double>(n) : 0.0;
}

}  // namespace medskel
