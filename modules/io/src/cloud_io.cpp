#include "medskel/io/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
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

// The header of a PCD file, checked before PCL sees it: PCL sizes its buffers from the header's
// WIDTH x HEIGHT and the field sizes, so a header that claims more points than the file holds
// (or an absurd compressed size) would make it allocate gigabytes or read past the data.
struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> sizes;
  std::vector<char> types;
  std::vector<unsigned long> counts;
  unsigned long width = 0, height = 1;
  std::string encoding;  // ascii, binary, binary_compressed
  std::size_t body = 0;  // offset of the data in the file
  unsigned long points() const { return width * height; }
  unsigned long pointStep() const {
    unsigned long step = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) step += sizes[i] * counts[i];
    return step;
  }
  unsigned long valuesPerPoint() const {
    unsigned long n = 0;
    for (unsigned long c : counts) n += c;
    return n;
  }
  // The header as PCL reads it: exactly the values checked here, nothing else.
  std::string canonical() const {
    std::ostringstream out;
    out << "VERSION 0.7\nFIELDS";
    for (const auto& f : fields) out << ' ' << f;
    out << "\nSIZE";
    for (int s : sizes) out << ' ' << s;
    out << "\nTYPE";
    for (char t : types) out << ' ' << t;
    out << "\nCOUNT";
    for (unsigned long c : counts) out << ' ' << c;
    out << "\nWIDTH " << width << "\nHEIGHT " << height << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
        << points() << "\nDATA " << encoding << '\n';
    return out.str();
  }
};

constexpr unsigned long kMaxPcdBytes = 1ul << 31;  // PCL keeps row and data sizes in 32 bits

