// The world through the command line: the malformed world, tool and camera inputs (exit 2,
// file:line:column, nothing written), a collision stopping a run (exit 1, status `collision`,
// the part named), the contact, clearance and camera columns and metrics, and expectation windows.
//
// The corpus is tests/malformed/world/*.yaml, annotated as tests/malformed/ is (test_cli.cpp):
//   # expect: <fragment the error message must contain>
//   # at: <path relative to tests/malformed/world>:LINE:COL [| <alternative> ...]
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "morpheus/model/camera.hpp"

namespace fs = std::filesystem;

#include "cli_util.hpp"
namespace test_world_cli {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;
const fs::path kSourceDir = MORPHEUS_SOURCE_DIR;
const fs::path kCorpusDir = kSourceDir / "tests" / "malformed" / "world";
const fs::path kScenarioDir = kSourceDir / "scenarios";

CliResult runSim(const std::vector<std::string>& args, const TempDir& tmp) { return runCommand(kExe, args, tmp); }


std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

std::string headerValue(const fs::path& file, const std::string& key) {
  const std::string prefix = "# " + key + ":";
  std::istringstream in(readFile(file));
  std::string line;
  while (std::getline(in, line) && line.rfind('#', 0) == 0) {
    if (line.rfind(prefix, 0) == 0) return trim(line.substr(prefix.size()));
  }
  return "";
}

std::vector<fs::path> corpus() {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(kCorpusDir, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A CSV as columns by name.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  double at(std::size_t row, const std::string& name) const { return rows.at(row).at(static_cast<std::size_t>(col(name))); }
};

Csv readCsv(const fs::path& p) {
  Csv c;
  std::istringstream in(readFile(p));
  std::string line;
  if (std::getline(in, line)) c.header = split(line, ',');
  while (std::getline(in, line)) {
    std::vector<double> r;
    for (const auto& f : split(line, ',')) r.push_back(std::strtod(f.c_str(), nullptr));
    c.rows.push_back(r);
  }
  return c;
}

}  // namespace

// ---- malformed world, tool and camera inputs -----------------------------------------------

TEST(WorldMalformedCorpus, HasAtLeastFifteenAnnotatedFiles) {
  const auto files = corpus();
  EXPECT_GE(files.size(), 15u) << "in " << kCorpusDir;
  for (const auto& f : files) {
    EXPECT_FALSE(headerValue(f, "expect").empty()) << f;
    EXPECT_FALSE(headerValue(f, "at").empty()) << f;
  }
}

class WorldMalformed : public ::testing::TestWithParam<fs::path> {};

TEST_P(WorldMalformed, RejectedWithPositionAndNothingWritten) {
  const fs::path file = GetParam();
  const std::string expect = headerValue(file, "expect"), at = headerValue(file, "at");
  TempDir tmp;
  const fs::path out = tmp.path() / "x";
  const CliResult r = runSim({file.string(), "--out", out.string(), "--quiet"}, tmp);
  SCOPED_TRACE("morpheus-sim " + file.string() + " said: " + r.output);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, "error: "));
  EXPECT_FALSE(contains(r.output, "internal error"));
  EXPECT_TRUE(contains(r.output, expect)) << "expected the fragment: " << expect;
  bool at_ok = false;
  for (const std::string& alt : split(at, '|')) at_ok = at_ok || contains(r.output, "/" + trim(alt) + ":");
  EXPECT_TRUE(at_ok) << "expected the position " << at;
  EXPECT_FALSE(fs::exists(out)) << "bad input must not create the output directory";
  const CliResult v = runSim({"validate", file.string()}, tmp);
  EXPECT_EQ(v.code, 2) << v.output;
  EXPECT_TRUE(contains(v.output, expect)) << v.output;
}

