#include "medskel/common/file_input.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "medskel/common/error.h"

namespace medskel {

void requireRegularFile(const std::string& path, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw Error(path + ": no such file");
    throw Error(path + ": cannot access " + what + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a " + what);
  if (!S_ISREG(st.st_mode))
    throw Error(path + ": not a regular file (a FIFO, socket or device), not a " + what);
}

std::string readRegularFile(const std::string& path, const std::string& what,
                            std::size_t max_bytes) {
  requireRegularFile(path, what);
  // O_NONBLOCK: if the path was swapped for a FIFO after the check, open does not wait for a
  // writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open " + what + ": " + std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(path + ": not a regular file, not a " + what);
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    ::close(fd);
    throw Error(path + ": " + what + " of " + std::to_string(st.st_size) +
                " bytes is larger than the limit of " + std::to_string(max_bytes) + " bytes");
  }
  std::string data;
  data.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < data.size()) {
    const ssize_t n = ::read(fd, &data[got], data.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw Error(path + ": read error: " + std::strerror(err));
    }
    if (n == 0) break;  // shrank while reading
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  data.resize(got);
  return data;
}

bool parseInteger(const std::string& token, long long lo, long long hi, long long& value) {
  std::size_t i = 0;
  bool negative = false;
  if (i < token.size() && (token[i] == '+' || token[i] == '-')) negative = token[i++] == '-';
  if (i == token.size()) return false;
  // Accumulate as a negative number so that the most negative value fits.
  constexpr long long kMin = -9223372036854775807LL - 1;
  long long acc = 0;
  for (; i < token.size(); ++i) {
    const char c = token[i];
    if (c < '0' || c > '9') return false;
    const int d = c - '0';
    if (acc < (kMin + d) / 10) return false;  // overflow
    acc = acc * 10 - d;
  }
  if (!negative) {
    if (acc == kMin) return false;
    acc = -acc;
  }
  if (acc < lo || acc > hi) return false;
  value = acc;
  return true;
}

}  // namespace medskel
