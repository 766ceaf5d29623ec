#pragma once
// The options every computing tool shares (--config, --set, --print-config, --quiet,
// --threads) and the configuration they build, so a parameter means the same in every tool.
#include <string>
#include <vector>

#include "medskel/config/config.h"
#include "tool_support.h"

namespace medskel {
namespace tools {

/** A tool's own option that is a shorthand for one configuration key ("section.key"). A flag
 *  (empty meta) sets the key to true; "0|1" values become false/true. The help shows the
 *  key's default from the configuration. */
struct Shortcut {
  std::string option;
  std::string key;
  std::string meta;
  std::string help;
};

/** --config, --set, --print-config, --quiet, --threads, followed by the shortcuts' options. */
std::vector<OptionSpec> configOptions(const std::vector<Shortcut>& shortcuts = {});

/** The configuration in effect: config/default.yaml, then --config FILE (or preset name), then
 *  the shortcuts given, then each --set in order, then --threads. Throws medskel::Error /
 *  UsageError on a bad value, naming the option. */
PipelineConfig toolConfig(const Arguments& args, const std::vector<Shortcut>& shortcuts = {});

/** With --print-config, prints the configuration as YAML and returns true. */
bool printConfigIfAsked(const Arguments& args, const PipelineConfig& config);

/** The version of the tools (the project's). */
const char* version();

}  // namespace tools
}  // namespace medskel
