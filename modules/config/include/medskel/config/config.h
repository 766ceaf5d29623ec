#pragma once
#include <functional>
#include <string>
#include <vector>

#include "medskel/pipeline/pipeline.h"

namespace medskel {

/** Everything a configuration file can set: the stages' parameters and the run settings.
 *  Defaults are the structs' own; config/default.yaml lists the same values (a test checks). */
struct PipelineConfig {
  PipelineParameters params;
  bool render = true;
  /// Export formats written besides the PLYs (run.exports; --export adds to them): any of
  /// vtp, swc, graphml, polyline (medskel/io/skeleton_export.h).
  std::vector<std::string> exports;
};

/** Largest configuration file loadConfigFile() reads (1 MiB). */
constexpr std::size_t kMaxConfigBytes = std::size_t(1) << 20;

/** The text of config/default.yaml, compiled in. */
const std::string& defaultConfigYaml();

/** Overlays the YAML `text` on `config`. `origin` names the text in messages (a file path).
 *  Throws medskel::Error on: a syntax error; an unknown section or key (naming the key, the
 *  origin and line, and the keys allowed there); a value of the wrong type or out of range
 *  (naming the key, the value and what is allowed). */
void applyConfigYaml(PipelineConfig& config, const std::string& text, const std::string& origin);

/** The text of a preset compiled in by name: "default", "fast" or "precise"; nullptr otherwise. */
const std::string* presetConfigYaml(const std::string& name);

/** The struct defaults with config/default.yaml applied (they agree; a test checks). */
PipelineConfig defaultConfig();

/** defaultConfig(), then the file at `path` (a regular file of at most kMaxConfigBytes); a bare
 *  preset name ("fast", "precise", "default") that names no file is the compiled-in preset. */
PipelineConfig loadConfigFile(const std::string& path);

/** Applies "section.key=value" (from --set), validated like a file. */
void applyConfigOverride(PipelineConfig& config, const std::string& assignment);

/** Every parameter as (section, key, value text), in file order. */
void forEachParameter(const PipelineConfig& config,
                      const std::function<void(const std::string& section, const std::string& key,
                                               const std::string& value)>& visit);

/** The configuration as YAML (all keys). */
std::string toYaml(const PipelineConfig& config);

}  // namespace medskel
