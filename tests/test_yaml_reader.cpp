// Unit tests of the strict YAML readers (lib/morpheus/io/yaml_reader.hpp): every error is an
// InputError naming FILE:LINE:COL (1-based) and the dotted key path.
#include "morpheus/io/yaml_reader.hpp"

#include "morpheus/scenario/scenario.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>
namespace test_yaml_reader {  // the file's own names (the tests compile in unity batches)

namespace fs = std::filesystem;
using morpheus::InputError;
using morpheus::MapReader;
using morpheus::YamlSource;

namespace {

YamlSource source(const std::string& file = "f.yaml") {
  YamlSource s;
  s.file = file;
  return s;
}

// The message of the InputError that `f` throws; a test failure if it throws nothing.
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// ---- MapReader --------------------------------------------------------------------------

TEST(YamlMapReader, DuplicateTopLevelKeyNamesTheSecondOccurrence) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("a: 1\nb: 2\na: 3\n");
  const std::string msg = errorOf([&] { MapReader r(root, "", src); });
  EXPECT_EQ(msg, "f.yaml:3:1: 'a': duplicate key");
}

TEST(YamlMapReader, DuplicateNestedKeyHasFullPathAndColumn) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("outer:\n  x: 1\n  y: 2\n  x: 3\n");
  MapReader top(root, "", src);  // no duplicates at the top
  const std::string msg = errorOf([&] { MapReader r(top.get("outer"), top.childPath("outer"), src); });
  EXPECT_EQ(msg, "f.yaml:4:3: 'outer.x': duplicate key");
}

TEST(YamlMapReader, DuplicateKeyInFlowMap) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("p: {t: 0, alpha: 1, t: 2}\n");
  MapReader top(root, "", src);
  const std::string msg = errorOf([&] { MapReader r(top.get("p"), "p", src); });
  EXPECT_EQ(msg, "f.yaml:1:21: 'p.t': duplicate key");
}

TEST(YamlMapReader, NotAMap) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("s: [1, 2]\n");
  const std::string msg = errorOf([&] { MapReader r(root["s"], "s", src); });
  EXPECT_EQ(msg, "f.yaml:1:4: 's': expected a map of keys, got a sequence of 2");
}

TEST(YamlMapReader, UnknownKeyWithSuggestion) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("type: open_loop\nrat: 500\n");
  MapReader r(root, "controller", src);
  r.get("type");
  r.get("rate");
  const std::string msg = errorOf([&] { r.finish(); });
  EXPECT_TRUE(contains(msg, "f.yaml:2:1: 'controller.rat': unknown key (did you mean 'rate'?)")) << msg;
  EXPECT_TRUE(contains(msg, "valid keys here: type, rate")) << msg;
}

TEST(YamlMapReader, UnknownKeyWithoutSuggestion) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("mass: 1\nzzzzzzzz: 2\n");
  MapReader r(root, "", src);
  r.get("mass");
  const std::string msg = errorOf([&] { r.finish(); });
  EXPECT_TRUE(contains(msg, "f.yaml:2:1: 'zzzzzzzz': unknown key; valid keys here: mass")) << msg;
  EXPECT_FALSE(contains(msg, "did you mean")) << msg;
}

TEST(YamlMapReader, KnownKeysPassFinish) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("a: 1\nb: 2\nc: 3\n");
  MapReader r(root, "", src);
  EXPECT_TRUE(r.has("a"));
  EXPECT_FALSE(r.has("missing"));
  EXPECT_TRUE(static_cast<bool>(r.get("b")));
  EXPECT_FALSE(static_cast<bool>(r.get("also_missing")));
  r.allow("c");
  EXPECT_NO_THROW(r.finish());
}

TEST(YamlMapReader, RequireReportsTheMapPosition) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("x: 1\nsection:\n  a: 1\n");
  MapReader top(root, "", src);
  MapReader r(top.get("section"), "section", src);
  EXPECT_EQ(r.require("a").as<int>(), 1);
  const std::string msg = errorOf([&] { r.require("b"); });
  EXPECT_EQ(msg, "f.yaml:3:3: 'section': missing required key 'b'");
}

