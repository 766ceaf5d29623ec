#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** Writes `path` through a temporary file in the same folder that is renamed over `path` only
 *  once `write` has succeeded, so an interrupted or failed run never leaves a truncated file.
 *  Throws medskel::Error("<path>: ...") on failure, after removing the temporary file. */
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/** A PLY file in memory: named vertex columns, optional faces (vertex_indices) and edges
 *  (vertex1 vertex2). Writes binary little-endian PLY; reads ascii and binary PLY. */
class PlyData {
 public:
  enum class Type { Float32, Int32, Float64 };
  struct Column {
    std::string name;
    Type type;
    std::vector<double> values;
  };

  std::size_t num_vertices = 0;
  std::vector<Column> columns;
  std::vector<Face> faces;
  std::vector<std::vector<int>> polygons;  ///< faces as read, any size (reading only)
  std::vector<std::pair<int, int>> edges;

  void addColumn(const std::string& name, Type type, std::vector<double> values);
  template <typename Vec>
  void addColumn(const std::string& name, Type type, const Vec& values) {
    addColumn(name, type, std::vector<double>(values.begin(), values.end()));
  }
  /** The column `name`, or nullptr. */
  const Column* column(const std::string& name) const;

  void write(const std::string& path) const;
  /** Reads a PLY file (a regular file; see readRegularFile). Throws medskel::Error naming the
   *  path and the line (ascii) or byte offset (binary) of the problem. */
  static PlyData read(const std::string& path);
  /** The same from the file's bytes in memory; `name` stands for the path in messages. */
  static PlyData parse(const std::string& data, const std::string& name);
};

}  // namespace medskel
