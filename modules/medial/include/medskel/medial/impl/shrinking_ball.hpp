#pragma once
// Template kernels of medskel/medial/shrinking_ball.h.
#include "medskel/common/geometry.h"

namespace medskel {

template <class Polygons, class PointAt>
TriangleHit nearestTriangleAround(const Eigen::Vector3d& c, const int* samples, int count,
                                  int exclude, const std::vector<int>& face_offsets,
                                  const std::vector<int>& vertex_faces, const Polygons& polygons,
                                  PointAt&& point) {
  TriangleHit hit;
  for (int j = 0; j < count; ++j)
    for (int e = face_offsets[samples[j]]; e < face_offsets[samples[j] + 1]; ++e) {
      const auto& tri = polygons[vertex_faces[e]].vertices;
      if (static_cast<int>(tri[0]) == exclude || static_cast<int>(tri[1]) == exclude ||
          static_cast<int>(tri[2]) == exclude)
        continue;
      const Eigen::Vector3d x =
          closestPointOnTriangle(c, point(tri[0]), point(tri[1]), point(tri[2]));
      const double d = (x - c).norm();
      if (d < hit.distance) {
        hit.distance = d;
        hit.point = x;
        hit.face = vertex_faces[e];
      }
    }
  if (hit.face >= 0) {
    const auto& tri = polygons[hit.face].vertices;
    int closest = static_cast<int>(tri[0]);
    for (auto v : tri)
      if ((point(v) - hit.point).squaredNorm() < (point(closest) - hit.point).squaredNorm())
        closest = static_cast<int>(v);
    hit.vertex = closest;
  }
  return hit;
}

}  // namespace medskel
