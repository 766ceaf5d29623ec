#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace medskel {

/** SHA-256 (FIPS 180-4) of `size` bytes, as 64 lowercase hex digits: the content hash that
 *  report.json records for an input, so a batch re-run can tell a changed file from the same. */
std::string sha256Hex(const void* data, std::size_t size);
inline std::string sha256Hex(const std::string& bytes) {
  return sha256Hex(bytes.data(), bytes.size());
}

}  // namespace medskel
