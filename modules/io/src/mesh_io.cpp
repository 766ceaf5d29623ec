#include "medskel/io/mesh_io.h"

#include <sys/stat.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <new>
#include <numeric>
#include <sstream>
#include <tuple>

#include "medskel/common/error.h"
#include "medskel/common/file_input.h"
#include "medskel/io/ply.h"
#include "medskel/io/skeleton_export.h"

namespace medskel {

std::string lowerExtension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

namespace {

std::string readWholeFile(const std::string& path) { return readRegularFile(path, "mesh file"); }

// Adds polygon `poly` (already 0-based and range-checked) as a triangle fan.
void addPolygon(TriangleMesh& m, const std::vector<int>& poly, long* triangulated) {
  if (poly.size() > 3 && triangulated) ++*triangulated;
  for (std::size_t k = 1; k + 1 < poly.size(); ++k)
    m.faces.push_back({poly[0], poly[k], poly[k + 1]});
}

void checkIndices(const std::string& path, const std::vector<int>& poly, std::size_t nv,
                  std::size_t face) {
  if (poly.size() < 3)
    throw Error(path + ": face " + std::to_string(face) + " has fewer than 3 vertices");
  for (int i : poly)
    if (i < 0 || static_cast<std::size_t>(i) >= nv)
      throw Error(path + ": face " + std::to_string(face) + " references vertex " +
                  std::to_string(i) + " but the file has " + std::to_string(nv) + " vertices");
}

// Tokeniser that skips '#' comments, for OFF.
class Tokens {
 public:
  explicit Tokens(const std::string& d) : d_(d) {}
  bool next(std::string& tok) {
    for (;;) {
      while (p_ < d_.size() && std::isspace(static_cast<unsigned char>(d_[p_]))) ++p_;
      if (p_ < d_.size() && d_[p_] == '#') {
        while (p_ < d_.size() && d_[p_] != '\n') ++p_;
        continue;
      }
      break;
    }
    if (p_ >= d_.size()) return false;
    const std::size_t s = p_;
    while (p_ < d_.size() && !std::isspace(static_cast<unsigned char>(d_[p_]))) ++p_;
    tok.assign(d_, s, p_ - s);
    return true;
  }
  // Rest of the current line (for colours after a face's indices).
  void skipLine() {
    while (p_ < d_.size() && d_[p_] != '\n') ++p_;
  }

 private:
  const std::string& d_;
  std::size_t p_ = 0;
};

double parseNumber(const std::string& path, const std::string& tok, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0')
    throw Error(path + ": malformed " + std::string(what) + " '" + tok + "'");
  return v;
}

// A count or an index: a whole number in [lo, hi], named in the message otherwise.
long long parseCount(const std::string& path, const std::string& tok, long long lo, long long hi,
                     const char* what) {
  long long v = 0;
  if (!parseInteger(tok, lo, hi, v))
    throw Error(path + ": " + std::string(what) + " '" + tok.substr(0, 40) +
                "' is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "]");
  return v;
}

constexpr long long kMaxIndex = std::numeric_limits<int>::max();

TriangleMesh readOff(const std::string& path, const std::string& data, long* tri) {
  Tokens t(data);
  std::string tok;
  if (!t.next(tok) || tok.size() < 3 || tok.compare(tok.size() - 3, 3, "OFF") != 0 ||
      tok.find_first_not_of("CNOFF") != std::string::npos)
    throw Error(path + ": not an OFF file (missing OFF header)");
  const bool has_colour_vertex = tok.find('C') != std::string::npos;
  const bool has_normal_vertex = tok.find('N') != std::string::npos;
  std::string a, b, c;
  if (!t.next(a) || !t.next(b) || !t.next(c)) throw Error(path + ": OFF header lacks the counts");
  // Every vertex takes at least 6 bytes ("0 0 0\n"), every face at least 8 ("3 0 1 2\n"): counts
  // beyond that are refused before any memory is taken.
  const long long limit = static_cast<long long>(data.size());
  const long long nv =
      parseCount(path, a, 0, std::min(kMaxIndex, limit / 6 + 1), "OFF vertex count");
  const long long nf = parseCount(path, b, 0, limit / 8 + 1, "OFF face count");
  parseCount(path, c, 0, std::numeric_limits<long long>::max(), "OFF edge count");
  TriangleMesh m;
  m.vertices.resize(static_cast<std::size_t>(nv));
  for (auto& v : m.vertices) {
    for (int k = 0; k < 3; ++k) {
      if (!t.next(tok)) throw Error(path + ": file ends inside the vertex list");
      v[k] = parseNumber(path, tok, "coordinate");
    }
    if (has_normal_vertex)
      for (int k = 0; k < 3; ++k) {
        if (!t.next(tok)) throw Error(path + ": file ends inside the vertex list");
        parseNumber(path, tok, "normal");
      }
    if (has_colour_vertex) t.skipLine();
  }
  std::vector<int> poly;
  for (long long f = 0; f < nf; ++f) {
    if (!t.next(tok)) throw Error(path + ": file ends inside the face list");
    const long long n =
        parseCount(path, tok, 0, std::min<long long>(1000000, limit / 2 + 1), "OFF face size");
    poly.resize(static_cast<std::size_t>(n));
    for (auto& i : poly) {
      if (!t.next(tok)) throw Error(path + ": file ends inside the face list");
      i = static_cast<int>(parseCount(path, tok, 0, kMaxIndex, "vertex index"));
    }
    t.skipLine();
    checkIndices(path, poly, m.vertices.size(), static_cast<std::size_t>(f));
    addPolygon(m, poly, tri);
  }
  if (t.next(tok))
    throw Error(path + ": unexpected data '" + tok.substr(0, 40) + "' after the last face");
  return m;
}

// Splits an OBJ line into whitespace-separated tokens (spaces, tabs, CR).
std::vector<std::string> objTokens(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t s = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > s) out.push_back(line.substr(s, i - s));
  }
  return out;
}

