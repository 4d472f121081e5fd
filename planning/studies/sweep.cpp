#include "planning/studies/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "planning/io/gnuplot.hpp"
#include "planning/nlp/nlp_tools.hpp"
#include "planning/robots/planning_problem.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

// =============================================================================================
// --grid arguments

namespace {

constexpr int kMaxCases = 100000;  // every case's resolved document is kept in memory
constexpr int kMaxJobs = 256;
constexpr const char* kManifest = "sweep.json";
constexpr const char* kCsv = "sweep.csv";
constexpr int kManifestFormat = 1;

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

/// Splits at `separator` outside [], {} and quotes, so YAML flow values stay whole.
std::vector<std::string> splitTopLevel(const std::string& text, char separator) {
  std::vector<std::string> parts(1);
  int depth = 0;
  char quote = 0;
  for (char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == separator && depth == 0) {
      parts.emplace_back();
      continue;
    }
    parts.back() += c;
  }
  return parts;
}

std::optional<double> parseNumber(const std::string& text) {
  const std::string t = trimmed(text);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

[[noreturn]] void badGrid(const std::string& argument, const std::string& what) {
  throw std::invalid_argument(fmt::format("--grid '{}': {}", argument, what));
}

/// 12 significant digits: 0.1:0.3:3 gives 0.2, not 0.20000000000000001.
std::string rangeValue(double v) { return fmt::format("{:.12g}", v); }

SweepAxis parseRange(const std::string& argument, const std::string& key,
                     const std::vector<std::string>& parts) {
  const char* expected = "expected KEY=LO:HI:N or KEY=LO:HI:N:log";
  if (parts.size() != 3 && parts.size() != 4)
    badGrid(argument, fmt::format("{}, got {} ':'-separated fields", expected, parts.size()));
  const std::optional<double> lo = parseNumber(parts[0]), hi = parseNumber(parts[1]);
  if (!lo)
    badGrid(argument, fmt::format("{}; LO must be a finite number, got '{}'", expected, parts[0]));
  if (!hi)
    badGrid(argument, fmt::format("{}; HI must be a finite number, got '{}'", expected, parts[1]));
  const std::optional<double> n = parseNumber(parts[2]);
  if (!n || *n != std::floor(*n) || *n < 2 || *n > kMaxCases)
    badGrid(argument, fmt::format("{}; N must be an integer in [2, {}], got '{}'", expected,
                                  kMaxCases, parts[2]));
  const bool log = parts.size() == 4;
  if (log && trimmed(parts[3]) != "log")
    badGrid(argument,
            fmt::format("{}; the fourth field must be 'log', got '{}'", expected, parts[3]));
  if (log && !(*lo > 0 && *hi > 0))
    badGrid(argument,
            fmt::format("a log range needs LO > 0 and HI > 0, got LO = {} and HI = {}", *lo, *hi));

  SweepAxis axis;
  axis.key = key;
  axis.spacing = log ? SweepAxis::Spacing::Log : SweepAxis::Spacing::Linear;
  const int count = static_cast<int>(*n);
  for (int i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) / (count - 1);
    double v =
        log ? std::exp(std::log(*lo) + t * (std::log(*hi) - std::log(*lo))) : *lo + t * (*hi - *lo);
    if (i == 0) v = *lo;  // both ends exactly as given
    if (i == count - 1) v = *hi;
    axis.values.push_back(rangeValue(v));
  }
  return axis;
}

}  // namespace

SweepAxis parseGridArgument(const std::string& argument) {
  const auto equals = argument.find('=');
  if (equals == std::string::npos)
    badGrid(argument, "expected KEY=V1,V2,..., KEY=LO:HI:N or KEY=LO:HI:N:log (no '=')");
  const std::string key = trimmed(argument.substr(0, equals));
  const std::string spec = argument.substr(equals + 1);
  if (key.empty()) badGrid(argument, "the key path before '=' is empty");
  if (trimmed(spec).empty()) badGrid(argument, "no values after '='");

  const std::vector<std::string> items = splitTopLevel(spec, ',');
  if (items.size() == 1) {
    const std::vector<std::string> fields = splitTopLevel(spec, ':');
    if (fields.size() > 1) return parseRange(argument, key, fields);
  }
  SweepAxis axis;
  axis.key = key;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string value = trimmed(items[i]);
    if (value.empty())
      badGrid(argument, fmt::format("value {} of {} is empty", i + 1, items.size()));
    axis.values.push_back(value);
  }
  return axis;
}

