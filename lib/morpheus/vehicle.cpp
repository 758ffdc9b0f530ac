#include "morpheus/vehicle.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "morpheus/yaml_reader.hpp"

namespace morpheus {

namespace {

// Symmetric to 1e-9 relative, positive definite, and principal moments obeying the triangle
// inequality (a rigid body's moments satisfy I1 + I2 >= I3 for every permutation).
std::string inertiaProblem(const Eigen::Matrix3d& J) {
  const double scale = J.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return "the inertia is zero";
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return "the inertia is not symmetric";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J);
  const Eigen::Vector3d& l = es.eigenvalues();
  if (!(l.minCoeff() > 0.0)) return "the inertia is not positive definite (principal moments " +
                                     fmt::format("{}", l[0]) + ", " + fmt::format("{}", l[1]) + ", " +
                                     fmt::format("{}", l[2]) + " kg m^2)";
  const double tol = 1e-12 * l.sum();
  if (l[0] + l[1] < l[2] - tol) {
    return "the principal moments " + fmt::format("{}", l[0]) + ", " + fmt::format("{}", l[1]) + ", " +
           fmt::format("{}", l[2]) + " kg m^2 violate the triangle inequality I1 + I2 >= I3";
  }
  return "";
}

}  // namespace

void applyRotorModelYaml(MapReader& r, RotorParams& rotor) { r.positive("time_constant", rotor.time_constant); }

void applyServoModelYaml(MapReader& r, ServoParams& servo) {
  if (YAML::Node n = r.get("response")) {
    servo.response = readChoice(n, r.childPath("response"), r.source(), {"first_order", "second_order"}) ==
                             "first_order"
                         ? ServoResponse::kFirstOrder
                         : ServoResponse::kSecondOrder;
  }
  r.positive("time_constant", servo.time_constant);
  r.positive("natural_frequency", servo.natural_frequency);
  r.positive("damping", servo.damping);
}

void applyVehicleYaml(MapReader& r, VehicleParams& p) {
  const YamlSource& src = r.source();
  if (YAML::Node n = r.get("name")) p.name = readString(n, r.childPath("name"), src);
  r.positive("mass", p.mass);
  if (YAML::Node n = r.get("inertia")) {
    const Eigen::Matrix3d J = readMatrix3(n, r.childPath("inertia"), src);
    const std::string problem = inertiaProblem(J);
    if (!problem.empty()) failAt(n, r.childPath("inertia"), src, problem);
    p.inertia = J;
  }
  if (YAML::Node n = r.get("arm_positions")) {
    const std::string path = r.childPath("arm_positions");
    if (!n.IsSequence() || n.size() != 4) {
      failAt(n, path, src, "expected 4 arm positions [[x, y, z], ...] in metres (body frame)");
    }
    for (int i = 0; i < 4; ++i) p.arm_positions[i] = readVec3(n[i], path + "[" + std::to_string(i) + "]", src);
  }
  if (YAML::Node n = r.get("rotor")) {
    MapReader rr(n, r.childPath("rotor"), src);
    rr.positive("thrust_coefficient", p.rotor.thrust_coefficient);
    rr.positive("drag_coefficient", p.rotor.drag_coefficient);
    rr.positive("inertia", p.rotor.inertia);
    rr.nonNegative("speed_min", p.rotor.speed_min);
    rr.positive("speed_max", p.rotor.speed_max);
    applyRotorModelYaml(rr, p.rotor);
    rr.finish();
    if (!(p.rotor.speed_min < p.rotor.speed_max)) {
      const char* key = n["speed_min"] ? "speed_min" : n["speed_max"] ? "speed_max" : nullptr;
      failAt(key ? n[key] : n, key ? rr.childPath(key) : rr.path(),
             src, "expected speed_min < speed_max, got speed_min = " + fmt::format("{}", p.rotor.speed_min) +
                      " rad/s, speed_max = " + fmt::format("{}", p.rotor.speed_max) + " rad/s");
    }
  }
  if (YAML::Node n = r.get("servo")) {
    MapReader sr(n, r.childPath("servo"), src);
    sr.number("alpha_min", p.servo.alpha_min);
    sr.number("alpha_max", p.servo.alpha_max);
    sr.number("beta_min", p.servo.beta_min);
    sr.number("beta_max", p.servo.beta_max);
    sr.positive("rate_max", p.servo.rate_max);
    applyServoModelYaml(sr, p.servo);
    sr.finish();
    // Report each range problem at the key that was given here.
    auto rangeCheck = [&](const char* lo_key, const char* hi_key, double lo, double hi, double limit,
                          const char* limit_text) {
      const char* key = n[hi_key] ? hi_key : n[lo_key] ? lo_key : nullptr;
      const YAML::Node at = key ? n[key] : n;
      const std::string path = key ? sr.childPath(key) : sr.path();
      if (!(lo < hi)) {
        failAt(at, path, src, std::string("expected ") + lo_key + " < " + hi_key + ", got " + fmt::format("{}", lo) +
                                  " >= " + fmt::format("{}", hi) + " rad");
      }
      if (lo < -limit - 1e-12 || hi > limit + 1e-12) {
        const char* bad = hi > limit + 1e-12 ? hi_key : lo_key;
        failAt(n[bad] ? n[bad] : n, n[bad] ? sr.childPath(bad) : sr.path(), src,
               std::string("the servo range must lie within ") + limit_text + " rad, got [" + fmt::format("{}", lo) +
                   ", " + fmt::format("{}", hi) + "]");
      }
    };
    rangeCheck("alpha_min", "alpha_max", p.servo.alpha_min, p.servo.alpha_max, M_PI, "[-pi, pi]");
    rangeCheck("beta_min", "beta_max", p.servo.beta_min, p.servo.beta_max, M_PI / 2, "[-pi/2, pi/2]");
  }
}

void validateVehicle(const VehicleParams& p, const std::string& where) {
  auto fail = [&](const std::string& m) { throw InputError(where + ": vehicle: " + m); };
  if (!(p.mass > 0.0) || !std::isfinite(p.mass)) fail("mass must be > 0 kg");
  const std::string problem = inertiaProblem(p.inertia);
  if (!problem.empty()) fail(problem);
  const RotorParams& r = p.rotor;
  if (!(r.thrust_coefficient > 0 && r.drag_coefficient > 0 && r.inertia > 0 && r.time_constant > 0)) {
    fail("rotor coefficients, inertia and time constant must be > 0");
  }
  if (!(r.speed_min >= 0 && r.speed_min < r.speed_max)) fail("rotor speeds need 0 <= speed_min < speed_max");
  const ServoParams& s = p.servo;
  if (!(s.alpha_min < s.alpha_max) || !(s.beta_min < s.beta_max)) fail("servo angle ranges are not ordered");
  if (s.alpha_min < -M_PI - 1e-12 || s.alpha_max > M_PI + 1e-12) {
    fail("servo alpha range must lie within [-pi, pi] rad");
  }
  if (s.beta_min < -M_PI / 2 - 1e-12 || s.beta_max > M_PI / 2 + 1e-12) {
    fail("servo beta range must lie within [-pi/2, pi/2] rad");
  }
  if (!(s.rate_max > 0 && s.time_constant > 0 && s.natural_frequency > 0 && s.damping > 0)) {
    fail("servo rate limit, time constant, natural frequency and damping must be > 0");
  }
}

}  // namespace morpheus
