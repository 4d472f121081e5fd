// What a sweep leaves in its directory and how a rerun picks it up: sweep.csv (its text, written
// atomically after every finished case, and read back), sweep.json (the identity of the sweep)
// and the choice between resuming, starting afresh (--fresh) and refusing.
#include "planning/studies/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "planning/io/run_output.hpp"
#include "planning/studies/sweep_internal.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using sweep_detail::isSuccessStatus;
using sweep_detail::PreparedSweep;
using sweep_detail::readText;

// =============================================================================================
// sweep.csv

namespace {

constexpr const char* kManifest = "sweep.json";
constexpr const char* kCsv = "sweep.csv";
constexpr int kManifestFormat = 1;

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csvNumber(double v) { return fmt::format("{:.10g}", v); }

std::vector<std::string> csvHeader(const std::vector<std::string>& keys, bool rank_column) {
  std::vector<std::string> h{"case"};
  h.insert(h.end(), keys.begin(), keys.end());
  for (const char* c : {"status", "objective", "violation", "evaluations", "wall_s", "folder"})
    h.push_back(c);
  if (rank_column) h.push_back("rank");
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

double csvDouble(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? std::numeric_limits<double>::quiet_NaN() : v;
}

}  // namespace

bool sweep_detail::isSuccessStatus(const std::string& status) {
  return status == toString(SolveStatus::Solved) || status == toString(SolveStatus::Feasible) ||
         status == "simulated";
}

std::string sweep_detail::readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string sweepCsvText(const std::vector<std::string>& keys, const std::vector<SweepRow>& rows,
                         bool rank_column) {
  std::string text = csvLine(csvHeader(keys, rank_column));
  for (const SweepRow& r : rows) {
    std::vector<std::string> fields{r.sweep_case.id};
    fields.insert(fields.end(), r.sweep_case.values.begin(), r.sweep_case.values.end());
    fields.push_back(r.status);
    fields.push_back(csvNumber(r.objective));
    fields.push_back(csvNumber(r.violation));
    fields.push_back(std::to_string(r.evaluations));
    fields.push_back(fmt::format("{:.3f}", r.wall_s));
    fields.push_back(r.folder);
    if (rank_column) fields.push_back(std::to_string(r.rank));
    text += csvLine(fields);
  }
  return text;
}

void sweep_detail::writeSweepCsv(const fs::path& dir, const std::vector<std::string>& keys,
                                 const std::vector<SweepRow>& rows, bool rank_column) {
  writeFileAtomic(dir, kCsv, sweepCsvText(keys, rows, rank_column));
}

// =============================================================================================
// A row as JSON (between the ranks of a distributed sweep)

namespace {

json numberOrNull(double v) { return std::isnan(v) ? json() : json(v); }
double numberOf(const json& j) { return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>(); }

}  // namespace

std::string sweepRowJson(const SweepRow& row) {
  return json{{"case", row.sweep_case.index}, {"status", row.status},
              {"success", row.success},       {"objective", numberOrNull(row.objective)},
              {"violation", numberOrNull(row.violation)}, {"evaluations", row.evaluations},
              {"wall_s", row.wall_s},         {"folder", row.folder},
              {"rank", row.rank}}
      .dump();
}

SweepRow sweepRowFromJson(const std::string& text, const SweepCase& c) {
  try {
    const json j = json::parse(text);
    if (j.at("case").get<int>() != c.index)
      throw std::invalid_argument(fmt::format("row of case {}, expected {}", j.at("case").get<int>(), c.index));
    SweepRow row;
    row.sweep_case = c;
    row.status = j.at("status").get<std::string>();
    row.success = j.at("success").get<bool>();
    row.objective = numberOf(j.at("objective"));
    row.violation = numberOf(j.at("violation"));
    row.evaluations = j.at("evaluations").get<long>();
    row.wall_s = j.at("wall_s").get<double>();
    row.folder = j.at("folder").get<std::string>();
    row.rank = j.at("rank").get<int>();
    return row;
  } catch (const json::exception& e) {
    throw std::invalid_argument(fmt::format("sweep row of case {}: {}", c.id, e.what()));
  }
}

// =============================================================================================
// Identity (sweep.json) and resume

namespace {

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
          {"optimizer", o.optimizer},
          {"ranks", o.remote.ranks}};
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
  // Either form: a serial run's table or a distributed run's (with `rank`) resume each other.
  const bool ranked = !records.empty() && records.front() == csvHeader(p.keys, true);
  const std::vector<std::string> header = csvHeader(p.keys, ranked);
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
    if (ranked) row.rank = int(std::strtol(f[k + 7].c_str(), nullptr, 10));
    if (row.folder != "cases/" + c.id || !fs::exists(p.dir / row.folder / "summary.json")) continue;
    rows[static_cast<std::size_t>(c.index)] = std::move(row);
  }
  return rows;
}

}  // namespace

std::vector<std::optional<SweepRow>> sweep_detail::openSweepDir(
    const PreparedSweep& p, const SweepOptions& o, const std::string& problem_path,
    const std::vector<std::string>& base_overrides, std::vector<std::string>& notes) {
  const json manifest = manifestJson(p, o, problem_path, base_overrides);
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

}  // namespace flexplan
