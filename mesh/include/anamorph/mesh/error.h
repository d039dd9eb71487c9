#pragma once
// The one exception type of anamorph: thrown for bad input (missing file,
// malformed mesh, invalid option). Its message says what is wrong, where, and
// how to fix it; apps/ prints it and exits with a non-zero code.
#include <cmath>
#include <cstdio>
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

// A number with a fixed count of decimals, for reports and logs: Fixed(0.25, 1) is "0.2".
inline std::string Fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

// A fraction as a percentage with one decimal: Percent(0.253) is "25.3 %".
inline std::string Percent(double fraction) { return Fixed(100 * fraction, 1) + " %"; }

// A length as shown to a person, to the 0.1 mm that matters: Millimetres(24.412) is
// "24.4 mm", Millimetres(120) is "120 mm".
inline std::string Millimetres(double mm) { return Str(std::round(mm * 10) / 10) + " mm"; }

}  // namespace anamorph
