#pragma once
// One long task of a piece (optimise, export, a press run) on its own
// thread: one at a time, with progress lines, a cancel request and a status
// the page polls.
#include <atomic>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace anamorph::studio {

class BackgroundJob {
 public:
  using Progress = std::function<void(const std::string& line)>;
  using Cancelled = std::function<bool()>;
  // Returns the result as JSON text; throws to fail.
  using Work = std::function<std::string(const Progress& progress, const Cancelled& cancelled)>;

  explicit BackgroundJob(std::string what) : what_(std::move(what)) {}
  ~BackgroundJob();
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;

  // Throws RequestError(409) while a run is going on.
  void Start(Work work);
  // Asks the running work to stop (it polls `cancelled`); no-op when idle.
  void Cancel();
  // Blocks until the current run (if any) has ended.
  void Wait();
  bool running() const;
  // {"what", "state": idle|running|done|failed|cancelled, "runs", "progress": [last lines],
  //  "lines": count, "result": JSON or null, "error": message}
  std::string StatusJson() const;

 private:
  std::string what_;
  mutable std::mutex mutex_;
  std::string state_ = "idle";
  std::deque<std::string> progress_;
  long lines_ = 0;
  int runs_ = 0;
  std::string result_, error_;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

}  // namespace anamorph::studio
