#pragma once
#include <pcl/point_cloud.h>

#include <array>
#include <string>
#include <vector>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/point_types.h"
#include "medskel/common/surface_skeleton_mesh.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {

struct RenderOptions {
  int width = 1200;
  int height = 900;
  /// The viewpoint, relative to the input's principal axes (longest across the picture, second
  /// up it, looking along the third): a turn about the up axis, then a tilt towards it.
  double azimuth_deg = 30;
  double elevation_deg = 20;
  /// Importance percentiles mapped to the two ends of the colour ramp (values outside are
  /// clamped), so a few extreme values do not wash the rest into one colour.
  double low_percentile = 2;
  double high_percentile = 98;
};

/** Fraction of a picture's width the colour legend takes at its right. */
constexpr double kLegendWidth = 0.14;

/** Pictures like the paper's Figure 1, rendered off-screen with VTK through an X display (a
 *  private Xvfb when DISPLAY is unset, see ensureXDisplay) into `out_dir`, all framed alike:
 *  the input's principal axes, fitted to the frame in parallel projection (principalViewFrame);
 *  - surface_skeleton.png: the surface-skeleton mesh coloured by importance inside the
 *    translucent input, its collapsed parts (a torus's is a circle) drawn as tubes, with the
 *    colour legend;
 *  - medial_points.png: the medial points coloured by importance, blue (low) to red (high),
 *    inside the translucent input, with the colour legend;
 *  - curve_skeleton.png: the curve-skeleton graph as tubes with balls at its nodes, inside the
 *    translucent input.
 *  Colours span the importance percentiles of RenderOptions. Returns the files written
 *  (atomically). Throws medskel::Error when it cannot render. */
std::vector<std::string> renderPictures(const std::string& out_dir, const TriangleMesh& surface,
                                        const SurfaceSkeletonMesh& surface_skeleton,
                                        const pcl::PointCloud<MedialPoint>& medial,
                                        const CurveSkeleton& curve_skeleton,
                                        const RenderOptions& options = RenderOptions());

/** The blue-to-red colour of importance `t` in [0, 1] (the colour map of the pictures). */
void importanceColour(double t, double rgb[3]);

/** The value range the colour ramp spans. */
struct ColourRange {
  double low = 0, high = 1;
};

/** The `low_percent` and `high_percent` percentiles of the finite `values` (linear
 *  interpolation between order statistics); when they coincide, the full range (or [v, v+1]). */
ColourRange percentileRange(std::vector<double> values, double low_percent, double high_percent);

/** A camera frame for `points`: `right` along the longest principal axis and `up` along the
 *  second, both turned by azimuth and elevation; `back` points towards the viewer. `centre` is
 *  the middle of the points' extent in that frame; width, height, depth their extents. */
struct ViewFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d right = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitZ(),
                  back = -Eigen::Vector3d::UnitY();
  double width = 1, height = 1, depth = 1;
};
ViewFrame principalViewFrame(const std::vector<Eigen::Vector3d>& points, double azimuth_deg,
                             double elevation_deg);

/** Where `mesh` has collapsed to a curve: the longest edges of its triangles whose height is
 *  below `thinness` x that edge, between two vertices whose whole fans are that thin (area below
 *  thinness/2 x the sum of their triangles' squared longest edges); each once as (smaller,
 *  larger) vertex index, sorted. */
std::vector<std::array<int, 2>> curveLikeEdges(const TriangleMesh& mesh, double thinness);

}  // namespace medskel
