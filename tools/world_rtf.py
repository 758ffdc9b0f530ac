#!/usr/bin/env python3
"""World flights' real-time factors side by side with the flip (docs/world.md "Costs").

Runs, interleaved (one run of each per round, --repeat rounds):
  flip                  scenarios/flip.yaml (no world: the reference)
  water_tower           at its shipped log rate
  pipe                  at its shipped log rate
  corkscrew@100Hz       scenarios/corkscrew.yaml with output.log_rate=100
and prints each one's median real-time factor (summary.json, wall clock), its ratio to the flip's
median, the same from CPU time (the process's CPU time, children's rusage, less that of
`morpheus-sim validate` on the same scenario: the start-up and the loading; on a loaded machine the wall clock counts the time
the process waited for a core, the CPU time does not), and the per-tick collision check's exact
clearance queries per tick (summary.json `collision_queries` / integrator ticks). Collision is
checked at every control tick in every run.

  tools/world_rtf.py --repeat 5
  tools/world_rtf.py --bin /tmp/other/build/app/morpheus-sim

Stdlib only. Exit status 1 if a run fails (exit other than 0 or 1, or no summary).
"""

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_BIN = REPO / "build" / "app" / "morpheus-sim"
RUNS = [
    ("flip", "flip.yaml", []),
    ("water_tower", "water_tower.yaml", []),
    ("pipe", "pipe.yaml", []),
    ("corkscrew@100Hz", "corkscrew.yaml", ["output.log_rate=100"]),
]


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(binary, scenario, sets, out_dir, validate=False):
    """The run's summary (None for validate) and the CPU time (s) the process took."""
    cmd = [str(binary)] + (["validate"] if validate else []) + [str(REPO / "scenarios" / scenario)]
    cmd += [] if validate else ["--quiet", "--out", str(out_dir)]
    for s in sets:
        cmd += ["--set", s]
    cpu0 = children_cpu()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    cpu = children_cpu() - cpu0
    if validate:
        if proc.returncode != 0:
            sys.exit(f"validate failed (exit {proc.returncode}): {' '.join(cmd)}\n{proc.stderr}")
        return None, cpu
    summary = Path(out_dir) / "summary.json"
    if proc.returncode not in (0, 1) or not summary.exists():
        sys.exit(f"run failed (exit {proc.returncode}): {' '.join(cmd)}\n{proc.stderr}")
    return json.loads(summary.read_text()), cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(DEFAULT_BIN))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rtf = {name: [] for name, _, _ in RUNS}
    cpu_rtf = {name: [] for name, _, _ in RUNS}
    queries = {}
    with tempfile.TemporaryDirectory(prefix="world_rtf_") as tmp:
        for rnd in range(args.repeat):
            for name, scenario, sets in RUNS:
                s, cpu = run(args.bin, scenario, sets, Path(tmp) / f"{name}_{rnd}")
                _, cpu_start = run(args.bin, scenario, sets, None, validate=True)
                rtf[name].append(s["real_time_factor"])
                cpu_rtf[name].append(s["simulated_time"] / max(cpu - cpu_start, 1e-9))
                ticks = s["integrator"]["ticks"]
                if "collision_queries" in s and ticks:
                    queries[name] = s["collision_queries"] / ticks
    flip = statistics.median(rtf["flip"])
    cpu_flip = statistics.median(cpu_rtf["flip"])
    print(f"{'run':18s} {'RTF median':>11s} {'[min-max]':>19s} {'/ flip':>7s} {'CPU RTF':>9s} {'/ flip':>7s} "
          f"{'queries/tick':>13s}")
    for name, _, _ in RUNS:
        v = rtf[name]
        med = statistics.median(v)
        cmed = statistics.median(cpu_rtf[name])
        q = f"{queries[name]:.4f}" if name in queries else "-"
        print(f"{name:18s} {med:11.1f} [{min(v):8.1f}-{max(v):8.1f}] {med / flip:7.3f} {cmed:9.1f} "
              f"{cmed / cpu_flip:7.3f} {q:>13s}")


if __name__ == "__main__":
    main()
