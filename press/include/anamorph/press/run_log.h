#pragma once
// Run log: a CSV written as the run goes, one row per loop, after '#' header
// lines that record the configuration, material, die and sheet. The control
// loop only queues rows; a writer thread writes and flushes them every 50 ms
// and fsyncs every fsync_interval_s (0.5 s), so a power cut or kill -9 loses
// at most the last second, and a slow disk (an fsync or a throttled write can
// take 100 ms) never stalls the loop. ReadRunLog tolerates a torn last line.
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>
#include <map>
#include <string>
#include <vector>

namespace anamorph::press {

struct LogRow {
  double t_s = 0.0;           // monotonic seconds since the start of the run
  std::string utc;            // ISO-8601 UTC with milliseconds
  std::string state;
  double pressure_bar = 0.0;
  double height_mm = 0.0;
  double volume_l = 0.0;      // totaliser (or integrated pump feedback)
  double pump_command_l_min = 0.0;
  double pump_feedback_l_min = 0.0;
  int vent_command = 0;
  int vent_feedback = 0;
  int inlet_command = 0;
  double model_pressure_bar = 0.0;  // bulge-model pressure at the measured height
  double goal_mm = 0.0;             // current loaded-height goal
  std::string fault;                // fault code on the row where it was raised
};

const std::vector<std::string>& LogColumns();

class RunLog {
 public:
  RunLog() = default;
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;
  // Creates (truncates) the file and writes the header; throws anamorph::Error.
  void Open(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::string>>& header,
            double fsync_interval_s = 0.5);
  // Never throws: an I/O failure is counted and reported by failed().
  void Append(const LogRow& row);
  // A "# key: value" line among the rows, for figures known only during the
  // run (the identified plant); ReadRunLog gathers it into the header.
  void AppendHeader(const std::string& key, const std::string& value);
  void Sync();
  void Close();
  bool failed() const { return failures_ > 0; }

 private:
  void WriterLoop();
  void Drain();

  std::FILE* file_ = nullptr;
  int fd_ = -1;
  double fsync_interval_s_ = 0.5;
  std::atomic<long> failures_{0};
  std::mutex mutex_;  // guards queue_ and closing_
  std::condition_variable wake_;
  std::string queue_;
  bool closing_ = false;
  std::thread writer_;
};

struct RunLogData {
  std::map<std::string, std::string> header;  // "# key: value" lines
  std::vector<LogRow> rows;
  bool torn_tail = false;  // the last line was incomplete and skipped
};
// Throws anamorph::Error naming the file and line for anything but a torn last line.
RunLogData ReadRunLog(const std::filesystem::path& path);

// Current UTC time as ISO-8601 with milliseconds.
std::string UtcNow();

}  // namespace anamorph::press
