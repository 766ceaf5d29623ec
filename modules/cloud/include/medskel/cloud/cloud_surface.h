#pragma once
#include <memory>
#include <string>
#include <vector>

#include "medskel/common/curve_skeleton.h"
#include "medskel/common/parameters.h"
#include "medskel/common/triangle_mesh.h"
#include "medskel/io/cloud_io.h"

namespace medskel {

class KdTree3f;

/** A cloud's points in a FLANN kd-tree (KdTree3f), in the frame centred at their bounding
 *  box's centre (float keeps there the digits a map frame's offset would take). Built once
 *  and handed to the graph steps that read the same points (bridgeCutEnds, cutFusedLoops):
 *  at 1,000,000 points a tree takes 0.7 s to build. Throws medskel::Error when no point is
 *  finite. */
class CloudPointTree {
 public:
  explicit CloudPointTree(const std::vector<Eigen::Vector3d>& points);
  ~CloudPointTree();
  CloudPointTree(const CloudPointTree&) = delete;
  CloudPointTree& operator=(const CloudPointTree&) = delete;
  const KdTree3f& tree() const { return *tree_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  /** The number of points it was built from (finite or not: indices are theirs). */
  std::size_t size() const { return size_; }

 private:
  Eigen::Vector3d origin_;
  std::size_t size_ = 0;
  std::unique_ptr<KdTree3f> tree_;
};

/** How a point cloud becomes the closed surface the stages need (the `cloud:` section of the
 *  configuration). Lengths are fractions of the cloud's bounding-box diagonal. */
struct CloudParameters {
  /// Voxel-grid downsampling (pcl::VoxelGrid): points in one cell of this size are averaged.
  /// 0 = off.
  double voxel_size = 0.002;
  /// Statistical outlier removal (pcl::StatisticalOutlierRemoval): a point whose mean distance
  /// to its `outlier_neighbours` nearest exceeds the cloud's mean by `outlier_stddev` standard
  /// deviations is proposed, and dropped when that mean distance also exceeds
  /// `outlier_local_ratio` x the median of its neighbours' own (a point where the sampling is
  /// sparse has neighbours as sparse as itself; a stray point's are on the surface). 0
  /// neighbours = off; ratio 0 = every proposed point dropped (the statistical filter alone).
  int outlier_neighbours = 16;
  double outlier_stddev = 1.0;
  double outlier_local_ratio = 2.0;
  /// Normals, when the cloud has none: principal axes of the k nearest points
  /// (pcl::NormalEstimationOMP; k adapts the neighbourhood to the local spacing)...
  int normal_neighbours = 16;
  /// The noise, and the normals' k, come from neighbourhoods of k doubled from
  /// normal_neighbours (up to normal_max_neighbours) until they are noise_span times wider than
  /// thick, or thicken again; the normals then use the smallest of those k whose neighbourhoods
  /// are normal_span times wider than the noise (estimateCloudScale). A clean cloud stays at
  /// normal_neighbours. noise_span 0 = off (normal_neighbours for both).
  int normal_max_neighbours = 256;
  double noise_span = 5.0;
  double normal_span = 2.0;
  /// ... and, where the normals' neighbourhoods lie along lines (scan lines, slice contours:
  /// their RMS extent along the second principal axis under normal_breadth x their radius;
  /// about 0.4 on a surface sampled evenly), k doubled (up to normal_max_neighbours) until they
  /// span neighbouring lines. 0 = off.
  double normal_breadth = 0.3;
  /// ... oriented consistently along a minimum spanning tree of the k-nearest-neighbour graph
  /// (Hoppe et al. 1992), then outward per connected part.
  int orientation_neighbours = 10;
  /// Given normals are kept, but a patch of them turned inward (normals of merged views, or
  /// oriented towards a viewpoint) lets Poisson's indicator leak: cavities, handles, a surface
  /// cut open at its cube. A region of the points whose normals agree, which its neighbours on
  /// the sheet and across creases contradict clearly, is turned (repairGivenNormals), before the
  /// voxel grid. false = taken as they are.
  bool repair_given_normals = true;
  /// false: a cloud's own normals are left out and estimated as for a cloud without them (normals
  /// too noisy for the repair: tilted by Gaussian noise of 30 degrees per coordinate, a patch of
  /// them turned, three of the five generated shapes' surfaces had genus 7 to 10).
  bool use_given_normals = true;
  /// Screened Poisson reconstruction (pcl::Poisson): octree depth (2^depth cells across the
  /// cloud's largest extent) and the minimum number of points per octree node.
  int poisson_depth = 7;
  double poisson_samples_per_node = 1.5;
  /// The octree's cells are kept at least this many times the cloud's noise wide
  /// (estimateCloudScale): the depth is lowered from poisson_depth (not below 4) until they are.
  /// Finer cells follow the noise with tunnels and bubbles. 0 = off (always poisson_depth).
  double poisson_cell_noise = 1.5;
  /// PCL's Poisson solves in a cube 1.1 x the cloud's largest extent; where normals that
  /// disagree let the surface leak, it runs out to the cube and is cut open at its faces (an
  /// open surface, whose balls leak out). Such a surface is made again in a cube twice as
  /// large, one depth deeper (the same cells), up to this many times. 0 = off.
  int poisson_cube_doublings = 2;
  /// The surface is also reconstructed one depth lower (when above 4), and a warning says so
  /// when the two differ in genus or in parts: a handle or a part that the octree's resolution
  /// decides (two limbs closer than a cell fused, a sheet thinner than one pierced, a sparse
  /// side leaking) is not one the points settle. The result is the finer surface's either way.
  bool genus_check = true;
  /// Parts of the reconstructed surface with fewer than this fraction of its vertices are
  /// dropped (Poisson's spurious bubbles).
  double min_component_fraction = 0.01;
  /// A part of the reconstructed surface (not the largest) whose median distance to the points
  /// exceeds this many times the largest part's is not supported by the points (a bubble that
  /// Poisson closed where the normals disagree) and is dropped; 0 = off.
  double unsupported_part_ratio = 3.0;
  /// Coverage check: the share of the surface's vertices farther than `coverage_distance` from
  /// every point; above `max_uncovered` the cloud does not enclose a volume (one side of an
  /// object) and the result is a best effort, with a warning; so too when the surface stays
  /// open (a flat patch: Poisson's sheet through it runs out to its cube).
  double coverage_distance = 0.02;
  double max_uncovered = 0.25;
  /// The advection's curve.noise_ratio on a cloud's surface: a scan's noise survives Poisson as
  /// bumps whose small balls would steer the advection (the noisy ellipsoid's graph was 0.14 x
  /// its diagonal off the mesh's without, 0.016 with). 0 = curve.noise_ratio's value (0, off,
  /// unless set).
  double noise_ratio = 0.3;
  /// Cut limbs: where the points leave a part's whole cross-section out (a scanner's shadow
  /// across a thin limb), Poisson closes each side with a cap the points do not support, and
  /// the graph ends in two tips facing each other across the gap. Two such ends are joined by
  /// a straight branch when the gap is at most bridge_gap x the sum of their radii; caps whose
  /// parts' axes meet in a void (a frame's node taken with its bars' stubs) are joined at the
  /// meeting point, each at most bridge_gap x two radii from it (bridgeCutEnds). 0 = off.
  double bridge_gap = 4.0;
  /// Fused parts: where two parts of the object come closer than Poisson's cells resolve (a
  /// tail hanging by a leg), the surface joins them with a handle the object does not have,
  /// and the graph closes a loop through the air between them. There the points around the
  /// loop face it: a loop edge in front of the tangent planes of more than fused_loop_share of
  /// its nearest points lies outside the object, and the most outside such edge of each loop
  /// is cut (cutFusedLoops). 0 = off.
  double fused_loop_share = 0.9;
  /// Open sheets: a surface that stays open (a flat patch, a sheet of metal, a leaf: Poisson's
  /// sheet through it runs out to its cube, and nearly no ball fits under it) is replaced by the
  /// points thickened into a closed shell, this many of Poisson's cells (at the depth used) to
  /// each side of the points' tangent discs, whose skeleton is the sheet's: its curve skeleton
  /// is the sheet's medial axis (a square patch's two diagonals). A best effort, flagged like
  /// every cloud that does not enclose a volume. 0 = off (the open surface's own skeleton).
  double open_shell_cells = 3.0;

