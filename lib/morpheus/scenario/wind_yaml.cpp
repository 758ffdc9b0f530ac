#include "morpheus/scenario/wind_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace morpheus {

namespace {

KeySpec defaultText(KeySpec k, const char* text) {
  k.default_text = text;
  return k;
}

constexpr double kMinAltitude = 3.048;    // m, 10 ft: the low-altitude forms' lower end
constexpr double kMaxAltitude = 304.8;    // m, 1000 ft: their upper end

void readTurbulence(MapReader& r, Scenario& s) {
  const YamlSource& src = r.source();
  TurbulenceConfig& t = s.wind.turbulence;
  t.enabled = true;
  if (YAML::Node n = r.get("model")) readChoice(n, r.childPath("model"), src, {"dryden"});
  t.altitude = NAN;  // resolveWind: the default
  r.ranged("altitude", t.altitude, scenarioKey("environment.wind.turbulence.altitude"));
  t.scale_length.setConstant(NAN);
  r.ranged("scale_lengths", t.scale_length, scenarioKey("environment.wind.turbulence.scale_lengths"));
  r.ranged("min_airspeed", t.min_airspeed, scenarioKey("environment.wind.turbulence.min_airspeed"));
  const YAML::Node level = r.get("intensity"), w20 = r.get("w20"), sigma = r.get("sigma");
  if (int(bool(level)) + int(bool(w20)) + int(bool(sigma)) != 1) {
    failAt(r.node(), r.path(), src,
           "expected exactly one of `intensity: light|moderate|severe`, `w20: m/s` (the wind speed at 20 ft) or "
           "`sigma: [u, v, w]` (m/s)");
  }
  if (level) {
    t.intensity = readChoice(level, r.childPath("intensity"), src, {"light", "moderate", "severe"});
    t.w20 = intensityW20(t.intensity);
  } else if (w20) {
    t.intensity = "w20";
    t.w20 = readInRange(w20, r.childPath("w20"), src, scenarioKey("environment.wind.turbulence.w20"));
  } else {
    t.intensity = "sigma";
    t.sigma = readVectorInRange(sigma, r.childPath("sigma"), src, 3, scenarioKey("environment.wind.turbulence.sigma"));
  }
  r.finish();
}

void readGust(MapReader& r, std::vector<Gust>& gusts) {
  const YamlSource& src = r.source();
  Gust g;
  g.t0 = readInRange(r.require("t"), r.childPath("t"), src, scenarioKey("environment.wind.gusts.t"));
  g.amplitude_W = readVectorInRange(r.require("amplitude"), r.childPath("amplitude"), src, 3,
                                    scenarioKey("environment.wind.gusts.amplitude"));
  const YAML::Node d = r.get("duration"), l = r.get("length");
  if (bool(d) == bool(l)) {
    failAt(r.node(), r.path(), src, "expected one of `duration` (s, start to end) or `length` (m, start to peak)");
  }
  if (d) g.duration = readInRange(d, r.childPath("duration"), src, scenarioKey("environment.wind.gusts.duration"));
  if (l) g.length = readInRange(l, r.childPath("length"), src, scenarioKey("environment.wind.gusts.length"));
  r.finish();
  gusts.push_back(g);
}

}  // namespace

void readWind(MapReader& env, Scenario& s) {
  YAML::Node n = env.get("wind");
  if (!n) return;
  const YamlSource& src = env.source();
  MapReader r(n, env.childPath("wind"), src);
  s.wind.enabled = true;
  s.wind.where = locate(n, r.path(), src);
  r.ranged("mean", s.wind.mean_W, scenarioKey("environment.wind.mean"));
  if (YAML::Node t = r.get("turbulence")) {
    MapReader tr(t, r.childPath("turbulence"), src);
    readTurbulence(tr, s);
  }
  if (YAML::Node g = r.get("gusts")) {
    const std::string path = r.childPath("gusts");
    if (!g.IsSequence()) failAt(g, path, src, "expected a sequence of gusts {t, amplitude, duration | length}");
    for (std::size_t i = 0; i < g.size(); ++i) {
      MapReader gr(g[i], path + "[" + std::to_string(i) + "]", src);
      readGust(gr, s.wind.gusts);
    }
  }
  r.finish();
}

