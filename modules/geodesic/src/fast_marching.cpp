#include "medskel/geodesic/fast_marching.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>

#include "medskel/common/geometry.h"
#include "medskel/common/quaternary_heap.h"

namespace medskel {

double fmmTriangleUpdate(double g11, double g12, double g22, double tB, double tC, double* wB,
                         double* wC) {
  const double inf = std::numeric_limits<double>::infinity();
  const double edge_b = std::isfinite(tB) ? tB + std::sqrt(g11) : inf;
  const double edge_c = std::isfinite(tC) ? tC + std::sqrt(g22) : inf;
  const bool from_b = edge_b <= edge_c;
  const double edge = from_b ? edge_b : edge_c;
  auto edgeUpdate = [&]() {
    if (wB) {
      *wB = from_b ? 1.0 : 0.0;
      *wC = from_b ? 0.0 : 1.0;
    }
    return edge;
  };
  if (!std::isfinite(tB) || !std::isfinite(tC)) return edgeUpdate();
  const double det = g11 * g22 - g12 * g12;
  if (!(det > 1e-300)) return edgeUpdate();
  // Q = G^-1 times det; quadratic (1'Q1) T^2 - 2 (1'Qt) T + t'Qt - det = 0 (all times det).
  const double a = g11 + g22 - 2 * g12;
  const double b = (g22 - g12) * tB + (g11 - g12) * tC;
  const double c = g22 * tB * tB - 2 * g12 * tB * tC + g11 * tC * tC - det;
  const double disc = b * b - a * c;
  if (!(disc >= 0) || !(a > 0)) return edgeUpdate();
  const double T = (b + std::sqrt(disc)) / a;
  // Upwind: the wave must enter A from inside the angle, i.e. -grad = E(-w) with w <= 0.
  const double w1 = g22 * (tB - T) - g12 * (tC - T);
  const double w2 = -g12 * (tB - T) + g11 * (tC - T);
  if (w1 > 0 || w2 > 0 || T < std::max(tB, tC) || T >= edge) return edgeUpdate();
  if (wB) {
    const double sum = w1 + w2;  // both <= 0
    *wB = sum < 0 ? w1 / sum : 0.5;
    *wC = 1.0 - *wB;
  }
  return T;
}

double fmmTriangleUpdate(double g11, double g12, double g22, double tB, double tC) {
  return fmmTriangleUpdate(g11, g12, g22, tB, tC, nullptr, nullptr);
}

namespace {
void heapPush(std::vector<std::pair<double, int>>& h, double key, int v) {
  quaternaryHeapPush(h, std::make_pair(key, v));
}
std::pair<double, int> heapPop(std::vector<std::pair<double, int>>& h) {
  return quaternaryHeapPop(h);
}

// Angles whose cosine is within this of 0 count as right angles (not obtuse).
constexpr double kRightAngleTie = 1e-6;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

FastMarchingMesh::FastMarchingMesh(const TriangleMesh& mesh, int max_unfold_steps)
    : FastMarchingMesh(Surface::create(mesh), max_unfold_steps) {}

FastMarchingMesh::FastMarchingMesh(Surface::ConstPtr owned, int max_unfold_steps)
    : FastMarchingMesh(*owned, max_unfold_steps) {
  owned_ = std::move(owned);
}

FastMarchingMesh::FastMarchingMesh(const Surface& surface, int max_unfold_steps)
    : surface_(&surface) {
  {
    const TriangleMesh& given = surface.mesh();
    const std::vector<int> order = mortonOrder(given.vertices);
    local_of_.resize(order.size());
    for (std::size_t j = 0; j < order.size(); ++j) local_of_[order[j]] = static_cast<int>(j);
    local_mesh_.vertices.resize(order.size());
    for (std::size_t j = 0; j < order.size(); ++j)
      local_mesh_.vertices[j] = given.vertices[order[j]];
    if (given.normals.size() == given.vertices.size()) {
      local_mesh_.normals.resize(order.size());
      for (std::size_t j = 0; j < order.size(); ++j)
        local_mesh_.normals[j] = given.normals[order[j]];
    }
    local_mesh_.faces.resize(given.faces.size());
    for (std::size_t f = 0; f < given.faces.size(); ++f)
      for (int k = 0; k < 3; ++k) local_mesh_.faces[f][k] = local_of_[given.faces[f][k]];
    local_adjacency_ = buildAdjacency(local_mesh_);
  }
  const TriangleMesh& mesh_ = local_mesh_;
  const MeshAdjacency& adjacency_ = local_adjacency_;
  const int nf = static_cast<int>(mesh_.faces.size());
  // Across edge (A, B) of f: the first face (by index) with the directed edge (B, A), found
  // among B's faces (the vertex-face table lists them by index).
  face_across_.assign(static_cast<std::size_t>(nf) * 3, -1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh_.faces[f][k], b = mesh_.faces[f][(k + 1) % 3];
      for (int e = adjacency_.face_offsets[b];
           e < adjacency_.face_offsets[b + 1] && face_across_[3 * f + k] < 0; ++e) {
        const Face& G = mesh_.faces[adjacency_.vertex_faces[e]];
        for (int j = 0; j < 3; ++j)
          if (G[j] == b && G[(j + 1) % 3] == a)
            face_across_[3 * f + k] = adjacency_.vertex_faces[e];
      }
    }
  edge_lengths_.resize(adjacency_.neighbours.size());
  for (std::size_t v = 0; v + 1 < adjacency_.neighbour_offsets.size(); ++v)
    for (int k = adjacency_.neighbour_offsets[v]; k < adjacency_.neighbour_offsets[v + 1]; ++k)
      max_edge_ = std::max(
          max_edge_,
          edge_lengths_[k] = (mesh_.vertices[adjacency_.neighbours[k]] - mesh_.vertices[v]).norm());
  buildCorners(max_unfold_steps);
}

void FastMarchingMesh::buildCorners(int max_unfold_steps) {
  const TriangleMesh& mesh_ = local_mesh_;
  const MeshAdjacency& adjacency_ = local_adjacency_;
  const int nv = static_cast<int>(mesh_.vertices.size());
  const auto& V = mesh_.vertices;
  // Two passes over the corners, the first counting them per vertex, the second writing them
  // into place (no per-vertex lists: at 1M vertices they held some 250 bytes per vertex).
  corner_offsets_.assign(nv + 1, 0);
  std::vector<int> cursor;
  const auto emit = [&](bool count, int a, const Corner& corner) {
    if (count)
      ++corner_offsets_[a + 1];
    else
      corners_[cursor[a]++] = corner;
  };
  for (const bool count : {true, false}) {
    if (!count) {
      for (int v = 0; v < nv; ++v) corner_offsets_[v + 1] += corner_offsets_[v];
      corners_.resize(corner_offsets_[nv]);
      cursor.assign(corner_offsets_.begin(), corner_offsets_.end() - 1);
      split_obtuse_ = unsplit_obtuse_ = 0;
    }
    for (int f = 0; f < static_cast<int>(mesh_.faces.size()); ++f) {
      const Face& F = mesh_.faces[f];
      for (int k = 0; k < 3; ++k) {
        const int A = F[k], B = F[(k + 1) % 3], C = F[(k + 2) % 3];
        const Eigen::Vector3d e1 = V[B] - V[A], e2 = V[C] - V[A];
        const double g12 = e1.dot(e2);
        // A right angle is not obtuse, nor one within a millionth (cosine) of it: a grid's right
        // triangles, rounded in a map frame, were otherwise split at random, and the marched
        // distances of the two treatments differ by a percent (measured on the box's grid mesh
        // with its coordinates moved by up to 1e-10: 1.4177 against 1.4330 between two
        // vertices).
        if (g12 >= -kRightAngleTie * std::sqrt(e1.squaredNorm() * e2.squaredNorm())) {
          emit(count, A, {B, C, e1.squaredNorm(), g12, e2.squaredNorm()});
          continue;
        }
        // Obtuse at A: unfold the faces beyond edge BC into the plane of ABC until a vertex X
        // falls inside the section where both (A,B,X) and (A,X,C) are acute at A.
        const double l1 = e1.norm();
        if (!(l1 > 0)) continue;
        const Eigen::Vector2d B2(l1, 0), C2(g12 / l1, e1.cross(e2).norm() / l1);
        int P = B, Q = C, cur = f, edge = (k + 1) % 3;
        Eigen::Vector2d P2 = B2, Q2 = C2, O2(0, 0);
        bool done = false;
        for (int step = 0; step < max_unfold_steps && !done; ++step) {
          const int g = face_across_[3 * cur + edge];
          if (g < 0) break;
          const Face& G = mesh_.faces[g];
          int X = -1;
          for (int j = 0; j < 3; ++j)
            if (G[j] != P && G[j] != Q) X = G[j];
          if (X < 0 || X == A) break;
          const double lp = (V[X] - V[P]).norm(), lq = (V[X] - V[Q]).norm();
          const Eigen::Vector2d pq = Q2 - P2;
          const double d = pq.norm();
          if (!(d > 0)) break;
          const double along = (lp * lp - lq * lq + d * d) / (2 * d);
          const double h = std::sqrt(std::max(0.0, lp * lp - along * along));
          const Eigen::Vector2d u = pq / d, perp(-u.y(), u.x());
          Eigen::Vector2d X2 = P2 + along * u + h * perp;
          if ((cross2(pq, O2 - P2) > 0) == (cross2(pq, X2 - P2) > 0))
            X2 = P2 + along * u - h * perp;
          const double x2 = X2.norm();
          const bool ok_b = B2.dot(X2) >= -kRightAngleTie * B2.norm() * x2,
                     ok_c = C2.dot(X2) >= -kRightAngleTie * C2.norm() * x2;
          if (ok_b && ok_c) {
            emit(count, A, {B, X, B2.squaredNorm(), B2.dot(X2), X2.squaredNorm()});
            emit(count, A, {X, C, X2.squaredNorm(), X2.dot(C2), C2.squaredNorm()});
            done = true;
            break;
          }
          // Continue across the edge of G that the section still lies beyond: (P, X) when X
          // leans to C, (X, Q) when it leans to B; the vertex left behind is the new opposite.
          const int next_p = ok_b ? X : P, next_q = ok_b ? Q : X;
          const Eigen::Vector2d np = ok_b ? X2 : P2, nq = ok_b ? Q2 : X2, no = ok_b ? P2 : Q2;
          int next_edge = -1;
          for (int j = 0; j < 3; ++j) {
            const int a = G[j], b = G[(j + 1) % 3];
            if ((a == next_p && b == next_q) || (a == next_q && b == next_p)) next_edge = j;
          }
          if (next_edge < 0) break;
          P = next_p;
          Q = next_q;
          P2 = np;
          Q2 = nq;
          O2 = no;
          cur = g;
          edge = next_edge;
        }
        if (done) {
          ++split_obtuse_;
        } else {
          ++unsplit_obtuse_;
          emit(count, A, {B, C, e1.squaredNorm(), g12, e2.squaredNorm()});
        }
      }
    }
  }
  // Per directed edge v -> w (CSR slot of w in v's neighbours): w's corners that contain v, so
  // a relaxation from v looks only at those instead of scanning all of w's corners.
  {
    const auto& no = adjacency_.neighbour_offsets;
    const auto& nb = adjacency_.neighbours;
    std::vector<std::pair<int, int>> slot_corner;  // (slot k of v->w, corner of w)
    for (int w = 0; w < nv; ++w)
      for (int c = corner_offsets_[w]; c < corner_offsets_[w + 1]; ++c)
        for (int u : {corners_[c].b, corners_[c].c}) {
          auto it = std::lower_bound(nb.begin() + no[u], nb.begin() + no[u + 1], w);
          if (it != nb.begin() + no[u + 1] && *it == w)
            slot_corner.emplace_back(static_cast<int>(it - nb.begin()), c);
        }
    std::sort(slot_corner.begin(), slot_corner.end());
    slot_corner.erase(std::unique(slot_corner.begin(), slot_corner.end()), slot_corner.end());
    edge_corner_offsets_.assign(nb.size() + 1, 0);
    for (const auto& sc : slot_corner) ++edge_corner_offsets_[sc.first + 1];
    for (std::size_t k = 0; k < nb.size(); ++k)
      edge_corner_offsets_[k + 1] += edge_corner_offsets_[k];
    edge_corners_.resize(slot_corner.size());
    for (std::size_t i = 0; i < slot_corner.size(); ++i) edge_corners_[i] = slot_corner[i].second;
  }
  std::vector<std::pair<int, int>> dep;  // (virtual vertex, dependent)
  for (int v = 0; v < nv; ++v)
    for (int c = corner_offsets_[v]; c < corner_offsets_[v + 1]; ++c)
      for (int x : {corners_[c].b, corners_[c].c}) {
        const auto nb = adjacency_.neighbours.begin();
        if (!std::binary_search(nb + adjacency_.neighbour_offsets[v],
                                nb + adjacency_.neighbour_offsets[v + 1], x))
          dep.emplace_back(x, v);
      }
  std::sort(dep.begin(), dep.end());
  dep.erase(std::unique(dep.begin(), dep.end()), dep.end());
  dependent_offsets_.assign(nv + 1, 0);
  for (const auto& d : dep) ++dependent_offsets_[d.first + 1];
  for (int v = 0; v < nv; ++v) dependent_offsets_[v + 1] += dependent_offsets_[v];
  dependents_.resize(dep.size());
  for (std::size_t i = 0; i < dep.size(); ++i) dependents_[i] = dep[i].second;
}

FastMarchingQuery::FastMarchingQuery(FastMarchingMesh::ConstPtr mesh)
    : fm_(std::move(mesh)),
      mean_edge_(meanEdgeLength(fm_->localMesh())),
      state_(fm_->localMesh().vertices.size()) {}

double FastMarchingQuery::march(int source, int target, bool guided, double bound) {
  track_directions_ = false;
  return run(fm_->local(source), target >= 0 ? fm_->local(target) : -1, nullptr, guided, bound);
}

void FastMarchingQuery::newQuery() {
  if (++current_ == 0) {  // wrapped: reset the stamps once every 4 billion queries
    for (auto& x : state_) x.stamp = 0;
    current_ = 1;
  }
}

template <typename Heuristic>
void FastMarchingQuery::relaxEdgePaths(int v, Heuristic h) {
  const auto& adj = fm_->localAdjacency();
  const auto& lengths = fm_->edgeLengths();
  for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k) {
    const int w = adj.neighbours[k];
    touch(w);
    const double d = state_[v].dist + lengths[k];
    if (!state_[w].alive && d < state_[w].dist) {
      state_[w].dist = d;
      heapPush(heap_, d + h(w), w);
    }
  }
}

double FastMarchingQuery::edgePathLength(int source, int target) {
  return localEdgePathLength(fm_->local(source), fm_->local(target));
}

double FastMarchingQuery::localEdgePathLength(int source, int target) {
  newQuery();
  const auto& V = fm_->localMesh().vertices;
  const Eigen::Vector3d goal = V[target];
  heap_.clear();
  visited_ = 0;
  touch(source);
  state_[source].dist = 0;
  heapPush(heap_, (V[source] - goal).norm(), source);
  while (!heap_.empty()) {
    const int v = heapPop(heap_).second;
    if (state_[v].alive) continue;
    state_[v].alive = 1;
    ++visited_;
    if (v == target) return state_[v].dist;
    relaxEdgePaths(v, [&](int w) { return (V[w] - goal).norm(); });
  }
  return kInf;
}

double FastMarchingQuery::edgePathBound(int source_vertex,
                                        const std::vector<int>& target_vertices) {
  if (target_vertices.empty()) return 0;
  const int source = fm_->local(source_vertex);
  const std::vector<int>& targets = localTargets(target_vertices);
  const auto& V = fm_->localMesh().vertices;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int t : targets) centroid += V[t] / static_cast<double>(targets.size());
  int hub = targets[0];
  for (int t : targets)
    if ((V[t] - centroid).squaredNorm() < (V[hub] - centroid).squaredNorm()) hub = t;
  const double to_hub = localEdgePathLength(source, hub);
  std::size_t visits = visited_;
  if (!std::isfinite(to_hub)) return kInf;
  // Dijkstra on the edges from the hub until every target is settled.
  newQuery();
  if (pending_.size() != state_.size()) pending_.assign(state_.size(), 0);
  std::size_t remaining = 0;
  for (int t : targets)
    if (pending_[t] != current_) {
      pending_[t] = current_;
      ++remaining;
    }
  heap_.clear();
  touch(hub);
  state_[hub].dist = 0;
  heapPush(heap_, 0.0, hub);
  double farthest = kInf;
  while (!heap_.empty()) {
    const int v = heapPop(heap_).second;
    if (state_[v].alive) continue;
    state_[v].alive = 1;
    ++visits;
    if (pending_[v] == current_) {
      pending_[v] = 0;
      if (--remaining == 0) {
        farthest = state_[v].dist;
        break;
      }
    }
    relaxEdgePaths(v, [](int) { return 0.0; });
  }
  visited_ = visits;
  return to_hub + farthest;
}

