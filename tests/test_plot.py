#!/usr/bin/python3
"""tools/plot on every shipped scenario's output: every figure it promises is written and not blank.

    test_plot.py MORPHEUS_SIM SOURCE_DIR

Runs each scenarios/*.yaml into a private temporary directory, plots it, and checks each PNG:
a readable image whose pixels are not all one colour, with enough ink (non-background pixels)
to hold axes, labels and at least one curve. Also overlays two runs (the sweep mode) and checks
that the legend grows (the overlaid figure differs from the single-run one).
"""
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

EXPECTED_ALWAYS = ["path3d.png", "position.png", "actuators.png"]
MIN_INK = 0.005  # share of pixels that differ from white: a figure with axes and text has > 1 %


def ink(png):
    img = mpimg.imread(png)[:, :, :3]
    return float(np.mean(np.any(img < 0.98, axis=2))), float(img.std())


def check_figures(fig_dir, expected, problems, what):
    for name in expected:
        path = fig_dir / name
        if not path.exists():
            problems.append(f"{what}: {name} not written")
            continue
        share, std = ink(path)
        if share < MIN_INK or std < 1e-3:
            problems.append(f"{what}: {name} is blank (ink {share:.4f}, std {std:.4g})")


def main():
    sim, source = sys.argv[1], pathlib.Path(sys.argv[2])
    plot = source / "tools" / "plot"
    problems = []
    with tempfile.TemporaryDirectory(prefix="morpheus-plot-") as tmp:
        tmp = pathlib.Path(tmp)
        outs = []
        for scenario in sorted((source / "scenarios").glob("*.yaml")):
            out = tmp / scenario.stem
            run = subprocess.run([sim, str(scenario), "--out", str(out), "--quiet"], capture_output=True, text=True)
            if run.returncode not in (0, 1):
                problems.append(f"{scenario.name}: morpheus-sim exit {run.returncode}: {run.stderr.strip()}")
                continue
            figs = out / "figures"
            res = subprocess.run([sys.executable, str(plot), str(out), "--out", str(figs)], capture_output=True, text=True)
            if res.returncode != 0:
                problems.append(f"{scenario.name}: plot exit {res.returncode}: {res.stderr.strip()}")
                continue
            header = (out / "trajectory.csv").read_text().split("\n", 1)[0].split(",")
            expected = list(EXPECTED_ALWAYS)
            if "psi" in header:
                expected.append("psi.png")
            for column, fig in (("fc_n", "contact.png"), ("clearance", "clearance.png"), ("cam_err", "camera.png")):
                if column in header:
                    expected.append(fig)
            check_figures(figs, expected, problems, scenario.name)
            written = sorted(p.name for p in figs.glob("*.png"))
            if sorted(expected) != written:
                problems.append(f"{scenario.name}: figures {written}, expected {sorted(expected)}")
            outs.append(out)
        if len(outs) >= 2:
            overlay = tmp / "overlay"
            res = subprocess.run([sys.executable, str(plot), str(outs[0]), str(outs[1]), "--out", str(overlay),
                                  "--label", "first", "second"], capture_output=True, text=True)
            if res.returncode != 0:
                problems.append(f"overlay: plot exit {res.returncode}: {res.stderr.strip()}")
            else:
                check_figures(overlay, ["position.png"], problems, "overlay")
                single = mpimg.imread(outs[0] / "figures" / "position.png")
                both = mpimg.imread(overlay / "position.png")
                if single.shape == both.shape and np.array_equal(single, both):
                    problems.append("overlay: the two-run figure equals the one-run figure")
    for p in problems:
        print("FAIL", p)
    print(f"{len(outs)} scenarios plotted, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
