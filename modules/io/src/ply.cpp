#include "medskel/io/ply.h"

#include "medskel/common/error.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace medskel {

void writeFileAtomically(const std::string& path,
                         const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot open for writing");
    write(out);
    out.flush();
    if (!out) throw Error(path + ": write failed");
    out.close();
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw Error(path + ": cannot rename temporary file into place: " + std::strerror(errno));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

void PlyData::addColumn(const std::string& name, Type type, std::vector<double> values) {
  if (values.size() != num_vertices)
    throw Error("PLY column '" + name + "' has " + std::to_string(values.size()) +
                " values for " + std::to_string(num_vertices) + " vertices");
  columns.push_back({name, type, std::move(values)});
}

const PlyData::Column* PlyData::column(const std::string& name) const {
  for (const auto& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

void PlyData::write(const std::string& path) const {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by medskel\n";
    out << "element vertex " << num_vertices << "\n";
    for (const auto& c : columns)
      out << "property " << (c.type == Type::Float32 ? "float" : "int") << " " << c.name << "\n";
    if (!faces.empty()) out << "element face " << faces.size() << "\nproperty list uchar int vertex_indices\n";
    if (!edges.empty()) out << "element edge " << edges.size() << "\nproperty int vertex1\nproperty int vertex2\n";
    out << "end_header\n";
    std::vector<char> row;
    for (std::size_t v = 0; v < num_vertices; ++v) {
      row.clear();
      for (const auto& c : columns) {
        char buf[4];
        if (c.type == Type::Float32) {
          const float f = static_cast<float>(c.values[v]);
          std::memcpy(buf, &f, 4);
        } else {
          const std::int32_t i = static_cast<std::int32_t>(c.values[v]);
          std::memcpy(buf, &i, 4);
        }
        row.insert(row.end(), buf, buf + 4);
      }
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
    for (const Face& f : faces) {
      const unsigned char n = 3;
      out.write(reinterpret_cast<const char*>(&n), 1);
      const std::int32_t idx[3] = {f[0], f[1], f[2]};
      out.write(reinterpret_cast<const char*>(idx), 12);
    }
    for (const auto& e : edges) {
      const std::int32_t idx[2] = {e.first, e.second};
      out.write(reinterpret_cast<const char*>(idx), 8);
    }
  });
}

namespace {

enum class Format { Ascii, BinaryLE, BinaryBE };

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, Invalid };

Scalar scalarType(const std::string& t) {
  if (t == "char" || t == "int8") return Scalar::Int8;
  if (t == "uchar" || t == "uint8") return Scalar::UInt8;
  if (t == "short" || t == "int16") return Scalar::Int16;
  if (t == "ushort" || t == "uint16") return Scalar::UInt16;
  if (t == "int" || t == "int32") return Scalar::Int32;
  if (t == "uint" || t == "uint32") return Scalar::UInt32;
  if (t == "float" || t == "float32") return Scalar::Float32;
  if (t == "double" || t == "float64") return Scalar::Float64;
  return Scalar::Invalid;
}

int typeSize(Scalar t) {
  switch (t) {
    case Scalar::Int8: case Scalar::UInt8: return 1;
    case Scalar::Int16: case Scalar::UInt16: return 2;
    case Scalar::Int32: case Scalar::UInt32: case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
    default: return 0;
  }
}

struct Property {
  std::string name;
  Scalar type = Scalar::Invalid, count_type = Scalar::Invalid;  // count_type valid for lists
  bool list = false;
};
struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

class Reader {
public:
  Reader(const std::string& path, const std::string& data, std::size_t pos, Format fmt)
      : path_(path), data_(data), pos_(pos), fmt_(fmt) {}

  double scalar(Scalar type) {
    if (fmt_ == Format::Ascii) return asciiNumber();
    const int size = typeSize(type);
    if (pos_ + size > data_.size()) throw Error(path_ + ": file ends inside the data");
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, size);
    pos_ += size;
    if (fmt_ == Format::BinaryBE)
      for (int i = 0; i < size / 2; ++i) std::swap(b[i], b[size - 1 - i]);
    switch (type) {
      case Scalar::Int8: return static_cast<std::int8_t>(b[0]);
      case Scalar::UInt8: return b[0];
      case Scalar::Int16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::UInt16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::Int32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::UInt32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::Float32: { float v; std::memcpy(&v, b, 4); return v; }
      default: { double v; std::memcpy(&v, b, 8); return v; }
    }
  }

private:
  double asciiNumber() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) throw Error(path_ + ": file ends inside the data");
    const char* begin = data_.c_str() + pos_;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin) throw Error(path_ + ": malformed number in the data section");
    pos_ += static_cast<std::size_t>(end - begin);
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  std::size_t pos_;
  Format fmt_;
};

}  // namespace

