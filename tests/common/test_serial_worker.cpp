// The worker that lets the VIO compute beside the simulation: jobs in submission order, one
// at a time, results and exceptions through futures, on its thread or inline alike. Part of
// the ThreadSanitizer suite (make test-tsan).

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <vector>

#include "common/serial_worker.hpp"

namespace quadtrack::common {
namespace {

// Every job appends to a vector no one else touches until the last future is ready: in
// order, and (under ThreadSanitizer) without a race.
void expectJobsRunInOrder(bool threaded) {
  constexpr int kJobs = 2000;
  std::vector<int> order;
  std::vector<std::future<int>> results;
  {
    SerialWorker worker(threaded);
    EXPECT_EQ(worker.threaded(), threaded);
    for (int k = 0; k < kJobs; ++k) {
      results.push_back(worker.submit([&order, k] {
        order.push_back(k);
        return 2 * k;
      }));
    }
    for (int k = 0; k < kJobs; ++k) ASSERT_EQ(results[k].get(), 2 * k);
  }
  ASSERT_EQ(order.size(), static_cast<std::size_t>(kJobs));
  for (int k = 0; k < kJobs; ++k) ASSERT_EQ(order[k], k);
}

TEST(SerialWorker, RunsJobsInSubmissionOrderOnItsThread) { expectJobsRunInOrder(true); }

TEST(SerialWorker, RunsJobsInSubmissionOrderInline) { expectJobsRunInOrder(false); }

TEST(SerialWorker, InlineJobsAreDoneWhenSubmitReturns) {
  SerialWorker worker(false);
  std::future<int> result = worker.submit([] { return 7; });
  EXPECT_EQ(result.wait_for(std::chrono::seconds(0)), std::future_status::ready);
  EXPECT_EQ(result.get(), 7);
}

TEST(SerialWorker, AnExceptionReachesTheFutureAndTheNextJobsStillRun) {
  for (const bool threaded : {true, false}) {
    SerialWorker worker(threaded);
    std::future<int> failing = worker.submit([]() -> int { throw std::runtime_error("no pair"); });
    std::future<int> next = worker.submit([] { return 3; });
    EXPECT_THROW(failing.get(), std::runtime_error);
    EXPECT_EQ(next.get(), 3);
  }
}

// Destroying the worker with jobs queued returns; each job either ran or was dropped, and a
// dropped job's future says so instead of blocking forever.
TEST(SerialWorker, DestructionWithQueuedJobsNeitherHangsNorLosesTrack) {
  std::vector<std::future<int>> results;
  {
    SerialWorker worker(true);
    for (int k = 0; k < 100; ++k) {
      results.push_back(worker.submit([k] {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        return k;
      }));
    }
  }
  int ran = 0;
  for (std::future<int>& result : results) {
    ASSERT_EQ(result.wait_for(std::chrono::seconds(0)), std::future_status::ready);
    try {
      result.get();
      ++ran;
    } catch (const std::future_error& error) {
      EXPECT_EQ(error.code(), std::future_errc::broken_promise);
    }
  }
  EXPECT_LE(ran, 100);
}

}  // namespace
}  // namespace quadtrack::common
