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
  std::vector<std::string> warnings;
  std::string toString() const;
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
 * unused vertices, makes the orientation consistent and outward per component, and computes
 * angle-weighted vertex normals. `what` names the mesh in messages. Throws medskel::Error if
 * nothing usable is left. */
void cleanMesh(TriangleMesh& mesh, MeshCleaningReport& report, const std::string& what);

/** readMeshFile + checks (not empty, has faces) + cleanMesh. `file_bytes`, when given, receives
 *  the file as read (for its content hash, without reading it twice). */
TriangleMesh loadSurfaceMesh(const std::string& path, MeshCleaningReport* report = nullptr,
                             std::string* file_bytes = nullptr);

/** Writes `mesh` as .ply (binary), .obj or .off, chosen by extension, atomically. */
void saveMesh(const std::string& path, const TriangleMesh& mesh);

/** The extension of `path` in lower case ("" when the file name has none). */
std::string lowerExtension(const std::string& path);

/** True for the extensions readMeshFile understands (case-insensitive). */
bool isMeshFileName(const std::string& path);

}  // namespace medskel
