#include "planning/studies/work_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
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

// A free slot takes the next task: a slot stuck on a long task does not hold the others back.
TEST(WorkQueue, AFreeSlotTakesTheNextTask) {
  std::atomic<int> done_by_one{0};
  runWorkQueue(6, 2, {}, [&](int slot, std::size_t t) {
    if (t == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    else if (slot == 1)
      ++done_by_one;
  });
  EXPECT_GE(done_by_one.load(), 4);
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
