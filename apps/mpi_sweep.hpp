#pragma once
// `mpirun -np N flexplan sweep ...`: the sweep's cases spread over the job's ranks. Every rank
// parses the same command line and prepares the same cases (planning/studies/sweep.hpp); rank 0
// runs the sweep as usual, with one thread per other rank that hands that rank the next pending
// case and waits for its row (a dynamic queue: a free rank takes the next case), and alone
// writes sweep.json and sweep.csv. Ranks 1..N-1 only run the cases they are handed, into their
// run folders (the sweep directory must be on a file system every rank sees).
//
// Messages (rank 0 <-> rank r): kWork (one int, the case index) to r; kResult (a JSON text:
// {"row": <sweepRowJson>} | {"stopped": true} | {"error": "<message>"}) back; kStop (no data)
// when the sweep is over. Rank 0's threads call MPI one at a time (MPI_THREAD_SERIALIZED) and
// poll with short sleeps, so idle ranks do not spin on a core the others need.
//
// Without MPI (built without it, or not started by mpirun/srun) MpiJob is a job of one rank and
// nothing changes. Started by mpirun with several ranks but built without MPI is a usage error
// (the ranks would each run the whole sweep into the same folder).
//
// Fault injection for tests: FLEXPLAN_MPI_FAULT=throw:<rank> makes that rank (> 0) report an
// error for every case it is handed (rank 0 records them as failed rows and goes on);
// die:<rank> makes it exit when handed its first case (OpenMPI 4 then ends the whole job:
// finished cases stay in sweep.csv and rerunning the command resumes).
#include <memory>
#include <string>
#include <vector>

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

 private:
  struct State;
  std::shared_ptr<State> state_;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace flexplan::cli
