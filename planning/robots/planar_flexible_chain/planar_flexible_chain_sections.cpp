#include "planning/robots/planar_flexible_chain/planar_flexible_chain_sections.hpp"

#include <memory>

namespace flexplan {
namespace {

using namespace schema;

const std::vector<std::string_view> kMultistepMethods{"bdf", "adams"};
const std::vector<std::string_view> kSensitivityMethods{"staggered", "simultaneous"};
const std::vector<std::string_view> kSensitivityRhs{"exact", "difference_quotient"};

const MapSchema& objectiveTermTable() {
  static const MapSchema table{{{"type", true}, {"weight"}}};
  return table;
}

const MapSchema& sensitivityTable() {
  static const MapSchema table{{{"method"}, {"rhs"}, {"error_control"}, {"rtol"}, {"atol"}}};
  return table;
}

/// objective.terms: a non-empty list of {type, weight}, each type once; exclusive with type.
std::vector<ObjectiveTermSpec> parseTerms(const MapReader& r, const std::vector<std::string>& objectives) {
  std::vector<ObjectiveTermSpec> terms;
  for (const MapReader& t : r.list("terms")) {
    ObjectiveTermSpec term;
    const At type = t.required("type");
    term.type = choice(type, {objectives.begin(), objectives.end()});
    for (const ObjectiveTermSpec& other : terms) {
      if (other.type == term.type) type.fail("\"" + term.type + "\" appears twice in objective.terms");
    }
    if (auto w = t.optional("weight")) term.weight = number(*w, Bound::Positive);
    terms.push_back(term);
  }
  if (auto v = r.optional("terms"); v && terms.empty()) v->expected("a non-empty list of {type, weight}");
  if (auto v = r.optional("type"); v && !terms.empty()) {
    v->fail("objective.type and objective.terms exclude each other (give the single objective as one term)");
  }
  return terms;
}

void parseObjectiveKeys(const MapReader& r, const std::vector<std::string>& objectives,
                        PlanarFlexibleChainSections& out) {
  out.terms = parseTerms(r, objectives);
  if (auto v = r.optional("window")) out.window = interval(*v, Bound::NonNegative);
  if (auto v = r.optional("settle_time")) out.settle_time = number(*v, Bound::NonNegative);
}

void parseSimulationKeys(const MapReader& r, PlanarFlexibleChainSections& out) {
  if (auto v = r.optional("method")) out.method = choice(*v, kMultistepMethods);
  if (auto v = r.optional("max_order")) {
    out.max_order = static_cast<int>(out.method == "adams" ? integer(*v, 1, 12) : integer(*v, 1, 5));
  }
  if (auto v = r.optional("residual_window")) out.residual_window = number(*v, Bound::NonNegative);
  if (auto m = r.map("sensitivity")) {
    SensitivitySpec& s = out.sensitivity;
    if (auto v = m->optional("method")) s.method = choice(*v, kSensitivityMethods);
    if (auto v = m->optional("rhs")) s.rhs = choice(*v, kSensitivityRhs);
    if (auto v = m->optional("error_control")) s.error_control = boolean(*v);
    if (auto v = m->optional("rtol")) s.rtol = number(*v, Bound::NonNegative);
    if (auto v = m->optional("atol")) s.atol = number(*v, Bound::NonNegative);
  }
}

}  // namespace

const SectionTables& planarFlexibleChainSectionTables() {
  static const MapSchema objective = with(only(objectiveTable(), {"type", "form"}),
                                          {{"window"},
                                           {"settle_time"},
                                           {"terms", false, Shape::MapList, &objectiveTermTable()}});
  static const MapSchema simulation = with(simulationTable(), {{"method"},
                                                               {"max_order"},
                                                               {"residual_window"},
                                                               {"sensitivity", false, Shape::Map, &sensitivityTable()}});
  static const MapSchema limits = with(limitsTable(), {{"residual"}});
  static const SectionTables tables = [] {
    SectionTables t;
    t.limits = &limits;
    t.objective = &objective;
    t.simulation = &simulation;
    return t;
  }();
  return tables;
}

void parsePlanarFlexibleChainSections(const SectionReaders& readers, const std::vector<std::string>& objectives,
                                      ProblemSpec& spec) {
  auto sections = std::make_shared<PlanarFlexibleChainSections>();
  if (readers.limits) {
    if (auto v = readers.limits->optional("residual")) sections->residual_limit = number(*v, Bound::Positive);
  }
  if (readers.objective) parseObjectiveKeys(*readers.objective, objectives, *sections);
  if (readers.simulation) parseSimulationKeys(*readers.simulation, *sections);
  if (!sections->terms.empty()) spec.objective.type = "weighted_sum";
  spec.kind_sections = std::move(sections);
}

const PlanarFlexibleChainSections& planarFlexibleChainSections(const ProblemSpec& spec) {
  return kindSectionsAs<PlanarFlexibleChainSections>(spec, "planar_flexible_chain");
}

}  // namespace flexplan
