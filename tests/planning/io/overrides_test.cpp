// The --set parser (applyOverride, declared in planning/spec/schema.hpp): the path walked through
// the document by the schema tables, keys added only where a table allows them, and every bad
// path refused against the override; then the same through the loader on an arm document.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"
#include "planning/spec/schema.hpp"
#include "support/problem_file_errors.hpp"
#include "support/schema_tables.hpp"

namespace flexplan {
namespace {

using flexplan::testing::loadError;
using schema::MapSchema;
using schema::Shape;
using ::testing::HasSubstr;
using ::testing::Not;

const MapSchema kLink{{{"length", true}, {"elements"}}};
const MapSchema kDamping{{{"alpha"}, {"beta"}}};
using testing::kBody;
using testing::kLeg;
using testing::kWheel;
const MapSchema kRobot{{{"links", false, Shape::MapList, &kLink},
                        {"damping", false, Shape::Map, &kDamping},
                        {"body", false, Shape::Typed, nullptr, &kBody}}};
const MapSchema kOptimizer{{{"name"}, {"options", false, Shape::FreeMap}}};
const MapSchema kLimits{{{"q"}, {"tau"}}};
const MapSchema kDocument{{{"name", true},
                           {"robot", true, Shape::Map, &kRobot},
                           {"optimizer", false, Shape::Map, &kOptimizer},
                           {"limits", false, Shape::Map, &kLimits}}};

const char* const kText =
    "name: t\n"
    "robot:\n"
    "  links: [{length: 1}, {length: 2, elements: 3}]\n"
    "  colour: red\n"
    "  body: {type: leg, length: 0.5}\n"
    "limits: {q: [[-1, 1], [-2, 2]]}\n";

/// Applies `text` to a fresh copy of kText; returns the document and the path applyOverride gave.
struct Applied {
  YAML::Node doc;
  std::string origin;
};
Applied apply(const std::string& text, const std::string& yaml = kText) {
  Applied a{YAML::Load(yaml), ""};
  a.origin = schema::applyOverride(a.doc, text, kDocument);
  return a;
}

ProblemFileError overrideError(const std::string& text, const std::string& yaml = kText) {
  try {
    apply(text, yaml);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ProblemFileError for " << text;
  return ProblemFileError("", 0, 0, "", "");
}

std::string scalarAt(const YAML::Node& node) {
  return node.IsScalar() ? node.Scalar() : "(not a scalar)";
}

TEST(ApplyOverride, ReplacesAValueInPlaceAndReturnsItsPath) {
  const Applied a = apply("robot.links[1].elements=6");
  EXPECT_EQ(a.origin, "robot.links[1].elements");
  EXPECT_EQ(scalarAt(a.doc["robot"]["links"][1]["elements"]), "6");
  EXPECT_EQ(scalarAt(a.doc["robot"]["links"][1]["length"]), "2");
  EXPECT_EQ(scalarAt(a.doc["robot"]["links"][0]["length"]), "1");
  EXPECT_EQ(scalarAt(a.doc["name"]), "t");
}

TEST(ApplyOverride, ValuesAreParsedAsYaml) {
  const Applied seq = apply("limits.tau=[1, 2.5]");
  ASSERT_TRUE(seq.doc["limits"]["tau"].IsSequence());
  EXPECT_EQ(seq.doc["limits"]["tau"].size(), 2u);
  EXPECT_EQ(scalarAt(seq.doc["limits"]["tau"][1]), "2.5");
  EXPECT_EQ(seq.origin, "limits.tau");

  const Applied map = apply("robot.links[0]={length: 3, elements: 1}");
  EXPECT_EQ(map.origin, "robot.links[0]");
  EXPECT_EQ(scalarAt(map.doc["robot"]["links"][0]["elements"]), "1");
  EXPECT_EQ(map.doc["robot"]["links"].size(), 2u);

  const Applied item = apply("limits.q[1]=[-3, 3]");  // into a value's own sequence
  EXPECT_EQ(item.origin, "limits.q[1]");
  EXPECT_EQ(scalarAt(item.doc["limits"]["q"][1][0]), "-3");
  EXPECT_EQ(scalarAt(item.doc["limits"]["q"][0][0]), "-1");

  // Everything after the first '=' is the value.
  EXPECT_EQ(scalarAt(apply("name=a=b").doc["name"]), "a=b");
}

TEST(ApplyOverride, AddsKeysAndMappingsTheTablesAllowAndReturnsTheFirstCreated) {
  const Applied alpha = apply("robot.damping.alpha=0.1");
  EXPECT_EQ(alpha.origin, "robot.damping");
  EXPECT_EQ(scalarAt(alpha.doc["robot"]["damping"]["alpha"]), "0.1");

  const Applied option = apply("optimizer.options.print_level=0");
  EXPECT_EQ(option.origin, "optimizer");
  EXPECT_EQ(scalarAt(option.doc["optimizer"]["options"]["print_level"]), "0");

  // Free-map keys may contain dots: the rest of the path is the key.
  const Applied dotted = apply("optimizer.options.global.generations=5");
  EXPECT_EQ(scalarAt(dotted.doc["optimizer"]["options"]["global.generations"]), "5");

  const Applied leaf = apply("limits.tau=[1, 1]");
  EXPECT_EQ(leaf.origin, "limits.tau");
}

TEST(ApplyOverride, KeysOutsideTheTablesMayBeReplacedNotAdded) {
  const Applied colour = apply("robot.colour=blue");
  EXPECT_EQ(scalarAt(colour.doc["robot"]["colour"]), "blue");
  const ProblemFileError e = overrideError("robot.size=2");
  EXPECT_EQ(e.key_path, "robot.size");
  EXPECT_EQ(
      e.detail,
      "unknown key \"size\" (allowed in robot: links, damping, body) (in --set robot.size=2)");
  EXPECT_EQ(overrideError("nmae=x").detail,
            "unknown key \"nmae\" (allowed in the document: name, robot, optimizer, limits) (in "
            "--set nmae=x)");
}

TEST(ApplyOverride, TypedMappingsUseTheTableOfTheirType) {
  EXPECT_EQ(scalarAt(apply("robot.body.knees=2").doc["robot"]["body"]["knees"]), "2");
  EXPECT_EQ(overrideError("robot.body.radius=1").detail,
            "unknown key \"radius\" (allowed in robot.body: type, length, knees) (in --set "
            "robot.body.radius=1)");
  // A type no table has: nothing can be added, and no keys can be listed.
  const std::string wing = "name: t\nrobot: {body: {type: wing}}\n";
  EXPECT_EQ(overrideError("robot.body.span=1", wing).detail,
            "unknown key \"span\" (in --set robot.body.span=1)");
}

TEST(ApplyOverride, BadPathsAreRefusedAgainstTheOverride) {
  struct Case {
    std::string text, key_path, detail;
  };
  const std::vector<Case> cases = {
      {"robot.links[7].length=1", "robot.links[7]",
       "index 7 is out of range: robot.links has 2 entries"},
      {"name.x=1", "name.x", "name is \"t\", not a mapping"},
      {"name[0]=1", "name[0]", "name is \"t\", not a sequence"},
      {"limits.q[1].x=1", "limits.q[1].x", "limits.q[1] is a sequence, not a mapping"},
      {"limits.tau[0]=1", "limits.tau", "does not exist; set limits.tau as a whole instead"},
      {"robot.links[x]=1", "robot.links", "malformed index in key path"},
      {"robot.links[-1]=1", "robot.links", "malformed index in key path"},
      {"robot.links[0]x=1", "robot.links[0]", "malformed key path"},
      {"robot..links=1", "robot", "malformed key path"},
      {"robot.=1", "robot", "malformed key path"},
      {"=1", "", "empty key path"},
      {"name", "name", "expected key.path=value"},
      {"name=[1, 2", "name", "value is not valid YAML: "},
      // YAML::Load keeps the first document only: the rest would be dropped silently.
      {"name=x\n---\nfoo", "name", "expected one YAML document, got a second one"},
      {"name={a: 1}, b", "name", "unexpected text after the end of the document"},
  };
  for (const Case& c : cases) {
    const ProblemFileError e = overrideError(c.text);
    EXPECT_EQ(e.file, "--set") << c.text;
    EXPECT_EQ(e.line, 0) << c.text;
    EXPECT_EQ(e.column, 0) << c.text;
    EXPECT_EQ(e.key_path, c.key_path) << c.text;
    EXPECT_THAT(e.detail, HasSubstr(c.detail)) << c.text;
    EXPECT_THAT(e.detail, HasSubstr("(in --set " + c.text + ")")) << c.text;
  }
}

TEST(ApplyOverride, AValueMayEndItsDocumentOrBeFollowedByEmptyOnes) {
  EXPECT_EQ(scalarAt(apply("name=x\n...\n").doc["name"]), "x");
  EXPECT_EQ(scalarAt(apply("name=x\n---\n").doc["name"]), "x");
}

TEST(ApplyOverride, AnOverrideStandingForAnotherOptionIsRefusedAgainstThatOption) {
  YAML::Node doc = YAML::Load(kText);
  try {
    schema::applyOverride(doc, OverrideText("optimizer.name=ga\n---\nx", "--optimizer", "ga\n---\nx"),
                          kDocument);
    ADD_FAILURE() << "expected a ProblemFileError";
  } catch (const ProblemFileError& e) {
    EXPECT_EQ(e.file, "--optimizer");
    EXPECT_THAT(e.detail, HasSubstr("(in --optimizer ga\n---\nx)"));
  }
}

TEST(ApplyOverride, LaterOverridesSeeEarlierOnes) {
  YAML::Node doc = YAML::Load(kText);
  EXPECT_EQ(schema::applyOverride(doc, "robot.damping={alpha: 1}", kDocument), "robot.damping");
  EXPECT_EQ(schema::applyOverride(doc, "robot.damping.beta=2", kDocument), "robot.damping.beta");
  EXPECT_EQ(schema::applyOverride(doc, "robot.damping.alpha=3", kDocument), "robot.damping.alpha");
  EXPECT_EQ(scalarAt(doc["robot"]["damping"]["alpha"]), "3");
  EXPECT_EQ(scalarAt(doc["robot"]["damping"]["beta"]), "2");
}

// --------------------------------------------------------------------------------------------
// Through the loader, on a two-link arm.

const std::string kArm =
    "name: t\n"
    "robot:\n"
    "  type: planar_flexible_chain\n"
    "  joints: [{hub_inertia: 0.001}, {hub_inertia: 0.001}]\n"
    "  links:\n"
    "    - {length: 0.25, youngs_modulus: 7.1e10, density: 2700,\n"
    "       section: {area: 4.8e-5, second_moment: 6.4e-11}}\n"
    "    - {length: 0.25, youngs_modulus: 7.1e10, density: 2700,\n"
    "       section: {area: 4.8e-5, second_moment: 6.4e-11}}\n"
    "start: {q: [0.1, 0.2]}\n";

TEST(Overrides, OverridesMayAddKeysTheSchemaKnows) {
  const ProblemSpec spec = loadProblemText(
      kArm, "t.yaml",
      {"robot.payload.mass=0.2", "robot.damping={alpha: 0.1}", "optimizer.options.print_level=0",
       "initial_guess.via1.q1=0.3", "goal={position: [0.1, 0.2]}", "limits.q=[[-3, 3], [-3, 3]]",
       "limits.q[1]=[-1, 1]"});
  const auto& robot = flexibleChainParams(spec);
  EXPECT_EQ(robot.payload_mass, 0.2);
  EXPECT_EQ(robot.damping_alpha, 0.1);
  EXPECT_EQ(std::get<long>(spec.optimizer.options.at("print_level")), 0);
  EXPECT_EQ(spec.initial_guess.at("via1.q1"), 0.3);
  EXPECT_EQ(spec.goal.kind, GoalSpec::Kind::Cartesian);
  EXPECT_EQ(spec.limits.q[1], (std::pair<double, double>{-1, 1}));
}

TEST(Overrides, ErrorsAtKeysAnOptionWroteNameTheOptionAsTyped) {
  const std::vector<OverrideText> to = {OverrideText("goal={q: [2, 0.90000000000000002, 1]}", "--to", "2.0,0.9,1")};
  try {
    loadProblemText(kArm, "t.yaml", to);
    ADD_FAILURE() << "expected a ProblemFileError";
  } catch (const ProblemFileError& e) {
    EXPECT_EQ(e.file, "--to");
    EXPECT_EQ(e.key_path, "goal.q");
    EXPECT_THAT(e.detail, HasSubstr("expected 2 entries"));
    EXPECT_THAT(e.detail, HasSubstr("(in --to 2.0,0.9,1)"));
    EXPECT_THAT(e.what(), Not(HasSubstr("--set"))) << e.what();
  }
}

TEST(Overrides, BadOverridePathsAreRejectedWithThePath) {
  struct Case {
    std::string override_text, key_path, detail;
  };
  const std::vector<Case> cases = {
      {"robot.links[7].length=1", "robot.links[7]", "index 7 is out of range"},
      {"robot.nosuch=1", "robot.nosuch", "unknown key \"nosuch\""},
      {"start.q.x=1", "start.q.x", "not a mapping"},
      {"start.q[0].x=1", "start.q[0].x", "not a mapping"},
      {"optimizer.name", "optimizer.name", "expected key.path=value"},
      {"limits.tau[0]=1", "limits.tau", "does not exist"},
      {"optimizer..name=ga", "optimizer", "malformed"},
      {"=1", "", "empty key path"},
  };
  for (const Case& c : cases) {
    const auto e = loadError(kArm, {c.override_text});
    EXPECT_EQ(e.file, "--set") << c.override_text;
    EXPECT_EQ(e.line, 0) << c.override_text;
    EXPECT_EQ(e.key_path, c.key_path) << c.override_text;
    EXPECT_THAT(e.detail, HasSubstr(c.detail)) << c.override_text;
    EXPECT_THAT(e.what(), HasSubstr(c.override_text)) << c.override_text;
  }
}

}  // namespace
}  // namespace flexplan
