#include "medskel/config/batch.h"

#include <dirent.h>
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "medskel/common/error.h"
#include "medskel/common/file_input.h"
#include "medskel/io/mesh_io.h"

namespace medskel {

namespace {
std::string folderOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}
std::string resolve(const std::string& base, const std::string& path) {
  return !path.empty() && path[0] == '/' ? path : base + "/" + path;
}
// Meshes, and the clouds a scanner writes (.txt is left to manifests: folders hold notes too).
bool isBatchInput(const std::string& name) {
  const std::string ext = lowerExtension(name);
  return isMeshFileName(name) || ext == "pcd" || ext == "xyz";
}
std::string at(const std::string& path, const YAML::Node& n) {
  return path + ":" + std::to_string(n.Mark().line + 1);
}
}  // namespace

std::vector<BatchItem> loadBatchManifest(const std::string& path) {
  // 16 MiB hold some 200,000 entries; the bound keeps yaml-cpp (about 150 bytes of memory per
  // byte of a list) from taking gigabytes on a wrong file.
  const std::string text = readRegularFile(path, "manifest", kMaxManifestBytes);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsSequence()) throw Error(path + ": a manifest is a YAML list of inputs");
  const std::string base = folderOf(path);
  std::vector<BatchItem> items;
  for (const auto& entry : root) {
    BatchItem item;
    if (entry.IsScalar()) {
      item.input = resolve(base, entry.Scalar());
    } else if (entry.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : entry) {
        if (!kv.first.IsScalar())
          throw Error(at(path, kv.first) +
                      ": a manifest key must be a plain word; allowed: input, set");
        const std::string key = kv.first.Scalar();
        if (!seen.insert(key).second)
          throw Error(at(path, kv.first) + ": key '" + key + "' appears twice");
        if (key == "input") {
          if (!kv.second.IsScalar()) throw Error(at(path, kv.second) + ": 'input' needs a path");
          item.input = resolve(base, kv.second.Scalar());
        } else if (key == "set") {
          if (!kv.second.IsMap())
            throw Error(at(path, kv.second) + ": 'set' needs a map of section.key: value");
          std::set<std::string> keys;
          for (const auto& o : kv.second) {
            if (!o.first.IsScalar())
              throw Error(at(path, o.first) + ": an override key is section.key");
            if (!o.second.IsScalar())
              throw Error(at(path, o.second) + ": override needs a single value");
            if (!keys.insert(o.first.Scalar()).second)
              throw Error(at(path, o.first) + ": override '" + o.first.Scalar() +
                          "' appears twice");
            item.overrides.push_back(o.first.Scalar() + "=" + o.second.Scalar());
          }
        } else {
          throw Error(at(path, kv.first) + ": unknown key '" + key +
                      "' in a manifest entry; allowed: input, set");
        }
      }
      if (item.input.empty()) throw Error(at(path, entry) + ": manifest entry without 'input'");
    } else {
      throw Error(at(path, entry) + ": a manifest entry is a path or a map with 'input'");
    }
    items.push_back(item);
  }
  return items;
}

std::vector<BatchItem> scanMeshDirectory(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) throw Error(dir + ": cannot read directory");
  std::vector<std::string> names;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    struct stat st;
    if (isBatchInput(name) && ::stat((dir + "/" + name).c_str(), &st) == 0 && S_ISREG(st.st_mode))
      names.push_back(name);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  std::vector<BatchItem> items;
  for (const auto& n : names) items.push_back({dir + "/" + n, {}});
  return items;
}

}  // namespace medskel
