#include "medskel/common/shapes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <random>
#include <unordered_map>

#include "medskel/common/geometry.h"
#include "medskel/common/kd_tree.h"

namespace medskel {
namespace shapes {

namespace {

bool has3(const Face& f, int v) { return f[0] == v || f[1] == v || f[2] == v; }

// Orients every face so that its normal agrees with `outward(centroid)`.
void orientFaces(TriangleMesh& m,
                 const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& outward) {
  for (Face& f : m.faces) {
    const Eigen::Vector3d& a = m.vertices[f[0]];
    const Eigen::Vector3d& b = m.vertices[f[1]];
    const Eigen::Vector3d& c = m.vertices[f[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot(outward((a + b + c) / 3.0)) < 0) std::swap(f[1], f[2]);
  }
}

// Surface of revolution around z of a profile (rho_i, z_i) from bottom pole (rho=0) to top pole.
TriangleMesh revolve(const std::vector<std::pair<double, double>>& profile, int segments) {
  TriangleMesh m;
  const int rings = static_cast<int>(profile.size());
  m.vertices.emplace_back(0, 0, profile.front().second);
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double t = 2 * kPi * j / segments;
      m.vertices.emplace_back(profile[i].first * std::cos(t), profile[i].first * std::sin(t),
                              profile[i].second);
    }
  m.vertices.emplace_back(0, 0, profile.back().second);
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [segments](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    m.faces.push_back({0, ring(1, j + 1), ring(1, j)});
    m.faces.push_back({top, ring(rings - 2, j), ring(rings - 2, j + 1)});
  }
  for (int i = 1; i + 2 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = ring(i, j), b = ring(i, j + 1), c = ring(i + 1, j + 1), d = ring(i + 1, j);
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  return m;
}

TriangleMesh icosphere(int subdivisions) {
  TriangleMesh m;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const double base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                              {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                              {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& v : base) m.vertices.push_back(Eigen::Vector3d(v[0], v[1], v[2]).normalized());
  m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      const int idx = static_cast<int>(m.vertices.size()) - 1;
      midpoint.emplace(key, idx);
      return idx;
    };
    std::vector<Face> faces;
    faces.reserve(m.faces.size() * 4);
    for (const Face& f : m.faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      faces.push_back({f[0], ab, ca});
      faces.push_back({f[1], bc, ab});
      faces.push_back({f[2], ca, bc});
      faces.push_back({ab, bc, ca});
    }
    m.faces.swap(faces);
  }
  return m;
}
}  // namespace

TriangleMesh sphere(double R, int subdivisions) { return ellipsoid(R, R, R, subdivisions); }

TriangleMesh ellipsoid(double a, double b, double c, int subdivisions) {
  TriangleMesh m = icosphere(subdivisions);
  for (auto& v : m.vertices) v = Eigen::Vector3d(a * v.x(), b * v.y(), c * v.z());
  orientFaces(m, [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p.x() / (a * a), p.y() / (b * b), p.z() / (c * c));
  });
  computeVertexNormals(m);
  return m;
}

TriangleMesh ellipsoidUV(double a, double b, double c, int segments, int rings) {
  std::vector<std::pair<double, double>> profile;
  for (int i = 0; i <= rings; ++i) {
    const double phi = -kPi / 2 + kPi * i / rings;
    profile.emplace_back(std::cos(phi), std::sin(phi));
  }
  TriangleMesh m = revolve(profile, segments);
  for (auto& v : m.vertices) v = Eigen::Vector3d(a * v.x(), b * v.y(), c * v.z());
  orientFaces(m, [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p.x() / (a * a), p.y() / (b * b), p.z() / (c * c));
  });
  computeVertexNormals(m);
  return m;
}

