// libFuzzer harness: the vehicle-file loader, through morpheus::loadScenario. See tools/fuzz.sh.
//
// The input bytes are a vehicle file, written as fuzzed_vehicle.yaml in a per-process temp dir.
// Two fixed scenarios there reference it (`vehicle: fuzzed_vehicle.yaml`): a short open-loop one
// (actuator models and dynamics) and a short closed-loop one (controller and allocation with the
// fuzzed geometry and limits). Each is loaded and, if it loads, run for at most 200 ticks.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_common.hpp"

namespace {

morpheus_fuzz::fs::path g_vehicle, g_open_loop, g_geometric;

const char kOpenLoop[] = R"(name: fuzz_vehicle_open_loop
duration: 0.1
vehicle: fuzzed_vehicle.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: open_loop
  rate: 1000
  interpolation: linear
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
    - {t: 0.05, alpha: [0.1, 0.1, -0.1, -0.1], beta: [0.1, -0.1, 0.1, -0.1]}
output:
  log_rate: 100
)";

const char kGeometric[] = R"(name: fuzz_vehicle_geometric
duration: 0.1
vehicle: fuzzed_vehicle.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
  rpy: [0.1, -0.1, 0.2]
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
output:
  log_rate: 100
)";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace mf = morpheus_fuzz;
  const auto& dir = mf::makeTempDir();
  g_vehicle = dir / "fuzzed_vehicle.yaml";
  g_open_loop = dir / "open_loop.yaml";
  g_geometric = dir / "geometric.yaml";
  mf::writeFile(g_open_loop, kOpenLoop, std::strlen(kOpenLoop));
  mf::writeFile(g_geometric, kGeometric, std::strlen(kGeometric));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  morpheus_fuzz::writeFile(g_vehicle, data, size);
  morpheus_fuzz::loadAndRun(g_open_loop);
  morpheus_fuzz::loadAndRun(g_geometric);
  return 0;
}