void FastMarchingQuery::marchToAll(int source, const std::vector<int>& targets, double bound) {
  if (dir_.size() != state_.size()) dir_.assign(state_.size(), Eigen::Vector3f::Zero());
  track_directions_ = true;
  run(fm_->local(source), -1, &localTargets(targets), false, bound);
  track_directions_ = false;
}

double FastMarchingQuery::run(int source, int target, const std::vector<int>* targets, bool guided,
                              double bound) {
  newQuery();
  const auto& V = fm_->localMesh().vertices;
  const auto& adj = fm_->localAdjacency();
  const auto& offsets = fm_->cornerOffsets();
  const auto& corners = fm_->corners();
  const auto& lengths = fm_->edgeLengths();
  const auto& dep_offsets = fm_->dependentOffsets();
  const auto& deps = fm_->dependents();
  const auto& edge_offsets = fm_->edgeCornerOffsets();
  const auto& edge_corners = fm_->edgeCorners();
  const Eigen::Vector3d goal = target >= 0 ? V[target] : Eigen::Vector3d::Zero();
  auto key = [&](int v, double t) { return guided && target >= 0 ? t + (V[v] - goal).norm() : t; };
  const bool prune = target >= 0 && std::isfinite(bound);
  const bool prune_multi = targets && !targets->empty() && std::isfinite(bound);
  // Multi-target pruning: w is off every path shorter than `bound` to any target. First against
  // the targets' bounding ball (|w - t| >= |w - centre| - radius), then, for a few targets, each.
  Eigen::Vector3d ball_centre = Eigen::Vector3d::Zero();
  double ball_radius = 0;
  if (prune_multi) {
    for (int g : *targets) ball_centre += V[g] / static_cast<double>(targets->size());
    for (int g : *targets) ball_radius = std::max(ball_radius, (V[g] - ball_centre).norm());
  }
  auto offAllPaths = [&](int w, double t) {
    if (t + (V[w] - ball_centre).norm() - ball_radius > bound) return true;
    if (targets->size() > 8) return false;
    for (int g : *targets)
      if (t + (V[w] - V[g]).norm() <= bound) return false;
    return true;
  };
  heap_.clear();
  visited_ = 0;
  touch(source);
  state_[source].dist = 0;
  // Multi-target: count the distinct targets still to accept (a target is marked by its
  // stamp in pending_).
  std::size_t remaining = 0;
  if (targets) {
    if (pending_.size() != state_.size()) pending_.assign(state_.size(), 0);
    for (int t : *targets)
      if (pending_[t] != current_) {
        pending_[t] = current_;
        ++remaining;
      }
  }
  const auto& N = fm_->localMesh().normals;
  // The direction at the source towards a neighbour w of the source: (w - s) in its tangent plane.
  auto sourceDirection = [&](int w) {
    Eigen::Vector3d d = V[w] - V[source];
    if (!N.empty()) d -= d.dot(N[source]) * N[source];
    const double len = d.norm();
    return len > 0 ? Eigen::Vector3f((d / len).cast<float>()) : Eigen::Vector3f::Zero();
  };
  auto directionOf = [&](int from, int to) {
    return from == source ? sourceDirection(to) : dir_[from];
  };
  heapPush(heap_, key(source, 0), source);
  while (!heap_.empty()) {
    const int v = heapPop(heap_).second;
    if (state_[v].alive) continue;
    state_[v].alive = 1;
    ++visited_;
    // The relaxations below read scattered tables (the neighbours' states and corners): ask for
    // them all first, so that their cache misses overlap instead of following one another; and
    // for the tables of the vertex likely next (the heap's top), a whole visit ahead.
    if (!heap_.empty()) {
      const int next = heap_.front().second, first = adj.neighbour_offsets[next];
      __builtin_prefetch(&adj.neighbours[first]);
      __builtin_prefetch(&edge_offsets[first]);
      __builtin_prefetch(&lengths[first]);
    }
    for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k) {
      __builtin_prefetch(&state_[adj.neighbours[k]]);
      for (int e = edge_offsets[k]; e < edge_offsets[k + 1]; ++e)
        __builtin_prefetch(&corners[edge_corners[e]]);
    }
    // Corners [first, last) of edgeCorners() when given, else all of w's corners (scanned).
    auto relax = [&](int w, double edge_candidate, const int* first, const int* last) {
      touch(w);
      if (state_[w].alive) return;
      double best = std::min(state_[w].dist, edge_candidate);
      Eigen::Vector3f best_dir(0.f, 0.f, 0.f);  // set where improved_dir
      bool improved_dir = track_directions_ && edge_candidate < state_[w].dist;
      if (improved_dir) best_dir = directionOf(v, w);
      const int n_scan = first ? static_cast<int>(last - first) : offsets[w + 1] - offsets[w];
      for (int i = 0; i < n_scan; ++i) {
        const auto& cn = corners[first ? first[i] : offsets[w] + i];
        if (cn.b != v && cn.c != v) continue;
        const double tb = alive(cn.b) ? state_[cn.b].dist : kInf;
        const double tc = alive(cn.c) ? state_[cn.c].dist : kInf;
        double wb = 0, wc = 0;
        const double t = track_directions_
                             ? fmmTriangleUpdate(cn.g11, cn.g12, cn.g22, tb, tc, &wb, &wc)
                             : fmmTriangleUpdate(cn.g11, cn.g12, cn.g22, tb, tc);
        if (t < best) {
          best = t;
          if (track_directions_) {
            Eigen::Vector3f d = Eigen::Vector3f::Zero();
            if (wb > 0) d += static_cast<float>(wb) * directionOf(cn.b, w);
            if (wc > 0) d += static_cast<float>(wc) * directionOf(cn.c, w);
            const float len = d.norm();
            best_dir = len > 0 ? Eigen::Vector3f(d / len) : directionOf(v, w);
            improved_dir = true;
          }
        }
      }
      if (best < state_[w].dist) {
        state_[w].dist = best;
        if (improved_dir) dir_[w] = best_dir;
        if (prune && best + (V[w] - goal).norm() > bound) return;
        if (prune_multi && offAllPaths(w, best)) return;
        heapPush(heap_, key(w, best), w);
      }
    };
    for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k)
      relax(adj.neighbours[k], state_[v].dist + lengths[k], edge_corners.data() + edge_offsets[k],
            edge_corners.data() + edge_offsets[k + 1]);
    for (int k = dep_offsets[v]; k < dep_offsets[v + 1]; ++k)
      relax(deps[k], kInf, nullptr, nullptr);
    if (v == target) break;
    if (targets && pending_[v] == current_) {
      pending_[v] = 0;
      if (--remaining == 0) break;
    }
  }
  return target >= 0 && alive(target) ? state_[target].dist : kInf;
}