PcdHeader parsePcdHeader(const std::string& data, const std::string& path) {
  PcdHeader h;
  std::map<std::string, std::vector<std::string>> seen;
  std::size_t pos = 0;
  auto fail = [&](const std::string& what) {
    throw Error(path + ": malformed PCD header: " + what);
  };
  auto number = [&](const std::string& key, const std::string& word, unsigned long max) {
    if (word.empty() || word.size() > 10 ||
        !std::all_of(word.begin(), word.end(), [](char c) { return c >= '0' && c <= '9'; }))
      fail(key + " value '" + word.substr(0, 20) + "' is not a whole number");
    const unsigned long v = std::stoul(word);
    if (v > max) fail(key + " value " + word + " exceeds " + std::to_string(max));
    return v;
  };
  for (;;) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) fail("no DATA line");
    std::string line = data.substr(pos, nl - pos);
    pos = nl + 1;
    for (char& c : line)
      if (c == '\t' || c == '\r') c = ' ';
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (words.empty() || words[0][0] == '#') continue;
    std::string key = words[0];
    if (key == "COLUMNS") key = "FIELDS";  // the PCD 0.5 name
    static const char* kKeys[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                  "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::none_of(std::begin(kKeys), std::end(kKeys), [&](const char* k) { return key == k; }))
      fail("unknown line '" + line.substr(0, 30) + "'");
    if (seen.count(key)) fail(key + " given twice");
    seen[key].assign(words.begin() + 1, words.end());
    if (key == "DATA") break;
  }
  h.body = pos;
  auto values = [&](const char* key) -> const std::vector<std::string>* {
    auto it = seen.find(key);
    return it == seen.end() ? nullptr : &it->second;
  };
  const auto* fields = values("FIELDS");
  const auto *size = values("SIZE"), *type = values("TYPE"), *count = values("COUNT");
  if (!fields || fields->empty()) fail("no FIELDS");
  if (fields->size() > 4096) fail("more than 4096 FIELDS");
  const std::size_t nf = fields->size();
  if (!size || size->size() != nf) fail("SIZE does not give one size per field");
  if (!type || type->size() != nf) fail("TYPE does not give one type per field");
  if (count && count->size() != nf) fail("COUNT does not give one count per field");
  h.fields = *fields;
  for (std::size_t i = 0; i < nf; ++i) {
    const unsigned long s = number("SIZE", (*size)[i], 8);
    const std::string& t = (*type)[i];
    if (t != "I" && t != "U" && t != "F") fail("TYPE '" + t.substr(0, 10) + "' is not I, U or F");
    if (s != 1 && s != 2 && s != 4 && s != 8) fail("SIZE " + (*size)[i] + " is not 1, 2, 4 or 8");
    if (t == "F" && s != 4 && s != 8) fail("a field of TYPE F has SIZE " + (*size)[i]);
    h.sizes.push_back(static_cast<int>(s));
    h.types.push_back(t[0]);
    h.counts.push_back(count ? number("COUNT", (*count)[i], 1ul << 20) : 1);
    if (h.counts.back() == 0) fail("a COUNT is 0");
  }
  if (h.pointStep() > (1ul << 24)) fail("points of more than 16 MiB");
  const auto *width = values("WIDTH"), *height = values("HEIGHT"), *points = values("POINTS");
  const unsigned long kMaxPoints = 1ul << 31;
  long declared = -1;
  if (points) {
    if (points->size() != 1) fail("POINTS takes one number");
    declared = static_cast<long>(number("POINTS", (*points)[0], kMaxPoints));
  }
  if (width) {
    if (width->size() != 1) fail("WIDTH takes one number");
    h.width = number("WIDTH", (*width)[0], kMaxPoints);
    if (height) {
      if (height->size() != 1) fail("HEIGHT takes one number");
      h.height = number("HEIGHT", (*height)[0], kMaxPoints);
    }
  } else {
    if (declared < 0) fail("neither WIDTH nor POINTS");
    h.width = static_cast<unsigned long>(declared);
  }
  if (h.height != 0 && h.width > kMaxPoints / h.height) fail("WIDTH x HEIGHT is too large");
  if (declared >= 0 && static_cast<unsigned long>(declared) != h.points())
    fail("POINTS " + std::to_string(declared) + " differs from WIDTH x HEIGHT " +
         std::to_string(h.points()));
  const auto* enc = values("DATA");
  if (enc->size() != 1) fail("DATA takes one word");
  h.encoding = (*enc)[0];
  std::transform(h.encoding.begin(), h.encoding.end(), h.encoding.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (h.encoding != "ascii" && h.encoding != "binary" && h.encoding != "binary_compressed")
    fail("DATA '" + (*enc)[0].substr(0, 20) + "' is not ascii, binary or binary_compressed");

  // The body must hold what the header declares.
  const unsigned long n = h.points(), step = h.pointStep();
  if (n == 0) throw Error(path + ": the PCD file has no points");
  if (n > kMaxPcdBytes / step) fail("more than 2 GiB of point data");
  const unsigned long bytes = n * step, have = data.size() - h.body;
  auto truncated = [&](const std::string& what) {
    throw Error(path + ": truncated PCD data (" + what + " for " + std::to_string(n) +
                " points of " + std::to_string(step) + " bytes)");
  };
  if (h.encoding == "binary" && have < bytes) truncated(std::to_string(have) + " bytes");
  if (h.encoding == "binary_compressed") {
    if (have < 8) truncated("no compressed block");
    std::uint32_t packed = 0, unpacked = 0;
    std::memcpy(&packed, data.data() + h.body, 4);
    std::memcpy(&unpacked, data.data() + h.body + 4, 4);
    if (packed > have - 8)
      truncated(std::to_string(have - 8) + " of " + std::to_string(packed) + " compressed bytes");
    if (unpacked != bytes)
      throw Error(path + ": corrupt PCD data (" + std::to_string(unpacked) +
                  " bytes uncompressed where the header declares " + std::to_string(bytes) + ")");
    // LZF turns 3 bytes into at most 264: a larger claim cannot be the compressed data's.
    if (bytes > 88ul * packed + 64)
      throw Error(path + ": corrupt PCD data (" + std::to_string(packed) +
                  " compressed bytes cannot hold " + std::to_string(bytes) + ")");
  }
  if (h.encoding == "ascii" && n > (have + 1) / (2 * h.valuesPerPoint()))
    truncated(std::to_string(have) + " bytes of text");
  return h;
}

PointSet readPcd(const std::string& path, const std::string& data, CloudReadReport& report) {
  const PcdHeader header = parsePcdHeader(data, path);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  const auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our one line instead of PCL's
  int status = -1;
  try {
    std::istringstream head(header.canonical());
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    status = reader.readHeader(head, blob, origin, orientation, version, data_type, data_idx);
    if (status >= 0 && (blob.width != header.width || blob.height != header.height ||
                        blob.point_step != header.pointStep() ||
                        blob.data.size() != header.points() * header.pointStep()))
      status = -1;
    if (status >= 0 && data_type == 0) {
      std::istringstream body(data.substr(header.body));
      status = reader.readBodyASCII(body, blob, version);
    } else if (status >= 0) {
      status =
          reader.readBodyBinary(reinterpret_cast<const unsigned char*>(data.data()), blob, version,
                                data_type == 2, static_cast<unsigned int>(header.body));
    }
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
  if (format == "pcd") return readPcd(name, data, report);
  throw Error(name + ": unknown point cloud format '" + format + "' (expected xyz, ply or pcd)");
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
  if (ext == "ply" || ext == "xyz" || ext == "txt" || ext == "pcd")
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
