// Two halves of a job at once: the caller runs one, a worker thread kept between calls the other. For the
// shaping's constraint evaluations when nothing else runs beside them (a re-plan's departure): thousands of
// calls of a fraction of a millisecond each, too short to start a thread for each. Private to the planner core.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace quad_grasp_planner {
namespace detail {

class ForkJoin {
 public:
  ForkJoin() : worker_([this] { serve(); }) {}
  ~ForkJoin() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    worker_.join();
  }
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  // half(1) on the worker while half(0) runs here; returns when both have. `half` must not throw.
  void run(const std::function<void(int)>& half) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &half;
      done_ = false;
      posted_.store(true, std::memory_order_release);
    }
    wake_.notify_one();
    half(0);
    // The halves take about as long: the worker's is nearly done, or soon.
    for (int spin = 0; spin < kSpins && !finished_flag_.load(std::memory_order_acquire); ++spin) {
    }
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [this] { return done_; });
    finished_flag_.store(false, std::memory_order_relaxed);
  }

 private:
  void serve() {
    for (;;) {
      // A little spinning first: the next job usually comes within microseconds (the evaluations of an
      // SQP iteration), far sooner than a sleeping thread wakes.
      for (int spin = 0; spin < kSpins && !posted_.load(std::memory_order_acquire); ++spin) {
      }
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return quit_ || job_ != nullptr; });
      if (quit_) return;
      const std::function<void(int)>* job = job_;
      job_ = nullptr;
      posted_.store(false, std::memory_order_relaxed);
      lock.unlock();
      (*job)(1);
      lock.lock();
      done_ = true;
      finished_flag_.store(true, std::memory_order_release);
      finished_.notify_one();
    }
  }
  static constexpr int kSpins = 20000;  // about 20-50 us
  std::atomic<bool> posted_{false}, finished_flag_{false};

  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  const std::function<void(int)>* job_ = nullptr;
  bool done_ = true, quit_ = false;
  std::thread worker_;  // (last: started once the members it uses exist)
};

}  // namespace detail
}  // namespace quad_grasp_planner
