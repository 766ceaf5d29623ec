#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace medskel {

using Face = std::array<int, 3>;

/** An indexed triangle mesh: the plain structure the numerical kernels work on.
 *  vertices: #V positions; faces: #F index triples, counter-clockwise seen from outside;
 *  normals: #V outward unit vertex normals, or empty until computeVertexNormals(). */
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Face> faces;
  std::vector<Eigen::Vector3d> normals;

  std::size_t numVertices() const { return vertices.size(); }
  std::size_t numFaces() const { return faces.size(); }
};

/** Compressed vertex adjacency of a triangle mesh (CSR). For vertex v, its neighbours are
 *  neighbours[neighbour_offsets[v] .. neighbour_offsets[v+1]) and its incident faces are
 *  vertex_faces[face_offsets[v] .. face_offsets[v+1]). Neighbours are sorted ascending. */
struct MeshAdjacency {
  std::vector<int> neighbour_offsets;
  std::vector<int> neighbours;
  std::vector<int> face_offsets;
  std::vector<int> vertex_faces;

  int degree(int v) const { return neighbour_offsets[v + 1] - neighbour_offsets[v]; }
};

MeshAdjacency buildAdjacency(const TriangleMesh& mesh);

/** The one CSR builder: from (key, value) pairs with keys in [0, n), offsets (n + 1) and the
 *  values grouped by key, each key's values in the pairs' order. */
void buildCsr(int n, const std::vector<std::pair<int, int>>& pairs, std::vector<int>& offsets,
              std::vector<int>& values);

/** One undirected edge with the number of faces that use it. */
struct MeshEdge {
  int a, b;  ///< a < b
  int face_count;
};
std::vector<MeshEdge> computeEdges(const TriangleMesh& mesh);

/** Component label per vertex (over face connectivity; isolated vertices get their own). */
std::vector<int> vertexComponents(const TriangleMesh& mesh, int* num_components);

struct MeshStatistics {
  long vertices = 0, faces = 0, edges = 0;
  int components = 0;  ///< faces joined across shared edges (a pinch vertex does not join)
  long boundary_edges = 0, nonmanifold_edges = 0;
  /** Vertices where two or more fans of faces meet only at the vertex (a pinch). */
  long nonmanifold_vertices = 0;
  /** V - E + F with every pinch vertex counted once per fan (the surface it bounds). */
  long euler_characteristic = 0;
  /** (2C - chi)/2 for a closed mesh without non-manifold edges (pinch vertices split);
   *  -1 when undefined (boundary or non-manifold edges). */
  int genus = -1;
  std::string toString() const;
};
MeshStatistics computeStatistics(const TriangleMesh& mesh);

/** Outward unit vertex normals weighted by the incident corner angles (Thürmer & Wüthrich). */
void computeVertexNormals(TriangleMesh& mesh);

/** Axis-aligned bounding-box diagonal length: the scale all relative parameters refer to. */
double boundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points);

/** How many bounding-box diagonals from the world origin a shape may lie before the stages,
 *  which store positions in single precision, work in a local frame instead: at 100 diagonals
 *  float32 rounds a coordinate by at most 6e-6 of the diagonal. */
constexpr double kLocalFrameDistance = 100.0;

/** The origin of the local frame for `points`: the centre of their bounding box when a corner of
 *  the box lies farther than kLocalFrameDistance diagonals from the world origin (a scan in map
 *  coordinates, a part placed in a large assembly), else exactly zero (no translation). */
Eigen::Vector3d localFrameOrigin(const std::vector<Eigen::Vector3d>& points);

/** The origin of the frame the stages compute in: the centre of the bounding box of `points`,
 *  rounded to the nearest multiple of h, the largest power of two not above 1/8 of the
 *  diagonal (so zero for a shape whose centre lies within h/2 of the world origin). Rounded so
 *  that translating a shape by a multiple of h moves its origin by exactly that much
 *  ((3e5, 5e6, 10) is one for any shape under 32 units across). When the translation adds
 *  exactly (coordinates on a fixed-point grid fine enough for the offset: 2^-29 units below
 *  2^23; a float32 coordinate of magnitude 2^-6 or more is on it), the stages see the same
 *  numbers in their frame and give the same skeleton, bit for bit, translated. Zero for an
 *  empty or degenerate point set. `far`, if given, receives whether localFrameOrigin would be
 *  non-zero (the same box, scanned once). */
Eigen::Vector3d frameOrigin(const std::vector<Eigen::Vector3d>& points, bool* far = nullptr);

/** Signed volume enclosed by the mesh (positive for an outward-oriented closed surface). */
double signedVolume(const TriangleMesh& mesh);

double meanEdgeLength(const TriangleMesh& mesh);

}  // namespace medskel
