#pragma once
#include <string>
#include <utility>
#include <vector>

#include "medskel/common/curve_skeleton.h"
#include "medskel/io/ply.h"

namespace medskel {

/** VTK XML PolyData (.vtp, ASCII) of a PLY in memory: its vertices as points, faces as polys,
 *  edges as lines, every other vertex column as point data (nx ny nz as one 3-component
 *  "Normals" array); with `node_ids`, a point-data array "node_id" = the point's index.
 *  ParaView, 3D Slicer and PyVista open it. Written atomically. */
void saveVtp(const std::string& path, const PlyData& data, bool node_ids = false);

/** SWC (neuroscience, animation tools): one tree per component, rooted at its lowest node,
 *  lines "id type x y z radius parent" with ids from 1 and parents listed first (type 0,
 *  undefined); a graph with cycles is cut at the fewest edges (skeletonForest), which are
 *  listed in the header comments and returned. */
SkeletonForest saveSwc(const std::string& path, const CurveSkeleton& skeleton);

/** GraphML (networkx, Gephi, yEd): undirected graph, node data x y z radius, edge data length. */
void saveGraphMl(const std::string& path, const CurveSkeleton& skeleton);

/** CGAL's polyline text format: one branch per line, "n x1 y1 z1 ... xn yn zn"
 *  (skeletonBranches; a closed branch repeats its first point). */
void savePolylines(const std::string& path, const CurveSkeleton& skeleton);

/** The export formats of an output folder and the files each writes there:
 *  vtp: surface.vtp, surface_skeleton.vtp, curve_skeleton_mesh.vtp, curve_skeleton.vtp;
 *  swc: curve_skeleton.swc; graphml: curve_skeleton.graphml; polyline:
 * curve_skeleton.polylines.txt. */
const std::vector<std::string>& exportFormats();
std::vector<std::string> exportFiles(const std::string& format);

struct ExportResult {
  std::vector<std::string> files;                  ///< written, relative to the folder
  std::vector<std::pair<int, int>> swc_cut_edges;  ///< edges SWC left out (cycles), if swc
};

/** Writes `format` (one of exportFormats()) from the PLY outputs in `dir` into `dir`. Throws
 *  medskel::Error naming the format or the file that is missing or unreadable. */
ExportResult exportOutputs(const std::string& dir, const std::string& format);

/** Shortest decimal text that reads back as exactly `v` ("0.1", not "0.10000000000000001"). */
std::string shortestNumber(double v);

}  // namespace medskel
