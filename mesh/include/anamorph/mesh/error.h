#pragma once
// The one exception type of anamorph: thrown for bad input (missing file,
// malformed mesh, invalid option). Its message says what is wrong, where, and
// how to fix it; apps/ prints it and exits with a non-zero code.
#include <sstream>
#include <stdexcept>
#include <string>

namespace anamorph {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A number as a person would write it in a message: -1, 0.25, 1e+20.
inline std::string Str(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

}  // namespace anamorph
