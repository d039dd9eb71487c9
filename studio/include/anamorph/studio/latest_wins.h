#pragma once
// Latest-wins work queue for slider bursts: at most one request computes and
// at most one waits; a new request replaces the waiting one, so stale work
// is never queued. Everyone waiting for a replaced request gets the result
// of the request that replaced it (its ticket says which).
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace anamorph::studio {

template <class Request, class Result>
class LatestWins {
 public:
  using Compute = std::function<Result(const Request&)>;

  struct Done {
    long ticket = 0;                       // the request this result is for (>= the one waited for)
    std::shared_ptr<const Result> result;  // null when the computation threw (see error) or on shutdown
    std::exception_ptr error;
  };

  explicit LatestWins(Compute compute) : compute_(std::move(compute)), worker_([this] { Loop(); }) {}
  ~LatestWins() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    finished_.notify_all();
    worker_.join();
  }
  LatestWins(const LatestWins&) = delete;
  LatestWins& operator=(const LatestWins&) = delete;

  // Queues `request` in place of any request not yet started; returns its ticket.
  long Submit(Request request) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) ++replaced_;
    pending_ = std::move(request);
    pending_ticket_ = ++submitted_;
    wake_.notify_one();
    return pending_ticket_;
  }

  // Blocks until the result of `ticket` or of a later request is ready.
  Done WaitFor(long ticket) {
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [&] { return last_.ticket >= ticket || stopping_; });
    return last_;
  }

  Done Latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }
  long computed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return computed_;
  }
  long replaced() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return replaced_;
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return pending_.has_value() || stopping_; });
      if (stopping_) return;
      Request request = std::move(*pending_);
      const long ticket = pending_ticket_;
      pending_.reset();
      lock.unlock();
      Done done;
      done.ticket = ticket;
      try {
        done.result = std::make_shared<const Result>(compute_(request));
      } catch (...) {
        done.error = std::current_exception();
      }
      lock.lock();
      last_ = std::move(done);
      ++computed_;
      finished_.notify_all();
    }
  }

  Compute compute_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::optional<Request> pending_;
  long pending_ticket_ = 0, submitted_ = 0, computed_ = 0, replaced_ = 0;
  Done last_;
  bool stopping_ = false;
  std::thread worker_;  // last: starts once everything above exists
};

}  // namespace anamorph::studio
