#pragma once
#include <string>
#include <vector>

#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** What loadSurfaceMesh did to the file's mesh to make it usable. */
struct MeshCleaningReport {
  long input_vertices = 0, input_faces = 0;
  long triangulated_polygons = 0;  ///< polygons with more than 3 corners, fan-triangulated
  long merged_vertices = 0;        ///< coincident vertices on boundary edges stitched into one
  long flipped_edges = 0;          ///< edges flipped to remove a zero-area face (T-junction sliver)
  long collapsed_vertices = 0;     ///< zero-length edges collapsed (coincident corners of a face)
  long collapsed_faces = 0;        ///< faces removed by those collapses
  long dropped_degenerate_faces =
      0;  ///< faces with a repeated vertex, or zero area and not repairable
  long dropped_duplicate_faces = 0;  ///< the same three vertices twice
  long dropped_unused_vertices = 0;  ///< vertices no face uses
  long flipped_faces = 0;            ///< faces flipped to make the orientation consistent/outward
  long split_edges = 0;     ///< non-manifold edges (3+ faces) whose faces were paired apart
  long split_vertices = 0;  ///< vertex copies made so that every vertex has one fan of faces
  long filled_holes = 0;    ///< boundary loops closed (perimeter <= max_hole_perimeter)
  std::vector<std::string> warnings;
  std::string toString() const;
};

/** How cleanMesh treats open meshes, with its default (config section `mesh`). */
struct MeshCleaningParameters {
  /// Holes (boundary loops) with a perimeter of at most this x the bounding-box diagonal are
  /// filled; larger ones stay open, with a warning. [0, 10]; 0 = fill none.
  double max_hole_perimeter = 0.1;

  template <class V>
  static void describe(V&& v) {
    v("max_hole_perimeter", &MeshCleaningParameters::max_hole_perimeter, 0, 10, false);
  }
};

/** Reads .ply (ascii or binary), .obj, .off and .stl (ascii or binary) into a raw mesh: no
 *  cleaning. Throws medskel::Error("<path>: <problem>") for a missing or unreadable file, an
 *  unknown extension, a malformed file, an index out of range or a non-finite coordinate. */
TriangleMesh readMeshFile(const std::string& path, long* triangulated_polygons = nullptr,
                          std::string* file_bytes = nullptr);

/** readMeshFile() on the bytes of a file in memory: `format` is "ply", "obj", "off" or "stl",
 *  `name` stands for the path in messages. */
TriangleMesh parseMeshData(const std::string& data, const std::string& format,
                           const std::string& name, long* triangulated_polygons = nullptr);

/** Merges exact duplicate vertices that lie on boundary edges (a soup or a seam; coincident
 *  vertices inside a closed surface stay distinct), drops faces with a repeated vertex, removes
 *  zero-area faces without opening the surface (edge flip or collapse; what cannot be repaired
 *  is dropped, with a warning if a closed input's topology changed), drops duplicate faces and
 * unused vertices, splits non-manifold edges (their faces paired by angle about the edge) and
 * non-manifold vertices (one copy per fan), makes the orientation consistent and outward per
 * component, fills holes up to params.max_hole_perimeter, and computes angle-weighted vertex
 * normals. Each repair is reported as a warning line. `what` names the mesh in messages.
 * Throws medskel::Error if nothing usable is left. */
void cleanMesh(TriangleMesh& mesh, MeshCleaningReport& report, const std::string& what,
               const MeshCleaningParameters& params = MeshCleaningParameters());

/** readMeshFile + checks (not empty, has faces) + cleanMesh. `file_bytes`, when given, receives
 *  the file as read (for its content hash, without reading it twice). */
TriangleMesh loadSurfaceMesh(const std::string& path, MeshCleaningReport* report = nullptr,
                             std::string* file_bytes = nullptr,
                             const MeshCleaningParameters& params = MeshCleaningParameters());

/** Writes `mesh` as .ply (binary), .obj or .off, chosen by extension, atomically. */
void saveMesh(const std::string& path, const TriangleMesh& mesh);

/** The extension of `path` in lower case ("" when the file name has none). */
std::string lowerExtension(const std::string& path);

/** True for the extensions readMeshFile understands (case-insensitive). */
bool isMeshFileName(const std::string& path);

}  // namespace medskel
