#include "planning/solvers/ga_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "planning/nlp/nlp_tools.hpp"

namespace flexplan {

// ------------------------------------------------------------------------------------ options

namespace {

std::string shown(const OptionValue& v) {
  return std::visit([](const auto& x) -> std::string {
    using T = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<T, bool>) return x ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) return "\"" + x + "\"";
    else {
      std::ostringstream s;
      s << x;
      return s.str();
    }
  }, v);
}

[[noreturn]] void fail(const std::string& name, const std::string& expected, const std::string& actual) {
  throw SolverOptionError(name, "GA option '" + name + "': expected " + expected + ", got " + actual);
}

long asInteger(const std::string& name, const OptionValue& v) {
  if (const long* l = std::get_if<long>(&v)) return *l;
  const double* d = std::get_if<double>(&v);
  if (!d || std::floor(*d) != *d || std::abs(*d) > 1e15) fail(name, "an integer", shown(v));
  return long(*d);
}

double asReal(const std::string& name, const OptionValue& v) {
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const long* l = std::get_if<long>(&v)) return double(*l);
  fail(name, "a number", shown(v));
}

bool asBool(const std::string& name, const OptionValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b;
  fail(name, "true or false", shown(v));
}

template <class Enum>
Enum asChoice(const std::string& name, const OptionValue& v, const std::map<std::string, Enum>& choices) {
  std::string all;
  for (const auto& c : choices) all += (all.empty() ? "" : " | ") + c.first;
  const std::string* s = std::get_if<std::string>(&v);
  const auto it = s ? choices.find(*s) : choices.end();
  if (it == choices.end()) fail(name, all, shown(v));
  return it->second;
}

using GaSetter = std::function<void(GaOptions&, const std::string&, const OptionValue&)>;

const std::map<std::string, GaSetter>& gaSetters() {
  auto integer = [](long GaOptions::*f) {
    return GaSetter([f](GaOptions& o, const std::string& n, const OptionValue& v) { o.*f = asInteger(n, v); });
  };
  auto real = [](double GaOptions::*f) {
    return GaSetter([f](GaOptions& o, const std::string& n, const OptionValue& v) { o.*f = asReal(n, v); });
  };
  static const std::map<std::string, GaSetter> table = {
      {"population", integer(&GaOptions::population)},
      {"generations", integer(&GaOptions::generations)},
      {"elite", integer(&GaOptions::elite)},
      {"tournament_size", integer(&GaOptions::tournament_size)},
      {"threads", integer(&GaOptions::threads)},
      {"islands", integer(&GaOptions::islands)},
      {"migration_interval", integer(&GaOptions::migration_interval)},
      {"migration_rate", real(&GaOptions::migration_rate)},
      {"crossover_rate", real(&GaOptions::crossover_rate)},
      {"sbx_eta", real(&GaOptions::sbx_eta)},
      {"mutation_rate", real(&GaOptions::mutation_rate)},
      {"mutation_eta", real(&GaOptions::mutation_eta)},
      {"gaussian_sigma", real(&GaOptions::gaussian_sigma)},
      {"target_objective", real(&GaOptions::target_objective)},
      {"initial_point", [](GaOptions& o, const std::string& n,
                           const OptionValue& v) { o.initial_point = asBool(n, v); }},
      {"crossover",
       [](GaOptions& o, const std::string& n, const OptionValue& v) {
         o.crossover = asChoice<GaOptions::Crossover>(
             n, v, {{"single_point", GaOptions::Crossover::SinglePoint}, {"sbx", GaOptions::Crossover::Sbx}});
       }},
      {"mutation",
       [](GaOptions& o, const std::string& n, const OptionValue& v) {
         o.mutation = asChoice<GaOptions::Mutation>(
             n, v, {{"polynomial", GaOptions::Mutation::Polynomial}, {"gaussian", GaOptions::Mutation::Gaussian}});
       }},
  };
  return table;
}

std::string number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

GaOptions GaOptions::fromOptions(const OptionMap& options) {
  GaOptions o;
  for (const auto& [name, value] : options) {
    const auto it = gaSetters().find(name);
    if (it == gaSetters().end()) {
      std::string valid;
      for (const auto& entry : gaSetters()) valid += (valid.empty() ? "" : ", ") + entry.first;
      throw SolverOptionError(name, "unknown GA option '" + name + "'; valid: " + valid);
    }
    it->second(o, name, value);
  }
  o.validate();
  return o;
}

