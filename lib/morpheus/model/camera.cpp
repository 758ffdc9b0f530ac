// The body-fixed pinhole camera (model/camera.hpp).
//
// Camera frame C, expressed in B:
//   z_C = a_B / |a_B|                 optical axis (into the scene)
//   x_C = (a_B x up_B) / |a_B x up_B| image right
//   y_C = x_C x z_C                   image up (up_B orthogonalised against the axis)
// With the default mount (axis +x_B, up +z_B) the image right is -y_B and the image up +z_B: the
// camera looks forward with the vehicle's left on the image's left, as a person standing on the
// vehicle would see it. For a target at d_C = (x, y, z) in C (z > 0: in front),
//   u = width / 2 + f_u x / z,   f_u = (width / 2) / tan(hfov / 2)
//   v = height / 2 - f_v y / z,  f_v = (height / 2) / tan(vfov / 2)
// (v grows downwards), so the image edges u = 0, width and v = 0, height are exactly at the half
// fields of view. cam_err = atan2(|z_C x d|, z_C . d), well conditioned at 0 and at pi.
#include "morpheus/model/camera.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace morpheus {

void cameraSample(const CameraParams& cam, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_WB,
                  const Eigen::Vector3d& target_W, CameraSample& out) {
  const Eigen::Vector3d z_B = cam.axis_B.normalized();
  const Eigen::Vector3d x_B = z_B.cross(cam.up_B).normalized();
  const Eigen::Vector3d y_B = x_B.cross(z_B);
  // The line of sight from the camera's centre to the target, in B.
  const Eigen::Vector3d d_B = R_WB.transpose() * (target_W - p_W) - cam.p_BC;
  const double x = x_B.dot(d_B), y = y_B.dot(d_B), z = z_B.dot(d_B);
  out.cam_err = std::atan2(z_B.cross(d_B).norm(), z);
  if (!(z > 0.0)) {
    out.u = out.v = std::numeric_limits<double>::quiet_NaN();
    out.in_view = false;
    return;
  }
  const double half_w = 0.5 * cam.width, half_h = 0.5 * cam.height;
  const double f_u = half_w / std::tan(0.5 * cam.hfov), f_v = half_h / std::tan(0.5 * cam.vfov);
  out.u = half_w + f_u * x / z;
  out.v = half_h - f_v * y / z;
  out.in_view = out.u >= 0.0 && out.u <= cam.width && out.v >= 0.0 && out.v <= cam.height;
}

}  // namespace morpheus