std::string corpusName(const ::testing::TestParamInfo<fs::path>& info) {
  std::string name = info.param.stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(World, WorldMalformed, ::testing::ValuesIn(corpus()), corpusName);

// ---- collision -----------------------------------------------------------------------------

// Flown level into the conduit mesh's vertical section (0.45 m long; the level vehicle spans 0.62 m):
// stopped with status `collision`, exit 1 when the scenario does not expect it (here its
// `expect.status: collision` set back to ok), the part and the object named on stderr and in the
// summary, and the outputs complete up to and including the colliding sample.
TEST(WorldCollision, ConduitShaftStopsTheRunNamingThePart) {
  TempDir tmp;
  const fs::path out = tmp.path() / "conduit";
  const CliResult r =
      runSim({(kScenarioDir / "conduit_collision.yaml").string(), "--out", out.string(), "--set", "expect.status=ok"}, tmp);
  ASSERT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "collision at t = ")) << r.output;
  const nlohmann::json j = nlohmann::json::parse(readFile(out / "summary.json"));
  EXPECT_EQ(j["status"], "collision");
  ASSERT_EQ(j["collisions"].size(), 1u) << j["collisions"];
  const nlohmann::json& c = j["collisions"][0];
  const std::string part = c["part"], object = c["object"];
  // Under the shaft (x 2.55..3 m) the body box (x 2.5..2.8 m, its top 5 cm above the centre, the
  // discs' 3.5 cm) meets the duct's ceiling at z = 1 m first.
  EXPECT_EQ(part, "body");
  EXPECT_EQ(object, "conduit");
  EXPECT_TRUE(contains(r.output, "'" + part + "'") && contains(r.output, "'" + object + "'")) << r.output;
  const double t = c["time"];
  EXPECT_GT(t, 4.0);  // while climbing into the shaft
  EXPECT_LT(t, 8.0);
  const double pz = c["position"][2];
  // The body's top (5 cm above its centre) at the ceiling, z = 1 m, found between two ticks
  // (World::sweep: within kSweepTouch of the touch, at the 1 m/s climb 1e-6 s).
  EXPECT_NEAR(pz, 0.95, 1e-5);
  // The run stops at the first tick at or after the touch, which gets the last row.
  const double t_stop = j["simulated_time"];
  EXPECT_GE(t_stop, t);
  EXPECT_LT(t_stop - t, 1e-3 + 1e-12);
  // The CSV ends at that tick's row, its clearance <= 0 and its part that of the summary.
  const Csv csv = readCsv(out / "trajectory.csv");
  ASSERT_FALSE(csv.rows.empty());
  EXPECT_EQ(csv.at(csv.rows.size() - 1, "t"), t_stop);
  EXPECT_LE(csv.at(csv.rows.size() - 1, "clearance"), 0.0);
  EXPECT_EQ(static_cast<long>(csv.rows.size()), j["csv_rows"].get<long>());
  for (std::size_t i = 0; i + 1 < csv.rows.size(); ++i) ASSERT_GT(csv.at(i, "clearance"), 0.0) << "row " << i;
  // The same flight with the policy off runs to the end (exit 0: no expectation) and records it.
  const CliResult go = runSim({(kScenarioDir / "conduit_collision.yaml").string(), "--out", (tmp.path() / "go").string(),
                               "--quiet", "--set", "world.stop_on_collision=false", "--set", "expect.status=ok"},
                              tmp);
  EXPECT_EQ(go.code, 0) << go.output;
  const nlohmann::json g = nlohmann::json::parse(readFile(tmp.path() / "go" / "summary.json"));
  EXPECT_EQ(g["status"], "ok");
  EXPECT_GE(g["metrics"]["collisions"].get<double>(), 1.0);
  EXPECT_LE(g["metrics"]["min_clearance"].get<double>(), 0.0);
}

// ---- the tool pressed on a wall ------------------------------------------------------------

// wall_press.yaml: its expectations hold (3 N steady push within [2.5, 3.5] N over [10, 15] s,
// in contact throughout, no collision), and the columns agree with the metrics and the physics:
// f_n = k d^e at a steady press, the contact force along the wall's normal -x.
TEST(WorldContact, WallPressMeetsItsExpectationsAndColumnsAgree) {
  TempDir tmp;
  const fs::path out = tmp.path() / "press";
  const CliResult r = runSim({(kScenarioDir / "wall_press.yaml").string(), "--out", out.string(), "--quiet"}, tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(readFile(out / "summary.json"));
  const Csv csv = readCsv(out / "trajectory.csv");
  for (const char* c : {"fc_x", "fc_y", "fc_z", "fc_n", "penetration", "in_contact", "clearance", "nearest_part"}) {
    ASSERT_GE(csv.col(c), 0) << c;
  }
  EXPECT_LT(csv.col("cam_err"), 0) << "no camera columns without the camera";
  const nlohmann::json& tool = j["world"]["tool"];
  const double k = tool["stiffness"], e = tool["exponent"];
  double max_fn = 0.0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const double t = csv.at(i, "t"), fn = csv.at(i, "fc_n"), d = csv.at(i, "penetration");
    max_fn = std::max(max_fn, fn);
    if (t >= 12.0 && t <= 15.0) {  // settled: d' ~ 0, so f_n = k d^e to the damping term's size
      EXPECT_EQ(csv.at(i, "in_contact"), 1.0) << t;
      EXPECT_NEAR(fn, k * std::pow(d, e), 1e-3 * fn) << t;
      EXPECT_NEAR(csv.at(i, "fc_x"), -fn, 0.35 * fn) << t;  // normal -x plus friction of at most mu f_n
    }
    if (t < 4.0 || t > 19.0) {
      EXPECT_EQ(csv.at(i, "in_contact"), 0.0) << t;
    }
  }
  EXPECT_NEAR(j["metrics"]["max_normal_force"].get<double>(), max_fn, 0.5) << "metric at ticks vs rows at 100 Hz";
  EXPECT_EQ(j["metrics"]["collisions"], 0.0);
  EXPECT_GT(j["metrics"]["min_clearance"].get<double>(), 0.0);
  EXPECT_EQ(j["world"]["primitives"][0]["name"], "wall");
}

