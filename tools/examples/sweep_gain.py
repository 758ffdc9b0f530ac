#!/usr/bin/python3
"""Sweep one controller gain over N runs of a scenario and plot what it does (docs/python.md).

    PYTHONPATH=build/python tools/examples/sweep_gain.py                      # kR on the flip, 50 runs
    PYTHONPATH=build/python tools/examples/sweep_gain.py --gain kp --lo 2 --hi 40 \
        --scenario scenarios/pose_steps.yaml --duration 8 --out /tmp/kp.png

Each run is morpheus_sim.run(scenario, set={"controller.gains.GAIN": value, "duration": D}): the
CLI's run, in memory (nothing written but the figure). The runs go on a thread pool (the module
releases the GIL while integrating). The figure: the settling time (the first time after which
Psi stays below --psi-settled), the largest position error max_ep and the largest allocation
residual against the gain; the table goes to stdout. Exit 1 if a run failed (exit code 3).
"""
import argparse
import concurrent.futures
import os
import sys

import numpy as np

import morpheus_sim


def settling_time(t, psi, threshold):
    above = np.nonzero(psi >= threshold)[0]
    if len(above) == 0:
        return 0.0
    return float(t[above[-1] + 1]) if above[-1] + 1 < len(t) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--scenario", default=os.path.join(root, "scenarios", "flip.yaml"))
    ap.add_argument("--gain", default="kR", choices=["kp", "kv", "kR", "kw"])
    ap.add_argument("--lo", type=float, default=0.3)
    ap.add_argument("--hi", type=float, default=6.0)
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--psi-settled", type=float, default=1e-3)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default="sweep_gain.png", help="figure file (PNG/SVG/PDF)")
    a = ap.parse_args()

    gains = np.linspace(a.lo, a.hi, a.runs)

    def one(g):
        return morpheus_sim.run(a.scenario, set={f"controller.gains.{a.gain}": float(g), "duration": a.duration})

    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        results = list(pool.map(one, gains))
    ts, max_ep, max_res, failed = [], [], [], 0
    print(f"{a.gain:>8} {'exit':>4} {'t_settle/s':>10} {'max_ep/m':>10} {'max_residual':>12}")
    for g, r in zip(gains, results):
        m = r.summary["metrics"]
        ts.append(settling_time(r["t"], r["psi"], a.psi_settled) if r.exit_code != 3 else float("nan"))
        max_ep.append(m.get("max_ep", float("nan")))
        max_res.append(m.get("max_residual", float("nan")))
        failed += r.exit_code == 3
        print(f"{g:8.3f} {r.exit_code:4d} {ts[-1]:10.3f} {max_ep[-1]:10.4f} {max_res[-1]:12.3e}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(6, 7))
    ax[0].plot(gains, ts, "o-", ms=3)
    ax[0].set_ylabel(f"settling time (Psi < {a.psi_settled:g}) / s")
    ax[1].plot(gains, max_ep, "o-", ms=3)
    ax[1].set_ylabel("max |e_p| / m")
    ax[2].semilogy(gains, np.maximum(max_res, 1e-16), "o-", ms=3)
    ax[2].set_ylabel("max allocation residual")
    ax[2].set_xlabel(f"{a.gain} (controller.gains.{a.gain})")
    fig.suptitle(f"{os.path.basename(a.scenario)}: {a.runs} runs, {a.duration:g} s each")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"figure: {a.out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
