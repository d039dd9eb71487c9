#include "anamorph/studio/background_job.h"

#include <nlohmann/json.hpp>

#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

constexpr size_t kKeptLines = 200;  // enough for a progress plot, bounded for a long run

}  // namespace

BackgroundJob::~BackgroundJob() {
  Cancel();
  Wait();
}

void BackgroundJob::Start(Work work) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (state_ == "running") throw RequestError(409, what_ + " is already running; wait for it or cancel it first");
  if (thread_.joinable()) thread_.join();  // the previous run has ended (state is not running)
  state_ = "running";
  progress_.clear();
  lines_ = 0;
  ++runs_;
  result_.clear();
  error_.clear();
  cancel_ = false;
  thread_ = std::thread([this, work = std::move(work)] {
    const Progress progress = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex_);
      progress_.push_back(line);
      ++lines_;
      if (progress_.size() > kKeptLines) progress_.pop_front();
    };
    const Cancelled cancelled = [this] { return cancel_.load(); };
    std::string result, error;
    bool ok = false;
    try {
      result = work(progress, cancelled);
      ok = true;
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = result;
    error_ = error;
    state_ = ok ? "done" : cancel_ ? "cancelled" : "failed";
  });
}

void BackgroundJob::Cancel() { cancel_ = true; }

void BackgroundJob::Wait() {
  std::thread finished;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished = std::move(thread_);
  }
  if (finished.joinable()) finished.join();
}

bool BackgroundJob::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_ == "running";
}

std::string BackgroundJob::StatusJson() const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json progress = nlohmann::json::array();
  for (const std::string& line : progress_) {
    // Optimise reports JSON objects; fab and the press plain text.
    nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    progress.push_back(j.is_discarded() || !j.is_object() ? nlohmann::json(line) : j);
  }
  nlohmann::json result = result_.empty() ? nlohmann::json() : nlohmann::json::parse(result_, nullptr, false);
  if (result.is_discarded()) result = result_;
  return nlohmann::json{{"what", what_}, {"state", state_}, {"runs", runs_}, {"progress", progress},
                        {"lines", lines_}, {"result", result}, {"error", error_}}
      .dump();
}

}  // namespace anamorph::studio