TriangleMesh torus(double R, double r, int major_segments, int minor_segments, double grading) {
  // Graded: the ring angle u(t) = 2 pi t + s sin(2 pi t), t = i / major, steps as
  // 1 + s cos(2 pi t), so the longest is (1 + s) / (1 - s) = grading times the shortest.
  const double g = std::max(1.0, grading), slope = (g - 1) / (g + 1);
  TriangleMesh m;
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      const double t = static_cast<double>(i) / major_segments;
      const double u = 2 * kPi * t + slope * std::sin(2 * kPi * t),
                   v = 2 * kPi * j / minor_segments;
      m.vertices.emplace_back((R + r * std::cos(v)) * std::cos(u),
                              (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [&](int i, int j) {
    return (i % major_segments) * minor_segments + (j % minor_segments);
  };
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  orientFaces(m, [&](const Eigen::Vector3d& p) {
    const double rho = std::hypot(p.x(), p.y());
    const Eigen::Vector3d centre(R * p.x() / rho, R * p.y() / rho, 0.0);
    return Eigen::Vector3d(p - centre);
  });
  computeVertexNormals(m);
  return m;
}

TriangleMesh splitRing(double R, double r, double gap, int major_segments, int minor_segments,
                       int cap_rings) {
  // The tube runs from angle u0 to 2 pi - u0 (the chord between its end planes at radius R is
  // the gap), each end closed by a flat disc of cap_rings rings around a centre vertex.
  const double u0 = std::asin(std::clamp(gap / (2 * R), 0.0, 1.0));
  TriangleMesh m;
  const auto at = [&](double u, double rho, double v) {
    return Eigen::Vector3d((R + rho * std::cos(v)) * std::cos(u),
                           (R + rho * std::cos(v)) * std::sin(u), rho * std::sin(v));
  };
  const auto ring = [&](double u, double rho) {
    const int first = static_cast<int>(m.vertices.size());
    for (int j = 0; j < minor_segments; ++j)
      m.vertices.push_back(at(u, rho, 2 * kPi * j / minor_segments));
    return first;
  };
  // Each face is turned to face `outward`.
  const auto face = [&](int a, int b, int c, const Eigen::Vector3d& outward) {
    const Eigen::Vector3d n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
    if (n.dot(outward) < 0) std::swap(b, c);
    m.faces.push_back({a, b, c});
  };
  const auto next = [&](int j) { return (j + 1) % minor_segments; };
  std::vector<int> tube;
  for (int i = 0; i <= major_segments; ++i)
    tube.push_back(ring(u0 + (2 * kPi - 2 * u0) * i / major_segments, r));
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      const int a = tube[i] + j, b = tube[i + 1] + j, c = tube[i + 1] + next(j),
                d = tube[i] + next(j);
      const Eigen::Vector3d mid = (m.vertices[a] + m.vertices[c]) / 2;
      const double rho = std::hypot(mid.x(), mid.y());
      const Eigen::Vector3d out = mid - Eigen::Vector3d(R * mid.x() / rho, R * mid.y() / rho, 0);
      face(a, b, c, out);
      face(a, c, d, out);
    }
  for (int end = 0; end < 2; ++end) {
    const double u = end == 0 ? u0 : 2 * kPi - u0;
    const Eigen::Vector3d tangent(-std::sin(u), std::cos(u), 0);
    const Eigen::Vector3d out = end == 0 ? Eigen::Vector3d(-tangent) : tangent;
    int outer = end == 0 ? tube.front() : tube.back();
    for (int k = cap_rings - 1; k >= 1; --k) {
      const int inner = ring(u, r * k / cap_rings);
      for (int j = 0; j < minor_segments; ++j) {
        face(outer + j, outer + next(j), inner + next(j), out);
        face(outer + j, inner + next(j), inner + j, out);
      }
      outer = inner;
    }
    const int centre = static_cast<int>(m.vertices.size());
    m.vertices.push_back(at(u, 0, 0));
    for (int j = 0; j < minor_segments; ++j) face(outer + j, outer + next(j), centre, out);
  }
  computeVertexNormals(m);
  return m;
}

TriangleMesh capsule(double r, double h, int segments, int cap_rings, int body_rings) {
  std::vector<std::pair<double, double>> profile;
  for (int i = 0; i <= cap_rings; ++i) {
    const double phi = -kPi / 2 + (kPi / 2) * i / cap_rings;
    profile.emplace_back(r * std::cos(phi), -h + r * std::sin(phi));
  }
  for (int i = 1; i < body_rings; ++i) profile.emplace_back(r, -h + 2 * h * i / body_rings);
  for (int i = 0; i <= cap_rings; ++i) {
    const double phi = (kPi / 2) * i / cap_rings;
    profile.emplace_back(r * std::cos(phi), h + r * std::sin(phi));
  }
  TriangleMesh m = revolve(profile, segments);
  orientFaces(m, [&](const Eigen::Vector3d& p) {
    const double z = std::clamp(p.z(), -h, h);
    return Eigen::Vector3d(p - Eigen::Vector3d(0, 0, z));
  });
  computeVertexNormals(m);
  return m;
}

TriangleMesh cylinder(double r, double h, int segments, int body_rings, int cap_rings) {
  std::vector<std::pair<double, double>> profile;
  for (int i = 0; i < cap_rings; ++i) profile.emplace_back(r * i / cap_rings, -h);
  for (int i = 0; i <= body_rings; ++i) profile.emplace_back(r, -h + 2 * h * i / body_rings);
  for (int i = cap_rings - 1; i >= 0; --i) profile.emplace_back(r * i / cap_rings, h);
  TriangleMesh m = revolve(profile, segments);
  orientFaces(m, [&](const Eigen::Vector3d& p) {
    if (std::abs(std::abs(p.z()) - h) < 1e-12 * (1 + h)) return Eigen::Vector3d(0, 0, p.z());
    return Eigen::Vector3d(p.x(), p.y(), 0);
  });
  computeVertexNormals(m);
  return m;
}

TriangleMesh box(double a, double b, double c, double spacing) {
  const int n[3] = {std::max(1, static_cast<int>(std::lround(2 * a / spacing))),
                    std::max(1, static_cast<int>(std::lround(2 * b / spacing))),
                    std::max(1, static_cast<int>(std::lround(2 * c / spacing)))};
  const double half[3] = {a, b, c};
  TriangleMesh m;
  std::map<std::array<int, 3>, int> index;
  auto vertex = [&](std::array<int, 3> ijk) {
    auto it = index.find(ijk);
    if (it != index.end()) return it->second;
    Eigen::Vector3d p;
    for (int d = 0; d < 3; ++d) p[d] = -half[d] + 2 * half[d] * ijk[d] / n[d];
    m.vertices.push_back(p);
    const int id = static_cast<int>(m.vertices.size()) - 1;
    index.emplace(ijk, id);
    return id;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side <= 1; ++side)
      for (int i = 0; i < n[u]; ++i)
        for (int j = 0; j < n[v]; ++j) {
          auto corner = [&](int di, int dj) {
            std::array<int, 3> ijk;
            ijk[axis] = side * n[axis];
            ijk[u] = i + di;
            ijk[v] = j + dj;
            return vertex(ijk);
          };
          const int p00 = corner(0, 0), p10 = corner(1, 0), p11 = corner(1, 1), p01 = corner(0, 1);
          m.faces.push_back({p00, p10, p11});
          m.faces.push_back({p00, p11, p01});
        }
  }
  orientFaces(m, [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d rel(p.x() / a, p.y() / b, p.z() / c);
    int axis = 0;
    rel.cwiseAbs().maxCoeff(&axis);
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    out[axis] = rel[axis] > 0 ? 1 : -1;
    return out;
  });
  computeVertexNormals(m);
  return m;
}

