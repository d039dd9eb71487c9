#include "anamorph/press/gauge_reader.h"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <libserial/SerialPort.h>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

#include "anamorph/mesh/error.h"

namespace anamorph::press {

std::optional<double> ParseGaugeLine(const std::string& line, const std::regex& expression, double scale, double offset_mm) {
  std::smatch m;
  if (!std::regex_search(line, m, expression) || m.size() < 2) return std::nullopt;
  try {
    size_t used = 0;
    const std::string text = m[1].str();
    const double v = std::stod(text, &used);
    if (used == 0 || !std::isfinite(v)) return std::nullopt;
    return v * scale + offset_mm;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

GaugeReader::GaugeReader(const GaugeOptions& options, std::function<double()> clock)
    : options_(options), clock_(std::move(clock)) {
  try {
    expression_ = std::regex(options_.regex, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw Error("gauge.regex = \"" + options_.regex + "\": not a valid regular expression (" + e.what() + ")");
  }
  if (expression_.mark_count() < 1)
    throw Error("gauge.regex = \"" + options_.regex + "\": needs a capture group around the number, e.g. ([-+0-9.]+)");
  if (!clock_) {
    const auto t0 = std::chrono::steady_clock::now();
    clock_ = [t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  }
}

GaugeReader::~GaugeReader() { Close(); }

namespace {
LibSerial::BaudRate ToBaud(int baud) {
  using B = LibSerial::BaudRate;
  switch (baud) {
    case 9600: return B::BAUD_9600;
    case 19200: return B::BAUD_19200;
    case 38400: return B::BAUD_38400;
    case 57600: return B::BAUD_57600;
    case 230400: return B::BAUD_230400;
    case 460800: return B::BAUD_460800;
    case 921600: return B::BAUD_921600;
    default: return B::BAUD_115200;
  }
}
}  // namespace

IoStatus GaugeReader::Open() {
  Close();
  auto* port = new LibSerial::SerialPort();
  try {
    port->Open(options_.device, std::ios_base::in | std::ios_base::out);
    port->SetBaudRate(ToBaud(options_.baud));
    port->SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
    port->SetParity(LibSerial::Parity::PARITY_NONE);
    port->SetStopBits(LibSerial::StopBits::STOP_BITS_1);
    port->SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
    port->FlushInputBuffer();
    fd_ = port->GetFileDescriptor();
  } catch (const std::exception& e) {
    // The port object may be half open; a throwing Close() inside its
    // noexcept destructor would end the process, so it is left to the OS.
    try { if (port->IsOpen()) port->Close(); delete port; } catch (...) {}
    return {IoError::kConnection, "cannot open gauge " + options_.device + ": " + e.what()};
  }
  if (::pipe(wake_) != 0) {
    const std::string why = std::strerror(errno);
    try { port->Close(); delete port; } catch (...) {}
    fd_ = -1;
    return {IoError::kConnection, "gauge " + options_.device + ": cannot create the reader's pipe: " + why};
  }
  port_ = port;
  broken_ = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    failure_.clear();
    queued_.clear();
    reply_pending_ = false;
    query_sent_s_ = -1.0;
  }
  reader_ = std::thread([this] { ReadLoop(); });
  return IoStatus::Ok();
}

void GaugeReader::Close() {
  if (reader_.joinable()) {
    const char wake = 1;
    const ssize_t w = ::write(wake_[1], &wake, 1);
    (void)w;  // the pipe is empty and ours: the write cannot block or fail
    reader_.join();
  }
  for (int& fd : wake_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  if (!port_) return;
  bool closed = false;
  if (!broken_) {
    try {
      port_->Close();
      closed = true;
    } catch (...) {
    }
  }
  // libserial's Close() throws once the peer is gone and its destructor is
  // noexcept: a port that could not be closed cleanly is released with a raw
  // close of the descriptor and the object is intentionally not destroyed.
  if (closed) {
    delete port_;
  } else {
    if (fd_ >= 0) ::close(fd_);
#if defined(__SANITIZE_ADDRESS__)
    __lsan_ignore_object(port_);  // the deliberate leak above (~100 bytes per unplug), not a finding
#endif
  }
  port_ = nullptr;
  fd_ = -1;
}

void GaugeReader::Fail(const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (failure_.empty()) failure_ = message;
  broken_ = true;
}

// Waits on the port (and the wake pipe), stamps each chunk when read()
// returns it, and parses the complete lines. A chunk usually completes one
// line, stamped with the chunk's time. Several lines arrive together when
// the machine or the port delivered late (a loaded kernel's tty buffer, a
// USB adapter's latency timer): they were sent since the previous chunk, so
// they are spread evenly over that time, the last one at the chunk's time,
// rather than given one time between them (a burst of heights at one instant
// is an infinite rise to a rate estimate). Each line also keeps the earliest
// it can have been sent: the read before the one that brought its first
// byte (after a stall of this thread, the whole stall before its stamp).
void GaugeReader::ReadLoop() {
  std::string buffer;
  double t_previous = clock_();
  double partial_sent_after = t_previous;  // for the unfinished line in `buffer`
  struct Line {
    double height_mm, sent_after_s;
  };
  std::vector<Line> lines;
  while (true) {
    pollfd p[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    const int r = ::poll(p, 2, -1);
    if (r < 0) {
      if (errno == EINTR) continue;
      return Fail(std::string("gauge poll failed: ") + std::strerror(errno));
    }
    if (p[1].revents) return;  // Close()
    if ((p[0].revents & (POLLHUP | POLLERR | POLLNVAL)) && !(p[0].revents & POLLIN))
      return Fail("gauge " + options_.device + " unplugged (hang-up on the serial line)");
    if (!(p[0].revents & POLLIN)) continue;
    char chunk[512];
    const ssize_t n = ::read(fd_, chunk, sizeof(chunk));
    const double t = clock_();
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      return Fail("gauge " + options_.device + " unplugged: " + std::strerror(errno));
    }
    if (n == 0) return Fail("gauge " + options_.device + " unplugged (end of file)");
    // The next line to end began in an earlier chunk only if one was unfinished.
    double sent_after = buffer.empty() ? t_previous : partial_sent_after;
    buffer.append(chunk, static_cast<size_t>(n));
    if (buffer.size() > 8192) buffer.erase(0, buffer.size() - 4096);  // garbage without newlines
    lines.clear();
    size_t pos;
    while ((pos = buffer.find_first_of("\r\n")) != std::string::npos) {
      const std::string line = buffer.substr(0, pos);
      buffer.erase(0, pos + 1);
      const double line_sent_after = sent_after;
      sent_after = t_previous;  // every later line began in this chunk
      if (line.empty()) continue;
      const auto v = ParseGaugeLine(line, expression_, options_.scale, options_.offset_mm);
      if (v) lines.push_back({*v, line_sent_after});
      else ++lines_bad_;
    }
    partial_sent_after = buffer.empty() ? t : sent_after;
    const double gap = std::max(0.0, t - t_previous);
    t_previous = t;
    if (lines.empty()) continue;
    std::lock_guard<std::mutex> lock(mutex_);
    const double slot = gap / static_cast<double>(lines.size());
    for (size_t i = 0; i < lines.size(); ++i) {
      const double back = slot * static_cast<double>(lines.size() - 1 - i);
      latest_ = GaugeSample{lines[i].height_mm, t - back, ++sequence_, lines[i].sent_after_s};
      queued_.push_back(*latest_);
      if (queued_.size() > kMaxQueued) queued_.pop_front();
      ++lines_ok_;
    }
    reply_pending_ = false;
  }
}

IoStatus GaugeReader::Poll(double now_s) {
  if (!port_ || fd_ < 0) return {IoError::kUnplugged, "gauge " + options_.device + " is not open"};
  std::lock_guard<std::mutex> lock(mutex_);
  if (broken_) return {IoError::kUnplugged, failure_};
  if (options_.mode == "poll" && (!reply_pending_ || now_s - query_sent_s_ > 0.2)) {
    const ssize_t w = ::write(fd_, options_.query.data(), options_.query.size());
    if (w < 0 && errno != EAGAIN) {
      failure_ = "gauge " + options_.device + " write failed: " + std::strerror(errno);
      broken_ = true;
      return {IoError::kUnplugged, failure_};
    }
    reply_pending_ = true;
    query_sent_s_ = now_s;
  }
  return IoStatus::Ok();
}

std::vector<GaugeSample> GaugeReader::TakeSamples() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<GaugeSample> out(queued_.begin(), queued_.end());
  queued_.clear();
  return out;
}

std::optional<GaugeSample> GaugeReader::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

}  // namespace anamorph::press
