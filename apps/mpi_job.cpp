#include "apps/mpi_job.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>

#include "apps/commands.hpp"
#include "planning/nlp/nlp_tools.hpp"

#ifdef FLEXPLAN_HAVE_MPI
#include <mpi.h>
#endif

namespace flexplan::cli {
namespace {

/// Rank count an MPI launcher announced in the environment (mpirun of OpenMPI, PMI, PMIx, the
/// tasks of an srun step); 0: none.
int launcherSize() {
  for (const char* name :
       {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  }
  return 0;
}

/// FLEXPLAN_MPI_FAULT=<what>:<rank>[:<k>]: true when it names `what` for `rank` and this is
/// the task numbered k (0-based) or later.
bool faultAt(const char* what, int rank, int task_number) {
  const char* v = std::getenv("FLEXPLAN_MPI_FAULT");
  if (!v) return false;
  const std::string spec(v), prefix = std::string(what) + ":";
  if (spec.rfind(prefix, 0) != 0) return false;
  char* end = nullptr;
  const long named = std::strtol(spec.c_str() + prefix.size(), &end, 10);
  const long from = *end == ':' ? std::strtol(end + 1, nullptr, 10) : 0;
  return named == rank && task_number >= from;
}

}  // namespace

#ifndef FLEXPLAN_HAVE_MPI

struct MpiJob::State {};

MpiJob::MpiJob() {
  if (launcherSize() > 1)
    throw UsageError(
        "started by an MPI launcher with several ranks, but flexplan was built without MPI "
        "(install libopenmpi-dev and rebuild, or run it without mpirun)");
}
MpiJob::~MpiJob() = default;
std::function<std::string(int, int)> MpiJob::remoteCall() { return {}; }
int MpiJob::serve(const std::function<std::string(int)>&) { return kExitOk; }
BatchEvaluator MpiJob::batchEvaluator() { return {}; }
int MpiJob::serveEvaluations(const NlpProblem&) { return kExitOk; }

#else

namespace {

enum Tag { kWork = 1, kResult = 2, kStop = 3, kEvaluate = 4, kEvaluated = 5 };
constexpr auto kPoll = std::chrono::milliseconds(5);

}  // namespace

struct MpiJob::State {
  std::mutex mpi;  // MPI_THREAD_SERIALIZED: one thread in MPI at a time
  bool initialized_here = false;

  /// Waits (polling) for a message with `tag` from `source`; returns its bytes.
  std::string receive(int source, int tag) {
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mpi);
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status);
        if (flag) {
          int count = 0;
          MPI_Get_count(&status, MPI_CHAR, &count);
          std::string bytes(std::size_t(count), '\0');
          MPI_Recv(bytes.data(), count, MPI_CHAR, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          return bytes;
        }
      }
      std::this_thread::sleep_for(kPoll);
    }
  }
  void send(int dest, int tag, const std::string& bytes) {
    std::lock_guard<std::mutex> lock(mpi);
    MPI_Send(bytes.data(), int(bytes.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
  }
  /// Ranks > 0: waits (polling) for the next message from rank 0 and returns its tag; a kStop is
  /// received here.
  int nextFromRankZero() {
    for (;;) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) {
        std::this_thread::sleep_for(kPoll);
        continue;
      }
      if (status.MPI_TAG == kStop)
        MPI_Recv(nullptr, 0, MPI_CHAR, 0, kStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return status.MPI_TAG;
    }
  }
};

