#include "medskel/config/batch.h"

#include "medskel/common/error.h"

#include <yaml-cpp/yaml.h>

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>

namespace medskel {

namespace {
std::string folderOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}
std::string resolve(const std::string& base, const std::string& path) {
  return !path.empty() && path[0] == '/' ? path : base + "/" + path;
}
bool hasMeshExtension(const std::string& name) {
  const auto dot = name.find_last_of('.');
  if (dot == std::string::npos) return false;
  std::string ext = name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == "ply" || ext == "obj" || ext == "off" || ext == "stl";
}
std::string at(const std::string& path, const YAML::Node& n) {
  return path + ":" + std::to_string(n.Mark().line + 1);
}
}  // namespace

std::vector<BatchItem> loadBatchManifest(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(path + ": cannot open manifest");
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
      for (const auto& kv : entry) {
        const std::string key = kv.first.as<std::string>();
        if (key == "input") {
          if (!kv.second.IsScalar()) throw Error(at(path, kv.second) + ": 'input' needs a path");
          item.input = resolve(base, kv.second.Scalar());
        } else if (key == "set") {
          if (!kv.second.IsMap()) throw Error(at(path, kv.second) + ": 'set' needs a map of section.key: value");
          for (const auto& o : kv.second) {
            if (!o.second.IsScalar()) throw Error(at(path, o.second) + ": override needs a single value");
            item.overrides.push_back(o.first.as<std::string>() + "=" + o.second.Scalar());
          }
        } else {
          throw Error(at(path, kv.first) + ": unknown key '" + key + "' in a manifest entry; allowed: input, set");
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
    if (hasMeshExtension(name) && ::stat((dir + "/" + name).c_str(), &st) == 0 && S_ISREG(st.st_mode))
      names.push_back(name);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  std::vector<BatchItem> items;
  for (const auto& n : names) items.push_back({dir + "/" + n, {}});
  return items;
}

ReportSummary readReportSummary(const std::string& path) {
  ReportSummary s;
  try {
    const YAML::Node r = YAML::LoadFile(path);
    s.vertices = r["input"]["vertices"].as<long>();
    s.faces = r["input"]["faces"].as<long>();
    s.genus = r["input"]["genus"].as<int>();
    s.medial_points = r["outputs"]["valid_medial_points"].as<long>();
    s.graph_nodes = r["outputs"]["graph_nodes"].as<long>();
    s.graph_cycles = r["outputs"]["graph_cycles"].as<int>();
    s.seconds = r["total_seconds"].as<double>();
    s.ok = r["status"].as<std::string>() == "ok";
  } catch (const std::exception&) {
    s.ok = false;
  }
  return s;
}

}  // namespace medskel