TEST(YamlMapReader, TypedHelpersReadAndValidate) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("n: -1.5\np: 2\nz: 0\nb: true\nv: [1, 2, 3]\n");
  MapReader r(root, "m", src);
  double n = 0, p = 0, z = 5, untouched = 7;
  bool b = false;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  r.number("n", n);
  r.positive("p", p);
  r.nonNegative("z", z);
  r.boolean("b", b);
  r.vec3("v", v);
  r.number("absent", untouched);
  r.finish();
  EXPECT_EQ(n, -1.5);
  EXPECT_EQ(p, 2.0);
  EXPECT_EQ(z, 0.0);
  EXPECT_TRUE(b);
  EXPECT_EQ(v, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(untouched, 7.0) << "an absent key leaves the default";
  double q = 0;
  EXPECT_EQ(errorOf([&] { r.positive("z", q); }), "f.yaml:3:4: 'm.z': expected a number > 0, got 0");
  EXPECT_EQ(errorOf([&] { r.nonNegative("n", q); }), "f.yaml:1:4: 'm.n': expected a number >= 0, got -1.5");
}

// ---- scalars ----------------------------------------------------------------------------

TEST(YamlReadNumber, AcceptsPlainNumbers) {
  const YamlSource src = source();
  EXPECT_EQ(morpheus::readNumber(YAML::Load("1.5"), "x", src), 1.5);
  EXPECT_EQ(morpheus::readNumber(YAML::Load("-2"), "x", src), -2.0);
  EXPECT_EQ(morpheus::readNumber(YAML::Load("1.0e-5"), "x", src), 1.0e-5);
}

TEST(YamlReadNumber, RejectsNanAndInf) {
  const YamlSource src = source();
  for (const char* text : {".nan", ".NaN", ".NAN", ".inf", "-.inf", "+.inf", ".Inf"}) {
    const YAML::Node root = YAML::Load(std::string("x: ") + text + "\n");
    const std::string msg = errorOf([&] { morpheus::readNumber(root["x"], "x", src); });
    EXPECT_EQ(msg, std::string("f.yaml:1:4: 'x': expected a finite number, got '") + text + "'") << text;
  }
}

TEST(YamlReadNumber, RejectsQuotedNumbersAndStrings) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("a: \"1.5\"\nb: '2'\nc: abc\nd: [1]\ne:\n");
  EXPECT_EQ(errorOf([&] { morpheus::readNumber(root["a"], "a", src); }),
            "f.yaml:1:4: 'a': expected a finite number, got the quoted string \"1.5\"");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readNumber(root["b"], "b", src); }),
                       "f.yaml:2:4: 'b': expected a finite number, got the quoted string"));
  EXPECT_EQ(errorOf([&] { morpheus::readNumber(root["c"], "c", src); }),
            "f.yaml:3:4: 'c': expected a finite number, got 'abc'");
  EXPECT_EQ(errorOf([&] { morpheus::readNumber(root["d"], "d", src); }),
            "f.yaml:4:4: 'd': expected a finite number, got a sequence of 1");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readNumber(root["e"], "e", src); }),
                       "'e': expected a finite number, got an empty value"));
}

TEST(YamlReadNumber, PositiveAndNonNegative) {
  const YamlSource src = source();
  EXPECT_EQ(morpheus::readPositive(YAML::Load("3"), "x", src), 3.0);
  EXPECT_EQ(morpheus::readNonNegative(YAML::Load("0"), "x", src), 0.0);
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readPositive(YAML::Load("0"), "x", src); }), "expected a number > 0"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readPositive(YAML::Load("-1"), "x", src); }), "expected a number > 0"));
  EXPECT_TRUE(
      contains(errorOf([&] { morpheus::readNonNegative(YAML::Load("-0.1"), "x", src); }), "expected a number >= 0"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readPositive(YAML::Load(".inf"), "x", src); }),
                       "expected a finite number"));
}

