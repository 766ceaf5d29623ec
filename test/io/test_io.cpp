#include "medskel/common/error.h"
#include "medskel/common/shapes.h"
#include "medskel/io/medial_io.h"
#include "medskel/io/mesh_io.h"
#include "medskel/io/ply.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <fstream>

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
  expectLoadError(writeText("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), "non-finite");
  expectLoadError(writeText("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"), "non-finite");
  expectLoadError(writeText("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), "references vertex");
  expectLoadError(writeText("garbage.off", "OFF\n3 1 0\n0 zero 0\n"), "malformed");
  expectLoadError(writeText("truncated.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"), "ends inside");
  expectLoadError(writeText("notply.ply", "hello\n"), "not a PLY");
  expectLoadError(writeText("zeroarea.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n"), "no face with non-zero area");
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
        for (int d = 0; d < 3; ++d) rec[3 + 3 * k + d] = static_cast<float>(sphere.vertices[f[k]][d]);
      out.write(reinterpret_cast<const char*>(rec), 48);
      const std::uint16_t attr = 0;
      out.write(reinterpret_cast<const char*>(&attr), 2);
    }
  }
  MeshCleaningReport report;
  const TriangleMesh m = loadSurfaceMesh(path, &report);
  EXPECT_EQ(m.vertices.size(), sphere.vertices.size());
  EXPECT_EQ(report.merged_vertices, static_cast<long>(3 * sphere.faces.size() - sphere.vertices.size()));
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
  for (std::size_t f = 0; f < mixed.faces.size(); f += 3, ++flipped) std::swap(mixed.faces[f][1], mixed.faces[f][2]);
  MeshCleaningReport r2;
  cleanMesh(mixed, r2, "mixed");
  EXPECT_NEAR(signedVolume(mixed), volume, 1e-9);
  EXPECT_EQ(r2.flipped_faces, flipped);
  for (std::size_t f = 0; f < mixed.faces.size(); ++f) EXPECT_EQ(mixed.faces[f], sphere.faces[f]);
  // Normals outward after cleaning.
  for (std::size_t i = 0; i < mixed.vertices.size(); ++i) EXPECT_GT(mixed.normals[i].dot(mixed.vertices[i]), 0.99);
}

TEST(MeshIO, DegenerateDuplicateAndUnusedAreDropped) {
  TriangleMesh m = shapes::sphere(1.0, 1);
  const std::size_t nv = m.vertices.size(), nf = m.faces.size();
  m.vertices.push_back({5, 5, 5});              // unused
  m.vertices.push_back(m.vertices[0]);          // exact duplicate of vertex 0, used below
  m.faces.push_back({0, 1, 1});                 // repeated vertex
  m.faces.push_back(m.faces[0]);                // duplicate face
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
  const std::string ascii = writeText("tri_ascii.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const PlyData a = PlyData::read(ascii);
  ASSERT_EQ(a.num_vertices, 3u);
  EXPECT_EQ(a.column("x")->values[1], 1.0);
  ASSERT_EQ(a.faces.size(), 1u);
  EXPECT_EQ(a.faces[0], (Face{0, 1, 2}));
  // Big endian: one vertex (float 2.0 in x), no faces.
  std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n";
  const unsigned char two[4] = {0x40, 0x00, 0x00, 0x00};
  be.append(reinterpret_cast<const char*>(two), 4);
  const PlyData b = PlyData::read(writeText("be.ply", be));
  EXPECT_EQ(b.column("x")->values[0], 2.0);
}

TEST(AtomicWrite, FailureLeavesNoFileBehind) {
  const std::string path = test::tempDir() + "/atomic.ply";
  EXPECT_THROW(writeFileAtomically(path, [](std::ostream& out) {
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
  struct Expect {
    const char* file;
    long v, f;
    int genus;
  };
  const Expect table[] = {{"hand.off", 1197, 2390, 0},        {"elk.off", 1645, 3290, 1},
                          {"knot.off", 2080, 4160, 1},        {"elephant.off", 2775, 5558, 3},
                          {"cow.off", 2904, 5804, 0},         {"dino.off", 3916, 7828, 0},
                          {"bob_tri.obj", 5344, 10688, 1},    {"fertility.obj", 17827, 35666, 4},
                          {"armadillo.off", 26002, 52000, 0}, {"refined_elephant.off", 44460, 88928, 3}};
  int loaded = 0;
  for (const auto& e : table) {
    const std::string path = test::sharedMesh(e.file);
    if (path.empty()) continue;
    SCOPED_TRACE(e.file);
    MeshCleaningReport r;
    const TriangleMesh m = loadSurfaceMesh(path, &r);
    const auto s = computeStatistics(m);
    EXPECT_EQ(s.vertices, e.v);
    EXPECT_EQ(s.faces, e.f);
    EXPECT_EQ(s.genus, e.genus);
    EXPECT_EQ(s.components, 1);
    EXPECT_GT(signedVolume(m), 0.0);
    ++loaded;
  }
  if (test::meshDir().empty()) GTEST_SKIP() << "no --mesh-dir given";
  EXPECT_EQ(loaded, 10) << "shared meshes missing from " << test::meshDir();
}
