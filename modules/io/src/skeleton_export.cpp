#include "medskel/io/skeleton_export.h"

#include <charconv>
#include <cmath>
#include <ostream>

#include "medskel/common/error.h"
#include "medskel/io/skeleton_io.h"

namespace medskel {

std::string shortestNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void saveVtp(const std::string& path, const PlyData& data, bool node_ids) {
  writeFileAtomically(path, [&](std::ostream& out) {
    const auto *x = data.column("x"), *y = data.column("y"), *z = data.column("z");
    if (!x || !y || !z) throw Error(path + ": no vertex positions to write");
    const std::size_t n = data.num_vertices;
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n"
        << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"0\" NumberOfLines=\""
        << data.edges.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << data.faces.size()
        << "\">\n<PointData>\n";
    auto values = [&](const std::vector<double>& v) {
      for (std::size_t i = 0; i < v.size(); ++i)
        out << (i % 8 ? " " : "\n") << shortestNumber(v[i]);
      out << "\n";
    };
    const auto *nx = data.column("nx"), *ny = data.column("ny"), *nz = data.column("nz");
    if (nx && ny && nz) {
      out << "<DataArray type=\"Float32\" Name=\"Normals\" NumberOfComponents=\"3\" "
             "format=\"ascii\">";
      std::vector<double> v;
      for (std::size_t i = 0; i < n; ++i)
        v.insert(v.end(), {nx->values[i], ny->values[i], nz->values[i]});
      values(v);
      out << "</DataArray>\n";
    }
    for (const auto& c : data.columns) {
      if (c.name == "x" || c.name == "y" || c.name == "z" || c.name == "nx" || c.name == "ny" ||
          c.name == "nz")
        continue;
      out << "<DataArray type=\""
          << (c.type == PlyData::Type::Int32     ? "Int32"
              : c.type == PlyData::Type::Float64 ? "Float64"
                                                 : "Float32")
          << "\" Name=\"" << c.name << "\" format=\"ascii\">";
      values(c.values);
      out << "</DataArray>\n";
    }
    if (node_ids) {
      std::vector<double> ids(n);
      for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<double>(i);
      out << "<DataArray type=\"Int32\" Name=\"node_id\" format=\"ascii\">";
      values(ids);
      out << "</DataArray>\n";
    }
    out << "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
           "format=\"ascii\">";
    std::vector<double> xyz;
    xyz.reserve(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      xyz.insert(xyz.end(), {x->values[i], y->values[i], z->values[i]});
    values(xyz);
    out << "</DataArray>\n</Points>\n";
    auto cells = [&](const char* tag, std::size_t count, int size, auto corner) {
      out << "<" << tag << ">\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">";
      std::vector<double> conn, offsets;
      for (std::size_t i = 0; i < count; ++i) {
        for (int k = 0; k < size; ++k) conn.push_back(corner(i, k));
        offsets.push_back(static_cast<double>((i + 1) * size));
      }
      values(conn);
      out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">";
      values(offsets);
      out << "</DataArray>\n</" << tag << ">\n";
    };
    cells("Lines", data.edges.size(), 2, [&](std::size_t i, int k) {
      return static_cast<double>(k ? data.edges[i].second : data.edges[i].first);
    });
    cells("Polys", data.faces.size(), 3,
          [&](std::size_t i, int k) { return static_cast<double>(data.faces[i][k]); });
    out << "</Piece>\n</PolyData>\n</VTKFile>\n";
  });
}

SkeletonForest saveSwc(const std::string& path, const CurveSkeleton& s) {
  const SkeletonForest forest = skeletonForest(s);
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# curve skeleton written by medskel: " << s.nodes.size() << " nodes, " << forest.trees
        << " tree(s)\n"
        << "# columns: id type x y z radius parent (type 0: undefined; parent -1: a root)\n";
    // SWC ids follow the breadth-first order, so every parent precedes its children.
    std::vector<int> id(s.nodes.size());
    for (std::size_t k = 0; k < forest.order.size(); ++k)
      id[forest.order[k]] = static_cast<int>(k) + 1;
    if (!forest.cut_edges.empty()) {
      out << "# the graph has " << forest.cut_edges.size()
          << " cycle(s); SWC holds trees, so these edges "
          << "(ids as below) are left out:";
      for (const auto& e : forest.cut_edges) out << " " << id[e.first] << "-" << id[e.second];
      out << "\n";
    }
    for (int v : forest.order) {
      const auto& p = s.nodes[v];
      out << id[v] << " 0 " << shortestNumber(p.x()) << " " << shortestNumber(p.y()) << " "
          << shortestNumber(p.z()) << " " << shortestNumber(s.radius.empty() ? 0.0 : s.radius[v])
          << " " << (forest.parent[v] < 0 ? -1 : id[forest.parent[v]]) << "\n";
    }
  });
  return forest;  // cut edges as node indices (the file names them by SWC id)
}