void GaOptions::validate() const {
  auto require = [](bool ok, const char* name, const char* expected, double actual) {
    if (!ok) fail(name, expected, number(actual));
  };
  require(population >= 2, "population", "an integer >= 2", double(population));
  require(islands >= 1 && islands <= population / 2, "islands",
          "an integer in [1, population / 2] (two members per island at least)", double(islands));
  const long smallest = islandSize(islands - 1);
  require(generations >= 0, "generations", "an integer >= 0", double(generations));
  require(elite >= 0 && elite < smallest, "elite",
          islands == 1 ? "an integer in [0, population)" : "an integer in [0, smallest island)",
          double(elite));
  require(crossover_rate >= 0 && crossover_rate <= 1, "crossover_rate", "a number in [0, 1]", crossover_rate);
  require(sbx_eta >= 0 && std::isfinite(sbx_eta), "sbx_eta", "a finite number >= 0", sbx_eta);
  require(mutation_rate <= 1 && !std::isnan(mutation_rate), "mutation_rate",
          "a number in [0, 1] (or unset for 1/n)", mutation_rate);
  require(mutation_eta >= 0 && std::isfinite(mutation_eta), "mutation_eta", "a finite number >= 0", mutation_eta);
  require(gaussian_sigma > 0 && std::isfinite(gaussian_sigma), "gaussian_sigma", "a finite number > 0", gaussian_sigma);
  require(tournament_size >= 1 && tournament_size <= smallest, "tournament_size",
          islands == 1 ? "an integer in [1, population]" : "an integer in [1, smallest island]",
          double(tournament_size));
  require(migration_interval >= 1, "migration_interval", "an integer >= 1",
          double(migration_interval));
  require(migration_rate >= 0 && migration_rate <= 1, "migration_rate", "a number in [0, 1]",
          migration_rate);
  require(!std::isnan(target_objective), "target_objective", "a number", target_objective);
  require(threads >= 0 && threads <= 1024, "threads", "an integer in [0, 1024] (0: all cores)", double(threads));
}

double GaOptions::mutationRate(int num_variables) const {
  return mutation_rate >= 0 ? mutation_rate : 1.0 / std::max(num_variables, 1);
}

long GaOptions::islandSize(long i) const {
  return population / islands + (i < population % islands ? 1 : 0);
}

long GaOptions::migrants() const {
  if (islands <= 1 || !(migration_rate > 0)) return 0;
  const long smallest = islandSize(islands - 1);
  return std::clamp(std::lround(migration_rate * double(smallest)), 1L, smallest - 1);
}

int GaOptions::threadCount() const {
  if (threads > 0) return int(threads);
  return int(std::max(1u, std::thread::hardware_concurrency()));
}

bool debBetter(double objective_a, double violation_a, double objective_b, double violation_b, double tol) {
  const bool feasible_a = violation_a <= tol, feasible_b = violation_b <= tol;
  if (feasible_a != feasible_b) return feasible_a;
  if (feasible_a) return objective_a < objective_b;
  return violation_a < violation_b;
}

// ------------------------------------------------------------------------------------------ GA

namespace {

using Clock = std::chrono::steady_clock;

struct Individual {
  Eigen::VectorXd x;
  double objective = kInfinity;
  double violation = kInfinity;  // +inf: evaluation failed
};

// Draws from std::mt19937_64 through fixed transforms, so every platform gets the same numbers.
class Random {
 public:
  explicit Random(unsigned long seed) : engine_(seed) {}
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + uniform() * (hi - lo); }
  size_t index(size_t count) { return std::min(size_t(uniform() * double(count)), count - 1); }
  double normal() {  // Box–Muller; 1 - u keeps the logarithm finite
    const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    return radius * std::cos(2.0 * std::numbers::pi * uniform());
  }

 private:
  std::mt19937_64 engine_;
};

using Island = std::vector<Individual>;

class GeneticAlgorithm {
 public:
  GeneticAlgorithm(const NlpProblem& problem, const SolverSpec& spec, const GaOptions& options,
                   const ProgressCallback& progress)
      : problem_(problem),
        bounds_(ProblemBounds::of(problem)),
        options_(options),
        tol_(spec.max_violation),
        progress_(progress),
        batch_evaluator_(spec.batch_evaluator),
        random_(spec.seed),
        n_(problem.numVariables()),
        mutation_rate_(options.mutationRate(n_)) {}

