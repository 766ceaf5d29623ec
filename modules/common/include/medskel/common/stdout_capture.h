#pragma once

#include <cstdio>
#include <mutex>

namespace medskel {

/** While it lives (and `on`), the process's standard output (descriptor 1, and with it printf
 *  and std::cout) goes to a temporary file instead; finish() restores it and returns the
 *  number of lines written meanwhile, which are discarded. For third-party code that reports
 *  with printf (PCL's Poisson reconstruction): a tool that owns its standard output can count
 *  those lines instead of showing them. Captures are serialised by a process-wide mutex; what
 *  other threads print to standard output meanwhile is captured too, so a library leaves this
 *  off unless its caller turns it on. If the redirection cannot be set up, nothing is
 *  captured and finish() returns 0. */
class StdoutCapture {
 public:
  explicit StdoutCapture(bool on = true);
  ~StdoutCapture();
  StdoutCapture(const StdoutCapture&) = delete;
  StdoutCapture& operator=(const StdoutCapture&) = delete;

  /** Restores standard output (once) and returns the lines captured. */
  long finish();
  bool active() const { return file_ != nullptr; }

 private:
  std::unique_lock<std::mutex> lock_;
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

}  // namespace medskel
