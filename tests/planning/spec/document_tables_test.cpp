// The shared sections' tables and the helpers kinds compose their own tables with: only() keeps
// the named keys in the table's order and refuses a key the table does not list; with() appends
// and refuses a duplicate; SectionTables names each section's table.
#include "planning/spec/document_tables.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "planning/spec/schema.hpp"

namespace flexplan {
namespace {

using schema::MapSchema;

TEST(DocumentTables, OnlyKeepsTheNamedKeysInTheTablesOrder) {
  const MapSchema limits = schema::only(schema::limitsTable(), {"tau", "q"});
  ASSERT_EQ(limits.keys.size(), 2u);
  EXPECT_EQ(limits.names(), "q, tau");
  EXPECT_EQ(limits.find("qd"), nullptr);
}

TEST(DocumentTables, OnlyRefusesAKeyTheSharedTableDoesNotList) {
  EXPECT_THROW(schema::only(schema::objectiveTable(), {"type", "window"}), std::logic_error);
}

TEST(DocumentTables, WithAppendsOwnKeysAndRefusesADuplicate) {
  const MapSchema own = schema::with(schema::objectiveTable(), {{"window"}});
  EXPECT_EQ(own.names(), "type, scale, form, window");
  EXPECT_THROW(schema::with(schema::objectiveTable(), {{"scale"}}), std::logic_error);
}

TEST(DocumentTables, NestedTablesComeAlong) {
  const MapSchema goal = schema::only(schema::goalTable(), {"pose", "tolerance"});
  const schema::KeySpec* tolerance = goal.find("tolerance");
  ASSERT_NE(tolerance, nullptr);
  ASSERT_NE(tolerance->sub, nullptr);
  EXPECT_EQ(tolerance->sub->names(), "position, heading");
}

TEST(DocumentTables, SectionTablesNameEachSectionsTableAndRefuseOthers) {
  const schema::SectionTables defaults;
  for (std::string_view section : schema::SectionTables::kSections) {
    EXPECT_FALSE(defaults.of(section).keys.empty()) << section;
  }
  EXPECT_EQ(&defaults.of("simulation"), &schema::simulationTable());
  EXPECT_THROW(defaults.of("optimizer"), std::logic_error);
}

}  // namespace
}  // namespace flexplan