  template <class V>
  static void describe(V&& v) {
    using P = CloudParameters;
    v("voxel_size", &P::voxel_size, 0, 0.1, false);
    v("outlier_neighbours", &P::outlier_neighbours, 0, 1000, false);
    v("outlier_stddev", &P::outlier_stddev, 0, kUnbounded, true);
    v("outlier_local_ratio", &P::outlier_local_ratio, 0, kUnbounded, false);
    v("normal_neighbours", &P::normal_neighbours, 3, 1000, false);
    v("normal_max_neighbours", &P::normal_max_neighbours, 3, 4096, false);
    v("noise_span", &P::noise_span, 0, 100, false);
    v("normal_span", &P::normal_span, 0, 100, false);
    v("normal_breadth", &P::normal_breadth, 0, 1, false);
    v("orientation_neighbours", &P::orientation_neighbours, 2, 1000, false);
    v("repair_given_normals", &P::repair_given_normals, 0, 1, false);
    v("use_given_normals", &P::use_given_normals, 0, 1, false);
    v("poisson_depth", &P::poisson_depth, 4, 12, false);
    v("poisson_samples_per_node", &P::poisson_samples_per_node, 0, 100, true);
    v("poisson_cell_noise", &P::poisson_cell_noise, 0, 100, false);
    v("poisson_cube_doublings", &P::poisson_cube_doublings, 0, 4, false);
    v("genus_check", &P::genus_check, 0, 1, false);
    v("min_component_fraction", &P::min_component_fraction, 0, 1, false);
    v("unsupported_part_ratio", &P::unsupported_part_ratio, 0, kUnbounded, true);
    v("coverage_distance", &P::coverage_distance, 0, 1, true);
    v("max_uncovered", &P::max_uncovered, 0, 1, false);
    v("noise_ratio", &P::noise_ratio, 0, 1, false);
    v("bridge_gap", &P::bridge_gap, 0, 100, false);
    v("fused_loop_share", &P::fused_loop_share, 0, 1, false);
    v("open_shell_cells", &P::open_shell_cells, 0, 100, false);
  }
};

/** Whether a run uses the cloud's own normals: it has them and `use_given_normals` is on (else
 *  they are estimated, as for a cloud without them). */
inline bool usesGivenNormals(const PointSet& cloud, const CloudParameters& params) {
  return cloud.hasNormals() && params.use_given_normals;
}

/** What reconstructCloudSurface did (report.json's "cloud" section). */
struct CloudSurfaceReport {
  long points = 0;             ///< points given
  long after_voxel_grid = 0;   ///< after downsampling
  long outliers_proposed = 0;  ///< by the statistical filter
  long outliers_removed = 0;   ///< of those, confirmed by their neighbours' spacing
  long without_normal = 0;     ///< dropped: no normal could be estimated (degenerate neighbourhood)
  bool normals_estimated = false;
  int normal_neighbours = 0;      ///< neighbourhood size of the estimated normals (0: given)
  long normals_flipped = 0;       ///< estimated normals flipped by the orientation
  long given_normals_turned = 0;  ///< given normals turned by repair_given_normals
  /// Given normals turned because they pointed into the reconstructed surface as a whole (a part
  /// whose normals are all inverted; see reconstructCloudSurface).
  long given_normals_inverted = 0;
  int orientation_parts = 0;  ///< connected parts of the k-nearest-neighbour graph
  long surface_vertices = 0, surface_faces = 0;
  int surface_components = 0, surface_genus = -1;
  long dropped_component_vertices = 0;  ///< in parts below min_component_fraction
  long unsupported_part_vertices = 0;   ///< in parts far from the points (unsupported_part_ratio)
  double noise = 0;                     ///< the cloud's noise estimate, x diagonal
  int poisson_depth = 0;                ///< the depth used (poisson_cell_noise may lower it)
  /// Times Poisson's cube was doubled (and the depth raised by one, the cells kept) because
  /// the surface ran out to its faces and was cut open there; poisson_cut_open: still so after
  /// the last doubling allowed (CloudParameters::poisson_cube_doublings).
  int poisson_cube_doublings = 0;
  bool poisson_cut_open = false;
  /// genus_check: the surface one depth lower (check_depth 0: not made), its genus and parts.
  int check_depth = 0, check_genus = -1, check_components = 0;
  double uncovered_fraction = 0;  ///< surface vertices far from every point
  bool encloses_volume = true;    ///< false: too much of the surface uncovered, or it is open
  double seconds_cleanup = 0, seconds_normals = 0, seconds_surface = 0;
  /// Lines PCL's Poisson printed to standard output while captured (setCapturePoissonOutput;
  /// marching-cubes edges it could not pair), both depths of the genus check included.
  long poisson_messages = 0;
  int bridged_gaps = 0;  ///< cut ends joined across a gap in the points (bridgeCutEnds)
  int cut_loops = 0;     ///< graph loops cut where they pass outside the points (cutFusedLoops)
  /// The open surface replaced by a shell round the points (open_shell_cells): its
  /// half-thickness, x diagonal; 0 = no shell.
  double shell_half_thickness = 0;
  std::vector<std::string> warnings;
};

/** A cloud's noise and the neighbourhood size for its normals (normal_neighbours,
 *  normal_max_neighbours, noise_span, normal_span): the median RMS distance of the k nearest
 *  points to their best plane, with k doubled from normal_neighbours while the neighbourhoods
 *  are less than noise_span times wider (median distance to the k-th nearest) than that thickness,
 *  and stopped where wider neighbourhoods grow relatively thicker again (the surface's
 *  curvature). Fewer points span no more than the noise, and their plane follows it (clouds with
 *  Gaussian noise of 0.5% of the diagonal: k = 16 measures 0.0031 at 30,000 points, 0.0023 at
 *  100,000). The normals' k: the smallest of those whose neighbourhoods are normal_span times
 *  wider than the noise. A clean cloud stays at normal_neighbours. */
struct CloudScale {
  double noise = 0;           ///< in the points' units
  int normal_neighbours = 0;  ///< k for the normals
};
CloudScale estimateCloudScale(const std::vector<Eigen::Vector3d>& points,
                              const CloudParameters& params, int threads = 0);

/** PCL's Poisson reconstruction (its poisson4 code) prints diagnostics with printf to standard
 *  output ("Vertex pair not in list ...", where its marching cubes cannot pair an iso-surface
 *  edge). With capture on, standard output is redirected while Poisson runs: the lines are
 *  counted in CloudSurfaceReport::poisson_messages and reported as one warning instead of
 *  being printed. Off by default, since what other threads print meanwhile would be captured
 *  too; the medskel tools turn it on. Process-wide. */
void setCapturePoissonOutput(bool capture);
bool capturePoissonOutput();

/** The points the clean-up's outlier removal drops, as indices into `points` (ascending):
 *  those pcl::StatisticalOutlierRemoval proposes (`proposed`, optional, gets their number)
 *  that the local test of outlier_local_ratio confirms. The clean-up runs it after the voxel
 *  grid; here it runs on `points` as given. */
std::vector<int> cloudOutliers(const std::vector<Eigen::Vector3d>& points,
                               const CloudParameters& params, long* proposed = nullptr,
                               int threads = 0);

/** Drops the parts of `mesh` (face-connected, other than the largest) whose median distance from
 *  a vertex to the nearest of `points` exceeds `ratio` x the largest part's: surfaces that
 *  Poisson closed where no points are. Returns the vertices dropped; ratio <= 0 drops none. */
long dropUnsupportedParts(TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                          double ratio, int threads = 0);

/** Unit normals for `cloud` (none given): PCA of the k nearest points, oriented along a minimum
 *  spanning tree of the k-nearest-neighbour graph whose edge weight is 1 - |n_i . n_j| plus
 *  |n_i . d_ij| (d_ij the unit direction between the points, so that links across a thin sheet
 *  cost more than links along it), starting in each part from its highest point with its normal
 *  up; then, while the graph links crossing some tree link's cut disagree with it on the whole
 *  (sum of n_i . n_j below -1), the subtree of the worst is flipped (a wrong link across a thin
 *  sheet flips everything behind it); then flipped per part so that sum n . (p - centroid) > 0
 *  (outward). Points whose neighbourhood gives no normal get a zero normal. Returns the number of
 * flips by the propagation; `parts` receives the number of connected parts. */
long estimateOrientedNormals(PointSet& cloud, int normal_neighbours, int orientation_neighbours,
                             int threads, int* parts = nullptr);

/** Given unit normals whose signs disagree over patches (a patch turned inward), turned back.
 *  With d from a point i to its neighbour j (k-nearest-neighbour graph, orientation_neighbours)
 *  and s = d . n / |d|: regions are the points joined by links whose normals agree clearly
 *  (n_i . n_j > 0.5) along the sheet (|s_i|, |s_j| <= 0.15). Between regions, agreeing links
 *  along the sheet (<= 0.3) say "same"; links whose normals disagree clearly (< -0.5) say
 *  "opposite" when their offset |s_i - s_j| / 2 is at most 0.3 and the pair of regions' mean
 *  offset within 0.1 of their mean length (on one sheet a turned normal's offset cancels;
 *  across a solid or a gap thinner than the spacing it is the thickness, and the disagreement
 *  is right); links at a crease (|n_i . n_j| <= 0.5, |s_i|, |s_j| >= 0.25) say same when s_i
 *  and s_j have opposite signs (each end behind the other's tangent plane, or both in front),
 *  opposite otherwise (the tangent-plane bounds at least twice the noise across the sheet: the
 *  median RMS of d . n_i over the neighbours whose normals agree). From the largest region,
 *  its signs kept, the others are reached along
 *  the most evidence first (a maximum spanning tree of the regions), each turned when its
 *  evidence towards those already decided says so by at least 2 links net and 3 to 1.
 *  Consistent normals are left as they are. Returns the normals turned. */
long repairGivenNormals(const std::vector<Eigen::Vector3d>& points,
                        std::vector<Eigen::Vector3d>& normals, int orientation_neighbours,
                        int threads = 0);

namespace detail {

/** The repair step of estimateOrientedNormals (public for its tests). The spanning tree fixes
 *  every sign through one chain of links, and one wrong link (two points on the two sides of a
 *  sheet thinner than the spacing: their PCA normals agree, their outward normals do not) flips
 *  everything behind it; every other k-nearest-neighbour link across the same cut of the tree
 *  then disagrees. For each tree link, the sum of n_i . n_j over the graph links crossing its
 *  cut (through their lowest common ancestor) says how well its subtree agrees with the rest;
 *  while some sum is below -1 (more disagreement than one link's worth of agreement), the
 *  subtree of the worst is flipped, at most 64 times. `offsets`/`adjacent`: the symmetric
 *  neighbour graph (CSR, each link in both rows); `parent`: the tree (-1 at roots); `visit`:
 *  an order with every parent before its children. Returns the normals flipped. */
long repairTreeCuts(std::vector<Eigen::Vector3d>& normals, const std::vector<int>& offsets,
                    const std::vector<int>& adjacent, const std::vector<int>& parent,
                    const std::vector<int>& visit);

}  // namespace detail

/** The closed surface of a point cloud: downsampling, outlier removal, normals (estimated and
 *  oriented when absent), Poisson reconstruction, small parts dropped, then cleaned like a mesh
 *  file (consistent outward orientation, vertex normals). Works in a frame centred on the cloud,
 *  so a cloud in map coordinates gives the same surface as the same cloud at the origin; the
 *  result is in the cloud's coordinates (double). Throws medskel::Error naming `what` when
 *  nothing usable is left.
 *  Given normals: the patches repair_given_normals finds are turned before the surface is made;
 *  after it, the points are mapped to their nearest surface vertex, and on each closed part of
 *  the surface (oriented outward by its signed volume) whose points' normals point into it (n . the
 *  vertex normal < 0) at least twice as often as out of it, all of those points' normals are
 *  turned (given_normals_inverted; a warning), and the surface is made again from the cleaned
 *  points with those turned: Poisson's indicator only changes sign, so a cloud whose normals
 *  are inverted as a whole gives the surface up to rounding, but normals that say inside for
 *  outside. `turned_normals` (optional) receives the given normals with all
 *  these turns, left empty when there were none; `point_vertex` (optional) each point's nearest
 *  surface vertex when the normals were given (nearestVertices), else left empty. */
TriangleMesh reconstructCloudSurface(const PointSet& cloud, const CloudParameters& params,
                                     CloudSurfaceReport* report = nullptr, int threads = 0,
                                     const std::string& what = "point cloud",
                                     std::vector<Eigen::Vector3d>* turned_normals = nullptr,
                                     std::vector<int>* point_vertex = nullptr);

/** Per point, whether its normal is to be turned because it belongs to a part of `surface`
 *  (outward-oriented, with vertex normals) whose points' normals point into it: on each
 *  closed component of the surface (an open one has no inside), the points whose nearest vertex
 *  (`point_vertex`) lies on it are counted by the sign of n . the vertex normal, and the
 *  component's points are all marked when those pointing in are at least twice those pointing
 *  out. Returns the marked points, ascending (empty: none); `vertex_turned` (optional)
 *  receives, per surface vertex, whether its component's normals are to be turned.
 *  reconstructCloudSurface calls it on the surface made from given normals. */
std::vector<int> invertedNormalPoints(const TriangleMesh& surface,
                                      const std::vector<int>& point_vertex,
                                      const std::vector<Eigen::Vector3d>& normals,
                                      std::vector<char>* vertex_turned = nullptr);

/** Joins the cut ends of `skeleton` (the graph of `surface`, reconstructed from `points`; all in
 *  the same coordinates) across gaps in the points, and returns how many gaps it closed. A
 *  surface vertex is unsupported when its nearest point is farther than 1.5 x that point's local
 *  spacing (its distance to its 8th nearest neighbour).
 *  1. Leaf ends. A leaf's end (its branch from the tip back along twice the branch's largest
 *     radius r there, short of a junction) is open when at least 3 of the vertices mapped to it
 *     are unsupported: Poisson capped a part the points left open. Two open ends a, b whose tips
 *     are a gap g apart, |g| <= max_gap x (r_a + r_b), and whose directions (from the end's far
 *     node to its tip) both point towards the other (cosines with g at least 0, summing to at
 *     least 1) are joined by a straight branch, radii linear from r_a to r_b; closest pairs
 *     (|g| / (r_a + r_b)) first, each end once.
 *  2. Caps. A vertex is at the points' edge when unsupported or when its 16 nearest points lie
 *     to one side (their unit directions in its tangent plane, each weighted by the point's
 *     spacing squared, average longer than 0.6); a cap is a connected patch of at least 8 such
 *     vertices, with a centre (their centroid), a radius (that of the disc with their RMS
 *     distance from the line of their mean normal), a node (the one most of them map to) and
 *     an axis (that node's leaf end direction if within 60 degrees of the mean normal, else the
 *     normal; a cap so at the tip of an end joined in 1 is dropped, one on that end's nodes
 *     facing elsewhere, a node's side where another bar was cut flush, is kept). Two caps,
 *     radii within a factor 2, are linked when the rays from
 *     their centres along their axes pass within the radii summed of each other, each at most
 *     max_gap x the radii summed ahead of its cap and ahead of the other cap, with the points
 *     leaving the place between them unsupported (where the axes' lines cross behind a cap,
 *     the rays' own nearest point stands for the lines'). Linked caps meet at the point nearest
 *     all their rays (least squares), which must be unsupported, ahead of each cap within its
 *     reach, or at most its radius behind it; nearest first,
 *     a cap joins (node, centre, meeting point) unless the graph with the joins so far already
 *     reaches the meeting point from its node within 4 x the join's length; a group closes
 *     (caps joined - 1) gaps, and at least 2 must join.
 *  Nodes are at most `spacing` apart. The mapping of the vertices is kept. max_gap <= 0 or
 *  spacing <= 0: off. `tree`: the points' tree if the caller has one (CloudPointTree of
 *  `points`; one of another size is ignored), else one is built. */
int bridgeCutEnds(CurveSkeleton& skeleton, const TriangleMesh& surface,
                  const std::vector<Eigen::Vector3d>& points, double max_gap, double spacing,
                  int threads = 0, const CloudPointTree* tree = nullptr);

/** Cuts the loops of a cloud's graph that pass outside the object the points describe: where
 *  two parts closer than the reconstruction resolves are fused, the surface has a handle
 *  there and the graph a loop through the gap between them. A loop edge (one on a cycle) is
 *  outside when a place m on it (one of 5 spaced along it) lies in front of the tangent
 *  planes of more than outside_share of its 16 nearest points p, n(p) . (m - p) > 0 with n(p)
 *  the outward normal `normals` gives p (inside a part m is behind them all, between two
 *  fused parts in front of them all). While some loop edge is outside, the most outside one
 *  (highest share, then lowest mean cosine of n(p) with the directions to p) is removed; the
 *  loops are found again after each cut. Then, from each end a cut left, the graph is trimmed
 *  back to where its part ends: a leaf node whose ball (radius: its distance to the nearest
 *  point) lies within its neighbour's, to `containment` x that one's radius, is removed and
 *  its vertices mapped to the node where the trimming stops; and what is left of the end's
 *  branch, if it ends at a junction and is shorter than max(min_branch, branch_radius_factor x
 *  the junction's radius), is merged into the junction (the graph's pruning bound). Node
 *  indices are compacted.
 *  Returns the edges cut; outside_share <= 0 or no normals: off. `tree`: as for
 *  bridgeCutEnds. */
int cutFusedLoops(CurveSkeleton& skeleton, const std::vector<Eigen::Vector3d>& points,
                  const std::vector<Eigen::Vector3d>& normals, double outside_share,
                  double containment, double min_branch, double branch_radius_factor,
                  int threads = 0, const CloudPointTree* tree = nullptr);

/** For each point of `points`, the nearest vertex of `mesh` (FLANN kd-tree). */
std::vector<int> nearestVertices(const TriangleMesh& mesh,
                                 const std::vector<Eigen::Vector3d>& points);

}  // namespace medskel
