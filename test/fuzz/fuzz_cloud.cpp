// libFuzzer harness for the point-cloud formats: the bytes of one file, read as the format this
// binary was built for (MEDSKEL_FUZZ_FORMAT: xyz, plycloud for a PLY with a vertex element only,
// or pcd: medskel's header check, then PCL's body decoder). A reader may refuse the input with
// medskel::Error; anything else (a crash, a sanitizer report, another exception, a hang) is a
// defect.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "medskel/common/error.h"
#include "medskel/io/cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const char* format = std::strcmp(MEDSKEL_FUZZ_FORMAT, "plycloud") == 0 ? "ply"
                       : std::strcmp(MEDSKEL_FUZZ_FORMAT, "pcd") == 0    ? "pcd"
                                                                         : "xyz";
  try {
    const medskel::PointSet cloud = medskel::parsePointCloudData(bytes, format, "fuzz");
    if (cloud.points.empty()) __builtin_trap();  // a cloud that parses has points
  } catch (const medskel::Error&) {
  }
  return 0;
}