TEST(YamlReadScalar, IntegerBoolStringChoice) {
  const YamlSource src = source();
  EXPECT_EQ(morpheus::readInteger(YAML::Load("42"), "i", src), 42);
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readInteger(YAML::Load("1.5"), "i", src); }),
                       "'i': expected an integer, got '1.5'"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readInteger(YAML::Load("\"3\""), "i", src); }),
                       "expected an integer, got the quoted string \"3\""));

  EXPECT_TRUE(morpheus::readBool(YAML::Load("true"), "b", src));
  EXPECT_FALSE(morpheus::readBool(YAML::Load("False"), "b", src));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readBool(YAML::Load("yes"), "b", src); }),
                       "'b': expected true or false, got 'yes'"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readBool(YAML::Load("\"true\""), "b", src); }),
                       "expected true or false"));

  EXPECT_EQ(morpheus::readString(YAML::Load("hello"), "s", src), "hello");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readString(YAML::Load("{a: 1}"), "s", src); }),
                       "'s': expected a string, got a map"));

  const YAML::Node root = YAML::Load("method: cvode_adam\n");
  EXPECT_EQ(morpheus::readChoice(YAML::Load("rk4"), "m", src, {"cvode_adams", "rk4"}), "rk4");
  EXPECT_EQ(errorOf([&] { morpheus::readChoice(root["method"], "integrator.method", src, {"cvode_adams", "rk4"}); }),
            "f.yaml:1:9: 'integrator.method': expected one of cvode_adams, rk4, got 'cvode_adam' "
            "(did you mean 'cvode_adams'?)");
}

// ---- vectors and matrices ---------------------------------------------------------------

TEST(YamlReadVector, LengthAndElementErrors) {
  const YamlSource src = source();
  EXPECT_EQ(morpheus::readVec3(YAML::Load("[1, 2, 3]"), "v", src), Eigen::Vector3d(1, 2, 3));
  const YAML::Node root = YAML::Load("a: [1, 2]\nb: [1, .nan, 3]\nc: {x: 1}\nd: [1, 2, 3]\n");
  EXPECT_EQ(errorOf([&] { morpheus::readVec3(root["a"], "a", src); }),
            "f.yaml:1:4: 'a': expected a sequence of 3 finite numbers, got a sequence of 2");
  EXPECT_EQ(errorOf([&] { morpheus::readVec3(root["b"], "b", src); }),
            "f.yaml:2:8: 'b[1]': expected a finite number, got '.nan'");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readVec3(root["c"], "c", src); }), "got a map"));
  EXPECT_EQ(errorOf([&] { morpheus::readVectorOneOf(root["d"], "d", src, {4, 8}); }),
            "f.yaml:4:4: 'd': expected a sequence of 4 or 8 finite numbers, got a sequence of 3");
  EXPECT_EQ(morpheus::readVectorOneOf(YAML::Load("[1, 2, 3, 4]"), "w", src, {4, 8}).size(), 4);
}

TEST(YamlReadMatrix3, DiagonalForm) {
  const YamlSource src = source();
  const Eigen::Matrix3d m = morpheus::readMatrix3(YAML::Load("[0.056, 0.057, 0.108]"), "J", src);
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  expected.diagonal() << 0.056, 0.057, 0.108;
  EXPECT_EQ(m, expected);
}

TEST(YamlReadMatrix3, FullFormIsRowMajor) {
  const YamlSource src = source();
  const Eigen::Matrix3d m = morpheus::readMatrix3(YAML::Load("[[1, 2, 3], [4, 5, 6], [7, 8, 9]]"), "J", src);
  EXPECT_EQ(m(0, 1), 2.0);
  EXPECT_EQ(m(1, 0), 4.0);
  EXPECT_EQ(m(2, 0), 7.0);
  EXPECT_EQ(m(2, 2), 9.0);
}

TEST(YamlReadMatrix3, Errors) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load(
      "a: [1, 2]\n"
      "b: [[1, 2, 3], [4, 5], [7, 8, 9]]\n"
      "c: [[1, 2, 3], 4, [7, 8, 9]]\n"
      "d: [[1, 2, 3], [4, abc, 6], [7, 8, 9]]\n"
      "e: 5\n");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readMatrix3(root["a"], "a", src); }),
                       "f.yaml:1:4: 'a': expected a 3x3 matrix"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readMatrix3(root["b"], "b", src); }),
                       "f.yaml:2:16: 'b[1]': expected a sequence of 3 finite numbers, got a sequence of 2"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readMatrix3(root["c"], "c", src); }), "f.yaml:3:16: 'c[1]': expected"));
  EXPECT_EQ(errorOf([&] { morpheus::readMatrix3(root["d"], "d", src); }),
            "f.yaml:4:20: 'd[1][1]': expected a finite number, got 'abc'");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::readMatrix3(root["e"], "e", src); }),
                       "f.yaml:5:4: 'e': expected a 3x3 matrix"));
}