namespace {

// A batch of points travels as raw doubles: [threads, count, n, x_0..., x_1..., ...] (the ranks
// of a job share one binary format); the evaluations come back as JSON with exact numbers.
std::string packPoints(const std::vector<Eigen::VectorXd>& xs, std::size_t first, std::size_t last,
                       int threads) {
  const Eigen::Index n = xs.empty() ? 0 : xs.front().size();
  std::vector<double> values = {double(threads), double(last - first), double(n)};
  for (std::size_t i = first; i < last; ++i)
    values.insert(values.end(), xs[i].data(), xs[i].data() + n);
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
}

std::vector<Eigen::VectorXd> unpackPoints(const std::string& bytes, int& threads) {
  std::vector<double> values(bytes.size() / sizeof(double));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(double));
  threads = int(values.at(0));
  const auto count = std::size_t(values.at(1));
  const auto n = Eigen::Index(values.at(2));
  if (values.size() != 3 + count * std::size_t(n))
    throw std::runtime_error("malformed batch of points from rank 0");
  std::vector<Eigen::VectorXd> xs(count);
  for (std::size_t i = 0; i < count; ++i)
    xs[i] = Eigen::Map<const Eigen::VectorXd>(values.data() + 3 + i * std::size_t(n), n);
  return xs;
}

nlohmann::json real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double realOf(const nlohmann::json& j) {
  if (!j.is_string()) return j.get<double>();
  const std::string s = j.get<std::string>();
  return s == "inf" ? kInfinity : s == "-inf" ? -kInfinity : std::nan("");
}

nlohmann::json evaluationsJson(const std::vector<NlpEvaluation>& evals) {
  nlohmann::json a = nlohmann::json::array();
  for (const NlpEvaluation& e : evals) {
    nlohmann::json g = nlohmann::json::array();
    for (Eigen::Index i = 0; i < e.constraints.size(); ++i) g.push_back(real(e.constraints[i]));
    a.push_back({e.ok, real(e.objective), g, e.error});
  }
  return a;
}

void readEvaluations(const nlohmann::json& a, std::vector<NlpEvaluation>& out, std::size_t first) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    NlpEvaluation& e = out.at(first + i);
    e.ok = a[i].at(0).get<bool>();
    e.objective = realOf(a[i].at(1));
    const nlohmann::json& g = a[i].at(2);
    e.constraints.resize(Eigen::Index(g.size()));
    for (std::size_t j = 0; j < g.size(); ++j) e.constraints[Eigen::Index(j)] = realOf(g[j]);
    e.error = a[i].at(3).get<std::string>();
  }
}

}  // namespace

