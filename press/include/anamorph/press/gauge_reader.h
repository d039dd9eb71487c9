#pragma once
// Dome-height gauge on a serial port (libserial): a laser displacement sensor
// or digital indicator that streams ASCII lines, or answers a query. Lines are
// parsed with a configurable regular expression (first capture group) and
// scale. A reader thread waits on the port and stamps every line with the
// time it was read there, so a sample's time does not depend on when the
// control loop gets round to it (a loaded machine delays the loop, not the
// sample). Never throws after construction; unplugging is reported as a status.
#include <atomic>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "anamorph/press/io_status.h"
#include "anamorph/press/press_config.h"

namespace LibSerial { class SerialPort; }

namespace anamorph::press {

struct GaugeSample {
  double height_mm = 0.0;
  double t_s = 0.0;  // when the line was read at the port (the hardware's clock)
  long sequence = 0;
  // The earliest the line can have been sent: the port's read before the one
  // that brought its first byte. One gauge period before t_s in a steady
  // stream; after the reader stalled, the whole stall before it.
  double t_earliest_s = 0.0;
};

// Parses one line; nullopt when the expression does not match or the number is bad.
std::optional<double> ParseGaugeLine(const std::string& line, const std::regex& expression, double scale, double offset_mm);

class GaugeReader {
 public:
  // Samples are stamped with `clock` (seconds; default: a steady clock from
  // construction). Throws anamorph::Error for a bad regular expression.
  explicit GaugeReader(const GaugeOptions& options, std::function<double()> clock = {});
  ~GaugeReader();
  GaugeReader(const GaugeReader&) = delete;
  GaugeReader& operator=(const GaugeReader&) = delete;

  // Opens the port and starts the reader thread.
  IoStatus Open();
  // Never blocks: the reader thread's status (an error once the device is
  // gone); in poll mode sends the query when no reply is pending.
  IoStatus Poll(double now_s);
  // The samples read since the last call, oldest first (at most kMaxQueued).
  std::vector<GaugeSample> TakeSamples();
  std::optional<GaugeSample> latest() const;
  long lines_ok() const { return lines_ok_; }
  long lines_bad() const { return lines_bad_; }
  void Close();

  static constexpr size_t kMaxQueued = 512;  // 5 s of a 100 Hz gauge nobody takes from

 private:
  void ReadLoop();
  void Fail(const std::string& message);  // the device is gone (reader thread)

  GaugeOptions options_;
  std::regex expression_;
  std::function<double()> clock_;
  LibSerial::SerialPort* port_ = nullptr;
  int fd_ = -1;
  int wake_[2] = {-1, -1};  // a pipe that ends the reader thread's wait
  std::thread reader_;
  std::atomic<bool> broken_{false};
  std::atomic<long> lines_ok_{0}, lines_bad_{0};

  mutable std::mutex mutex_;  // guards what the reader thread shares below
  std::string failure_;
  std::deque<GaugeSample> queued_;
  std::optional<GaugeSample> latest_;
  long sequence_ = 0;
  bool reply_pending_ = false;
  double query_sent_s_ = -1.0;
};

}  // namespace anamorph::press
