// medskel_convert: writes an existing output folder's skeletons in another format.
#include <algorithm>
#include <cstdio>

#include "medskel/io/skeleton_export.h"
#include "tool_support.h"

using namespace medskel;

int main(int argc, char** argv) {
  return tools::runTool("medskel_convert", [&] {
    tools::Arguments args(
        "medskel_convert", "OUT_DIR FORMAT",
        "Reads the PLY outputs of a medskel_pipeline folder and writes FORMAT beside them:\n"
        "  vtp       surface.vtp, surface_skeleton.vtp, curve_skeleton_mesh.vtp, "
        "curve_skeleton.vtp\n"
        "            (VTK PolyData: ParaView, 3D Slicer, PyVista)\n"
        "  swc       curve_skeleton.swc (one tree per component; cycles cut, the cut edges "
        "listed)\n"
        "  graphml   curve_skeleton.graphml (networkx, Gephi, yEd)\n"
        "  polyline  curve_skeleton.polylines.txt (CGAL's format, one branch per line)",
        {"OUT_DIR", "FORMAT"}, {});
    if (!args.parse(argc, argv)) return 0;
    const std::string dir = args.positional(0), format = args.positional(1);
    const auto& known = exportFormats();
    if (std::find(known.begin(), known.end(), format) == known.end())
      throw tools::UsageError("unknown format '" + format +
                              "' (known: vtp, swc, graphml, polyline)");
    const ExportResult r = exportOutputs(dir, format);
    for (const auto& f : r.files) std::printf("%s/%s\n", dir.c_str(), f.c_str());
    if (!r.swc_cut_edges.empty())
      std::fprintf(stderr,
                   "medskel_convert: warning: %zu edge(s) closing cycles are not in the SWC file "
                   "(see its header)\n",
                   r.swc_cut_edges.size());
    return 0;
  });
}
