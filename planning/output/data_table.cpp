#include "planning/output/data_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace flexplan {
namespace {

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

double parseNumber(const std::string& field, const std::string& where) {
  const std::string text = trimmed(field);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    throw std::invalid_argument(fmt::format("{}: expected a finite number, got '{}'", where, text));
  }
  return v;
}

}  // namespace

Eigen::Index DataTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<Eigen::Index>(i);
  }
  throw std::invalid_argument(fmt::format("{}: no column '{}' in the header", source, name));
}

DataTable readDataTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(fmt::format("{}: cannot open the data file", path));
  DataTable table;
  table.source = path;
  std::vector<std::vector<double>> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (trimmed(line).empty() || trimmed(line)[0] == '#') continue;
    const auto fields = splitFields(line);
    if (table.columns.empty()) {
      for (const auto& f : fields) table.columns.push_back(trimmed(f));
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw std::invalid_argument(fmt::format(
          "{}:{}:{}: expected {} fields as in the header, got {}", path, number,
          std::min(fields.size(), table.columns.size()) + 1, table.columns.size(), fields.size()));
    }
    std::vector<double> row;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      row.push_back(parseNumber(
          fields[c], fmt::format("{}:{}:{} ({})", path, number, c + 1, table.columns[c])));
    }
    rows.push_back(std::move(row));
  }
  if (table.columns.empty()) throw std::invalid_argument(fmt::format("{}: no header row", path));
  if (rows.empty())
    throw std::invalid_argument(fmt::format("{}: no data rows after the header", path));
  table.values.resize(static_cast<Eigen::Index>(rows.size()),
                      static_cast<Eigen::Index>(table.columns.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      table.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
    }
  }
  return table;
}

}  // namespace flexplan
