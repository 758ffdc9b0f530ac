// No heap allocation per tick through the PX4 link (sim/px4_link.hpp): the server's tick (the
// messages encoded and sent, the lockstep wait, the parser, the answer mapped, Run::step) and the
// test autopilot's (tests/link/px4_peer.hpp) between its 100th and 900th answers of a closed-loop
// hover with sensors. alloc_counter.cpp counts every thread's allocations.
#include <gtest/gtest.h>

#include <future>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "link/px4_peer.hpp"
#include "morpheus/sim/px4_link.hpp"

namespace {

void window(long answers) {
  if (answers == 100) g_counting = true;
  if (answers == 900) g_counting = false;
}

TEST(NoAllocation, Px4LinkTicks) {
  morpheus::Scenario s = morpheus::loadScenario(std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/hover.yaml",
                                                {"duration=1", "initial_state.position=[0.1,0,0.9]"});
  s.sensors.imu.present = s.sensors.gnss.present = s.sensors.barometer.present = s.sensors.magnetometer.present = true;
  s.sensors.imu.rate = 1000;
  s.sensors.gnss.rate = s.sensors.barometer.rate = s.sensors.magnetometer.rate = 100;
  s.sensors.imu.period_ticks = 1;
  s.sensors.gnss.period_ticks = s.sensors.barometer.period_ticks = s.sensors.magnetometer.period_ticks = 10;
  std::vector<double> rows;
  morpheus::RunOptions opt;
  opt.rows = &rows;
  std::promise<int> port;
  morpheus::Px4LinkOptions o;
  o.port = 0;
  o.on_listening = [&](int p) { port.set_value(p); };
  morpheus::Px4LinkResult r;
  std::thread server([&] { r = morpheus::runPx4Link(s, opt, o); });
  px4_peer::PeerScript script;
  script.on_answer = window;
  px4_peer::PeerClient client(s, script);
  g_allocations = 0;
  const px4_peer::PeerCounts c = client.run(port.get_future().get());
  server.join();
  EXPECT_EQ(c.answers, 1001);
  EXPECT_GT(c.sensors, 900);
  EXPECT_EQ(r.end, morpheus::LinkEnd::kCompleted);
  EXPECT_EQ(g_allocations.load(), 0) << "allocations in 800 ticks through the link";
  // The hook sees allocations in this executable (the test could not pass by counting nothing).
  g_counting = true;
  auto* v = new std::vector<double>(64);
  g_counting = false;
  delete v;
  EXPECT_GT(g_allocations.load(), 0);
}

}  // namespace
