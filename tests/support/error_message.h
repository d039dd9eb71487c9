#pragma once
// The message of the anamorph::Error a call throws, or "" when it throws none.
#include <functional>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::test_support {

inline std::string MessageOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace anamorph::test_support
