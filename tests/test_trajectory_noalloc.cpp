// The per-tick trajectory evaluation (Trajectory::at for segments: minimum-snap pieces, helix,
// look_at, surface_normal, yaw, interpolate, pressing) does not touch the heap. malloc, calloc and
// realloc are interposed for this executable (as in tests/test_no_alloc.cpp), counting calls while
// `g_counting` is set; a closed-loop run over a segment trajectory is counted too.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "morpheus/sim/simulation.hpp"
#include "trajectory_cases.hpp"

#include "alloc_counter.hpp"

using namespace morpheus;

TEST(TrajectoryNoAllocation, SampleAtEveryTickOfEverySegmentType) {
  for (const char* text : {test::kCorkscrew, test::kTower, test::kPoles}) {
    const Scenario s = test::loadWithTrajectory(text);
    const Trajectory& tr = s.trajectory;
    const long ticks = static_cast<long>(tr.endTime() * 1000.0) + 10;
    double sink = 0.0;
    g_allocations = 0;
    g_counting = true;
    for (long k = 0; k <= ticks; ++k) {
      const DesiredState d = tr.at(k * 1e-3);
      sink += d.p_W.x() + d.dw_D.x() + d.f_ff_W.x();
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "allocations while sampling " << ticks << " ticks";
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(TrajectoryNoAllocation, ClosedLoopTicksOnASegmentTrajectory) {
  Scenario s = test::loadWithTrajectory(test::kTower);
  s.duration = 12.0;
  s.output.log_rate = s.control_rate;
  s.initial.p_W = s.trajectory.at(0.0).p_W;
  Simulation sim(s);
  for (int k = 0; k < 100; ++k) {  // warm-up: CVODE's first steps
    ASSERT_TRUE(sim.prepareTick());
    ASSERT_TRUE(sim.integrateTick());
  }
  g_allocations = 0;
  g_counting = true;
  bool ok = true;
  for (long k = 100; k < s.numTicks() && ok; ++k) ok = sim.prepareTick() && sim.integrateTick();
  g_counting = false;
  ASSERT_TRUE(ok);
  EXPECT_EQ(g_allocations.load(), 0);
}
