#pragma once
// The one exception type of anamorph: thrown for bad input (missing file,
// malformed mesh, invalid option). Its message says what is wrong, where, and
// how to fix it; apps/ prints it and exits with a non-zero code.
#include <stdexcept>
#include <string>

namespace anamorph {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace anamorph
