#pragma once
#include <stdexcept>
#include <string>

namespace medskel {

/** The one exception type of medskel: a stage or a reader that cannot run throws it with a
 *  message that names the input and the problem. Tools print what() on one line and exit 1. */
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace medskel
