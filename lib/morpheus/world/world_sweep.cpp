// Collision between control ticks: a bound of the parts' motion and conservative advancement
// over it (docs/world.md "Collision at every tick").
#include <algorithm>
#include <cmath>

#include "morpheus/world/world_impl.hpp"

namespace morpheus {

namespace {

Eigen::Quaterniond attitude(const StateVector& x) {
  return Eigen::Quaterniond(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]).normalized();
}

// The state a fraction s along the motion x0 -> x1 (pose and gimbal angles; the rest is x0's).
void interpolate(const StateVector& x0, const StateVector& x1, double s, StateVector& x) {
  if (s >= 1.0) {  // the end itself, bitwise (its clearance is then the state's own)
    x = x1;
    return;
  }
  x = x0;
  x.segment<3>(idx::kP) = (1.0 - s) * x0.segment<3>(idx::kP) + s * x1.segment<3>(idx::kP);
  const Eigen::Quaterniond q = attitude(x0).slerp(s, attitude(x1));
  x[idx::kQ] = q.w();
  x[idx::kQ + 1] = q.x();
  x[idx::kQ + 2] = q.y();
  x[idx::kQ + 3] = q.z();
  for (int i = 0; i < 4; ++i) {
    x[idx::kAlpha + i] = (1.0 - s) * x0[idx::kAlpha + i] + s * x1[idx::kAlpha + i];
    x[idx::kBeta + i] = (1.0 - s) * x0[idx::kBeta + i] + s * x1[idx::kBeta + i];
  }
}

}  // namespace

// A point of a part at B-frame position b(s) moves as p(s) + R(s) b(s): its speed in s is at most
// |dp/ds| + |dR/ds| |b| + |db/ds| = |p1 - p0| + theta reach_B + gimbal rate x reach_gimbal,
// theta the slerp's angle (a constant rate) and the gimbal rotation R_y(alpha) R_x(beta) turning
// at most |d alpha| + |d beta| (the two rotations' rates add).
double World::motionBound(const StateVector& x0, const StateVector& x1) const {
  const Impl& w = *impl_;
  const double dp = (x1.segment<3>(idx::kP) - x0.segment<3>(idx::kP)).norm();
  const double theta = attitude(x0).angularDistance(attitude(x1));
  double gimbal = 0.0;
  for (int i = 0; i < 4; ++i)
    gimbal = std::max(gimbal, std::abs(x1[idx::kAlpha + i] - x0[idx::kAlpha + i]) +
                                  std::abs(x1[idx::kBeta + i] - x0[idx::kBeta + i]));
  return dp + theta * w.reach_B + gimbal * w.reach_gimbal;
}

void World::sweep(const StateVector& x0, const StateVector& x1, double lower0, SweepResult& out) {
  out = SweepResult{};
  const double D = motionBound(x0, x1);
  constexpr int kMaxQueries = 256;  // then reported as a collision (never a miss)
  StateVector x;
  ClearanceResult c;
  // A known lower bound of the clearance at x0 clears the motion's first lower0 / D.
  double s = lower0 > 0.0 && D > 0.0 ? std::min(1.0, lower0 / D) : lower0 > 0.0 ? 1.0 : 0.0;
  for (;;) {
    interpolate(x0, x1, s, x);
    clearance(x, true, c);
    ++out.queries;
    if (c.distance <= kSweepTouch || out.queries >= kMaxQueries) {
      out.collision = true;
      out.fraction = s;
      out.part = c.part;
      out.object = c.object;
      return;
    }
    if (s >= 1.0) break;
    // No part point moves more than D (1 - s) over the rest: a step of distance / D is clear.
    s = D > 0.0 ? std::min(1.0, s + c.distance / D) : 1.0;
  }
  out.end_distance = c.distance;
  out.end = c;
}

bool CollisionWatch::check(World& world, const StateVector& x, SweepResult& out) {
  out = SweepResult{};
  const double D = started_ ? world.motionBound(x_last_, x) : 0.0;
  if (started_ && lower_ > D) {
    lower_ -= D;  // no part point can reach the world over this motion
    out.end_distance = lower_;
    exact_ = false;
  } else {
    world.sweep(started_ ? x_last_ : x, x, started_ ? lower_ : -1.0, out);
    queries_ += out.queries;
    ++sweeps_;
    lower_ = out.collision ? -1.0 : out.end_distance;
    exact_ = !out.collision;
    if (exact_) last_ = out.end;
  }
  started_ = true;
  x_last_ = x;
  return out.collision;
}

bool CollisionWatch::exactAt(const StateVector& x, ClearanceResult& out) const {
  if (!exact_ || x != x_last_) return false;
  out = last_;
  return true;
}

void CollisionWatch::knownAt(const StateVector& x, const ClearanceResult& c) {
  if (!started_ || x != x_last_ || c.collision) return;
  // The exact clearance at the last state: the tightest bound there (a collision there was the
  // check's to report, and it did not).
  lower_ = std::max(lower_, c.distance);
  exact_ = true;
  last_ = c;
}

}  // namespace morpheus
