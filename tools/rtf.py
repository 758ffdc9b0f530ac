#!/usr/bin/env python3
"""Real-time factor, integrator work and accuracy of each integration method, per scenario.

For every scenario, runs morpheus-sim with
  cvode_adams            (the default method)
  cvode_bdf
  arkode_erk
  rk4, substeps=1        (one RK4 step per 1 ms tick)
  rk4, substeps=100      (the reference: 10 us steps at 1 kHz control)
all with --quiet and --out in a temporary directory, reads summary.json (real_time_factor,
integrator.rhs_evals_per_tick) and trajectory.csv (px, py, pz at every logged row), and prints a
table: scenario, method, real-time factor, RHS evaluations per tick, and the largest position
error |p - p_ref| (m) against the reference over the logged rows. With --repeat N every method
runs N times, interleaved (one run of each per round), and the table shows the median [min-max].

  tools/rtf.py                                  # hover, flip, pose_steps
  tools/rtf.py scenarios/flip.yaml --duration 3 --repeat 5
  tools/rtf.py --bin /tmp/other/build/app/morpheus-sim

A run whose expectations fail (exit 1) still counts (its status column says so: --duration
changes what a scenario can meet). Any other failure (exit 2 or 3, missing output, a crash) is
reported and makes the script exit with status 1 after the table. Stdlib only.
"""

import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_BIN = REPO / "build" / "app" / "morpheus-sim"
DEFAULT_SCENARIOS = [REPO / "scenarios" / n for n in ("hover.yaml", "flip.yaml", "pose_steps.yaml")]

REFERENCE = ("rk4 substeps=100 (ref)", ["integrator.method=rk4", "integrator.substeps=100"])
METHODS = [
    ("cvode_adams", ["integrator.method=cvode_adams"]),
    ("cvode_bdf", ["integrator.method=cvode_bdf"]),
    ("arkode_erk", ["integrator.method=arkode_erk"]),
    ("rk4 substeps=1", ["integrator.method=rk4", "integrator.substeps=1"]),
]


class RunFailed(Exception):
    pass


def run_once(binary, scenario, sets, out_dir):
    """Run the simulator once; return (summary dict, exit code). Raises RunFailed."""
    cmd = [str(binary), str(scenario), "--quiet", "--out", str(out_dir)]
    for s in sets:
        cmd += ["--set", s]
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as e:
        raise RunFailed(f"cannot run {binary}: {e}") from e
    if proc.returncode not in (0, 1):
        msg = (proc.stderr or proc.stdout).strip()
        raise RunFailed(f"exit {proc.returncode}: {' '.join(cmd)}\n{msg}")
    summary_path = Path(out_dir) / "summary.json"
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        raise RunFailed(f"{summary_path}: {e} (command: {' '.join(cmd)})") from e
    if summary.get("status") == "failed":
        raise RunFailed(f"status failed: {summary.get('failure')} (command: {' '.join(cmd)})")
    return summary, proc.returncode


