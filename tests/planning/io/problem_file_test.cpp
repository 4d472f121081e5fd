#include "planning/io/problem_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_sections.hpp"
#include "support/problem_file_errors.hpp"
#include "support/scoped_env.hpp"
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using flexplan::testing::loadError;

const std::string kSeedFile = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A small valid problem whose line numbers the error tests rely on (line 1 is "name: t").
// Link 0 uses the rectangle section form, link 1 the explicit one.
const std::vector<std::string> kMinimalLines = {
    "name: t",                                                // 1
    "robot:",                                                 // 2
    "  type: planar_flexible_chain",                          // 3
    "  joints:",                                              // 4
    "    - {hub_inertia: 0.001}",                             // 5
    "    - {hub_inertia: 0.001}",                             // 6
    "  links:",                                               // 7
    "    - length: 0.25",                                     // 8
    "      youngs_modulus: 7.1e10",                           // 9
    "      density: 2700",                                    // 10
    "      section: {in_plane: 0.004, out_of_plane: 0.012}",  // 11
    "    - length: 0.25",                                     // 12
    "      elements: 3",                                      // 13
    "      youngs_modulus: 7.1e10",                           // 14
    "      density: 2700",                                    // 15
    "      section: {area: 4.8e-5, second_moment: 6.4e-11}",  // 16
    "start:",                                                 // 17
    "  q: [0.1, 0.2]",                                        // 18
};

/// The minimal document with line `line` (1-based) replaced; an empty replacement deletes it.
std::string minimalWith(int line, const std::string& replacement) {
  std::string out;
  for (int i = 1; i <= static_cast<int>(kMinimalLines.size()); ++i) {
    const std::string& text = i == line ? replacement : kMinimalLines[i - 1];
    if (!(i == line && replacement.empty())) out += text + "\n";
  }
  return out;
}

std::string minimal() { return minimalWith(0, ""); }

std::string minimalPlus(const std::string& extra) { return minimal() + extra; }

// --------------------------------------------------------------------------------------------
// The seed file.

TEST(ProblemFile, SeedFileLoadsWithTheReconstructedValues) {
  const ProblemSpec spec = loadProblemFile(kSeedFile);
  EXPECT_EQ(spec.name, "yue2002-frm3");
  EXPECT_EQ(spec.source, kSeedFile);
  const auto& robot = flexibleChainParams(spec);
  ASSERT_EQ(robot.joints(), 3);
  EXPECT_EQ(robot.hub_inertia, (std::vector<double>{2.0e-3, 1.0e-3, 0.5e-3}));
  for (const FlexibleLinkParams& link : robot.links) {
    EXPECT_DOUBLE_EQ(link.length, 0.25);
    EXPECT_EQ(link.elements, 4);
    EXPECT_DOUBLE_EQ(link.youngs_modulus, 7.1e10);
    EXPECT_DOUBLE_EQ(link.shear_modulus, 2.7e10);
    EXPECT_DOUBLE_EQ(link.density, 2700);
    EXPECT_NEAR(link.area, 4.8e-5, 1e-18);
    EXPECT_NEAR(link.second_moment, 6.4e-11, 1e-24);
  }
  EXPECT_DOUBLE_EQ(robot.links[0].tip_mass, 0.14);
  EXPECT_DOUBLE_EQ(robot.links[1].tip_mass, 0.14);
  EXPECT_DOUBLE_EQ(robot.links[2].tip_mass, 0.0);
  EXPECT_DOUBLE_EQ(robot.payload_mass, 0.10);
  EXPECT_TRUE(robot.gravity.isZero());
  EXPECT_EQ(robot.damping_alpha, 0.0);

  EXPECT_TRUE(spec.start_q.isApprox(Eigen::Vector3d(0.2, 0.8, 0.6)));
  EXPECT_EQ(spec.goal.kind, GoalSpec::Kind::Cartesian);
  EXPECT_TRUE(spec.goal.position.isApprox(Eigen::Vector3d(-0.30, 0.50, 0.0)));
  EXPECT_FALSE(spec.goal.redundancy.has_value());
  EXPECT_EQ(spec.goal.elbow, GoalSpec::Elbow::Up);

  EXPECT_EQ(spec.trajectory.form, "quartic_quintic");
  EXPECT_EQ(spec.trajectory.via_points, 1);
  EXPECT_EQ(spec.trajectory.segment_durations, (std::vector<double>{1.0, 1.0}));
  EXPECT_FALSE(spec.trajectory.free_durations);

  ASSERT_EQ(spec.limits.q.size(), 3u);
  EXPECT_DOUBLE_EQ(spec.limits.q[2].first, -std::numbers::pi);
  EXPECT_DOUBLE_EQ(spec.limits.q[2].second, std::numbers::pi);
  EXPECT_EQ(spec.limits.qd[1], (std::pair<double, double>{-8, 8}));
  EXPECT_EQ(spec.limits.qdd[0], (std::pair<double, double>{-40, 40}));
  EXPECT_EQ(spec.limits.tau, (std::vector<double>{3.5, 2.5, 1.0}));

  EXPECT_EQ(spec.objective.type, "peak_tip_deflection");
  ASSERT_TRUE(planarFlexibleChainSections(spec).window.has_value());
  EXPECT_EQ(*planarFlexibleChainSections(spec).window, (std::pair<double, double>{0, 2}));

  EXPECT_EQ(spec.simulation.max_steps, 200000);
  EXPECT_EQ(spec.simulation.gradient, "sensitivity");
  EXPECT_EQ(spec.optimizer.name, "nlopt:LD_SLSQP");
  EXPECT_EQ(std::get<long>(spec.optimizer.options.at("maxeval")), 40);
  EXPECT_DOUBLE_EQ(std::get<double>(spec.optimizer.options.at("fd_step")), 1e-3);
  EXPECT_THAT(spec.resolved_yaml, HasSubstr("yue2002-frm3"));
}

