#!/usr/bin/env python3
"""Logging cost, memory growth and multi-process scaling of morpheus-sim runs.

  tools/perf_goals.py                      # all three, default binary and scenarios
  tools/perf_goals.py --only logging --repeat 5
  tools/perf_goals.py --bin /tmp/other/build/app/morpheus-sim

logging   For each integrator (cvode_adams, rk4 with 1 step per tick): wall time of a 60 s
          pose_steps flight with the CSV at 100 Hz formatted inline (output.writer_thread=false),
          on the writer thread (true) and without a CSV (output.csv=false), best of --repeat with
          the three interleaved, and the differences in percent.
memory    Peak resident memory (ru_maxrss of the child) of a 60 s and a 3600 s hover: streaming
          output keeps it independent of the duration.
scaling   Throughput of N simultaneous 300 s runs (N = number of CPUs, one process each) against
          one run alone: N * t_alone / t_together (N is ideal), t the run loop's wall time; with
          the default configuration (a writer thread when there are 2+ CPUs: a run alone then
          uses part of a second core, which caps this ratio below N) and with the CSV inline.

Wall times are those morpheus-sim reports in summary.json (the run loop, not the start-up), and
memory from os.wait4. Stdlib only. Exit status 1 if a run fails.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_BIN = REPO / "build" / "app" / "morpheus-sim"


def start(binary, scenario, sets, out_dir):
    cmd = [str(binary), str(scenario), "--quiet", "--out", str(out_dir)]
    for s in sets:
        cmd += ["--set", s]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def finish(proc, out_dir):
    """Wait for a run; return (summary, peak RSS in MB)."""
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode() if proc.stderr else ""
    if proc.returncode not in (0, 1):
        sys.exit(f"run failed (exit {proc.returncode}): {' '.join(proc.args)}\n{err}")
    with open(Path(out_dir) / "summary.json") as f:
        summary = json.load(f)
    return summary, usage.ru_maxrss / 1024.0


def run(binary, scenario, sets):
    with tempfile.TemporaryDirectory() as d:
        return finish(start(binary, scenario, sets, d), d)


def logging_cost(binary, repeat):
    scenario = REPO / "scenarios" / "pose_steps.yaml"
    print("logging: pose_steps.yaml, 60 s, CSV at 100 Hz vs no CSV (wall time of the run loop, best of %d, "
          "configurations interleaved)" % repeat)
    configs = (("inline", ["output.writer_thread=false"]), ("thread", ["output.writer_thread=true"]),
               ("none", ["output.csv=false"]))
    for label, sets in (("cvode_adams", []), ("rk4 1/tick", ["integrator.method=rk4", "integrator.substeps=1"])):
        base = ["duration=60"] + sets
        best = {name: float("inf") for name, _ in configs}
        for _ in range(repeat):
            for name, extra in configs:
                best[name] = min(best[name], run(binary, scenario, base + extra)[0]["wall_time"])
        without = best["none"]
        print(f"  {label:12s} CSV inline {best['inline']:.3f} s (+{100.0 * (best['inline'] / without - 1):.1f} %), "
              f"on the writer thread {best['thread']:.3f} s (+{100.0 * (best['thread'] / without - 1):.1f} %), "
              f"without {without:.3f} s")


def memory(binary):
    scenario = REPO / "scenarios" / "hover.yaml"
    print("memory: hover.yaml, peak RSS")
    for duration in (60, 3600):
        summary, rss = run(binary, scenario, [f"duration={duration}"])
        print(f"  {duration:5d} s flight: {rss:.1f} MB (csv rows {summary['csv_rows']})")


def scaling(binary, repeat):
    scenario = REPO / "scenarios" / "pose_steps.yaml"
    n = os.cpu_count() or 1
    for label, extra in (("default (writer_thread auto)", []), ("CSV inline", ["output.writer_thread=false"])):
        sets = ["duration=300"] + extra
        alone = min(run(binary, scenario, sets)[0]["wall_time"] for _ in range(repeat))
        best_together = float("inf")
        for _ in range(repeat):
            dirs = [tempfile.TemporaryDirectory() for _ in range(n)]
            procs = [start(binary, scenario, sets, d.name) for d in dirs]
            together = max(finish(p, d.name)[0]["wall_time"] for p, d in zip(procs, dirs))
            for d in dirs:
                d.cleanup()
            best_together = min(best_together, together)
        print(f"scaling, {label}: {n} runs of pose_steps.yaml (300 s) at once: throughput x{n * alone / best_together:.2f} "
              f"of one run alone (ideal x{n}; run-loop wall times, best of {repeat}: one alone {alone:.3f} s, "
              f"{n} together {best_together:.3f} s)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(DEFAULT_BIN))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", choices=["logging", "memory", "scaling"])
    args = ap.parse_args()
    if not Path(args.bin).exists():
        sys.exit(f"{args.bin}: not found (build first: bash tools/setup.sh)")
    if args.only in (None, "logging"):
        logging_cost(args.bin, args.repeat)
    if args.only in (None, "memory"):
        memory(args.bin)
    if args.only in (None, "scaling"):
        scaling(args.bin, args.repeat)


if __name__ == "__main__":
    main()
