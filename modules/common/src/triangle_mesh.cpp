#include "medskel/common/triangle_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

#include "medskel/common/geometry.h"
#include "medskel/common/union_find.h"

namespace medskel {

void buildCsr(int n, const std::vector<std::pair<int, int>>& pairs, std::vector<int>& offsets,
              std::vector<int>& values) {
  offsets.assign(n + 1, 0);
  for (const auto& kv : pairs) ++offsets[kv.first + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  values.resize(pairs.size());
  std::vector<int> cursor(offsets.begin(), offsets.end() - 1);
  for (const auto& kv : pairs) values[cursor[kv.first]++] = kv.second;
}

MeshAdjacency buildAdjacency(const TriangleMesh& mesh) {
  const int n = static_cast<int>(mesh.vertices.size());
  MeshAdjacency adj;
  std::vector<std::pair<int, int>> vf;
  vf.reserve(mesh.faces.size() * 3);
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f)
    for (int k = 0; k < 3; ++k) vf.emplace_back(mesh.faces[f][k], f);
  buildCsr(n, vf, adj.face_offsets, adj.vertex_faces);

  std::vector<std::pair<int, int>> vv;
  vv.reserve(mesh.faces.size() * 6);
  for (const Face& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      vv.emplace_back(f[k], f[(k + 1) % 3]);
      vv.emplace_back(f[(k + 1) % 3], f[k]);
    }
  std::sort(vv.begin(), vv.end());
  vv.erase(std::unique(vv.begin(), vv.end()), vv.end());
  buildCsr(n, vv, adj.neighbour_offsets, adj.neighbours);
  return adj;
}

std::vector<MeshEdge> computeEdges(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> half;
  half.reserve(mesh.faces.size() * 3);
  for (const Face& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      half.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(half.begin(), half.end());
  std::vector<MeshEdge> edges;
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && half[j] == half[i]) ++j;
    edges.push_back({half[i].first, half[i].second, static_cast<int>(j - i)});
    i = j;
  }
  return edges;
}

std::vector<int> vertexComponents(const TriangleMesh& mesh, int* num_components) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const Face& f : mesh.faces) {
    const int r0 = findRoot(parent, f[0]);
    for (int k = 1; k < 3; ++k) {
      const int rk = findRoot(parent, f[k]);
      if (rk != r0) parent[rk] = r0;
    }
  }
  std::vector<int> label(n, -1), root_label(n, -1);
  int count = 0;
  for (int v = 0; v < n; ++v) {
    const int r = findRoot(parent, v);
    if (root_label[r] < 0) root_label[r] = count++;
    label[v] = root_label[r];
  }
  if (num_components) *num_components = count;
  return label;
}