TriangleMesh readObj(const std::string& path, const std::string& data_in, long* tri) {
  // A UTF-8 byte-order mark is not part of the first line's keyword.
  const std::size_t start = data_in.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  TriangleMesh m;
  std::vector<int> poly;
  std::vector<std::vector<int>> polys;
  std::vector<std::size_t> poly_lines;
  std::size_t line_no = 0, pos = start;
  while (pos < data_in.size()) {
    const std::size_t eol = data_in.find('\n', pos);
    const std::string line =
        data_in.substr(pos, (eol == std::string::npos ? data_in.size() : eol) - pos);
    pos = eol == std::string::npos ? data_in.size() : eol + 1;
    ++line_no;
    const auto at = [&]() { return path + ": line " + std::to_string(line_no) + ": "; };
    const std::vector<std::string> tokens = objTokens(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (tokens[0] == "v") {
      if (tokens.size() < 4) throw Error(at() + "vertex needs 3 coordinates");
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k) v[k] = parseNumber(path, tokens[k + 1], "coordinate");
      m.vertices.push_back(v);
    } else if (tokens[0] == "f") {
      poly.clear();
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const std::string idx = tokens[k].substr(0, tokens[k].find('/'));
        long long i = 0;
        if (!parseInteger(idx, -kMaxIndex, kMaxIndex, i) || i == 0)
          throw Error(at() + "vertex index '" + idx.substr(0, 40) +
                      "' is not a non-zero whole number");
        // Negative indices count back from the vertices read so far.
        i = i < 0 ? static_cast<long long>(m.vertices.size()) + i : i - 1;
        if (i < 0 || i > kMaxIndex)
          throw Error(at() + "vertex index '" + idx.substr(0, 40) +
                      "' refers before the first vertex");
        poly.push_back(static_cast<int>(i));
      }
      polys.push_back(poly);
      poly_lines.push_back(line_no);
    }
  }
  for (std::size_t f = 0; f < polys.size(); ++f) {
    try {
      checkIndices(path, polys[f], m.vertices.size(), f);
    } catch (const Error& e) {
      throw Error(path + ": line " + std::to_string(poly_lines[f]) +
                  std::string(e.what()).substr(path.size()));
    }
    addPolygon(m, polys[f], tri);
  }
  return m;
}

TriangleMesh readStl(const std::string& path, const std::string& data) {
  TriangleMesh m;
  auto addTriangle = [&](const Eigen::Vector3d* v) {
    const int base = static_cast<int>(m.vertices.size());
    for (int k = 0; k < 3; ++k) m.vertices.push_back(v[k]);
    m.faces.push_back({base, base + 1, base + 2});
  };
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50ull * n) {
      for (std::uint32_t t = 0; t < n; ++t) {
        const char* rec = data.data() + 84 + 50ull * t + 12;
        Eigen::Vector3d v[3];
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, rec + 12 * k, 12);
          v[k] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
        }
        addTriangle(v);
      }
      return m;
    }
  }
  if (data.compare(0, 5, "solid") != 0)
    throw Error(path + ": not an STL file (neither binary of matching size nor 'solid')");
  // ASCII: solid NAME { facet normal x y z  outer loop  vertex x y z (x3)  endloop  endfacet }
  // endsolid NAME. A file cut anywhere before 'endsolid' is refused, not read in part.
  std::istringstream in(data);
  std::string tok, name_line;
  std::getline(in, name_line);  // "solid NAME"
  Eigen::Vector3d v[3];
  int k = 0;
  bool in_facet = false, ended = false;
  long facet = 0;
  auto where = [&]() { return path + ": facet " + std::to_string(facet) + ": "; };
  while (in >> tok) {
    if (tok == "facet") {
      if (in_facet) throw Error(where() + "'facet' inside a facet (missing 'endfacet')");
      in_facet = true;
      ++facet;
      k = 0;
      std::string normal[4];  // "normal nx ny nz": recomputed from the vertices
      if (!(in >> normal[0] >> normal[1] >> normal[2] >> normal[3]))
        throw Error(where() + "file ends inside a facet (in its normal)");
      if (normal[0] != "normal") throw Error(where() + "'facet' without 'normal'");
      for (int d = 1; d < 4; ++d) parseNumber(path, normal[d], "normal");
    } else if (tok == "vertex") {
      if (!in_facet) throw Error(where() + "'vertex' outside a facet");
      std::string x, y, z;
      if (!(in >> x >> y >> z)) throw Error(where() + "file ends inside a facet (in a vertex)");
      if (k >= 3) throw Error(where() + "facet with more than 3 vertices");
      v[k++] =
          Eigen::Vector3d(parseNumber(path, x, "coordinate"), parseNumber(path, y, "coordinate"),
                          parseNumber(path, z, "coordinate"));
    } else if (tok == "endfacet") {
      if (!in_facet || k != 3) throw Error(where() + "facet without 3 vertices");
      addTriangle(v);
      in_facet = false;
    } else if (tok == "endsolid") {
      if (in_facet) throw Error(where() + "'endsolid' inside a facet");
      ended = true;
      break;
    } else if (tok != "outer" && tok != "loop" && tok != "endloop") {
      throw Error(where() + "unexpected word '" + tok.substr(0, 40) + "'");
    }
  }
  if (in_facet) throw Error(where() + "file ends inside a facet (missing 'endfacet')");
  if (!ended)
    throw Error(path + ": file ends before 'endsolid' (truncated after facet " +
                std::to_string(facet) + ")");
  return m;
}