// ---- positions, --set overrides, files --------------------------------------------------

TEST(YamlLocate, FileLineColumnAndOverrides) {
  YamlSource src = source("dir/s.yaml");
  const YAML::Node root = YAML::Load("a:\n  b: 1\n");
  EXPECT_EQ(morpheus::locate(root["a"]["b"], "a.b", src), "dir/s.yaml:2:6");
  src.overrides["a"] = "--set a={b: 1}";
  EXPECT_EQ(morpheus::locate(root["a"]["b"], "a.b", src), "command line (--set a={b: 1})");
  EXPECT_EQ(morpheus::locate(root["a"], "a", src), "command line (--set a={b: 1})");
  EXPECT_EQ(morpheus::locate(root["a"], "ab", src), "dir/s.yaml:2:3") << "'ab' is not below 'a'";
  EXPECT_EQ(morpheus::joinPath("", "mass"), "mass");
  EXPECT_EQ(morpheus::joinPath("vehicle", "mass"), "vehicle.mass");
}

class YamlLoadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = "/tmp/morpheus_yaml_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(YamlLoadFile, SyntaxErrorHasPosition) {
  const std::string p = write("bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  const std::string msg = errorOf([&] { morpheus::loadYamlFile(p); });
  EXPECT_TRUE(contains(msg, p + ":")) << msg;
  EXPECT_TRUE(contains(msg, "YAML syntax error")) << msg;
  EXPECT_FALSE(contains(msg, ":0:0:")) << msg;
}

TEST_F(YamlLoadFile, EmptyAndCommentOnlyFiles) {
  EXPECT_EQ(errorOf([&] { morpheus::loadYamlFile(write("empty.yaml", "")); }),
            (dir_ / "empty.yaml").string() + ":1:1: the file is empty; expected a YAML map of keys");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadYamlFile(write("comments.yaml", "# nothing\n")); }),
                       "the file is empty"));
}

TEST_F(YamlLoadFile, MissingFile) {
  const std::string p = (dir_ / "nope.yaml").string();
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadYamlFile(p); }), p + ": cannot open file")) << p;
}

TEST_F(YamlLoadFile, GoodFileKeepsPositions) {
  const std::string p = write("good.yaml", "# comment\nmass: 3.0\n");
  const YAML::Node root = morpheus::loadYamlFile(p);
  EXPECT_EQ(root["mass"].as<double>(), 3.0);
  EXPECT_EQ(morpheus::locate(root["mass"], "mass", source(p)), p + ":2:7");
}

// ---- suggestions ------------------------------------------------------------------------

TEST(YamlEditDistance, Basics) {
  EXPECT_EQ(morpheus::editDistance("", ""), 0u);
  EXPECT_EQ(morpheus::editDistance("abc", ""), 3u);
  EXPECT_EQ(morpheus::editDistance("", "abc"), 3u);
  EXPECT_EQ(morpheus::editDistance("rate", "rate"), 0u);
  EXPECT_EQ(morpheus::editDistance("rat", "rate"), 1u);
  EXPECT_EQ(morpheus::editDistance("rtae", "rate"), 2u);
  EXPECT_EQ(morpheus::editDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(morpheus::editDistance("sitting", "kitten"), 3u);
  EXPECT_EQ(morpheus::editDistance("flaw", "lawn"), 2u);
}

TEST(YamlNearest, PicksTheClosestOrNothing) {
  const std::vector<std::string> keys = {"type", "rate", "interpolation", "schedule"};
  EXPECT_EQ(morpheus::nearest("rat", keys), "rate");
  EXPECT_EQ(morpheus::nearest("shedule", keys), "schedule");
  EXPECT_EQ(morpheus::nearest("interpolaton", keys), "interpolation");
  EXPECT_EQ(morpheus::nearest("xyzzy_plugh", keys), "");
  EXPECT_EQ(morpheus::nearest("kp", keys), "");
  EXPECT_EQ(morpheus::nearest("anything", {}), "");
  EXPECT_EQ(morpheus::nearest("cvode_adam", {"cvode_adams", "cvode_bdf", "rk4"}), "cvode_adams");
  EXPECT_EQ(morpheus::nearest("rk5", {"cvode_adams", "cvode_bdf", "rk4"}), "rk4");
}

}  // namespace