TEST(ProblemFile, SeedFileSaysItsValuesAreReconstructed) {
  const std::string text = readText(kSeedFile);
  EXPECT_THAT(text, HasSubstr("RECONSTRUCTED"));
  EXPECT_THAT(text, HasSubstr("Yue, Henrich, Xu, Tso, IASTED MIC 2002"));
}

// --------------------------------------------------------------------------------------------
// The key reference.

TEST(ProblemFile, SchemaKeyPathsUseTheNormalizedForm) {
  const std::vector<std::string> paths = schemaKeyPaths();
  for (const char* expected :
       {"name", "robot.type", "robot.links[].section.in_plane", "robot.joints[].hub_inertia",
        "optimizer.options.*", "initial_guess.*", "goal.elbow", "limits.tau"}) {
    EXPECT_NE(std::find(paths.begin(), paths.end(), expected), paths.end()) << expected;
  }
}

// Fails when the loader accepts a key that docs/problem-files.md does not document.
TEST(ProblemFile, ReferenceDocumentsEveryAcceptedKey) {
  const std::string doc = readText(std::string(FLEXPLAN_DOCS_DIR) + "/problem-files.md");
  ASSERT_FALSE(doc.empty());
  for (const std::string& path : schemaKeyPaths()) {
    EXPECT_THAT(doc, HasSubstr("`" + path + "`")) << "undocumented key " << path;
  }
}

/// Structural equality of two YAML trees (scalars by text, style ignored).
bool sameTree(const YAML::Node& a, const YAML::Node& b) {
  if (a.Type() != b.Type()) return false;
  if (a.IsScalar()) return a.Scalar() == b.Scalar();
  if (a.size() != b.size()) return false;
  if (a.IsSequence()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!sameTree(a[i], b[i])) return false;
    }
    return true;
  }
  auto ia = a.begin();
  for (auto ib = b.begin(); ib != b.end(); ++ia, ++ib) {
    if (ia->first.Scalar() != ib->first.Scalar() || !sameTree(ia->second, ib->second)) return false;
  }
  return true;
}