TriangleMesh readPly(const std::string& path, const std::string& data, long* tri) {
  const PlyData ply = PlyData::parse(data, path);
  const auto *x = ply.column("x"), *y = ply.column("y"), *z = ply.column("z");
  if (!x || !y || !z) throw Error(path + ": PLY vertex element lacks x, y or z");
  TriangleMesh m;
  m.vertices.resize(ply.num_vertices);
  for (std::size_t i = 0; i < ply.num_vertices; ++i)
    m.vertices[i] = Eigen::Vector3d(x->values[i], y->values[i], z->values[i]);
  for (std::size_t f = 0; f < ply.polygons.size(); ++f) {
    checkIndices(path, ply.polygons[f], m.vertices.size(), f);
    addPolygon(m, ply.polygons[f], tri);
  }
  return m;
}

// Per connected component: propagate the orientation of a seed face across manifold edges, then
// flip the whole component if it encloses negative volume.
void orientConsistently(TriangleMesh& m, MeshCleaningReport& report, const std::string& what) {
  const std::size_t nf = m.faces.size();
  struct HalfEdge {
    int lo, hi, face;
    bool forward;  // traversed lo -> hi
  };
  std::vector<HalfEdge> hes;
  hes.reserve(nf * 3);
  for (int f = 0; f < static_cast<int>(nf); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      hes.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  std::sort(hes.begin(), hes.end(), [](const HalfEdge& p, const HalfEdge& q) {
    return p.lo != q.lo ? p.lo < q.lo : p.hi != q.hi ? p.hi < q.hi : p.face < q.face;
  });
  // face -> list of (neighbour face, same direction before any flip)
  std::vector<std::vector<std::pair<int, bool>>> nbr(nf);
  long nonmanifold = 0;
  for (std::size_t i = 0; i < hes.size();) {
    std::size_t j = i;
    while (j < hes.size() && hes[j].lo == hes[i].lo && hes[j].hi == hes[i].hi) ++j;
    if (j - i == 2) {
      const bool same = hes[i].forward == hes[i + 1].forward;
      nbr[hes[i].face].emplace_back(hes[i + 1].face, same);
      nbr[hes[i + 1].face].emplace_back(hes[i].face, same);
    } else if (j - i > 2) {
      ++nonmanifold;
    }
    i = j;
  }
  if (nonmanifold)
    report.warnings.push_back(
        what + ": " + std::to_string(nonmanifold) +
        " non-manifold edge(s); orientation is propagated across manifold edges only");
  std::vector<int> flip(nf, -1);  // -1 unvisited, 0 keep, 1 flip
  long conflicts = 0, propagated_flips = 0, outward_flips = 0;
  std::vector<int> stack, component;
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (flip[seed] >= 0) continue;
    component.clear();
    flip[seed] = 0;
    stack.push_back(static_cast<int>(seed));
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      component.push_back(f);
      for (const auto& [g, same] : nbr[f]) {
        const int want = same ? 1 - flip[f] : flip[f];
        if (flip[g] < 0) {
          flip[g] = want;
          stack.push_back(g);
        } else if (flip[g] != want) {
          ++conflicts;
        }
      }
    }
    // Signed volume of the component with the chosen orientation, about its centroid.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int f : component) centre += m.vertices[m.faces[f][0]];
    centre /= static_cast<double>(component.size());
    double volume = 0;
    for (int f : component) {
      const Eigen::Vector3d a = m.vertices[m.faces[f][0]] - centre;
      Eigen::Vector3d b = m.vertices[m.faces[f][1]] - centre,
                      c = m.vertices[m.faces[f][2]] - centre;
      if (flip[f]) std::swap(b, c);
      volume += a.dot(b.cross(c));
    }
    const bool invert = volume < 0;
    for (int f : component) {
      if (flip[f]) ++propagated_flips;
      const bool do_flip = (flip[f] == 1) != invert;
      if (invert) ++outward_flips;
      if (do_flip) {
        std::swap(m.faces[f][1], m.faces[f][2]);
        ++report.flipped_faces;
      }
    }
  }
  if (conflicts)
    report.warnings.push_back(what + ": the surface is not orientable consistently (" +
                              std::to_string(conflicts / 2) + " conflicting edge(s))");
  if (propagated_flips)
    report.warnings.push_back(what + ": inconsistent face orientation; re-oriented " +
                              std::to_string(propagated_flips) + " face(s) consistently");
  if (outward_flips)
    report.warnings.push_back(what + ": " + std::to_string(outward_flips) +
                              " face(s) were oriented inward; the orientation was turned outward");
}

