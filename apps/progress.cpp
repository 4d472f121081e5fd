#include "apps/progress.hpp"

#include <cstdio>

#include <unistd.h>

#include <fmt/format.h>

#include "apps/signals.hpp"

namespace flexplan::cli {

ProgressReporter::ProgressReporter(bool enabled)
    : enabled_(enabled),
      tty_(::isatty(STDERR_FILENO) == 1),
      interval_(tty_ ? std::chrono::steady_clock::duration(std::chrono::milliseconds(250))
                     : std::chrono::steady_clock::duration(std::chrono::seconds(5))) {
  installStopHandlers();
  last_print_ = std::chrono::steady_clock::now();
}

ProgressReporter::~ProgressReporter() = default;

bool ProgressReporter::interrupted() { return stopRequested(); }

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
  return !stopRequested();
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
