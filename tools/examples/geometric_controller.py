"""A numpy port of our geometric controller (lib/morpheus/control/controller.cpp, docs/control.md).

Plug it into a morpheus_sim.Simulator: the desired body wrench it returns goes through our
allocator with sim.step(wrench=...). The laws (W world z up, B body, D desired; R = R_WB):

    e_p = p - p_d, e_v = v - v_d                          (W)
    e_R = 1/2 vee(R_d^T R - R^T R_d), e_w = w - R^T R_d w_d (B)
    f_B   = R^T (-K_p e_p - K_v e_v - m g + m a_d + f_ff)
    tau_B = -K_R e_R - K_w e_w + w x (J w) - J (w x R^T R_d w_d - R^T R_d w_d')

The C++ run loop renormalises q_WB before its controller reads the state; the port does the same,
so that the two differ by rounding only.
"""
import numpy as np


def rotation_wb(q):
    """R_WB of a unit quaternion (w, x, y, z) (Eigen's toRotationMatrix)."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


class GeometricController:
    """wrench(state, desired) -> {"f_B": N, "tau_B": N m}; gains and vehicle from a Simulator."""

    def __init__(self, gains, vehicle):
        self.kp, self.kv = np.asarray(gains["kp"]), np.asarray(gains["kv"])
        self.kR, self.kw = np.asarray(gains["kR"]), np.asarray(gains["kw"])
        self.m, self.J, self.g = vehicle["mass"], np.asarray(vehicle["J_B"]), np.asarray(vehicle["g_W"])

    def wrench(self, state, d):
        q = state["q_WB"] / np.linalg.norm(state["q_WB"])
        R = rotation_wb(q)
        w = state["w_B"]
        e_p = state["p_W"] - d["p_W"]
        e_v = state["v_W"] - d["v_W"]
        Rd = d["R_WD"]
        RdtR = Rd.T @ R
        e_R = 0.5 * vee(RdtR - RdtR.T)
        RtRd = R.T @ Rd
        wd_B = RtRd @ d["w_D"]
        dwd_B = RtRd @ d["dw_D"]
        e_w = w - wd_B
        F_W = -self.kp * e_p - self.kv * e_v - self.m * self.g + self.m * d["a_W"] + d["f_ff_W"]
        tau = -self.kR * e_R - self.kw * e_w + np.cross(w, self.J @ w) - self.J @ (np.cross(w, wd_B) - dwd_B)
        return {"f_B": R.T @ F_W, "tau_B": tau}
