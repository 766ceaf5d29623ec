#pragma once
#include "medskel/common/error.h"
#include "medskel/common/geometry.h"
#include "medskel/medial/shrinking_ball.h"
#include "medskel/medial/shrinking_ball_medial_axis.h"

#include <pcl/search/kdtree.h>

#include <omp.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace medskel {

template <typename PointNT>
bool ShrinkingBallMedialAxis<PointNT>::initCompute() {
  if (!input_ || input_->empty()) throw Error("ShrinkingBallMedialAxis: the input cloud is empty");
  if (!pcl::PCLBase<PointNT>::initCompute())
    throw Error("ShrinkingBallMedialAxis: invalid input cloud or indices");
  if (max_iterations_ < 1)
    throw Error("ShrinkingBallMedialAxis: max iterations must be >= 1, got " +
                std::to_string(max_iterations_));
  if (!search_) search_.reset(new pcl::search::KdTree<PointNT>(false));
  search_->setInputCloud(input_);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : *input_)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      lo = lo.cwiseMin(p.getVector3fMap());
      hi = hi.cwiseMax(p.getVector3fMap());
    }
  scale_ = (hi - lo).cast<double>().norm();
  if (!(scale_ > 0.0)) throw Error("ShrinkingBallMedialAxis: the input has no extent");
  effective_initial_radius_ = initial_radius_ > 0.0 ? initial_radius_ : scale_;
  face_offsets_.clear();
  vertex_faces_.clear();
  if (polygons_) {
    const std::size_t nv = input_->size();
    face_offsets_.assign(nv + 1, 0);
    for (const auto& poly : *polygons_) {
      if (poly.vertices.size() != 3) throw Error("ShrinkingBallMedialAxis: polygons must be triangles");
      for (auto v : poly.vertices) {
        if (static_cast<std::size_t>(v) >= nv) throw Error("ShrinkingBallMedialAxis: a polygon references a point outside the cloud");
        ++face_offsets_[v + 1];
      }
    }
    for (std::size_t v = 0; v < nv; ++v) face_offsets_[v + 1] += face_offsets_[v];
    vertex_faces_.resize(face_offsets_[nv]);
    std::vector<int> cursor(face_offsets_.begin(), face_offsets_.end() - 1);
    for (std::size_t f = 0; f < polygons_->size(); ++f)
      for (auto v : (*polygons_)[f].vertices) vertex_faces_[cursor[v]++] = static_cast<int>(f);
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
void ShrinkingBallMedialAxis<PointNT>::computeImpl(PointCloudOut& output) {
  const auto& cloud = *input_;
  const int n = static_cast<int>(indices_->size());
  // Distances are compared in double from float coordinates: the tolerance absorbs float noise.
  const double tol = 1e-6 * scale_;
  const double coincident2 = (1e-9 * scale_) * (1e-9 * scale_);
  enum Outcome { kValid, kNoNormal, kNeverShrank, kDenoised, kTooSmall, kMaxIter };
  std::vector<unsigned char> outcome(n);
  std::vector<int> iterations(n, 0);
  std::vector<char> moved(n, 0), face_shrunk(n, 0);
  const auto point = [&](int idx) {
    return Eigen::Vector3d(cloud[idx].x, cloud[idx].y, cloud[idx].z);
  };

#pragma omp parallel num_threads(threads_ ? threads_ : omp_get_max_threads())
  {
    pcl::Indices nn(8), shell, near(8);
    std::vector<float> nn_d2(8), shell_d2, near_d2(8);
    PointNT query;
#pragma omp for schedule(dynamic, 256)
    for (int k = 0; k < n; ++k) {
      const int i = (*indices_)[k];
      const PointNT& src = cloud[i];
      MedialPoint result = MedialPoint::invalid(i);
      Eigen::Vector3d nrm(src.normal_x, src.normal_y, src.normal_z);
      const Eigen::Vector3d p = point(i);
      if (!p.allFinite() || !nrm.allFinite() || nrm.norm() < 1e-12) {
        outcome[k] = kNoNormal;
        output[k] = result;
        continue;
      }
      nrm.normalize();
      double r = effective_initial_radius_;
      Eigen::Vector3d c = p - r * nrm;
      int q_idx = -1;
      Outcome out = kMaxIter;
      int it = 0;
      // With triangles, the last query (at the final centre) also serves the triangle check.
      const int k_query = polygons_ ? 8 : 4;
      int last_found = 0;
      bool query_at_centre = false;
      for (; it < max_iterations_; ++it) {
        query.x = static_cast<float>(c.x());
        query.y = static_cast<float>(c.y());
        query.z = static_cast<float>(c.z());
        const int found = last_found = search_->nearestKSearch(query, k_query, nn, nn_d2);
        query_at_centre = true;
        int cand = -1;
        for (int j = 0; j < found; ++j)
          if (nn[j] != i && (point(nn[j]) - p).squaredNorm() > coincident2) {
            cand = nn[j];
            break;
          }
        if (cand < 0) {
          out = kNeverShrank;
          break;
        }
        const Eigen::Vector3d q = point(cand);
        if ((c - q).norm() >= r - tol) {  // no sample strictly inside: maximal
          out = q_idx >= 0 ? kValid : kNeverShrank;
          break;
        }
        const double r_next = shrinkingBallRadius(p, nrm, q);
        if (!std::isfinite(r_next)) {
          out = q_idx >= 0 ? kValid : kNeverShrank;
          break;
        }
        const Eigen::Vector3d c_next = p - r_next * nrm;
        const double angle = separationAngle(c_next, p, q);
        if (it == 0 && denoise_planar_angle_ > 0.0 && angle < denoise_planar_angle_) {
          out = kDenoised;
          break;
        }
        if (it > 0 && denoise_preserve_angle_ > 0.0 && angle < denoise_preserve_angle_ &&
            r_next > (q - p).norm()) {
          out = q_idx >= 0 ? kDenoised : kNeverShrank;
          break;
        }
        r = r_next;
        c = c_next;
        q_idx = cand;
        query_at_centre = false;
      }
      iterations[k] = it;
      if (out == kDenoised && it > 0 && q_idx >= 0) out = kValid;  // kept the previous ball
      // Shrink further against triangles that cross the sample-empty ball.
      if (polygons_ && (out == kValid || out == kMaxIter) && q_idx >= 0) {
        for (int refine = 0; refine < max_iterations_; ++refine) {
          int found;
          if (refine == 0 && query_at_centre) {
            near = nn;
            found = last_found;
          } else {
            query.x = static_cast<float>(c.x());
            query.y = static_cast<float>(c.y());
            query.z = static_cast<float>(c.z());
            found = search_->nearestKSearch(query, 8, near, near_d2);
          }
          double best = std::numeric_limits<double>::infinity();
          Eigen::Vector3d best_point;
          int best_face = -1;
          for (int j = 0; j < found; ++j)
            for (int e = face_offsets_[near[j]]; e < face_offsets_[near[j] + 1]; ++e) {
              const auto& tri = (*polygons_)[vertex_faces_[e]].vertices;
              if (static_cast<int>(tri[0]) == i || static_cast<int>(tri[1]) == i || static_cast<int>(tri[2]) == i) continue;
              const Eigen::Vector3d x = closestPointOnTriangle(c, point(tri[0]), point(tri[1]), point(tri[2]));
              const double d = (x - c).norm();
              if (d < best) { best = d; best_point = x; best_face = vertex_faces_[e]; }
            }
          if (best_face < 0 || best >= (1.0 - contact_tolerance_) * r - tol) break;
          const double r_next = shrinkingBallRadius(p, nrm, best_point);
          if (!(r_next < r) || !(r_next > 0)) break;
          r = r_next;
          c = p - r * nrm;
          const auto& tri = (*polygons_)[best_face].vertices;
          int closest = static_cast<int>(tri[0]);
          for (auto v : tri)
            if ((point(v) - best_point).squaredNorm() < (point(closest) - best_point).squaredNorm()) closest = static_cast<int>(v);
          q_idx = closest;
          face_shrunk[k] = 1;
        }
      }
      if ((out == kValid || out == kMaxIter) && r < min_radius_) out = kTooSmall;
      if ((out == kValid || out == kMaxIter) && q_idx >= 0) {
        result.x = static_cast<float>(c.x());
        result.y = static_cast<float>(c.y());
        result.z = static_cast<float>(c.z());
        result.radius = static_cast<float>(r);
        result.f2 = q_idx;
        if (contact_tolerance_ > 0.0) {
          query.x = result.x;
          query.y = result.y;
          query.z = result.z;
          search_->radiusSearch(query, (1.0 + contact_tolerance_) * r + tol, shell, shell_d2);
          double far2 = (point(q_idx) - p).squaredNorm();
          for (const auto j : shell) {
            const double d2 = (point(j) - p).squaredNorm();
            if (j != i && d2 > far2) {
              far2 = d2;
              result.f2 = j;
            }
          }
          moved[k] = result.f2 != q_idx;
        }
      }
      outcome[k] = static_cast<unsigned char>(out);
      output[k] = result;
    }
  }

  stats_ = ShrinkingBallStats();
  stats_.points = static_cast<std::size_t>(n);
  double iter_sum = 0;
  for (int k = 0; k < n; ++k) {
    iter_sum += iterations[k];
    stats_.contact_moved += moved[k];
    stats_.face_shrunk += face_shrunk[k];
    switch (outcome[k]) {
      case kValid: ++stats_.valid; break;
      case kNoNormal: ++stats_.no_normal; break;
      case kNeverShrank: ++stats_.never_shrank; break;
      case kDenoised: ++stats_.denoised; break;
      case kTooSmall: ++stats_.below_min_radius; break;
      case kMaxIter: ++stats_.hit_max_iterations; if (output[k].isValid()) ++stats_.valid; break;
    }
  }
  stats_.mean_iterations = n ? iter_sum / n : 0.0;
  output.is_dense = stats_.valid == stats_.points;
}

}  // namespace medskel
