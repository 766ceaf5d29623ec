#include "medskel/config/config.h"

#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>

#include "medskel/common/error.h"
#include "medskel/common/file_input.h"
#include "medskel/io/skeleton_export.h"

namespace medskel {

namespace {

enum class Kind { Int, Double, Bool, List };

struct Field {
  const char* section;
  const char* key;
  Kind kind;
  double lo, hi;  // allowed range (inclusive unless open_lo)
  bool open_lo;
  std::function<double&(PipelineConfig&)> ref_double;
  std::function<int&(PipelineConfig&)> ref_int;
  std::function<bool&(PipelineConfig&)> ref_bool;
  std::function<std::vector<std::string>&(PipelineConfig&)> ref_list = nullptr;
  const std::vector<std::string>* allowed = nullptr;  ///< List: the words allowed
};

constexpr double kInf = std::numeric_limits<double>::infinity();

Field D(const char* s, const char* k, double lo, double hi, bool open_lo,
        std::function<double&(PipelineConfig&)> r) {
  return {s, k, Kind::Double, lo, hi, open_lo, std::move(r), nullptr, nullptr};
}
Field I(const char* s, const char* k, double lo, double hi,
        std::function<int&(PipelineConfig&)> r) {
  return {s, k, Kind::Int, lo, hi, false, nullptr, std::move(r), nullptr};
}
Field B(const char* s, const char* k, std::function<bool&(PipelineConfig&)> r) {
  return {s, k, Kind::Bool, 0, 1, false, nullptr, nullptr, std::move(r)};
}

// Adds the fields of one section from its Parameters struct's describe(): key, member, range.
template <class Section, class Get>
void addSection(std::vector<Field>& fields, const char* section, Get get) {
  Section::describe([&](const char* key, auto member, double lo, double hi, bool open_lo) {
    using M = std::remove_reference_t<decltype(std::declval<Section&>().*member)>;
    if constexpr (std::is_same_v<M, double>)
      fields.push_back(D(section, key, lo, hi, open_lo,
                         [get, member](PipelineConfig& c) -> double& { return get(c).*member; }));
    else if constexpr (std::is_same_v<M, int>)
      fields.push_back(I(section, key, lo, hi,
                         [get, member](PipelineConfig& c) -> int& { return get(c).*member; }));
    else if constexpr (std::is_same_v<M, bool>)
      fields.push_back(
          B(section, key, [get, member](PipelineConfig& c) -> bool& { return get(c).*member; }));
    else
      static_assert(std::is_same_v<M, double>, "a parameter is a double, an int or a bool");
  });
}

// The map of the parameter structs to and from YAML: the stages' describe() (keys, defaults and
// ranges live with the fields), then the run settings.
const std::vector<Field>& schema() {
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    using PP = PipelineParameters;
    addSection<PP::Medial>(f, "medial",
                           [](PipelineConfig& c) -> PP::Medial& { return c.params.medial; });
    addSection<PP::Geodesic>(f, "geodesic",
                             [](PipelineConfig& c) -> PP::Geodesic& { return c.params.geodesic; });
    addSection<SurfaceSkeletonParameters>(
        f, "surface",
        [](PipelineConfig& c) -> SurfaceSkeletonParameters& { return c.params.surface; });
    addSection<PP::Curve>(f, "curve",
                          [](PipelineConfig& c) -> PP::Curve& { return c.params.curve; });
    addSection<CloudParameters>(
        f, "cloud", [](PipelineConfig& c) -> CloudParameters& { return c.params.cloud; });
    addSection<MeshCleaningParameters>(
        f, "mesh", [](PipelineConfig& c) -> MeshCleaningParameters& { return c.params.mesh; });
    f.push_back(
        I("run", "threads", 0, 1024, [](PipelineConfig& c) -> int& { return c.params.threads; }));
    f.push_back(B("run", "render", [](PipelineConfig& c) -> bool& { return c.render; }));
    f.push_back({"run", "exports", Kind::List, 0, 0, false, nullptr, nullptr, nullptr,
                 [](PipelineConfig& c) -> std::vector<std::string>& { return c.exports; },
                 &exportFormats()});
    return f;
  }();
  return fields;
}

std::string where(const std::string& origin, const YAML::Mark& mark) {
  return mark.line >= 0 ? origin + ":" + std::to_string(mark.line + 1) : origin;
}

std::string allowedKeys(const std::string& section) {
  std::string out;
  for (const auto& f : schema())
    if (section == f.section) out += (out.empty() ? "" : ", ") + std::string(f.key);
  return out;
}

std::string allowedSections() {
  std::string out;
  for (const auto& f : schema())
    if (out.find(f.section) == std::string::npos)
      out += (out.empty() ? "" : ", ") + std::string(f.section);
  return out;
}

std::string rangeText(const Field& f) {
  auto num = [](double v) {
    if (std::isinf(v)) return std::string(v < 0 ? "-inf" : "inf");
    std::ostringstream o;
    o << v;
    return o.str();
  };
  return (f.open_lo ? "(" : "[") + num(f.lo) + ", " + num(f.hi) + "]";
}

void assign(PipelineConfig& config, const Field& f, const std::string& text,
            const std::string& at) {
  const std::string name = std::string(f.section) + "." + f.key;
  if (f.kind == Kind::List) {
    // Words separated by commas or blanks, each one of the allowed; a repeated word counts once.
    std::vector<std::string> words;
    std::string word;
    for (std::size_t i = 0; i <= text.size(); ++i) {
      const char c = i < text.size() ? text[i] : ',';
      if (c == ',' || std::isspace(static_cast<unsigned char>(c))) {
        if (word.empty()) continue;
        if (std::find(f.allowed->begin(), f.allowed->end(), word) == f.allowed->end()) {
          std::string allowed;
          for (const auto& a : *f.allowed) allowed += (allowed.empty() ? "" : ", ") + a;
          throw Error(at + ": " + name + ": '" + word + "' is not one of " + allowed);
        }
        if (std::find(words.begin(), words.end(), word) == words.end()) words.push_back(word);
        word.clear();
      } else {
        word += c;
      }
    }
    f.ref_list(config) = words;
    return;
  }
  if (f.kind == Kind::Bool) {
    if (text == "true" || text == "yes" || text == "on")
      f.ref_bool(config) = true;
    else if (text == "false" || text == "no" || text == "off")
      f.ref_bool(config) = false;
    else
      throw Error(at + ": " + name + ": '" + text + "' is not a boolean (true or false)");
    return;
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw Error(at + ": " + name + ": '" + text + "' is not a finite number" +
                (f.kind == Kind::Int ? " (an integer is expected)" : ""));
  if (f.kind == Kind::Int && v != std::floor(v))
    throw Error(at + ": " + name + ": '" + text + "' is not an integer");
  const bool below = f.open_lo ? !(v > f.lo) : !(v >= f.lo);
  if (below || v > f.hi)
    throw Error(at + ": " + name + " = " + text + " is out of range; allowed " + rangeText(f));
  if (f.kind == Kind::Int)
    f.ref_int(config) = static_cast<int>(v);
  else
    f.ref_double(config) = v;
}

const Field* findField(const std::string& section, const std::string& key) {
  for (const auto& f : schema())
    if (section == f.section && key == f.key) return &f;
  return nullptr;
}

}  // namespace

void applyConfigYaml(PipelineConfig& config, const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(where(origin, e.mark) + ": YAML syntax error: " + e.msg);
  }
  if (!root || root.IsNull()) return;
  if (!root.IsMap())
    throw Error(where(origin, root.Mark()) + ": the configuration must be a map of sections");
  // yaml-cpp keeps a repeated key silently (the last wins for look-ups); a configuration that
  // sets a value twice is a mistake, so it is refused.
  std::set<std::string> sections;
  for (const auto& section : root) {
    if (!section.first.IsScalar())
      throw Error(where(origin, section.first.Mark()) +
                  ": a section name must be a plain word; allowed: " + allowedSections());
    const std::string name = section.first.Scalar();
    if (allowedKeys(name).empty())
      throw Error(where(origin, section.first.Mark()) + ": unknown section '" + name +
                  "'; allowed: " + allowedSections());
    if (!sections.insert(name).second)
      throw Error(where(origin, section.first.Mark()) + ": section '" + name + "' appears twice");
    if (section.second.IsNull()) continue;
    if (!section.second.IsMap())
      throw Error(where(origin, section.second.Mark()) + ": section '" + name +
                  "' must be a map of keys");
    std::set<std::string> keys;
    for (const auto& entry : section.second) {
      if (!entry.first.IsScalar())
        throw Error(where(origin, entry.first.Mark()) + ": a key in '" + name +
                    "' must be a plain word; allowed: " + allowedKeys(name));
      const std::string key = entry.first.Scalar();
      const Field* f = findField(name, key);
      if (!f)
        throw Error(where(origin, entry.first.Mark()) + ": unknown key '" + name + "." + key +
                    "'; allowed in '" + name + "': " + allowedKeys(name));
      if (!keys.insert(key).second)
        throw Error(where(origin, entry.first.Mark()) + ": key '" + name + "." + key +
                    "' appears twice");
      if (f->kind == Kind::List && entry.second.IsSequence()) {
        std::string words;
        for (const auto& item : entry.second) {
          if (!item.IsScalar())
            throw Error(where(origin, item.Mark()) + ": " + name + "." + key +
                        " needs a list of words");
          words += item.Scalar() + ",";
        }
        assign(config, *f, words, where(origin, entry.second.Mark()));
        continue;
      }
      if (!entry.second.IsScalar())
        throw Error(where(origin, entry.second.Mark()) + ": " + name + "." + key +
                    " needs a single value");
      assign(config, *f, entry.second.Scalar(), where(origin, entry.second.Mark()));
    }
  }
}