// Non-manifold edges and vertices become manifold: around an edge with more than two faces the
// faces are sorted by their angle about the edge and paired with their neighbour (the pairing of
// the two possible ones that joins more faces of opposite traversal, as two solids touching
// along an edge are), and each vertex gets one copy per fan of faces joined across its manifold
// (or paired) edges. Two solids that touch along an edge or at a point become two closed
// components; a face left without a partner keeps a boundary edge. Works vertex by vertex on
// the vertex-face table (no global edge sort); a vertex's copies relabel its faces, and the
// edges at a copy are then seen with two faces from their other end. Returns whether the mesh
// has boundary edges.
bool splitNonManifold(TriangleMesh& m, MeshCleaningReport& report) {
  const int nf = static_cast<int>(m.faces.size());
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<std::pair<int, int>> vf;
  vf.reserve(3 * static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f)
    for (int v : m.faces[f]) vf.emplace_back(v, f);
  std::vector<int> offsets, vertex_faces;
  buildCsr(nv, vf, offsets, vertex_faces);  // faces of each vertex in increasing order
  bool boundary = false;
  struct Spoke {
    int w, face;
    bool forward;  // the face traverses v -> w
  };
  std::vector<Spoke> spokes;
  std::vector<int> parent, copy_of_root;
  std::vector<std::pair<double, int>> around;
  for (int v = 0; v < nv; ++v) {
    const int first = offsets[v], count = offsets[v + 1] - first;
    if (count == 0) continue;
    spokes.clear();
    for (int t = 0; t < count; ++t) {
      const Face& F = m.faces[vertex_faces[first + t]];
      int k = 0;
      while (F[k] != v) ++k;
      spokes.push_back({F[(k + 1) % 3], t, true});
      spokes.push_back({F[(k + 2) % 3], t, false});
    }
    std::sort(spokes.begin(), spokes.end(), [](const Spoke& x, const Spoke& y) {
      return x.w != y.w ? x.w < y.w : x.face < y.face;
    });
    parent.resize(count);
    std::iota(parent.begin(), parent.end(), 0);
    const auto root = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    const auto join = [&](int x, int y) {
      x = root(x), y = root(y);
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    };
    for (std::size_t i = 0; i < spokes.size();) {
      std::size_t j = i;
      while (j < spokes.size() && spokes[j].w == spokes[i].w) ++j;
      const std::size_t k = j - i;
      if (k == 1) {
        boundary = true;
      } else if (k == 2) {
        join(spokes[i].face, spokes[i + 1].face);
      } else {
        // Sorted by angle about the edge lo -> hi (the same from both ends).
        const int w = spokes[i].w, lo = std::min(v, w), hi = std::max(v, w);
        if (v == lo) ++report.split_edges;
        const Eigen::Vector3d a = m.vertices[lo];
        Eigen::Vector3d axis = m.vertices[hi] - a;
        if (axis.norm() > 0) axis.normalize();
        around.clear();
        Eigen::Vector3d ref = Eigen::Vector3d::Zero();
        for (std::size_t c = i; c < j; ++c) {
          const Face& F = m.faces[vertex_faces[first + spokes[c].face]];
          int third = F[0];
          for (int x : F)
            if (x != v && x != w) third = x;
          Eigen::Vector3d u = m.vertices[third] - a;
          u -= axis * axis.dot(u);
          if (c == i) ref = u;
          double angle = std::atan2(axis.dot(ref.cross(u)), ref.dot(u));
          if (!std::isfinite(angle)) angle = 0;
          around.emplace_back(angle, static_cast<int>(c));
        }
        std::sort(around.begin(), around.end());
        int best_offset = 0, best_score = -1;
        for (int offset = 0; offset < 2; ++offset) {
          int score = 0;
          for (std::size_t t = 0; t + 1 < k; t += 2)
            score += spokes[around[(t + offset) % k].second].forward !=
                     spokes[around[(t + 1 + offset) % k].second].forward;
          if (score > best_score) {
            best_score = score;
            best_offset = offset;
          }
        }
        for (std::size_t t = 0; t + 1 < k; t += 2)
          join(spokes[around[(t + best_offset) % k].second].face,
               spokes[around[(t + 1 + best_offset) % k].second].face);
        if (k % 2) boundary = true;
      }
      i = j;
    }
    // The fan of the first face keeps v; every other fan gets a copy.
    copy_of_root.assign(count, -1);
    copy_of_root[root(0)] = v;
    for (int t = 0; t < count; ++t) {
      const int r = root(t);
      if (copy_of_root[r] < 0) {
        copy_of_root[r] = static_cast<int>(m.vertices.size());
        const Eigen::Vector3d at = m.vertices[v];
        m.vertices.push_back(at);
        ++report.split_vertices;
      }
      if (copy_of_root[r] != v)
        for (int& x : m.faces[vertex_faces[first + t]])
          if (x == v) x = copy_of_root[r];
    }
  }
  return boundary;
}

