#pragma once
// A request the studio refuses: the HTTP status to answer with and a message
// that says what is wrong and how to fix it. The server turns it into
// {"error": message} with that status.
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::studio {

class RequestError : public Error {
 public:
  RequestError(int status, const std::string& message) : Error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

}  // namespace anamorph::studio