PlyData PlyData::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open file");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t header_end = data.find("end_header");
  if (data.compare(0, 3, "ply") != 0 || header_end == std::string::npos)
    throw Error(path + ": not a PLY file (missing 'ply' magic or 'end_header')");
  std::size_t body = data.find('\n', header_end);
  body = body == std::string::npos ? data.size() : body + 1;
  std::istringstream header(data.substr(0, header_end));
  Format fmt = Format::Ascii;
  std::vector<Element> elements;
  std::string line;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii") fmt = Format::Ascii;
      else if (f == "binary_little_endian") fmt = Format::BinaryLE;
      else if (f == "binary_big_endian") fmt = Format::BinaryBE;
      else throw Error(path + ": unknown PLY format '" + f + "'");
    } else if (word == "element") {
      Element e;
      ls >> e.name >> e.count;
      if (!ls) throw Error(path + ": malformed PLY element line '" + line + "'");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw Error(path + ": PLY property before any element");
      Property p;
      std::string t, count_type;
      ls >> t;
      p.list = t == "list";
      if (p.list) ls >> count_type >> t;
      ls >> p.name;
      p.type = scalarType(t);
      if (p.list) p.count_type = scalarType(count_type);
      if (!ls || p.type == Scalar::Invalid || (p.list && p.count_type == Scalar::Invalid))
        throw Error(path + ": malformed PLY property line '" + line + "'");
      elements.back().properties.push_back(p);
    }
  }
  PlyData ply;
  Reader reader(path, data, body, fmt);
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face", is_edge = e.name == "edge";
    if (is_vertex) {
      ply.num_vertices = e.count;
      for (const auto& p : e.properties)
        if (!p.list)
          ply.columns.push_back({p.name,
                                 (p.type == Scalar::Float32 || p.type == Scalar::Float64) ? Type::Float32 : Type::Int32,
                                 std::vector<double>(e.count)});
    }
    // What each property is for, decided once per element rather than once per value.
    enum Role { kSkip, kColumn, kPolygon, kVertex1, kVertex2 };
    std::vector<Role> role;
    for (const auto& p : e.properties)
      role.push_back(p.list ? (is_face && (p.name == "vertex_indices" || p.name == "vertex_index") ? kPolygon : kSkip)
                     : is_vertex ? kColumn
                     : is_edge && p.name == "vertex1" ? kVertex1
                     : is_edge && p.name == "vertex2" ? kVertex2
                                                      : kSkip);
    for (std::size_t i = 0; i < e.count; ++i) {
      std::size_t column = 0;
      int v1 = -1, v2 = -1;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (p.list) {
          const double n = reader.scalar(p.count_type);
          if (n < 0 || n > 1e6) throw Error(path + ": bad list length in element " + e.name);
          std::vector<int> list(static_cast<std::size_t>(n));
          for (auto& x : list) x = static_cast<int>(reader.scalar(p.type));
          if (role[k] == kPolygon) ply.polygons.push_back(std::move(list));
        } else {
          const double v = reader.scalar(p.type);
          if (role[k] == kColumn) ply.columns[column++].values[i] = v;
          else if (role[k] == kVertex1) v1 = static_cast<int>(v);
          else if (role[k] == kVertex2) v2 = static_cast<int>(v);
        }
      }
      if (is_edge) ply.edges.emplace_back(v1, v2);
    }
  }
  for (const auto& poly : ply.polygons)
    if (poly.size() == 3) ply.faces.push_back({poly[0], poly[1], poly[2]});
  return ply;
}

}  // namespace medskel
