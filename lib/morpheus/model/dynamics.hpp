// Vehicle dynamics: the compiled Model (constant after construction), the flat state vector
// and the right-hand side. Nothing here allocates, reads YAML or formats strings.
//
// Frames and conventions (derived and tested in tests/test_dynamics.cpp):
//   W  world, z up; gravity g_W (default [0, 0, -9.81] m/s^2).
//   B  body, x forward, y left, z up, origin at the centre of mass.
//   q_WB  body-to-world unit quaternion, stored w first: v_W = R_WB v_B.
//   Arm i gimbal: R_BPi = R_y(alpha_i) R_x(beta_i); thrust direction
//     u_i = R_BPi e_z = [sin a cos b, -sin b, cos a cos b]_B.
//   Each arm carries an upper rotor (spin +u_i, s = +1) and a lower rotor (spin -u_i, s = -1),
//   both at the gimbal centre p_BAi.
//
// Equations of motion (SI):
//   p_W' = v_W
//   v_W' = g_W + R_WB f_B / m
//   q_WB' = 1/2 q_WB (x) [0, w_B]
//   J w_B' = tau_B - w_B x (J w_B)
// with the body wrench (everything but gravity, about the centre of mass, in B):
//   f_B   = sum_ij c_t W_ij^2 u_i
//   tau_B = sum_i p_BAi x (c_t (W_i1^2 + W_i2^2) u_i)          (lever arms)
//         - sum_ij s_j c_q W_ij^2 u_i                          (aerodynamic drag reaction)
//         - sum_ij (h_ij' + w_B x h_ij),  h_ij = I_r s_j W_ij u_i (rotor angular momentum
//           relative to the body: spin-up reaction and gyroscopic torque of the gimbal turning it)
// The total angular momentum R_WB (J w_B + sum h_ij) is therefore conserved when the external
// torques (lever arms and aerodynamic drag) vanish; tests/test_dynamics.cpp checks this.
//
// Actuators (8 servos, 8 rotors), each with its own state:
//   servo, first order:  a' = sat_r((a_cmd - a) / T_s)
//   servo, second order: a' = v, v' = w_n^2 (a_cmd - a) - 2 zeta w_n v, on the set
//                         lo <= a <= hi, |v| <= r_max (below)
//   rotor:               W' = (W_cmd - W) / T_m
//
// The second-order servo's constraints, a hybrid system (a projected ODE with events):
//   Rate limit, a state constraint on v: at v = +r_max with v' > 0 (or -r_max with v' < 0) the
//     rate state saturates, v' = 0; it leaves the limit as soon as the unconstrained v' points
//     back inside.
//   Hard stop at hi (lo mirrored), a state constraint on a: a' = v can only keep a <= hi if
//     v <= 0 there, so the stop is plastic (no rebound): when a reaches hi with v > 0 the rate
//     state jumps to 0 (an event: the stop absorbs the servo's momentum), and while at the stop
//     with the unconstrained v' >= 0 (pushing outward) a' = 0, v = 0 and v' = 0. Once
//     v' = w_n^2 (a_cmd - hi) < 0, i.e. at once when the command is back inside the range, the
//     servo leaves the stop from rest: a(t) = c + (hi - c) e^{-zeta w_n t}
//     (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t), w_d = w_n sqrt(1 - zeta^2).
//     Without the jump the rate state would keep its impact value (up to r_max) at the stop, and
//     the servo would stay there until the damping term had run it down (59 ms at 1 kHz for
//     w_n = 60, zeta = 0.3, command 1 -> 0.99 rad at the stop 1 rad, issue 16): a' = v is then not the servo's rate, and the law is not an ODE on
//     the constraint set.
// The right-hand side (actuatorDerivatives) applies the constrained law on the set and gates the
// outward derivatives beyond it; the jumps are events: servoConstraintEvents() crosses zero
// upward where a trajectory meets a constraint (with CVODE and ARKODE the integrator checks them
// after every internal step, locates a crossing by bisection on the step's dense output, and
// restarts there after projectServoStates()), and RK4 projects after every step, which
// places the impact at the end of the step in which the stop is crossed (an event-time error of
// at most one step, and exact on the constraint set otherwise). Every integrator also projects
// the state it returns at a tick, so a state at a tick never lies beyond the range or the rate
// limit, not even by the integration tolerance.
//
// With ideal actuators the actuator states are set to the command at every control tick and
// their derivatives are zero. The rotors' momentum relative to the body, h_B, then jumps at a
// tick by dh = h_B(after) - h_B(before) (a speed change, or a gimbal turning an arm whose two
// rotors run at unequal speeds). That is the limit T -> 0 of the lags: over the transient, of
// length ~T, the reaction -h' on the body integrates to -dh, while every bounded torque
// (w x h, w x J w, lever arms, drag) integrates to O(T). So at the jump the body takes up the
// impulse -dh: J w_B+ = J w_B- - dh, i.e. w_B += -J^-1 dh, and the total angular momentum
// R_WB (J w_B + h_B) is continuous across the tick (q_WB, p_W, v_W do not jump: the force and
// the angular rate are bounded over the transient; the drag torques of unequal speeds are not
// impulsive and act through the right-hand side as before). In closed loop the allocator gives
// both rotors of an arm the same speed, so h_B = 0 and nothing is exchanged.
// tests/test_dynamics.cpp checks the conservation and the limit of the lag model.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "morpheus/model/faults.hpp"
#include "morpheus/model/vehicle.hpp"