def read_positions(path):
    """[(t, px, py, pz)] of every logged row."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        try:
            it, ix, iy, iz = (header.index(c) for c in ("t", "px", "py", "pz"))
        except ValueError as e:
            raise RunFailed(f"{path}: missing column ({e})") from e
        return [(float(r[it]), float(r[ix]), float(r[iy]), float(r[iz])) for r in reader if r]


def max_position_error(rows, ref):
    if len(rows) != len(ref):
        raise RunFailed(f"{len(rows)} logged rows vs {len(ref)} in the reference")
    worst = 0.0
    for a, b in zip(rows, ref):
        if abs(a[0] - b[0]) > 1e-9 * max(1.0, abs(b[0])):
            raise RunFailed(f"logged times differ from the reference: t = {a[0]} vs {b[0]}")
        worst = max(worst, math.sqrt((a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2 + (a[3] - b[3]) ** 2))
    return worst


def measure_all(binary, scenario, configs, repeat, work_dir, tag):
    """Run every (label, sets) of configs `repeat` times, interleaved (one run of each per round,
    so that a host whose speed drifts hits all alike). Returns {label: dict(rtf median/min/max,
    rhs per tick, positions, status)} or {label: RunFailed} for a configuration that failed."""
    rtfs = {label: [] for label, _ in configs}
    last = {}
    failed = {}
    for k in range(repeat):
        for ci, (label, sets) in enumerate(configs):
            if label in failed:
                continue
            out = Path(work_dir) / f"{tag}-{ci}-{k}"
            out.mkdir(parents=True, exist_ok=True)
            try:
                summary, code = run_once(binary, scenario, sets, out)
            except RunFailed as e:
                failed[label] = e
                continue
            rtfs[label].append(float(summary["real_time_factor"]))
            last[label] = (summary, code, out)
    result = {}
    for label, _ in configs:
        if label in failed:
            result[label] = failed[label]
            continue
        summary, code, out = last[label]
        csv_path = out / "trajectory.csv"
        if not csv_path.is_file():
            result[label] = RunFailed(f"{csv_path} missing (output.csv false?)")
            continue
        result[label] = {
            "rtf": statistics.median(rtfs[label]),
            "rtf_min": min(rtfs[label]),
            "rtf_max": max(rtfs[label]),
            "rhs": float(summary["integrator"]["rhs_evals_per_tick"]),
            "positions": read_positions(csv_path),
            "status": "ok" if code == 0 else "expect failed",
        }
    return result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenarios", nargs="*", type=Path, help="scenario files (default: hover, flip, pose_steps)")
    ap.add_argument("--bin", type=Path, default=DEFAULT_BIN, help=f"morpheus-sim binary (default {DEFAULT_BIN})")
    ap.add_argument("--duration", type=float, help="override the duration, s (--set duration=...)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per method, interleaved across methods; the table shows the median RTF [min-max]")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="PATH=VALUE",
                    help="extra --set override passed to every run (repeatable)")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")
    if not os.access(args.bin, os.X_OK):
        ap.error(f"{args.bin} is not an executable (build first, or pass --bin)")
    scenarios = args.scenarios or DEFAULT_SCENARIOS
    common = list(args.sets)
    if args.duration is not None:
        common.append(f"duration={args.duration!r}")

    rows = []  # (scenario, method, rtf text, rhs text, err text, status)
    failures = []
    with tempfile.TemporaryDirectory(prefix="morpheus-rtf-") as work:
        for si, scenario in enumerate(scenarios):
            name = scenario.stem
            configs = [(REFERENCE[0], common + REFERENCE[1])] + [(m, common + sets) for m, sets in METHODS]
            results = measure_all(args.bin, scenario, configs, args.repeat, work, str(si))
            ref = results[REFERENCE[0]]
            if isinstance(ref, RunFailed):
                failures.append(f"{scenario} [{REFERENCE[0]}]: {ref}")
                ref = None
            for method, _ in METHODS:
                r = results[method]
                try:
                    if isinstance(r, RunFailed):
                        raise r
                    err = f"{max_position_error(r['positions'], ref['positions']):.3e}" if ref else "-"
                    rows.append((name, method, fmt_rtf(r, args.repeat), f"{r['rhs']:.2f}", err, r["status"]))
                except RunFailed as e:
                    failures.append(f"{scenario} [{method}]: {e}")
                    rows.append((name, method, "-", "-", "-", "FAILED"))
            if ref:
                rows.append((name, REFERENCE[0], fmt_rtf(ref, args.repeat), f"{ref['rhs']:.2f}", "0 (ref)",
                             ref["status"]))
            else:
                rows.append((name, REFERENCE[0], "-", "-", "-", "FAILED"))

    header = ("scenario", "method", "real-time factor" + (f" (median of {args.repeat})" if args.repeat > 1 else ""),
              "RHS evals/tick", "max |p - p_ref| (m)", "status")
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    line = lambda cells: "  ".join(str(c).ljust(w) if i < 2 or i == 5 else str(c).rjust(w)
                                   for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
    print(line(header))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print(line(r))
    if failures:
        print(f"\n{len(failures)} run(s) failed:", file=sys.stderr)
        for f in failures:
            print("  " + f.replace("\n", "\n    "), file=sys.stderr)
        return 1
    return 0


def fmt_rtf(r, repeat):
    s = f"{r['rtf']:.1f}x"
    if repeat > 1:
        s += f" [{r['rtf_min']:.1f}-{r['rtf_max']:.1f}]"
    return s


if __name__ == "__main__":
    sys.exit(main())
