#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "medskel/common/point_set.h"

namespace medskel {

/** What loadPointCloud read. */
struct CloudReadReport {
  std::string format;           ///< "pcd", "ply", "xyz"
  long points_read = 0;         ///< points in the file (width x height for PCD)
  long non_finite_dropped = 0;  ///< points with a NaN or infinite coordinate (organised clouds)
  bool normals_given = false;   ///< every kept point had a finite, non-zero normal
  std::vector<std::string> warnings;
};

/** True for .pcd, .xyz and .txt, and for a .ply whose header declares no face (or zero faces):
 *  the files loadPointCloud reads. A .ply with faces is a mesh (loadSurfaceMesh). */
bool isPointCloudFile(const std::string& path);

/** Reads a point cloud: PCD (ascii, binary, binary_compressed; via pcl::PCDReader, float or
 *  double x y z, optional normal_x normal_y normal_z), PLY with a vertex element (x y z, optional
 *  nx ny nz or normal_x ...), or text (.xyz, .txt: "x y z" or "x y z nx ny nz" per line, '#'
 *  comments). Points with a non-finite coordinate are dropped and counted; normals are kept only
 *  if every kept point has a finite non-zero one (then normalised). `file_bytes` receives the
 *  file. Throws medskel::Error("<path>: <problem>"): missing file, malformed or truncated data
 *  (a PCD header claiming more points than the file holds is refused before anything is allocated),
 *  no x y z fields, fewer than kMinCloudPoints finite points, or no extent. */
PointSet loadPointCloud(const std::string& path, CloudReadReport* report = nullptr,
                        std::string* file_bytes = nullptr);

/** loadPointCloud() on a file's bytes in memory: `format` is "xyz" (also .txt), "ply" or "pcd";
 *  `name` stands for the path in messages. A PCD header is checked by medskel first (known
 *  keywords once each, one SIZE, TYPE and COUNT per field, sizes 1 2 4 8, WIDTH x HEIGHT equal to
 *  POINTS, a body that holds the declared points, a compressed block whose sizes agree); PCL's
 *  reader then decodes the body from exactly the header that was checked. */
PointSet parsePointCloudData(const std::string& data, const std::string& format,
                             const std::string& name, CloudReadReport* report = nullptr);

/** The fewest points a cloud may have (fewer cannot bound a volume worth skeletonising). */
constexpr long kMinCloudPoints = 16;

/** Writes the cloud, atomically, by extension: .ply (binary: x y z double, nx ny nz float when
 *  present, and an int skeleton_node when given, one per point), .pcd (binary, the same fields
 *  as normal_x ...; readable by pcl::io::loadPCDFile) or .xyz/.txt (text, 17 digits). */
void savePointCloud(const std::string& path, const PointSet& cloud,
                    const std::vector<int>* skeleton_node = nullptr);

}  // namespace medskel
