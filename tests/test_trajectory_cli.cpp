// Malformed `trajectory: {type: segments}` sections through the command line: exit 2, the message
// names FILE:LINE:COL of the defect and the expected form, and nothing is written. Each case is a
// scenario written to a temporary directory (the header below plus the case's segments).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;

#include "cli_util.hpp"
namespace test_trajectory_cli {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;

struct Case {
  const char* name;
  const char* segments;  // YAML lines under `segments:` (the header ends at line 7)
  const char* expect;    // a fragment of the message
  const char* at;        // LINE:COL of the defect
};

const char* const kHeader =
    "name: m\nduration: 1.0\ncontroller: {type: geometric, rate: 1000}\ntrajectory:\n  type: segments\n"
    "  start: {position: [0, 0, 1]}\n  segments:\n";

const Case kCases[] = {
    {"waypoint_times_not_increasing",
     "    - type: waypoints\n      points: [{t: 2.0, position: [1, 0, 1]}, {t: 1.5, position: [2, 0, 1]}]\n",
     "expected a waypoint time in (2, 1e9] s", "9:51"},
    {"waypoint_time_zero", "    - type: waypoints\n      points:\n        - {t: 0, position: [1, 0, 1]}\n",
     "expected a waypoint time in (0, 1e9] s", "10:15"},
    {"helix_radius_zero", "    - type: helix\n      centre: [0, 0, 1]\n      radius: 0\n      turns: 1\n      duration: 5\n",
     "expected a number in (0, 1e6] m, got 0", "10:15"},
    {"helix_zero_axis",
     "    - type: helix\n      centre: [-1, 0, 1]\n      axis: [0, 0, 0]\n      radius: 1\n      turns: 1\n      duration: 5\n",
     "expected a nonzero direction", "10:13"},
    {"helix_not_at_previous_end", "    - type: helix\n      centre: [0, 0, 1]\n      radius: 1\n      turns: 2\n      duration: 5\n",
     "the helix starts at [1, 0, 1] m", "9:15"},
    {"look_at_target_on_path",
     "    - type: waypoints\n      points: [{t: 3.0, position: [2, 0, 1]}]\n      attitude: {type: look_at, target: [1, 0, 1]}\n",
     "the look-at target is on the path", "10:41"},
    {"unknown_attitude_type", "    - type: pause\n      duration: 1\n      attitude: {type: lookat, target: [1, 0, 1]}\n",
     "got 'lookat' (did you mean 'look_at'?)", "10:24"},
    {"look_at_straight_along_up",
     "    - type: pause\n      duration: 1\n      attitude: {type: look_at, target: [0, 0, 5], axis: [0, 0, 1], up_axis: [1, 0, 0]}\n",
     "comes within 5 degrees of the line of `up`", "10:17"},
    {"attitude_jump_at_join",
     "    - type: pause\n      duration: 1\n    - type: pause\n      duration: 1\n      attitude: {type: fixed, rpy: [0, 0, 0.5]}\n",
     "the desired attitude jumps by", "12:17"},
    {"path_inside_cylinder",
     "    - type: pause\n      duration: 1\n      attitude: {type: surface_normal, surface: {type: cylinder, centre: [0, 0, 0], "
     "axis: [0, 0, 1], radius: 1.5}}\n",
     "the path is inside the cylinder", "10:49"},
    {"contact_phase_shorter_than_ramps", "    - type: pause\n      duration: 0.6\n      press: 5\n",
     "less than twice trajectory.press_ramp", "10:14"},
    {"interpolate_to_next_without_next", "    - type: pause\n      duration: 1\n      attitude: {type: interpolate}\n",
     "but this is the last segment", "10:17"},
    {"waypoint_times_too_uneven",
     "    - type: waypoints\n      points: [{t: 0.001, position: [1, 0, 1]}, {t: 10, position: [2, 0, 1]}, {t: 10.001, "
     "position: [3, 0, 1]}]\n",
     "ill-conditioned", "9:15"},
    {"waypoints_with_duration", "    - type: waypoints\n      duration: 3\n      points: [{t: 1, position: [1, 0, 1]}]\n",
     "no 'duration'", "9:17"},
};


class TrajectoryCli : public ::testing::TestWithParam<Case> {};

TEST_P(TrajectoryCli, RejectedWithPositionAndNothingWritten) {
  const Case& c = GetParam();
  std::string tmpl = "/tmp/morpheus_trajcli_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
  const fs::path dir = tmpl;
  const fs::path file = dir / (std::string(c.name) + ".yaml");
  std::ofstream(file) << kHeader << c.segments;
  const fs::path out = dir / "out", log = dir / "log.txt";
  const std::string cmd = "'" + kExe + "' '" + file.string() + "' --out '" + out.string() + "' --quiet >'" +
                          log.string() + "' 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  const std::string output = readFile(log);
  SCOPED_TRACE("morpheus-sim said: " + output);
  ASSERT_TRUE(status != -1 && WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(output.find("error: "), std::string::npos);
  EXPECT_NE(output.find(c.expect), std::string::npos) << "expected the fragment: " << c.expect;
  EXPECT_NE(output.find(file.filename().string() + ":" + c.at + ":"), std::string::npos) << "expected the position " << c.at;
  EXPECT_FALSE(fs::exists(out)) << "bad input must not create the output directory";
  std::error_code ec;
  fs::remove_all(dir, ec);
}

INSTANTIATE_TEST_SUITE_P(Segments, TrajectoryCli, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace test_trajectory_cli
