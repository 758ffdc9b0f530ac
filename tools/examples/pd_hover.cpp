// Bring your own controller, in C++ (docs/python.md, "C++"): a PD hover controller of our own
// steps a scenario through the stepping API (morpheus/sim/run.hpp); the plant, actuators, world,
// metrics and outputs are the CLI's.
//
//   pd_hover SCENARIO.yaml [OUT_DIR] [wrench|actuators] [PATH=VALUE]...
//
// OUT_DIR "" writes nothing; PATH=VALUE as the CLI's --set (e.g. initial_state.position=[0.3,0,0.6]).
// wrench (default): the controller's desired body wrench goes through our allocator.
// actuators: the controller tilts no gimbal and sets the four arms' rotor speeds from its thrust
// (a vertical-axis hover only: alpha = beta = 0, equal speeds; attitude is left to the scenario's
// start at rest, which is enough for an upright hover).
//
// The PD law (W): F_W = m (kp (p_d - p) - kd v - g_W), small-angle attitude torque
// tau_B = -kR e_R - kw w_B with e_R the vector part of q_WB (w > 0). Exit 0 when the final
// position error from the scenario's first setpoint is below 1 cm after the scenario's duration,
// 1 otherwise; 2 on bad input.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/run.hpp"

namespace {

using morpheus::StateVector;
namespace idx = morpheus::idx;

struct PdGains {
  double kp = 4.0;   // 1/s^2 (per unit mass)
  double kd = 3.0;   // 1/s
  double kR = 1.5;   // N m
  double kw = 0.5;   // N m s
};

morpheus::WrenchCommand pdWrench(const morpheus::Model& m, const PdGains& k, const StateVector& x,
                                 const Eigen::Vector3d& p_d_W) {
  const Eigen::Vector3d p_W = x.segment<3>(idx::kP), v_W = x.segment<3>(idx::kV), w_B = x.segment<3>(idx::kW);
  const Eigen::Quaterniond q_WB(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  const Eigen::Vector3d F_W = m.mass * (k.kp * (p_d_W - p_W) - k.kd * v_W - m.g_W);
  morpheus::WrenchCommand u;
  u.f_B = q_WB.conjugate() * F_W;
  const Eigen::Vector3d e_R = (q_WB.w() >= 0 ? 1.0 : -1.0) * q_WB.vec();
  u.tau_B = -k.kR * e_R - k.kw * w_B;
  return u;
}

// Vertical thrust only: every arm upright at the speed that gives a quarter of F_z.
morpheus::ActuatorCommand pdActuators(const morpheus::Model& m, const PdGains& k, const StateVector& x,
                                      const Eigen::Vector3d& p_d_W) {
  const double F_z = pdWrench(m, k, x, p_d_W).f_B.z();
  const double c_t = m.params.rotor.thrust_coefficient;
  const double omega = std::sqrt(std::max(F_z, 0.0) / (8.0 * c_t));  // 8 rotors, thrust c_t omega^2 each
  morpheus::ActuatorCommand c;
  c.omega.setConstant(std::min(std::max(omega, m.params.rotor.speed_min), m.params.rotor.speed_max));
  return c;
}

int runExample(int argc, char** argv) {
  if (argc < 2) {
    std::fputs("usage: pd_hover SCENARIO.yaml [OUT_DIR] [wrench|actuators] [PATH=VALUE]...\n", stderr);
    return 2;
  }
  const std::vector<std::string> sets(argv + std::min(argc, 4), argv + argc);
  const morpheus::Scenario s = morpheus::loadScenario(argv[1], sets);
  morpheus::RunOptions opt;
  if (argc > 2) opt.out_dir = argv[2];
  const bool actuators = argc > 3 && std::string(argv[3]) == "actuators";
  const Eigen::Vector3d p_d_W = s.trajectory.at(0.0).p_W;
  const PdGains k;
  morpheus::Run run(s, opt);
  const morpheus::Model& m = run.simulation().model();
  while (!run.done()) {
    const StateVector& x = run.simulation().state();
    if (actuators) {
      run.step(pdActuators(m, k, x, p_d_W));
    } else {
      run.step(pdWrench(m, k, x, p_d_W));
    }
  }
  const morpheus::RunResult r = run.finish();
  const double e_p = (run.simulation().state().segment<3>(idx::kP) - p_d_W).norm();
  std::printf("%s: PD hover (%s) from |e_p| = %.3f m: t = %g s, |e_p| = %.3e m, exit code %d%s%s\n", s.name.c_str(),
              actuators ? "actuators" : "wrench", (s.initial.p_W - p_d_W).norm(), run.simulation().time(), e_p, r.exit_code,
              r.message.empty() ? "" : ": ", r.message.c_str());
  return r.exit_code == 3 ? 3 : e_p < 0.01 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return runExample(argc, argv);
  } catch (const morpheus::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 4;
  }
}
