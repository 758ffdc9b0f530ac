#include "morpheus/control/envelope_report.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "morpheus/io/output.hpp"

namespace morpheus {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json statsJson(const EnvelopeStats& s) {
  return {{"min", s.min}, {"max", s.max}, {"min_over_max", s.ratio}, {"argmin", vec(s.argmin)}, {"argmax", vec(s.argmax)}};
}

json partJson(const EnvelopeStats& pinv, const EnvelopeStats& opt, double gain, const Eigen::Vector3d& gain_dir,
              const char* unit) {
  return {{"unit", unit},
          {"pinv", statsJson(pinv)},
          {"optimal", statsJson(opt)},
          {"largest_gain", {{"value", gain}, {"direction", vec(gain_dir)}}}};
}

}  // namespace

void writeEnvelopeCsv(const std::string& path, const Envelope& env) {
  CsvWriter csv(path, {"dx", "dy", "dz", "force_pinv", "force_opt", "force_dual", "torque_pinv", "torque_opt",
                       "torque_dual"});
  for (std::size_t k = 0; k < env.force.size(); ++k) {
    const EnvelopeRow& f = env.force[k];
    const EnvelopeRow& t = env.torque[k];
    const double row[9] = {f.d.x(), f.d.y(), f.d.z(), f.pinv, f.opt.s, f.opt.upper, t.pinv, t.opt.s, t.opt.upper};
    csv.row(row);
  }
  csv.finish();
}

CertificateStats certificateStats(const Envelope& env, const EnvelopeProblem& p) {
  CertificateStats c;
  c.max_gap_rel = env.max_gap_rel;
  const Eigen::Matrix<double, 12, 6> N = pseudoInverse(p.M);
  for (int part = 0; part < 2; ++part) {
    for (const EnvelopeRow& r : part == 0 ? env.force : env.torque) {
      c.max_residual = std::max(c.max_residual, r.opt.residual);
      c.max_load = std::max(c.max_load, r.opt.max_load);
      c.newton_steps += r.opt.newton_steps;
      Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
      w.segment<3>(3 * part) = r.d;
      Eigen::Matrix<double, 12, 1> t;
      pinvScale(p, N, w, &t);
      for (int i = 0; i < 4; ++i) {
        if (p.t_max[i] > 0.0) c.max_pinv_load = std::max(c.max_pinv_load, t.segment<3>(3 * i).norm() / p.t_max[i]);
      }
    }
  }
  return c;
}

std::string envelopeJson(const Envelope& env, const EnvelopeProblem& p, const EnvelopeMeta& meta) {
  json faults = json::array();
  for (const EnvelopeFault& f : meta.faults) faults.push_back(faultText(f));
  json arms = json::array();
  for (int i = 0; i < 4; ++i) arms.push_back(vec(meta.arm_positions.col(i)));
  const CertificateStats c = certificateStats(env, p);
  json j = {
      {"format", "morpheus-envelope"},
      {"version", 1},
      {"software_version", MORPHEUS_VERSION},
      {"input", meta.input},
      {"input_kind", meta.kind},
      {"name", meta.name},
      {"vehicle", {{"name", meta.vehicle_name}, {"arm_positions", arms},
                   {"arm_max_thrust", json::array({p.t_max[0], p.t_max[1], p.t_max[2], p.t_max[3]})}}},
      {"faults", faults},
      {"rank", env.rank},
      {"directions", env.force.size()},
      {"lattice", "fibonacci"},
      {"force", partJson(env.force_pinv, env.force_opt, env.force_gain, env.force_gain_dir, "N")},
      {"torque", partJson(env.torque_pinv, env.torque_opt, env.torque_gain, env.torque_gain_dir, "N m")},
      {"certificate",
       {{"max_gap_rel", c.max_gap_rel}, {"all_converged", env.all_converged}, {"max_equality_residual", c.max_residual},
        {"max_arm_load", c.max_load}, {"max_pinv_arm_load", c.max_pinv_load}, {"newton_steps", c.newton_steps}}},
      {"wall_time", meta.wall_time},
  };
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string envelopeTable(const Envelope& env, const EnvelopeMeta& meta) {
  std::string faults;
  for (const EnvelopeFault& f : meta.faults) faults += (faults.empty() ? "" : ", ") + faultText(f);
  std::string out = fmt::format("envelope of {} ({} {}), faults: {}; rank {}, {} directions\n", meta.name, meta.kind,
                                meta.input, faults.empty() ? "none" : faults, env.rank, env.force.size());
  out += fmt::format("  {:<22} {:>10} {:>10} {:>9}\n", "", "min", "max", "min/max");
  const auto line = [&](const char* what, const EnvelopeStats& s) {
    out += fmt::format("  {:<22} {:>10.4f} {:>10.4f} {:>9.4f}\n", what, s.min, s.max, s.ratio);
  };
  line("force, pinv (N)", env.force_pinv);
  line("force, optimal (N)", env.force_opt);
  line("torque, pinv (N m)", env.torque_pinv);
  line("torque, optimal (N m)", env.torque_opt);
  const Eigen::Vector3d& fd = env.force_gain_dir;
  const Eigen::Vector3d& td = env.torque_gain_dir;
  out += fmt::format("  largest gain optimal/pinv - 1 (0: none): force {:.2f} % at [{:.3f}, {:.3f}, {:.3f}], torque {:.2f} % at "
                     "[{:.3f}, {:.3f}, {:.3f}]\n",
                     100.0 * env.force_gain, fd.x(), fd.y(), fd.z(), 100.0 * env.torque_gain, td.x(), td.y(), td.z());
  out += fmt::format("  certificate: largest relative gap (dual - primal) {:.2g}, {}\n", env.max_gap_rel,
                     env.all_converged ? "every direction converged" : "NOT every direction converged");
  return out;
}

}  // namespace morpheus
