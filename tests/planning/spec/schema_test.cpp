// The schema engine on small documents of its own: MapReader's key checks (unknown, duplicate,
// required, shapes), the value readers' "expected X, got Y" with path, line and column, and the
// errors reported against a --set override or a model's validate() field.
#include "planning/spec/schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "planning/spec/problem_file_error.hpp"
#include "support/schema_tables.hpp"

namespace flexplan {
namespace {

using schema::At;
using schema::Bound;
using schema::MapReader;
using schema::MapSchema;
using schema::Shape;
using schema::Source;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

const MapSchema kInner{{{"x", true}, {"y"}}};
const MapSchema kItem{{{"name", true}, {"size"}}};
const MapSchema kRoot{{{"title", true},
                       {"inner", false, Shape::Map, &kInner},
                       {"items", false, Shape::MapList, &kItem},
                       {"options", false, Shape::FreeMap},
                       {"count"}}};

/// A parsed document and its source; at() is its root with the empty path.
struct Doc {
  Source src;
  YAML::Node node;
  Doc(const std::string& yaml, std::vector<schema::Override> overrides = {})
      : src{"s.yaml", std::move(overrides)}, node(YAML::Load(yaml)) {}
  At at(const std::string& path = "") const { return At(node, path, &src); }
  /// The value of a one-key document "v: <value>", at the path "v".
  At value() const { return At(node["v"], "v", &src); }
};

template <class F>
ProblemFileError errorOf(F&& f) {
  try {
    f();
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ProblemFileError";
  return ProblemFileError("", 0, 0, "", "");
}

/// The error of reading the scalar or sequence `value` (written on line 1 after "v: ") with `read`.
template <class F>
ProblemFileError valueError(const std::string& value, F&& read) {
  const Doc d("v: " + value + "\n");
  return errorOf([&] { read(d.value()); });
}

// --------------------------------------------------------------------------------------------
// MapReader.

TEST(MapReader, ReadsPresentKeysAndTreatsNullAsAbsent) {
  const Doc d("title: t\ninner: {x: 1}\ncount: ~\n");
  const MapReader r(d.at(), kRoot);
  EXPECT_TRUE(r.has("title"));
  EXPECT_FALSE(r.has("count"));  // null: use the default
  EXPECT_FALSE(r.optional("count").has_value());
  EXPECT_FALSE(r.has("items"));
  EXPECT_TRUE(r.list("items").empty());
  EXPECT_TRUE(r.freeMap("options").empty());
  EXPECT_EQ(schema::text(r.required("title")), "t");
  const auto inner = r.map("inner");
  ASSERT_TRUE(inner.has_value());
  const At x = inner->required("x");
  EXPECT_EQ(x.path, "inner.x");
  EXPECT_EQ(schema::number(x), 1.0);
  // required() hands a null on, for the value reader to report.
  const auto e = errorOf([&] { schema::number(r.required("count")); });
  EXPECT_EQ(e.key_path, "count");
  EXPECT_EQ(e.detail, "expected a number, got null");
}

TEST(MapReader, UnknownKeyNamesItsPathLineAndTheAllowedKeys) {
  const Doc d("title: t\ninner:\n  x: 1\n  z: 2\n");
  const auto e = errorOf([&] { MapReader(d.at(), kRoot).map("inner"); });
  EXPECT_EQ(e.file, "s.yaml");
  EXPECT_EQ(e.key_path, "inner.z");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.column, 3);
  EXPECT_EQ(e.detail, "unknown key \"z\" (allowed here: x, y)");
  EXPECT_STREQ(e.what(), "s.yaml:4:3: inner.z: unknown key \"z\" (allowed here: x, y)");

  const Doc top("title: t\ncolour: red\n");
  const auto t = errorOf([&] { MapReader(top.at(), kRoot); });
  EXPECT_EQ(t.key_path, "colour");
  EXPECT_EQ(t.line, 2);
  EXPECT_EQ(t.detail, "unknown key \"colour\" (allowed here: title, inner, items, options, count)");
}

TEST(MapReader, DuplicateKeyIsAnErrorAtTheSecond) {
  const Doc d("title: a\ncount: 1\ntitle: b\n");
  const auto e = errorOf([&] { MapReader(d.at(), kRoot); });
  EXPECT_EQ(e.key_path, "title");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 1);
  EXPECT_EQ(e.detail, "duplicate key \"title\"");
}

TEST(MapReader, MissingRequiredKeyPointsAtTheMappingThatLacksIt) {
  const Doc d("count: 1\ninner: {y: 2}\n");
  const auto top = errorOf([&] { MapReader(d.at(), kRoot); });
  EXPECT_EQ(top.key_path, "title");
  EXPECT_EQ(top.line, 1);
  EXPECT_EQ(top.column, 1);
  EXPECT_EQ(top.detail, "missing required key \"title\"");

  const Doc nested("title: t\ninner: {y: 2}\n");
  const auto e = errorOf([&] { MapReader(nested.at(), kRoot).map("inner"); });
  EXPECT_EQ(e.key_path, "inner.x");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 8);  // the flow mapping's "{"
  EXPECT_EQ(e.detail, "missing required key \"x\"");
}

