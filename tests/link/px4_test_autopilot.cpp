// The test autopilot of tests/link/px4_peer.hpp as a program, for tools/px4_throughput.py and for
// trying `morpheus-sim px4` by hand: connects to 127.0.0.1:PORT and flies SCENARIO (the same file
// and --set values the simulator was given) with our geometric controller on HIL_STATE_QUATERNION.
//
//   px4_test_autopilot PORT SCENARIO.yaml [PATH=VALUE]...
#include <cstdio>
#include <string>
#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "px4_peer.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: px4_test_autopilot PORT SCENARIO.yaml [PATH=VALUE]...\n");
    return 2;
  }
  try {
    const std::vector<std::string> sets(argv + 3, argv + argc);
    const morpheus::Scenario s = morpheus::loadScenario(argv[2], sets);
    px4_peer::PeerClient client(s);
    const px4_peer::PeerCounts c = client.run(std::stoi(argv[1]));
    std::printf("answers %ld states %ld sensors %ld gps %ld heartbeats %ld\n", c.answers, c.states, c.sensors, c.gps,
                c.heartbeats);
    return c.answers > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "px4_test_autopilot: %s\n", e.what());
    return 2;
  }
}
