#pragma once
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "medskel/common/surface.h"
#include "medskel/common/triangle_mesh.h"

namespace medskel {

/** Fast-marching update of a triangle corner (Kimmel & Sethian 1998), as a plane wave.
 *  The corner A has edges e1 = B - A and e2 = C - A given by their Gram entries
 *  g11 = |e1|^2, g12 = e1.e2, g22 = |e2|^2; tB, tC are the known distances at B and C.
 *  Returns the distance at A carried by a plane wave through B and C whose direction enters A
 *  from inside the angle (B, A, C); when no such wave exists (the wave would come from outside
 *  the angle, or tB and tC are too far apart) it returns the better of the two edge updates
 *  min(tB + |e1|, tC + |e2|). An infinite tB or tC gives the edge update from the other. */
double fmmTriangleUpdate(double g11, double g12, double g22, double tB, double tC);

/** fmmTriangleUpdate that also returns where the characteristic enters A: weights (wB, wC),
 *  non-negative with sum 1, of the point of segment BC it comes through (1, 0 or 0, 1 for an
 *  edge update from B or C). */
double fmmTriangleUpdate(double g11, double g12, double g22, double tB, double tC, double* wB,
                         double* wC);

/** One shortest path on the mesh, as fast marching from `source` and gradient descent from
 *  `target` back to it, across faces. */
struct GeodesicPath {
  double length = std::numeric_limits<double>::infinity();   ///< FMM distance at target
  std::vector<Eigen::Vector3d> polyline;                     ///< from target to source
  Eigen::Vector3d source_tangent = Eigen::Vector3d::Zero();  ///< unit, at source, into the path
  Eigen::Vector3d target_tangent = Eigen::Vector3d::Zero();  ///< unit, at target, into the path
  bool traced = false;  ///< the descent reached the source across faces (else an edge path)
  /** A second shortest path reaches the target from the other side: the field falls steeply
   *  (rate >= 0.7) towards a neighbour of the target more than 90 degrees away from the traced
   *  path. Then the target lies on the source's cut locus (two geodesics of equal length, as
   *  between opposite points of a tube) and the end tangents name one of them arbitrarily. */
  bool tied = false;
};

/** The mesh-side precomputation shared by all queries (read-only, thread-safe to share):
 *  per vertex, its corner triangles for the update, with obtuse corners split by unfolding
 *  (Kimmel & Sethian, section 4) into two acute virtual triangles. */
class FastMarchingMesh {
 public:
  using Ptr = std::shared_ptr<FastMarchingMesh>;
  using ConstPtr = std::shared_ptr<const FastMarchingMesh>;

  /** Built on the surface's own mesh and adjacency, which it refers to: the surface must outlive
   *  it (Surface::derived<FastMarchingMesh>() sees to that). */
  explicit FastMarchingMesh(const Surface& surface, int max_unfold_steps = 12);
  /** A standalone one over its own Surface made from `mesh` (normals computed if absent; they
   *  are used for the end tangents). */
  explicit FastMarchingMesh(const TriangleMesh& mesh, int max_unfold_steps = 12);

  const Surface& surface() const { return *surface_; }
  const TriangleMesh& mesh() const { return surface_->mesh(); }
  const MeshAdjacency& adjacency() const { return surface_->adjacency(); }
  /** The marching layout: the surface's vertices renumbered in Morton order (faces keep their
   *  numbers), so that a march, which visits a patch of the surface, reads tables that lie
   *  together in memory. Every table below and every query's internals use these local numbers;
   *  the queries' arguments and results use the surface's. */
  const TriangleMesh& localMesh() const { return local_mesh_; }
  const MeshAdjacency& localAdjacency() const { return local_adjacency_; }
  int local(int v) const { return local_of_[v]; }
  /** Number of obtuse corners that were split by unfolding / that could not be split. */
  std::size_t splitObtuseCorners() const { return split_obtuse_; }
  std::size_t unsplitObtuseCorners() const { return unsplit_obtuse_; }
  double maxEdgeLength() const { return max_edge_; }

  struct Corner {
    int b, c;  ///< the other two vertices (c may be a virtual neighbour from unfolding)
    double g11, g12, g22;
  };
  const std::vector<int>& cornerOffsets() const { return corner_offsets_; }
  const std::vector<Corner>& corners() const { return corners_; }
  const std::vector<double>& edgeLengths() const { return edge_lengths_; }  ///< per CSR neighbour
  /** For the CSR neighbour slot k of v (w = neighbours[k]): the corners of w that use v,
   *  edgeCorners()[edgeCornerOffsets()[k] .. edgeCornerOffsets()[k+1]) (indices into corners()). */
  const std::vector<int>& edgeCornerOffsets() const { return edge_corner_offsets_; }
  const std::vector<int>& edgeCorners() const { return edge_corners_; }
  /** Vertices whose split corners use v as their virtual (non-adjacent) vertex: they must be
   *  updated when v is accepted, like its neighbours. CSR like the adjacency. */
  const std::vector<int>& dependentOffsets() const { return dependent_offsets_; }
  const std::vector<int>& dependents() const { return dependents_; }
  /** Face across edge k (vertices f[k], f[k+1]) of face f, or -1 on a boundary. */
  int faceAcross(int f, int k) const { return face_across_[3 * f + k]; }

