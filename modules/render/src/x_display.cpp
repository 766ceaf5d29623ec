#include "medskel/render/x_display.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

#include "medskel/common/error.h"

namespace medskel {

namespace {

// The Xvfb this process started, stopped when the process ends (and, through
// PR_SET_PDEATHSIG, when it dies without running destructors).
struct PrivateServer {
  pid_t pid = -1;
  std::string display;
  ~PrivateServer() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
  }
};

PrivateServer& server() {
  static PrivateServer s;
  return s;
}

std::string startXvfb() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw Error(std::string("cannot start Xvfb: pipe: ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(std::string("cannot start Xvfb: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: Xvfb picks a free display and writes its number to the pipe when it is ready.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    const int fd = ::dup(fds[1]);  // without O_CLOEXEC: survives exec
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      ::dup2(devnull, 0);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
    }
    const std::string fd_text = std::to_string(fd);
    ::execlp("Xvfb", "Xvfb", "-displayfd", fd_text.c_str(), "-nolisten", "tcp", "-screen", "0",
             "1600x1200x24", "-nolock", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string number;
  for (;;) {
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, 20000);
    if (ready <= 0) break;  // timeout or error
    char c;
    const ssize_t n = ::read(fds[0], &c, 1);
    if (n <= 0 || c == '\n') break;
    number += c;
  }
  ::close(fds[0]);
  if (number.empty()) {
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    throw Error(
        "no X display (DISPLAY is not set) and Xvfb could not be started (Debian package xvfb)");
  }
  server().pid = pid;
  return ":" + number;
}

}  // namespace

std::string ensureXDisplay() {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (const char* d = std::getenv("DISPLAY"); d && *d) return d;
  if (server().display.empty()) server().display = startXvfb();
  ::setenv("DISPLAY", server().display.c_str(), 1);
  return server().display;
}

}  // namespace medskel
