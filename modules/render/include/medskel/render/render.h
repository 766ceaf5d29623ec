#pragma once
#include "medskel/common/point_types.h"
#include "medskel/common/triangle_mesh.h"
#include "medskel/curve_skeleton/curve_skeleton_graph.h"
#include "medskel/surface_skeleton/surface_skeleton_reconstruction.h"

#include <pcl/point_cloud.h>

#include <string>
#include <vector>

namespace medskel {

struct RenderOptions {
  int width = 1200;
  int height = 900;
  double azimuth_deg = 35;    ///< fixed viewpoint, around the up axis (z)
  double elevation_deg = 25;
};

/** Pictures like the paper's Figure 1, rendered off-screen with VTK through an X display (a
 *  private Xvfb when DISPLAY is unset, see ensureXDisplay) into `out_dir`:
 *  - surface_skeleton.png: the surface-skeleton mesh, shaded;
 *  - medial_points.png: the medial points coloured by importance, blue (low) to red (high);
 *  - curve_skeleton.png: the curve-skeleton graph as tubes with balls at its nodes, inside the
 *    translucent input surface.
 *  Returns the files written (atomically). Throws medskel::Error when it cannot render. */
std::vector<std::string> renderPictures(const std::string& out_dir, const TriangleMesh& surface,
                                        const SurfaceSkeletonMesh& surface_skeleton,
                                        const pcl::PointCloud<MedialPoint>& medial,
                                        const CurveSkeleton& curve_skeleton,
                                        const RenderOptions& options = RenderOptions());

/** The blue-to-red colour of importance `t` in [0, 1] (the colour map of medial_points.png). */
void importanceColour(double t, double rgb[3]);

}  // namespace medskel
