#include "planning/studies/work_queue.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace flexplan {
namespace {

class WorkQueue {
 public:
  WorkQueue(std::size_t count, const std::function<bool()>& stop, const WorkQueueTask& task)
      : count_(count), stop_(stop), task_(task) {}

  void work(int slot) {
    for (std::size_t t; take(t);) {
      try {
        task_(slot, t);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!fatal_) fatal_ = std::current_exception();
        return;
      }
    }
  }

  bool finish() const {
    if (fatal_) std::rethrow_exception(fatal_);
    return stopped_;
  }

 private:
  bool take(std::size_t& t) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (fatal_ || next_ >= count_) return false;
    if (stop_ && stop_()) {
      stopped_ = true;
      return false;
    }
    t = next_++;
    return true;
  }

  const std::size_t count_;
  const std::function<bool()>& stop_;
  const WorkQueueTask& task_;
  std::size_t next_ = 0;
  bool stopped_ = false;
  std::exception_ptr fatal_;
  std::mutex mutex_;
};

}  // namespace

bool runWorkQueue(std::size_t count, int slots, const std::function<bool()>& stop,
                  const WorkQueueTask& task) {
  WorkQueue queue(count, stop, task);
  const std::size_t workers = std::min(count, std::size_t(std::max(slots, 1)));
  if (workers <= 1) {
    queue.work(0);
  } else {
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w)
      pool.emplace_back([&queue, w] { queue.work(int(w)); });
    for (std::thread& t : pool) t.join();
  }
  return queue.finish();
}

}  // namespace flexplan
