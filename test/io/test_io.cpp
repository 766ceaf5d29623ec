#include <dirent.h>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "medskel/common/error.h"
#include "medskel/common/shapes.h"
#include "medskel/io/cloud_io.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/ply.h"
#include "medskel/io/skeleton_io.h"
#include "test_support.h"

using namespace medskel;

namespace {
std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = test::tempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}
bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}
// Expects readMeshFile/loadSurfaceMesh to throw an Error whose message names the file and
// contains `problem`.
void expectLoadError(const std::string& path, const std::string& problem) {
  try {
    loadSurfaceMesh(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(problem), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}
}  // namespace

TEST(MeshIO, BadInputsGiveOneLineErrors) {
  expectLoadError(test::tempDir() + "/missing.off", "no such file");
  expectLoadError(writeText("mesh.xyz", "1 2 3\n"), "unknown mesh file extension");
  expectLoadError(writeText("empty.off", "OFF\n0 0 0\n"), "empty");
  expectLoadError(writeText("nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "no faces");
  expectLoadError(writeText("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
                  "non-finite");
  expectLoadError(writeText("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"), "non-finite");
  expectLoadError(writeText("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
                  "references vertex");
  expectLoadError(writeText("garbage.off", "OFF\n3 1 0\n0 zero 0\n"), "malformed");
  expectLoadError(writeText("truncated.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"), "ends inside");
  expectLoadError(writeText("notply.ply", "hello\n"), "not a PLY");
  expectLoadError(writeText("zeroarea.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n"),
                  "no face with non-zero area");
  expectLoadError(test::tempDir(), "directory");
}

TEST(MeshIO, RoundTripsPlyObjOff) {
  const TriangleMesh torus = shapes::torus(1.0, 0.3, 24, 8);
  for (const char* ext : {"ply", "obj", "off"}) {
    SCOPED_TRACE(ext);
    const std::string path = test::tempDir() + "/torus." + ext;
    saveMesh(path, torus);
    MeshCleaningReport report;
    const TriangleMesh back = loadSurfaceMesh(path, &report);
    ASSERT_EQ(back.vertices.size(), torus.vertices.size());
    ASSERT_EQ(back.faces, torus.faces);
    for (std::size_t i = 0; i < back.vertices.size(); ++i)
      EXPECT_LT((back.vertices[i] - torus.vertices[i]).norm(), 1e-6);
    EXPECT_EQ(report.flipped_faces, 0);
    EXPECT_EQ(report.merged_vertices, 0);
    EXPECT_TRUE(report.warnings.empty());
  }
}

TEST(MeshIO, BinaryStlIsMergedIntoAClosedMesh) {
  const TriangleMesh sphere = shapes::sphere(1.0, 2);
  const std::string path = test::tempDir() + "/sphere.stl";
  {
    std::ofstream out(path, std::ios::binary);
    char header[80] = {0};
    out.write(header, 80);
    const std::uint32_t n = static_cast<std::uint32_t>(sphere.faces.size());
    out.write(reinterpret_cast<const char*>(&n), 4);
    for (const Face& f : sphere.faces) {
      float rec[12] = {0};
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d)
          rec[3 + 3 * k + d] = static_cast<float>(sphere.vertices[f[k]][d]);
      out.write(reinterpret_cast<const char*>(rec), 48);
      const std::uint16_t attr = 0;
      out.write(reinterpret_cast<const char*>(&attr), 2);
    }
  }
  MeshCleaningReport report;
  const TriangleMesh m = loadSurfaceMesh(path, &report);
  EXPECT_EQ(m.vertices.size(), sphere.vertices.size());
  EXPECT_EQ(report.merged_vertices,
            static_cast<long>(3 * sphere.faces.size() - sphere.vertices.size()));
  EXPECT_EQ(computeStatistics(m).genus, 0);
  EXPECT_EQ(computeStatistics(m).boundary_edges, 0);
}

TEST(MeshIO, InwardAndInconsistentOrientationIsRepairedWithWarnings) {
  TriangleMesh sphere = shapes::sphere(1.0, 3);
  const double volume = signedVolume(sphere);
  // All faces inward.
  TriangleMesh inward = sphere;
  for (Face& f : inward.faces) std::swap(f[1], f[2]);
  MeshCleaningReport r1;
  cleanMesh(inward, r1, "inward");
  EXPECT_NEAR(signedVolume(inward), volume, 1e-9);
  EXPECT_EQ(r1.flipped_faces, static_cast<long>(sphere.faces.size()));
  ASSERT_FALSE(r1.warnings.empty());
  EXPECT_NE(r1.warnings[0].find("inward"), std::string::npos);
  // Every third face flipped.
  TriangleMesh mixed = sphere;
  long flipped = 0;
  for (std::size_t f = 0; f < mixed.faces.size(); f += 3, ++flipped)
    std::swap(mixed.faces[f][1], mixed.faces[f][2]);
  MeshCleaningReport r2;
  cleanMesh(mixed, r2, "mixed");
  EXPECT_NEAR(signedVolume(mixed), volume, 1e-9);
  EXPECT_EQ(r2.flipped_faces, flipped);
  for (std::size_t f = 0; f < mixed.faces.size(); ++f) EXPECT_EQ(mixed.faces[f], sphere.faces[f]);
  // Normals outward after cleaning.
  for (std::size_t i = 0; i < mixed.vertices.size(); ++i)
    EXPECT_GT(mixed.normals[i].dot(mixed.vertices[i]), 0.99);
}

TEST(MeshIO, DegenerateDuplicateAndUnusedAreDropped) {
  TriangleMesh m = shapes::sphere(1.0, 1);
  const std::size_t nv = m.vertices.size(), nf = m.faces.size();
  m.vertices.push_back({5, 5, 5});                      // unused
  m.vertices.push_back(m.vertices[0]);                  // exact duplicate of vertex 0, used below
  m.faces.push_back({0, 1, 1});                         // repeated vertex
  m.faces.push_back(m.faces[0]);                        // duplicate face
  m.faces.push_back({static_cast<int>(nv + 1), 0, 1});  // becomes degenerate after the merge
  MeshCleaningReport r;
  cleanMesh(m, r, "test");
  EXPECT_EQ(m.vertices.size(), nv);
  EXPECT_EQ(m.faces.size(), nf);
  EXPECT_EQ(r.merged_vertices, 1);
  EXPECT_EQ(r.dropped_unused_vertices, 1);
  EXPECT_EQ(r.dropped_degenerate_faces, 2);
  EXPECT_EQ(r.dropped_duplicate_faces, 1);
}

TEST(MedialIO, PlyRoundTripKeepsEveryFieldAndInvalidMarkers) {
  pcl::PointCloud<MedialPoint> cloud;
  for (int i = 0; i < 100; ++i) {
    MedialPoint p;
    p.x = 0.5f * i;
    p.y = -1.25f * i;
    p.z = 1e-3f * i;
    p.radius = 0.01f * (i + 1);
    p.importance = 3.5f * i;
    p.f1 = i;
    p.f2 = 99 - i;
    cloud.push_back(i % 10 == 3 ? MedialPoint::invalid(i) : p);
  }
  const std::string path = test::tempDir() + "/medial.ply";
  saveMedialPoints(path, cloud);
  const auto back = loadMedialPoints(path);
  ASSERT_EQ(back.size(), cloud.size());
  EXPECT_FALSE(back.is_dense);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(back[i].f1, cloud[i].f1);
    EXPECT_EQ(back[i].f2, cloud[i].f2);
    EXPECT_EQ(back[i].isValid(), cloud[i].isValid());
    if (!cloud[i].isValid()) continue;
    EXPECT_EQ(back[i].x, cloud[i].x);
    EXPECT_EQ(back[i].y, cloud[i].y);
    EXPECT_EQ(back[i].z, cloud[i].z);
    EXPECT_EQ(back[i].radius, cloud[i].radius);
    EXPECT_EQ(back[i].importance, cloud[i].importance);
  }
}

TEST(PlyIO, AsciiAndBigEndianAreRead) {
  const std::string ascii = writeText(
      "tri_ascii.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const PlyData a = PlyData::read(ascii);
  ASSERT_EQ(a.num_vertices, 3u);
  EXPECT_EQ(a.column("x")->values[1], 1.0);
  ASSERT_EQ(a.faces.size(), 1u);
  EXPECT_EQ(a.faces[0], (Face{0, 1, 2}));
  // Big endian: one vertex (float 2.0 in x), no faces.
  std::string be =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n";
  const unsigned char two[4] = {0x40, 0x00, 0x00, 0x00};
  be.append(reinterpret_cast<const char*>(two), 4);
  const PlyData b = PlyData::read(writeText("be.ply", be));
  EXPECT_EQ(b.column("x")->values[0], 2.0);
}

TEST(AtomicWrite, FailureLeavesNoFileBehind) {
  const std::string path = test::tempDir() + "/atomic.ply";
  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "partial";
                                     throw Error("interrupted");
                                   }),
               Error);
  EXPECT_FALSE(exists(path));
  EXPECT_FALSE(exists(path + ".tmp" + std::to_string(::getpid())));
  EXPECT_THROW(saveMesh(test::tempDir() + "/no/such/dir/m.ply", shapes::sphere(1, 0)), Error);
}

// The shared real meshes load closed, manifold, with the sizes and genus of SOURCES.md.
TEST(RealMeshes, LoadWithDocumentedTopology) {
  int loaded = 0;
  for (const auto& e : test::sharedMeshes()) {
    const std::string path = test::sharedMesh(e.file);
    if (path.empty()) continue;
    SCOPED_TRACE(e.file);
    MeshCleaningReport r;
    const TriangleMesh m = loadSurfaceMesh(path, &r);
    const auto s = computeStatistics(m);
    EXPECT_EQ(s.vertices, e.vertices);
    EXPECT_EQ(s.faces, e.faces);
    EXPECT_EQ(s.genus, e.genus);
    EXPECT_EQ(s.components, 1);
    EXPECT_GT(signedVolume(m), 0.0);
    ++loaded;
  }
  if (test::meshDir().empty()) GTEST_SKIP() << "no --mesh-dir given";
  EXPECT_EQ(loaded, 10) << "shared meshes missing from " << test::meshDir();
}

// ---- Hostile inputs (issue 15): each of these crashed, hung, took gigabytes or was read wrong.

namespace {
std::string binaryPly(const std::string& header, const std::string& body) {
  return "ply\nformat binary_little_endian 1.0\n" + header + "end_header\n" + body;
}
template <typename T>
std::string bytes(std::initializer_list<T> values) {
  std::string out;
  for (T v : values) out.append(reinterpret_cast<const char*>(&v), sizeof v);
  return out;
}
const char* kTriangleAscii =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "element face 1\nproperty list uchar int vertex_indices\n";
}  // namespace

TEST(HostileInput, PlyRepeatedElementIsRefused) {
  // Two vertex elements once overflowed the heap (ASan: heap-buffer-overflow in PlyData::read).
  expectLoadError(
      writeText("twice.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nelement vertex 4\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                "end_header\n0 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n"),
      "declared twice");
  expectLoadError(
      writeText("prop_twice.ply",
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float x\n"
                "end_header\n0 0\n1 1\n2 2\n"),
      "declared twice");
}

TEST(HostileInput, PlyNegativeAndHugeCountsEndAtOnce) {
  // "element junk -1" was read as 2^64 - 1 and looped for ever; so did a binary "vertex -42".
  expectLoadError(
      writeText("junk.ply", std::string(kTriangleAscii) +
                                "element junk -1\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
      "COUNT >= 0");
  expectLoadError(writeText("neg.ply", binaryPly("element vertex -42\n", "")), "COUNT >= 0");
  expectLoadError(writeText("wrap.ply", binaryPly("element vertex 18446744073709551615\n", "")),
                  "COUNT >= 0");
  // A count-only element of any size carries no data: read at once, nothing allocated.
  const PlyData ok = PlyData::read(writeText(
      "countonly.ply",
      std::string(kTriangleAscii) +
          "element junk 9223372036854775807\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_EQ(ok.num_vertices, 3u);
  EXPECT_EQ(ok.faces.size(), 1u);
  // 100,000,000 vertices declared in a 177-byte file: refused before any memory is taken.
  expectLoadError(
      writeText(
          "huge.ply",
          binaryPly("element vertex 100000000\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n",
                    bytes<float>({0, 0, 0}))),
      "declares more data");
  expectLoadError(
      writeText("huge4e9.ply",
                binaryPly("element vertex 4000000000\nproperty float x\nproperty float y\n"
                          "property float z\n",
                          "")),
      "declares more data");
  // A binary face count larger than the data.
  std::string body = bytes<float>({0, 0, 0, 1, 0, 0, 0, 1, 0});
  body += std::string(1, '\3') + bytes<int>({0, 1, 2});
  expectLoadError(
      writeText(
          "facecount.ply",
          binaryPly("element vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 2\nproperty list uchar int vertex_indices\n",
                    body)),
      "file ends inside the data");
}

TEST(HostileInput, PlyMagicIndicesAndTrailingDataAreChecked) {
  const std::string good =
      std::string(kTriangleAscii) + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(PlyData::read(writeText("good.ply", good)).faces.size(), 1u);
  expectLoadError(writeText("plyx.ply", "plyx" + good.substr(3)), "not a PLY");
  expectLoadError(writeText("frac.ply", std::string(kTriangleAscii) +
                                            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1.9 2\n"),
                  "not a whole number");
  expectLoadError(
      writeText("bigidx.ply", std::string(kTriangleAscii) +
                                  "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 4294967297\n"),
      "not a whole number");
  expectLoadError(writeText("listlen.ply", std::string(kTriangleAscii) +
                                               "end_header\n0 0 0\n1 0 0\n0 1 0\n2.5 0 1 2\n"),
                  "list length");
  expectLoadError(writeText("trailing.ply", good + "garbage\n"), "after the last element");
  expectLoadError(
      writeText("unknownline.ply", "ply\nformat ascii 1.0\nelemnt vertex 3\nend_header\n"),
      "unknown PLY header line");
  // The line of the problem is named.
  expectLoadError(writeText("badnum.ply", std::string(kTriangleAscii) +
                                              "end_header\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"),
                  "line 11: malformed number 'x'");
}

TEST(HostileInput, ObjByteOrderMarkTabsAndIndices) {
  const std::string tet =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  // A BOM once dropped the first vertex and shifted every index.
  const TriangleMesh bom = readMeshFile(writeText("bom.obj", "\xEF\xBB\xBF" + tet));
  ASSERT_EQ(bom.vertices.size(), 4u);
  EXPECT_EQ(bom.vertices[0], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(bom.faces[0], (Face{0, 2, 1}));
  // Tabs after the keyword, leading blanks, CRLF: valid OBJ.
  const TriangleMesh tabs =
      readMeshFile(writeText("tabs.obj",
                             "v\t0 0 0\r\n  v 1 0 0\r\n\tv 0\t1 0\r\nv 0 0 1\r\nf\t1 3 2\r\n  f 1 "
                             "2 4\r\nf 1 4 3\r\nf 2/1 3/2/1 4//1\r\n"));
  ASSERT_EQ(tabs.vertices.size(), 4u);
  EXPECT_EQ(tabs.faces.size(), 4u);
  EXPECT_EQ(tabs.faces[3], (Face{1, 2, 3}));
  // 2^32 + 1 once wrapped to 1; fractions were truncated.
  expectLoadError(writeText("wrap.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 4294967297 2 3\n"),
                  "line 4: vertex index");
  expectLoadError(writeText("frac.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1.9 3 2\n"),
                  "not a non-zero whole number");
  expectLoadError(writeText("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
                  "not a non-zero whole number");
}

TEST(HostileInput, OffCountsAreWholeNumbersTheFileCanHold) {
  expectLoadError(writeText("frac.off", "OFF\n3.7 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                  "OFF vertex count '3.7'");
  expectLoadError(writeText("fsize.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000000 0 1 2\n"),
                  "OFF face size");
  expectLoadError(writeText("nv.off", "OFF\n4000000000 1 0\n0 0 0\n"), "OFF vertex count");
  expectLoadError(writeText("idx.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n"),
                  "vertex index '1.5'");
  expectLoadError(writeText("tail.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
                  "after the last face");
  // Colours after a face's indices stay allowed.
  EXPECT_EQ(
      readMeshFile(writeText("colour.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n"))
          .faces.size(),
      1u);
}

TEST(HostileInput, AsciiStlMustBeComplete) {
  const std::string facet =
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  "
      "endloop\n endfacet\n";
  EXPECT_EQ(readMeshFile(writeText("ok.stl", "solid t\n" + facet + "endsolid t\n")).faces.size(),
            1u);
  expectLoadError(writeText("cut.stl", "solid t\n" + facet + facet.substr(0, 60)),
                  "file ends inside a facet");
  expectLoadError(writeText("noend.stl", "solid t\n" + facet + facet.substr(0, facet.size() - 10)),
                  "file ends inside a facet");
  expectLoadError(writeText("nosolidend.stl", "solid t\n" + facet), "before 'endsolid'");
  expectLoadError(
      writeText("word.stl", "solid t\n facet normal 0 0 1\n outer loop\n vertx 0 0 0\n"),
      "unexpected word");
}

TEST(HostileInput, CoordinatesBeyondSinglePrecisionAreRefused) {
  // 1e39 is finite in double and became inf in the float32 outputs with status ok.
  expectLoadError(writeText("big.off", "OFF\n3 1 0\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n"),
                  "beyond single precision");
  expectLoadError(writeText("bigger.obj", "v 0 0 0\nv 1e308 0 0\nv 0 1 0\nf 1 2 3\n"),
                  "beyond single precision");
}

TEST(HostileInput, WhatIsNotARegularFileIsRefused) {
  const std::string fifo = test::tempDir() + "/fifo.ply";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectLoadError(fifo, "not a regular file");
  const std::string zero = test::tempDir() + "/zero.ply";
  ASSERT_EQ(::symlink("/dev/zero", zero.c_str()), 0);
  expectLoadError(zero, "not a regular file");
  std::remove(fifo.c_str());
}

// Two closed surfaces touching at one vertex: the vertex is split for the genus, the surfaces
// are two components.
TEST(MeshStatistics, PinchedVertexIsSplitForTheGenus) {
  auto join = [](TriangleMesh a, const TriangleMesh& b) {
    // b's vertex 0 becomes a's vertex 0 (only the connectivity matters here).
    const int base = static_cast<int>(a.vertices.size()) - 1;
    for (std::size_t i = 1; i < b.vertices.size(); ++i) a.vertices.push_back(b.vertices[i]);
    for (Face f : b.faces) {
      for (int& v : f) v = v == 0 ? 0 : v + base;
      a.faces.push_back(f);
    }
    return a;
  };
  const TriangleMesh sphere = shapes::sphere(1.0, 2);
  const TriangleMesh torus = shapes::torus(1.0, 0.3, 24, 8);
  const auto s1 = computeStatistics(join(sphere, sphere));
  EXPECT_EQ(s1.nonmanifold_vertices, 1);
  EXPECT_EQ(s1.components, 2);
  EXPECT_EQ(s1.genus, 0);
  const auto s2 = computeStatistics(join(torus, torus));
  EXPECT_EQ(s2.nonmanifold_vertices, 1);
  EXPECT_EQ(s2.components, 2);
  EXPECT_EQ(s2.genus, 2);
  const auto s3 = computeStatistics(join(torus, sphere));
  EXPECT_EQ(s3.genus, 1);
  // Unpinched meshes are unchanged.
  EXPECT_EQ(computeStatistics(torus).genus, 1);
  EXPECT_EQ(computeStatistics(torus).nonmanifold_vertices, 0);
}

namespace {
// Calls `each(name, bytes, seed)` for every file of test/fuzz/corpus/<fuzzer>; a file whose name
// starts with "crash" is a saved crash input, every other one a seed. Returns the file count.
template <class Each>
int forEachCorpusFile(const std::string& fuzzer, Each each) {
  const std::string dir = std::string(MEDSKEL_SOURCE_DIR) + "/test/fuzz/corpus/" + fuzzer;
  DIR* d = ::opendir(dir.c_str());
  EXPECT_NE(d, nullptr) << dir;
  if (!d) return 0;
  int files = 0;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name[0] == '.') continue;
    SCOPED_TRACE(name);
    std::ifstream in(dir + "/" + name, std::ios::binary);
    const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    each(name, data, name.compare(0, 5, "crash") != 0);
    ++files;
  }
  ::closedir(d);
  return files;
}
}  // namespace

// Every file of the fuzzers' corpora (test/fuzz/corpus: the seeds, and every input that once
// crashed a reader) is read or refused with medskel::Error, never anything worse; the seeds,
// valid files of each format, are read.
TEST(FuzzCorpus, EveryFileIsReadOrRefusedCleanly) {
  int files = 0;
  for (const char* format : {"ply", "obj", "off", "stl"})
    files +=
        forEachCorpusFile(format, [&](const std::string& name, const std::string& data, bool seed) {
          try {
            TriangleMesh m = parseMeshData(data, format, name);
            MeshCleaningReport report;
            cleanMesh(m, report, name);
            EXPECT_GT(m.faces.size(), 0u);
          } catch (const Error& err) {
            EXPECT_FALSE(seed) << "a seed was refused: " << err.what();
          }
        });
  EXPECT_GE(files, 11);
}

// The cloud fuzzers' corpora: every seed parses to at least kMinCloudPoints points with finite
// coordinates (and unit normals when it has normals); a saved crash input is refused cleanly.
TEST(FuzzCorpus, EveryCloudFileIsReadOrRefusedCleanly) {
  int files = 0;
  for (const char* fuzzer : {"xyz", "plycloud", "pcd"}) {
    const std::string format = std::string(fuzzer) == "plycloud" ? "ply" : fuzzer;
    files +=
        forEachCorpusFile(fuzzer, [&](const std::string& name, const std::string& data, bool seed) {
          try {
            const PointSet c = parsePointCloudData(data, format, name);
            EXPECT_GE(static_cast<long>(c.points.size()), kMinCloudPoints);
            for (const auto& p : c.points) EXPECT_TRUE(p.allFinite());
            for (const auto& n : c.normals) EXPECT_NEAR(n.norm(), 1.0, 1e-9);
          } catch (const Error& err) {
            EXPECT_FALSE(seed) << "a seed was refused: " << err.what();
          }
        });
  }
  EXPECT_GE(files, 11);
}

// Zero-area faces once were dropped, which opens the surface (a closed genus-38 lattice with 638
// slivers came out with 416 boundary edges and no genus). Closed shapes of genus 0, 1, 2 and 5,
// each with hundreds of T-junction slivers (collinear corners, and coincident corners), stay
// closed with their genus and no zero-area face is left.
TEST(Cleaning, ZeroAreaFacesAreRemovedWithoutOpeningTheSurface) {
  struct Case {
    const char* name;
    TriangleMesh mesh;
    int genus;
  };
  const Case cases[] = {{"sphere", shapes::sphere(1.0, 3), 0},
                        {"torus", shapes::torus(1.0, 0.3, 48, 16), 1},
                        {"double torus", shapes::doubleTorus(1.0, 0.35, 0.1), 2},
                        {"plate with 5 holes", shapes::holedPlate(5, 0.35, 0.3, 0.06), 5}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ASSERT_EQ(computeStatistics(c.mesh).genus, c.genus);
    int inserted = 0;
    TriangleMesh m = shapes::withZeroAreaFaces(c.mesh, 300, 0.3, 7, &inserted);
    EXPECT_GE(inserted, 250);
    const MeshStatistics raw = computeStatistics(m);
    EXPECT_EQ(raw.boundary_edges, 0);
    EXPECT_EQ(raw.genus, c.genus);
    long zero = 0;
    for (const Face& f : m.faces)
      zero += (m.vertices[f[1]] - m.vertices[f[0]])
                  .cross(m.vertices[f[2]] - m.vertices[f[0]])
                  .squaredNorm() == 0;
    EXPECT_GE(zero, inserted);  // the generator makes what it promises
    MeshCleaningReport report;
    cleanMesh(m, report, c.name);
    const MeshStatistics s = computeStatistics(m);
    EXPECT_EQ(s.boundary_edges, 0);
    EXPECT_EQ(s.nonmanifold_edges, 0);
    EXPECT_EQ(s.genus, c.genus);
    EXPECT_EQ(s.components, 1);
    EXPECT_EQ(report.dropped_degenerate_faces, 0);
    EXPECT_EQ(report.flipped_edges + report.collapsed_vertices, inserted);
    for (const Face& f : m.faces)
      ASSERT_GT((m.vertices[f[1]] - m.vertices[f[0]])
                    .cross(m.vertices[f[2]] - m.vertices[f[0]])
                    .squaredNorm(),
                0.0);
    for (const auto& w : report.warnings)
      EXPECT_EQ(w.find("changed the topology"), std::string::npos) << w;
  }
}

// What cannot be repaired is dropped, and the run says loudly that the topology changed. A
// tetrahedron whose fourth vertex sits on the midpoint of edge (0, 1): the zero-area face's
// flip partner is the face across (0, 1), and the flipped edge (3, 2) exists already.
TEST(Cleaning, AnUnrepairableZeroAreaFaceIsReportedAsATopologyChange) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0, 0}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  ASSERT_EQ(computeStatistics(m).genus, 0);
  MeshCleaningReport report;
  cleanMesh(m, report, "flat.off");
  EXPECT_EQ(report.flipped_edges, 0);
  EXPECT_EQ(report.dropped_degenerate_faces, 1);
  EXPECT_EQ(computeStatistics(m).boundary_edges, 3);
  bool said = false;
  for (const auto& w : report.warnings)
    said = said || w.find("flat.off: cleaning changed the topology") != std::string::npos;
  EXPECT_TRUE(said);
}

// Every output has a loader that gives back what its saver wrote: float32 near the origin,
// float64 (every digit) far from it; a face or edge outside the vertices is refused.
TEST(SkeletonIo, EveryOutputReadsBackAsWritten) {
  for (const double offset : {0.0, 1e7}) {
    SCOPED_TRACE(offset);
    TriangleMesh mesh = shapes::torus(1, 0.3, 12, 6);
    for (auto& v : mesh.vertices) v += Eigen::Vector3d(offset, 0, 0);
    mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3d(0, 0, 1));
    const double tol = offset == 0 ? 1e-6 : 0.0;  // float32 near the origin; exact in float64
    SurfaceSkeletonMesh ms;
    ms.mesh = mesh;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      ms.importance.push_back(0.25f * i);
      ms.radius.push_back(0.5f + i);
    }
    const std::string dir = test::tempDir();
    saveSurfaceSkeleton(dir + "/ms.ply", ms);
    const SurfaceSkeletonMesh ms2 = loadSurfaceSkeleton(dir + "/ms.ply");
    ASSERT_EQ(ms2.mesh.vertices.size(), ms.mesh.vertices.size());
    EXPECT_EQ(ms2.mesh.faces, ms.mesh.faces);
    EXPECT_EQ(ms2.importance, ms.importance);
    EXPECT_EQ(ms2.radius, ms.radius);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      EXPECT_LE((ms2.mesh.vertices[i] - mesh.vertices[i]).norm(),
                tol * (1 + mesh.vertices[i].norm()));

    CurveSkeleton cs;
    cs.nodes = {mesh.vertices[0], mesh.vertices[1], mesh.vertices[2]};
    cs.radius = {0.125, 0.25, 0.5};
    cs.edges = {{0, 1}, {1, 2}};
    saveCurveSkeleton(dir + "/cs.ply", cs);
    const CurveSkeleton cs2 = loadCurveSkeleton(dir + "/cs.ply");
    EXPECT_EQ(cs2.edges, cs.edges);
    EXPECT_EQ(cs2.radius, cs.radius);
    for (int i = 0; i < 3; ++i)
      EXPECT_LE((cs2.nodes[i] - cs.nodes[i]).norm(), tol * (1 + cs.nodes[i].norm()));

    std::vector<int> map(mesh.vertices.size());
    for (std::size_t i = 0; i < map.size(); ++i) map[i] = static_cast<int>(i % 3);
    saveSurfaceWithMapping(dir + "/surface.ply", mesh, &map);
    std::vector<int> map2;
    const TriangleMesh mesh2 = loadSurfaceWithMapping(dir + "/surface.ply", &map2);
    EXPECT_EQ(map2, map);
    EXPECT_EQ(mesh2.faces, mesh.faces);
    ASSERT_EQ(mesh2.normals.size(), mesh.vertices.size());
    EXPECT_EQ(mesh2.normals[3], Eigen::Vector3d(0, 0, 1));
  }
  // A file that lacks what its kind needs, or whose edges point past its nodes.
  const std::string bad = test::tempDir() + "/bad_cs.ply";
  {
    std::ofstream(bad) << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty "
                          "float y\nproperty float z\n"
                          "element edge 1\nproperty int vertex1\nproperty int "
                          "vertex2\nend_header\n0 0 0\n1 0 0\n0 5\n";
  }
  try {
    loadCurveSkeleton(bad);
    FAIL() << "accepted an edge to a missing node";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_cs.ply"), std::string::npos) << e.what();
  }
  try {
    loadSurfaceSkeleton(bad);
    FAIL() << "accepted a surface skeleton without importance";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("importance"), std::string::npos) << e.what();
  }
}

// PCD through PCL's reader in its three encodings, from an organised 8 x 4 cloud with three NaN
// points (a depth image's holes): 29 points kept, 3 counted as dropped, normals given and unit.
TEST(CloudIo, OrganisedPcdInEveryEncodingDropsTheNaNs) {
  pcl::PointCloud<pcl::PointNormal> organised(8, 4);
  for (std::uint32_t r = 0; r < 4; ++r)
    for (std::uint32_t c = 0; c < 8; ++c) {
      pcl::PointNormal& p = organised.at(c, r);
      p.x = 0.1f * c, p.y = 0.2f * r, p.z = 0.01f * c * r;
      p.normal_x = 0, p.normal_y = 0, p.normal_z = 2;  // not unit: the reader normalises
    }
  for (int k : {3, 12, 30}) organised[k].x = std::numeric_limits<float>::quiet_NaN();
  for (int encoding = 0; encoding < 3; ++encoding) {
    const std::string path = test::tempDir() + "/organised" + std::to_string(encoding) + ".pcd";
    pcl::PCDWriter writer;
    if (encoding == 2)
      writer.writeBinaryCompressed(path, organised);
    else
      writer.write(path, organised, encoding == 1);
    CloudReadReport report;
    const PointSet c = loadPointCloud(path, &report);
    SCOPED_TRACE(encoding);
    EXPECT_EQ(report.points_read, 32);
    EXPECT_EQ(report.non_finite_dropped, 3);
    ASSERT_EQ(c.points.size(), 29u);
    ASSERT_TRUE(report.normals_given);
    EXPECT_NEAR(c.normals[0].z(), 1.0, 1e-12);
    EXPECT_NEAR(c.points[28].x(), 0.7, 1e-6);  // the last point, (7, 3)
    EXPECT_NEAR(c.points[28].z(), 0.21, 1e-6);
  }
}

// Hostile PCD headers are refused by medskel's check before PCL allocates anything: each gives
// one medskel::Error naming the file and the problem. A header that claims 10^8 points in a
// 300-byte file (PCL alone would allocate 1.2 GB), a compressed block claiming 2 GiB, sizes PCL
// would misread; the same body with an honest header is read.
TEST(CloudIo, HostilePcdHeadersAreRefusedBeforeAllocation) {
  const std::string fields = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  std::string rows;
  for (int i = 0; i < 20; ++i)
    rows += std::to_string(i % 3) + " " + std::to_string(i % 7) + " " + std::to_string(i) + "\n";
  std::string floats(20 * 12, '\0');
  for (int i = 0; i < 60; ++i) {
    const float v = static_cast<float>(i % 11);
    std::memcpy(&floats[4 * i], &v, 4);
  }
  auto compressed = [](std::uint32_t packed, std::uint32_t unpacked) {
    std::string b(8, '\0');
    std::memcpy(&b[0], &packed, 4);
    std::memcpy(&b[4], &unpacked, 4);
    return b + std::string(packed < 64 ? packed : 64, '\x01');
  };
  struct Case {
    const char* what;
    std::string data;
    const char* message;  // a part of the one-line error
  };
  const Case cases[] = {
      {"huge width", fields + "WIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\nDATA binary\n" + floats,
       "truncated PCD data"},
      {"beyond 2 GiB", fields + "WIDTH 65536\nHEIGHT 32768\nDATA binary\n" + floats,
       "more than 2 GiB"},
      {"huge ascii", fields + "WIDTH 100000\nHEIGHT 1000\nPOINTS 100000000\nDATA ascii\n" + rows,
       "truncated PCD data"},
      {"points differ", fields + "WIDTH 20\nHEIGHT 1\nPOINTS 21\nDATA ascii\n" + rows,
       "differs from WIDTH x HEIGHT"},
      {"packed past the end",
       fields + "WIDTH 20\nHEIGHT 1\nPOINTS 20\nDATA binary_compressed\n" + compressed(4000, 240),
       "compressed bytes"},
      {"unpacked too large",
       fields + "WIDTH 20\nHEIGHT 1\nPOINTS 20\nDATA binary_compressed\n" +
           compressed(10, 2000000000),
       "corrupt PCD data"},
      {"unpacked beyond LZF",
       fields + "WIDTH 2000000\nHEIGHT 1\nPOINTS 2000000\nDATA binary_compressed\n" +
           compressed(20, 24000000),
       "cannot hold"},
      {"float of size 2",
       "FIELDS x y z\nSIZE 2 4 4\nTYPE F F F\nWIDTH 20\nHEIGHT 1\nDATA ascii\n" + rows, "SIZE 2"},
      {"size 3", "FIELDS x y z\nSIZE 3 4 4\nTYPE I F F\nWIDTH 20\nDATA ascii\n" + rows,
       "is not 1, 2, 4 or 8"},
      {"fewer sizes", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 20\nDATA ascii\n" + rows,
       "one size per field"},
      {"type word", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 20\nDATA ascii\n" + rows,
       "is not I, U or F"},
      {"width twice", fields + "WIDTH 20\nWIDTH 4000000000\nDATA ascii\n" + rows, "given twice"},
      {"keyword prefix", fields + "WIDTHS 20\nDATA ascii\n" + rows, "unknown line"},
      {"negative width", fields + "WIDTH -1\nDATA ascii\n" + rows, "not a whole number"},
      {"no data line", fields + "WIDTH 20\nHEIGHT 1\n", "no DATA line"},
      {"zero count",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 20\nDATA ascii\n" + rows,
       "COUNT is 0"},
      {"encoding", fields + "WIDTH 20\nDATA zip\n" + rows, "is not ascii, binary"},
      {"no points", fields + "WIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n", "has no points"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      parsePointCloudData(c.data, "pcd", "hostile.pcd");
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("hostile.pcd: ", 0), 0u) << m;
      EXPECT_NE(m.find(c.message), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  // The honest headers for the same bodies: 20 points each, in text and binary.
  const PointSet text = parsePointCloudData(
      fields + "WIDTH 20\nHEIGHT 1\nPOINTS 20\nDATA ascii\n" + rows, "pcd", "ok.pcd");
  ASSERT_EQ(text.points.size(), 20u);
  EXPECT_EQ(text.points[19], Eigen::Vector3d(1, 5, 19));
  const PointSet binary = parsePointCloudData(
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 20\nDATA binary\n" + floats, "pcd", "ok.pcd");
  ASSERT_EQ(binary.points.size(), 20u);
  EXPECT_EQ(binary.points[19], Eigen::Vector3d(2, 3, 4));  // values 57, 58, 59 modulo 11
}

// Clouds written by medskel (PCD with double x y z, PLY, text) read back exactly, far from the
// origin too; a .ply with faces is a mesh, not a cloud.
TEST(CloudIo, DoublePrecisionRoundTripInEveryFormat) {
  PointSet s = shapes::sampleCloud(shapes::sphere(1.0, 2), shapes::CloudSampling());
  for (auto& p : s.points) p += Eigen::Vector3d(3e5, 5e6, 10);
  for (const char* ext : {"pcd", "ply", "xyz"}) {
    const std::string path = test::tempDir() + "/far." + ext;
    savePointCloud(path, s);
    EXPECT_TRUE(isPointCloudFile(path)) << ext;
    const PointSet r = loadPointCloud(path);
    ASSERT_EQ(r.points.size(), s.points.size()) << ext;
    ASSERT_TRUE(r.hasNormals()) << ext;
    for (std::size_t i = 0; i < s.points.size(); ++i) ASSERT_EQ(r.points[i], s.points[i]) << ext;
  }
  const std::string mesh = test::tempDir() + "/mesh.ply";
  saveMesh(mesh, shapes::sphere(1.0, 1));
  EXPECT_FALSE(isPointCloudFile(mesh));
}
