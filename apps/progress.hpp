#pragma once
// Progress of a running solve on stderr. On a terminal one line is redrawn in place ('\r') at
// most about four times a second, because NLopt reports every evaluation and redrawing each one
// would cost more than the evaluation; elsewhere (a log file, CI) a plain line every ~5 s.
// It installs the stop handlers (signals.hpp): Ctrl-C or SIGTERM asks the solver to stop after
// the current iteration, so the run folder is still written.
#include <chrono>

#include "planning/nlp/solver_spec.hpp"

namespace flexplan::cli {

class ProgressReporter {
 public:
  /// enabled = false: prints nothing (--quiet), but Ctrl-C still stops the solver gently.
  explicit ProgressReporter(bool enabled);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// The solver's ProgressCallback: false once a stop signal arrived.
  bool update(const HistoryEntry& entry);
  /// Draws the last state and ends the line (on a terminal).
  void finish();
  /// True when the run was stopped by a signal (Ctrl-C, SIGTERM).
  static bool interrupted();

 private:
  void print(const HistoryEntry& entry);

  bool enabled_;
  bool tty_;
  std::chrono::steady_clock::duration interval_;
  std::chrono::steady_clock::time_point last_print_{};
  bool have_entry_ = false;
  HistoryEntry last_{};
};

}  // namespace flexplan::cli
