// Mistakes that used to pass silently or fail with the wrong words, through the command line
// (the ones a file alone shows are in the malformed corpus, tests/malformed/: press_tool_disabled,
// rpy_in_degrees*, start_attitude_ignored_by_look_at, vehicle_file_as_scenario). Each is exit 2
// with the place of the mistake and what was expected, and nothing written.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "cli_util.hpp"
namespace test_input_mistakes {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const fs::path kSource = MORPHEUS_SOURCE_DIR;
const std::string kSim = MORPHEUS_SIM_EXE;

CliResult validate(const std::string& scenario, const std::vector<std::string>& sets, const TempDir& tmp) {
  std::vector<std::string> args = {"validate", (kSource / scenario).string()};
  for (const std::string& s : sets) args.push_back("--set=" + s);
  return runCommand(kSim, args, tmp);
}

}  // namespace

// An error in a segment's value that --set wrote names the --set argument, not the file (the
// corkscrew's attitudes are one aliased map: the override writes into a copy, which has no line).
TEST(InputMistakes, SetOnATrajectorySegmentIsNamedInItsErrors) {
  TempDir tmp;
  // A value the reader checks itself.
  CliResult r = validate("scenarios/corkscrew.yaml", {"trajectory.segments.1.radius=-1"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "command line (--set trajectory.segments.1.radius=-1)")) << r.output;
  // A value that breaks a check of the whole segment: the look-at target moved, so the helix's
  // attitude no longer joins the approach's end.
  r = validate("scenarios/corkscrew.yaml", {"trajectory.segments.1.attitude.target=[0,0,1]"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "the desired attitude jumps by")) << r.output;
  EXPECT_TRUE(contains(r.output, "--set trajectory.segments.1.attitude.target=[0,0,1]")) << r.output;
}

// A map --set of another attitude type replaces the segment's attitude: the old type's keys
// (look_at's target) are not carried into the new one (which would reject them).
TEST(InputMistakes, MapSetChangingTheAttitudeTypeReplacesIt) {
  TempDir tmp;
  CliResult r = validate("scenarios/corkscrew.yaml", {"trajectory.segments.3.attitude={type: hold}"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  // The same type still merges key by key: the target stays, the axis is added.
  r = validate("scenarios/corkscrew.yaml", {"trajectory.segments.3.attitude={type: look_at, axis: [1, 0, 0]}"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  // A new type's own mistakes are still found, and named by the argument.
  r = validate("scenarios/corkscrew.yaml", {"trajectory.segments.3.attitude={type: fixed}"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "attitude type fixed needs 'rpy' or 'quaternion'")) << r.output;
  EXPECT_TRUE(contains(r.output, "--set trajectory.segments.3.attitude={type: fixed}")) << r.output;
}

// The shipped scenario that collides by design passes (expect.status: collision), and one that
// expects a collision it does not have fails, naming the status.
TEST(InputMistakes, ExpectedCollisionPassesAndAMissingOneFails) {
  TempDir tmp;
  CliResult r = runCommand(kSim, {(kSource / "scenarios/conduit_collision.yaml").string(), "--quiet", "--out",
                                  (tmp.path() / "c").string()},
                           tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  const std::string summary = readFile(tmp.path() / "c" / "summary.json");
  EXPECT_TRUE(contains(summary, "\"status\": \"collision\"")) << summary;
  EXPECT_TRUE(contains(summary, "\"expected_status\": \"collision\"")) << summary;
  // Flown below the shaft's ceiling (the climb ends at 0.6 m): no collision, so the expectation fails.
  r = runCommand(kSim, {(kSource / "scenarios/conduit_collision.yaml").string(), "--quiet", "--out",
                        (tmp.path() / "d").string(), "--set", "trajectory.points.2.position=[2.65, 0.0, 0.6]"},
                 tmp);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "status = ok (expected collision")) << r.output;
  // expect.status collision needs a world that stops the run.
  r = validate("scenarios/hover.yaml", {"expect.status=collision"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "needs a non-empty `world` with world.stop_on_collision true")) << r.output;
}

// Commands that do not exist, the schema's help, and the result line naming the integrator.
TEST(InputMistakes, CommandLineWordsSayWhatToDo) {
  TempDir tmp;
  CliResult r = runCommand(kSim, {"run", (kSource / "scenarios/hover.yaml").string()}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "'run' is not a command (validate, schema, batch, merge, envelope, px4)")) << r.output;
  EXPECT_TRUE(contains(r.output, "morpheus-sim SCENARIO.yaml")) << r.output;
  r = runCommand(kSim, {"schema", "--help"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "usage: morpheus-sim schema")) << r.output;
  r = runCommand(kSim, {"schema", "scenarios/hover.yaml"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "schema takes no arguments (got 'scenarios/hover.yaml')")) << r.output;
  // The result line names the method that took the steps (an ERK run said "CVODE/RK4 steps").
  r = runCommand(kSim, {(kSource / "scenarios/hover.yaml").string(), "--set", "duration=1", "--set",
                        "integrator.method=arkode_erk", "--out", (tmp.path() / "h").string()},
                 tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(, \d+ arkode_erk steps, )"))) << r.output;
}
}  // namespace test_input_mistakes