GeodesicPath FastMarchingQuery::path(int source_vertex, int target_vertex, bool guided,
                                     double bound) {
  GeodesicPath out;
  const int source = fm_->local(source_vertex), target = fm_->local(target_vertex);
  track_directions_ = false;
  out.length = run(source, target, nullptr, guided, bound);
  if (!std::isfinite(out.length)) return out;
  trace(source, target, out);
  tangents(source, target, out);
  return out;
}

GeodesicPath FastMarchingQuery::traceTo(int source_vertex, int target_vertex) const {
  GeodesicPath out;
  const int source = fm_->local(source_vertex), target = fm_->local(target_vertex);
  out.length = localDistance(target);
  if (!std::isfinite(out.length)) return out;
  trace(source, target, out);
  tangents(source, target, out);
  return out;
}

void FastMarchingQuery::tangents(int source, int target, GeodesicPath& out) const {
  const auto& mesh = fm_->localMesh();
  // The end tangent is the chord to the first path point a few edge lengths away, projected
  // onto the tangent plane (at least 3 edges or 15% of the path away): near its source the
  // marched distance is least accurate and the traced path bends onto mesh edges, and on a
  // smooth surface the projected chord of a geodesic points along its tangent.
  const double reach = std::min(0.5 * out.length, std::max(3.0 * mean_edge_, 0.15 * out.length));
  auto tangent = [&](int vertex, const Eigen::Vector3d& from, bool forward) {
    const Eigen::Vector3d n = mesh.normals.empty() ? Eigen::Vector3d::Zero() : mesh.normals[vertex];
    const auto& pl = out.polyline;
    const int count = static_cast<int>(pl.size());
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    for (int i = 1; i < count; ++i) {
      const Eigen::Vector3d& q = forward ? pl[i] : pl[count - 1 - i];
      Eigen::Vector3d d = q - from;
      d -= d.dot(n) * n;
      if (d.norm() > 1e-12 * (1 + from.norm())) best = d.normalized();
      if ((q - from).norm() >= reach && best.squaredNorm() > 0) break;
    }
    return best;
  };
  out.target_tangent = tangent(target, mesh.vertices[target], true);
  out.source_tangent = tangent(source, mesh.vertices[source], false);
  // The tie: the field also falls steeply on the target's far side from the traced path (on a
  // smooth field a neighbour there lies uphill: its rate is -cos of its angle to the path). On
  // the cut locus itself the best of a ring of neighbours falls at about cos 30 = 0.87; 0.7
  // admits a second path up to 0.3 edge longer, the order of the march's own error. (0.5 also
  // marked points near the curve skeleton's ends, where the path over the end competes: a
  // 15,000-point ellipsoid cloud's graph then lay 0.026 of the diagonal from its mesh's graph,
  // against 0.009 at 0.7.)
  constexpr double kTieRate = 0.7;
  out.tied = false;
  if (target == source || out.target_tangent.squaredNorm() == 0) return;
  const auto& adj = fm_->localAdjacency();
  const Eigen::Vector3d& pv = mesh.vertices[target];
  const double tv = localDistance(target);
  for (int k = adj.neighbour_offsets[target]; k < adj.neighbour_offsets[target + 1]; ++k) {
    const int w = adj.neighbours[k];
    if ((mesh.vertices[w] - pv).dot(out.target_tangent) >= 0) continue;
    if (tv - localDistance(w) >= kTieRate * fm_->edgeLengths()[k]) {
      out.tied = true;
      break;
    }
  }
}