TEST(MapReader, RefusesANonMappingAndNonScalarKeys) {
  const Doc seq("- a\n- b\n");
  const auto e = errorOf([&] { MapReader(seq.at(), kRoot); });
  EXPECT_EQ(e.key_path, "");
  EXPECT_STREQ(e.what(), "s.yaml:1:1: expected a mapping, got a sequence");

  const Doc key("{[a, b]: 1, title: t}\n");
  EXPECT_EQ(errorOf([&] { MapReader(key.at(), kRoot); }).detail,
            "expected a key name, got a sequence");

  const Doc inner("title: t\ninner: 5\n");
  const auto i = errorOf([&] { MapReader(inner.at(), kRoot).map("inner"); });
  EXPECT_EQ(i.key_path, "inner");
  EXPECT_EQ(i.detail, "expected a mapping, got \"5\"");
}

TEST(MapReader, ReadingAKeyTheTableDoesNotListIsAProgrammingError) {
  const Doc d("title: t\n");
  const MapReader r(d.at(), kRoot);
  try {
    r.has("subtitle");
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("\"subtitle\", which its schema table does not list"));
  }
  EXPECT_THROW(r.map("count"), std::logic_error);      // a Value key read as a mapping
  EXPECT_THROW(r.list("inner"), std::logic_error);     // a Map key read as a list
  EXPECT_THROW(r.freeMap("items"), std::logic_error);  // a MapList key read as a free map
}

TEST(MapReader, ListsCheckEveryElementWithItsIndexInThePath) {
  const Doc d("title: t\nitems:\n  - {name: a}\n  - {name: b, size: 2}\n");
  const std::vector<MapReader> items = MapReader(d.at(), kRoot).list("items");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[1].at().path, "items[1]");
  EXPECT_EQ(items[1].required("size").path, "items[1].size");
  EXPECT_EQ(schema::integer(items[1].required("size"), 0), 2);

  const Doc bad("title: t\nitems:\n  - {name: a}\n  - {name: b, colour: red}\n");
  const auto e = errorOf([&] { MapReader(bad.at(), kRoot).list("items"); });
  EXPECT_EQ(e.key_path, "items[1].colour");
  EXPECT_EQ(e.line, 4);

  const Doc scalar("title: t\nitems: 5\n");
  EXPECT_EQ(errorOf([&] { MapReader(scalar.at(), kRoot).list("items"); }).detail,
            "expected a sequence of mappings, got \"5\"");
}

TEST(MapReader, FreeMapsKeepDocumentOrderAndRefuseDuplicates) {
  const Doc d("title: t\noptions: {b: 1, a.c: x}\n");
  const auto options = MapReader(d.at(), kRoot).freeMap("options");
  ASSERT_EQ(options.size(), 2u);
  EXPECT_EQ(options[0].first, "b");
  EXPECT_EQ(options[1].first, "a.c");
  EXPECT_EQ(options[1].second.path, "options.a.c");
  EXPECT_EQ(schema::text(options[1].second), "x");

  const Doc dup("title: t\noptions: {b: 1, b: 2}\n");
  const auto e = errorOf([&] { MapReader(dup.at(), kRoot).freeMap("options"); });
  EXPECT_EQ(e.key_path, "options.b");
  EXPECT_EQ(e.detail, "duplicate key \"b\"");
  const Doc seq("title: t\noptions: [1]\n");
  EXPECT_EQ(errorOf([&] { MapReader(seq.at(), kRoot).freeMap("options"); }).detail,
            "expected a mapping, got a sequence");
}

