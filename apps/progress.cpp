#include "progress.hpp"

#include <atomic>
#include <cstdio>

#include <unistd.h>

#include <fmt/format.h>

namespace flexplan::cli {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int) {
  g_interrupted.store(true);
  // The next Ctrl-C terminates: a solver stuck inside one long evaluation can still be killed.
  std::signal(SIGINT, SIG_DFL);
  constexpr char kMessage[] = "\nflexplan: interrupted, stopping after this iteration (Ctrl-C again to kill)\n";
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
}

}  // namespace

ProgressReporter::ProgressReporter(bool enabled)
    : enabled_(enabled),
      tty_(::isatty(STDERR_FILENO) == 1),
      interval_(tty_ ? std::chrono::steady_clock::duration(std::chrono::milliseconds(250))
                     : std::chrono::steady_clock::duration(std::chrono::seconds(5))) {
  g_interrupted.store(false);
  previous_handler_ = std::signal(SIGINT, onInterrupt);
  last_print_ = std::chrono::steady_clock::now();
}

ProgressReporter::~ProgressReporter() {
  std::signal(SIGINT, previous_handler_ == SIG_ERR ? SIG_DFL : previous_handler_);
}

bool ProgressReporter::interrupted() { return g_interrupted.load(); }

bool ProgressReporter::update(const HistoryEntry& entry) {
  last_ = entry;
  have_entry_ = true;
  if (enabled_) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_print_ >= interval_) {
      last_print_ = now;
      print(entry);
    }
  }
  return !g_interrupted.load();
}

void ProgressReporter::print(const HistoryEntry& e) {
  const std::string line = fmt::format("iteration {:>5}  best objective {:<12.6g}  violation {:<9.3g}  "
                                       "evaluations {:>7}  {:>7.1f} s",
                                       e.iteration, e.objective, e.violation, e.evaluations, e.elapsed_s);
  // "\x1b[K" clears what a longer previous line left to the right.
  if (tty_) fmt::print(stderr, "\r{}\x1b[K", line);
  else fmt::print(stderr, "{}\n", line);
  std::fflush(stderr);
}

void ProgressReporter::finish() {
  if (!enabled_ || !tty_ || !have_entry_) return;
  print(last_);
  fmt::print(stderr, "\n");
}

}  // namespace flexplan::cli
