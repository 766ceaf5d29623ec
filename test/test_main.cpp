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
