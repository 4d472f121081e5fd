#pragma once
// SIGINT (Ctrl-C) and SIGTERM (`timeout`, `kill`, a batch system) ask a running command to stop
// gently: the solver stops after its current iteration and the run folder is still written.
// A second signal kills the process (a solver stuck in one long evaluation can still be
// stopped), except
//   - within kRepeatGrace of the first: the same request delivered twice (a terminal and
//     `timeout` may both send one), and
//   - while a FinalWriteGuard exists: the results are being written, which takes a moment and
//     must not be cut short; the signal only counts as a stop request.
// The handlers stay installed for the rest of the process once installed.
#include <chrono>

namespace flexplan::cli {

inline constexpr std::chrono::milliseconds kRepeatGrace{1000};

/// Installs the SIGINT and SIGTERM handlers (idempotent) and clears any earlier stop request.
void installStopHandlers();
/// True once a stop signal arrived since the last installStopHandlers().
bool stopRequested();
/// The signal that asked to stop (SIGINT or SIGTERM), 0 if none.
int stopSignal();

/// While one exists, a stop signal never kills the process.
class FinalWriteGuard {
 public:
  FinalWriteGuard();
  ~FinalWriteGuard();
  FinalWriteGuard(const FinalWriteGuard&) = delete;
  FinalWriteGuard& operator=(const FinalWriteGuard&) = delete;
};

}  // namespace flexplan::cli