namespace morpheus {

constexpr int kNumArms = 4;
constexpr int kNumRotors = 8;  // rotor 2i = upper of arm i (s = +1), 2i + 1 = lower (s = -1)
constexpr int kNumServos = 8;  // servo i = alpha of arm i, 4 + i = beta of arm i

// Index of each block in the flat state vector.
namespace idx {
constexpr int kP = 0;            // p_W, m
constexpr int kV = 3;            // v_W, m/s
constexpr int kQ = 6;            // q_WB (w, x, y, z)
constexpr int kW = 10;           // w_B, rad/s
constexpr int kAlpha = 13;       // alpha_1..4, rad
constexpr int kBeta = 17;        // beta_1..4, rad
constexpr int kAlphaRate = 21;   // alpha_1..4 rate, rad/s (second-order servos only)
constexpr int kBetaRate = 25;    // beta_1..4 rate, rad/s
constexpr int kOmega = 29;       // rotor speeds W_1..8, rad/s (>= 0)
constexpr int kSize = 37;
}  // namespace idx

using StateVector = Eigen::Matrix<double, idx::kSize, 1>;
using Vector4 = Eigen::Matrix<double, 4, 1>;
using Vector8 = Eigen::Matrix<double, 8, 1>;

// Actuator commands, held between control ticks.
struct ActuatorCommand {
  Vector4 alpha = Vector4::Zero();  // rad
  Vector4 beta = Vector4::Zero();   // rad
  Vector8 omega = Vector8::Zero();  // rad/s, rotor 2i upper, 2i + 1 lower of arm i
};

// Body wrench (everything except gravity), in B about the centre of mass, split by source.
// f_B is the total force (thrust + contact); f_contact_B its contact part.
struct BodyWrench {
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();           // N, total
  Eigen::Vector3d tau_lever_B = Eigen::Vector3d::Zero();   // N m, p_BAi x thrust
  Eigen::Vector3d tau_drag_B = Eigen::Vector3d::Zero();    // N m, aerodynamic drag reaction
  Eigen::Vector3d tau_rotor_B = Eigen::Vector3d::Zero();   // N m, -(h' + w x h)
  Eigen::Vector3d f_contact_B = Eigen::Vector3d::Zero();   // N, tool-tip contact force (in f_B)
  Eigen::Vector3d tau_contact_B = Eigen::Vector3d::Zero(); // N m, its moment p_BC x f_contact_B
  Eigen::Vector3d f_aero_B = Eigen::Vector3d::Zero();      // N, body drag in the wind (in f_B; model/aero.hpp)
  Eigen::Vector3d tau_aero_B = Eigen::Vector3d::Zero();    // N m, its moment about the centre of mass
  Eigen::Vector3d tau_B() const { return tau_lever_B + tau_drag_B + tau_rotor_B + tau_contact_B + tau_aero_B; }
};

// Constant, validated model (structure and parameters). Build once; step many times.
struct Model {
  explicit Model(const VehicleParams& params, bool ideal_actuators = false,
                 const Eigen::Vector3d& gravity_W = Eigen::Vector3d(0, 0, -9.81));

