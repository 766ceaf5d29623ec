#pragma once
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace medskel {

/** A surface-skeleton (medial) point: the centre of a maximal inscribed ball.
 *  radius: ball radius; importance: rho, the geodesic length between the feature points
 *  (0 until GeodesicImportance fills it); f1, f2: indices of the two feature points in the input
 *  cloud/mesh (f1 is the point the ball was grown from). A point without a valid ball has NaN
 *  coordinates and radius, and f2 == -1. */
struct EIGEN_ALIGN16 MedialPoint {
  PCL_ADD_POINT4D;
  float radius;
  float importance;
  std::int32_t f1;
  std::int32_t f2;
  PCL_MAKE_ALIGNED_OPERATOR_NEW

  MedialPoint() : radius(0.f), importance(0.f), f1(-1), f2(-1) {
    x = y = z = 0.f;
    data[3] = 1.f;
  }

  bool isValid() const { return f2 >= 0 && std::isfinite(x) && std::isfinite(radius); }

  static MedialPoint invalid(std::int32_t origin) {
    MedialPoint p;
    p.x = p.y = p.z = p.radius = std::numeric_limits<float>::quiet_NaN();
    p.f1 = origin;
    p.f2 = -1;
    return p;
  }
};

}  // namespace medskel

POINT_CLOUD_REGISTER_POINT_STRUCT(medskel::MedialPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, radius, radius)(
                                      float, importance, importance)(std::int32_t, f1,
                                                                     f1)(std::int32_t, f2, f2))