// Boundary loops whose perimeter is at most `max_perimeter` are closed: a loop of three edges
// by one triangle, a longer one by a fan around its centroid (a new vertex), each new face
// traversing the loop against the faces it borders, so the orientation stays consistent.
// Returns the perimeter of the largest loop left open (0 if none).
double fillSmallHoles(TriangleMesh& m, double max_perimeter, MeshCleaningReport& report,
                      long* open_holes) {
  *open_holes = 0;
  // Boundary half-edges a -> b: a face traverses a -> b and none b -> a (found at a).
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<std::pair<int, int>> vf;
  for (int f = 0; f < static_cast<int>(m.faces.size()); ++f)
    for (int v : m.faces[f]) vf.emplace_back(v, f);
  std::vector<int> offsets, vertex_faces;
  buildCsr(nv, vf, offsets, vertex_faces);
  std::vector<std::vector<int>> next(nv);
  for (int a = 0; a < nv; ++a)
    for (int e = offsets[a]; e < offsets[a + 1]; ++e) {
      const Face& F = m.faces[vertex_faces[e]];
      int k = 0;
      while (F[k] != a) ++k;
      const int b = F[(k + 1) % 3];
      bool back = false;  // some face at a traverses b -> a
      for (int g = offsets[a]; g < offsets[a + 1] && !back; ++g) {
        const Face& G = m.faces[vertex_faces[g]];
        for (int t = 0; t < 3; ++t) back = back || (G[t] == b && G[(t + 1) % 3] == a);
      }
      if (!back) next[a].push_back(b);
    }
  std::vector<char> used(nv, 0);
  double largest_open = 0;
  for (int start = 0; start < nv; ++start) {
    if (next[start].empty() || used[start]) continue;
    std::vector<int> loop;
    bool simple = true;
    int v = start;
    do {
      if (next[v].size() != 1 || used[v]) {
        simple = false;
        break;
      }
      used[v] = 1;
      loop.push_back(v);
      v = next[v][0];
    } while (v != start);
    if (!simple || loop.size() < 3) {
      ++*open_holes;
      continue;
    }
    double perimeter = 0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < loop.size(); ++i) {
      perimeter += (m.vertices[loop[(i + 1) % loop.size()]] - m.vertices[loop[i]]).norm();
      centre += m.vertices[loop[i]];
    }
    if (!(perimeter <= max_perimeter)) {
      ++*open_holes;
      largest_open = std::max(largest_open, perimeter);
      continue;
    }
    if (loop.size() == 3) {
      m.faces.push_back({loop[2], loop[1], loop[0]});
    } else {
      const int c = static_cast<int>(m.vertices.size());
      m.vertices.push_back(centre / static_cast<double>(loop.size()));
      for (std::size_t i = 0; i < loop.size(); ++i)
        m.faces.push_back({loop[(i + 1) % loop.size()], loop[i], c});
    }
    ++report.filled_holes;
  }
  return largest_open;
}

}  // namespace

bool isMeshFileName(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == "ply" || ext == "obj" || ext == "off" || ext == "stl";
}

TriangleMesh readMeshFile(const std::string& path, long* triangulated, std::string* file_bytes) {
  const std::string ext = lowerExtension(path);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": no such file");
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a mesh file");
  if (!isMeshFileName(path))
    throw Error(path + ": unknown mesh file extension '" + ext +
                "' (expected .ply, .obj, .off or .stl)");
  std::string local;
  std::string& data = file_bytes ? *file_bytes : local;
  data = readWholeFile(path);
  return parseMeshData(data, ext, path, triangulated);
}

TriangleMesh parseMeshData(const std::string& data, const std::string& format,
                           const std::string& name, long* triangulated) {
  TriangleMesh m;
  if (format == "ply")
    m = readPly(name, data, triangulated);
  else if (format == "off")
    m = readOff(name, data, triangulated);
  else if (format == "obj")
    m = readObj(name, data, triangulated);
  else if (format == "stl")
    m = readStl(name, data);
  else
    throw Error(name + ": unknown mesh format '" + format + "' (expected ply, obj, off or stl)");
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (!m.vertices[i].allFinite())
      throw Error(name + ": vertex " + std::to_string(i) +
                  " has a non-finite coordinate (NaN or infinity)");
  // The stages work in single precision: a coordinate float cannot hold is refused, not
  // turned into infinity.
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (m.vertices[i].cwiseAbs().maxCoeff() > std::numeric_limits<float>::max())
      throw Error(name + ": vertex " + std::to_string(i) +
                  " has a coordinate beyond single precision (|x| > 3.4e38)");
  return m;
}

namespace {

// The faces of m over only the vertices they use (statistics count unused vertices as components).
TriangleMesh withoutUnusedVertices(const TriangleMesh& m) {
  TriangleMesh out;
  std::vector<int> index(m.vertices.size(), -1);
  out.faces = m.faces;
  for (Face& f : out.faces)
    for (int& v : f) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(m.vertices[v]);
      }
      v = index[v];
    }
  return out;
}

