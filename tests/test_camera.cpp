// The body camera's pinhole model (model/camera.hpp): pixel coordinates against the pinhole
// formula for hand-placed targets, cam_err, and the view test at the image edges and behind.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "morpheus/model/camera.hpp"
namespace test_camera {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

// A vehicle pose away from the origin and rotated about a skew axis, so that frame mix-ups show.
struct Pose {
  Eigen::Vector3d p_W = Eigen::Vector3d(1.5, -2.0, 3.0);
  Eigen::Matrix3d R_WB = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
};

// The target at camera-frame coordinates (x right, y up, z along the axis), given the camera
// frame's axes in B written out by hand for the mount under test.
Eigen::Vector3d targetAt(const Pose& pose, const CameraParams& cam, const Eigen::Vector3d& right_B,
                         const Eigen::Vector3d& up_B, const Eigen::Vector3d& axis_B, double x, double y, double z) {
  return pose.p_W + pose.R_WB * (cam.p_BC + x * right_B + y * up_B + z * axis_B);
}

// Pixel tolerance: the formula's rounding at these magnitudes (|u| < 1e4 px).
constexpr double kPixelTol = 1e-9;

}  // namespace

TEST(Camera, PixelsFollowThePinholeFormulaDefaultMount) {
  const Pose pose;
  CameraParams cam;  // axis +x_B, up +z_B: image right is -y_B, image up +z_B
  cam.p_BC = Eigen::Vector3d(0.15, 0.02, -0.03);
  const double fu = 0.5 * cam.width / std::tan(0.5 * cam.hfov);
  const double fv = 0.5 * cam.height / std::tan(0.5 * cam.vfov);
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.3, 0.1, 2.0), Eigen::Vector3d(-0.4, -0.2, 1.0),
                                   Eigen::Vector3d(0.0, 0.25, 5.0), Eigen::Vector3d(1.0, -1.0, 0.5)}) {
    const Eigen::Vector3d t = targetAt(pose, cam, -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                       Eigen::Vector3d::UnitX(), c.x(), c.y(), c.z());
    CameraSample s;
    cameraSample(cam, pose.p_W, pose.R_WB, t, s);
    EXPECT_NEAR(s.u, 320.0 + fu * c.x() / c.z(), kPixelTol) << c.transpose();
    EXPECT_NEAR(s.v, 240.0 - fv * c.y() / c.z(), kPixelTol) << c.transpose();
    EXPECT_NEAR(s.cam_err, std::atan2(std::hypot(c.x(), c.y()), c.z()), 1e-12);
    const bool inside = s.u >= 0 && s.u <= cam.width && s.v >= 0 && s.v <= cam.height;
    EXPECT_EQ(s.in_view, inside);
  }
}

TEST(Camera, PixelsFollowThePinholeFormulaDownwardMount) {
  // Looking down (-z_B) with the image up along +x_B: image right = (-z) x x = -y_B.
  const Pose pose;
  CameraParams cam;
  cam.axis_B = Eigen::Vector3d(0.0, 0.0, -2.0);  // not unit: normalised
  cam.up_B = Eigen::Vector3d(1.0, 0.0, 0.3);     // not orthogonal to the axis: orthogonalised
  cam.hfov = 1.0;
  cam.vfov = 0.6;
  cam.width = 1000;
  cam.height = 300;
  const double fu = 500.0 / std::tan(0.5), fv = 150.0 / std::tan(0.3);
  const Eigen::Vector3d t = targetAt(pose, cam, -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(),
                                     -Eigen::Vector3d::UnitZ(), 0.2, -0.1, 1.5);
  CameraSample s;
  cameraSample(cam, pose.p_W, pose.R_WB, t, s);
  EXPECT_NEAR(s.u, 500.0 + fu * 0.2 / 1.5, kPixelTol);
  EXPECT_NEAR(s.v, 150.0 + fv * 0.1 / 1.5, kPixelTol);
  EXPECT_TRUE(s.in_view);
}

TEST(Camera, TargetOnTheAxisHasZeroError) {
  const Pose pose;
  CameraParams cam;
  cam.axis_B = Eigen::Vector3d(1.0, 1.0, -0.5).normalized();
  cam.up_B = Eigen::Vector3d::UnitZ();
  for (double range : {0.1, 1.0, 100.0}) {
    const Eigen::Vector3d t = pose.p_W + pose.R_WB * (cam.p_BC + range * cam.axis_B);
    CameraSample s;
    cameraSample(cam, pose.p_W, pose.R_WB, t, s);
    EXPECT_NEAR(s.cam_err, 0.0, 1e-7) << range;  // atan2 of a rounding-level cross product
    EXPECT_NEAR(s.u, 0.5 * cam.width, 1e-6);
    EXPECT_NEAR(s.v, 0.5 * cam.height, 1e-6);
    EXPECT_TRUE(s.in_view);
  }
}

TEST(Camera, OutOfViewAtTheImageEdgesAndBehind) {
  const Pose pose;
  CameraParams cam;
  const Eigen::Vector3d right = -Eigen::Vector3d::UnitY(), up = Eigen::Vector3d::UnitZ(), axis = Eigen::Vector3d::UnitX();
  const double z = 2.0, eps = 1e-6;  // rad: just inside / just outside the half field of view
  struct Edge {
    double angle_u, angle_v;  // the target's angles right and up of the axis
    double u, v;              // the edge it lands on
  };
  const double hu = 0.5 * cam.hfov, hv = 0.5 * cam.vfov;
  for (const Edge& e : {Edge{hu, 0.0, 640.0, 240.0}, Edge{-hu, 0.0, 0.0, 240.0}, Edge{0.0, hv, 320.0, 0.0},
                        Edge{0.0, -hv, 320.0, 480.0}}) {
    for (double shrink : {-eps, +eps}) {  // -eps: inside, +eps: outside
      const double au = e.angle_u == 0 ? 0.0 : std::copysign(std::abs(e.angle_u) + shrink, e.angle_u);
      const double av = e.angle_v == 0 ? 0.0 : std::copysign(std::abs(e.angle_v) + shrink, e.angle_v);
      const Eigen::Vector3d t = targetAt(pose, cam, right, up, axis, z * std::tan(au), z * std::tan(av), z);
      CameraSample s;
      cameraSample(cam, pose.p_W, pose.R_WB, t, s);
      EXPECT_EQ(s.in_view, shrink < 0) << e.u << " " << e.v << " " << shrink;
      EXPECT_NEAR(s.u, e.u, 1e-2);  // within 1e-6 rad of the edge: a few thousandths of a pixel
      EXPECT_NEAR(s.v, e.v, 1e-2);
    }
  }
  // Behind the camera: not in view and no pixel, even where the projection would land inside.
  const Eigen::Vector3d behind = targetAt(pose, cam, right, up, axis, 0.01, 0.01, -1.0);
  CameraSample s;
  cameraSample(cam, pose.p_W, pose.R_WB, behind, s);
  EXPECT_FALSE(s.in_view);
  EXPECT_TRUE(std::isnan(s.u) && std::isnan(s.v));
  EXPECT_NEAR(s.cam_err, M_PI - std::atan(std::hypot(0.01, 0.01)), 1e-12);
  // In the image plane through the camera centre (z = 0): not in view.
  cameraSample(cam, pose.p_W, pose.R_WB, targetAt(pose, cam, right, up, axis, 0.3, 0.0, 0.0), s);
  EXPECT_FALSE(s.in_view);
  EXPECT_NEAR(s.cam_err, M_PI / 2, 1e-12);
}
}  // namespace test_camera
