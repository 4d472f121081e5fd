#pragma once
// A numeric table read from a CSV file (flexplan identify --data): a header row of column names,
// then one row of numbers per sample, comma-separated; blank lines and lines starting with '#'
// are skipped. Every row must have as many fields as the header.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace flexplan {

struct DataTable {
  std::string source;                ///< file name, for messages
  std::vector<std::string> columns;  ///< header names, in file order
  Eigen::MatrixXd values;            ///< rows x columns.size()
  /// Index of the column called `name`; throws std::invalid_argument naming the file and the
  /// missing column.
  Eigen::Index column(std::string_view name) const;
};

/// Reads `path`. Throws std::invalid_argument "FILE:LINE:COLUMN: expected a number, got 'abc'"
/// (LINE and COLUMN 1-based, COLUMN the field number) for a bad field or row length, and names the
/// file when it cannot be opened or has no header or no rows.
DataTable readDataTable(const std::string& path);

}  // namespace flexplan
