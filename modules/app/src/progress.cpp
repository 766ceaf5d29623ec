#include "medskel/app/progress.h"

#include <unistd.h>

#include <cstdio>

namespace medskel {
namespace app {

ProgressReporter::ProgressReporter(bool quiet) : quiet_(quiet), tty_(::isatty(2) != 0) {}

void ProgressReporter::update(const std::string& stage, double fraction) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (stage != stage_) {
    finish();
    stage_ = stage;
    start_ = now;
    last_step_ = -1;
  }
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  if (tty_) {
    const int step = static_cast<int>(fraction * 100);
    if (step == last_step_) return;
    last_step_ = step;
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r  %-20s [%s%s] %3d%%  ETA %5.1f s", stage.c_str(),
                 std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(), step,
                 eta);
  } else {
    const int step = static_cast<int>(fraction * 10);
    if (step == last_step_) return;
    last_step_ = step;
    std::fprintf(stderr, "  %s: %d%% (%.1f s, ETA %.1f s)\n", stage.c_str(), step * 10, elapsed,
                 eta);
  }
  std::fflush(stderr);
}

void ProgressReporter::finish() {
  if (!quiet_ && tty_ && !stage_.empty()) std::fprintf(stderr, "\n");
  stage_.clear();
}

}  // namespace app
}  // namespace medskel
