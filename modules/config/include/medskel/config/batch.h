#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace medskel {

/** One input of a batch run, with its own "section.key=value" overrides. */
struct BatchItem {
  std::string input;
  std::vector<std::string> overrides;
};

/** Largest manifest loadBatchManifest() reads (16 MiB). */
constexpr std::size_t kMaxManifestBytes = std::size_t(1) << 24;

/** Reads a manifest: a YAML list whose entries are either a mesh path or a map
 *  {input: PATH, set: {section.key: value, ...}}. Relative paths are relative to the
 *  manifest's folder. Throws medskel::Error naming the file and line of a bad entry. */
std::vector<BatchItem> loadBatchManifest(const std::string& path);

/** The input files directly inside `dir` (meshes .ply .obj .off .stl, clouds .pcd .xyz; a
 *  .ply without faces is a cloud), sorted by name. */
std::vector<BatchItem> scanMeshDirectory(const std::string& dir);

}  // namespace medskel
