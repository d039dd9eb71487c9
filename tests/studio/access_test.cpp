// Who may use the studio: Host, token, cross-site changes.
#include <gtest/gtest.h>

#include "anamorph/mesh/error.h"
#include "anamorph/studio/access.h"
#include "anamorph/studio/studio_server.h"

namespace anamorph::studio {
namespace {

AccessRequest Get(const std::string& path, const std::string& host = "127.0.0.1:8080") {
  AccessRequest r;
  r.method = "GET";
  r.path = path;
  r.host = host;
  return r;
}

AccessRequest Post(const std::string& path, const std::string& type = "application/json") {
  AccessRequest r = Get(path);
  r.method = "POST";
  r.content_type = type;
  return r;
}

TEST(Access, LoopbackAcceptsOnlyLocalHostNames) {
  const AccessPolicy p{true, 8080, "127.0.0.2", ""};
  EXPECT_EQ(CheckAccess(p, Get("/api/pieces")).status, 0);
  EXPECT_EQ(CheckAccess(p, Get("/api/pieces", "127.0.0.2:8080")).status, 0);
  EXPECT_EQ(CheckAccess(p, Get("/api/pieces", "localhost:8080")).status, 0);
  EXPECT_EQ(CheckAccess(p, Get("/api/pieces", "[::1]:8080")).status, 0);
  const AccessResult rebound = CheckAccess(p, Get("/api/pieces", "evil.example:8080"));
  EXPECT_EQ(rebound.status, 403);
  EXPECT_NE(rebound.message.find("http://127.0.0.1:8080/"), std::string::npos);
  EXPECT_EQ(CheckAccess(p, Get("/", "127.0.0.1:9999")).status, 403);
}

TEST(Access, TokenGuardsTheApiOnly) {
  const AccessPolicy p{false, 8080, "0.0.0.0", "0123456789abcdef0123"};
  EXPECT_EQ(CheckAccess(p, Get("/api/pieces", "studio.lan:8080")).status, 401);
  AccessRequest r = Get("/api/pieces", "studio.lan:8080");
  r.token = "0123456789abcdef0123";
  EXPECT_EQ(CheckAccess(p, r).status, 0);
  r.token = "0123456789abcdef0124";
  EXPECT_EQ(CheckAccess(p, r).status, 401);
  EXPECT_EQ(CheckAccess(p, Get("/static/style.css", "studio.lan:8080")).status, 0);
}

TEST(Access, CrossSiteChangesAreRefused) {
  const AccessPolicy p{true, 8080, "127.0.0.1", ""};
  EXPECT_EQ(CheckAccess(p, Post("/api/pieces/a/save")).status, 0);
  AccessRequest foreign = Post("/api/pieces/a/save");
  foreign.origin = "http://evil.example";
  EXPECT_EQ(CheckAccess(p, foreign).status, 403);
  foreign.origin = "http://127.0.0.1:8080";
  EXPECT_EQ(CheckAccess(p, foreign).status, 0);
  EXPECT_EQ(CheckAccess(p, Post("/api/pieces/a/save", "text/plain")).status, 415);
  EXPECT_EQ(CheckAccess(p, Post("/api/pieces/a/save", "application/x-www-form-urlencoded")).status, 415);
  // Stopping the press vents: the plain form of the dashboard may do it.
  EXPECT_EQ(CheckAccess(p, Post("/api/pieces/a/press/stop", "application/x-www-form-urlencoded")).status, 0);
}

TEST(Access, SameTokenComparesWholeStrings) {
  EXPECT_TRUE(SameToken("abc", "abc"));
  EXPECT_FALSE(SameToken("abc", "abd"));
  EXPECT_FALSE(SameToken("abc", "abcd"));
  EXPECT_FALSE(SameToken("", "a"));
}

TEST(StudioOptions, NonLoopbackBindNeedsTheFlag) {
  StudioOptions o;
  o.bind = "0.0.0.0";
  try {
    o.Check();
    FAIL() << "a non-loopback bind without --allow-remote was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--allow-remote"), std::string::npos) << e.what();
  }
  o.allow_remote = true;
  EXPECT_NO_THROW(o.Check());
  o.token = "short";
  EXPECT_THROW(o.Check(), Error);
  EXPECT_TRUE(IsLoopbackAddress("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackAddress("::1"));
  EXPECT_FALSE(IsLoopbackAddress("192.168.1.2"));
  EXPECT_EQ(RandomToken().size(), 32u);
  EXPECT_NE(RandomToken(), RandomToken());
}

TEST(StudioOptions, SimulatedPlcWatchdogMustBeInRange) {
  StudioOptions o;
  o.press_watchdog_ms = 2000;
  EXPECT_NO_THROW(o.Check());
  for (double bad : {0.0, 5.0, 1e6}) {
    o.press_watchdog_ms = bad;
    try {
      o.Check();
      FAIL() << "--press-watchdog-ms " << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--press-watchdog-ms"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace anamorph::studio
