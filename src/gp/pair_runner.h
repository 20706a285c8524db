// src/gp/pair_runner.h — runs two independent jobs at once: the caller's thread runs the
// first while one persistent helper thread runs the second, and run() returns when both are
// done. The helper blocks on a condition variable between calls (no spinning), so an
// objective evaluated thousands of times pays one wake-up per evaluation and nothing while the
// machine is busy with other work — where a spinning OpenMP barrier would burn the other core.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace priortrack::gp::detail {

class PairRunner {
 public:
  PairRunner() : helper_([this] { loop(); }) {}
  ~PairRunner() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    helper_.join();
  }
  PairRunner(const PairRunner&) = delete;
  PairRunner& operator=(const PairRunner&) = delete;

  /// first() here, second() on the helper; rethrows the helper's exception, if any.
  void run(const std::function<void()>& first, const std::function<void()>& second) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &second;
      error_ = nullptr;
    }
    wake_.notify_one();
    std::exception_ptr mine;
    try {
      first();
    } catch (...) {
      mine = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return job_ == nullptr; });
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return stop_ || job_ != nullptr; });
      if (stop_) return;
      const std::function<void()>* job = job_;
      lock.unlock();
      std::exception_ptr error;
      try {
        (*job)();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      error_ = error;
      job_ = nullptr;
      done_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void()>* job_ = nullptr;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread helper_;
};

}  // namespace priortrack::gp::detail
