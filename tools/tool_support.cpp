#include "tool_support.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <new>

#include "medskel/common/error.h"

namespace medskel {
namespace tools {

Arguments::Arguments(std::string tool, std::string synopsis, std::string description,
                     std::vector<std::string> positional_names, std::vector<OptionSpec> options)
    : tool_(std::move(tool)),
      synopsis_(std::move(synopsis)),
      description_(std::move(description)),
      positional_names_(std::move(positional_names)),
      options_(std::move(options)) {}

const OptionSpec* Arguments::find(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

bool Arguments::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      printHelp();
      return false;
    }
    if (a == "--version") {
      std::cout << tool_ << " " << MEDSKEL_TOOLS_VERSION << "\n";
      return false;
    }
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2), value;
      const auto eq = name.find('=');
      bool inline_value = false;
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      const OptionSpec* spec = find(name);
      if (!spec) {
        std::string known;
        for (const auto& o : options_) known += (known.empty() ? "--" : ", --") + o.name;
        throw UsageError("unknown option '--" + name + "' (known: " + known + "; see --help)");
      }
      if (!spec->meta.empty() && !inline_value) {
        if (i + 1 >= argc) throw UsageError("option '--" + name + "' needs a value " + spec->meta);
        value = argv[++i];
      }
      values_[name] = value;
      all_values_.emplace(name, value);
    } else {
      positional_.push_back(a);
    }
  }
  // --print-config answers without the inputs; everything else needs them.
  if (positional_.size() != positional_names_.size() &&
      !(positional_.empty() && has("print-config"))) {
    std::string expected;
    for (const auto& p : positional_names_) expected += " " + p;
    throw UsageError("expected" + expected + " (got " + std::to_string(positional_.size()) +
                     " positional argument(s)); see --help");
  }
  return true;
}

std::string Arguments::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  const OptionSpec* spec = find(name);
  return spec ? spec->default_value : std::string();
}

std::vector<std::string> Arguments::getAll(const std::string& name) const {
  std::vector<std::string> out;
  auto range = all_values_.equal_range(name);
  for (auto it = range.first; it != range.second; ++it) out.push_back(it->second);
  return out;
}

double Arguments::getDouble(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(d))
    throw UsageError("option '--" + name + "' needs a number, got '" + v + "'");
  return d;
}

int Arguments::getInt(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const long d = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0')
    throw UsageError("option '--" + name + "' needs an integer, got '" + v + "'");
  return static_cast<int>(d);
}

void Arguments::printHelp() const {
  std::cout << "Usage: " << tool_ << " " << synopsis_ << "\n\n" << description_ << "\n\nOptions:\n";
  for (const auto& o : options_) {
    std::string left = "  --" + o.name + (o.meta.empty() ? "" : " " + o.meta);
    if (left.size() < 30) left.resize(30, ' ');
    std::cout << left << " " << o.help;
    if (!o.default_value.empty()) std::cout << " [" << o.default_value << "]";
    std::cout << "\n";
  }
  std::cout << "  --version                      the tool's version\n";
  std::cout << "  -h, --help                     this text\n";
}

int runTool(const std::string& tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 2;
  } catch (const medskel::Error& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 1;
  }
}

void reportStage(const std::string& stage, double seconds, const std::string& detail) {
  std::printf("  %-22s %8.3f s%s%s\n", (stage + ":").c_str(), seconds, detail.empty() ? "" : "  ",
              detail.c_str());
  std::fflush(stdout);
}

}  // namespace tools
}  // namespace medskel