  SolveResult run(SolveResult result);

 private:
  bool better(const Individual& a, const Individual& b) const {
    return debBetter(a.objective, a.violation, b.objective, b.violation, tol_);
  }
  bool feasible(const Individual& a) const { return a.violation <= tol_; }
  bool targetReached() const { return feasible(best_) && best_.objective <= options_.target_objective; }

  std::vector<Island> initialPopulation();
  void evaluate(std::vector<Island>& islands);
  std::vector<Island> nextGeneration(std::vector<Island> islands);
  Island breed(Island& island, Island& next);
  void migrate(std::vector<Island>& islands);
  const Individual& tournament(const std::vector<Individual>& population);
  void crossover(Eigen::VectorXd& a, Eigen::VectorXd& b);
  void sbx(Eigen::VectorXd& a, Eigen::VectorXd& b);
  void singlePoint(Eigen::VectorXd& a, Eigen::VectorXd& b);
  void mutate(Eigen::VectorXd& x);
  double polynomialStep(double x, double lo, double hi);
  bool record(int generation);
  SolveStatus finalStatus() const;

  const NlpProblem& problem_;
  ProblemBounds bounds_;
  GaOptions options_;
  double tol_;
  const ProgressCallback& progress_;
  const BatchEvaluator& batch_evaluator_;
  Random random_;
  int n_;
  double mutation_rate_;
  Clock::time_point start_ = Clock::now();
  long evaluations_ = 0;
  long failures_ = 0;
  long migrations_ = 0;
  std::string first_failure_;  // why the first failed evaluation failed, for the message
  Individual best_;
  std::vector<HistoryEntry> history_;
};

// Island by island, in one random stream: with one island the plain GA's draws.
std::vector<Island> GeneticAlgorithm::initialPopulation() {
  std::vector<Island> islands(size_t(options_.islands));
  for (size_t k = 0; k < islands.size(); ++k) {
    islands[k].resize(size_t(options_.islandSize(long(k))));
    for (size_t i = 0; i < islands[k].size(); ++i) {
      Eigen::VectorXd& x = islands[k][i].x;
      if (k == 0 && i == 0 && options_.initial_point) {
        x = problem_.startPoint().cwiseMax(bounds_.x_lo).cwiseMin(bounds_.x_hi);
        continue;
      }
      x.resize(n_);
      for (int j = 0; j < n_; ++j) x[j] = random_.uniform(bounds_.x_lo[j], bounds_.x_hi[j]);
    }
  }
  return islands;
}

// Every island's members as one batch (island order), so the threads share one generation.
void GeneticAlgorithm::evaluate(std::vector<Island>& islands) {
  std::vector<Individual*> individuals;
  std::vector<Eigen::VectorXd> xs;
  for (Island& island : islands) {
    for (Individual& ind : island) {
      individuals.push_back(&ind);
      xs.push_back(ind.x);
    }
  }
  std::vector<NlpEvaluation> evals;
  if (batch_evaluator_)
    batch_evaluator_(problem_, xs, evals, options_.threadCount());
  else
    evaluateBatch(problem_, xs, false, evals, options_.threadCount());
  evaluations_ += long(xs.size());
  for (size_t i = 0; i < individuals.size(); ++i) {
    Individual& ind = *individuals[i];
    const bool usable = evals[i].ok && !std::isnan(evals[i].objective);
    ind.objective = usable ? evals[i].objective : kInfinity;
    ind.violation = usable ? bounds_.violation(ind.x, evals[i]) : kInfinity;
    if (!usable && failures_++ == 0)
      first_failure_ = evals[i].ok ? "the objective is NaN" : evals[i].error;
    // Strictly better only: among equals the earliest found stays best, at any thread count.
    if (best_.x.size() == 0 || better(ind, best_)) best_ = ind;
  }
}

const Individual& GeneticAlgorithm::tournament(const std::vector<Individual>& population) {
  const Individual* winner = &population[random_.index(population.size())];
  for (long k = 1; k < options_.tournament_size; ++k) {
    const Individual& rival = population[random_.index(population.size())];
    if (better(rival, *winner)) winner = &rival;
  }
  return *winner;
}