bool zeroArea(const TriangleMesh& m, const Face& f) {
  const auto& a = m.vertices[f[0]];
  return (m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a).squaredNorm() == 0.0;
}

// Removes zero-area faces with three distinct vertices without opening the surface (dropping
// them leaves a hole: a closed genus-38 lattice with 638 such slivers came out with 416 boundary
// edges). A face with two coincident corners is removed by collapsing that zero-length edge
// (when the link condition holds, so the topology cannot change); a face whose middle corner
// lies on its longest edge (a T-junction's sliver, as CAD exports and marching cubes make) by
// flipping that edge with the face across it, which splits the neighbour at the middle corner.
// Faces are processed in passes; in each pass a face is changed at most once. Returns the faces
// it could not repair.
long repairZeroAreaFaces(TriangleMesh& m, MeshCleaningReport& report) {
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<char> removed(m.faces.size(), 0);
  long left = 0;
  for (int pass = 0; pass < 16; ++pass) {
    std::vector<int> slivers;
    for (int f = 0; f < static_cast<int>(m.faces.size()); ++f)
      if (!removed[f] && zeroArea(m, m.faces[f])) slivers.push_back(f);
    left = static_cast<long>(slivers.size());
    if (slivers.empty()) break;
    // Vertex -> faces (live faces only) for this pass.
    std::vector<int> offset, incident;
    {
      std::vector<std::pair<int, int>> vf;
      for (int f = 0; f < static_cast<int>(m.faces.size()); ++f)
        if (!removed[f])
          for (int v : m.faces[f]) vf.emplace_back(v, f);
      buildCsr(nv, vf, offset, incident);
    }
    std::vector<char> touched(m.faces.size(), 0);
    auto facesOf = [&](int v) {
      return std::make_pair(incident.data() + offset[v], incident.data() + offset[v + 1]);
    };
    auto has = [](const Face& f, int v) { return f[0] == v || f[1] == v || f[2] == v; };
    auto neighbourhoodTouched = [&](std::initializer_list<int> vs) {
      for (int v : vs)
        for (auto [it, end] = facesOf(v); it != end; ++it)
          if (touched[*it] || removed[*it]) return true;
      return false;
    };
    auto touch = [&](std::initializer_list<int> vs) {
      for (int v : vs)
        for (auto [it, end] = facesOf(v); it != end; ++it) touched[*it] = 1;
    };
    auto neighbours = [&](int v) {
      std::vector<int> out;
      for (auto [it, end] = facesOf(v); it != end; ++it)
        for (int w : m.faces[*it])
          if (w != v) out.push_back(w);
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
      return out;
    };
    bool changed = false;
    for (int f : slivers) {
      const Face F = m.faces[f];
      if (neighbourhoodTouched({F[0], F[1], F[2]})) continue;
      // Corner k's opposite edge is (F[k+1], F[k+2]); the longest edge is opposite the middle
      // corner.
      double len[3];
      for (int k = 0; k < 3; ++k)
        len[k] = (m.vertices[F[(k + 1) % 3]] - m.vertices[F[(k + 2) % 3]]).squaredNorm();
      const int shortest = static_cast<int>(std::min_element(len, len + 3) - len);
      if (len[shortest] == 0.0) {
        // Collapse the zero-length edge (a, b) into a: the faces holding both disappear.
        const int a = F[(shortest + 1) % 3], b = F[(shortest + 2) % 3];
        std::vector<int> opposite;
        for (auto [it, end] = facesOf(a); it != end; ++it)
          if (has(m.faces[*it], b))
            for (int w : m.faces[*it])
              if (w != a && w != b) opposite.push_back(w);
        std::sort(opposite.begin(), opposite.end());
        const auto na = neighbours(a), nb = neighbours(b);
        std::vector<int> common;
        std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(),
                              std::back_inserter(common));
        if (common != opposite || opposite.size() != 2)
          continue;  // the collapse would pinch the surface
        touch({a, b});
        for (auto [it, end] = facesOf(b); it != end; ++it) {
          Face& g = m.faces[*it];
          if (has(g, a)) {
            removed[*it] = 1;
            ++report.collapsed_faces;
          } else {
            for (int& v : g)
              if (v == b) v = a;
          }
        }
        ++report.collapsed_vertices;
        changed = true;
      } else {
        const int longest = static_cast<int>(std::max_element(len, len + 3) - len);
        const int c = F[longest], a = F[(longest + 1) % 3],
                  b = F[(longest + 2) % 3];  // F = (c, a, b)
        // The face across (a, b), traversing it as b -> a (consistent orientation).
        int g = -1, d = -1, count = 0;
        for (auto [it, end] = facesOf(a); it != end; ++it) {
          const Face& G = m.faces[*it];
          if (*it == f || !has(G, b)) continue;
          ++count;
          for (int k = 0; k < 3; ++k)
            if (G[k] == b && G[(k + 1) % 3] == a) {
              g = *it;
              d = G[(k + 2) % 3];
            }
        }
        if (count != 1 || g < 0 || d == c) continue;
        const auto nc = neighbours(c);
        if (std::binary_search(nc.begin(), nc.end(), d)) continue;  // edge (c, d) exists already
        touch({a, b, c, d});
        // (c, a, b) + (b, a, d) -> (c, a, d) + (c, d, b): the neighbour split at c.
        m.faces[f] = {c, a, d};
        m.faces[g] = {c, d, b};
        ++report.flipped_edges;
        changed = true;
      }
    }
    if (!changed) break;
  }
  if (std::find(removed.begin(), removed.end(), 1) != removed.end()) {
    std::vector<Face> kept;
    for (std::size_t f = 0; f < m.faces.size(); ++f)
      if (!removed[f]) kept.push_back(m.faces[f]);
    m.faces.swap(kept);
  }
  return left;
}

}  // namespace

