#include "medskel/io/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "medskel/common/error.h"
#include "medskel/common/file_input.h"
#include "medskel/common/triangle_mesh.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/ply.h"

namespace medskel {

namespace {

// The header of a PLY file declares no face element, or one with zero faces.
bool plyHasNoFaces(const std::string& path) {
  struct stat st;  // a FIFO or a device would block the peek: the loaders refuse those
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char line[512];
  bool faces = false;
  for (int n = 0; n < 200 && std::fgets(line, sizeof line, f); ++n) {
    std::istringstream in(line);
    std::string word, name;
    long count = 0;
    in >> word;
    if (word == "end_header") break;
    if (word == "element" && (in >> name >> count) && name == "face" && count > 0) faces = true;
  }
  std::fclose(f);
  return !faces;
}

// Keeps the finite points; normals only if all kept points have a usable one.
PointSet finish(const std::string& path, std::vector<Eigen::Vector3d> points,
                std::vector<Eigen::Vector3d> normals, CloudReadReport& report) {
  PointSet out;
  report.points_read = static_cast<long>(points.size());
  const bool with_normals = normals.size() == points.size();
  bool normals_ok = with_normals;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      ++report.non_finite_dropped;
      continue;
    }
    if (points[i].cwiseAbs().maxCoeff() > 1e15)
      throw Error(path + ": point " + std::to_string(i) + " has a coordinate beyond 1e15");
    out.points.push_back(points[i]);
    if (with_normals) {
      const Eigen::Vector3d& n = normals[i];
      if (!n.allFinite() || !(n.norm() > 1e-12)) normals_ok = false;
      out.normals.push_back(n.allFinite() && n.norm() > 1e-12 ? n.normalized() : n);
    }
  }
  if (with_normals && !normals_ok) {
    report.warnings.push_back(
        "some normals are zero or not finite: all normals are estimated from the points instead");
    out.normals.clear();
  }
  report.normals_given = out.hasNormals();
  if (out.points.empty())
    throw Error(path + ": no finite point (" + std::to_string(report.points_read) + " read, " +
                std::to_string(report.non_finite_dropped) + " with NaN or infinite coordinates)");
  if (static_cast<long>(out.points.size()) < kMinCloudPoints)
    throw Error(path + ": only " + std::to_string(out.points.size()) +
                " finite points (a cloud needs at least " + std::to_string(kMinCloudPoints) + ")");
  if (!(boundingBoxDiagonal(out.points) > 0)) throw Error(path + ": the points have no extent");
  return out;
}

PointSet readPcd(const std::string& path, CloudReadReport& report) {
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  const auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our one line instead of PCL's
  int status = -1;
  try {
    status = reader.read(path, blob);
  } catch (const std::exception& e) {
    pcl::console::setVerbosityLevel(level);
    throw Error(path + ": unreadable PCD file (" + std::string(e.what()).substr(0, 120) + ")");
  }
  pcl::console::setVerbosityLevel(level);
  if (status < 0) throw Error(path + ": malformed or truncated PCD file");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) throw Error(path + ": the PCD file has no points");
  if (blob.point_step == 0 || blob.data.size() < n * blob.point_step)
    throw Error(path + ": truncated PCD data (" + std::to_string(blob.data.size()) + " bytes for " +
                std::to_string(n) + " points)");
  auto field = [&](const char* name) -> const pcl::PCLPointField* {
    for (const auto& f : blob.fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  auto usable = [&](const pcl::PCLPointField* f) {
    return f && f->count >= 1 &&
           (f->datatype == pcl::PCLPointField::FLOAT32 ||
            f->datatype == pcl::PCLPointField::FLOAT64) &&
           f->offset + (f->datatype == pcl::PCLPointField::FLOAT64 ? 8u : 4u) <= blob.point_step;
  };
  const pcl::PCLPointField *fx = field("x"), *fy = field("y"), *fz = field("z");
  if (!fx || !fy || !fz) throw Error(path + ": the PCD FIELDS lack x, y or z");
  if (!usable(fx) || !usable(fy) || !usable(fz))
    throw Error(path + ": the PCD fields x y z must be floating point (TYPE F, SIZE 4 or 8)");
  const pcl::PCLPointField *nx = field("normal_x"), *ny = field("normal_y"),
                           *nz = field("normal_z");
  const bool with_normals = usable(nx) && usable(ny) && usable(nz);
  auto value = [&](std::size_t i, const pcl::PCLPointField* f) {
    const std::uint8_t* at = blob.data.data() + i * blob.point_step + f->offset;
    if (f->datatype == pcl::PCLPointField::FLOAT64) {
      double d;
      std::memcpy(&d, at, 8);
      return d;
    }
    float v;
    std::memcpy(&v, at, 4);
    return static_cast<double>(v);
  };
  std::vector<Eigen::Vector3d> points(n), normals;
  for (std::size_t i = 0; i < n; ++i) points[i] = {value(i, fx), value(i, fy), value(i, fz)};
  if (with_normals) {
    normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) normals[i] = {value(i, nx), value(i, ny), value(i, nz)};
  }
  return finish(path, std::move(points), std::move(normals), report);
}

