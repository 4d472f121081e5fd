#pragma once
// Counts heap allocations for the "no allocation in the hot path" tests by interposing the C
// allocator, which both operator new and Eigen's dynamic matrices end in. Counting is on only
// while g_counting is true (around the measured calls). It replaces malloc for the whole test
// program, so exactly one test file per test program defines the replacement: that file includes
// this header plainly, every other file of the same program that counts defines
// FLEXPLAN_ALLOCATION_HOOKS_ELSEWHERE before including it (the counters are inline variables,
// shared by all). Off (and FLEXPLAN_COUNTS_ALLOCATIONS 0) without glibc or under
// AddressSanitizer, which has its own.
#include <atomic>
#include <cstddef>

// GCC says __SANITIZE_ADDRESS__; clang 14 only answers __has_feature. Interposing malloc under
// ASan would hand its runtime blocks it did not allocate (it aborts at start-up).
#if defined(__SANITIZE_ADDRESS__)
#define FLEXPLAN_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLEXPLAN_UNDER_ASAN 1
#endif
#endif

#if defined(__GLIBC__) && !defined(FLEXPLAN_UNDER_ASAN)
#define FLEXPLAN_COUNTS_ALLOCATIONS 1
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};
#ifndef FLEXPLAN_ALLOCATION_HOOKS_ELSEWHERE
inline void noteAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* malloc(std::size_t size) noexcept {
  noteAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  noteAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  noteAllocation();
  return __libc_realloc(pointer, size);
}
}
#endif  // FLEXPLAN_ALLOCATION_HOOKS_ELSEWHERE
#else
#define FLEXPLAN_COUNTS_ALLOCATIONS 0
#endif
