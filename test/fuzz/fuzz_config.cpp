// libFuzzer harness for the YAML configuration: any text overlaid on the defaults either applies
// or is refused with medskel::Error; then the result is written back out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "medskel/common/error.h"
#include "medskel/config/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > medskel::kMaxConfigBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  medskel::PipelineConfig config;
  try {
    medskel::applyConfigYaml(config, text, "fuzz.yaml");
    (void)medskel::toYaml(config);
  } catch (const medskel::Error&) {
  }
  return 0;
}