PointSet readPlyCloud(const std::string& path, const std::string& data, CloudReadReport& report) {
  const PlyData ply = PlyData::parse(data, path);
  const auto *x = ply.column("x"), *y = ply.column("y"), *z = ply.column("z");
  if (!x || !y || !z) throw Error(path + ": PLY vertex element lacks x, y or z");
  if (!ply.polygons.empty())
    throw Error(path + ": the PLY file has faces: it is a mesh, not a point cloud");
  const PlyData::Column* n[3] = {ply.column("nx"), ply.column("ny"), ply.column("nz")};
  if (!n[0] || !n[1] || !n[2])
    n[0] = ply.column("normal_x"), n[1] = ply.column("normal_y"), n[2] = ply.column("normal_z");
  std::vector<Eigen::Vector3d> points(ply.num_vertices), normals;
  for (std::size_t i = 0; i < ply.num_vertices; ++i)
    points[i] = {x->values[i], y->values[i], z->values[i]};
  if (n[0] && n[1] && n[2]) {
    normals.resize(ply.num_vertices);
    for (std::size_t i = 0; i < ply.num_vertices; ++i)
      normals[i] = {n[0]->values[i], n[1]->values[i], n[2]->values[i]};
  }
  return finish(path, std::move(points), std::move(normals), report);
}

PointSet readXyz(const std::string& path, const std::string& data, CloudReadReport& report) {
  std::vector<Eigen::Vector3d> points, normals;
  std::istringstream in(data);
  std::string line;
  long line_no = 0;
  int columns = -1;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::istringstream words(line);
    std::vector<double> v;
    std::string w;
    while (words >> w) {
      char* end = nullptr;
      const double d = std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0')
        throw Error(path + ": line " + std::to_string(line_no) + ": '" + w.substr(0, 40) +
                    "' is not a number");
      v.push_back(d);
    }
    if (v.empty()) continue;
    if (v.size() != 3 && v.size() != 6)
      throw Error(path + ": line " + std::to_string(line_no) + ": " + std::to_string(v.size()) +
                  " numbers (expected x y z or x y z nx ny nz)");
    if (columns < 0) columns = static_cast<int>(v.size());
    if (static_cast<int>(v.size()) != columns)
      throw Error(path + ": line " + std::to_string(line_no) + ": " + std::to_string(v.size()) +
                  " numbers where earlier lines have " + std::to_string(columns));
    points.emplace_back(v[0], v[1], v[2]);
    if (columns == 6) normals.emplace_back(v[3], v[4], v[5]);
  }
  if (points.empty()) throw Error(path + ": no points in the file");
  return finish(path, std::move(points), std::move(normals), report);
}

}  // namespace

PointSet parsePointCloudData(const std::string& data, const std::string& format,
                             const std::string& name, CloudReadReport* report_out) {
  CloudReadReport local_report;
  CloudReadReport& report = report_out ? *report_out : local_report;
  report = CloudReadReport();
  report.format = format == "txt" ? "xyz" : format;
  if (format == "ply") return readPlyCloud(name, data, report);
  if (format == "xyz" || format == "txt") return readXyz(name, data, report);
  throw Error(name + ": unknown point cloud format '" + format + "' (expected xyz or ply)");
}