TriangleMesh implicitSurface(const std::function<double(const Eigen::Vector3d&)>& f,
                             const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double h,
                             int relax_iterations) {
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h)) + 1;
  auto gid = [&](int i, int j, int k) { return (static_cast<long>(k) * ny + j) * nx + i; };
  auto gpos = [&](long id) {
    const long i = id % nx, j = (id / nx) % ny, k = id / (static_cast<long>(nx) * ny);
    return Eigen::Vector3d(lo.x() + i * h, lo.y() + j * h, lo.z() + k * h);
  };
  std::vector<double> value(static_cast<std::size_t>(nx) * ny * nz);
  for (long id = 0; id < static_cast<long>(value.size()); ++id) {
    double v = f(gpos(id));
    if (std::abs(v) < 1e-9 * h) v = 1e-9 * h;  // keep the surface off the grid vertices
    value[id] = v;
  }
  TriangleMesh m;
  std::unordered_map<long long, int> edge_vertex;
  auto crossing = [&](long a, long b) {
    if (a > b) std::swap(a, b);
    const long long key = static_cast<long long>(a) * static_cast<long long>(value.size()) + b;
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double t = value[a] / (value[a] - value[b]);
    m.vertices.push_back(gpos(a) + t * (gpos(b) - gpos(a)));
    const int idx = static_cast<int>(m.vertices.size()) - 1;
    edge_vertex.emplace(key, idx);
    return idx;
  };
  // Kuhn triangulation of the cube: 6 tetrahedra around the main diagonal, consistent across cells.
  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                  {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        long corner[8];
        for (int c = 0; c < 8; ++c) corner[c] = gid(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
        for (const auto& tet : kTets) {
          long in[4], out[4];
          int ni = 0, no = 0;
          for (int c = 0; c < 4; ++c) {
            const long g = corner[tet[c]];
            if (value[g] < 0)
              in[ni++] = g;
            else
              out[no++] = g;
          }
          if (ni == 0 || no == 0) continue;
          Eigen::Vector3d cin = Eigen::Vector3d::Zero(), cout = Eigen::Vector3d::Zero();
          for (int c = 0; c < ni; ++c) cin += gpos(in[c]) / ni;
          for (int c = 0; c < no; ++c) cout += gpos(out[c]) / no;
          auto emit = [&](int a, int b, int c) {
            const Eigen::Vector3d n =
                (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
            if (n.dot(cout - cin) < 0) std::swap(b, c);
            m.faces.push_back({a, b, c});
          };
          if (ni == 1 || no == 1) {
            const long lone = ni == 1 ? in[0] : out[0];
            const long* others = ni == 1 ? out : in;
            emit(crossing(lone, others[0]), crossing(lone, others[1]), crossing(lone, others[2]));
          } else {
            const int a = crossing(in[0], out[0]), b = crossing(in[0], out[1]);
            const int c = crossing(in[1], out[1]), d = crossing(in[1], out[0]);
            emit(a, b, c);
            emit(a, c, d);
          }
        }
      }
  // Relaxation: move each vertex towards its neighbours' mean, then back onto the zero set.
  const MeshAdjacency adj = buildAdjacency(m);
  auto gradient = [&](const Eigen::Vector3d& p) {
    const double e = 1e-4 * h;
    Eigen::Vector3d g;
    for (int d = 0; d < 3; ++d) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp[d] = e;
      g[d] = (f(p + dp) - f(p - dp)) / (2 * e);
    }
    return g;
  };
  for (int it = 0; it < relax_iterations; ++it) {
    std::vector<Eigen::Vector3d> next(m.vertices.size());
    for (int v = 0; v < static_cast<int>(m.vertices.size()); ++v) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      const int deg = adj.degree(v);
      for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k)
        mean += m.vertices[adj.neighbours[k]];
      Eigen::Vector3d p =
          deg > 0 ? Eigen::Vector3d(0.5 * m.vertices[v] + 0.5 * mean / deg) : m.vertices[v];
      for (int newton = 0; newton < 3; ++newton) {
        const Eigen::Vector3d g = gradient(p);
        const double g2 = g.squaredNorm();
        if (g2 < 1e-20) break;
        p -= f(p) / g2 * g;
      }
      next[v] = p;
    }
    m.vertices.swap(next);
  }
  computeVertexNormals(m);
  return m;
}

