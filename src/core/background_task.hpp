#pragma once
// One piece of work at a time on a second thread that lives as long as the object, so that a loop
// can overlap it with its own work: run() hands the work over (after the previous piece has
// finished), wait() blocks until it is done and rethrows what it threw. The destructor waits too,
// so that work never outlives what it refers to when the owner unwinds.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace bedmix {

/// `work` wrapped to run the OpenMP loops inside it (a tracer advance, a mixing analysis) on the
/// thread that runs it alone: a team of its own would spin on the core the solver's thread needs.
/// (bench/results/tfm.md has the paper bed's wall times both ways.) Header-only, so that `_OPENMP`
/// is that of the component that includes it.
template <class Work>
std::function<void()> on_this_thread_only(Work work) {
  return [work = std::move(work)]() mutable {
#ifdef _OPENMP
    omp_set_num_threads(1);  // this thread's own setting (an OpenMP ICV per thread)
#endif
    work();
  };
}

class BackgroundTask {
 public:
  BackgroundTask() : worker_([this] { loop(); }) {}
  BackgroundTask(const BackgroundTask&) = delete;
  BackgroundTask& operator=(const BackgroundTask&) = delete;
  ~BackgroundTask() {
    {
      std::unique_lock lock(mutex_);
      done_.wait(lock, [this] { return !work_; });
      quit_ = true;
    }
    ready_.notify_one();
    worker_.join();
  }

  /// Starts `work` on the worker thread, after the previous work has finished (whose exception,
  /// if any, is thrown here instead).
  void run(std::function<void()> work) {
    wait();
    {
      std::lock_guard lock(mutex_);
      work_ = std::move(work);
    }
    ready_.notify_one();
  }

  /// Blocks until the work handed over last has finished; rethrows its exception.
  void wait() {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return !work_; });
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (true) {
      ready_.wait(lock, [this] { return work_ || quit_; });
      if (quit_ && !work_) return;
      lock.unlock();
      std::exception_ptr error;
      try {
        work_();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      error_ = error;
      work_ = nullptr;
      done_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable ready_, done_;
  std::function<void()> work_;  // non-empty while handed over and not yet finished
  std::exception_ptr error_;
  bool quit_ = false;
  std::thread worker_;  // last: starts after the members it uses exist
};

}  // namespace bedmix
