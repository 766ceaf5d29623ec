#pragma once
#include <cstddef>
#include <string>

namespace medskel {

/** Reads the whole of `path` into memory, refusing what is not a regular file (a directory, a
 *  FIFO, a device such as /dev/zero behind a symlink: reading those blocks or never ends) and
 *  files larger than `max_bytes`. `what` names the kind of file in messages ("mesh file",
 *  "configuration file"). Throws medskel::Error("<path>: <problem>"). */
std::string readRegularFile(const std::string& path, const std::string& what,
                            std::size_t max_bytes = static_cast<std::size_t>(1) << 34);

/** Throws medskel::Error("<path>: ...") unless `path` names an existing regular file. */
void requireRegularFile(const std::string& path, const std::string& what);

/** Parses `token` as a whole decimal integer in [lo, hi] (no sign for lo >= 0, no fraction, no
 *  exponent, nothing after it). Returns false if it is not one. */
bool parseInteger(const std::string& token, long long lo, long long hi, long long& value);

}  // namespace medskel