// =============================================================================================
// Cases and options

namespace {

std::string caseId(int index, int total) {
  int digits = 1;
  for (int t = std::max(total - 1, 0); t >= 10; t /= 10) ++digits;
  return fmt::format("{:0{}}", index, std::max(4, digits));
}

std::string lengths(const std::vector<SweepAxis>& axes) {
  std::string s;
  for (const SweepAxis& a : axes)
    s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", a.values.size(), a.key);
  return s;
}

}  // namespace

std::vector<SweepCase> sweepCases(const std::vector<SweepAxis>& axes, bool zip) {
  if (axes.empty()) throw std::invalid_argument("sweep: no --grid axis given");
  long long total = zip ? static_cast<long long>(axes.front().values.size()) : 1;
  for (const SweepAxis& a : axes) {
    if (a.values.empty()) throw std::invalid_argument(fmt::format("--grid {}: no values", a.key));
    if (zip && a.values.size() != axes.front().values.size())
      throw std::invalid_argument(fmt::format(
          "--zip: every --grid needs the same number of values, got {}", lengths(axes)));
    if (!zip) total *= static_cast<long long>(a.values.size());
    if (total > kMaxCases)
      throw std::invalid_argument(
          fmt::format("sweep: more than {} cases ({})", kMaxCases, lengths(axes)));
  }
  std::vector<SweepCase> cases(static_cast<std::size_t>(total));
  for (int index = 0; index < static_cast<int>(total); ++index) {
    SweepCase& c = cases[static_cast<std::size_t>(index)];
    c.index = index;
    c.id = caseId(index, static_cast<int>(total));
    c.values.resize(axes.size());
    // Product: mixed-radix digits of the index, the last axis fastest.
    long long rest = index;
    for (std::size_t j = axes.size(); j-- > 0;) {
      const auto len = static_cast<long long>(axes[j].values.size());
      const long long digit = zip ? index : rest % len;
      if (!zip) rest /= len;
      c.values[j] = axes[j].values[static_cast<std::size_t>(digit)];
    }
    for (std::size_t j = 0; j < axes.size(); ++j)
      c.overrides.push_back(axes[j].key + "=" + c.values[j]);
  }
  return cases;
}

void SweepOptions::validate() const {
  std::set<std::string> keys;
  for (const SweepAxis& a : axes) {
    if (a.key.empty()) throw std::invalid_argument("--grid: an axis has an empty key path");
    if (!keys.insert(a.key).second)
      throw std::invalid_argument(
          fmt::format("--grid {}: the key is swept twice; give its values in one --grid", a.key));
  }
  sweepCases(axes, zip);  // no axes, empty axes, zip lengths, size
  if (jobs < 1 || jobs > kMaxJobs)
    throw std::invalid_argument(
        fmt::format("-j: expected a number of jobs in [1, {}], got {}", kMaxJobs, jobs));
}

// =============================================================================================
// sweep.csv

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csvNumber(double v) { return fmt::format("{:.10g}", v); }

std::vector<std::string> csvHeader(const std::vector<std::string>& keys) {
  std::vector<std::string> h{"case"};
  h.insert(h.end(), keys.begin(), keys.end());
  for (const char* c : {"status", "objective", "violation", "evaluations", "wall_s", "folder"})
    h.push_back(c);
  return h;
}

std::string csvLine(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) line.push_back(',');
    line.append(csvField(fields[i]));  // appended: GCC 12 warns falsely on "," + std::string
  }
  line.push_back('\n');
  return line;
}

/// RFC 4180 records of `text` (quoted fields may hold commas, quotes and line breaks).
std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c != '"')
        field += c;
      else if (i + 1 < text.size() && text[i + 1] == '"')
        field += text[++i];
      else
        quoted = false;
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n') {
      record.push_back(std::move(field));
      records.push_back(std::move(record));
      record.clear();
      field.clear();
      any = false;
    } else if (c != '\r') {
      field += c;
      any = true;
    }
  }
  if (any || !field.empty()) {
    record.push_back(std::move(field));
    records.push_back(std::move(record));
  }
  return records;
}

bool isSuccessStatus(const std::string& status) {
  return status == toString(SolveStatus::Solved) || status == toString(SolveStatus::Feasible) ||
         status == "simulated";
}

