// libFuzzer harness: the scenario loader (morpheus::loadScenario) and, for short scenarios that
// load, the first ticks of the run path. See tools/fuzz.sh.
//
// The input bytes are the scenario file. It lives in a per-process temp dir next to a copy of
// scenarios/vehicles/morpheus.yaml under vehicles/, so `vehicle: vehicles/morpheus.yaml` resolves.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"

namespace {
morpheus_fuzz::fs::path g_scenario;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace mf = morpheus_fuzz;
  const auto& dir = mf::makeTempDir();
  mf::copyFixture(mf::sourceDir() / "scenarios" / "vehicles" / "morpheus.yaml", dir / "vehicles" / "morpheus.yaml");
  g_scenario = dir / "fuzzed_scenario.yaml";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  morpheus_fuzz::writeFile(g_scenario, data, size);
  morpheus_fuzz::loadAndRun(g_scenario);
  return 0;
}
