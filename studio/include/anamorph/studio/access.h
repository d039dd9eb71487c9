#pragma once
// Who may use the studio. On loopback: requests whose Host is this machine
// (so a web page elsewhere cannot reach the studio through DNS rebinding),
// and changes only from the studio's own pages (cross-site forms are refused,
// except the press stop: stopping vents, the safe direction). Bound to
// another address (allow_remote): every API request also needs the token.
#include <string>

namespace anamorph::studio {

struct AccessPolicy {
  bool loopback = true;
  int port = 0;
  std::string bind;   // the address listened on; also accepted as Host

  std::string token;  // required on /api/ when not empty
};

struct AccessRequest {
  std::string method, path;
  std::string host, origin, content_type;  // headers ("" when absent)
  std::string token;                       // X-Studio-Token header or ?token=
};

struct AccessResult {
  int status = 0;  // 0: allowed; else the HTTP status to refuse with
  std::string message;
};

AccessResult CheckAccess(const AccessPolicy& policy, const AccessRequest& request);

// Compares without an early exit, so timing tells nothing about the token.
bool SameToken(const std::string& a, const std::string& b);

}  // namespace anamorph::studio