TriangleMesh doubleTorus(double R, double r, double h, int relax_iterations) {
  auto torus_sdf = [R, r](const Eigen::Vector3d& p, double cx) {
    const double q = std::hypot(p.x() - cx, p.y()) - R;
    return std::hypot(q, p.z()) - r;
  };
  auto f = [&](const Eigen::Vector3d& p) { return std::min(torus_sdf(p, -R), torus_sdf(p, R)); };
  const double m = r + 2 * h;
  return implicitSurface(f, Eigen::Vector3d(-2 * R - m, -R - m, -r - 2 * h),
                         Eigen::Vector3d(2 * R + m, R + m, r + 2 * h), h, relax_iterations);
}

TriangleMesh holedPlate(int holes, double hole_radius, double thickness, double h) {
  // A row of `holes` round holes, 3 hole radii apart, through a slab with rounded rims: the
  // slab is the set within thickness/2 of a flat rectangle minus the holes' discs.
  const double pitch = 3.0 * hole_radius, half = thickness / 2;
  const double length = pitch * holes / 2.0, width = 1.5 * hole_radius;
  auto f = [=](const Eigen::Vector3d& p) {
    // Distance in the plane to the rectangle minus the discs, then to the slab around it.
    const double dx = std::max(std::abs(p.x()) - length, 0.0),
                 dy = std::max(std::abs(p.y()) - width, 0.0);
    double planar = std::hypot(dx, dy);
    for (int k = 0; k < holes; ++k) {
      const double cx = -length + pitch * (k + 0.5);
      planar = std::max(planar, hole_radius - std::hypot(p.x() - cx, p.y()));
    }
    return std::hypot(planar, p.z()) - half;
  };
  const Eigen::Vector3d margin(half + 2 * h, half + 2 * h, half + 2 * h);
  return implicitSurface(f, Eigen::Vector3d(-length, -width, 0) - margin,
                         Eigen::Vector3d(length, width, 0) + margin, h);
}

