#pragma once
// The worker threads of planTrajectory's candidate scheduler.
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace omniplan {

// Runs the tasks pushed on `threads` worker threads (those pushed to the front first); with 0
// threads, each at once on the calling thread. finish() waits for all of them.
class TaskQueue {
 public:
  explicit TaskQueue(int threads) {
    for (int k = 0; k < threads; ++k) workers_.emplace_back([this] { serve(); });
  }
  ~TaskQueue() { finish(); }
  TaskQueue(const TaskQueue&) = delete;
  TaskQueue& operator=(const TaskQueue&) = delete;

  void push(std::function<void()> task, bool front = false) {
    if (workers_.empty()) return task();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (front)
        pending_.push_front(std::move(task));
      else
        pending_.push_back(std::move(task));
    }
    wake_.notify_one();
  }

  void finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    wake_.notify_all();
    for (std::thread& worker : workers_)
      if (worker.joinable()) worker.join();
  }

 private:
  void serve() {
    for (;;) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return closed_ || !pending_.empty(); });
        if (pending_.empty()) return;
        task = std::move(pending_.front());
        pending_.pop_front();
      }
      task();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> pending_;
  bool closed_ = false;
};

}  // namespace omniplan