MpiJob::MpiJob() : state_(std::make_shared<State>()) {
  if (launcherSize() == 0) return;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    state_->initialized_here = true;
    if (provided < MPI_THREAD_SERIALIZED)
      throw std::runtime_error("the MPI library does not offer MPI_THREAD_SERIALIZED");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiJob::~MpiJob() {
  if (!state_->initialized_here) return;
  if (rank_ == 0) {
    for (int r = 1; r < size_; ++r) state_->send(r, kStop, {});
  }
  MPI_Finalize();
}

std::function<std::string(int, int)> MpiJob::remoteCall() {
  std::shared_ptr<State> state = state_;
  return [state](int rank, int task) {
    state->send(rank, kWork, std::to_string(task));
    const nlohmann::json reply = nlohmann::json::parse(state->receive(rank, kResult));
    if (reply.contains("invalid")) throw std::invalid_argument(reply["invalid"].get<std::string>());
    if (reply.contains("error")) throw std::runtime_error(reply["error"].get<std::string>());
    return reply.at("result").get<std::string>();
  };
}

int MpiJob::serve(const std::function<std::string(int)>& answer) {
  for (int handed = 0;;) {
    if (state_->nextFromRankZero() == kStop) return kExitOk;
    const int task = std::stoi(state_->receive(0, kWork));
    const int number = handed++;  // tasks this rank was handed before this one
    if (faultAt("die", rank_, number)) _exit(3);
    nlohmann::json reply;
    try {
      if (faultAt("throw", rank_, number))
        throw std::runtime_error("injected fault (FLEXPLAN_MPI_FAULT)");
      reply["result"] = answer(task);
    } catch (const std::invalid_argument& e) {
      reply = {{"invalid", e.what()}};
    } catch (const std::exception& e) {
      reply = {{"error", e.what()}};
    }
    state_->send(0, kResult, reply.dump());
  }
}

// Rank 0 keeps the first share of the batch, rank r evaluates [count·r/size, count·(r+1)/size).
BatchEvaluator MpiJob::batchEvaluator() {
  std::shared_ptr<State> state = state_;
  const int size = size_;
  return [state, size](const NlpProblem& problem, const std::vector<Eigen::VectorXd>& xs,
                       std::vector<NlpEvaluation>& out, int threads) {
    const auto first = [&](int r) { return xs.size() * std::size_t(r) / std::size_t(size); };
    for (int r = 1; r < size; ++r)
      state->send(r, kEvaluate, packPoints(xs, first(r), first(r + 1), threads));
    const std::vector<Eigen::VectorXd> mine(xs.begin(), xs.begin() + std::ptrdiff_t(first(1)));
    std::vector<NlpEvaluation> local;
    std::exception_ptr error;
    try {
      evaluateBatch(problem, mine, false, local, threads);
    } catch (...) {
      error = std::current_exception();
    }
    out.assign(xs.size(), NlpEvaluation{});
    std::move(local.begin(), local.end(), out.begin());
    std::string remote_error;  // every reply is received, so the next batch starts in step
    for (int r = 1; r < size; ++r) {
      const nlohmann::json reply = nlohmann::json::parse(state->receive(r, kEvaluated));
      if (reply.contains("error") && remote_error.empty())
        remote_error = "rank " + std::to_string(r) + ": " + reply["error"].get<std::string>();
      else if (!reply.contains("error"))
        readEvaluations(reply.at("evaluations"), out, first(r));
    }
    if (error) std::rethrow_exception(error);  // the lowest index first, as evaluateBatch
    if (!remote_error.empty()) throw std::runtime_error(remote_error);
  };
}

int MpiJob::serveEvaluations(const NlpProblem& problem) {
  for (int batch = 0;; ++batch) {
    const int tag = state_->nextFromRankZero();
    if (tag == kStop) return kExitOk;
    if (tag != kEvaluate) throw std::runtime_error("unexpected message from rank 0");
    nlohmann::json reply;
    try {
      int threads = 1;
      const std::vector<Eigen::VectorXd> xs = unpackPoints(state_->receive(0, kEvaluate), threads);
      if (faultAt("die", rank_, batch)) _exit(3);
      if (faultAt("throw", rank_, batch))
        throw std::runtime_error("injected fault (FLEXPLAN_MPI_FAULT)");
      std::vector<NlpEvaluation> evals;
      evaluateBatch(problem, xs, false, evals, threads);
      reply["evaluations"] = evaluationsJson(evals);
    } catch (const std::exception& e) {
      reply = {{"error", e.what()}};
    }
    state_->send(0, kEvaluated, reply.dump());
  }
}

#endif

SweepRemote MpiJob::sweepRemote() {
  SweepRemote remote;
  remote.ranks = size_;
  const auto call = remoteCall();
  remote.run = [call](int rank, const SweepCase& c) -> std::optional<SweepRow> {
    const std::string row = call(rank, c.index);
    if (row.empty()) return std::nullopt;  // stopped there
    return sweepRowFromJson(row, c);
  };
  return remote;
}

int MpiJob::serveSweep(const SweepCaseRunner& runner) {
  return serve([&](int index) {
    std::optional<SweepRow> row = runner.run(index);
    if (!row) return std::string();
    row->rank = rank_;
    return sweepRowJson(*row);
  });
}

CompareRemote MpiJob::compareRemote() {
  CompareRemote remote;
  remote.ranks = size_;
  const auto call = remoteCall();
  remote.run = [call](int rank, int task) { return compareRunFromJson(call(rank, task)); };
  return remote;
}

int MpiJob::serveCompare(const CompareRunner& runner) {
  return serve([&](int task) {
    CompareRun run = runner.run(task);
    run.rank = rank_;
    return compareRunJson(run);
  });
}

}  // namespace flexplan::cli
