// libFuzzer harness for the mesh readers: the bytes of one file, read as the format this binary
// was built for (MEDSKEL_FUZZ_FORMAT: ply, obj, off, stl), then cleaned as loadSurfaceMesh does.
// A reader may refuse the input with medskel::Error; anything else (a crash, a sanitizer report,
// another exception, a hang) is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "medskel/common/error.h"
#include "medskel/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    medskel::TriangleMesh mesh =
        medskel::parseMeshData(bytes, MEDSKEL_FUZZ_FORMAT, "fuzz." MEDSKEL_FUZZ_FORMAT);
    medskel::MeshCleaningReport report;
    medskel::cleanMesh(mesh, report, "fuzz");
    (void)medskel::computeStatistics(mesh);
  } catch (const medskel::Error&) {
  }
  return 0;
}