bool isPointCloudFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == "pcd" || ext == "xyz" || ext == "txt") return true;
  return ext == "ply" && plyHasNoFaces(path);
}

PointSet loadPointCloud(const std::string& path, CloudReadReport* report_out,
                        std::string* file_bytes) {
  CloudReadReport local_report;
  CloudReadReport& report = report_out ? *report_out : local_report;
  report = CloudReadReport();
  const std::string ext = lowerExtension(path);
  std::string local;
  std::string& data = file_bytes ? *file_bytes : local;
  data = readRegularFile(path, "point cloud file");
  if (ext == "pcd") {
    report.format = "pcd";
    return readPcd(path, report);
  }
  if (ext == "ply" || ext == "xyz" || ext == "txt")
    return parsePointCloudData(data, ext, path, &report);
  throw Error(path + ": unknown point cloud extension '" + ext +
              "' (expected .pcd, .ply, .xyz or .txt)");
}

void savePointCloud(const std::string& path, const PointSet& cloud,
                    const std::vector<int>* skeleton_node) {
  const std::string ext = lowerExtension(path);
  const std::size_t n = cloud.points.size();
  const bool normals = cloud.hasNormals();
  const bool nodes = skeleton_node && skeleton_node->size() == n;
  if (ext == "xyz" || ext == "txt") {
    writeFileAtomically(path, [&](std::ostream& out) {
      char line[256];
      for (std::size_t i = 0; i < n; ++i) {
        const auto& p = cloud.points[i];
        int len = std::snprintf(line, sizeof line, "%.17g %.17g %.17g", p.x(), p.y(), p.z());
        if (normals)
          len += std::snprintf(line + len, sizeof line - len, " %.9g %.9g %.9g",
                               cloud.normals[i].x(), cloud.normals[i].y(), cloud.normals[i].z());
        out << line << '\n';
      }
    });
    return;
  }
  if (ext == "pcd") {
    writeFileAtomically(path, [&](std::ostream& out) {
      out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z"
          << (normals ? " normal_x normal_y normal_z" : "") << (nodes ? " skeleton_node" : "")
          << "\nSIZE 8 8 8" << (normals ? " 4 4 4" : "") << (nodes ? " 4" : "") << "\nTYPE F F F"
          << (normals ? " F F F" : "") << (nodes ? " I" : "") << "\nCOUNT 1 1 1"
          << (normals ? " 1 1 1" : "") << (nodes ? " 1" : "") << "\nWIDTH " << n
          << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
      for (std::size_t i = 0; i < n; ++i) {
        out.write(reinterpret_cast<const char*>(cloud.points[i].data()), 3 * sizeof(double));
        if (normals) {
          const Eigen::Vector3f f = cloud.normals[i].cast<float>();
          out.write(reinterpret_cast<const char*>(f.data()), 3 * sizeof(float));
        }
        if (nodes) {
          const std::int32_t v = (*skeleton_node)[i];
          out.write(reinterpret_cast<const char*>(&v), sizeof v);
        }
      }
    });
    return;
  }
  if (ext != "ply")
    throw Error(path + ": unknown point cloud extension '" + ext + "' (use .ply, .pcd or .xyz)");
  PlyData ply;
  ply.num_vertices = n;
  const char* names[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    std::vector<double> col(n);
    for (std::size_t i = 0; i < n; ++i) col[i] = cloud.points[i][d];
    ply.addColumn(names[d], PlyData::Type::Float64, std::move(col));
  }
  if (normals) {
    const char* nn[3] = {"nx", "ny", "nz"};
    for (int d = 0; d < 3; ++d) {
      std::vector<double> col(n);
      for (std::size_t i = 0; i < n; ++i) col[i] = cloud.normals[i][d];
      ply.addColumn(nn[d], PlyData::Type::Float32, std::move(col));
    }
  }
  if (nodes) ply.addColumn("skeleton_node", PlyData::Type::Int32, *skeleton_node);
  ply.write(path);
}

}  // namespace medskel
