#pragma once
#include <pcl/point_cloud.h>

#include <string>

#include "medskel/common/point_types.h"

namespace medskel {

/** Saves a MedialPoint cloud as binary PLY with vertex properties x y z radius importance f1 f2
 *  (invalid points keep their NaN coordinates and f2 = -1), atomically. The cloud's positions
 *  are relative to `origin` (PipelineResult::origin); written are world positions, in double
 *  precision when origin is not zero. */
void saveMedialPoints(const std::string& path, const pcl::PointCloud<MedialPoint>& cloud,
                      const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

/** Loads a cloud written by saveMedialPoints (or any PLY with those vertex properties). */
pcl::PointCloud<MedialPoint> loadMedialPoints(const std::string& path);

}  // namespace medskel