void saveGraphMl(const std::string& path, const CurveSkeleton& s) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">\n";
    for (const char* k : {"x", "y", "z", "radius"})
      out << "  <key id=\"" << k << "\" for=\"node\" attr.name=\"" << k
          << "\" attr.type=\"double\"/>\n";
    out << "  <key id=\"length\" for=\"edge\" attr.name=\"length\" attr.type=\"double\"/>\n"
        << "  <graph id=\"curve_skeleton\" edgedefault=\"undirected\">\n";
    for (std::size_t i = 0; i < s.nodes.size(); ++i) {
      const auto& p = s.nodes[i];
      out << "    <node id=\"n" << i << "\"><data key=\"x\">" << shortestNumber(p.x())
          << "</data><data key=\"y\">" << shortestNumber(p.y()) << "</data><data key=\"z\">"
          << shortestNumber(p.z()) << "</data><data key=\"radius\">"
          << shortestNumber(s.radius.empty() ? 0.0 : s.radius[i]) << "</data></node>\n";
    }
    for (const auto& e : s.edges)
      out << "    <edge source=\"n" << e.first << "\" target=\"n" << e.second
          << "\"><data key=\"length\">"
          << shortestNumber((s.nodes[e.first] - s.nodes[e.second]).norm()) << "</data></edge>\n";
    out << "  </graph>\n</graphml>\n";
  });
}

void savePolylines(const std::string& path, const CurveSkeleton& s) {
  const SkeletonBranches b = skeletonBranches(s);
  writeFileAtomically(path, [&](std::ostream& out) {
    for (const auto& branch : b.branches) {
      out << branch.nodes.size();
      for (int v : branch.nodes)
        out << " " << shortestNumber(s.nodes[v].x()) << " " << shortestNumber(s.nodes[v].y()) << " "
            << shortestNumber(s.nodes[v].z());
      out << "\n";
    }
  });
}

const std::vector<std::string>& exportFormats() {
  static const std::vector<std::string> formats = {"vtp", "swc", "graphml", "polyline"};
  return formats;
}

std::vector<std::string> exportFiles(const std::string& format) {
  if (format == "vtp")
    return {"surface.vtp", "surface_skeleton.vtp", "curve_skeleton_mesh.vtp", "curve_skeleton.vtp"};
  if (format == "swc") return {"curve_skeleton.swc"};
  if (format == "graphml") return {"curve_skeleton.graphml"};
  if (format == "polyline") return {"curve_skeleton.polylines.txt"};
  return {};
}

ExportResult exportOutputs(const std::string& dir, const std::string& format) {
  ExportResult r;
  if (format == "vtp") {
    for (const char* stem :
         {"surface", "surface_skeleton", "curve_skeleton_mesh", "curve_skeleton"}) {
      const std::string name = std::string(stem) + ".vtp";
      saveVtp(dir + "/" + name, PlyData::read(dir + "/" + stem + ".ply"),
              std::string(stem) == "curve_skeleton");
      r.files.push_back(name);
    }
    return r;
  }
  if (format != "swc" && format != "graphml" && format != "polyline") {
    std::string known;
    for (const auto& f : exportFormats()) known += (known.empty() ? "" : ", ") + f;
    throw Error("unknown export format '" + format + "' (known: " + known + ")");
  }
  const CurveSkeleton s = loadCurveSkeleton(dir + "/curve_skeleton.ply");
  r.files = exportFiles(format);
  const std::string path = dir + "/" + r.files[0];
  if (format == "swc")
    r.swc_cut_edges = saveSwc(path, s).cut_edges;
  else if (format == "graphml")
    saveGraphMl(path, s);
  else
    savePolylines(path, s);
  return r;
}

}  // namespace medskel