// ---- scenarios: --set, integers, ranges (issues 10 and 16) ------------------------------

namespace {

// Temporary files as in YamlLoadFile (written in binary mode: the encoding tests write raw bytes).
class ScenarioFiles : public YamlLoadFile {};

const char* const kOpenLoop =
    "duration: 1.0\n"
    "controller:\n"
    "  type: open_loop\n"
    "  schedule:\n"
    "    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}\n";

const char* const kGeometric =
    "duration: 1.0\n"
    "trajectory:\n"
    "  type: setpoints\n"
    "  points:\n"
    "    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}\n";

}  // namespace

// A --set through an alias changes only the node it names (yaml-cpp shares aliased nodes).
TEST_F(ScenarioFiles, SetThroughAnAliasChangesOnlyTheNamedNode) {
  const std::string p = write("a.yaml", std::string(kGeometric) +
                                            "controller:\n  type: geometric\n"
                                            "  gains: {kp: &k [12, 12, 12], kv: *k}\n"
                                            "initial_state: {position: &p [0, 0, 1], velocity: *p}\n");
  const morpheus::Scenario s = morpheus::loadScenario(
      p, {"controller.gains.kp.0=20", "initial_state.velocity=[0, 0, 0.5]", "controller.gains.kv.2=7"});
  EXPECT_EQ(s.gains.kp, Eigen::Vector3d(20, 12, 12));
  EXPECT_EQ(s.gains.kv, Eigen::Vector3d(12, 12, 7));
  EXPECT_EQ(s.initial.p_W, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.initial.v_W, Eigen::Vector3d(0, 0, 0.5));

  // An alias as an element of a sequence, and a value inside it.
  const std::string q = write("q.yaml",
                              "duration: 1.0\ncontroller: {type: geometric}\ntrajectory:\n  type: poses\n  points:\n"
                              "    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}\n"
                              "    - &q {t: 0.5, position: [0, 0, 1], rpy: [0, 0, 0]}\n"
                              "    - {t: 0.7, position: [0, 0, 1], rpy: [0, 0, 0]}\n"
                              "    - *q\n");
  const morpheus::Scenario t =
      morpheus::loadScenario(q, {"trajectory.points.3.t=0.9", "trajectory.points.3.position.2=2"});
  ASSERT_EQ(t.trajectory.poses.size(), 4u);
  EXPECT_EQ(t.trajectory.poses[1].t, 0.5);
  EXPECT_EQ(t.trajectory.poses[1].p_W, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(t.trajectory.poses[3].t, 0.9);
  EXPECT_EQ(t.trajectory.poses[3].p_W, Eigen::Vector3d(0, 0, 2));
}

// Integers are decimal everywhere, like the reals: 010 is 10 (not octal 8); 08 is 8.
TEST_F(ScenarioFiles, IntegersAreDecimal) {
  const std::string p = write("i.yaml", std::string(kOpenLoop) + "seed: 010\nintegrator: {method: rk4, substeps: 010}\n");
  morpheus::Scenario s = morpheus::loadScenario(p);
  EXPECT_EQ(s.seed, 10u);
  EXPECT_EQ(s.integrator.substeps, 10);
  EXPECT_EQ(morpheus::loadScenario(p, {"seed=08"}).seed, 8u);
  // The whole unsigned 64-bit range.
  EXPECT_EQ(morpheus::loadScenario(p, {"seed=18446744073709551615"}).seed, 18446744073709551615ull);
  EXPECT_EQ(morpheus::loadScenario(p, {"seed=9223372036854775808"}).seed, 9223372036854775808ull);
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadScenario(p, {"seed=0x10"}); }), "expected a decimal integer"));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadScenario(p, {"seed=-1"}); }), "expected an integer in [0, "));
}

