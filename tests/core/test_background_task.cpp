// BackgroundTask's promises: the work runs on another thread, wait() returns after it has finished,
// run() hands over the next piece only after the previous one, an exception thrown by the work
// reaches the owner at the next wait() or run() (once), and the destructor waits for the work.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/background_task.hpp"

namespace bedmix {
namespace {

using namespace std::chrono_literals;

TEST(BackgroundTask, RunsEachPieceOnAnotherThreadInOrder) {
  BackgroundTask task;
  std::vector<int> order;
  std::thread::id worker;
  for (int k = 0; k < 5; ++k)
    task.run([&, k] {
      std::this_thread::sleep_for(2ms);  // a slow piece: the next run() must wait for it
      order.push_back(k);
      worker = std::this_thread::get_id();
    });
  task.wait();
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_NE(worker, std::this_thread::get_id());
}

TEST(BackgroundTask, WaitReturnsOnlyAfterTheWorkHasFinished) {
  BackgroundTask task;
  std::atomic<bool> finished = false;
  task.run([&] {
    std::this_thread::sleep_for(20ms);
    finished = true;
  });
  task.wait();
  EXPECT_TRUE(finished);
  task.wait();  // nothing handed over: returns at once
}

TEST(BackgroundTask, TheWorksExceptionReachesTheOwnerOnce) {
  BackgroundTask task;
  task.run([] { throw std::runtime_error("tracer left the domain"); });
  EXPECT_THROW(
      {
        try {
          task.wait();
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "tracer left the domain");
          throw;
        }
      },
      std::runtime_error);
  EXPECT_NO_THROW(task.wait());
  // thrown by the next run() when nobody waited in between; that run's work is not started
  task.run([] { throw std::runtime_error("first"); });
  bool second_ran = false;
  EXPECT_THROW(task.run([&] { second_ran = true; }), std::runtime_error);
  task.wait();
  EXPECT_FALSE(second_ran);
}

TEST(BackgroundTask, TheDestructorWaitsForTheWork) {
  std::atomic<bool> finished = false;
  {
    BackgroundTask task;
    task.run([&] {
      std::this_thread::sleep_for(20ms);
      finished = true;
    });
  }
  EXPECT_TRUE(finished);
}

}  // namespace
}  // namespace bedmix
