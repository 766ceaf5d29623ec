#include "medskel/common/stdout_capture.h"

#include <unistd.h>

namespace medskel {

namespace {
std::mutex& captureMutex() {
  static std::mutex m;
  return m;
}
}  // namespace

StdoutCapture::StdoutCapture(bool on) {
  if (!on) return;
  lock_ = std::unique_lock<std::mutex>(captureMutex());
  std::fflush(stdout);
  file_ = std::tmpfile();
  if (!file_) return;
  saved_ = ::dup(STDOUT_FILENO);
  if (saved_ < 0 || ::dup2(::fileno(file_), STDOUT_FILENO) < 0) {
    if (saved_ >= 0) ::close(saved_);
    saved_ = -1;
    std::fclose(file_);
    file_ = nullptr;
  }
}

StdoutCapture::~StdoutCapture() { finish(); }

long StdoutCapture::finish() {
  if (!file_) return 0;
  std::fflush(stdout);
  ::dup2(saved_, STDOUT_FILENO);
  ::close(saved_);
  saved_ = -1;
  std::rewind(file_);
  long lines = 0;
  for (int c; (c = std::fgetc(file_)) != EOF;) lines += c == '\n' ? 1 : 0;
  std::fclose(file_);
  file_ = nullptr;
  if (lock_.owns_lock()) lock_.unlock();
  return lines;
}

}  // namespace medskel