TriangleMesh lattice(int nodes, double bar_radius, double h, int* genus) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bars;
  for (int i = 0; i < nodes; ++i)
    for (int j = 0; j < nodes; ++j)
      for (int k = 0; k + 1 < nodes; ++k) {
        bars.push_back({{double(i), double(j), double(k)}, {double(i), double(j), double(k + 1)}});
        bars.push_back({{double(i), double(k), double(j)}, {double(i), double(k + 1), double(j)}});
        bars.push_back({{double(k), double(i), double(j)}, {double(k + 1), double(i), double(j)}});
      }
  if (genus) *genus = static_cast<int>(bars.size()) - nodes * nodes * nodes + 1;
  const double pad = bar_radius + 2 * h;
  return implicitSurface(
      [&](const Eigen::Vector3d& p) {
        double d = std::numeric_limits<double>::max();
        for (const auto& [a, b] : bars)
          d = std::min(d, (closestPointOnSegment(p, a, b) - p).norm());
        return d - bar_radius;
      },
      Eigen::Vector3d::Constant(-pad), Eigen::Vector3d::Constant(nodes - 1 + pad), h, 3);
}

TriangleMesh withZeroAreaFaces(const TriangleMesh& input, int count, double duplicate_fraction,
                               unsigned seed, int* inserted) {
  TriangleMesh m = input;
  // Coordinates on a dyadic grid (2^-16) make midpoints and cross products exact, so the
  // inserted slivers have exactly zero area, as they do in CAD exports.
  for (auto& v : m.vertices)
    for (int d = 0; d < 3; ++d) v[d] = std::ldexp(std::round(std::ldexp(v[d], 16)), -16);
  // Directed edge -> face.
  std::map<std::pair<int, int>, int> face_of;
  for (int f = 0; f < static_cast<int>(m.faces.size()); ++f)
    for (int k = 0; k < 3; ++k) face_of[{m.faces[f][k], m.faces[f][(k + 1) % 3]}] = f;
  std::vector<char> used(m.faces.size(), 0);
  unsigned state = seed * 2654435761u + 1u;
  auto next = [&]() {
    state = state * 1664525u + 1013904223u;
    return state >> 8;
  };
  int done = 0;
  const int nf = static_cast<int>(m.faces.size());
  for (int attempt = 0; attempt < 20 * count && done < count; ++attempt) {
    const int f = static_cast<int>(next() % static_cast<unsigned>(nf)),
              k = static_cast<int>(next() % 3u);
    const Face F = m.faces[f];
    const int a = F[k], b = F[(k + 1) % 3], c = F[(k + 2) % 3];
    const auto across = face_of.find({b, a});
    if (used[f] || across == face_of.end() || used[across->second]) continue;
    used[f] = used[across->second] = 1;
    const bool duplicate = (next() % 1000u) < static_cast<unsigned>(1000 * duplicate_fraction);
    const int mid = static_cast<int>(m.vertices.size());
    m.vertices.push_back(duplicate ? m.vertices[a] : 0.5 * (m.vertices[a] + m.vertices[b]));
    // Face (a, b, c) is split at mid on its side only; the sliver (a, b, mid) closes the
    // T-junction against the unsplit face across (b, a).
    m.faces[f] = {a, mid, c};
    m.faces.push_back({mid, b, c});
    m.faces.push_back({a, b, mid});
    ++done;
  }
  if (inserted) *inserted = done;
  if (!m.normals.empty()) computeVertexNormals(m);
  return m;
}

