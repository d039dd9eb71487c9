#include "anamorph/press/run_log.h"

#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <ctime>
#include <sstream>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"

namespace anamorph::press {

const std::vector<std::string>& LogColumns() {
  static const std::vector<std::string> c = {"t_s", "utc", "state", "pressure_bar", "height_mm", "volume_l",
                                             "pump_command_l_min", "pump_feedback_l_min", "vent_command",
                                             "vent_feedback", "inlet_command", "model_pressure_bar", "goal_mm", "fault"};
  return c;
}

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

RunLog::~RunLog() { Close(); }

void RunLog::Open(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::string>>& header,
                  double fsync_interval_s) {
  Close();
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw Error("run log " + path.string() + ": cannot be created (check the --out folder)");
  fsync_interval_s_ = fsync_interval_s;
  std::fprintf(file_, "# anamorph press run log v1\n");
  for (const auto& [k, v] : header) {
    std::string one = v;
    for (char& c : one) if (c == '\n' || c == '\r') c = ' ';
    std::fprintf(file_, "# %s: %s\n", k.c_str(), one.c_str());
  }
  std::string cols;
  for (const auto& c : LogColumns()) cols += (cols.empty() ? "" : ",") + c;
  std::fprintf(file_, "%s\n", cols.c_str());
  std::fflush(file_);
  fd_ = fileno(file_);
  ::fsync(fd_);
  closing_ = false;
  queue_.clear();
  writer_ = std::thread([this] { WriterLoop(); });
}

void RunLog::Drain() {
  std::string chunk;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    chunk.swap(queue_);
  }
  if (chunk.empty()) return;
  if (std::fwrite(chunk.data(), 1, chunk.size(), file_) != chunk.size() || std::fflush(file_) != 0) ++failures_;
}

void RunLog::WriterLoop() {
  auto last_sync = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!closing_) {
    wake_.wait_for(lock, std::chrono::milliseconds(50));
    lock.unlock();
    Drain();
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_sync).count() >= fsync_interval_s_) {
      if (::fsync(fd_) != 0) ++failures_;
      last_sync = now;
    }
    lock.lock();
  }
}

void RunLog::Append(const LogRow& r) {
  if (!file_) return;
  char line[512];
  const int n = std::snprintf(line, sizeof(line), "%.4f,%s,%s,%.5f,%.4f,%.5f,%.3f,%.3f,%d,%d,%d,%.5f,%.4f,%s\n", r.t_s,
                              r.utc.c_str(), r.state.c_str(), r.pressure_bar, r.height_mm, r.volume_l, r.pump_command_l_min,
                              r.pump_feedback_l_min, r.vent_command, r.vent_feedback, r.inlet_command, r.model_pressure_bar,
                              r.goal_mm, r.fault.c_str());
  if (n <= 0 || n >= static_cast<int>(sizeof(line))) {
    ++failures_;
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.append(line, static_cast<size_t>(n));
}

void RunLog::AppendHeader(const std::string& key, const std::string& value) {
  if (!file_) return;
  std::string one = value;
  for (char& c : one) if (c == '\n' || c == '\r') c = ' ';
  std::lock_guard<std::mutex> lock(mutex_);
  queue_ += "# " + key + ": " + one + "\n";
}

void RunLog::Sync() {
  if (!file_) return;
  Drain();
  ::fsync(fileno(file_));
}

void RunLog::Close() {
  if (!file_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  wake_.notify_all();
  if (writer_.joinable()) writer_.join();
  Sync();
  std::fclose(file_);
  file_ = nullptr;
}

RunLogData ReadRunLog(const std::filesystem::path& path) {
  const std::string text = ReadFileBytes(path, "run log " + path.string());
  RunLogData data;
  size_t pos = 0;
  int line_no = 0;
  bool have_columns = false;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    const bool complete = nl != std::string::npos;
    std::string line = text.substr(pos, complete ? nl - pos : std::string::npos);
    pos = complete ? nl + 1 : text.size();
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto colon = line.find(": ");
      if (colon != std::string::npos) data.header[line.substr(2, colon - 2)] = line.substr(colon + 2);
      continue;
    }
    if (!have_columns) {
      if (line.rfind("t_s,", 0) != 0) throw Error("run log " + path.string() + ":" + std::to_string(line_no) + ": expected the column header");
      have_columns = true;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    const bool ok_count = f.size() == LogColumns().size();
    LogRow r;
    bool ok = ok_count;
    if (ok) {
      try {
        r.t_s = std::stod(f[0]);
        r.utc = f[1];
        r.state = f[2];
        r.pressure_bar = std::stod(f[3]);
        r.height_mm = std::stod(f[4]);
        r.volume_l = std::stod(f[5]);
        r.pump_command_l_min = std::stod(f[6]);
        r.pump_feedback_l_min = std::stod(f[7]);
        r.vent_command = std::stoi(f[8]);
        r.vent_feedback = std::stoi(f[9]);
        r.inlet_command = std::stoi(f[10]);
        r.model_pressure_bar = std::stod(f[11]);
        r.goal_mm = std::stod(f[12]);
        r.fault = f[13];
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok) {
      if (!complete) {
        data.torn_tail = true;
        break;
      }
      throw Error("run log " + path.string() + ":" + std::to_string(line_no) + ": malformed row");
    }
    if (!complete) data.torn_tail = true;  // parsed, but may be cut short: keep it out
    else data.rows.push_back(r);
  }
  if (!have_columns) throw Error("run log " + path.string() + ": no column header (not a press run log?)");
  return data;
}

}  // namespace anamorph::press
