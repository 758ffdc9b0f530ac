// Exact actuator solution over one control tick, and the body dynamics it leaves to integrate.
//
// With the command c held over a tick [t0, t1] and first-order actuators, every actuator state
// has a closed-form solution (tau = t - t0):
//   rotor:  W' = (c - W)/T_m                 =>  W(tau) = c + (W0 - c) e^{-tau/T_m}
//   servo:  a' = sat_r((c - a)/T_s), d0 = c - a0, s = sign(d0)
//           |d0| <= r T_s:  a(tau) = c - d0 e^{-tau/T_s}         (never rate-limited: |c - a| shrinks)
//           |d0| >  r T_s:  a(tau) = a0 + s r tau                 for tau <= tau1 = (|d0| - r T_s)/r
//                           a(tau) = c - s r T_s e^{-(tau - tau1)/T_s}  after (a and a' continuous at tau1)
// (Each branch solves its ODE and meets the next with the same value; tests/test_actuator_flow.cpp
// checks the flow against RK4 on the actuator ODEs and its derivative against the ODE.)
//
// The integrator is then left with the 13 body states, with the total angular momentum about
// the centre of mass in place of w_B:
//   y = [p_W, v_W, q_WB, L_B],   L_B = J w_B + h_B,   h_B = sum_ij I_r s_j W_ij u_i
//   p_W' = v_W,  v_W' = g_W + R_WB f_B / m,  q_WB' = 1/2 q_WB (x) [0, w_B],
//   L_B' = tau_lever_B + tau_drag_B - w_B x L_B,   w_B = J^{-1} (L_B - h_B)
// The last line is J w' + w x J w = tau_ext - (h' + w x h) of dynamics.hpp rearranged:
// d/dt (J w + h) = tau_ext - w x (J w + h). It has no h' term, so its right-hand side depends on
// the actuator angles and speeds only, not on their rates: it is continuous across a tick
// boundary where the held command, and with it every actuator rate, jumps. CVODE can therefore
// keep its history across ticks instead of restarting at order 1 at each of them.
//
// Only for first-order servos and non-ideal actuators (second-order servos and ideal actuators
// keep the full 37-state integration). Nothing here allocates.
#pragma once

#include "morpheus/model/dynamics.hpp"
#include "morpheus/model/small_angle.hpp"

namespace morpheus {

namespace ridx {
constexpr int kP = 0;     // p_W, m
constexpr int kV = 3;     // v_W, m/s
constexpr int kQ = 6;     // q_WB (w, x, y, z)
constexpr int kL = 10;    // L_B, total angular momentum about the centre of mass in B, N m s
constexpr int kSize = 13;
}  // namespace ridx

// True if the model's actuators have the closed-form solution above.
bool hasExactActuatorFlow(const Model& model);

// The actuator trajectory of one tick: set up at t0 from the actuator states and the command.
class ActuatorFlow {
 public:
  void begin(const Model& model, const ActuatorCommand& cmd, const double* x, double t0);
  // Actuator states at time t: alpha[4], beta[4] (rad), omega[8] (rad/s).
  void at(double t, double* alpha, double* beta, double* omega) const;
  // Their time derivatives at t (the actuator ODEs' right-hand sides along the flow).
  void rates(double t, double* alpha_dot, double* beta_dot, double* omega_dot) const;
  // Write the actuator states at t into the full state vector.
  void writeState(double t, double* x) const;
  // Rotor speeds at t and the sines and cosines of every gimbal angle at t (for the right-hand
  // side: by angle addition from values taken at begin(), so no sin/cos call in the common case
  // of a small angle change since t0; equal to gimbalTrig() of at()'s angles to rounding).
  void trigAt(double t, GimbalTrig& trig, double* omega) const;

 private:
  double t0_ = 0.0;
  double inv_tm_ = 0.0, inv_ts_ = 0.0, ts_ = 0.0;
  double rate_[8] = {};  // rad/s, each servo channel's rate limit (servoRateMax)
  double rotor_c_[kNumRotors] = {}, rotor_d_[kNumRotors] = {};
  // Servo channel k: 0..3 alpha of arm k, 4..7 beta of arm k - 4.
  double servo_c_[kNumServos] = {}, servo_a0_[kNumServos] = {}, servo_d0_[kNumServos] = {};
  double servo_s_[kNumServos] = {};    // direction of the rate-limited segment; 0: none
  double servo_t1_[kNumServos] = {};   // s after t0 where the rate-limited segment ends
  double sin_c_[kNumServos] = {}, cos_c_[kNumServos] = {};    // of the command
  double sin_a0_[kNumServos] = {}, cos_a0_[kNumServos] = {};  // of the angle at t0
  void servoAt(int k, double tau, double e_ts, double& a, double& a_dot) const;
  void servoTrig(int k, double tau, double e_ts, double& s, double& c) const;
};

// Body right-hand side y' = f(t, y) for the reduced state, actuators from `flow` at t; with
// contactActive(model, patch) the tool-tip contact wrench joins the body wrench (as in rhs()).
void reducedRhs(const Model& model, const ActuatorFlow& flow, double t, const double* y, double* ydot,
                const ContactPatch* patch = nullptr);
// The contact event functions (kNumContactEvents, model/contact.hpp) of a reduced state at t.
void reducedContactEvents(const Model& model, const ActuatorFlow& flow, double t, const double* y,
                          const ContactPatch& patch, double* g);

// Full state -> reduced state (L_B = J w_B + h_B).
void toReduced(const Model& model, const double* x, double* y);
// Reduced state at t and the actuator flow -> full state (actuators from the flow at t,
// w_B = J^{-1}(L_B - h_B)).
void fromReduced(const Model& model, const ActuatorFlow& flow, double t, const double* y, double* x);

}  // namespace morpheus