TriangleMesh withNormalNoise(const TriangleMesh& input, double sigma, unsigned seed) {
  TriangleMesh m = input;
  if (m.normals.size() != m.vertices.size()) computeVertexNormals(m);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0, sigma * boundingBoxDiagonal(m.vertices));
  for (std::size_t v = 0; v < m.vertices.size(); ++v) m.vertices[v] += G(rng) * m.normals[v];
  computeVertexNormals(m);
  return m;
}

PointSet sampleCloud(const TriangleMesh& mesh, const CloudSampling& s) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> U(0, 1);
  const auto& V = mesh.vertices;
  std::vector<double> cumulative;
  cumulative.reserve(mesh.faces.size());
  double area = 0;
  for (const Face& f : mesh.faces) {
    area += 0.5 * (V[f[1]] - V[f[0]]).cross(V[f[2]] - V[f[0]]).norm();
    cumulative.push_back(area);
  }
  Eigen::Vector3d lo = V[0], hi = V[0];
  for (const auto& v : V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double diag = (hi - lo).norm(), centre_x = 0.5 * (lo.x() + hi.x());
  // Non-uniform density: draw from the whole surface, keep a point of the sparse half with
  // probability 1 / dense_factor, until `points` are kept.
  PointSet out;
  const long target = std::max<long>(0, s.points);
  while (static_cast<long>(out.points.size()) < target && area > 0) {
    const double pick = U(rng) * area;
    const std::size_t f = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        mesh.faces.size() - 1);
    double a = U(rng), b = U(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Face& F = mesh.faces[f];
    const Eigen::Vector3d p = V[F[0]] + a * (V[F[1]] - V[F[0]]) + b * (V[F[2]] - V[F[0]]);
    if (s.dense_factor > 1 && p.x() >= centre_x && U(rng) * s.dense_factor > 1) continue;
    if (s.scan_spacing > 0) {
      const double t =
          (p - lo).dot(Eigen::Vector3d(1, 0.6, 0.3).normalized()) / (s.scan_spacing * diag);
      if (std::abs(t - std::round(t)) > 1.0 / 40) continue;
    }
    out.points.push_back(p);
    out.normals.push_back((V[F[1]] - V[F[0]]).cross(V[F[2]] - V[F[0]]).normalized());
  }
  // Holes: around `holes` random points, remove the nearest points until the share is gone.
  if (s.hole_fraction > 0 && s.holes > 0 && !out.points.empty()) {
    const std::size_t n = out.points.size();
    const std::size_t per_hole = static_cast<std::size_t>(s.hole_fraction * n / s.holes);
    std::vector<char> removed(n, 0);
    std::vector<std::pair<double, std::size_t>> by_distance(n);
    for (int h = 0; h < s.holes; ++h) {
      const Eigen::Vector3d c = out.points[static_cast<std::size_t>(U(rng) * n) % n];
      for (std::size_t i = 0; i < n; ++i) by_distance[i] = {(out.points[i] - c).squaredNorm(), i};
      std::nth_element(by_distance.begin(), by_distance.begin() + std::min(n - 1, per_hole),
                       by_distance.end());
      for (std::size_t k = 0; k < std::min(n, per_hole); ++k) removed[by_distance[k].second] = 1;
    }
    PointSet kept;
    for (std::size_t i = 0; i < n; ++i)
      if (!removed[i]) {
        kept.points.push_back(out.points[i]);
        kept.normals.push_back(out.normals[i]);
      }
    out = std::move(kept);
  }
  if (s.normal_noise > 0 && !out.normals.empty()) {
    // A generator of its own, so that the positions of a cloud do not depend on it.
    std::mt19937_64 tilt_rng(s.seed * 2654435761ull + 17u);
    std::normal_distribution<double> T(0, s.normal_noise * kDegree);
    for (auto& n : out.normals) {
      const Eigen::Vector3d t = n + Eigen::Vector3d(T(tilt_rng), T(tilt_rng), T(tilt_rng));
      if (t.norm() > 1e-12) n = t.normalized();
    }
  }
  if (s.flip_fraction > 0 && !out.points.empty()) {
    const std::size_t n = out.points.size();
    const std::size_t count = std::min(n, static_cast<std::size_t>(s.flip_fraction * n));
    std::size_t centre = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (out.points[i].x() > out.points[centre].x()) centre = i;
    const Eigen::Vector3d c = out.points[centre];
    std::vector<std::pair<double, std::size_t>> by_distance(n);
    for (std::size_t i = 0; i < n; ++i) by_distance[i] = {(out.points[i] - c).squaredNorm(), i};
    std::sort(by_distance.begin(), by_distance.end());
    for (std::size_t k = 0; k < count; ++k) out.normals[by_distance[k].second] *= -1;
  }
  if (s.noise > 0) {
    std::normal_distribution<double> G(0, s.noise * diag);
    for (auto& p : out.points) p += Eigen::Vector3d(G(rng), G(rng), G(rng));
  }
  if (s.outlier_fraction > 0 && !out.points.empty()) {
    std::vector<float> xyz;
    xyz.reserve(3 * out.points.size());
    for (const auto& p : out.points)
      for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(p[k]));
    const KdTree3f tree(xyz.data(), out.points.size());
    const long wanted = std::lround(s.outlier_fraction * static_cast<double>(s.points));
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.1 * diag), a = lo - margin,
                          extent = hi - lo + 2 * margin;
    const double apart2 = std::pow(s.outlier_distance * diag, 2);
    std::normal_distribution<double> N(0, 1);
    const std::size_t samples = out.points.size();
    for (long tries = 0; static_cast<long>(out.points.size() - samples) < wanted &&
                         tries < 1000 * std::max<long>(wanted, 1);
         ++tries) {
      const Eigen::Vector3d p = a + Eigen::Vector3d(U(rng), U(rng), U(rng)).cwiseProduct(extent);
      const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
      float d2 = 0;
      if (tree.nearest(q, &d2) >= 0 && d2 < apart2) continue;
      out.points.push_back(p);
      Eigen::Vector3d n(N(rng), N(rng), N(rng));
      out.normals.push_back(n.norm() > 0 ? Eigen::Vector3d(n.normalized())
                                         : Eigen::Vector3d::UnitZ());
    }
  }
  if (s.grid > 0)
    for (auto& p : out.points)
      for (int k = 0; k < 3; ++k) p[k] = s.grid * std::round(p[k] / s.grid);
  for (auto& p : out.points) p += s.offset;
  if (!s.normals) out.normals.clear();
  return out;
}

