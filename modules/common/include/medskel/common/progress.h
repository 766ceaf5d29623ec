#pragma once
#include <functional>

namespace medskel {

/** Called by long stages with the fraction done, in [0, 1], from one thread at a time. */
using ProgressCallback = std::function<void(double fraction)>;

}  // namespace medskel
