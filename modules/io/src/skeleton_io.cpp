#include "medskel/io/skeleton_io.h"

#include "medskel/common/error.h"
#include "medskel/io/ply.h"

namespace medskel {

namespace {
// Positions in float32, or in float64 where float32 would lose digits (far from the origin);
// directions (normals) always in float32.
void addXyz(PlyData& ply, const std::vector<Eigen::Vector3d>& v, const char* x, const char* y,
            const char* z, bool positions = true) {
  const char* names[3] = {x, y, z};
  const PlyData::Type type =
      positions && !localFrameOrigin(v).isZero() ? PlyData::Type::Float64 : PlyData::Type::Float32;
  for (int d = 0; d < 3; ++d) {
    std::vector<double> col(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) col[i] = v[i][d];
    ply.addColumn(names[d], type, std::move(col));
  }
}

std::vector<Eigen::Vector3d> readXyz(const PlyData& ply, const std::string& path,
                                     const char* x = "x", const char* y = "y",
                                     const char* z = "z") {
  const auto *cx = ply.column(x), *cy = ply.column(y), *cz = ply.column(z);
  if (!cx || !cy || !cz) throw Error(path + ": vertices lack " + x + ", " + y + " or " + z);
  std::vector<Eigen::Vector3d> v(ply.num_vertices);
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = Eigen::Vector3d(cx->values[i], cy->values[i], cz->values[i]);
  return v;
}

void checkFaces(const std::vector<Face>& faces, std::size_t n, const std::string& path) {
  for (const Face& f : faces)
    for (int k = 0; k < 3; ++k)
      if (f[k] < 0 || static_cast<std::size_t>(f[k]) >= n)
        throw Error(path + ": a face references vertex " + std::to_string(f[k]) + " outside the " +
                    std::to_string(n) + " vertices");
}
}  // namespace

void saveSurfaceSkeleton(const std::string& path, const SurfaceSkeletonMesh& ms) {
  PlyData ply;
  ply.num_vertices = ms.mesh.vertices.size();
  addXyz(ply, ms.mesh.vertices, "x", "y", "z");
  ply.addColumn("radius", PlyData::Type::Float32, ms.radius);
  ply.addColumn("importance", PlyData::Type::Float32, ms.importance);
  ply.faces = ms.mesh.faces;
  ply.write(path);
}

void saveCurveSkeleton(const std::string& path, const CurveSkeleton& cs) {
  PlyData ply;
  ply.num_vertices = cs.nodes.size();
  addXyz(ply, cs.nodes, "x", "y", "z");
  ply.addColumn("radius", PlyData::Type::Float32, cs.radius);
  ply.edges = cs.edges;
  ply.write(path);
}

void saveSurfaceWithMapping(const std::string& path, const TriangleMesh& surface,
                            const std::vector<int>* map) {
  PlyData ply;
  ply.num_vertices = surface.vertices.size();
  addXyz(ply, surface.vertices, "x", "y", "z");
  if (surface.normals.size() == surface.vertices.size())
    addXyz(ply, surface.normals, "nx", "ny", "nz", false);
  if (map) ply.addColumn("skeleton_node", PlyData::Type::Int32, *map);
  ply.faces = surface.faces;
  ply.write(path);
}

SurfaceSkeletonMesh loadSurfaceSkeleton(const std::string& path) {
  const PlyData ply = PlyData::read(path);
  SurfaceSkeletonMesh ms;
  ms.mesh.vertices = readXyz(ply, path);
  ms.mesh.faces = ply.faces;
  checkFaces(ms.mesh.faces, ms.mesh.vertices.size(), path);
  for (const char* name : {"importance", "radius"}) {
    const auto* c = ply.column(name);
    if (!c) throw Error(path + ": vertices lack the property '" + name + "'");
    (name[0] == 'i' ? ms.importance : ms.radius).assign(c->values.begin(), c->values.end());
  }
  return ms;
}

CurveSkeleton loadCurveSkeleton(const std::string& path) {
  const PlyData ply = PlyData::read(path);
  const auto *x = ply.column("x"), *y = ply.column("y"), *z = ply.column("z"),
             *r = ply.column("radius");
  if (!x || !y || !z) throw Error(path + ": a curve skeleton needs vertex x, y and z");
  CurveSkeleton s;
  for (std::size_t i = 0; i < ply.num_vertices; ++i) {
    s.nodes.emplace_back(x->values[i], y->values[i], z->values[i]);
    s.radius.push_back(r ? r->values[i] : 0.0);
  }
  const int n = static_cast<int>(ply.num_vertices);
  for (const auto& e : ply.edges) {
    if (e.first < 0 || e.first >= n || e.second < 0 || e.second >= n)
      throw Error(path + ": edge (" + std::to_string(e.first) + ", " + std::to_string(e.second) +
                  ") references a node outside the " + std::to_string(n) + " nodes");
    s.edges.push_back(e);
  }
  return s;
}

TriangleMesh loadSurfaceWithMapping(const std::string& path, std::vector<int>* vertex_to_node) {
  const PlyData ply = PlyData::read(path);
  TriangleMesh m;
  m.vertices = readXyz(ply, path);
  if (ply.column("nx")) m.normals = readXyz(ply, path, "nx", "ny", "nz");
  m.faces = ply.faces;
  checkFaces(m.faces, m.vertices.size(), path);
  if (vertex_to_node) {
    vertex_to_node->clear();
    if (const auto* c = ply.column("skeleton_node"))
      for (double v : c->values) vertex_to_node->push_back(static_cast<int>(v));
  }
  return m;
}

}  // namespace medskel