// Where the descent is: at a vertex (vertex >= 0), or on edge (ea, eb) at parameter lambda,
// having entered it from face from_face.
struct FastMarchingQuery::TraceState {
  int vertex = -1, ea = -1, eb = -1, from_face = -1;
  double lambda = 0;
  Eigen::Vector3d point(const std::vector<Eigen::Vector3d>& V) const {
    return vertex >= 0 ? V[vertex] : Eigen::Vector3d((1 - lambda) * V[ea] + lambda * V[eb]);
  }
};

bool FastMarchingQuery::fieldGradient(int f, Eigen::Vector3d& g) const {
  const auto& V = fm_->localMesh().vertices;
  const Face& F = fm_->localMesh().faces[f];
  const double t0 = localDistance(F[0]), t1 = localDistance(F[1]), t2 = localDistance(F[2]);
  if (!std::isfinite(t0) || !std::isfinite(t1) || !std::isfinite(t2)) return false;
  const Eigen::Vector3d e1 = V[F[1]] - V[F[0]], e2 = V[F[2]] - V[F[0]];
  const double a = e1.dot(e1), b = e1.dot(e2), c = e2.dot(e2), det = a * c - b * b;
  if (!(det > 0)) return false;
  const double d1 = t1 - t0, d2 = t2 - t0;
  g = ((c * d1 - b * d2) / det) * e1 + ((a * d2 - b * d1) / det) * e2;
  return true;
}