TriangleMesh decimate(const TriangleMesh& input, long target_faces) {
  // Quadric error metrics (Garland and Heckbert 1997): each vertex carries the sum of the
  // squared distances to its faces' planes, weighted by area; the edge whose collapse costs the
  // least error goes first. A collapse must keep the surface a closed 2-manifold (the link
  // condition: the edge's endpoints share exactly the two opposite vertices) and must not fold
  // a face over (every moved face keeps its orientation within 78 degrees and a non-trivial
  // area), so the genus never changes.
  using Quadric = Eigen::Matrix4d;
  std::vector<Eigen::Vector3d> pos = input.vertices;
  std::vector<Face> faces = input.faces;
  const int nv = static_cast<int>(pos.size());
  std::vector<std::vector<int>> vfaces(nv);
  std::vector<char> alive(faces.size(), 1);
  std::vector<Quadric> q(nv, Quadric::Zero());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Face& F = faces[f];
    for (int v : F) vfaces[v].push_back(static_cast<int>(f));
    const Eigen::Vector3d n = (pos[F[1]] - pos[F[0]]).cross(pos[F[2]] - pos[F[0]]);
    const double area2 = n.norm();
    if (!(area2 > 0)) continue;
    const Eigen::Vector4d plane(n.x() / area2, n.y() / area2, n.z() / area2,
                                -n.dot(pos[F[0]]) / area2);
    const Quadric k = 0.5 * area2 * plane * plane.transpose();
    for (int v : F) q[v] += k;
  }
  const auto errorAt = [](const Quadric& k, const Eigen::Vector3d& x) {
    const Eigen::Vector4d h(x.x(), x.y(), x.z(), 1.0);
    return h.dot(k * h);
  };
  struct Candidate {
    double cost;
    int a, b;
    unsigned stamp_a, stamp_b;
    bool operator<(const Candidate& o) const {
      if (cost != o.cost) return cost > o.cost;  // min-heap
      return std::make_pair(a, b) > std::make_pair(o.a, o.b);
    }
  };
  std::vector<unsigned> stamp(nv, 0);
  std::vector<char> removed(nv, 0);
  const auto bestPosition = [&](int a, int b, double* cost) {
    const Quadric k = q[a] + q[b];
    const Eigen::Vector3d options[3] = {pos[a], pos[b], 0.5 * (pos[a] + pos[b])};
    int best = 2;
    double e = errorAt(k, options[2]);
    for (int i = 0; i < 2; ++i) {
      const double ei = errorAt(k, options[i]);
      if (ei < e) {
        e = ei;
        best = i;
      }
    }
    *cost = e + 1e-12 * (pos[a] - pos[b]).squaredNorm();  // ties: shorter edges first
    return options[best];
  };
  const auto neighbours = [&](int v) {
    std::vector<int> out;
    for (int f : vfaces[v])
      for (int w : faces[f])
        if (w != v) out.push_back(w);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  std::priority_queue<Candidate> heap;
  const auto push = [&](int a, int b) {
    if (a > b) std::swap(a, b);
    double cost;
    bestPosition(a, b, &cost);
    heap.push({cost, a, b, stamp[a], stamp[b]});
  };
  for (const Face& F : faces)
    for (int k = 0; k < 3; ++k)
      if (F[k] < F[(k + 1) % 3])
        push(F[k], F[(k + 1) % 3]);
      else if (F[k] > F[(k + 1) % 3])
        push(F[(k + 1) % 3], F[k]);
  long live_faces = static_cast<long>(faces.size());
  const auto faceNormal = [&](const Face& F, int moved, const Eigen::Vector3d& x) {
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k) p[k] = F[k] == moved ? x : pos[F[k]];
    return Eigen::Vector3d((p[1] - p[0]).cross(p[2] - p[0]));
  };
  while (live_faces > target_faces && !heap.empty()) {
    const Candidate c = heap.top();
    heap.pop();
    if (removed[c.a] || removed[c.b] || stamp[c.a] != c.stamp_a || stamp[c.b] != c.stamp_b)
      continue;
    const int a = c.a, b = c.b;
    std::vector<int> shared, opposite;
    for (int f : vfaces[a])
      if (has3(faces[f], b)) {
        shared.push_back(f);
        for (int w : faces[f])
          if (w != a && w != b) opposite.push_back(w);
      }
    if (shared.size() != 2) continue;
    std::sort(opposite.begin(), opposite.end());
    const std::vector<int> na = neighbours(a), nb = neighbours(b);
    std::vector<int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common != opposite || na.size() <= 3 || nb.size() <= 3) continue;
    double cost;
    const Eigen::Vector3d x = bestPosition(a, b, &cost);
    bool fold = false;
    for (int v : {a, b})
      for (int f : vfaces[v]) {
        if (has3(faces[f], a) && has3(faces[f], b)) continue;
        const Eigen::Vector3d before =
            (pos[faces[f][1]] - pos[faces[f][0]]).cross(pos[faces[f][2]] - pos[faces[f][0]]);
        const Eigen::Vector3d after = faceNormal(faces[f], v, x);
        if (!(after.dot(before) > 0.2 * after.norm() * before.norm()) ||
            !(after.norm() > 1e-3 * before.norm()))
          fold = true;
      }
    if (fold) continue;
    for (int f : shared) {
      alive[f] = 0;
      --live_faces;
    }
    for (int f : vfaces[b]) {
      if (!alive[f]) continue;
      for (int& w : faces[f])
        if (w == b) w = a;
      vfaces[a].push_back(f);
    }
    for (int v : {a, opposite[0], opposite[1]}) {
      auto& list = vfaces[v];
      list.erase(std::remove_if(list.begin(), list.end(), [&](int f) { return !alive[f]; }),
                 list.end());
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    vfaces[b].clear();
    removed[b] = 1;
    pos[a] = x;
    q[a] += q[b];
    ++stamp[a];  // only the edges at a changed their cost
    for (int w : neighbours(a)) push(a, w);
  }
  TriangleMesh out;
  std::vector<int> index(nv, -1);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (!alive[f]) continue;
    Face F = faces[f];
    for (int& v : F) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(pos[v]);
      }
      v = index[v];
    }
    out.faces.push_back(F);
  }
  computeVertexNormals(out);
  return out;
}

}  // namespace shapes
}  // namespace medskel
