// Body drag on the air-relative velocity (docs/wind.md, "Body drag").
//
//   v_rel_B = R_WB^T (v_W - wind_W)                       (m/s, the body's velocity through the air)
//   f_aero_B[i] = -(linear[i] + quadratic[i] |v_rel_B[i]|) v_rel_B[i]     (N, per body axis)
//   tau_aero_B = p_BCp x f_aero_B                          (N m, the force acts at the centre of
//                                                           pressure p_BCp; rotation's own
//                                                           w_B x p_BCp is neglected)
// Defaults are zero (no body drag: the paper's model, and every run without a `drag` section is
// bitwise what it was); docs/wind.md gives a box estimate for the MorphEUS body.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace morpheus {

class MapReader;
struct KeySpec;

struct DragParams {
  Eigen::Vector3d linear_B = Eigen::Vector3d::Zero();     // N/(m/s)
  Eigen::Vector3d quadratic_B = Eigen::Vector3d::Zero();  // N/(m/s)^2
  Eigen::Vector3d p_BCp = Eigen::Vector3d::Zero();        // m, centre of pressure in B
  bool active() const { return !linear_B.isZero(0.0) || !quadratic_B.isZero(0.0); }
};

// The drag force (B) and its moment about the centre of mass for the air-relative velocity v_rel_B.
inline void bodyDrag(const DragParams& d, const Eigen::Vector3d& v_rel_B, Eigen::Vector3d& f_B, Eigen::Vector3d& tau_B) {
  for (int i = 0; i < 3; ++i) {
    const double v = v_rel_B[i];
    f_B[i] = -(d.linear_B[i] + d.quadratic_B[i] * (v < 0.0 ? -v : v)) * v;
  }
  tau_B = d.p_BCp.cross(f_B);
}

// The vehicle file's `drag` keys and their reader.
std::vector<KeySpec> dragKeys(const DragParams& defaults);
void applyDragYaml(MapReader& reader, DragParams& drag);

}  // namespace morpheus