MeshStatistics computeStatistics(const TriangleMesh& mesh) {
  MeshStatistics s;
  s.vertices = static_cast<long>(mesh.vertices.size());
  s.faces = static_cast<long>(mesh.faces.size());
  const int nf = static_cast<int>(mesh.faces.size());
  // Half-edges sorted by undirected edge: one run per edge, its faces side by side.
  struct Half {
    int lo, hi, face, corner_lo, corner_hi;  // corners (3 f + k) of the face at lo and at hi
  };
  std::vector<Half> half;
  half.reserve(static_cast<std::size_t>(nf) * 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      const int ca = 3 * f + k, cb = 3 * f + (k + 1) % 3;
      half.push_back(a < b ? Half{a, b, f, ca, cb} : Half{b, a, f, cb, ca});
    }
  std::sort(half.begin(), half.end(), [](const Half& p, const Half& q) {
    return p.lo != q.lo ? p.lo < q.lo : p.hi != q.hi ? p.hi < q.hi : p.face < q.face;
  });
  // Corners of one vertex joined across the edges their faces share: each class is one fan of
  // faces around the vertex. A vertex with two fans (two cones touching at a tip) is two
  // vertices of the surface for the Euler characteristic; faces joined across edges are the
  // surface's components.
  std::vector<int> corner_parent(static_cast<std::size_t>(nf) * 3), face_parent(nf);
  std::iota(corner_parent.begin(), corner_parent.end(), 0);
  std::iota(face_parent.begin(), face_parent.end(), 0);
  auto join = [](std::vector<int>& parent, int a, int b) {
    a = findRoot(parent, a);
    b = findRoot(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    ++s.edges;
    if (j - i == 1) ++s.boundary_edges;
    if (j - i > 2) ++s.nonmanifold_edges;
    for (std::size_t k = i + 1; k < j; ++k) {
      join(corner_parent, half[i].corner_lo, half[k].corner_lo);
      join(corner_parent, half[i].corner_hi, half[k].corner_hi);
      join(face_parent, half[i].face, half[k].face);
    }
    i = j;
  }
  std::vector<int> fans(mesh.vertices.size(), 0);
  for (int c = 0; c < 3 * nf; ++c)
    if (findRoot(corner_parent, c) == c) ++fans[mesh.faces[c / 3][c % 3]];
  long surface_vertices = 0;
  for (int n : fans) {
    surface_vertices += std::max(n, 1);  // a vertex no face uses still counts once
    if (n > 1) ++s.nonmanifold_vertices;
  }
  int face_components = 0;
  for (int f = 0; f < nf; ++f)
    if (findRoot(face_parent, f) == f) ++face_components;
  long isolated = 0;
  for (int n : fans) isolated += n == 0 ? 1 : 0;
  s.components = face_components + static_cast<int>(isolated);
  s.euler_characteristic = surface_vertices - s.edges + s.faces;
  if (s.boundary_edges == 0 && s.nonmanifold_edges == 0)
    s.genus = static_cast<int>((2L * s.components - s.euler_characteristic) / 2);
  return s;
}

std::string MeshStatistics::toString() const {
  std::ostringstream o;
  o << vertices << " vertices, " << faces << " faces, " << components << " component(s), "
    << boundary_edges << " boundary edge(s), " << nonmanifold_edges << " non-manifold edge(s)";
  if (nonmanifold_vertices)
    o << ", " << nonmanifold_vertices << " non-manifold vertex(es) (split for the genus)";
  o << ", Euler characteristic " << euler_characteristic;
  if (genus >= 0) o << ", genus " << genus;
  return o.str();
}

void computeVertexNormals(TriangleMesh& mesh) {
  mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const Face& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (len <= 0.0) continue;
    n /= len;
    mesh.normals[f[0]] += cornerAngle(a, b, c) * n;
    mesh.normals[f[1]] += cornerAngle(b, c, a) * n;
    mesh.normals[f[2]] += cornerAngle(c, a, b) * n;
  }
  for (auto& n : mesh.normals) {
    const double len = n.norm();
    if (len > 0.0) n /= len;
  }
}

namespace {
// The corners of the axis-aligned bounding box of a non-empty point set.
std::pair<Eigen::Vector3d, Eigen::Vector3d> boxCorners(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

// Whether a corner of the box (lo, hi) lies farther than kLocalFrameDistance diagonals from
// the world origin.
bool farFromOrigin(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double reach = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  return reach > kLocalFrameDistance * (hi - lo).norm();
}
}  // namespace

double boundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  const auto [lo, hi] = boxCorners(points);
  return (hi - lo).norm();
}

Eigen::Vector3d localFrameOrigin(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return Eigen::Vector3d::Zero();
  const auto [lo, hi] = boxCorners(points);
  return farFromOrigin(lo, hi) ? Eigen::Vector3d(0.5 * (lo + hi)) : Eigen::Vector3d::Zero();
}

Eigen::Vector3d frameOrigin(const std::vector<Eigen::Vector3d>& points, bool* far) {
  if (far) *far = false;
  if (points.empty()) return Eigen::Vector3d::Zero();
  const auto [lo, hi] = boxCorners(points);
  if (far) *far = farFromOrigin(lo, hi);
  const double eighth = (hi - lo).norm() / 8;
  if (!(eighth > 0) || !std::isfinite(eighth) || !lo.allFinite() || !hi.allFinite())
    return Eigen::Vector3d::Zero();
  const double h = std::ldexp(1.0, std::ilogb(eighth));  // a power of two: c / h is exact
  Eigen::Vector3d origin;
  for (int k = 0; k < 3; ++k)
    // floor(x + 1/2), not round(): round() breaks ties away from zero, which would make the
    // origins of a shape and its translate differ by h at a tie.
    origin[k] = h * std::floor(0.5 * (lo[k] + hi[k]) / h + 0.5);
  return origin;
}

double signedVolume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const Face& f : mesh.faces)
    v += mesh.vertices[f[0]].dot(mesh.vertices[f[1]].cross(mesh.vertices[f[2]]));
  return v / 6.0;
}

double meanEdgeLength(const TriangleMesh& mesh) {
  double sum = 0.0;
  long count = 0;
  for (const Face& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      sum += (mesh.vertices[f[k]] - mesh.vertices[f[(k + 1) % 3]]).norm();
      ++count;
    }
  return count ? sum / count : 0.0;
}

}  // namespace medskel
