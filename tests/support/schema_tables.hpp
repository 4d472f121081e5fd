#pragma once
// Test helper: key tables with a typed mapping (a `body` whose `type`, wheel or leg, chooses its
// table), shared by the schema and --set tests.
#include <string_view>
#include <vector>

#include "planning/spec/schema.hpp"

namespace flexplan::testing {

inline const schema::MapSchema kWheel{{{"type", true}, {"radius"}}};
inline const schema::MapSchema kLeg{{{"type", true}, {"length"}, {"knees"}}};
/// A mapping whose `type` (wheel | leg) chooses its table.
inline const schema::MapSchema* bodyTable(std::string_view type) {
  if (type == "wheel") return &kWheel;
  if (type == "leg") return &kLeg;
  return nullptr;
}
inline std::vector<const schema::MapSchema*> bodyTables() { return {&kWheel, &kLeg}; }
inline const schema::TypedSchema kBody{&bodyTable, &bodyTables};

}  // namespace flexplan::testing