// Indexing works wherever the value exists: a built-in default, or a list of the vehicle file.
TEST_F(ScenarioFiles, SetIndexesIntoDefaultsAndVehicleFileLists) {
  const std::string p = write("d.yaml", kOpenLoop);
  const morpheus::Scenario s =
      morpheus::loadScenario(p, {"environment.gravity.2=-3.71", "vehicle.arm_positions.0.2=0.01",
                                 "initial_state.quaternion.0=1"});
  const morpheus::VehicleParams defaults;
  EXPECT_EQ(s.gravity_W, Eigen::Vector3d(0, 0, -3.71));
  EXPECT_EQ(s.vehicle.arm_positions[0], Eigen::Vector3d(defaults.arm_positions[0].x(), defaults.arm_positions[0].y(), 0.01));
  for (int i = 1; i < 4; ++i) EXPECT_EQ(s.vehicle.arm_positions[i], defaults.arm_positions[i]) << i;

  write("v.yaml", "mass: 2.5\narm_positions: [[0.3, 0.3, 0], [0.3, -0.3, 0], [-0.3, -0.3, 0], [-0.3, 0.3, 0]]\n");
  const std::string pf = write("f.yaml", std::string(kOpenLoop) + "vehicle: v.yaml\n");
  const morpheus::Scenario f = morpheus::loadScenario(pf, {"vehicle.arm_positions.1.2=-0.02"});
  EXPECT_EQ(f.vehicle.mass, 2.5);
  EXPECT_EQ(f.vehicle.arm_positions[1], Eigen::Vector3d(0.3, -0.3, -0.02));
  EXPECT_EQ(f.vehicle.arm_positions[3], Eigen::Vector3d(-0.3, 0.3, 0));

  // A gain written as one number indexes as its three axes.
  const std::string pg = write("g.yaml", std::string(kGeometric) + "controller: {type: geometric, gains: {kp: 5}}\n");
  EXPECT_EQ(morpheus::loadScenario(pg, {"controller.gains.kp.1=6"}).gains.kp, Eigen::Vector3d(5, 6, 5));
}

// An error anywhere in a value --set created names the argument, never the file without a line.
TEST_F(ScenarioFiles, ErrorsInCreatedValuesNameTheSetArgument) {
  const std::string p = write("e.yaml", kOpenLoop);
  for (const std::string arg : {"vehicle.inertia.0.1=0.01", "environment.gravity.1=.nan",
                                "vehicle.arm_positions.3.0=abc", "actuators.servo.time_constant=0"}) {
    const std::string msg = errorOf([&] { morpheus::loadScenario(p, {arg}); });
    EXPECT_TRUE(contains(msg, "(--set " + arg + ")")) << arg << ": " << msg;
  }
}

// A map value merges into the map that is there: the keys it does not name keep their values.
TEST_F(ScenarioFiles, SetMapMergesIntoTheExistingMap) {
  const std::string p =
      write("m.yaml", std::string(kGeometric) + "controller:\n  type: geometric\n  gains: {kp: 3, kv: 2, kR: 4}\n");
  const morpheus::Scenario s = morpheus::loadScenario(p, {"controller.gains={kR: 5, kw: 0.25}"});
  EXPECT_EQ(s.gains.kp, Eigen::Vector3d::Constant(3));
  EXPECT_EQ(s.gains.kv, Eigen::Vector3d::Constant(2));
  EXPECT_EQ(s.gains.kR, Eigen::Vector3d::Constant(5));
  EXPECT_EQ(s.gains.kw, Eigen::Vector3d::Constant(0.25));
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadScenario(p, {"controller.gains={kR: -1}"}); }),
                       "(--set controller.gains={kR: -1})"));
}

// Numbers in messages are shortest round-trip decimal, not %f.
TEST_F(ScenarioFiles, MessagesPrintShortestNumbers) {
  const std::string p = write("n.yaml", kOpenLoop);
  const std::string msg = errorOf([&] { morpheus::loadScenario(p, {"duration=1.0005"}); });
  EXPECT_TRUE(contains(msg, "controller.rate = 1000 Hz")) << msg;
  const std::string omega = errorOf([&] { morpheus::loadScenario(p, {"controller.schedule.0.omega=[1200, 0, 0, 0]"}); });
  EXPECT_TRUE(contains(omega, "rotor speed 1200 rad/s is outside [speed_min, speed_max] = [0, 1000] rad/s")) << omega;
  EXPECT_EQ(morpheus::formatNumber(1e-9), "1e-9");
  EXPECT_EQ(morpheus::formatNumber(1e6), "1e6");
  EXPECT_EQ(morpheus::formatNumber(0.1), "0.1");
  EXPECT_EQ(morpheus::formatNumber(-2.5e300), "-2.5e300");
}

