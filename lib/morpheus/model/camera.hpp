// The body-fixed camera: a pinhole model (CONTRACT: interface fixed by the session lead).
//
// Mount (vehicle file, `camera`): position p_BC (m, in B), optical axis a_B (unit), image up
// direction up_B (orthogonalised against a_B); image right = a_B x up_B... (the exact frame
// convention is documented in camera.cpp and docs/world.md). Horizontal and vertical fields of
// view (rad, full angles) and the image size in pixels; the principal point is the image centre.
// Pixel (u, v): u to the right from the left edge, v down from the top edge, pixel centres at
// half-integers; in view when 0 <= u <= width and 0 <= v <= height and the target is in front.
#pragma once

#include <Eigen/Core>

namespace morpheus {

struct CameraParams {
  bool enabled = false;
  Eigen::Vector3d p_BC = Eigen::Vector3d(0.15, 0.0, 0.0);   // m
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitX();        // optical axis
  Eigen::Vector3d up_B = Eigen::Vector3d::UnitZ();          // image up
  double hfov = 1.2;      // rad, full horizontal field of view
  double vfov = 0.9;      // rad, full vertical field of view
  int width = 640;        // px
  int height = 480;       // px
};

struct CameraSample {
  double cam_err = 0.0;   // rad, angle between the optical axis and the line of sight to the target
  double u = 0.0, v = 0.0;  // px (NaN when the target is behind the camera)
  bool in_view = false;
};

void cameraSample(const CameraParams& cam, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_WB,
                  const Eigen::Vector3d& target_W, CameraSample& out);

}  // namespace morpheus