bool FastMarchingQuery::stepFromVertex(TraceState& s) const {
  const auto& V = fm_->localMesh().vertices;
  const auto& F = fm_->localMesh().faces;
  const auto& adj = fm_->localAdjacency();
  const int vertex = s.vertex;
  const Eigen::Vector3d& pv = V[vertex];
  const double tv = localDistance(vertex);
  // The steepest way down: along an edge, or into a face whose gradient points inside it.
  double best_rate = 0;
  int best_vertex = -1, best_face = -1, fb = -1, fc = -1;
  double best_lambda = 0;
  for (int k = adj.neighbour_offsets[vertex]; k < adj.neighbour_offsets[vertex + 1]; ++k) {
    const int w = adj.neighbours[k];
    const double rate = (tv - localDistance(w)) / fm_->edgeLengths()[k];
    if (std::isfinite(rate) && rate > best_rate) {
      best_rate = rate;
      best_vertex = w;
      best_face = -1;
    }
  }
  for (int k = adj.face_offsets[vertex]; k < adj.face_offsets[vertex + 1]; ++k) {
    const int f = adj.vertex_faces[k];
    Eigen::Vector3d g;
    if (!fieldGradient(f, g)) continue;
    int j = 0;
    while (F[f][j] != vertex) ++j;
    const int b = F[f][(j + 1) % 3], c = F[f][(j + 2) % 3];
    const Eigen::Vector3d e1 = V[b] - pv, e2 = V[c] - pv, d = -g;
    const double a11 = e1.dot(e1), a12 = e1.dot(e2), a22 = e2.dot(e2), det = a11 * a22 - a12 * a12;
    if (!(det > 0)) continue;
    const double r1 = e1.dot(d), r2 = e2.dot(d);
    const double alpha = (a22 * r1 - a12 * r2) / det, beta = (a11 * r2 - a12 * r1) / det;
    if (alpha < 0 || beta < 0 || alpha + beta <= 0) continue;
    const double rate = g.norm();
    if (rate > best_rate) {
      best_rate = rate;
      best_face = f;
      best_vertex = -1;
      fb = b;
      fc = c;
      best_lambda = beta / (alpha + beta);
    }
  }
  if (best_face >= 0) {
    s.ea = fb;
    s.eb = fc;
    s.lambda = best_lambda;
    s.from_face = best_face;
    s.vertex = -1;
    return true;
  }
  if (best_vertex >= 0) {
    s.vertex = best_vertex;
    return true;
  }
  return false;  // a local minimum other than the source
}