// Simulated binary crossover with bounds (Deb & Agrawal 1995; as in Deb's NSGA-II code).
void GeneticAlgorithm::sbx(Eigen::VectorXd& a, Eigen::VectorXd& b) {
  const double eta = options_.sbx_eta;
  auto spread = [eta](double beta, double u) {
    const double alpha = 2.0 - std::pow(beta, -(eta + 1.0));
    return u <= 1.0 / alpha ? std::pow(u * alpha, 1.0 / (eta + 1.0))
                            : std::pow(1.0 / (2.0 - u * alpha), 1.0 / (eta + 1.0));
  };
  for (int j = 0; j < n_; ++j) {
    const double swap_draw = random_.uniform();  // each variable recombines with probability 1/2
    const double u = random_.uniform();
    const double y1 = std::min(a[j], b[j]), y2 = std::max(a[j], b[j]);
    if (swap_draw > 0.5 || y2 - y1 <= 1e-14) continue;
    const double lo = bounds_.x_lo[j], hi = bounds_.x_hi[j];
    const double c1 = 0.5 * ((y1 + y2) - spread(1.0 + 2.0 * (y1 - lo) / (y2 - y1), u) * (y2 - y1));
    const double c2 = 0.5 * ((y1 + y2) + spread(1.0 + 2.0 * (hi - y2) / (y2 - y1), u) * (y2 - y1));
    const bool flip = random_.uniform() <= 0.5;
    a[j] = std::clamp(flip ? c2 : c1, lo, hi);
    b[j] = std::clamp(flip ? c1 : c2, lo, hi);
  }
}

void GeneticAlgorithm::singlePoint(Eigen::VectorXd& a, Eigen::VectorXd& b) {
  if (n_ < 2) return;  // nothing to cut; mutation alone varies a one-variable problem
  const int cut = 1 + int(random_.index(size_t(n_ - 1)));
  a.tail(n_ - cut).swap(b.tail(n_ - cut));
}

void GeneticAlgorithm::crossover(Eigen::VectorXd& a, Eigen::VectorXd& b) {
  if (random_.uniform() >= options_.crossover_rate) return;
  if (options_.crossover == GaOptions::Crossover::Sbx) sbx(a, b);
  else singlePoint(a, b);
}

// Polynomial mutation with bounds (Deb & Goyal 1996; the NSGA-II variant using both distances).
double GeneticAlgorithm::polynomialStep(double x, double lo, double hi) {
  const double eta = options_.mutation_eta, power = 1.0 / (eta + 1.0);
  const double d1 = (x - lo) / (hi - lo), d2 = (hi - x) / (hi - lo);
  const double u = random_.uniform();
  double dq;
  if (u <= 0.5) {
    dq = std::pow(2.0 * u + (1.0 - 2.0 * u) * std::pow(1.0 - d1, eta + 1.0), power) - 1.0;
  } else {
    dq = 1.0 - std::pow(2.0 * (1.0 - u) + 2.0 * (u - 0.5) * std::pow(1.0 - d2, eta + 1.0), power);
  }
  return x + dq * (hi - lo);
}

void GeneticAlgorithm::mutate(Eigen::VectorXd& x) {
  for (int j = 0; j < n_; ++j) {
    if (random_.uniform() >= mutation_rate_) continue;
    const double lo = bounds_.x_lo[j], hi = bounds_.x_hi[j];
    if (!(hi > lo)) continue;
    const double y = options_.mutation == GaOptions::Mutation::Polynomial
                         ? polynomialStep(x[j], lo, hi)
                         : x[j] + options_.gaussian_sigma * (hi - lo) * random_.normal();
    x[j] = std::clamp(y, lo, hi);
  }
}

// Ranks `population`, puts its elite into `next` and returns the (unevaluated) children that
// fill the rest.
Island GeneticAlgorithm::breed(Island& population, Island& next) {
  // Stable: equal individuals keep their order, so ranking never depends on sort internals.
  std::stable_sort(population.begin(), population.end(),
                   [this](const Individual& a, const Individual& b) { return better(a, b); });
  next.assign(population.begin(), population.begin() + options_.elite);
  Island children;
  const size_t wanted = population.size() - next.size();
  while (children.size() < wanted) {
    Eigen::VectorXd a = tournament(population).x, b = tournament(population).x;
    crossover(a, b);
    mutate(a);
    mutate(b);
    children.push_back({std::move(a)});
    if (children.size() < wanted) children.push_back({std::move(b)});
  }
  return children;
}

