#pragma once
// Progress of a running solve on stderr. On a terminal one line is redrawn in place ('\r') at
// most about four times a second, because NLopt reports every evaluation and redrawing each one
// would cost more than the evaluation; elsewhere (a log file, CI) a plain line every ~5 s.
// While it exists, Ctrl-C asks the solver to stop after the current iteration, so the run folder
// is still written; a second Ctrl-C kills the process as usual.
#include <chrono>
#include <csignal>

#include "planning/nlp/nlp.hpp"

namespace flexplan::cli {

class ProgressReporter {
 public:
  /// enabled = false: prints nothing (--quiet), but Ctrl-C still stops the solver gently.
  explicit ProgressReporter(bool enabled);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// The solver's ProgressCallback: false once Ctrl-C was pressed.
  bool update(const HistoryEntry& entry);
  /// Draws the last state and ends the line (on a terminal).
  void finish();
  /// True when the run was stopped by Ctrl-C.
  static bool interrupted();

 private:
  void print(const HistoryEntry& entry);

  bool enabled_;
  bool tty_;
  std::chrono::steady_clock::duration interval_;
  std::chrono::steady_clock::time_point last_print_{};
  bool have_entry_ = false;
  HistoryEntry last_{};
  void (*previous_handler_)(int) = SIG_DFL;
};

}  // namespace flexplan::cli