void FastMarchingQuery::stepFromEdge(int source, TraceState& s) const {
  const auto& V = fm_->localMesh().vertices;
  const auto& F = fm_->localMesh().faces;
  const int ea = s.ea, eb = s.eb;
  if (ea == source || eb == source || s.lambda <= 1e-12 || s.lambda >= 1 - 1e-12) {
    s.vertex = ea == source ? ea : eb == source ? eb : s.lambda <= 1e-12 ? ea : eb;
    return;
  }
  // Slide to the edge's lower end when the field cannot carry the path across the next face.
  auto slide = [&]() { s.vertex = localDistance(ea) <= localDistance(eb) ? ea : eb; };
  int k = 0;
  while (!((F[s.from_face][k] == ea && F[s.from_face][(k + 1) % 3] == eb) ||
           (F[s.from_face][k] == eb && F[s.from_face][(k + 1) % 3] == ea)))
    ++k;
  const int g_face = fm_->faceAcross(s.from_face, k);
  Eigen::Vector3d g;
  if (g_face < 0 || !fieldGradient(g_face, g)) return slide();
  int c = -1;
  for (int j = 0; j < 3; ++j)
    if (F[g_face][j] != ea && F[g_face][j] != eb) c = F[g_face][j];
  if (c == source) {
    s.vertex = source;
    return;
  }
  const Eigen::Vector3d x = s.point(V);
  const Eigen::Vector3d d = -g, ab = V[eb] - V[ea];
  Eigen::Vector3d inward = V[c] - V[ea];
  inward -= inward.dot(ab) / ab.squaredNorm() * ab;
  if (d.dot(inward) <= 0) return slide();
  // The ray x + t d leaves face g_face through edge (ea, c) or (eb, c).
  const Eigen::Vector3d N = ab.cross(V[c] - V[ea]);
  for (const auto& [p, q] : {std::make_pair(ea, c), std::make_pair(eb, c)}) {
    const Eigen::Vector3d pq = V[q] - V[p];
    const double denom = d.cross(pq).dot(N);
    if (std::abs(denom) < 1e-300) continue;
    const double t = (V[p] - x).cross(pq).dot(N) / denom;
    const double u = (V[p] - x).cross(d).dot(N) / denom;
    if (t > 0 && u >= -1e-9 && u <= 1 + 1e-9) {
      s.ea = p;
      s.eb = q;
      s.lambda = std::clamp(u, 0.0, 1.0);
      s.from_face = g_face;
      return;
    }
  }
  slide();
}

