#pragma once
// A queue of jobs run one at a time, in the order they were submitted, on a thread of its
// own, or at once on the caller's thread: what lets an estimator compute beside the
// simulation without either seeing the other's state. Results come back through futures;
// nothing else is shared, so a job must only touch what no other job or the caller touches
// until its future is ready.

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>

namespace quadtrack::common {

/// Runs jobs in submission order, one at a time. Not copyable; destroying it waits for the
/// running job and drops those not started (their futures then report a broken promise).
class SerialWorker {
 public:
  /// threaded: on a thread of its own; otherwise each job runs inside submit().
  explicit SerialWorker(bool threaded);
  ~SerialWorker();
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  /// Queues `job`; its result (or exception) arrives through the future.
  template <typename Job>
  std::future<std::invoke_result_t<Job>> submit(Job job) {
    using Result = std::invoke_result_t<Job>;
    auto task = std::make_shared<std::packaged_task<Result()>>(std::move(job));
    std::future<Result> result = task->get_future();
    enqueue([task] { (*task)(); });
    return result;
  }

  /// Whether the jobs run on a thread of their own.
  bool threaded() const { return thread_.joinable(); }

 private:
  void enqueue(std::function<void()> job);
  void run();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;  ///< last: started after, and joined before, everything above
};

}  // namespace quadtrack::common
