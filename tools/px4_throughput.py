#!/usr/bin/env python3
"""Ticks per second through the PX4 link against the same flight in process (docs/px4.md).

    tools/px4_throughput.py [--sim build/app/morpheus-sim] [--autopilot build/tests/px4_test_autopilot]
                            [--scenario scenarios/hover.yaml] [--duration 10] [--repeat 3]

Runs the scenario (ideal actuators, no CSV) `--repeat` times each way and prints the best wall
time of each: `morpheus-sim SCENARIO` (the built-in controller) and `morpheus-sim px4 SCENARIO
--port 0` flown by tests/link/px4_test_autopilot (the same controller in another process, one
HIL_STATE_QUATERNION and one HIL_ACTUATOR_CONTROLS per tick over TCP on 127.0.0.1, lockstep), and
their ratio. The wall times are summary.json's (the run loop, without process start). A
measurement, not a test: the figure depends on the machine and its load.
"""
import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run_in_process(sim, scenario, sets, out):
    subprocess.run([sim, scenario, "--quiet", "--out", out] + [a for s in sets for a in ("--set", s)], check=True)
    return json.loads((pathlib.Path(out) / "summary.json").read_text())


def run_link(sim, autopilot, scenario, sets, out):
    cmd = [sim, "px4", scenario, "--port", "0", "--quiet", "--out", out] + [a for s in sets for a in ("--set", s)]
    server = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    line = server.stderr.readline()
    m = re.search(r"listening on [0-9.]+:([0-9]+)", line)
    if not m:
        server.kill()
        sys.exit(f"px4_throughput: no listening line from morpheus-sim px4: {line!r}")
    peer = subprocess.run([autopilot, m.group(1), scenario] + sets, capture_output=True, text=True)
    rest = server.stderr.read()
    if server.wait() != 0 or peer.returncode != 0:
        sys.exit(f"px4_throughput: the link run failed: {rest} {peer.stderr}")
    return json.loads((pathlib.Path(out) / "summary.json").read_text())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", default=str(ROOT / "build/app/morpheus-sim"))
    ap.add_argument("--autopilot", default=str(ROOT / "build/tests/px4_test_autopilot"))
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/hover.yaml"))
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    sets = [f"duration={a.duration}", "actuators.ideal=true", "output.csv=false", "expect={}"]
    with tempfile.TemporaryDirectory(prefix="px4_throughput_") as tmp:
        best_in, best_link, ticks = float("inf"), float("inf"), 0
        for i in range(a.repeat):
            s = run_in_process(a.sim, a.scenario, sets, f"{tmp}/in{i}")
            best_in = min(best_in, s["wall_time"])
            s = run_link(a.sim, a.autopilot, a.scenario, sets, f"{tmp}/link{i}")
            best_link = min(best_link, s["wall_time"])
            ticks = s["link"]["received"]["HIL_ACTUATOR_CONTROLS"]
    print(f"ticks per run: {ticks}")
    print(f"in process:   {ticks / best_in:10.0f} ticks/s ({best_in:.3f} s wall)")
    print(f"through link: {ticks / best_link:10.0f} ticks/s ({best_link:.3f} s wall)")
    print(f"ratio link / in process: {best_in / best_link:.3f}")


if __name__ == "__main__":
    main()
