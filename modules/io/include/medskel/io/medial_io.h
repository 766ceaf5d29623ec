#pragma once
#include "medskel/common/point_types.h"

#include <pcl/point_cloud.h>

#include <string>

namespace medskel {

/** Saves a MedialPoint cloud as binary PLY with vertex properties x y z radius importance f1 f2
 *  (invalid points keep their NaN coordinates and f2 = -1), atomically. */
void saveMedialPoints(const std::string& path, const pcl::PointCloud<MedialPoint>& cloud);

/** Loads a cloud written by saveMedialPoints (or any PLY with those vertex properties). */
pcl::PointCloud<MedialPoint> loadMedialPoints(const std::string& path);

}  // namespace medskel
