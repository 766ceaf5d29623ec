#pragma once
#include <string>
#include <vector>

namespace medskel {
namespace test {
/** Folder of the shared real meshes, from --mesh-dir=PATH (set by CMake). Empty if not given. */
const std::string& meshDir();
/** Full path of a shared mesh, or "" when the folder or file is not there. */
std::string sharedMesh(const std::string& name);
/** The shared real meshes (../shared/data/meshes, SOURCES.md): as the reader gives them. */
struct SharedMeshInfo {
  const char* file;
  int vertices, faces, genus;
};
const std::vector<SharedMeshInfo>& sharedMeshes();
/** The genus of a shared mesh of that table (-1000 when the file is not in it). */
int sharedMeshGenus(const std::string& file);
/** A fresh temporary folder for this test process. */
std::string tempDir();
}  // namespace test
}  // namespace medskel

/** Declares `const std::string path_var`, the full path of the shared mesh `file`, or skips the
 *  test when the shared meshes are not there; and names the file in every failure below. */
#define MEDSKEL_SHARED_MESH_OR_SKIP(path_var, file)                                            \
  const std::string path_var = ::medskel::test::sharedMesh(file);                              \
  if (path_var.empty()) GTEST_SKIP() << "shared mesh " << (file) << " not found (--mesh-dir)"; \
  SCOPED_TRACE(file)