 private:
  FastMarchingMesh(Surface::ConstPtr owned, int max_unfold_steps);
  void buildCorners(int max_unfold_steps);
  Surface::ConstPtr owned_;  // only when built from a TriangleMesh
  const Surface* surface_;
  TriangleMesh local_mesh_;
  MeshAdjacency local_adjacency_;
  std::vector<int> local_of_;  // surface vertex -> local number
  std::vector<int> face_across_;
  std::vector<int> corner_offsets_;
  std::vector<Corner> corners_;
  std::vector<double> edge_lengths_;
  std::vector<int> dependent_offsets_, dependents_;
  std::vector<int> edge_corner_offsets_, edge_corners_;
  std::size_t split_obtuse_ = 0, unsplit_obtuse_ = 0;
  double max_edge_ = 0;
};

/** Per-thread query workspace: distances and states are reset lazily by a time stamp, so a
 *  query costs in proportion to the vertices it visits, not to the mesh size. */
class FastMarchingQuery {
 public:
  explicit FastMarchingQuery(FastMarchingMesh::ConstPtr mesh);

  /** Marches from `source` until `target` is accepted (target < 0: the whole component), in
   *  exact FMM order (by distance) or, with `euclidean_guidance`, in A* order by distance +
   *  |x - target| (an approximation: the result can differ, measured in the tests). `bound`
   *  (with a target) prunes the march: a vertex whose distance plus its Euclidean distance to the
   *  target exceeds `bound` is never accepted. It lies off every path shorter than `bound`, so
   *  with bound >= (the target's distance + a few edge lengths) the target's distance does not
   *  change; a too small bound leaves the target unreached (infinity). Returns the distance at
   *  target. */
  double march(int source, int target, bool euclidean_guidance = false,
               double bound = std::numeric_limits<double>::infinity());

  /** Marches from `source` until every vertex of `targets` is accepted, transporting along
   *  every characteristic the unit direction in which it leaves the source (tangent at the
   *  source). Afterwards distance(v) and initialDirection(v) hold for accepted vertices.
   *  `bound` prunes as in march(). */
  void marchToAll(int source, const std::vector<int>& targets, double bound = kInf);
  /** An upper bound on the distance from `source` to every target: the edge path to the target
   *  nearest the targets' centroid plus the longest edge path from it to another target. */
  double edgePathBound(int source, const std::vector<int>& targets);
  /** Marches from `source` until every vertex of `targets` is accepted (exact FMM order, no
   *  direction transport); then distance() and traceTo() hold for every target. `bound`
   *  prunes as in march(), against the nearest target: it must exceed every target's distance
   *  by a few edge lengths. */
  void marchToTargets(int source, const std::vector<int>& targets, double bound = kInf) {
    run(fm_->local(source), -1, &localTargets(targets), false, bound);
  }
  /** The direction at the source of the geodesic to v (after marchToAll), unit, tangent. */
  Eigen::Vector3d initialDirection(int v) const { return dir_[fm_->local(v)].cast<double>(); }
  /** Traces the path from `target` back to `source` in the current field, with end tangents. */
  GeodesicPath traceTo(int source, int target) const;

  /** Shortest path along mesh edges from source to target (A* with the Euclidean distance,
   *  exact on the edge graph). Fast marching never exceeds it, so it bounds the marched distance.
   */
  double edgePathLength(int source, int target);

  /** march() and trace the path back from target to source. */
  GeodesicPath path(int source, int target, bool euclidean_guidance = false,
                    double bound = std::numeric_limits<double>::infinity());

  /** Distance of vertex v after the last march (infinity if never reached). */
  double distance(int v) const { return localDistance(fm_->local(v)); }
  std::size_t visitedVertices() const { return visited_; }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // From here on, vertex numbers are local (FastMarchingMesh::localMesh()).
  double localDistance(int v) const { return state_[v].stamp == current_ ? state_[v].dist : kInf; }
  bool alive(int v) const { return state_[v].stamp == current_ && state_[v].alive; }
  const std::vector<int>& localTargets(const std::vector<int>& targets) {
    local_targets_.resize(targets.size());
    for (std::size_t k = 0; k < targets.size(); ++k) local_targets_[k] = fm_->local(targets[k]);
    return local_targets_;
  }
  double localEdgePathLength(int source, int target);
  /** The descent from target to source across faces (Kimmel & Sethian's back-tracing, walked
   *  face by face), with the vertex fallback when the field has a spurious minimum. */
  struct TraceState;
  void trace(int source, int target, GeodesicPath& out) const;
  bool fieldGradient(int face, Eigen::Vector3d& g) const;  ///< gradient of distance() in a face
  bool stepFromVertex(TraceState& s) const;                ///< false at a local minimum
  void stepFromEdge(int source, TraceState& s) const;
  void descendOverVertices(int source, const TraceState& s, GeodesicPath& out) const;
  void tangents(int source, int target, GeodesicPath& out) const;
  double run(int source, int target, const std::vector<int>* targets, bool guided, double bound);
  /** Starts a query: a new stamp (every state reset once in 4 billion queries). */
  void newQuery();
  /** Makes v's state the current query's (infinite, not accepted) if it is an older one's. */
  void touch(int v) {
    if (state_[v].stamp != current_) state_[v] = VertexState{kInf, current_, 0};
  }
  /** Edge-graph search: relaxes the edges of the accepted vertex v, queueing w at d(w) + h(w). */
  template <typename Heuristic>
  void relaxEdgePaths(int v, Heuristic h);

  FastMarchingMesh::ConstPtr fm_;
  double mean_edge_ = 0;
  struct VertexState {  // one cache line access per vertex
    double dist = kInf;
    unsigned stamp = 0;
    unsigned alive = 0;
  };
  std::vector<VertexState> state_;
  std::vector<Eigen::Vector3f> dir_;  // transported initial directions (marchToAll only)
  std::vector<unsigned> pending_;     // targets of marchToAll still to accept (by stamp)
  bool track_directions_ = false;
  unsigned current_ = 0;
  std::size_t visited_ = 0;
  std::vector<std::pair<double, int>> heap_;
  std::vector<int> local_targets_;
};

}  // namespace medskel