void resolveWind(Scenario& s) {
  WindConfig& w = s.wind;
  if (!w.enabled) return;
  if (!s.vehicle.drag.active()) {
    throw InputError(w.where + ": environment.wind: the wind acts on the vehicle through its body drag, and the "
                               "vehicle has none; set the vehicle's `drag: {linear, quadratic}` (docs/wind.md gives an "
                               "estimate for the MorphEUS body)");
  }
  TurbulenceConfig& t = w.turbulence;
  // The airspeed at the start (the vehicle at rest in the mean wind), for the gusts' lengths.
  const double V0 = std::max((s.initial.v_W - w.mean_W).norm(), t.min_airspeed);
  for (Gust& g : w.gusts) {
    if (g.length > 0.0) g.duration = 2.0 * g.length / V0;
  }
  if (!t.enabled) return;
  if (std::isnan(t.altitude)) t.altitude = std::clamp(s.initial.p_W.z(), kMinAltitude, kMaxAltitude);
  if (t.intensity != "sigma") t.sigma = drydenSigmas(t.altitude, t.w20);
  if (std::isnan(t.scale_length[0])) t.scale_length = drydenScaleLengths(t.altitude);
}

std::vector<KeySpec> windKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const TurbulenceConfig d;
  return {
      plain(K::kMap, "environment.wind", "map", "none (still air)",
            "mean wind, turbulence and gusts (README \"Wind\", docs/wind.md); needs a vehicle `drag`. CSV `wind_x "
            "wind_y wind_z`"),
      vector("environment.wind.mean", "[3] numbers", -100.0, 100.0, "m/s", "[0, 0, 0]", "mean wind in W"),
      plain(K::kMap, "environment.wind.turbulence", "map", "none",
            "Dryden turbulence, MIL-F-8785C low-altitude forms, seeded by `seed`; u along the horizontal mean wind, "
            "w up; one of `intensity`, `w20`, `sigma`"),
      plain(K::kChoice, "environment.wind.turbulence.model", "`dryden`", "dryden", "the spectral form"),
      plain(K::kChoice, "environment.wind.turbulence.intensity", "`light`, `moderate` or `severe`", "",
            "w20 = 15, 30 or 45 kt (7.72, 15.43, 23.15 m/s)"),
      defaultText(openBelow(number("environment.wind.turbulence.w20", 0.0, 100.0, "m/s", 0.0,
                       "wind speed at 20 ft (6.1 m): sigma_w = 0.1 w20, sigma_u = sigma_v = sigma_w / (0.177 + "
                       "0.000823 h)^0.4 (h in ft)")), ""),
      vector("environment.wind.turbulence.sigma", "[3] numbers", 0.0, 100.0, "m/s", "",
             "explicit sigma_u, sigma_v, sigma_w instead"),
      defaultText(number("environment.wind.turbulence.altitude", kMinAltitude, kMaxAltitude, "m", 0.0,
             "h of the formulas (10 to 1000 ft); default: the initial height, within that range (summary.json "
             "records the value used)"), "the initial height"),
      openBelow(vector("environment.wind.turbulence.scale_lengths", "[3] numbers", 0.0, 1e5, "m", "",
                       "L_u, L_v, L_w; default L_u = L_v = h / (0.177 + 0.000823 h)^1.2, L_w = h")),
      openBelow(number("environment.wind.turbulence.min_airspeed", 0.0, 100.0, "m/s", d.min_airspeed,
                       "floor of the airspeed V = |v_W - mean| that carries the frozen field past the vehicle "
                       "(docs/wind.md, hover in calm air)")),
      plain(K::kList, "environment.wind.gusts", "list of maps", "[]",
            "1-cosine gusts g = amplitude / 2 (1 - cos(2 pi (t - t0) / duration)), added to the wind"),
      defaultText(number("environment.wind.gusts.t", 0.0, 1e9, "s", 0.0, "start t0"), "required"),
      vector("environment.wind.gusts.amplitude", "[3] numbers", -100.0, 100.0, "m/s", "required",
             "the peak, in W, at t0 + duration / 2"),
      openBelow(number("environment.wind.gusts.duration", 0.0, 1e6, "s", 1.0, "start to end; or `length`")),
      defaultText(openBelow(number("environment.wind.gusts.length", 0.0, 1e6, "m", 0.0,
                       "d_m, start to peak in the air: duration = 2 d_m / V, V the airspeed at the start")), ""),
  };
}

}  // namespace morpheus
