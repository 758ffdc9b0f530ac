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

// surface_normal on a mesh (SurfaceField::sample through Trajectory::at): a helix round a
// 64-segment cylinder mesh at 0.4 m from its wall, sampled at every tick without the heap.
TEST(TrajectoryNoAllocation, SurfaceNormalOnAMesh) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  const int n = 64, rings = 40;
  for (int k = 0; k <= rings; ++k)
    for (int i = 0; i < n; ++i) v.emplace_back(1.5 * std::cos(2 * M_PI * i / n), 1.5 * std::sin(2 * M_PI * i / n), 0.25 * k);
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < n; ++i) {
      const int a = k * n + i, b = k * n + (i + 1) % n, c = (k + 1) * n + (i + 1) % n, d = (k + 1) * n + i;
      t.emplace_back(a, b, c);
      t.emplace_back(a, c, d);
    }
  Trajectory tr;
  tr.type = Trajectory::Type::kSegments;
  Segment seg;
  seg.duration = 10.0;
  seg.position.kind = PositionSegment::Kind::kHelix;
  seg.position.helix.centre_W = Eigen::Vector3d(0, 0, 5);
  seg.position.helix.radius = 1.9;
  seg.position.helix.turns = 0.25;
  helixBasis(seg.position.helix.axis_W, seg.position.helix.e1_W, seg.position.helix.e2_W);
  seg.position.p0_W = seg.position.helix.pointAt(0.0);
  seg.attitude.kind = AttitudeSegment::Kind::kSurfaceNormal;
  seg.attitude.surface.kind = Surface::Kind::kMesh;
  seg.attitude.surface.field = std::make_shared<const SurfaceField>(
      v, t, 0.8, Eigen::AlignedBox3d(Eigen::Vector3d(-2, -2, 4), Eigen::Vector3d(2, 2, 6)));
  seg.attitude.axis_B = Eigen::Vector3d::UnitX();
  seg.attitude.ref_B = Eigen::Vector3d::UnitZ();
  tr.segments.push_back(seg);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (long k = 0; k <= 10000; ++k) {
    const DesiredState d = tr.at(k * 1e-3);
    sink += d.R_WD(0, 0) + d.w_D.x() + d.dw_D.x();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}
