#pragma once
// Dome-height gauge on a serial port (libserial): a laser displacement sensor
// or digital indicator that streams ASCII lines, or answers a query. Lines are
// parsed with a configurable regular expression (first capture group) and
// scale. Never throws after construction; unplugging is reported as a status.
#include <memory>
#include <optional>
#include <regex>
#include <string>

#include "anamorph/press/io_status.h"
#include "anamorph/press/press_config.h"

namespace LibSerial { class SerialPort; }

namespace anamorph::press {

struct GaugeSample {
  double height_mm = 0.0;
  double t_s = 0.0;  // monotonic time of arrival
  long sequence = 0;
};

// Parses one line; nullopt when the expression does not match or the number is bad.
std::optional<double> ParseGaugeLine(const std::string& line, const std::regex& expression, double scale, double offset_mm);

class GaugeReader {
 public:
  // Throws anamorph::Error for a bad regular expression.
  explicit GaugeReader(const GaugeOptions& options);
  ~GaugeReader();
  GaugeReader(const GaugeReader&) = delete;
  GaugeReader& operator=(const GaugeReader&) = delete;

  IoStatus Open();
  // Reads whatever arrived (never blocks); in poll mode sends the query when
  // no reply is pending. Error when the device is gone.
  IoStatus Poll(double now_s);
  const std::optional<GaugeSample>& latest() const { return latest_; }
  long lines_ok() const { return lines_ok_; }
  long lines_bad() const { return lines_bad_; }
  void Close();

 private:
  GaugeOptions options_;
  std::regex expression_;
  LibSerial::SerialPort* port_ = nullptr;
  int fd_ = -1;
  bool broken_ = false;
  std::string buffer_;
  std::optional<GaugeSample> latest_;
  long sequence_ = 0;
  long lines_ok_ = 0;
  long lines_bad_ = 0;
  double query_sent_s_ = -1.0;
};

}  // namespace anamorph::press
