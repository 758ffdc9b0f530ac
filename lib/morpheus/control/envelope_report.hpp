// The `envelope` command's outputs (README "Envelopes"): envelope.csv, one row per direction,
// and envelope.json, the summary; and the table it prints.
#pragma once

#include <string>
#include <vector>

#include "morpheus/control/envelope.hpp"

namespace morpheus {

struct EnvelopeMeta {
  std::string input;       // the file given
  std::string kind;        // "scenario" or "vehicle"
  std::string name;
  std::string vehicle_name;
  std::vector<EnvelopeFault> faults;
  Eigen::Matrix<double, 3, 4> arm_positions = Eigen::Matrix<double, 3, 4>::Zero();  // m, column i = p_BAi
  double wall_time = 0.0;  // s
};

// The files written, and their .partial forms while being written.
inline constexpr const char* kEnvelopeFiles[] = {"envelope.csv", "envelope.json"};

// CSV columns: dx dy dz (unit direction, body frame), force_pinv force_opt force_dual (N: the
// pseudo-inverse scale, the optimal scale's feasible lower bound and its dual upper bound),
// torque_pinv torque_opt torque_dual (N m, the same at zero force).
void writeEnvelopeCsv(const std::string& path, const Envelope& env);
std::string envelopeJson(const Envelope& env, const EnvelopeProblem& p, const EnvelopeMeta& meta);
// Min, max and min/max of each envelope, the largest gains and the certificate.
std::string envelopeTable(const Envelope& env, const EnvelopeMeta& meta);

// Worst certificate figures over all directions of both envelopes.
struct CertificateStats {
  double max_gap_rel = 0.0, max_residual = 0.0, max_load = 0.0, max_pinv_load = 0.0;
  long newton_steps = 0;
};
CertificateStats certificateStats(const Envelope& env, const EnvelopeProblem& p);

}  // namespace morpheus
