#include "medskel/io/medial_io.h"

#include "medskel/common/error.h"
#include "medskel/io/ply.h"

namespace medskel {

void saveMedialPoints(const std::string& path, const pcl::PointCloud<MedialPoint>& cloud,
                      const Eigen::Vector3d& origin) {
  PlyData ply;
  ply.num_vertices = cloud.size();
  auto column = [&](const char* name, PlyData::Type type, auto get) {
    std::vector<double> v(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) v[i] = get(cloud[i]);
    ply.addColumn(name, type, std::move(v));
  };
  using T = PlyData::Type;
  const T position = origin.isZero() ? T::Float32 : T::Float64;
  column("x", position, [&](const MedialPoint& p) { return p.x + origin.x(); });
  column("y", position, [&](const MedialPoint& p) { return p.y + origin.y(); });
  column("z", position, [&](const MedialPoint& p) { return p.z + origin.z(); });
  column("radius", T::Float32, [](const MedialPoint& p) { return p.radius; });
  column("importance", T::Float32, [](const MedialPoint& p) { return p.importance; });
  column("f1", T::Int32, [](const MedialPoint& p) { return p.f1; });
  column("f2", T::Int32, [](const MedialPoint& p) { return p.f2; });
  ply.write(path);
}

pcl::PointCloud<MedialPoint> loadMedialPoints(const std::string& path) {
  const PlyData ply = PlyData::read(path);
  const char* names[7] = {"x", "y", "z", "radius", "importance", "f1", "f2"};
  const PlyData::Column* col[7];
  for (int k = 0; k < 7; ++k) {
    col[k] = ply.column(names[k]);
    if (!col[k]) throw Error(path + ": PLY vertex element lacks the property '" + names[k] + "'");
  }
  pcl::PointCloud<MedialPoint> cloud;
  cloud.resize(ply.num_vertices);
  cloud.is_dense = true;
  for (std::size_t i = 0; i < ply.num_vertices; ++i) {
    MedialPoint& p = cloud[i];
    p.x = static_cast<float>(col[0]->values[i]);
    p.y = static_cast<float>(col[1]->values[i]);
    p.z = static_cast<float>(col[2]->values[i]);
    p.radius = static_cast<float>(col[3]->values[i]);
    p.importance = static_cast<float>(col[4]->values[i]);
    p.f1 = static_cast<std::int32_t>(col[5]->values[i]);
    p.f2 = static_cast<std::int32_t>(col[6]->values[i]);
    if (!p.isValid()) cloud.is_dense = false;
  }
  return cloud;
}

}  // namespace medskel
