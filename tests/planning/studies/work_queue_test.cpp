#include "planning/studies/work_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace flexplan {
namespace {

TEST(WorkQueue, EveryTaskRunsOnceOnSomeSlot) {
  std::mutex m;
  std::vector<int> runs(20, 0);
  std::set<int> slots;
  const bool stopped = runWorkQueue(20, 3, {}, [&](int slot, std::size_t t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::lock_guard<std::mutex> lock(m);
    ++runs[t];
    slots.insert(slot);
  });
  EXPECT_FALSE(stopped);
  for (int r : runs) EXPECT_EQ(r, 1);
  for (int s : slots) EXPECT_TRUE(s >= 0 && s < 3) << s;
}

TEST(WorkQueue, OneSlotRunsInOrderInTheCallingThread) {
  std::vector<std::size_t> order;
  const auto caller = std::this_thread::get_id();
  runWorkQueue(5, 1, {}, [&](int slot, std::size_t t) {
    EXPECT_EQ(slot, 0);
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(t);
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
}

// A free slot takes the next task: while one slot is held up by a task until all the others
// are done, the other slot does them all (a static split would leave half of them waiting).
TEST(WorkQueue, AFreeSlotTakesTheNextTask) {
  std::mutex m;
  std::condition_variable others_done;
  int done = 0;
  bool released = false;
  runWorkQueue(6, 2, {}, [&](int, std::size_t t) {
    std::unique_lock<std::mutex> lock(m);
    if (t == 0) {
      released = others_done.wait_for(lock, std::chrono::seconds(20), [&] { return done == 5; });
      return;
    }
    ++done;
    others_done.notify_all();
  });
  EXPECT_TRUE(released);
  EXPECT_EQ(done, 5);
}

TEST(WorkQueue, StopEndsTheTaking) {
  int ran = 0;
  const bool stopped = runWorkQueue(
      10, 1, [&] { return ran >= 3; }, [&](int, std::size_t) { ++ran; });
  EXPECT_TRUE(stopped);
  EXPECT_EQ(ran, 3);
  EXPECT_FALSE(runWorkQueue(
      3, 1, [] { return false; }, [](int, std::size_t) {}));
}

TEST(WorkQueue, TheFirstExceptionIsRethrownAfterTheOthersFinish) {
  std::atomic<int> ran{0};
  EXPECT_THROW(runWorkQueue(50, 2, {},
                            [&](int, std::size_t t) {
                              ++ran;
                              if (t == 2) throw std::runtime_error("task 2");
                              std::this_thread::sleep_for(std::chrono::milliseconds(2));
                            }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 50);
}

}  // namespace
}  // namespace flexplan