double csvDouble(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? std::numeric_limits<double>::quiet_NaN() : v;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string sweepCsvText(const std::vector<std::string>& keys, const std::vector<SweepRow>& rows) {
  std::string text = csvLine(csvHeader(keys));
  for (const SweepRow& r : rows) {
    std::vector<std::string> fields{r.sweep_case.id};
    fields.insert(fields.end(), r.sweep_case.values.begin(), r.sweep_case.values.end());
    fields.push_back(r.status);
    fields.push_back(csvNumber(r.objective));
    fields.push_back(csvNumber(r.violation));
    fields.push_back(std::to_string(r.evaluations));
    fields.push_back(fmt::format("{:.3f}", r.wall_s));
    fields.push_back(r.folder);
    text += csvLine(fields);
  }
  return text;
}

// =============================================================================================
// Preparation: every case's document loaded and posed before anything runs

namespace {

struct PreparedSweep {
  std::string problem_name;
  std::string base_hash;
  std::vector<std::string> keys;
  std::vector<SweepCase> cases;
  std::vector<ProblemSpec> specs;  ///< one per case
  fs::path dir;
};

/// The --optimizer of `solve`: another optimizer than the file's starts from its own defaults,
/// because optimizer.options belong to one back-end; --set optimizer.options.* still apply.
std::vector<std::string> baseSets(const std::string& text, const std::string& path,
                                  const std::vector<std::string>& base,
                                  const std::string& optimizer) {
  if (optimizer.empty()) return base;
  std::vector<std::string> sets;
  if (loadProblemText(text, path, base).optimizer.name != optimizer)
    sets = {"optimizer.name=" + optimizer, "optimizer.options={}"};
  sets.insert(sets.end(), base.begin(), base.end());
  sets.push_back("optimizer.name=" + optimizer);
  return sets;
}

std::string caseLabel(const SweepCase& c) {
  std::string s;
  for (const std::string& o : c.overrides) s += (s.empty() ? "" : ", ") + o;
  return s;
}

ProblemSpec prepareCase(const std::string& text, const std::string& path,
                        const std::vector<std::string>& base, const SweepCase& c, bool simulate) {
  std::vector<std::string> sets = base;
  sets.insert(sets.end(), c.overrides.begin(), c.overrides.end());
  try {
    ProblemSpec spec = loadProblemText(text, path, sets);
    if (!simulate) spec.optimizer.validate();
    makePlanningProblem(spec)->startPoint();  // posable, initial_guess names valid
    return spec;
  } catch (const std::exception& e) {
    throw std::invalid_argument(
        fmt::format("sweep case {} ({}): {}", c.id, caseLabel(c), e.what()));
  }
}

PreparedSweep prepare(const std::string& path, const std::vector<std::string>& base_overrides,
                      const SweepOptions& options) {
  options.validate();
  const std::string text = readText(path);
  if (text.empty() && !fs::exists(path))
    throw std::invalid_argument(fmt::format("sweep: problem file {} not found", path));
  PreparedSweep p;
  const std::vector<std::string> base = baseSets(text, path, base_overrides, options.optimizer);
  const ProblemSpec base_spec = loadProblemText(text, path, base);
  p.problem_name = base_spec.name;
  p.base_hash = problemHash(base_spec);
  for (const SweepAxis& a : options.axes) p.keys.push_back(a.key);
  p.cases = sweepCases(options.axes, options.zip);
  p.specs.reserve(p.cases.size());
  for (const SweepCase& c : p.cases)
    p.specs.push_back(prepareCase(text, path, base, c, options.simulate));
  p.dir = options.out_dir.empty() ? fs::path("results") / p.problem_name / "sweep"
                                  : fs::path(options.out_dir);
  return p;
}

// =============================================================================================
// Identity (sweep.json) and resume

json manifestJson(const PreparedSweep& p, const SweepOptions& o, const std::string& path,
                  const std::vector<std::string>& base_overrides) {
  json axes = json::array();
  for (const SweepAxis& a : o.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  return {{"format", kManifestFormat},
          {"problem", p.problem_name},
          {"source", path},
          {"problem_hash", p.base_hash},
          {"mode", o.simulate ? "simulate" : "solve"},
          {"zip", o.zip},
          {"axes", axes},
          {"cases", p.cases.size()},
          {"base_overrides", base_overrides},
          {"optimizer", o.optimizer}};
}

/// "key=v1,v2 key2=..." of a manifest's axes, for messages.
std::string axesText(const json& axes) {
  std::string s;
  if (!axes.is_array()) return "none";
  for (const json& a : axes) {
    std::string values;
    if (a.contains("values") && a["values"].is_array())
      for (const json& v : a["values"]) {
        if (!values.empty()) values.push_back(',');
        values.append(v.is_string() ? v.get<std::string>() : v.dump());
      }
    s.append(s.empty() ? "--grid " : " --grid ")
        .append(a.value("key", std::string("?")))
        .append("=")
        .append(values);
  }
  return s;
}

/// What differs between two manifests in the fields that define a sweep; empty when equal.
std::string identityDifference(const json& old, const json& now) {
  std::vector<std::string> diffs;
  auto field = [&](const char* key) { return old.contains(key) ? old[key] : json(); };
  if (field("format") != now["format"]) diffs.push_back("the sweep.json format");
  if (field("problem_hash") != now["problem_hash"])
    diffs.push_back("the problem (file, --set or --optimizer: hash " +
                    field("problem_hash").dump() + " then, " + now["problem_hash"].dump() +
                    " now)");
  if (field("mode") != now["mode"]) diffs.push_back("the mode (" + field("mode").dump() + " then)");
  if (field("zip") != now["zip"]) diffs.push_back("--zip");
  if (field("axes") != now["axes"])
    diffs.push_back("the --grid axes (" + axesText(field("axes")) + " then)");
  std::string s;
  for (const auto& d : diffs) s += (s.empty() ? "" : "; ") + d;
  return s;
}

void discardOldResults(const fs::path& dir) {
  std::error_code ec;
  fs::remove_all(dir / "cases", ec);
  for (const char* name : {kCsv, kManifest, "sweep.png", "sweep.gp", "sweep_plot.dat"})
    fs::remove(dir / name, ec);
}

/// Rows of a previous run of the same sweep that can be kept: the case's values match and its
/// run folder has a summary.json.
std::vector<std::optional<SweepRow>> resumableRows(const PreparedSweep& p) {
  std::vector<std::optional<SweepRow>> rows(p.cases.size());
  const std::vector<std::vector<std::string>> records = parseCsv(readText(p.dir / kCsv));
  const std::vector<std::string> header = csvHeader(p.keys);
  if (records.empty() || records.front() != header) return rows;
  std::map<std::string, int> by_id;
  for (const SweepCase& c : p.cases) by_id[c.id] = c.index;
  const std::size_t k = p.keys.size();
  for (std::size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& f = records[r];
    if (f.size() != header.size()) continue;
    const auto it = by_id.find(f[0]);
    if (it == by_id.end()) continue;
    const SweepCase& c = p.cases[static_cast<std::size_t>(it->second)];
    if (!std::equal(c.values.begin(), c.values.end(), f.begin() + 1)) continue;
    SweepRow row;
    row.sweep_case = c;
    row.status = f[k + 1];
    row.success = isSuccessStatus(row.status);
    row.objective = csvDouble(f[k + 2]);
    row.violation = csvDouble(f[k + 3]);
    row.evaluations = std::strtol(f[k + 4].c_str(), nullptr, 10);
    row.wall_s = csvDouble(f[k + 5]);
    row.folder = f[k + 6];
    if (row.folder != "cases/" + c.id || !fs::exists(p.dir / row.folder / "summary.json")) continue;
    rows[static_cast<std::size_t>(c.index)] = std::move(row);
  }
  return rows;
}

// =============================================================================================
// One case

RunRecord recordOf(const PlanningProblem& problem, const Eigen::VectorXd& x) {
  try {
    return problem.record(x);
  } catch (const std::exception& e) {
    RunRecord failed;
    failed.ok = false;
    failed.message = e.what();
    return failed;
  }
}

struct CaseContext {
  const SweepOptions& options;
  const fs::path& dir;
  const SweepStopRequest& stop;
};

struct CaseOutcome {
  std::optional<SweepRow> row;        ///< empty: stopped before it finished
  std::vector<std::string> warnings;  ///< case plots
};

SolveResult solveCase(const PlanningProblem& problem, const ProblemSpec& spec,
                      const CaseContext& ctx, bool& stopped) {
  SolverSpec run_spec = spec.optimizer;
  const bool parallel = ctx.options.jobs > 1;
  if (parallel) runSingleThreaded(run_spec);
  const ProgressCallback progress = [&](const HistoryEntry&) {
    if (ctx.stop && ctx.stop()) stopped = true;
    return !stopped;
  };
  try {
    return solve(problem, run_spec, progress);
  } catch (const std::exception& e) {
    // The model threw (solve() rethrows after the back-end returned): a result, not a crash of
    // the whole sweep; the case is recorded as SolverError with the message in summary.json.
    SolveResult failed;
    failed.status = SolveStatus::SolverError;
    failed.optimizer = run_spec.name;
    failed.message = e.what();
    return failed;
  }
}

/// The start point simulated into `folder` (summary.json, trajectory.csv); fills row's numbers.
RunRecord simulateInto(const fs::path& folder, const PlanningProblem& problem,
                       const ProblemSpec& spec, SweepRow& row) {
  const Eigen::VectorXd x = problem.startPoint();
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  RunRecord record = recordOf(problem, x);
  row.objective = eval.ok ? eval.objective : std::numeric_limits<double>::quiet_NaN();
  row.violation = maxViolation(problem, x, eval);
  row.evaluations = 1;
  row.status = eval.ok && record.ok ? "simulated" : "failed";
  if (record.table.rows() > 0) writeTrajectoryCsv(folder, record);
  writeSimulationSummaryJson(folder, makeRunContext("simulate", spec, problem.variableNames()), x,
                             record);
  return record;
}

/// The run folder of a finished solve (summary.json, history.csv, trajectory.csv of result.x);
/// fills row's numbers.
RunRecord recordSolve(const fs::path& folder, const PlanningProblem& problem,
                      const ProblemSpec& spec, const SolveResult& result, SweepRow& row) {
  RunRecord record;
  if (result.x.size() == problem.numVariables()) {
    record = recordOf(problem, result.x);
  } else {
    record.ok = false;
    record.message = "the solver returned no point to simulate";
  }
  row.objective = result.objective;
  row.violation = result.max_violation;
  row.evaluations = result.evaluations;
  row.status = toString(result.status);
  if (record.table.rows() > 0) writeTrajectoryCsv(folder, record);
  writeHistoryCsv(folder, result);
  writeSummaryJson(folder, makeRunContext("solve", spec, problem.variableNames()), result, record);
  return record;
}

CaseOutcome runCase(const SweepCase& c, const ProblemSpec& spec, const CaseContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = ctx.dir / "cases" / c.id;
  std::error_code ec;
  fs::remove_all(folder, ec);  // what a killed run left (e.g. *.tmp) must not survive
  if (ec)
    throw std::runtime_error(fmt::format("cannot clear {}: {}", folder.string(), ec.message()));

  const auto problem = makePlanningProblem(spec);
  SweepRow row;
  row.sweep_case = c;
  row.folder = "cases/" + c.id;
  RunRecord record;
  SolveResult result;
  if (ctx.options.simulate) {
    record = simulateInto(folder, *problem, spec, row);
  } else {
    bool stopped = false;
    result = solveCase(*problem, spec, ctx, stopped);
    if (stopped) return {};  // not finished: nothing of it is recorded
    record = recordSolve(folder, *problem, spec, result, row);
  }
  row.success = isSuccessStatus(row.status);
  CaseOutcome outcome;
  if (ctx.options.case_plots)
    outcome.warnings =
        writePlots(folder, record, ctx.options.simulate ? nullptr : &result).warnings;
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.row = std::move(row);
  return outcome;
}

// =============================================================================================
// The run: workers take cases in order; finished rows go to sweep.csv under one lock

class SweepRun {
 public:
  SweepRun(const PreparedSweep& p, const SweepOptions& o, const SweepProgressCallback& progress,
           const SweepStopRequest& stop, std::vector<std::optional<SweepRow>> rows)
      : prepared_(p), options_(o), progress_(progress), stop_(stop), rows_(std::move(rows)) {
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (!rows_[i])
        pending_.push_back(static_cast<int>(i));
      else
        ++resumed_;
    }
  }

  /// Runs the pending cases on options.jobs threads; rethrows the first fatal error.
  void run() {
    report();
    const std::size_t workers = std::min(pending_.size(), static_cast<std::size_t>(options_.jobs));
    if (workers <= 1) {
      work();
    } else {
      std::vector<std::thread> pool;
      for (std::size_t w = 0; w < workers; ++w) pool.emplace_back([this] { work(); });
      for (std::thread& t : pool) t.join();
    }
    if (fatal_) std::rethrow_exception(fatal_);
  }

  SweepReport result() const {
    SweepReport r;
    r.dir = prepared_.dir.string();
    r.problem_name = prepared_.problem_name;
    r.keys = prepared_.keys;
    r.total = static_cast<int>(rows_.size());
    r.resumed = resumed_;
    r.ran = ran_;
    r.rows = finishedRows();
    for (const SweepRow& row : r.rows) r.failures += row.success ? 0 : 1;
    r.interrupted = stopped_ && !r.complete();
    r.notes = notes_;
    return r;
  }

  void writeCsv() const {
    writeFileAtomic(prepared_.dir, kCsv, sweepCsvText(prepared_.keys, finishedRows()));
  }

 private:
  std::vector<SweepRow> finishedRows() const {
    std::vector<SweepRow> out;
    for (const auto& r : rows_)
      if (r) out.push_back(*r);
    return out;
  }

  bool stopRequested() const { return stop_ && stop_(); }

  /// The next case to run, or -1 when there is none or the sweep stops.
  int take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (fatal_ || next_ >= pending_.size()) return -1;
    if (stopRequested()) {
      stopped_ = true;
      return -1;
    }
    ++running_;
    const int index = pending_[next_++];
    report();
    return index;
  }

  void work() {
    for (int index; (index = take()) >= 0;) {
      const auto i = static_cast<std::size_t>(index);
      try {
        const CaseContext ctx{options_, prepared_.dir, stop_};
        CaseOutcome outcome = runCase(prepared_.cases[i], prepared_.specs[i], ctx);
        finish(i, std::move(outcome));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        --running_;
        if (!fatal_) fatal_ = std::current_exception();
        return;
      }
    }
  }

  void finish(std::size_t i, CaseOutcome outcome) {
    std::lock_guard<std::mutex> lock(mutex_);
    --running_;
    for (std::string& w : outcome.warnings) {
      w = fmt::format("case {}: {}", prepared_.cases[i].id, w);
      if (notes_.size() < 20) notes_.push_back(std::move(w));  // one broken gnuplot, not 1000 lines
    }
    if (!outcome.row) {
      stopped_ = true;  // asked to stop mid-solve: not finished, runs again on resume
      report();
      return;
    }
    rows_[i] = std::move(outcome.row);
    ++ran_;
    writeCsv();  // throws to work(): a sweep that cannot record its results stops
    report();
  }

  void report() const {
    if (!progress_) return;
    SweepProgress s;
    s.total = static_cast<int>(rows_.size());
    for (const auto& r : rows_) {
      if (!r) continue;
      ++s.finished;
      s.failures += r->success ? 0 : 1;
    }
    s.resumed = resumed_;
    s.running = running_;
    s.elapsed_s = secondsSince(start_);
    // Throughput of this run (so -j is accounted for): remaining cases at the rate seen so far.
    if (ran_ > 0) s.eta_s = s.elapsed_s / ran_ * (s.total - s.finished);
    progress_(s);
  }

  const PreparedSweep& prepared_;
  const SweepOptions& options_;
  const SweepProgressCallback& progress_;
  const SweepStopRequest& stop_;
  std::vector<std::optional<SweepRow>> rows_;
  std::vector<int> pending_;
  std::size_t next_ = 0;
  int resumed_ = 0, ran_ = 0, running_ = 0;
  bool stopped_ = false;
  std::exception_ptr fatal_;
  std::vector<std::string> notes_;
  std::mutex mutex_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Resumes, starts fresh or refuses, per the manifest in the sweep directory; writes the new one.
std::vector<std::optional<SweepRow>> openSweepDir(const PreparedSweep& p, const SweepOptions& o,
                                                  const json& manifest,
                                                  std::vector<std::string>& notes) {
  const fs::path manifest_path = p.dir / kManifest;
  bool resume = false;
  if (fs::exists(manifest_path)) {
    json old;
    try {
      old = json::parse(readText(manifest_path));
    } catch (const json::exception&) {
      old = json::object();
    }
    const std::string difference = identityDifference(old, manifest);
    if (!difference.empty() && !o.fresh)
      throw std::invalid_argument(
          fmt::format("sweep: {} holds the results of a different sweep (it differs in {}); "
                      "rerun with --fresh to discard them, or choose another --out",
                      p.dir.string(), difference));
    if (o.fresh) {
      discardOldResults(p.dir);
      notes.push_back(fmt::format("--fresh: discarded the earlier results in {}", p.dir.string()));
    }
    resume = !o.fresh;
  } else if (o.fresh) {
    discardOldResults(p.dir);
  }
  std::error_code ec;
  fs::remove(p.dir / (std::string(kCsv) + ".tmp"), ec);  // a killed run's half-written table
  writeFileAtomic(p.dir, kManifest, manifest.dump(2) + "\n");
  return resume ? resumableRows(p) : std::vector<std::optional<SweepRow>>(p.cases.size());
}

}  // namespace

SweepReport runSweep(const std::string& problem_path,
                     const std::vector<std::string>& base_overrides, const SweepOptions& options,
                     const SweepProgressCallback& progress, const SweepStopRequest& stop) {
  const PreparedSweep prepared = prepare(problem_path, base_overrides, options);
  std::vector<std::string> notes;
  const json manifest = manifestJson(prepared, options, problem_path, base_overrides);
  SweepRun run(prepared, options, progress, stop, openSweepDir(prepared, options, manifest, notes));
  run.writeCsv();  // the table of what is finished exists from the start
  run.run();
  SweepReport report = run.result();
  report.notes.insert(report.notes.begin(), notes.begin(), notes.end());
  return report;
}

// =============================================================================================
// sweep.png

namespace {

/// Positions of an axis's values on the plot: the numbers themselves when every value is one,
/// else 0, 1, 2, ... with the values as tick labels.
struct PlotAxis {
  const SweepAxis* axis = nullptr;
  std::size_t column = 0;  ///< index into SweepCase::values
  bool numeric = true;
  std::vector<double> position;  ///< per value
  double positionOf(const std::string& value) const {
    const auto it = std::find(axis->values.begin(), axis->values.end(), value);
    return position[static_cast<std::size_t>(it - axis->values.begin())];
  }
};

PlotAxis plotAxis(const std::vector<SweepAxis>& axes, std::size_t column) {
  PlotAxis p;
  p.axis = &axes[column];
  p.column = column;
  for (const std::string& v : p.axis->values) p.numeric = p.numeric && parseNumber(v).has_value();
  for (std::size_t i = 0; i < p.axis->values.size(); ++i)
    p.position.push_back(p.numeric ? *parseNumber(p.axis->values[i]) : static_cast<double>(i));
  return p;
}

std::string ticsCommand(const char* which, const PlotAxis& a) {
  if (a.numeric) return fmt::format("set {}tics\n", which);
  std::string tics;
  for (std::size_t i = 0; i < a.axis->values.size(); ++i)
    tics += fmt::format("{}{} {}", i ? ", " : "", gpString(a.axis->values[i]), i);
  return fmt::format("set {}tics ({})\n", which, tics);
}

/// Line: x, objective, success. Failed cases drawn as crosses.
std::string lineScript(const SweepReport& r, const PlotAxis& x, std::string& data) {
  bool any_failed = false;
  for (const SweepRow& row : r.rows) {
    if (!std::isfinite(row.objective)) continue;
    any_failed = any_failed || !row.success;
    data += fmt::format("{:.12g} {:.12g} {}\n", x.positionOf(row.sweep_case.values[x.column]),
                        row.objective, row.success ? 1 : 0);
  }
  std::string s =
      fmt::format("set xlabel {}\nset ylabel \"objective\"\nset grid\n", gpString(x.axis->key));
  s += ticsCommand("x", x);
  if (x.numeric) s += "set format x \"%g\"\nset autoscale xfix\nset offsets graph 0.03, graph 0.03\n";
  else s += fmt::format("set xrange [-0.5:{}]\n", x.axis->values.size() - 0.5);
  if (x.axis->spacing == SweepAxis::Spacing::Log) s += "set logscale x\n";
  s += "plot \"sweep_plot.dat\" using 1:($3 == 1 ? $2 : NaN) with linespoints pt 7 lw 2 "
       "lc rgb \"#1f77b4\" title \"solved / feasible\"";
  if (any_failed)
    s += ", \"\" using 1:($3 == 1 ? NaN : $2) with points pt 2 ps 2 lw 2 lc rgb \"#c0392b\" "
         "title \"not solved\"";
  return s + "\n";
}

/// Heat map on the grid of value indices (cells are cases), coloured by the objective of the
/// successful cases, each labelled with its objective; failed cases grey, labelled with status.
std::string heatMapScript(const SweepReport& r, const PlotAxis& x, const PlotAxis& y,
                          std::string& data) {
  auto index = [](const PlotAxis& a, const std::string& v) {
    return std::find(a.axis->values.begin(), a.axis->values.end(), v) - a.axis->values.begin();
  };
  for (const SweepRow& row : r.rows) {
    const std::string label =
        std::isfinite(row.objective) ? fmt::format("{:.4g}", row.objective) : "-";
    data += fmt::format("{} {} {:.12g} {} {}\n", index(x, row.sweep_case.values[x.column]),
                        index(y, row.sweep_case.values[y.column]),
                        std::isfinite(row.objective) ? row.objective : 0.0, row.success ? 1 : 0,
                        gpString(row.success ? label : label + " (" + row.status + ")"));
  }
  auto indexTics = [](const char* which, const PlotAxis& a) {
    std::string tics;
    for (std::size_t i = 0; i < a.axis->values.size(); ++i)
      tics += fmt::format("{}{} {}", i ? ", " : "", gpString(a.axis->values[i]), i);
    return fmt::format("set {}tics ({})\n", which, tics);
  };
  std::string s = fmt::format("set xlabel {}\nset ylabel {}\nset cblabel \"objective\"\n",
                              gpString(x.axis->key), gpString(y.axis->key));
  s += indexTics("x", x) + indexTics("y", y);
  s += fmt::format("set xrange [-0.5:{}]\nset yrange [-0.5:{}]\n", x.axis->values.size() - 0.5,
                   y.axis->values.size() - 0.5);
  s += "set palette rgbformulae 33,13,10\nset style fill solid 1.0 noborder\n"
       "set style textbox opaque noborder\n";
  // Colour only for successful cases: an infeasible point's objective is not comparable.
  s += "plot \"sweep_plot.dat\" using 1:2:(0.5):(0.5):($4 == 1 ? $3 : NaN) with boxxyerror lc "
       "palette notitle, "
       "\"\" using 1:($4 == 1 ? NaN : $2):(0.5):(0.5) with boxxyerror lc rgb \"#bbbbbb\" notitle, "
       "\"\" using 1:2:5 with labels boxed font \",10\" notitle\n";
  return s;
}

}  // namespace

PlotReport writeSweepPlot(const SweepReport& report, const std::vector<SweepAxis>& axes, bool zip) {
  PlotReport out;
  try {
    std::vector<std::size_t> varying;
    for (std::size_t j = 0; j < axes.size(); ++j)
      if (axes[j].values.size() > 1) varying.push_back(j);
    if (zip && varying.size() > 1)
      varying.erase(varying.begin() + 1, varying.end());  // zipped axes move together
    if (report.rows.empty()) {
      out.warnings.push_back("--plot: no finished case to plot");
      return out;
    }
    if (varying.empty() || varying.size() > 2) {
      out.warnings.push_back(
          fmt::format("--plot: {} swept keys vary; the plot shows one or two", varying.size()));
      return out;
    }
    const fs::path dir = report.dir;
    std::string data;
    const PlotAxis x = plotAxis(axes, varying[0]);
    std::string body = varying.size() == 1
                           ? lineScript(report, x, data)
                           : heatMapScript(report, x, plotAxis(axes, varying[1]), data);
    std::string title = fmt::format("{}: objective, {} of {} cases", report.problem_name,
                                    report.rows.size(), report.total);
    if (zip && axes.size() > 1) title += " (zipped with the other keys)";
    const std::string script = fmt::format(
        "# flexplan sweep plot; `gnuplot sweep.gp` in this folder redraws it\n"
        "set terminal pngcairo noenhanced size 900,650 font \"sans,10\"\nset output "
        "\"sweep.png.tmp\"\n"
        "set title {}\n{}unset output\n",
        gpString(title), body);
    writeFileAtomic(dir, "sweep_plot.dat", data);
    writeFileAtomic(dir, "sweep.gp", script);
    const std::string gnuplot = gnuplotCommand();
    if (!gnuplotFound(gnuplot)) {
      out.warnings.push_back(fmt::format("{} not found: no sweep.png written", gnuplot));
      return out;
    }
    if (const auto failure = renderGnuplotPng(dir, gnuplot, "sweep.gp", "sweep.png", ""))
      out.warnings.push_back(fmt::format("gnuplot failed on sweep.png: {}", *failure));
    else
      out.files.push_back("sweep.png");
  } catch (const std::exception& e) {
    out.warnings.push_back(fmt::format("--plot: {}", e.what()));
  }
  return out;
}

}  // namespace flexplan