std::vector<Island> GeneticAlgorithm::nextGeneration(std::vector<Island> islands) {
  std::vector<Island> next(islands.size()), children(islands.size());
  for (size_t k = 0; k < islands.size(); ++k) children[k] = breed(islands[k], next[k]);
  evaluate(children);
  for (size_t k = 0; k < islands.size(); ++k)
    next[k].insert(next[k].end(), std::make_move_iterator(children[k].begin()),
                   std::make_move_iterator(children[k].end()));
  return next;
}

// Ring migration: copies of each island's best replace the next island's worst. Emigrants are
// chosen before any island receives, so the result does not depend on the visiting order.
void GeneticAlgorithm::migrate(std::vector<Island>& islands) {
  const auto m = std::ptrdiff_t(options_.migrants());
  const auto by_rank = [this](const Individual& a, const Individual& b) { return better(a, b); };
  std::vector<Island> emigrants;
  for (Island& island : islands) {
    std::stable_sort(island.begin(), island.end(), by_rank);
    emigrants.emplace_back(island.begin(), island.begin() + m);
  }
  for (size_t k = 0; k < islands.size(); ++k) {
    Island& receiver = islands[(k + 1) % islands.size()];
    std::copy(emigrants[k].begin(), emigrants[k].end(), receiver.end() - m);
  }
  ++migrations_;
}

// Appends the generation's history entry; false when the progress callback asks to stop.
bool GeneticAlgorithm::record(int generation) {
  history_.push_back({generation, best_.objective, best_.violation, evaluations_, secondsSince(start_)});
  return !progress_ || progress_(history_.back());
}

SolveStatus GeneticAlgorithm::finalStatus() const {
  if (targetReached()) return SolveStatus::Solved;
  if (feasible(best_)) return SolveStatus::Feasible;
  return failures_ == evaluations_ ? SolveStatus::EvaluationFailed : SolveStatus::MaxIterations;
}

SolveResult GeneticAlgorithm::run(SolveResult result) {
  std::vector<Island> islands = initialPopulation();
  evaluate(islands);
  bool go_on = record(0);
  int generation = 0;
  while (go_on && !targetReached() && generation < options_.generations) {
    islands = nextGeneration(std::move(islands));
    go_on = record(++generation);
    if (options_.migrants() > 0 && generation % options_.migration_interval == 0) migrate(islands);
  }
  result.status = finalStatus();
  const std::string island_text = islands.size() > 1
                                      ? ", " + std::to_string(islands.size()) + " islands, " +
                                            std::to_string(migrations_) + " migration(s)"
                                      : "";
  result.message = "GA: " + std::to_string(generation) + " generation(s)" + island_text +
                   (targetReached() ? ", target objective reached" : "") +
                   (!go_on ? ", stopped by the progress callback" : "") +
                   (feasible(best_) ? "" : ", no feasible individual found") +
                   (failures_ > 0 ? "; " + std::to_string(failures_) +
                                        " evaluation(s) failed, the first: " + first_failure_
                                  : "");
  result.x = best_.x;
  result.objective = std::isfinite(best_.violation) ? best_.objective : std::nan("");  // NaN: all failed
  result.max_violation = best_.violation;
  result.iterations = generation;
  result.evaluations = evaluations_;
  result.history = std::move(history_);
  result.wall_time_s = secondsSince(start_);
  return result;
}

SolveResult invalid(SolveResult result, const std::string& why) {
  result.status = SolveStatus::InvalidProblem;
  result.message = "GA: " + why;
  return result;
}

}  // namespace

SolveResult solveWithGa(const NlpProblem& problem, const SolverSpec& spec, const ProgressCallback& progress) {
  SolveResult result;
  result.optimizer = spec.name.empty() ? "ga" : spec.name;
  if (const std::string error = checkProblem(problem); !error.empty()) return invalid(result, error);
  result.x = problem.startPoint();
  GaOptions options;
  try {
    options = GaOptions::fromOptions(spec.options);
  } catch (const std::invalid_argument& e) {
    return invalid(result, e.what());
  }
  const ProblemBounds bounds = ProblemBounds::of(problem);
  if (!bounds.x_lo.allFinite() || !bounds.x_hi.allFinite()) {
    return invalid(result, "every variable needs finite bounds (the initial population is uniform in them)");
  }
  return GeneticAlgorithm(problem, spec, options, progress).run(std::move(result));
}

}  // namespace flexplan
