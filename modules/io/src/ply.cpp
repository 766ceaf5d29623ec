#include "medskel/io/ply.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "medskel/common/error.h"
#include "medskel/common/file_input.h"

namespace medskel {

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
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
    throw Error("PLY column '" + name + "' has " + std::to_string(values.size()) + " values for " +
                std::to_string(num_vertices) + " vertices");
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
      out << "property "
          << (c.type == Type::Float32   ? "float"
              : c.type == Type::Float64 ? "double"
                                        : "int")
          << " " << c.name << "\n";
    if (!faces.empty())
      out << "element face " << faces.size() << "\nproperty list uchar int vertex_indices\n";
    if (!edges.empty())
      out << "element edge " << edges.size() << "\nproperty int vertex1\nproperty int vertex2\n";
    out << "end_header\n";
    std::vector<char> row;
    for (std::size_t v = 0; v < num_vertices; ++v) {
      row.clear();
      for (const auto& c : columns) {
        char buf[8];
        int size = 4;
        if (c.type == Type::Float32) {
          const float f = static_cast<float>(c.values[v]);
          std::memcpy(buf, &f, 4);
        } else if (c.type == Type::Float64) {
          std::memcpy(buf, &c.values[v], 8);
          size = 8;
        } else {
          const std::int32_t i = static_cast<std::int32_t>(c.values[v]);
          std::memcpy(buf, &i, 4);
        }
        row.insert(row.end(), buf, buf + size);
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
    case Scalar::Int8:
    case Scalar::UInt8:
      return 1;
    case Scalar::Int16:
    case Scalar::UInt16:
      return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32:
      return 4;
    case Scalar::Float64:
      return 8;
    default:
      return 0;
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

// The largest list a PLY file may declare per row (a face of a million corners is no mesh).
constexpr double kMaxListLength = 1e6;

class Reader {
 public:
  Reader(const std::string& path, const std::string& data, std::size_t pos, Format fmt)
      : path_(path), data_(data), pos_(pos), fmt_(fmt) {}

  double scalar(Scalar type) {
    if (fmt_ == Format::Ascii) return asciiNumber();
    const int size = typeSize(type);
    if (pos_ + size > data_.size()) fail("file ends inside the data");
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, size);
    pos_ += size;
    if (fmt_ == Format::BinaryBE)
      for (int i = 0; i < size / 2; ++i) std::swap(b[i], b[size - 1 - i]);
    switch (type) {
      case Scalar::Int8:
        return static_cast<std::int8_t>(b[0]);
      case Scalar::UInt8:
        return b[0];
      case Scalar::Int16: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Scalar::UInt16: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Scalar::Int32: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Scalar::UInt32: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Scalar::Float32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      default: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
  }

  /** A value that must be a whole number in [lo, hi] (a list length, a vertex index). */
  long long integer(Scalar type, double lo, double hi, const char* what) {
    const std::size_t at = pos_;
    const double v = scalar(type);
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      pos_ = at;
      char text[64];
      std::snprintf(text, sizeof text, "%.17g", v);
      fail(std::string(what) + " " + text + " is not a whole number in [" +
           std::to_string(static_cast<long long>(lo)) + ", " +
           std::to_string(static_cast<long long>(hi)) + "]");
    }
    return static_cast<long long>(v);
  }

  /** Refuses anything but whitespace (ascii) or nothing (binary) after the last element. */
  void expectEnd() {
    if (fmt_ == Format::Ascii) {
      while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
      if (pos_ < data_.size()) fail("unexpected data after the last element");
    } else if (pos_ < data_.size()) {
      fail(std::to_string(data_.size() - pos_) +
           " byte(s) after the last element (counts do not match the data)");
    }
  }

  std::size_t remaining() const { return data_.size() - pos_; }

  [[noreturn]] void fail(const std::string& problem) const {
    if (fmt_ == Format::Ascii) {
      const long line = 1 + static_cast<long>(std::count(
                                data_.begin(), data_.begin() + static_cast<long>(pos_), '\n'));
      throw Error(path_ + ": line " + std::to_string(line) + ": " + problem);
    }
    throw Error(path_ + ": byte " + std::to_string(pos_) + ": " + problem);
  }

 private:
  double asciiNumber() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) fail("file ends inside the data");
    std::size_t end = pos_;
    while (end < data_.size() && !std::isspace(static_cast<unsigned char>(data_[end]))) ++end;
    const std::string token = data_.substr(pos_, end - pos_);
    char* stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (token.empty() || *stop != '\0')
      fail("malformed number '" + token.substr(0, 40) + "' in the data section");
    pos_ = end;
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  std::size_t pos_;
  Format fmt_;
};

}  // namespace

