#pragma once
// Save and load of the pipeline's mesh and graph outputs (PLY, written atomically). The savers
// write positions in single precision, or in double where a shape lies so far from the world
// origin that float32 would lose digits (localFrameOrigin() is not zero); the loaders read
// either. Every loader throws medskel::Error naming the file and what is missing or wrong.
#include <string>
#include <vector>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/surface_skeleton_mesh.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** surface_skeleton.ply / curve_skeleton_mesh.ply: vertex x y z radius importance, faces. */
void saveSurfaceSkeleton(const std::string& path, const SurfaceSkeletonMesh& ms);
/** Reads what saveSurfaceSkeleton wrote (source_point is left empty: it is not stored). */
SurfaceSkeletonMesh loadSurfaceSkeleton(const std::string& path);

/** curve_skeleton.ply: vertex x y z radius, edge vertex1 vertex2. */
void saveCurveSkeleton(const std::string& path, const CurveSkeleton& cs);
/** Reads a curve_skeleton.ply (radius 0 where the file has none; vertex_to_node left empty). */
CurveSkeleton loadCurveSkeleton(const std::string& path);

/** surface.ply, the mesh the pipeline used: x y z nx ny nz, plus skeleton_node when
 *  `vertex_to_node` is given. */
void saveSurfaceWithMapping(const std::string& path, const TriangleMesh& surface,
                            const std::vector<int>* vertex_to_node);
/** Reads a surface.ply: the mesh (normals when the file has them) and, when `vertex_to_node` is
 *  given, the skeleton_node column (empty when the file has none). */
TriangleMesh loadSurfaceWithMapping(const std::string& path,
                                    std::vector<int>* vertex_to_node = nullptr);

}  // namespace medskel
