#!/usr/bin/python3
"""A sweep's metric distributions from its batch.csv: each metric against each swept parameter,
passing and failing runs marked, and the pass rate with its Wilson 95 % interval.

    tools/sweep_figure.py OUT/batch.csv FIGURE.png [--metrics max_ep max_psi ...]
        [--params COLUMN ...] [--title TEXT]

Parameter columns are batch.csv's columns between sweep_index and status (docs/batch.md); by
default every one is plotted against each metric (a grid: metrics down, parameters across).
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (mid - half, mid + half)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--metrics", nargs="+", default=["max_ep", "max_psi"])
    ap.add_argument("--params", nargs="+")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    with open(args.csv, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        head = reader.fieldnames
        rows = list(reader)
    params = args.params or head[head.index("sweep_index") + 1:head.index("status")]
    for c in params + args.metrics:
        if c not in head:
            sys.exit(f"sweep_figure: no column {c!r} in {args.csv} (columns: {', '.join(head)})")
    passed = [r["status"] == "ok" for r in rows]  # batch.csv: ok, expectation_failed, collision, failed
    k, n = sum(passed), len(rows)
    lo, hi = wilson(k, n)
    print(f"sweep_figure: {k}/{n} passed = {k / n:.3f}, Wilson 95 % interval [{lo:.3f}, {hi:.3f}]")
    fig, axes = plt.subplots(len(args.metrics), len(params), squeeze=False,
                             figsize=(3.2 * len(params), 2.6 * len(args.metrics)))
    for i, m in enumerate(args.metrics):
        for j, p in enumerate(params):
            ax = axes[i][j]
            for ok, colour, label in ((True, "tab:blue", "passed"), (False, "tab:red", "failed")):
                xs = [float(r[p]) for r, s in zip(rows, passed) if s == ok and r[m] != ""]
                ys = [float(r[m]) for r, s in zip(rows, passed) if s == ok and r[m] != ""]
                ax.scatter(xs, ys, s=9, c=colour, label=f"{label} ({len(xs)})", alpha=0.7)
            ax.set_xlabel(p, fontsize=8)
            ax.set_ylabel(m if j == 0 else "", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{args.title} {k}/{n} passed, 95 % CI [{lo:.2f}, {hi:.2f}]".strip(), fontsize=9)
    fig.tight_layout()
    fig.savefig(args.png, dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