PipelineConfig defaultConfig() {
  PipelineConfig config;
  applyConfigYaml(config, defaultConfigYaml(), "built-in default.yaml");
  return config;
}

PipelineConfig loadConfigFile(const std::string& path) {
  struct stat st;
  if (const std::string* preset = presetConfigYaml(path);
      preset && ::stat(path.c_str(), &st) != 0) {
    PipelineConfig config = defaultConfig();
    applyConfigYaml(config, *preset, "preset " + path);
    return config;
  }
  // A configuration is a few dozen lines; the bound keeps a wrong file from taking gigabytes.
  const std::string text = readRegularFile(path, "configuration file", kMaxConfigBytes);
  PipelineConfig config = defaultConfig();
  applyConfigYaml(config, text, path);
  return config;
}

void applyConfigOverride(PipelineConfig& config, const std::string& assignment) {
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw Error("--set " + assignment + ": expected section.key=value");
  const std::string section = assignment.substr(0, dot),
                    key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string value = assignment.substr(eq + 1);
  if (allowedKeys(section).empty())
    throw Error("--set " + assignment + ": unknown section '" + section +
                "'; allowed: " + allowedSections());
  const Field* f = findField(section, key);
  if (!f)
    throw Error("--set " + assignment + ": unknown key '" + section + "." + key +
                "'; allowed in '" + section + "': " + allowedKeys(section));
  assign(config, *f, value, "--set");
}

void forEachParameter(
    const PipelineConfig& config,
    const std::function<void(const std::string&, const std::string&, const std::string&)>& visit) {
  PipelineConfig copy = config;
  for (const auto& f : schema()) {
    std::ostringstream o;
    if (f.kind == Kind::List) {
      o << "[";
      for (std::size_t i = 0; i < f.ref_list(copy).size(); ++i)
        o << (i ? ", " : "") << f.ref_list(copy)[i];
      o << "]";
    } else if (f.kind == Kind::Bool)
      o << (f.ref_bool(copy) ? "true" : "false");
    else if (f.kind == Kind::Int)
      o << f.ref_int(copy);
    else
      o << shortestNumber(f.ref_double(copy));  // reads back exactly: 0.1, not 0.10000000000000001
    visit(f.section, f.key, o.str());
  }
}

std::string toYaml(const PipelineConfig& config) {
  std::ostringstream out;
  std::string current;
  forEachParameter(config, [&](const std::string& s, const std::string& k, const std::string& v) {
    if (s != current) {
      out << s << ":\n";
      current = s;
    }
    out << "  " << k << ": " << v << "\n";
  });
  return out.str();
}

}  // namespace medskel