// Text that is not UTF-8 is rejected at load: in a file (line and column of the byte), in a
// --set value, and in the scenario's file name (summary.json records it).
TEST_F(ScenarioFiles, NonUtf8IsRejected) {
  const std::string p = write("u.yaml", std::string(kOpenLoop) + "description: caf\xE9\n");
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadScenario(p); }), "u.yaml:6:17: the byte 0xE9 is not valid UTF-8"));
  const std::string ok = write("ok.yaml", kOpenLoop);
  const std::string set = errorOf([&] { morpheus::loadScenario(ok, {"description=caf\xE9"}); });
  EXPECT_TRUE(contains(set, "--set 'description=caf\\xE9': not valid UTF-8")) << set;
  const std::string named = write("caf\xE9.yaml", kOpenLoop);
  EXPECT_TRUE(contains(errorOf([&] { morpheus::loadScenario(named); }), "is not valid UTF-8"));
  EXPECT_EQ(morpheus::firstInvalidUtf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"), std::nullopt);
  for (const char* bad : {"\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\xE2\x82"}) {
    EXPECT_NE(morpheus::firstInvalidUtf8(bad), std::nullopt) << "overlong, surrogate, > U+10FFFF, truncated";
  }
}

// Every key whose value the model divides by or exponentiates has a range that keeps it
// computable: a subnormal (or zero) value is bad input naming the key, for each such key.
TEST_F(ScenarioFiles, EveryRangedKeyRejectsSubnormalsWhereItsRangeExcludesThem) {
  const std::string open_loop = write("o.yaml", kOpenLoop);
  const std::string geometric = write("g.yaml", std::string(kGeometric) + "controller: {type: geometric}\n");
  auto check = [&](const std::string& path, const morpheus::KeySpec& k) {
    // (Keys whose range starts at 0 excluded, such as the divergence limits, divide nothing.)
    if (k.kind != morpheus::KeySpec::Kind::kNumber || !(k.lo > 0.0) || !k.range_note.empty()) return;
    const bool closed_loop = path.rfind("allocator.", 0) == 0;
    const std::string arg = path + "=1e-310";
    const std::string msg = errorOf([&] { morpheus::loadScenario(closed_loop ? geometric : open_loop, {arg}); });
    const std::string expected = std::string("expected ") + (k.zero_allowed ? "0 or " : "") + "a number in " +
                                 morpheus::rangeText(k, false);
    EXPECT_TRUE(contains(msg, "'" + path + "': " + expected + ", got 1e-310"))
        << arg << ": " << msg;
  };
  int checked = 0;
  for (const morpheus::KeySpec& k : morpheus::scenarioKeys()) {
    check(k.path, k);
    checked += k.kind == morpheus::KeySpec::Kind::kNumber;
  }
  for (const morpheus::KeySpec& k : morpheus::vehicleKeys()) check("vehicle." + k.path, k);
  // The scenario's actuator overrides read the same keys with the vehicle's ranges.
  for (const std::string key : {"rotor.time_constant", "servo.time_constant", "servo.natural_frequency", "servo.damping"}) {
    check("actuators." + key, morpheus::vehicleKey(key));
  }
  EXPECT_GE(checked, 10);
}

TEST(YamlMergeKeys, AreRejectedAsUnsupported) {
  const YamlSource src = source();
  const YAML::Node root = YAML::Load("base: &b {x: 1}\nm:\n  <<: *b\n  y: 2\n");
  EXPECT_EQ(errorOf([&] { MapReader r(root["m"], "m", src); }),
            "f.yaml:3:3: 'm.<<': merge keys ('<<') are not supported; write the keys out here (anchors and aliases "
            "of whole values, &name and *name, are supported)");
}

TEST_F(YamlLoadFile, TabInIndentationIsNamed) {
  const std::string p = write("tab.yaml", "a:\n  b: 1\n\tc: 2\n");
  EXPECT_EQ(errorOf([&] { morpheus::loadYamlFile(p); }),
            p + ":3:1: a tab in the indentation; YAML indents with spaces only");
  // A tab after the value is not indentation.
  EXPECT_EQ(morpheus::loadYamlFile(write("ok.yaml", "a: 1\t# x\n"))["a"].as<int>(), 1);
}
}  // namespace test_yaml_reader