TEST(MapReader, RefuseFailsAtTheFirstPresentKey) {
  const Doc d("title: t\ncount: 3\ninner: {x: 1}\n");
  const MapReader r(d.at(), kRoot);
  EXPECT_NO_THROW(r.refuse({"items", "options"}, "not here"));
  const auto e = errorOf([&] { r.refuse({"items", "inner", "count"}, "not for this robot"); });
  EXPECT_EQ(e.key_path, "inner");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.detail, "not for this robot");
}

// --------------------------------------------------------------------------------------------
// Tables.

using testing::kBody;
using testing::kLeg;
using testing::kWheel;
const MapSchema kRobot{{{"body", true, Shape::Typed, nullptr, &kBody},
                        {"parts", false, Shape::MapList, &kItem},
                        {"tags", false, Shape::FreeMap}}};

TEST(MapSchema, FindAndNames) {
  EXPECT_EQ(kRoot.find("items")->shape, Shape::MapList);
  EXPECT_TRUE(kRoot.find("title")->required);
  EXPECT_EQ(kRoot.find("nope"), nullptr);
  EXPECT_EQ(kInner.names(), "x, y");
  EXPECT_EQ(MapSchema{}.names(), "");
}

TEST(MapSchema, TypedKeysTakeTheTableTheirTypeNames) {
  const schema::KeySpec& body = *kRobot.find("body");
  EXPECT_EQ(schema::schemaOf(body, YAML::Load("{type: leg, length: 1}")), &kLeg);
  EXPECT_EQ(schema::schemaOf(body, YAML::Load("{radius: 1, type: wheel}")), &kWheel);
  EXPECT_EQ(schema::schemaOf(body, YAML::Load("{type: wing}")), nullptr);
  EXPECT_EQ(schema::schemaOf(body, YAML::Load("{radius: 1}")), nullptr);
  EXPECT_EQ(schema::schemaOf(body, YAML::Load("[leg]")), nullptr);
  EXPECT_EQ(schema::schemaOf(*kRoot.find("inner"), YAML::Load("5")), &kInner);  // Map: its sub
}

TEST(MapSchema, CollectPathsNormalizesListsAndFreeMapsAndMergesTypes) {
  std::vector<std::string> paths;
  schema::collectPaths(kRobot, "robot.", paths);
  EXPECT_THAT(paths,
              ElementsAre("robot.body", "robot.body.type", "robot.body.radius", "robot.body.length",
                          "robot.body.knees", "robot.parts", "robot.parts[].name",
                          "robot.parts[].size", "robot.tags", "robot.tags.*"));
}

// --------------------------------------------------------------------------------------------
// Value readers.

