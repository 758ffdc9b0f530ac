// What a batch reports beyond its summary files (docs/batch.md): the result lines, JUnit XML,
// and the comparison with a baseline.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "morpheus/batch/batch_io.hpp"

namespace morpheus {

// One line per run: label, outcome, the key metrics (those the scenario's expectations name),
// wall time.
std::string runLine(const BatchRun& r);
// The totals line and the pass rate with its Wilson 95 % interval.
std::string totalsText(const BatchSummary& b, double wall_time);

// JUnit XML: a <testsuite> per scenario (in order of first run), a <testcase> per run, with a
// <failure> per failed expectation (metric, value, bound) or for a collision, an <error> for a run
// that failed numerically, crashed or could not start, <skipped> for a run never started.
std::string junitXml(const BatchSummary& b);
// Text fit for XML character data and attribute values (escaped; characters XML 1.0 forbids
// replaced by U+FFFD).
std::string xmlEscape(const std::string& s);

// ---- Baselines --------------------------------------------------------------------------
struct Tolerance {
  double abs = 1e-9, rel = 1e-4;  // a metric drifts when |new - old| > abs + rel |old|
};
struct Baseline {
  Tolerance default_tolerance;
  std::map<std::string, Tolerance> metric_tolerance;  // per metric name
  struct Run {
    std::string label, status;
    int exit_code = 0;
    std::vector<std::string> sets;
    std::map<std::string, double> metrics;
  };
  std::map<std::string, Run> runs;  // by label
};
std::string baselineJson(const BatchSummary& b, const Baseline& tolerances_from);
Baseline readBaseline(const std::string& path);  // InputError on a malformed file
// "METRIC=ABS,REL" (the --tolerance option); InputError otherwise.
std::pair<std::string, Tolerance> parseTolerance(const std::string& arg);

struct Drift {
  std::string run, metric;  // metric: a metric, or "status", "parameters", "run" (missing / new)
  std::string old_value, new_value, tolerance;
  std::string text() const;
};
struct BaselineComparison {
  std::vector<Drift> drifts;
  std::vector<std::string> notes;  // metrics new since the baseline (not drift)
  std::set<long> as_baseline;      // runs that fail exactly as the baseline records (not regressions)
};
// Compare this batch's runs with the baseline. `all_labels`: every run of the whole batch (a
// baseline run missing from it is reported; runs of other shards are not). Tolerances: the
// command line's over the baseline file's per-metric over its default.
BaselineComparison compareBaseline(const Baseline& base, const std::vector<BatchRun>& runs,
                                   const std::vector<std::string>& all_labels,
                                   const std::map<std::string, Tolerance>& overrides);

}  // namespace morpheus
