#include "apps/signals.hpp"

#include <time.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdint>

namespace flexplan::cli {
namespace {

std::atomic<int> g_signal{0};             // the first stop signal, 0 if none
std::atomic<std::int64_t> g_first_ns{0};  // when it arrived (CLOCK_MONOTONIC)
std::atomic<int> g_writing{0};            // live FinalWriteGuards
std::atomic<bool> g_installed{false};

std::int64_t nowNs() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

void say(const char* text, std::size_t size) {
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, text, size);
}

extern "C" void onStopSignal(int sig) {
  int expected = 0;
  if (g_signal.compare_exchange_strong(expected, sig)) {
    g_first_ns.store(nowNs());
    constexpr char kMessage[] =
        "\nflexplan: interrupted, stopping after this iteration (again to kill)\n";
    say(kMessage, sizeof kMessage - 1);
    return;
  }
  const auto grace = std::chrono::duration_cast<std::chrono::nanoseconds>(kRepeatGrace).count();
  if (g_writing.load() > 0 || nowNs() - g_first_ns.load() < grace) return;
  constexpr char kKilled[] = "\nflexplan: killed by a second interrupt\n";
  say(kKilled, sizeof kKilled - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void installStopHandlers() {
  g_signal.store(0);
  if (g_installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

bool stopRequested() { return g_signal.load() != 0; }

int stopSignal() { return g_signal.load(); }

FinalWriteGuard::FinalWriteGuard() { g_writing.fetch_add(1); }

FinalWriteGuard::~FinalWriteGuard() { g_writing.fetch_sub(1); }

}  // namespace flexplan::cli
