// Unit tests of the strict YAML readers (lib/morpheus/yaml_reader.hpp): every error is an
// InputError naming FILE:LINE:COL (1-based) and the dotted key path.
#include "morpheus/yaml_reader.hpp"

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
    std::ofstream(p) << text;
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
