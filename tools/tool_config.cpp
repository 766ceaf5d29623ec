#include "tool_config.h"

#include <cstdio>
#include <map>

#include "medskel/common/error.h"

#ifndef MEDSKEL_TOOLS_VERSION
#define MEDSKEL_TOOLS_VERSION "unknown"
#endif

namespace medskel {
namespace tools {

namespace {
std::map<std::string, std::string> defaultValues() {
  std::map<std::string, std::string> values;
  forEachParameter(defaultConfig(), [&](const std::string& s, const std::string& k,
                                        const std::string& v) { values[s + "." + k] = v; });
  return values;
}
}  // namespace

const char* version() { return MEDSKEL_TOOLS_VERSION; }

std::vector<OptionSpec> configOptions(const std::vector<Shortcut>& shortcuts) {
  const auto defaults = defaultValues();
  std::vector<OptionSpec> options = {
      {"config", "FILE.yaml", "configuration file or preset name (default, fast, precise)", ""},
      {"set", "SECTION.KEY=VALUE",
       "override one parameter (keys as in config/default.yaml); repeatable", ""},
      {"print-config", "", "print the configuration in effect and exit", ""},
      {"quiet", "", "no progress or stage lines", ""},
      {"threads", "N", "worker threads, 0 = all cores (run.threads)", defaults.at("run.threads")}};
  for (const auto& s : shortcuts) {
    const auto it = defaults.find(s.key);
    if (it == defaults.end())
      throw Error("tool option --" + s.option + ": no configuration key " + s.key);
    options.push_back(
        {s.option, s.meta, s.help + " (" + s.key + ")", s.meta.empty() ? "" : it->second});
  }
  return options;
}

PipelineConfig toolConfig(const Arguments& args, const std::vector<Shortcut>& shortcuts) {
  PipelineConfig config = args.has("config") ? loadConfigFile(args.get("config")) : defaultConfig();
  auto apply = [&](const std::string& option, const std::string& assignment) {
    try {
      applyConfigOverride(config, assignment);
    } catch (const Error& e) {
      throw UsageError("--" + option + ": " + e.what());
    }
  };
  for (const auto& s : shortcuts) {
    if (!args.has(s.option)) continue;
    std::string value = s.meta.empty() ? "true" : args.get(s.option);
    if (s.meta == "0|1") {
      if (value != "0" && value != "1")
        throw UsageError("--" + s.option + " needs 0 or 1, got '" + value + "'");
      value = value == "1" ? "true" : "false";
    }
    apply(s.option, s.key + "=" + value);
  }
  for (const auto& o : args.getAll("set")) apply("set", o);
  if (args.has("threads")) apply("threads", "run.threads=" + args.get("threads"));
  return config;
}

bool printConfigIfAsked(const Arguments& args, const PipelineConfig& config) {
  if (!args.flag("print-config")) return false;
  std::printf("%s", toYaml(config).c_str());
  return true;
}

}  // namespace tools
}  // namespace medskel