void cleanMesh(TriangleMesh& m, MeshCleaningReport& report, const std::string& what,
               const MeshCleaningParameters& params) {
  report.input_vertices = static_cast<long>(m.vertices.size());
  report.input_faces = static_cast<long>(m.faces.size());
  if (m.vertices.empty()) throw Error(what + ": the mesh is empty (no vertices)");
  if (m.faces.empty())
    throw Error(what + ": the mesh has no faces (a point cloud is not a closed surface)");

  // 1. Merge exact duplicate positions where they open the surface: a vertex on a boundary edge
  //    (a triangle soup such as STL, or a seam) is stitched to its coincident twins; coincident
  //    vertices inside a closed surface are distinct vertices of it and are kept apart.
  const std::size_t nv = m.vertices.size();
  std::vector<char> on_boundary(nv, 0);
  for (const MeshEdge& e : computeEdges(m))
    if (e.face_count == 1) on_boundary[e.a] = on_boundary[e.b] = 1;
  std::vector<int> order;
  for (std::size_t v = 0; v < nv; ++v)
    if (on_boundary[v]) order.push_back(static_cast<int>(v));
  auto less = [&](int a, int b) {
    const auto &p = m.vertices[a], &q = m.vertices[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int> rep(nv);
  std::iota(rep.begin(), rep.end(), 0);
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && m.vertices[order[j]] == m.vertices[order[i]])
      rep[order[j++]] = order[i];
    report.merged_vertices += static_cast<long>(j - i - 1);
    i = j;
  }
  for (Face& f : m.faces)
    for (int& v : f) v = rep[v];

  // 2. Faces with a repeated vertex go first (they bound nothing); zero-area faces are then
  //    repaired without opening the surface, and only what cannot be repaired is dropped, with
  //    the topology compared before and after.
  {
    std::vector<Face> distinct;
    distinct.reserve(m.faces.size());
    for (const Face& f : m.faces) {
      if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
        ++report.dropped_degenerate_faces;
      else
        distinct.push_back(f);
    }
    m.faces.swap(distinct);
  }
  bool any_zero = false;
  for (const Face& f : m.faces) any_zero = any_zero || zeroArea(m, f);
  MeshStatistics before;  // the topology as given, for the check after cleaning
  if (any_zero) {
    before = computeStatistics(withoutUnusedVertices(m));
    repairZeroAreaFaces(m, report);
  }
  std::vector<Face> kept;
  kept.reserve(m.faces.size());
  std::map<std::array<int, 3>, int> seen;
  for (const Face& f : m.faces) {
    const auto& a = m.vertices[f[0]];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] ||
        (m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a).squaredNorm() == 0.0) {
      ++report.dropped_degenerate_faces;
      continue;
    }
    std::array<int, 3> key = f;
    std::sort(key.begin(), key.end());
    if (!seen.emplace(key, 1).second) {
      ++report.dropped_duplicate_faces;
      continue;
    }
    kept.push_back(f);
  }
  m.faces.swap(kept);
  if (m.faces.empty()) throw Error(what + ": no face with non-zero area is left");

  // 3. Drop vertices no face uses (including merged duplicates), renumbering compactly.
  std::vector<int> new_index(nv, -1);
  for (const Face& f : m.faces)
    for (int v : f) new_index[v] = 0;
  std::vector<Eigen::Vector3d> vertices;
  for (std::size_t v = 0; v < nv; ++v)
    if (new_index[v] == 0) {
      new_index[v] = static_cast<int>(vertices.size());
      vertices.push_back(m.vertices[v]);
    }
  for (Face& f : m.faces)
    for (int& v : f) v = new_index[v];
  report.dropped_unused_vertices = static_cast<long>(nv) - report.merged_vertices -
                                   report.collapsed_vertices - static_cast<long>(vertices.size());
  m.vertices.swap(vertices);

  // 4. Non-manifold edges and vertices split, 5. orientation, 6. small holes filled,
  //    7. normals.
  const bool open = splitNonManifold(m, report);
  if (report.split_edges || report.split_vertices)
    report.warnings.push_back(what + ": split " + std::to_string(report.split_edges) +
                              " non-manifold edge(s) and " + std::to_string(report.split_vertices) +
                              " vertex copy(ies) so that every edge has two faces and every "
                              "vertex one fan (solids touching at an edge or a point separate)");
  orientConsistently(m, report, what);
  const double diag = boundingBoxDiagonal(m.vertices);
  long open_holes = 0;
  const double largest_open =
      open ? fillSmallHoles(m, params.max_hole_perimeter * diag, report, &open_holes) : 0.0;
  if (report.filled_holes)
    report.warnings.push_back(what + ": filled " + std::to_string(report.filled_holes) +
                              " hole(s) with a perimeter of at most " +
                              shortestNumber(params.max_hole_perimeter) +
                              " x diagonal (mesh.max_hole_perimeter)");
  const MeshStatistics stats = computeStatistics(m);
  const bool was_closed = any_zero && before.boundary_edges == 0 && before.nonmanifold_edges == 0;
  if (was_closed && (stats.boundary_edges > 0 || stats.genus != before.genus ||
                     stats.components != before.components))
    report.warnings.push_back(
        what + ": cleaning changed the topology of the closed input (genus " +
        std::to_string(before.genus) + " -> " + std::to_string(stats.genus) + ", " +
        std::to_string(before.components) + " -> " + std::to_string(stats.components) +
        " component(s), " + std::to_string(stats.boundary_edges) +
        " boundary edges): zero-area faces that neither an edge flip nor an edge collapse "
        "could remove were dropped");
  if (stats.boundary_edges > 0)
    report.warnings.push_back(
        what + ": the mesh is not closed (" + std::to_string(stats.boundary_edges) +
        " boundary edges, " + std::to_string(open_holes) + " hole(s) left open" +
        (largest_open > 0 ? ", the largest " + shortestNumber(largest_open / diag) +
                                " x diagonal round; mesh.max_hole_perimeter = " +
                                shortestNumber(params.max_hole_perimeter) + " fills up to that"
                          : std::string()) +
        "); inside and outside are not well defined");
  computeVertexNormals(m);
}

