#include "anamorph/press/gauge_reader.h"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <libserial/SerialPort.h>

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

GaugeReader::GaugeReader(const GaugeOptions& options) : options_(options) {
  try {
    expression_ = std::regex(options_.regex, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    throw Error("gauge.regex = \"" + options_.regex + "\": not a valid regular expression (" + e.what() + ")");
  }
  if (expression_.mark_count() < 1)
    throw Error("gauge.regex = \"" + options_.regex + "\": needs a capture group around the number, e.g. ([-+0-9.]+)");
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
  port_ = port;
  broken_ = false;
  buffer_.clear();
  query_sent_s_ = -1.0;
  return IoStatus::Ok();
}

void GaugeReader::Close() {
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
  } else if (fd_ >= 0) {
    ::close(fd_);
  }
  port_ = nullptr;
  fd_ = -1;
}

IoStatus GaugeReader::Poll(double now_s) {
  if (!port_ || fd_ < 0 || broken_) return {IoError::kUnplugged, "gauge " + options_.device + " is not open"};
  if (options_.mode == "poll" && (query_sent_s_ < 0.0 || now_s - query_sent_s_ > 0.2)) {
    const ssize_t w = ::write(fd_, options_.query.data(), options_.query.size());
    if (w < 0 && errno != EAGAIN) {
      broken_ = true;
      return {IoError::kUnplugged, "gauge " + options_.device + " write failed: " + std::strerror(errno)};
    }
    query_sent_s_ = now_s;
  }
  for (int round = 0; round < 16; ++round) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 0);
    if (r < 0) {
      if (errno == EINTR) continue;
      broken_ = true;
      return {IoError::kUnplugged, std::string("gauge poll failed: ") + std::strerror(errno)};
    }
    if (r == 0) break;
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
      if (!(p.revents & POLLIN)) {
        broken_ = true;
        return {IoError::kUnplugged, "gauge " + options_.device + " unplugged (hang-up on the serial line)"};
      }
    }
    char chunk[512];
    const ssize_t n = ::read(fd_, chunk, sizeof(chunk));
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) break;
      broken_ = true;
      return {IoError::kUnplugged, "gauge " + options_.device + " unplugged: " + std::strerror(errno)};
    }
    if (n == 0) {
      broken_ = true;
      return {IoError::kUnplugged, "gauge " + options_.device + " unplugged (end of file)"};
    }
    buffer_.append(chunk, static_cast<size_t>(n));
    if (buffer_.size() > 8192) buffer_.erase(0, buffer_.size() - 4096);  // garbage without newlines
  }
  size_t pos;
  while ((pos = buffer_.find_first_of("\r\n")) != std::string::npos) {
    const std::string line = buffer_.substr(0, pos);
    buffer_.erase(0, pos + 1);
    if (line.empty()) continue;
    auto v = ParseGaugeLine(line, expression_, options_.scale, options_.offset_mm);
    if (v) {
      latest_ = GaugeSample{*v, now_s, ++sequence_};
      ++lines_ok_;
      query_sent_s_ = -1.0;
    } else {
      ++lines_bad_;
    }
  }
  return IoStatus::Ok();
}

}  // namespace anamorph::press
