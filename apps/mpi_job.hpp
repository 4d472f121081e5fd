#pragma once
// `mpirun -np N flexplan sweep|compare ...`: a study's tasks (sweep cases, compare runs) spread
// over the job's ranks. Every rank parses the same command line and prepares the same tasks
// (SweepCaseRunner, CompareRunner); rank 0 runs the study as usual, with one thread per other
// rank that hands that rank the next pending task and waits for its answer (the dynamic queue of
// planning/studies/work_queue.hpp: a free rank takes the next task), and alone writes the
// tables. Ranks 1..N-1 only run the tasks they are handed (a sweep's into their run folders:
// the sweep directory must be on a file system every rank sees).
//
// Messages (rank 0 <-> rank r): kWork (one int, the task index) to r; kResult (a JSON text:
// {"result": "<the task's answer>"} | {"error": "<message>"} | {"invalid": "<message>"}) back;
// kStop (no data) when the study is over. A sweep case's answer is its row
// (sweepRowJson; empty: stopped), a compare run's the run (compareRunJson). Rank 0's threads
// call MPI one at a time (MPI_THREAD_SERIALIZED) and poll with short sleeps, so idle ranks do
// not spin on a core the others need.
//
// Without MPI (built without it, or not started by mpirun/srun) MpiJob is a job of one rank and
// nothing changes. Started by mpirun with several ranks but built without MPI is a usage error
// (the ranks would each run the whole study into the same folder).
//
// `mpirun -np N flexplan solve ...` with the GA: every rank poses the same problem; rank 0 runs
// the GA and each generation is evaluated in shares over the ranks (kEvaluate: the points,
// kEvaluated: the evaluations; batchEvaluator / serveEvaluations). The run equals a one-rank run.
//
// Fault injection for tests: FLEXPLAN_MPI_FAULT=throw:<rank> makes that rank (> 0) report an
// error for every task it is handed (rank 0 records failed rows/runs and goes on);
// die:<rank>[:<k>] makes it exit when handed its (k+1)-th task (k = 0 by default; OpenMPI 4
// then ends the whole job: what rank 0 finished stays written, and rerunning resumes a sweep).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planning/studies/compare.hpp"
#include "planning/studies/sweep.hpp"

namespace flexplan::cli {

class MpiJob {
 public:
  /// Initializes MPI when this process was started by an MPI launcher; else a one-rank job.
  MpiJob();
  /// Rank 0: tells every other rank to stop. All: MPI_Finalize.
  ~MpiJob();
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  /// Rank 0: the SweepOptions::remote that hands cases to ranks 1..size-1.
  SweepRemote sweepRemote();
  /// Ranks > 0: runs the cases rank 0 hands over until it says stop; returns the exit code.
  int serveSweep(const SweepCaseRunner& runner);
  /// Rank 0: the CompareOptions::remote that hands runs to ranks 1..size-1.
  CompareRemote compareRemote();
  /// Ranks > 0: runs the compare tasks rank 0 hands over until it says stop; the exit code.
  int serveCompare(const CompareRunner& runner);
  /// Rank 0: the SolverSpec::batch_evaluator that splits each batch into `size()` contiguous
  /// shares, evaluating the first here and share r on rank r (with the GA's thread count there
  /// too); results and exceptions as evaluateBatch's.
  BatchEvaluator batchEvaluator();
  /// Ranks > 0: evaluates the batches rank 0 sends on `problem` (the same problem as rank 0's)
  /// until it says stop; the exit code.
  int serveEvaluations(const NlpProblem& problem);

 private:
  /// Rank 0: hands `task` to `rank`, returns its answer; throws std::invalid_argument or
  /// std::runtime_error with the rank's message when it reported one.
  std::function<std::string(int rank, int task)> remoteCall();
  /// Ranks > 0: answers every task with `answer(task)` until rank 0 says stop.
  int serve(const std::function<std::string(int task)>& answer);

  struct State;
  std::shared_ptr<State> state_;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace flexplan::cli
