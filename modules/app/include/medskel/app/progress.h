#pragma once
// Progress of long stages on stderr: a bar with percentage and ETA on a terminal, plain lines
// every 10% otherwise, nothing with --quiet.
#include <chrono>
#include <string>

namespace medskel {
namespace app {

class ProgressReporter {
 public:
  explicit ProgressReporter(bool quiet);
  /** Reports `fraction` of `stage`; a new stage name starts a new bar. */
  void update(const std::string& stage, double fraction);
  /** Ends the current bar (a newline on a terminal). */
  void finish();

 private:
  bool quiet_, tty_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
  int last_step_ = -1;
};

}  // namespace app
}  // namespace medskel