void FastMarchingQuery::descendOverVertices(int source, const TraceState& s,
                                            GeodesicPath& out) const {
  const auto& V = fm_->localMesh().vertices;
  const auto& adj = fm_->localAdjacency();
  int v = s.vertex >= 0 ? s.vertex : (localDistance(s.ea) <= localDistance(s.eb) ? s.ea : s.eb);
  if (s.vertex < 0) out.polyline.push_back(V[v]);
  for (std::size_t guard = 0; v != source && guard < visited_ + 10; ++guard) {
    int next = -1;
    double tn = localDistance(v);
    for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k)
      if (localDistance(adj.neighbours[k]) < tn) {
        tn = localDistance(adj.neighbours[k]);
        next = adj.neighbours[k];
      }
    if (next < 0) break;
    v = next;
    out.polyline.push_back(V[v]);
  }
  if (v != source) out.polyline.push_back(V[source]);
}

void FastMarchingQuery::trace(int source, int target, GeodesicPath& out) const {
  const auto& V = fm_->localMesh().vertices;
  out.polyline.clear();
  out.polyline.push_back(V[target]);
  TraceState s;
  s.vertex = target;
  const std::size_t max_steps = 4 * visited_ + 1000;
  bool ok = false;
  for (std::size_t step = 0; step < max_steps; ++step) {
    if (s.vertex == source) {
      ok = true;
      break;
    }
    if (s.vertex >= 0) {
      if (!stepFromVertex(s)) break;  // give up on the face walk
    } else {
      stepFromEdge(source, s);
    }
    out.polyline.push_back(s.point(V));
  }
  // Fallback: steepest descent over vertices from where the walk stopped.
  if (!ok) descendOverVertices(source, s, out);
  out.traced = ok;
}

}  // namespace medskel