PlyData PlyData::read(const std::string& path) {
  return parse(readRegularFile(path, "PLY file"), path);
}

PlyData PlyData::parse(const std::string& data, const std::string& path) {
  // The magic is the whole first line: "ply" (LF or CRLF).
  if (!(data.compare(0, 4, "ply\n") == 0 || data.compare(0, 5, "ply\r\n") == 0))
    throw Error(path + ": not a PLY file (the first line is not 'ply')");
  Format fmt = Format::Ascii;
  bool have_format = false, have_end = false;
  std::vector<Element> elements;
  std::size_t pos = data.find('\n') + 1, line_no = 1;
  auto headerError = [&](const std::string& problem) {
    return Error(path + ": line " + std::to_string(line_no) + ": " + problem);
  };
  while (pos < data.size()) {
    const std::size_t eol = data.find('\n', pos);
    std::string line = data.substr(pos, (eol == std::string::npos ? data.size() : eol) - pos);
    pos = eol == std::string::npos ? data.size() : eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> words;
    for (std::string w; ls >> w;) words.push_back(w);
    if (words.empty()) continue;
    const std::string& word = words[0];
    if (word == "end_header") {
      have_end = true;
      break;
    }
    if (word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      if (have_format) throw headerError("a second 'format' line");
      if (words.size() != 3 || words[2] != "1.0")
        throw headerError("malformed format line '" + line + "'");
      const std::string& f = words[1];
      if (f == "ascii")
        fmt = Format::Ascii;
      else if (f == "binary_little_endian")
        fmt = Format::BinaryLE;
      else if (f == "binary_big_endian")
        fmt = Format::BinaryBE;
      else
        throw headerError("unknown PLY format '" + f + "'");
      have_format = true;
    } else if (word == "element") {
      long long count = 0;
      if (words.size() != 3 ||
          !parseInteger(words[2], 0, std::numeric_limits<long long>::max(), count))
        throw headerError("malformed element line '" + line +
                          "' (expected: element NAME COUNT, COUNT >= 0)");
      for (const auto& e : elements)
        if (e.name == words[1]) throw headerError("element '" + words[1] + "' is declared twice");
      Element e;
      e.name = words[1];
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw headerError("PLY property before any element");
      Property p;
      p.list = words.size() > 1 && words[1] == "list";
      if (words.size() != (p.list ? 5u : 3u))
        throw headerError("malformed PLY property line '" + line + "'");
      p.type = scalarType(words[p.list ? 3 : 1]);
      if (p.list) p.count_type = scalarType(words[2]);
      p.name = words.back();
      if (p.type == Scalar::Invalid || (p.list && p.count_type == Scalar::Invalid))
        throw headerError("malformed PLY property line '" + line + "'");
      if (p.list && (p.count_type == Scalar::Float32 || p.count_type == Scalar::Float64))
        throw headerError("a list length must have an integer type: '" + line + "'");
      for (const auto& q : elements.back().properties)
        if (q.name == p.name) throw headerError("property '" + p.name + "' is declared twice");
      elements.back().properties.push_back(p);
    } else {
      throw headerError("unknown PLY header line '" + line.substr(0, 60) + "'");
    }
  }
  if (!have_end) throw Error(path + ": not a PLY file (no 'end_header' line)");
  if (!have_format) throw Error(path + ": the PLY header has no 'format' line");
  // Declared counts against what the data can hold, before any memory is taken: a binary row
  // needs at least its fixed-size fields, an ascii value at least one character and a separator.
  {
    const double available = static_cast<double>(data.size() - pos);
    double needed = 0;
    for (const Element& e : elements) {
      double row = 0;
      for (const auto& p : e.properties)
        row += fmt == Format::Ascii ? 2.0
                                    : static_cast<double>(typeSize(p.list ? p.count_type : p.type));
      needed += row * static_cast<double>(e.count);
      if (e.properties.empty() && e.count > 0 && (e.name == "vertex" || e.name == "face"))
        throw Error(path + ": element '" + e.name + "' has no properties");
    }
    if (needed > available + 1) {
      // %.0f: a declared size can exceed every integer type (1e18 rows of 12 bytes).
      char text[160];
      std::snprintf(text, sizeof text,
                    ": the header declares more data (at least %.0f bytes) than the file holds "
                    "(%.0f bytes after the header)",
                    needed, available);
      throw Error(path + text);
    }
  }
  PlyData ply;
  Reader reader(path, data, pos, fmt);
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face",
               is_edge = e.name == "edge";
    if (e.properties.empty()) continue;  // count-only elements carry no data
    if (is_vertex) {
      ply.num_vertices = e.count;
      for (const auto& p : e.properties)
        if (!p.list)
          ply.columns.push_back({p.name,
                                 p.type == Scalar::Float64   ? Type::Float64
                                 : p.type == Scalar::Float32 ? Type::Float32
                                                             : Type::Int32,
                                 std::vector<double>(e.count)});
    }
    // What each property is for, decided once per element rather than once per value.
    enum Role { kSkip, kColumn, kPolygon, kVertex1, kVertex2 };
    std::vector<Role> role;
    for (const auto& p : e.properties)
      role.push_back(p.list ? (is_face && (p.name == "vertex_indices" || p.name == "vertex_index")
                                   ? kPolygon
                                   : kSkip)
                     : is_vertex                      ? kColumn
                     : is_edge && p.name == "vertex1" ? kVertex1
                     : is_edge && p.name == "vertex2" ? kVertex2
                                                      : kSkip);
    constexpr double kIndexMax = std::numeric_limits<int>::max();
    for (std::size_t i = 0; i < e.count; ++i) {
      std::size_t column = 0;
      int v1 = -1, v2 = -1;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (p.list) {
          const long long n = reader.integer(p.count_type, 0, kMaxListLength, "list length");
          if (role[k] == kPolygon) {
            std::vector<int> list(static_cast<std::size_t>(n));
            for (auto& x : list)
              x = static_cast<int>(reader.integer(p.type, -kIndexMax, kIndexMax, "vertex index"));
            ply.polygons.push_back(std::move(list));
          } else {
            for (long long m = 0; m < n; ++m) reader.scalar(p.type);
          }
        } else if (role[k] == kColumn) {
          ply.columns[column++].values[i] = reader.scalar(p.type);
        } else if (role[k] == kVertex1 || role[k] == kVertex2) {
          const int v =
              static_cast<int>(reader.integer(p.type, -kIndexMax, kIndexMax, "edge vertex"));
          (role[k] == kVertex1 ? v1 : v2) = v;
        } else {
          reader.scalar(p.type);
        }
      }
      if (is_edge) ply.edges.emplace_back(v1, v2);
    }
  }
  reader.expectEnd();
  for (const auto& poly : ply.polygons)
    if (poly.size() == 3) ply.faces.push_back({poly[0], poly[1], poly[2]});
  return ply;
}

}  // namespace medskel