TriangleMesh loadSurfaceMesh(const std::string& path, MeshCleaningReport* report,
                             std::string* file_bytes, const MeshCleaningParameters& params) {
  MeshCleaningReport local;
  MeshCleaningReport& r = report ? *report : local;
  try {
    TriangleMesh m = readMeshFile(path, &r.triangulated_polygons, file_bytes);
    cleanMesh(m, r, path, params);
    return m;
  } catch (const std::bad_alloc&) {
    throw Error(path + ": out of memory while reading and cleaning the mesh");
  }
}

std::string MeshCleaningReport::toString() const {
  std::ostringstream o;
  o << "read " << input_vertices << " vertices, " << input_faces << " faces";
  if (triangulated_polygons) o << "; triangulated " << triangulated_polygons << " polygon(s)";
  if (merged_vertices) o << "; merged " << merged_vertices << " duplicate vertex(es)";
  if (flipped_edges) o << "; flipped " << flipped_edges << " edge(s) under zero-area face(s)";
  if (collapsed_vertices) o << "; collapsed " << collapsed_vertices << " zero-length edge(s)";
  if (dropped_degenerate_faces)
    o << "; dropped " << dropped_degenerate_faces << " degenerate face(s)";
  if (dropped_duplicate_faces) o << "; dropped " << dropped_duplicate_faces << " duplicate face(s)";
  if (dropped_unused_vertices) o << "; dropped " << dropped_unused_vertices << " unused vertex(es)";
  if (split_edges) o << "; split " << split_edges << " non-manifold edge(s)";
  if (split_vertices) o << "; made " << split_vertices << " vertex copy(ies) for separate fans";
  if (flipped_faces) o << "; flipped " << flipped_faces << " face(s)";
  if (filled_holes) o << "; filled " << filled_holes << " hole(s)";
  return o.str();
}

void saveMesh(const std::string& path, const TriangleMesh& mesh) {
  const std::string ext = lowerExtension(path);
  if (ext == "ply") {
    PlyData ply;
    ply.num_vertices = mesh.vertices.size();
    const char* names[3] = {"x", "y", "z"};
    for (int d = 0; d < 3; ++d) {
      std::vector<double> col(mesh.vertices.size());
      for (std::size_t i = 0; i < col.size(); ++i) col[i] = mesh.vertices[i][d];
      ply.addColumn(names[d], PlyData::Type::Float32, std::move(col));
    }
    if (mesh.normals.size() == mesh.vertices.size()) {
      const char* nn[3] = {"nx", "ny", "nz"};
      for (int d = 0; d < 3; ++d) {
        std::vector<double> col(mesh.vertices.size());
        for (std::size_t i = 0; i < col.size(); ++i) col[i] = mesh.normals[i][d];
        ply.addColumn(nn[d], PlyData::Type::Float32, std::move(col));
      }
    }
    ply.faces = mesh.faces;
    ply.write(path);
    return;
  }
  if (ext != "obj" && ext != "off")
    throw Error(path + ": cannot write meshes with extension '" + ext +
                "' (use .ply, .obj or .off)");
  writeFileAtomically(path, [&](std::ostream& out) {
    out.precision(9);
    if (ext == "off") {
      out << "OFF\n" << mesh.vertices.size() << " " << mesh.faces.size() << " 0\n";
      for (const auto& v : mesh.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
      for (const Face& f : mesh.faces) out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
    } else {
      for (const auto& v : mesh.vertices)
        out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
      for (const Face& f : mesh.faces)
        out << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
    }
  });
}

}  // namespace medskel
