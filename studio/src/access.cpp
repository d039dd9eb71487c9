#include "anamorph/studio/access.h"

#include <algorithm>

namespace anamorph::studio {
namespace {

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

bool SameToken(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < std::max(a.size(), b.size()); ++i)
    diff |= static_cast<unsigned char>((i < a.size() ? a[i] : 0) ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

AccessResult CheckAccess(const AccessPolicy& policy, const AccessRequest& r) {
  const std::string host = Lower(r.host);
  if (policy.loopback) {
    const std::string port = ":" + std::to_string(policy.port);
    const bool local = host == "127.0.0.1" + port || host == "localhost" + port || host == "[::1]" + port ||
                       (!policy.bind.empty() && host == Lower(policy.bind) + port);
    if (!local)
      return {403, "Host '" + r.host + "' refused: open the studio as http://127.0.0.1" + port + "/"};
  }
  const bool api = StartsWith(r.path, "/api/");
  if (api && !policy.token.empty() && !SameToken(r.token, policy.token))
    return {401, "this studio needs its token: open the address it printed (…?token=…) or send X-Studio-Token"};
  const bool changes = r.method == "POST" || r.method == "PUT" || r.method == "DELETE" || r.method == "PATCH";
  if (api && changes) {
    if (!r.origin.empty() && Lower(r.origin) != "http://" + host)
      return {403, "a page from " + r.origin + " may not change this studio"};
    const std::string type = Lower(r.content_type.substr(0, r.content_type.find(';')));
    // Types a cross-site form can send without asking; the studio's pages send JSON or octet-stream.
    const bool form = type == "application/x-www-form-urlencoded" || type == "multipart/form-data" || type == "text/plain";
    if (form && !EndsWith(r.path, "/press/stop"))
      return {415, "send JSON (Content-Type: application/json), not " + type};
  }
  return {};
}

}  // namespace anamorph::studio
