#pragma once
#include <functional>

#include "medskel/common/point_set.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {
namespace shapes {

/** Closed, outward-oriented triangle meshes of shapes whose skeletons are known in closed form
 *  (docs/algorithms.md). Normals are computed. Sizes are in the shapes' own units. */

/** Sphere of radius R: icosahedron subdivided `subdivisions` times (10*4^k+2 vertices). */
TriangleMesh sphere(double R, int subdivisions);

/** Ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1: a subdivided icosphere, scaled. */
TriangleMesh ellipsoid(double a, double b, double c, int subdivisions);

/** Ellipsoid as a surface of revolution grid with `segments` around z and `rings` from pole to
 *  pole: any vertex count (segments*(rings-1)+2), used for benchmarks of growing size. */
TriangleMesh ellipsoidUV(double a, double b, double c, int segments, int rings);

/** Torus of tube radius r around the circle of radius R in z = 0. `grading` > 1 spaces the
 *  major segments unevenly, the longest `grading` times the shortest (irregular triangles). */
TriangleMesh torus(double R, double r, int major_segments, int minor_segments, double grading = 1);

/** Genus 0: the torus (R, r) with a gap cut across its tube, the chord between the two end
 *  planes `gap` at radius R, each end closed by a flat disc (cap_rings rings): two parts closer
 *  than a reconstruction resolves where the gap is narrow. */
TriangleMesh splitRing(double R, double r, double gap, int major_segments, int minor_segments,
                       int cap_rings);

/** Capsule: points within r of the segment from (0,0,-h) to (0,0,h). */
TriangleMesh capsule(double r, double h, int segments, int cap_rings, int body_rings);

/** Closed cylinder of radius r, axis z in [-h, h], flat caps. */
TriangleMesh cylinder(double r, double h, int segments, int body_rings, int cap_rings);

/** Box [-a,a] x [-b,b] x [-c,c], faces gridded with spacing close to `spacing`. */
TriangleMesh box(double a, double b, double c, double spacing);

/** Zero set of an implicit function (negative inside) by marching tetrahedra on a grid of cell
 *  size h over [lo, hi], relaxed by `relax_iterations` of tangential smoothing + projection. */
TriangleMesh implicitSurface(const std::function<double(const Eigen::Vector3d&)>& f,
                             const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double h,
                             int relax_iterations = 5);

/** Genus 2: union of two solid tori (R, r) centred at (-R,0,0) and (R,0,0), touching at the
 *  origin. Meshed by implicitSurface with cell size h; relax_iterations 0 keeps the raw
 *  marching-tetrahedra triangles (slivers and needles, as marching cubes output has). */
TriangleMesh doubleTorus(double R, double r, double h, int relax_iterations = 5);

/** Genus `holes`: a slab of the given thickness with rounded rims and a row of round holes of
 *  radius `hole_radius`, 3 radii apart, meshed by implicitSurface with cell size h. */
TriangleMesh holedPlate(int holes, double hole_radius, double thickness, double h);

/** Genus bars - nodes + 1 (28 for 3 nodes a side): a cubic lattice of nodes x nodes x nodes
 *  nodes one apart, joined by bars of radius `bar_radius` along the grid lines, meshed by
 *  implicitSurface with cell size h. `genus`, if given, receives the genus. */
TriangleMesh lattice(int nodes, double bar_radius, double h, int* genus = nullptr);

/** Failure-class generator: `input` (closed, oriented) with its coordinates snapped to a 2^-16
 *  grid and `count` T-junction slivers inserted: an edge (a, b) is split at a new vertex m on
 *  one side only, and the zero-area face (a, b, m) closes the surface. m is the midpoint
 *  (three collinear corners) or, for a share `duplicate_fraction` of them, a copy of a (two
 *  coincident corners, a second zero-area face). Still closed, same genus. Deterministic in
 *  `seed`; `inserted` receives how many were placed (edits never share a face). */
TriangleMesh withZeroAreaFaces(const TriangleMesh& input, int count, double duplicate_fraction,
                               unsigned seed, int* inserted = nullptr);

/** Failure-class generator: `input` (closed, oriented) coarsened by quadric-error edge
 *  collapses to at most `target_faces` faces (fewer collapses where one would pinch or fold the
 *  surface), as the coarse meshes of public repositories are. Closed, same genus. */
TriangleMesh decimate(const TriangleMesh& input, long target_faces);

/** Failure-class generator: `input` (closed, oriented) with every vertex moved along its
 *  normal by Gaussian noise of standard deviation `sigma` x the bounding-box diagonal, as the
 *  meshes of scanners are (the triangles kept: same genus). Deterministic in `seed`. */
TriangleMesh withNormalNoise(const TriangleMesh& input, double sigma, unsigned seed = 1);

/** How sampleCloud draws a point cloud from a closed mesh (the failure classes of scans). */
struct CloudSampling {
  long points = 20000;
  bool normals = true;       ///< exact normals (of the triangle each point lies on)
  double noise = 0;          ///< Gaussian position noise, standard deviation x diagonal
  double dense_factor = 1;   ///< the half x < centre is sampled this many times denser
  double hole_fraction = 0;  ///< this share of the points removed in `holes` round holes
  int holes = 3;
  /// Stray points, this share of `points` more: uniform in the bounding box grown by 10% of
  /// the diagonal on every side, each at least `outlier_distance` x diagonal from every
  /// sample (so none is a sample with noise); exact-normal clouds give them random normals.
  double outlier_fraction = 0;
  double outlier_distance = 0.02;
  /// Scan lines: only the points within scan_spacing / 40 x diagonal of parallel planes
  /// scan_spacing x diagonal apart (normal (1, 0.6, 0.3), oblique to the axes, so that no face
  /// of a box is one of them) are kept: the profiles of a sweeping line scanner, a stack of
  /// slice contours; still `points` of them. 0 = off.
  double scan_spacing = 0;
  /// Normals that disagree over a patch (a scanner's or a merge's): the normals of this share
  /// of the points, the ones nearest the sample of largest x, turned around. 0 = off.
  double flip_fraction = 0;
  /// Normals tilted at random, as an estimate's are: each is n + g, normalised, with g Gaussian
  /// of standard deviation this many degrees (in radians) per coordinate (the tilt's RMS angle
  /// is about 1.4 x it; 0 = off), before a patch is turned (flip_fraction); from a generator of
  /// its own, seeded by `seed`, so that nothing else depends on it.
  double normal_noise = 0;
  /// Positions rounded to multiples of this before the offset (0: not rounded); on a fine
  /// enough grid the offset adds exactly (fixed-point coordinates).
  double grid = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< added to every point (map frames)
  unsigned seed = 1;
};

/** Points drawn uniformly by area from `mesh`'s triangles (then thinned, perforated, noised,
 *  joined by stray points and offset as `s` says), in double precision (on `s.grid` if set);
 *  the stray points come last. */
PointSet sampleCloud(const TriangleMesh& mesh, const CloudSampling& s);

}  // namespace shapes
}  // namespace medskel
