#include "planning/output/data_table.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace flexplan {
namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string errorOf(const std::string& path) {
  try {
    readDataTable(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DataTable, ReadsHeaderAndRows) {
  const auto path = writeFile("flexplan_dt_ok.csv", "# comment\nt, x,y\n0,1,2\n\n0.5,-1e-3,4\n");
  const DataTable t = readDataTable(path);
  ASSERT_EQ(t.columns.size(), 3u);
  EXPECT_EQ(t.columns[1], "x");
  ASSERT_EQ(t.values.rows(), 2);
  EXPECT_DOUBLE_EQ(t.values(1, 1), -1e-3);
  EXPECT_EQ(t.column("y"), 2);
  EXPECT_THROW(t.column("z"), std::invalid_argument);
}

TEST(DataTable, BadFieldNamesFileLineAndColumn) {
  const auto path = writeFile("flexplan_dt_bad.csv", "t,x,y\n0,1,2\n1,abc,3\n");
  EXPECT_EQ(errorOf(path), path + ":3:2 (x): expected a finite number, got 'abc'");
  const auto short_row = writeFile("flexplan_dt_short.csv", "t,x,y\n0,1\n");
  EXPECT_NE(errorOf(short_row).find(short_row + ":2:3: expected 3 fields"), std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/flexplan.csv").find("cannot open"), std::string::npos);
  EXPECT_NE(errorOf(writeFile("flexplan_dt_empty.csv", "t,x\n")).find("no data rows"),
            std::string::npos);
}

}  // namespace
}  // namespace flexplan
