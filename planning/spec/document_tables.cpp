#include "planning/spec/document_tables.hpp"

#include <stdexcept>
#include <string>

#include "planning/spec/schema.hpp"

namespace flexplan::schema {

const MapSchema& goalTable() {
  static const MapSchema tolerance{{{"position"}, {"heading"}}};
  // The goal forms pair these keys (q | position, redundancy, elbow | pose, tolerance); the
  // loader enforces the pairing.
  static const MapSchema table{{{"q"},
                                {"position"},
                                {"redundancy"},
                                {"elbow"},
                                {"pose"},
                                {"tolerance", false, Shape::Map, &tolerance}}};
  return table;
}

const MapSchema& trajectoryTable() {
  static const MapSchema table{{{"form"},
                                {"via_points"},
                                {"segment_durations"},
                                {"free_durations"},
                                {"duration_bounds"},
                                {"degree"},
                                {"control_points"}}};
  return table;
}

const MapSchema& exactGoalTable() {
  static const MapSchema table = only(goalTable(), {"q", "position", "redundancy", "elbow", "pose"});
  return table;
}

const MapSchema& piecewiseTrajectoryTable() {
  static const MapSchema table =
      only(trajectoryTable(), {"form", "via_points", "segment_durations", "free_durations", "duration_bounds"});
  return table;
}

const MapSchema& limitsTable() {
  static const MapSchema table{{{"q"}, {"qd"}, {"qdd"}, {"tau"}}};
  return table;
}

const MapSchema& environmentTable() {
  static const MapSchema obstacle{{{"shape"}, {"center", true}, {"radius"}, {"size"}, {"z_range"}}};
  static const MapSchema table{{{"obstacles", false, Shape::MapList, &obstacle},
                                {"workspace"},
                                {"clearance"},
                                {"robot_radius"}}};
  return table;
}

const MapSchema& objectiveTable() {
  static const MapSchema table{{{"type"}, {"scale"}, {"form"}}};
  return table;
}

const MapSchema& simulationTable() {
  static const MapSchema table{
      {{"rtol"}, {"atol"}, {"max_steps"}, {"output_dt"}, {"constraint_dt"}, {"gradient"}}};
  return table;
}

const MapSchema& SectionTables::of(std::string_view section) const {
  if (section == "goal") return *goal;
  if (section == "trajectory") return *trajectory;
  if (section == "limits") return *limits;
  if (section == "environment") return *environment;
  if (section == "objective") return *objective;
  if (section == "simulation") return *simulation;
  throw std::logic_error("section table: no shared section \"" + std::string(section) + "\"");
}

}  // namespace flexplan::schema