TEST(SchemaNumber, ReadsDecimalsExponentsAndMultiplesOfPi) {
  const auto read = [](const std::string& value, Bound bound = Bound::Any) {
    const Doc d("v: " + value + "\n");
    return schema::number(d.value(), bound);
  };
  EXPECT_EQ(read("1.5"), 1.5);
  EXPECT_EQ(read("-2e-3"), -2e-3);
  EXPECT_EQ(read("+4"), 4.0);
  EXPECT_EQ(read(".5"), 0.5);
  EXPECT_DOUBLE_EQ(read("pi"), std::numbers::pi);
  EXPECT_DOUBLE_EQ(read("-pi/2"), -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(read("-3*pi/4"), -0.75 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(read("2 * pi"), 2 * std::numbers::pi);
  EXPECT_EQ(read("0", Bound::NonNegative), 0.0);
  EXPECT_EQ(read("1e-300", Bound::Positive), 1e-300);
}

TEST(SchemaNumber, RefusalsSayWhatWasExpectedAndWhatWasGiven) {
  const auto number = [](Bound b) { return [b](const At& at) { schema::number(at, b); }; };
  const auto e = valueError("abc", number(Bound::Any));
  EXPECT_EQ(e.key_path, "v");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 4);
  EXPECT_STREQ(e.what(), "s.yaml:1:4: v: expected a number, got \"abc\"");
  EXPECT_EQ(valueError("0", number(Bound::Positive)).detail, "expected a number > 0, got \"0\"");
  EXPECT_EQ(valueError("-1", number(Bound::NonNegative)).detail,
            "expected a number >= 0, got \"-1\"");
  EXPECT_EQ(valueError("[1]", number(Bound::Any)).detail, "expected a number, got a sequence");
  EXPECT_EQ(valueError("{a: 1}", number(Bound::Any)).detail, "expected a number, got a mapping");
  EXPECT_EQ(valueError("~", number(Bound::Any)).detail, "expected a number, got null");
  // Not numbers here: infinities, NaN, hex, overflow, a division by zero, text after a number.
  for (const char* bad : {"inf", ".inf", "nan", "0x10", "1e400", "pi/0", "2pi", "1.5m"}) {
    EXPECT_EQ(valueError(bad, number(Bound::Any)).detail,
              std::string("expected a number, got \"") + bad + "\"")
        << bad;
  }
}

TEST(SchemaNumber, NumberOrFreeTakesFree) {
  const Doc free_value("v: free\n"), two("v: 2\n");
  EXPECT_FALSE(schema::numberOrFree(free_value.value()).has_value());
  EXPECT_EQ(schema::numberOrFree(two.value()), 2.0);
  EXPECT_EQ(valueError("fixed", [](const At& at) { schema::numberOrFree(at); }).detail,
            "expected a number or free, got \"fixed\"");
}

TEST(SchemaInteger, TakesIntegersInRangeOnly) {
  const Doc d("v: 7\n"), plus("v: +3\n");
  EXPECT_EQ(schema::integer(d.value(), 1), 7);
  EXPECT_EQ(schema::integer(plus.value(), 1, 5), 3);
  EXPECT_EQ(valueError("3.0", [](const At& at) { schema::integer(at, 1); }).detail,
            "expected an integer >= 1, got \"3.0\"");
  EXPECT_EQ(valueError("6", [](const At& at) { schema::integer(at, 1, 5); }).detail,
            "expected an integer in [1, 5], got \"6\"");
  EXPECT_EQ(valueError("[1]", [](const At& at) { schema::integer(at, 0); }).detail,
            "expected an integer >= 0, got a sequence");
  EXPECT_EQ(schema::parseInteger("-12"), -12L);
  EXPECT_EQ(schema::parseInteger("+5"), 5L);
  EXPECT_FALSE(schema::parseInteger("").has_value());
  EXPECT_FALSE(schema::parseInteger("5x").has_value());
  EXPECT_FALSE(schema::parseInteger("99999999999999999999").has_value());
}

TEST(SchemaScalars, BooleanTextAndChoice) {
  const Doc yes("v: True\n"), no("v: false\n");
  EXPECT_TRUE(schema::boolean(yes.value()));
  EXPECT_FALSE(schema::boolean(no.value()));
  EXPECT_EQ(valueError("yes", [](const At& at) { schema::boolean(at); }).detail,
            "expected true or false, got \"yes\"");
  EXPECT_EQ(valueError("\"\"", [](const At& at) { schema::text(at); }).detail,
            "expected a non-empty string, got \"\"");
  const Doc adams("v: adams\n");
  EXPECT_EQ(schema::choice(adams.value(), {"bdf", "adams"}), "adams");
  const auto e = valueError("rk45", [](const At& at) { schema::choice(at, {"bdf", "adams"}); });
  EXPECT_EQ(e.key_path, "v");
  EXPECT_EQ(e.detail, "expected one of bdf | adams, got \"rk45\"");
  EXPECT_EQ(schema::joinChoices({"a"}), "a");
  EXPECT_EQ(schema::joinChoices({}), "");
}

TEST(SchemaScalars, OptionValuesTakeTheTypeTheTextHas) {
  const Doc d("{i: 3, d: 0.5, b: true, s: adaptive, y: yes, q: '5', seq: [1]}\n");
  const auto option = [&](const char* key) {
    return schema::optionValue(At(d.node[key], key, &d.src));
  };
  EXPECT_EQ(std::get<long>(option("i")), 3);
  EXPECT_EQ(std::get<double>(option("d")), 0.5);
  EXPECT_EQ(std::get<bool>(option("b")), true);
  EXPECT_EQ(std::get<std::string>(option("s")), "adaptive");
  EXPECT_EQ(std::get<std::string>(option("y")), "yes");
  EXPECT_EQ(std::get<std::string>(option("q")), "5");  // quoted: a string
  const auto e = errorOf([&] { option("seq"); });
  EXPECT_EQ(e.key_path, "seq");
  EXPECT_EQ(e.detail, "expected a scalar (number, true/false or string), got a sequence");
}

TEST(SchemaSequences, ElementsAreCheckedWithTheirIndex) {
  const Doc d("v: [1, 2.5, pi]\n");
  EXPECT_THAT(schema::numbers(d.value()), ElementsAre(1.0, 2.5, std::numbers::pi));
  const auto e = valueError("[1, -2]", [](const At& at) { schema::numbers(at, Bound::Positive); });
  EXPECT_EQ(e.key_path, "v[1]");
  EXPECT_EQ(e.column, 8);
  EXPECT_EQ(e.detail, "expected a number > 0, got \"-2\"");
  EXPECT_EQ(valueError("3", [](const At& at) { schema::numbers(at); }).detail,
            "expected a sequence of numbers, got \"3\"");
  const std::vector<At> items = schema::sequence(d.value(), "a list");
  ASSERT_EQ(items.size(), 3u);
  EXPECT_EQ(items[2].path, "v[2]");
}

TEST(SchemaSequences, SizesAreCheckedWithTheReason) {
  const Doc d("v: [1, 2, 3]\n");
  EXPECT_EQ(schema::jointVector(d.value(), 3), Eigen::Vector3d(1, 2, 3));
  EXPECT_THAT(schema::jointNumbers(d.value(), 3, Bound::Positive), ElementsAre(1.0, 2.0, 3.0));
  const auto joints = errorOf([&] { schema::jointNumbers(d.value(), 2); });
  EXPECT_EQ(joints.key_path, "v");
  EXPECT_EQ(joints.detail, "expected 2 entries (one per joint), got 3");
  EXPECT_EQ(errorOf([&] { schema::jointVector(d.value(), 1); }).detail,
            "expected 1 entry (one per joint), got 3");
  EXPECT_EQ(schema::entries(0), "0 entries");
  EXPECT_EQ(schema::entries(1), "1 entry");
}

TEST(SchemaSequences, Vector2AndVector3) {
  const Doc two("v: [0.5, -1]\n"), three("v: [1, 2, 3]\n");
  EXPECT_EQ(schema::vector2(two.value()), Eigen::Vector2d(0.5, -1.0));
  EXPECT_EQ(schema::vector3(three.value()), Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(errorOf([&] { schema::vector3(two.value()); }).detail,
            "expected 3 entries (x, y, z), got 2");
  EXPECT_EQ(errorOf([&] { schema::vector3(two.value(), "x, y, heading"); }).detail,
            "expected 3 entries (x, y, heading), got 2");
  EXPECT_EQ(errorOf([&] { schema::vector2(three.value()); }).detail,
            "expected 2 entries (x, y), got 3");
  EXPECT_EQ(valueError("[1, a, 3]", [](const At& at) { schema::vector3(at); }).key_path, "v[1]");
}

TEST(SchemaSequences, IntervalsNeedLoBelowHi) {
  const Doc d("v: [-pi, pi]\n");
  const auto [lo, hi] = schema::interval(d.value());
  EXPECT_DOUBLE_EQ(lo, -std::numbers::pi);
  EXPECT_DOUBLE_EQ(hi, std::numbers::pi);
  EXPECT_EQ(valueError("[2, 1]", [](const At& at) { schema::interval(at); }).detail,
            "expected lo < hi, got [2, 1]");
  EXPECT_EQ(valueError("[1, 1]", [](const At& at) { schema::interval(at); }).detail,
            "expected lo < hi, got [1, 1]");
  EXPECT_EQ(valueError("[1, 2, 3]", [](const At& at) { schema::interval(at); }).detail,
            "expected 2 entries ([lo, hi]), got 3");
  EXPECT_EQ(
      valueError("[0, 1]", [](const At& at) { schema::interval(at, Bound::Positive); }).key_path,
      "v[0]");
}

TEST(SchemaSequences, JointIntervalsTakeOnePairOrOnePerJoint) {
  const Doc one("v: [-1, 1]\n"), each("v: [[-1, 1], [-2, 2]]\n");
  using Pairs = std::vector<std::pair<double, double>>;
  EXPECT_EQ(schema::jointIntervals(one.value(), 3), (Pairs{{-1, 1}, {-1, 1}, {-1, 1}}));
  EXPECT_EQ(schema::jointIntervals(each.value(), 2), (Pairs{{-1, 1}, {-2, 2}}));
  EXPECT_EQ(errorOf([&] { schema::jointIntervals(each.value(), 3); }).detail,
            "expected 3 [lo, hi] pairs (one per joint), got 2");
  EXPECT_EQ(valueError("[[-1, 1], [2, -2]]", [](const At& at) { schema::jointIntervals(at, 2); })
                .key_path,
            "v[1]");
  EXPECT_EQ(valueError("5", [](const At& at) { schema::jointIntervals(at, 2); }).detail,
            "expected [lo, hi] or a list of [lo, hi] per joint, got \"5\"");
}

TEST(SchemaText, PathsDescriptionsAndNumbers) {
  EXPECT_EQ(schema::joinPath("", "robot"), "robot");
  EXPECT_EQ(schema::joinPath("robot", "links"), "robot.links");
  EXPECT_EQ(schema::indexPath("robot.links", 3), "robot.links[3]");
  EXPECT_EQ(schema::describe(YAML::Load("abc")), "\"abc\"");
  EXPECT_EQ(schema::describe(YAML::Load("[1]")), "a sequence");
  EXPECT_EQ(schema::describe(YAML::Load("{a: 1}")), "a mapping");
  EXPECT_EQ(schema::describe(YAML::Load("~")), "null");
  EXPECT_EQ(schema::describe(YAML::Node()), "null");
  EXPECT_EQ(schema::formatNumber(0.1), "0.1");
  EXPECT_EQ(schema::formatNumber(-2.0), "-2");
  EXPECT_EQ(schema::formatNumber(1e-7), "1e-07");
}

// --------------------------------------------------------------------------------------------
// Where errors are reported.

TEST(SchemaErrors, ErrorsBelowAnOverriddenPathNameTheOverride) {
  const Doc d("robot:\n  links: [{length: abc}]\n  mass: 2\n",
              {{"robot.links[0].length=abc", "robot.links[0].length"}});
  const At links(d.node["robot"]["links"], "robot.links", &d.src);
  const At length(d.node["robot"]["links"][0]["length"], "robot.links[0].length", &d.src);
  const auto e = errorOf([&] { schema::number(length); });
  EXPECT_EQ(e.file, "--set");
  EXPECT_EQ(e.line, 0);
  EXPECT_EQ(e.column, 0);
  EXPECT_EQ(e.key_path, "robot.links[0].length");
  EXPECT_STREQ(e.what(),
               "--set: robot.links[0].length: expected a number, got \"abc\" (in --set "
               "robot.links[0].length=abc)");
  // Above the override: the file's position, the override mentioned.
  const auto above = errorOf([&] { links.fail("bad links"); });
  EXPECT_EQ(above.file, "s.yaml");
  EXPECT_EQ(above.line, 2);
  EXPECT_EQ(above.detail, "bad links (after --set robot.links[0].length=abc)");
  // Elsewhere: the file alone. "robot.links[0].lengthy" is not below "robot.links[0].length".
  const At mass(d.node["robot"]["mass"], "robot.mass", &d.src);
  EXPECT_EQ(errorOf([&] { mass.fail("too heavy"); }).detail, "too heavy");
  const auto beside =
      errorOf([&] { At(d.node["robot"], "robot.links[0].lengthy", &d.src).fail("x"); });
  EXPECT_EQ(beside.file, "s.yaml");
  EXPECT_EQ(beside.detail, "x");
}

TEST(SchemaErrors, OriginOfIsTheOverrideOrTheFilePosition) {
  const Source src{"s.yaml", {{"optimizer.name=ga", "optimizer.name"}, {"a=1", "a"}}};
  const YAML::Node doc = YAML::Load("optimizer:\n  name: ipopt\n  options: {x: 1}\n");
  const KeyOrigin overridden =
      schema::originOf(src, doc["optimizer"]["name"].Mark(), "optimizer.name");
  EXPECT_EQ(overridden.file, "--set");
  EXPECT_EQ(overridden.line, 0);
  EXPECT_EQ(overridden.override_text, "optimizer.name=ga");
  const KeyOrigin written =
      schema::originOf(src, doc["optimizer"]["options"]["x"].Mark(), "optimizer.options.x");
  EXPECT_EQ(written.file, "s.yaml");
  EXPECT_EQ(written.line, 3);
  EXPECT_EQ(written.column, 16);
  EXPECT_EQ(written.override_text, "");
  const KeyOrigin nowhere = schema::originOf(src, YAML::Mark::null_mark(), "b");
  EXPECT_EQ(nowhere.file, "s.yaml");
  EXPECT_EQ(nowhere.line, 0);
  EXPECT_EQ(schema::originOf(src, YAML::Mark::null_mark(), "a.b").override_text, "a=1");

  const auto e = errorOf([] { schema::failOverride("x.y=1", "x.y", "no such key"); });
  EXPECT_STREQ(e.what(), "--set: x.y: no such key (in --set x.y=1)");
}

TEST(SchemaErrors, AnOverrideStandingForAnotherOptionIsCitedAsTyped) {
  // simulate --to 2.0,0.9 is applied as an override of goal.q: the user never typed that --set.
  const Doc d("goal: {q: [2, 0.9]}\nname: t\n",
              {{"goal.q=[2, 0.90000000000000002]", "goal.q", "--to", "2.0,0.9"}});
  const At q(d.node["goal"]["q"], "goal.q", &d.src);
  const auto e = errorOf([&] { q.fail("expected 3 entries (one per joint), got 2"); });
  EXPECT_STREQ(e.what(), "--to: goal.q: expected 3 entries (one per joint), got 2 (in --to 2.0,0.9)");
  const auto above = errorOf([&] { At(d.node["goal"], "goal", &d.src).fail("bad goal"); });
  EXPECT_EQ(above.detail, "bad goal (after --to 2.0,0.9)");
  const KeyOrigin origin = schema::originOf(d.src, q.node.Mark(), "goal.q");
  EXPECT_EQ(origin.file, "--to");
  EXPECT_EQ(origin.override_text, "2.0,0.9");
  const auto walk = errorOf(
      [] { schema::failOverride(OverrideText("optimizer.name=x", "--optimizer", "x"), "optimizer.name", "bad"); });
  EXPECT_STREQ(walk.what(), "--optimizer: optimizer.name: bad (in --optimizer x)");
}

TEST(SchemaDocuments, ContentAfterTheFirstDocumentIsFound) {
  const auto second = schema::laterDocument("a: 1\n---\nb: 2\n");
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->at.line, 2);
  EXPECT_THAT(second->detail, HasSubstr("expected one YAML document, got a second one"));
  const auto stray = schema::laterDocument("{a: 1}, b");
  ASSERT_TRUE(stray.has_value());
  EXPECT_THAT(stray->detail, HasSubstr("unexpected text after the end of the document"));
  for (const char* one : {"a: 1\n", "x", "", "a: 1\n...\n", "a: 1\n---\n---\n"})
    EXPECT_FALSE(schema::laterDocument(one).has_value()) << one;
}

TEST(SchemaErrors, ValidationMessagesPointAtTheDeepestExistingNode) {
  const Doc d("robot:\n  links:\n    - {length: 0, density: 1}\n    - length: 1\n");
  const At robot(d.node["robot"], "robot", &d.src);
  const auto length = errorOf([&] {
    schema::failValidation(robot, "chain: links[0].length must be > 0, got 0", "chain: ");
  });
  EXPECT_EQ(length.key_path, "robot.links[0].length");
  EXPECT_EQ(length.line, 3);
  EXPECT_EQ(length.column, 16);
  EXPECT_EQ(length.detail, "must be > 0, got 0");
  // links[1].area is not written (it comes from a section): the link's mapping is the place.
  const auto area = errorOf(
      [&] { schema::failValidation(robot, "chain: links[1].area must be > 0", "chain: "); });
  EXPECT_EQ(area.key_path, "robot.links[1].area");
  EXPECT_EQ(area.line, 4);
  EXPECT_EQ(area.column, 7);
  // An index past the end stops at the list.
  const auto past =
      errorOf([&] { schema::failValidation(robot, "chain: links[5].length bad", "chain: "); });
  EXPECT_EQ(past.key_path, "robot.links[5].length");
  EXPECT_EQ(past.line, 3);
  EXPECT_EQ(past.column, 5);
}

}  // namespace
}  // namespace flexplan
