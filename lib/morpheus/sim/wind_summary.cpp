#include "morpheus/sim/wind_summary.hpp"

#include "morpheus/sim/simulation.hpp"

namespace morpheus {

void Simulation::updateWind() {
  if (wind_) wind_W_ = wind_->step(k_, time(), dt_, x_.segment<3>(idx::kV));
}

namespace {
nlohmann::json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

void addWindJson(const Scenario& s, nlohmann::json& j) {
  const WindConfig& w = s.wind;
  if (!w.enabled) return;
  nlohmann::json out = {{"mean", vec3(w.mean_W)}};
  const TurbulenceConfig& t = w.turbulence;
  if (t.enabled) {
    const Eigen::Matrix3d R = turbulenceFrame(w.mean_W);
    out["turbulence"] = {{"model", "dryden"},
                         {"form", "MIL-F-8785C / MIL-HDBK-1797 low altitude"},
                         {"intensity", t.intensity},
                         {"w20", t.w20},
                         {"altitude", t.altitude},
                         {"sigma", vec3(t.sigma)},
                         {"scale_lengths", vec3(t.scale_length)},
                         {"min_airspeed", t.min_airspeed},
                         {"frame_x_W", vec3(R.col(0))},
                         {"frame_y_W", vec3(R.col(1))},
                         {"seed", s.seed}};
  } else {
    out["turbulence"] = nullptr;
  }
  nlohmann::json gusts = nlohmann::json::array();
  for (const Gust& g : w.gusts) {
    nlohmann::json e = {{"t", g.t0}, {"amplitude", vec3(g.amplitude_W)}, {"duration", g.duration}};
    if (g.length > 0.0) e["length"] = g.length;
    gusts.push_back(e);
  }
  out["gusts"] = gusts;
  const DragParams& d = s.vehicle.drag;
  out["drag"] = {{"linear", vec3(d.linear_B)}, {"quadratic", vec3(d.quadratic_B)},
                 {"centre_of_pressure", vec3(d.p_BCp)}};
  j["wind"] = out;
}

}  // namespace morpheus
