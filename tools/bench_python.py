#!/usr/bin/python3
"""What stepping from Python costs (docs/python.md, "Speed"). Prints numbers; asserts nothing.

    PYTHONPATH=build/python tools/bench_python.py [--repeat 3] [--duration 60]

1. The C++ tick: morpheus_sim.run() of hover.yaml (the CLI's loop, in memory), wall time per tick.
2. A Python step() with our own controller (no command from Python): the call's overhead over 1.
3. A Python step(wrench=...) from a constant wrench (argument conversion + allocator path).
4. The state read (sim.state, ten numpy arrays) + sim.desired() per tick.
5. A whole closed loop in Python: the numpy port of our controller (tools/examples/
   geometric_controller.py) -> step(wrench=...), flying hover.yaml for --duration s (60 by
   default) at its 1 kHz control rate: wall time and real-time factor.
Each figure is the median over --repeat runs (min-max in brackets).
"""
import argparse
import os
import statistics
import sys
import time

import morpheus_sim

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools", "examples"))
from geometric_controller import GeometricController  # noqa: E402


def timed(f, repeat):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        n = f()
        out.append((time.perf_counter() - t0) / n)
    return out


def show(label, xs, unit=1e6, suffix="us per tick"):
    m = statistics.median(xs)
    print(f"{label:58s} {m * unit:9.2f} {suffix}  [{min(xs) * unit:.2f}-{max(xs) * unit:.2f}]")
    return m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--scenario", default=os.path.join(ROOT, "scenarios", "hover.yaml"))
    a = ap.parse_args()
    path, d = a.scenario, 10.0
    sets = {"duration": d}
    n_ticks = int(round(d * 1000)) + 1

    def cpp():
        morpheus_sim.run(path, set=sets)
        return n_ticks

    def py_own():
        sim = morpheus_sim.Simulator(path, set=sets)
        while sim.step():
            pass
        sim.finish()
        return n_ticks

    def py_wrench():
        sim = morpheus_sim.Simulator(path, set=sets)
        w = {"f_B": [0.0, 0.0, sim.vehicle["mass"] * 9.81], "tau_B": [0.0, 0.0, 0.0]}
        while sim.step(wrench=w):
            pass
        sim.finish()
        return n_ticks

    def py_read():
        sim = morpheus_sim.Simulator(path, set=sets)
        for _ in range(n_ticks):
            sim.state, sim.desired()
        return n_ticks

    print(f"{os.path.basename(path)}, {d:g} s at 1 kHz ({n_ticks} ticks), median of {a.repeat}:")
    c = show("C++ tick (run(): the CLI's loop)", timed(cpp, a.repeat))
    o = show("Python step() (our controller, called from Python)", timed(py_own, a.repeat))
    w = show("Python step(wrench=constant)", timed(py_wrench, a.repeat))
    r = show("sim.state + sim.desired() (numpy dicts)", timed(py_read, a.repeat))
    print(f"{'overhead of a Python step() over the C++ tick':58s} {(o - c) * 1e6:9.2f} us per tick")
    print(f"{'overhead of step(wrench=...) over the C++ tick':58s} {(w - c) * 1e6:9.2f} us per tick")

    walls = []
    for _ in range(a.repeat):
        sim = morpheus_sim.Simulator(path, set={"duration": a.duration})
        ctl = GeometricController(sim.gains, sim.vehicle)
        t0 = time.perf_counter()
        while not sim.done:
            sim.step(wrench=ctl.wrench(sim.state, sim.desired()))
        walls.append(time.perf_counter() - t0)
        res = sim.finish()
        assert res.exit_code == 0, res.message
    m = statistics.median(walls)
    print(f"{a.duration:g} s flight, numpy geometric controller -> step(wrench=...) at 1 kHz: "
          f"{m:.2f} s wall [{min(walls):.2f}-{max(walls):.2f}], real-time factor {a.duration / m:.1f}x "
          f"({m / (a.duration * 1000) * 1e6:.1f} us per tick)")


if __name__ == "__main__":
    main()