  VehicleParams params;
  bool ideal_actuators;
  Eigen::Vector3d g_W;            // m/s^2
  double mass;                    // kg
  Eigen::Matrix3d J_B;            // kg m^2
  Eigen::Matrix3d J_B_inv;        // 1/(kg m^2)
  std::array<Eigen::Vector3d, 4> p_BA;  // m
  std::array<double, 8> spin;     // s_j = +1 upper, -1 lower
  // Actuator faults (model/faults.hpp): healthy by default; the Simulation changes them only at
  // control-tick boundaries (and then restarts the integrator).
  PlantFaults faults;
  // Body drag (params.drag active): on the velocity relative to the wind held over the tick,
  // *wind_W (m/s, W; set by the owner of the wind, sim/simulation_wind.cpp), still air when null.
  bool drag_on;
  const Eigen::Vector3d* wind_W = nullptr;
};

// The rate limit of servo channel k (0..3 alpha, 4..7 beta): the vehicle's, or a fault's lower one.
inline double servoRateMax(const Model& m, int k) {
  const double r = m.faults.servo_rate_max[k];
  return r > 0.0 ? r : m.params.servo.rate_max;
}

// The body drag wrench (model/aero.hpp) at velocity v_W with the normalised attitude q_WB.
void aeroWrench(const Model& model, const Eigen::Quaterniond& q_WB, const double* v_W, Eigen::Vector3d& f_B,
                Eigen::Vector3d& tau_B);

// Thrust direction of a gimbal at (alpha, beta), in B, and its partial derivatives.
Eigen::Vector3d thrustDirection(double alpha, double beta);
Eigen::Vector3d thrustDirectionDAlpha(double alpha, double beta);
Eigen::Vector3d thrustDirectionDBeta(double alpha, double beta);

// Sines and cosines of the eight gimbal angles of a state (alpha_i, beta_i).
struct GimbalTrig {
  double sa[4], ca[4], sb[4], cb[4];
};
// With std::sin/std::cos.
void gimbalTrig(const double* x, GimbalTrig& g);
// By angle addition from a reference state's angles and their GimbalTrig (small-angle
// polynomials for the differences; std::sin/std::cos where a difference exceeds 0.25 rad):
// equal to gimbalTrig(x) to rounding, without libm calls between nearby states (the stages of
// an RK4 step).
void gimbalTrigFrom(const double* x, const double* x_ref, const GimbalTrig& ref, GimbalTrig& g);

// Derivatives of the actuator states only (servo angles/rates, rotor speeds).
void actuatorDerivatives(const Model& model, const ActuatorCommand& cmd, const double* x, double* xdot);

// Second-order servo constraints (above): present with second-order servos and non-ideal
// actuators.
bool hasServoConstraints(const Model& model);
// Event functions, kNumServoEvents of them, each crossing zero upward (negative -> positive) when
// the state meets a constraint from inside: for servo channel k (0..3 alpha, 4..7 beta)
// g[2k] = max(a - hi, lo - a) (a stop), g[2k + 1] = |v| - r_max (the rate limit).
constexpr int kNumServoEvents = 2 * kNumServos;
void servoConstraintEvents(const Model& model, const double* x, double* g);
// Project the servo states onto the constraint set: |v| <= r_max, and at or beyond a stop the
// angle onto it with the outward rate set to 0 (the plastic impact). Returns true if anything
// changed. No-op without servo constraints.
bool projectServoStates(const Model& model, double* x);

// The body wrench at state x, given the actuator-state derivatives already in xdot; `trig`
// (optional) holds the sines and cosines of x's gimbal angles.
BodyWrench bodyWrench(const Model& model, const double* x, const double* xdot, const GimbalTrig* trig = nullptr);

// Full right-hand side x' = f(x, u). `wrench_out` (optional) receives the wrench applied; `trig`
// (optional) the sines and cosines of x's gimbal angles (else computed). `patch` (optional): the
// tool-tip contact patch held over the tick (model/contact.hpp); the contact force and torque of
// model.params.tool.contact on it join the body wrench when contactActive(model, patch). Without
// it the right-hand side is bitwise the contact-free one.
void rhs(const Model& model, const ActuatorCommand& cmd, const double* x, double* xdot,
         BodyWrench* wrench_out = nullptr, const GimbalTrig* trig = nullptr, const ContactPatch* patch = nullptr);

// Contact acts: the vehicle has a tool (params.tool.contact.enabled) and a valid patch is given.
inline bool contactActive(const Model& model, const ContactPatch* patch) {
  return patch != nullptr && patch->valid && model.params.tool.contact.enabled;
}
// The tool tip's centre p_T = p_W + R_WB p_BT (m, W) of a full or reduced state (p_W and q_WB
// share their indices).
Eigen::Vector3d tipPositionW(const Model& model, const double* x);
// The contact sample (model/contact.hpp) of a full state x on `patch` (empty without contact).
void contactSampleAt(const Model& model, const ContactPatch* patch, const double* x, ContactSample& out);
// The contact event functions (kNumContactEvents) of a full state x.
void contactEventsAt(const Model& model, const ContactPatch& patch, const double* x, double* g);

// Rotor angular momentum relative to the body, h_B = sum_ij I_r s_j W_ij u_i (N m s), from the
// actuator states of a full state vector.
Eigen::Vector3d rotorMomentum(const Model& model, const double* x);

// Ideal actuators: set the actuator states to cmd and give the body the impulse -dh of the
// rotors' momentum change (above).
void snapActuatorsToCommand(const Model& model, const ActuatorCommand& cmd, StateVector& x);

// Per-tick housekeeping: renormalise q_WB, and with ideal actuators snap the actuator states to
// cmd (snapActuatorsToCommand). The quaternion is renormalised at every tick whose input changed (the integrator restarts
// there anyway) and whenever |q| drifts from 1 by more than kQuaternionNormTolerance; under a held
// input a drift below that is left alone so that CVODE can keep its history (the RHS rotates with
// the normalised quaternion, and q' = q (x) [0, w] / 2 is scale-invariant).
constexpr double kQuaternionNormTolerance = 1e-9;
// Renormalise q_WB if `force` or if |q| has drifted from 1 by more than kQuaternionNormTolerance.
void renormalizeQuaternion(StateVector& x, bool force);
void applyTick(const Model& model, const ActuatorCommand& cmd, StateVector& x, bool input_changed);

// Bitwise equality of two commands (an unchanged held input).
bool sameCommand(const ActuatorCommand& a, const ActuatorCommand& b);

// Initial actuator states equal to the command (no start-up transient).
void setActuatorsToCommand(const ActuatorCommand& cmd, StateVector& x);

// Quaternion kinematics q' = 1/2 q (x) [0, w] for q (w first) and the body rate w_B.
inline void quaternionRate(const double* q, const Eigen::Vector3d& w_B, double* q_dot) {
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  const double wx = w_B.x(), wy = w_B.y(), wz = w_B.z();
  q_dot[0] = 0.5 * (-qx * wx - qy * wy - qz * wz);
  q_dot[1] = 0.5 * (qw * wx + qy * wz - qz * wy);
  q_dot[2] = 0.5 * (qw * wy + qz * wx - qx * wz);
  q_dot[3] = 0.5 * (qw * wz + qx * wy - qy * wx);
}

// Rotation body-to-world from the state's quaternion (w first).
Eigen::Matrix3d rotationWB(const StateVector& x);
Eigen::Quaterniond quaternionWB(const StateVector& x);

// Per-arm thrust magnitude c_t (W_upper^2 + W_lower^2), N.
Vector4 armThrusts(const Model& model, const StateVector& x);

// True if every entry is finite.
bool allFinite(const StateVector& x);

}  // namespace morpheus
