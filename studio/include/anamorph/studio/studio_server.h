#pragma once
// `anamorph studio`: a local web server for one or more piece folders,
// serving the editor (/piece/NAME/), the press dashboard
// (/piece/NAME/press) and their JSON API (/api/..., docs/studio.md).
// Loopback only unless allow_remote is set; then every API request must
// carry the token.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace anamorph::studio {

struct StudioOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;                  // 0: a free port (see StudioServer::port)
  bool allow_remote = false;        // required for a bind address outside loopback
  std::string token;                // with allow_remote: required on every API request; empty = a random one
  long max_upload_bytes = 64L << 20;
  int preview_size = 256;
  std::filesystem::path web_dir;    // the built front-end; empty = the build's
  bool press_simulator = false;     // the press dashboard drives an in-process simulator
  double press_time_scale = 1.0;    // simulator seconds per second
  double press_watchdog_ms = 300.0; // the simulated PLC's watchdog timeout
  int threads = 16;                 // request threads (SSE streams hold one each)
  void Check() const;
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackAddress(const std::string& address);

// A random 32-hex-digit token.
std::string RandomToken();

class StudioServer {
 public:
  // Opens every piece (throws anamorph::Error on a bad piece or option).
  StudioServer(const std::vector<std::filesystem::path>& pieces, const StudioOptions& options);
  ~StudioServer();
  StudioServer(const StudioServer&) = delete;
  StudioServer& operator=(const StudioServer&) = delete;

  // Binds and starts serving on a thread; throws anamorph::Error when the
  // address cannot be bound.
  void Start();
  // Stops serving and ends the background work (a press run is stopped and vented).
  void Stop();
  int port() const;
  std::string url() const;  // http://HOST:PORT/ (with ?token=... when one is required)
  const std::string& token() const;
  std::vector<std::string> piece_names() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anamorph::studio
