#include "planning/kinds/accuracy.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

namespace flexplan {

void AccuracyQuery::validate() const {
  if (samples < 0)
    throw std::invalid_argument("--samples: expected >= 0, got " + std::to_string(samples));
  if (robots && *robots < 1)
    throw std::invalid_argument("--robots: expected >= 1, got " + std::to_string(*robots));
  const int chosen = (grid ? 1 : 0) + (samples > 0 ? 1 : 0) + (q ? 1 : 0);
  if (chosen > 1)
    throw std::invalid_argument("accuracy: expected at most one of --grid, --samples N, --q, got " +
                                std::to_string(chosen));
}

std::string AccuracyTable::markdown() const {
  std::ostringstream os;
  os.precision(4);
  os << "|";
  for (const std::string& c : columns) os << " " << c << " |";
  os << "\n|";
  for (std::size_t c = 0; c < columns.size(); ++c) os << (c == 0 ? ":---|" : "---:|");
  os << "\n";
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    os << "| " << row_labels[static_cast<std::size_t>(r)] << " |";
    for (Eigen::Index c = 0; c < values.cols(); ++c) os << " " << values(r, c) << " |";
    os << "\n";
  }
  return os.str();
}

std::string AccuracyTable::csv() const {
  std::ostringstream os;
  os.precision(12);
  for (std::size_t c = 0; c < columns.size(); ++c) os << (c ? "," : "") << columns[c];
  os << "\n";
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    os << row_labels[static_cast<std::size_t>(r)];
    for (Eigen::Index c = 0; c < values.cols(); ++c) os << "," << values(r, c);
    os << "\n";
  }
  return os.str();
}

}  // namespace flexplan