TEST(ProblemFile, ReferenceExampleIsTheSeedFile) {
  const std::string doc = readText(std::string(FLEXPLAN_DOCS_DIR) + "/problem-files.md");
  const std::size_t section = doc.find("## Example");
  ASSERT_NE(section, std::string::npos);
  const std::size_t begin = doc.find("```yaml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  const std::string example = doc.substr(begin + 8, end - begin - 8);
  EXPECT_TRUE(sameTree(YAML::Load(example), YAML::LoadFile(kSeedFile)))
      << "the example in docs/problem-files.md differs from " << kSeedFile;
}

// --------------------------------------------------------------------------------------------
// Structure and type errors.

TEST(ProblemFile, MinimalDocumentLoadsWithDefaults) {
  const ProblemSpec spec = loadProblemText(minimal(), "t.yaml");
  const auto& robot = flexibleChainParams(spec);
  EXPECT_EQ(robot.links[0].elements, 4);
  EXPECT_EQ(spec.goal.kind, GoalSpec::Kind::None);
  EXPECT_EQ(spec.trajectory.segment_durations, (std::vector<double>{1.0, 1.0}));
  EXPECT_TRUE(spec.limits.q.empty());
  EXPECT_FALSE(planarFlexibleChainSections(spec).window.has_value());
  EXPECT_EQ(spec.optimizer.name, "ipopt");
  EXPECT_EQ(spec.simulation.rtol, 1e-6);
}

TEST(ProblemFile, BothSectionFormsGiveAreaAndSecondMoment) {
  const auto robot = flexibleChainParams(loadProblemText(minimal(), "t.yaml"));
  EXPECT_NEAR(robot.links[0].area, 4.8e-5, 1e-18);  // rectangle form
  EXPECT_NEAR(robot.links[0].second_moment, 6.4e-11, 1e-24);
  EXPECT_DOUBLE_EQ(robot.links[1].area, 4.8e-5);  // explicit form
  EXPECT_DOUBLE_EQ(robot.links[1].second_moment, 6.4e-11);
  EXPECT_EQ(robot.links[1].elements, 3);
}

TEST(ProblemFile, SectionFormsCannotBeMixedOrHalfGiven) {
  const auto mixed = loadError(minimalWith(11, "      section: {in_plane: 0.004, area: 1e-5}"));
  EXPECT_EQ(mixed.key_path, "robot.links[0].section");
  EXPECT_EQ(mixed.line, 11);
  EXPECT_THAT(mixed.detail, HasSubstr("either {in_plane, out_of_plane}"));

  const auto half = loadError(minimalWith(11, "      section: {in_plane: 0.004}"));
  EXPECT_EQ(half.key_path, "robot.links[0].section.out_of_plane");
  EXPECT_EQ(half.line, 11);
}

TEST(ProblemFile, UnknownKeyNamesItsPathAndLine) {
  const auto e = loadError(minimalWith(9, "      colour: red\n      youngs_modulus: 7.1e10"));
  EXPECT_EQ(e.key_path, "robot.links[0].colour");
  EXPECT_EQ(e.line, 9);
  EXPECT_EQ(e.column, 7);
  EXPECT_THAT(e.what(), HasSubstr("t.yaml:9:7: robot.links[0].colour: unknown key \"colour\""));

  const auto top = loadError(minimalPlus("optimiser: {name: ga}\n"));
  EXPECT_EQ(top.key_path, "optimiser");
  EXPECT_EQ(top.line, 19);
}

TEST(ProblemFile, WrongTypeNamesPathPositionExpectedAndActual) {
  const auto e = loadError(minimalWith(13, "      elements: abc"));
  EXPECT_EQ(e.key_path, "robot.links[1].elements");
  EXPECT_EQ(e.line, 13);
  EXPECT_EQ(e.column, 17);
  EXPECT_STREQ(e.what(),
               "t.yaml:13:17: robot.links[1].elements: expected an integer >= 1, got \"abc\"");

  const auto seq = loadError(minimalWith(10, "      density: [1, 2]"));
  EXPECT_EQ(seq.key_path, "robot.links[0].density");
  EXPECT_EQ(seq.detail, "expected a number > 0, got a sequence");

  const auto negative = loadError(minimalPlus("simulation: {rtol: -1}\n"));
  EXPECT_EQ(negative.key_path, "simulation.rtol");
  EXPECT_EQ(negative.line, 19);
  EXPECT_EQ(negative.column, 20);
  EXPECT_THAT(negative.detail, HasSubstr("expected a number > 0, got \"-1\""));

  const auto choice = loadError(minimalPlus("objective: {type: wobble}\n"));
  EXPECT_EQ(choice.key_path, "objective.type");
  EXPECT_THAT(choice.detail, HasSubstr("peak_tip_deflection | residual_vibration"));
}

TEST(ProblemFile, MissingRequiredKeyPointsAtTheParentMapping) {
  const auto e = loadError(minimalWith(10, ""));  // link 0 loses its density
  EXPECT_EQ(e.key_path, "robot.links[0].density");
  EXPECT_EQ(e.line, 8);  // the link's mapping starts at "length"
  EXPECT_EQ(e.column, 7);
  EXPECT_THAT(e.detail, HasSubstr("missing required key \"density\""));

  std::string no_start = minimal();
  no_start.erase(no_start.find("start:"));
  const auto top = loadError(no_start);
  EXPECT_EQ(top.key_path, "start");
  EXPECT_EQ(top.line, 1);
}

TEST(ProblemFile, DimensionMismatchesSayExpectedAndActual) {
  const auto start = loadError(minimalWith(18, "  q: [0.1, 0.2, 0.3]"));
  EXPECT_EQ(start.key_path, "start.q");
  EXPECT_EQ(start.line, 18);
  EXPECT_EQ(start.detail, "expected 2 entries (one per joint), got 3");

  const auto joints = loadError(minimalWith(6, ""));
  EXPECT_EQ(joints.key_path, "robot.joints");
  EXPECT_EQ(joints.detail, "expected 2 entries (one per link), got 1");

  const auto tau = loadError(minimalPlus("limits: {tau: [1]}\n"));
  EXPECT_EQ(tau.key_path, "limits.tau");
  EXPECT_EQ(tau.detail, "expected 2 entries (one per joint), got 1");

  const auto q = loadError(minimalPlus("limits: {q: [[-1, 1], [-1, 1], [-1, 1]]}\n"));
  EXPECT_EQ(q.key_path, "limits.q");
  EXPECT_EQ(q.detail, "expected 2 [lo, hi] pairs (one per joint), got 3");

  const auto goal = loadError(minimalPlus("goal: {q: [1]}\n"));
  EXPECT_EQ(goal.key_path, "goal.q");
  EXPECT_THAT(goal.detail, HasSubstr("expected 2 entries"));

  const auto durations =
      loadError(minimalPlus("trajectory: {via_points: 2, segment_durations: [1, 1]}\n"));
  EXPECT_EQ(durations.key_path, "trajectory.segment_durations");
  EXPECT_EQ(durations.detail, "expected 3 entries (via_points + 1), got 2");
}

// trajectory.form: bspline (the arm): degree and control_points, one duration, no via points.
TEST(ProblemFile, BSplineFormTakesDegreeAndControlPointsAndOneDuration) {
  const ProblemSpec spec = loadProblemText(
      minimalPlus("trajectory: {form: bspline, degree: 4, control_points: 9, segment_durations: [2.5]}\n"),
      "t.yaml");
  EXPECT_EQ(spec.trajectory.form, "bspline");
  EXPECT_EQ(spec.trajectory.degree, 4);
  EXPECT_EQ(spec.trajectory.control_points, 9);
  EXPECT_EQ(spec.trajectory.via_points, 0);
  EXPECT_EQ(spec.trajectory.segment_durations, (std::vector<double>{2.5}));
  const ProblemSpec defaults = loadProblemText(minimalPlus("trajectory: {form: bspline}\n"), "t.yaml");
  EXPECT_EQ(defaults.trajectory.degree, 5);
  EXPECT_EQ(defaults.trajectory.control_points, 8);
  EXPECT_EQ(defaults.trajectory.segment_durations, (std::vector<double>{1.0}));
}

TEST(ProblemFile, BSplineKeysAreCheckedAtTheirKeyAndLine) {
  // Line 19 is "trajectory:", the keys follow one per line.
  const auto error = [](const std::string& keys) { return loadError(minimalPlus("trajectory:\n" + keys)); };
  const auto degree = error("  form: quartic_quintic\n  degree: 5\n");
  EXPECT_EQ(degree.key_path, "trajectory.degree");
  EXPECT_EQ(degree.line, 21);
  EXPECT_EQ(degree.detail, "only allowed with trajectory.form: bspline (form is quartic_quintic)");

  const auto points = error("  control_points: 10\n");
  EXPECT_EQ(points.key_path, "trajectory.control_points");
  EXPECT_EQ(points.line, 20);
  EXPECT_THAT(points.detail, HasSubstr("only allowed with trajectory.form: bspline"));

  const auto too_few = error("  form: bspline\n  degree: 7\n  control_points: 7\n");
  EXPECT_EQ(too_few.key_path, "trajectory.control_points");
  EXPECT_EQ(too_few.line, 22);
  EXPECT_THAT(too_few.detail, HasSubstr("expected >= 8"));
  EXPECT_THAT(too_few.detail, HasSubstr("got 7"));

  const auto high = error("  form: bspline\n  degree: 8\n");
  EXPECT_EQ(high.key_path, "trajectory.degree");
  EXPECT_EQ(high.line, 21);
  EXPECT_EQ(high.detail, "expected an integer in [3, 7], got \"8\"");

  const auto via = error("  form: bspline\n  via_points: 1\n");
  EXPECT_EQ(via.key_path, "trajectory.via_points");
  EXPECT_EQ(via.line, 21);
  EXPECT_THAT(via.detail, HasSubstr("not allowed with trajectory.form: bspline"));

  const auto durations = error("  form: bspline\n  segment_durations: [1, 1]\n");
  EXPECT_EQ(durations.key_path, "trajectory.segment_durations");
  EXPECT_EQ(durations.line, 21);
  EXPECT_EQ(durations.detail, "expected 1 entry (the motion's duration T, form bspline), got 2");
}

TEST(ProblemFile, ValidateErrorsBecomeProblemFileErrors) {
  const auto e = loadError(minimalWith(13, "      elements: 500"));
  EXPECT_EQ(e.key_path, "robot.links[1].elements");
  EXPECT_EQ(e.line, 13);
  EXPECT_THAT(e.detail, HasSubstr("[1, 200]"));
}

TEST(ProblemFile, LimitsTakeOnePairOrOnePerJointAndPi) {
  const ProblemSpec spec = loadProblemText(
      minimalPlus("limits: {q: [-pi/2, 2*pi], qd: [[-1, 1], [-2, 2]], tau: [1, 2]}\n"), "t.yaml");
  ASSERT_EQ(spec.limits.q.size(), 2u);
  EXPECT_DOUBLE_EQ(spec.limits.q[1].first, -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(spec.limits.q[1].second, 2 * std::numbers::pi);
  EXPECT_EQ(spec.limits.qd[1], (std::pair<double, double>{-2, 2}));

  const auto reversed = loadError(minimalPlus("limits: {qd: [1, -1]}\n"));
  EXPECT_EQ(reversed.key_path, "limits.qd");
  EXPECT_THAT(reversed.detail, HasSubstr("lo < hi"));
}

TEST(ProblemFile, GoalFormsAreExclusive) {
  const auto both = loadError(minimalPlus("goal: {q: [0, 0], position: [0.1, 0.2]}\n"));
  EXPECT_EQ(both.key_path, "goal");
  const auto elbow = loadError(minimalPlus("goal: {q: [0, 0], elbow: up}\n"));
  EXPECT_EQ(elbow.key_path, "goal.elbow");

  const ProblemSpec spec =
      loadProblemText(minimalPlus("goal: {position: [0.1, 0.2], redundancy: 0.5}\n"), "t.yaml");
  EXPECT_EQ(spec.goal.kind, GoalSpec::Kind::Cartesian);
  EXPECT_EQ(spec.goal.redundancy, 0.5);
  EXPECT_EQ(spec.goal.elbow, GoalSpec::Elbow::Free);
}

TEST(ProblemFile, OptionsMapScalarsToOptionValues) {
  const ProblemSpec spec = loadProblemText(
      minimalPlus("optimizer:\n  options: {i: 3, d: 0.5, b: true, s: adaptive, y: yes, "
                  "q: \"5\"}\ninitial_guess: {via1.q1: 0.3, redundancy: pi}\n"),
      "t.yaml");
  const OptionMap& o = spec.optimizer.options;
  EXPECT_EQ(std::get<long>(o.at("i")), 3);
  EXPECT_EQ(std::get<double>(o.at("d")), 0.5);
  EXPECT_EQ(std::get<bool>(o.at("b")), true);
  EXPECT_EQ(std::get<std::string>(o.at("s")), "adaptive");
  EXPECT_EQ(std::get<std::string>(o.at("y")), "yes");  // Ipopt's yes/no options stay strings
  EXPECT_EQ(std::get<std::string>(o.at("q")), "5");    // quoted: the user asked for a string
  EXPECT_EQ(spec.initial_guess.at("via1.q1"), 0.3);
  EXPECT_DOUBLE_EQ(spec.initial_guess.at("redundancy"), std::numbers::pi);
}

TEST(ProblemFile, NullOptionalKeyMeansDefaultNullRequiredKeyIsAnError) {
  EXPECT_EQ(loadProblemText(minimalPlus("goal: ~\n"), "t.yaml").goal.kind, GoalSpec::Kind::None);
  const auto e = loadError(minimalWith(18, "  q: ~"));
  EXPECT_EQ(e.key_path, "start.q");
  EXPECT_THAT(e.detail, HasSubstr("got null"));
}

TEST(ProblemFile, DuplicateKeysAndBadYamlAreErrors) {
  const auto dup = loadError(minimalPlus("name: again\n"));
  EXPECT_EQ(dup.key_path, "name");
  EXPECT_EQ(dup.line, 19);
  EXPECT_THAT(dup.detail, HasSubstr("duplicate"));

  const auto syntax = loadError(minimalPlus("goal: [1, 2\n"));
  EXPECT_GT(syntax.line, 0);
  EXPECT_THAT(syntax.detail, HasSubstr("invalid YAML"));
}

TEST(ProblemFile, UnreadableFileIsAnError) {
  EXPECT_THROW(loadProblemFile("/nonexistent/x.yaml"), ProblemFileError);
}

// --------------------------------------------------------------------------------------------
// Overrides in the loader (the --set parser itself: overrides_test.cpp).

TEST(ProblemFile, OverridesAreAppliedBeforeValidation) {
  const ProblemSpec spec = loadProblemFile(
      kSeedFile, {"optimizer.name=ga", "robot.links[1].elements=6", "limits.tau=[1,1,1]"});
  EXPECT_EQ(spec.optimizer.name, "ga");
  const auto& robot = flexibleChainParams(spec);
  EXPECT_EQ(robot.links[1].elements, 6);
  EXPECT_EQ(robot.links[0].elements, 4);
  EXPECT_EQ(spec.limits.tau, (std::vector<double>{1, 1, 1}));
  EXPECT_THAT(spec.resolved_yaml, HasSubstr("ga"));
  // The resolved document is itself a valid problem file with the overridden values.
  const ProblemSpec again = loadProblemText(spec.resolved_yaml, "resolved");
  EXPECT_EQ(flexibleChainParams(again).links[1].elements, 6);
  EXPECT_EQ(again.optimizer.name, "ga");
}

TEST(ProblemFile, MultistepMethodSetsTheOrderRange) {
  EXPECT_EQ(planarFlexibleChainSections(loadProblemText(minimal(), "t.yaml")).method, "bdf");
  const ProblemSpec adams =
      loadProblemText(minimalPlus("simulation: {method: adams, max_order: 12}\n"), "t.yaml");
  EXPECT_EQ(planarFlexibleChainSections(adams).method, "adams");
  EXPECT_EQ(planarFlexibleChainSections(adams).max_order, 12);

  const auto bdf_order = loadError(minimalPlus("simulation: {method: bdf, max_order: 6}\n"));
  EXPECT_EQ(bdf_order.key_path, "simulation.max_order");
  EXPECT_THAT(bdf_order.what(), HasSubstr("[1, 5], got \"6\""));
  const auto adams_order = loadError(minimalPlus("simulation: {max_order: 13, method: adams}\n"));
  EXPECT_EQ(adams_order.key_path, "simulation.max_order");
  const auto method = loadError(minimalPlus("simulation: {method: rk45}\n"));
  EXPECT_EQ(method.key_path, "simulation.method");
  EXPECT_THAT(method.what(), HasSubstr("adams"));
}

TEST(ProblemFile, InvalidOverriddenValueIsReportedAgainstTheOverride) {
  const auto e = loadError(minimal(), {"robot.links[1].elements=abc"});
  EXPECT_EQ(e.file, "--set");
  EXPECT_EQ(e.line, 0);
  EXPECT_EQ(e.key_path, "robot.links[1].elements");
  EXPECT_THAT(e.what(), HasSubstr("robot.links[1].elements=abc"));
  EXPECT_THAT(e.what(), HasSubstr("expected an integer >= 1"));

  const auto unknown = loadError(minimal(), {"robot.damping={alpha: 1, gamma: 2}"});
  EXPECT_EQ(unknown.key_path, "robot.damping.gamma");
  EXPECT_EQ(unknown.file, "--set");

  // An error about a mapping of the file that an override changed keeps its file position and
  // names the override.
  const auto mixed = loadError(minimal(), {"robot.links[0].section.area=1e-5"});
  EXPECT_EQ(mixed.key_path, "robot.links[0].section");
  EXPECT_EQ(mixed.line, 11);
  EXPECT_THAT(mixed.detail, HasSubstr("after --set robot.links[0].section.area=1e-5"));
}

// --------------------------------------------------------------------------------------------
// Hashing.

TEST(ProblemFile, HashIsStableAndChangesWithAnOverride) {
  const std::string base = problemHash(loadProblemFile(kSeedFile));
  EXPECT_EQ(base.size(), 16u);
  EXPECT_EQ(base, problemHash(loadProblemFile(kSeedFile)));
  // Comments do not change the problem.
  EXPECT_EQ(base, problemHash(loadProblemText("# a comment\n" + readText(kSeedFile), "copy")));
  const std::string changed =
      problemHash(loadProblemFile(kSeedFile, {"robot.links[1].elements=6"}));
  EXPECT_NE(base, changed);
  EXPECT_EQ(changed, problemHash(loadProblemFile(kSeedFile, {"robot.links[1].elements=6"})));
}

// --------------------------------------------------------------------------------------------
// Differential drive.

TEST(ProblemFile, MobileKeysAreRejectedForAnArm) {
  const auto pose = loadError(minimalPlus("goal: {pose: [1, 1, 0]}\n"));
  EXPECT_EQ(pose.key_path, "goal.pose");
  EXPECT_THAT(pose.detail, HasSubstr("available for: differential_drive"));
  const auto start = loadError(minimalWith(18, "  q: [0.1, 0.2]\n  pose: [0, 0, 0]"));
  EXPECT_EQ(start.key_path, "start.pose");
  const auto env = loadError(minimalPlus("environment: {clearance: 0.1}\n"));
  EXPECT_EQ(env.key_path, "environment");
  const auto objective = loadError(minimalPlus("objective: {type: path_length}\n"));
  EXPECT_EQ(objective.key_path, "objective.type");
  EXPECT_THAT(objective.detail, HasSubstr("planar_flexible_chain"));
  EXPECT_EQ(loadError(minimalPlus("objective: {scale: 10}\n")).key_path, "objective.scale");
}


TEST(ProblemFile, ObjectiveTermsAreWeightedAndChecked) {
  const ProblemSpec spec = loadProblemText(
      minimalPlus("objective: {terms: [{type: peak_tip_deflection}, {type: residual_vibration, weight: 2.5}],"
                  " settle_time: 1}\nsimulation: {residual_window: 0.5}\n"),
      "t.yaml");
  EXPECT_EQ(spec.objective.type, "weighted_sum");
  const PlanarFlexibleChainSections& own = planarFlexibleChainSections(spec);
  ASSERT_EQ(own.terms.size(), 2u);
  EXPECT_EQ(own.terms[0].type, "peak_tip_deflection");
  EXPECT_DOUBLE_EQ(own.terms[0].weight, 1.0);
  EXPECT_DOUBLE_EQ(own.terms[1].weight, 2.5);
  EXPECT_DOUBLE_EQ(own.residual_window, 0.5);
  EXPECT_DOUBLE_EQ(planarFlexibleChainSections(loadProblemText(minimal(), "t.yaml")).residual_window, 1.0);

  const auto both = loadError(minimalPlus("objective: {type: energy, terms: [{type: energy}]}\n"));
  EXPECT_EQ(both.key_path, "objective.type");
  EXPECT_THAT(both.detail, HasSubstr("exclude each other"));
  const auto twice = loadError(minimalPlus("objective: {terms: [{type: energy}, {type: energy}]}\n"));
  EXPECT_EQ(twice.key_path, "objective.terms[1].type");
  const auto weight = loadError(minimalPlus("objective: {terms: [{type: energy, weight: -1}]}\n"));
  EXPECT_EQ(weight.key_path, "objective.terms[0].weight");
  const auto unknown = loadError(minimalPlus("objective: {terms: [{type: path_length}]}\n"));
  EXPECT_EQ(unknown.key_path, "objective.terms[0].type");
  EXPECT_EQ(loadError(minimalPlus("objective: {terms: []}\n")).key_path, "objective.terms");
}



// ---------------------------------------------------------------------------------------------
// Refused up front: input that used to pass and fail (or hang) later.

TEST(ProblemFile, InvalidUtf8IsRefusedAtItsLineAndColumn) {
  const auto e = loadError(minimalWith(1, "name: caf\xe9"));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 10);
  EXPECT_THAT(e.detail, HasSubstr("expected UTF-8 text, got the byte 0xe9"));
  const auto overlong = loadError(minimalWith(18, "  q: [0.1, 0.2] # \xc0\xaf"));
  EXPECT_EQ(overlong.line, 18);
  const auto set = loadError(minimal(), {"name=caf\xe9"});
  EXPECT_EQ(set.file, "--set");
  EXPECT_NO_THROW(loadProblemText(minimalWith(1, "name: café-π"), "t.yaml"));
}

TEST(ProblemFile, ASecondDocumentIsRefused) {
  const auto e = loadError(minimal() + "---\nname: other\n");
  EXPECT_EQ(e.line, 20);
  EXPECT_THAT(e.detail, HasSubstr("expected one YAML document, got a second one"));
  EXPECT_NO_THROW(loadProblemText(minimal() + "...\n", "t.yaml"));  // an explicit end is fine
}

ProblemFileError optimizerError(const ProblemSpec& spec) {
  try {
    validateOptimizer(spec);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ProblemFileError";
  return ProblemFileError("", 0, 0, "", "");
}

// The back-end checks its options when the run starts, after loading: its refusal must still
// name the line of the option in the file, or the --set that wrote it.
TEST(ProblemFile, OptimizerOptionRefusedByTheBackEndNamesItsLine) {
  const int first = static_cast<int>(kMinimalLines.size()) + 1;
  const auto option = optimizerError(loadProblemText(
      minimalPlus("optimizer:\n  name: nlopt:LD_SLSQP\n  options:\n    maxevals: 3\n"), "t.yaml"));
  EXPECT_EQ(option.file, "t.yaml");
  EXPECT_EQ(option.line, first + 3);
  EXPECT_EQ(option.key_path, "optimizer.options.maxevals");
  EXPECT_THAT(option.detail, HasSubstr("unknown NLopt option 'maxevals'"));

  const auto algorithm =
      optimizerError(loadProblemText(minimalPlus("optimizer:\n  name: nlopt:LD_NOPE\n"), "t.yaml"));
  EXPECT_EQ(algorithm.line, first + 1);
  EXPECT_EQ(algorithm.key_path, "optimizer.name");

  const auto set = optimizerError(
      loadProblemText(minimal(), "t.yaml", {"optimizer.name=ga", "optimizer.options.generationz=3"}));
  EXPECT_EQ(set.file, "--set");
  EXPECT_EQ(set.key_path, "optimizer.options.generationz");
  EXPECT_THAT(set.detail, HasSubstr("(in --set optimizer.options.generationz=3)"));
  EXPECT_NO_THROW(validateOptimizer(loadProblemText(minimal(), "t.yaml")));
}

// yaml-cpp's LoadAll loops for ever on a stray token after a top-level flow mapping (found by
// the fuzzer): the loader must stop and name the place.
TEST(ProblemFile, TextAfterAFlowMappingIsRefusedNotLoopedOn) {
  for (const char* text : {"{a}, b", "{name: in}, s0,0,0,0]}}", "{a: 1}\n, b\n"}) {
    const auto e = loadError(text);
    EXPECT_THAT(e.detail, HasSubstr("invalid YAML")) << text;
    EXPECT_GT(e.line, 0) << text;
  }
  EXPECT_NO_THROW(loadProblemText(minimal() + "---\n---\n", "t.yaml"));  // empty documents are fine
}

TEST(ProblemFile, NameWithPathPartsIsRefused) {
  for (const char* name : {"../../x", "/abs/x", "a\\\\b", "..", "."}) {
    const auto e = loadError(minimalWith(1, std::string("name: '") + name + "'"));
    EXPECT_EQ(e.key_path, "name") << name;
    EXPECT_THAT(e.detail, HasSubstr("expected a plain name")) << name;
  }
}

TEST(ProblemFile, HugeFreeMappingLoadsInLinearTime) {
  // 200 000 keys compared pairwise are 2e10 string comparisons (minutes); hashed, a fraction of a
  // second. The duplicate at the end must still be found.
  std::string guess = "initial_guess: {";
  for (int i = 0; i < 200000; ++i) guess.append("k").append(std::to_string(i)).append(": 1, ");
  const auto e = loadError(minimalPlus(guess + "k7: 2}\n"));
  EXPECT_EQ(e.key_path, "initial_guess.k7");
  EXPECT_THAT(e.detail, HasSubstr("duplicate key"));
}

TEST(ProblemFile, SampleBudgetIsCheckedAtTheKeyThatExceedsIt) {
  const auto durations = loadError(minimalPlus("trajectory: {segment_durations: [1e9, 1e9]}\n"));
  EXPECT_EQ(durations.key_path, "trajectory.segment_durations");
  EXPECT_THAT(durations.detail, HasSubstr("samples; at most"));
  const auto settle = loadError(minimalPlus("objective: {settle_time: 1e12}\n"));
  EXPECT_EQ(settle.key_path, "objective.settle_time");
  const auto dt = loadError(minimal(), {"simulation.output_dt=1e-9"});
  EXPECT_EQ(dt.file, "--set");
  EXPECT_THAT(dt.detail, HasSubstr("samples; at most"));
}

TEST(ProblemFile, DeepNestingIsAnErrorWithAPosition) {
  const auto e = loadError(minimalPlus("initial_guess: " + std::string(5000, '[') + std::string(5000, ']') + "\n"));
  EXPECT_GT(e.line, 0);
  EXPECT_THAT(e.detail, HasSubstr("nested deeper than"));
}

}  // namespace
}  // namespace flexplan
