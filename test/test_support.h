#pragma once
#include <string>

namespace medskel {
namespace test {
/** Folder of the shared real meshes, from --mesh-dir=PATH (set by CMake). Empty if not given. */
const std::string& meshDir();
/** Full path of a shared mesh, or "" when the folder or file is not there. */
std::string sharedMesh(const std::string& name);
/** A fresh temporary folder for this test process. */
std::string tempDir();
}  // namespace test
}  // namespace medskel
