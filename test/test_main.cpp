#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "test_support.h"

namespace medskel {
namespace test {
namespace {
std::string g_mesh_dir;
}
const std::string& meshDir() { return g_mesh_dir; }
std::string sharedMesh(const std::string& name) {
  if (g_mesh_dir.empty()) return "";
  const std::string path = g_mesh_dir + "/" + name;
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? path : "";
}
const std::vector<SharedMeshInfo>& sharedMeshes() {
  static const std::vector<SharedMeshInfo> table = {
      {"hand.off", 1197, 2390, 0},        {"elk.off", 1645, 3290, 1},
      {"knot.off", 2080, 4160, 1},        {"elephant.off", 2775, 5558, 3},
      {"cow.off", 2904, 5804, 0},         {"dino.off", 3916, 7828, 0},
      {"bob_tri.obj", 5344, 10688, 1},    {"fertility.obj", 17827, 35666, 4},
      {"armadillo.off", 26002, 52000, 0}, {"refined_elephant.off", 44460, 88928, 3}};
  return table;
}
int sharedMeshGenus(const std::string& file) {
  for (const auto& m : sharedMeshes())
    if (file == m.file) return m.genus;
  return -1000;
}
std::string tempDir() {
  static std::string dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/medskel_test_XXXXXX";
    dir = ::mkdtemp(tmpl);
  }
  return dir;
}
}  // namespace test
}  // namespace medskel

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    struct stat st;
    if (a.rfind("--mesh-dir=", 0) == 0 && ::stat(a.c_str() + 11, &st) == 0 && S_ISDIR(st.st_mode))
      medskel::test::g_mesh_dir = a.substr(11);
  }
  return RUN_ALL_TESTS();
}