// ---- the camera ----------------------------------------------------------------------------

// The camera's columns recomputed from the CSV's poses and summary.json's camera, as anyone
// could: cam_err, cam_u, cam_v and target_in_view agree with the pinhole model.
TEST(WorldCamera, ColumnsRecomputeFromPosesAndSummary) {
  TempDir tmp;
  const fs::path out = tmp.path() / "cam";
  const CliResult r = runSim({(kScenarioDir / "pose_steps.yaml").string(), "--out", out.string(), "--quiet", "--set",
                              "vehicle.camera.enabled=true", "--set", "camera={target: [3.0, 0.5, 1.2]}", "--set",
                              "duration=10"},
                             tmp);
  ASSERT_LE(r.code, 1) << r.output;
  const nlohmann::json j = nlohmann::json::parse(readFile(out / "summary.json"));
  const nlohmann::json& c = j["world"]["camera"];
  morpheus::CameraParams cam;
  for (int k = 0; k < 3; ++k) {
    cam.p_BC[k] = c["position"][k];
    cam.axis_B[k] = c["axis"][k];
    cam.up_B[k] = c["up"][k];
  }
  cam.hfov = c["hfov"];
  cam.vfov = c["vfov"];
  cam.width = c["width"];
  cam.height = c["height"];
  const Eigen::Vector3d target(c["target"]["point"][0], c["target"]["point"][1], c["target"]["point"][2]);
  const Csv csv = readCsv(out / "trajectory.csv");
  long in_view = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const Eigen::Vector3d p(csv.at(i, "px"), csv.at(i, "py"), csv.at(i, "pz"));
    const Eigen::Quaterniond q(csv.at(i, "qw"), csv.at(i, "qx"), csv.at(i, "qy"), csv.at(i, "qz"));
    morpheus::CameraSample s;
    morpheus::cameraSample(cam, p, q.normalized().toRotationMatrix(), target, s);
    EXPECT_NEAR(csv.at(i, "cam_err"), s.cam_err, 1e-9) << i;  // the CSV's shortest round-trip digits
    EXPECT_NEAR(csv.at(i, "cam_u"), s.u, 1e-6) << i;
    EXPECT_NEAR(csv.at(i, "cam_v"), s.v, 1e-6) << i;
    EXPECT_EQ(csv.at(i, "target_in_view"), s.in_view ? 1.0 : 0.0) << i;
    in_view += s.in_view;
  }
  EXPECT_GT(in_view, 0);  // not vacuous: the target is seen at some rows and lost at others (yaw 0.8 rad)
  EXPECT_LT(in_view, static_cast<long>(csv.rows.size()));
  EXPECT_GT(j["metrics"]["max_cam_err"].get<double>(), 0.0);
}

// ---- expectation windows -------------------------------------------------------------------

// pose_steps: the step at t = 4 s makes max_ep 0.5 m over the whole run, but over [2, 3.9] s the
// vehicle holds its first setpoint. A window expectation judges only its window.
TEST(WorldExpect, WindowJudgesOnlyItsSamples) {
  TempDir tmp;
  auto run = [&](const std::string& expect) {
    const fs::path out = tmp.path() / "w";
    const CliResult r = runSim({(kScenarioDir / "pose_steps.yaml").string(), "--out", out.string(), "--quiet", "--set",
                                "expect=" + expect},
                               tmp);
    return std::make_pair(r, nlohmann::json::parse(readFile(out / "summary.json")));
  };
  const auto [held, hj] = run("{max_ep: {max: 0.001, from: 2, to: 3.9}}");
  EXPECT_EQ(held.code, 0) << held.output;
  nlohmann::json windowed;
  for (const auto& e : hj["expectations"]) {
    if (e["metric"] == "max_ep") windowed = e;
  }
  EXPECT_EQ(windowed["from"], 2.0);
  EXPECT_LT(windowed["value"].get<double>(), 0.001);
  EXPECT_GE(hj["metrics"]["max_ep"].get<double>(), 0.4) << "the whole run's max_ep includes the step";
  const auto [stepped, sj] = run("{max_ep: {max: 0.001, from: 2, to: 4.5}}");
  EXPECT_EQ(stepped.code, 1) << stepped.output;
  EXPECT_TRUE(contains(stepped.output, "max_ep over [2, 4.5] s")) << stepped.output;
  // final_* in a window: the last sample in it (the first setpoint's hold at 3.9 s).
  const auto [fin, fj] = run("{final_px: {max: 0.001, min: -0.001, from: 1, to: 3.9}}");
  EXPECT_EQ(fin.code, 0) << fin.output;
}
}  // namespace test_world_cli
