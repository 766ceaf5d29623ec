#pragma once
#include <string>

namespace medskel {

/** The X display VTK renders through: $DISPLAY when it is set, otherwise a private virtual
 *  server (Xvfb, which picks a free display number) started once for this process, stopped when
 *  the process ends, and put into DISPLAY. Throws medskel::Error if there is neither. */
std::string ensureXDisplay();

}  // namespace medskel
