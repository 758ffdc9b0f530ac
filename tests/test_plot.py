#!/usr/bin/python3
"""tools/plot on every shipped scenario's output: every figure it promises is written and not blank.

    test_plot.py MORPHEUS_SIM SOURCE_DIR

Runs each scenarios/*.yaml into a private temporary directory, plots it, and checks each PNG:
a readable image whose pixels are not all one colour, with enough ink (non-background pixels)
to hold axes, labels and at least one curve. Also overlays two runs (the sweep mode) and checks
that the legend grows (the overlaid figure differs from the single-run one). The runs are made
from the repository root with relative paths, as a user would, and plotted from elsewhere: every
mesh must still be found and drawn. OBJ and STL world meshes are drawn (their triangles read back
equal the file's); a second plot into the same directory removes the first one's figures.
"""
import importlib.machinery
import importlib.util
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


# A 1 m cube at x 2..3 m (12 triangles), as OBJ (quads, one face with negative indices) and as
# binary and ASCII STL.
CUBE = np.array([[x, y, z] for x in (2.0, 3.0) for y in (-0.5, 0.5) for z in (0.0, 1.0)])
QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def cube_triangles():
    return np.array([[CUBE[q[0]], CUBE[q[k]], CUBE[q[k + 1]]] for q in QUADS for k in (1, 2)])


def write_cube_files(tmp):
    obj = ["# cube"] + [f"v {x} {y} {z}" for x, y, z in CUBE] + ["vt 0 0"]
    obj += [f"f {a + 1}/1 {b + 1}/1 {c + 1}/1 {d + 1}/1" for a, b, c, d in QUADS[:-1]]
    # negative indices: relative to the end (one corner layout per file, as the loader requires)
    obj.append("f " + " ".join(f"{i - 8}/-1" for i in QUADS[-1]))
    (tmp / "cube.obj").write_text("\n".join(obj) + "\n")
    tris = cube_triangles().astype(np.float32)
    rec = np.zeros(len(tris), dtype=[("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["v"] = tris
    (tmp / "cube.stl").write_bytes(b"\0" * 80 + np.uint32(len(tris)).tobytes() + rec.tobytes())
    ascii_stl = ["solid cube"] + [f"facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {x} {y} {z}\n" for x, y, z in t) +
                                  "endloop\nendfacet" for t in tris] + ["endsolid cube"]
    (tmp / "cube_ascii.stl").write_text("\n".join(ascii_stl) + "\n")


def load_plot_module(plot):
    loader = importlib.machinery.SourceFileLoader("morpheus_plot", str(plot))
    spec = importlib.util.spec_from_loader("morpheus_plot", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def check_mesh_formats(sim, plot, tmp, problems):
    write_cube_files(tmp)
    module = load_plot_module(plot)
    want = np.sort(cube_triangles().reshape(-1, 3), axis=0)
    for name in ("cube.obj", "cube.stl", "cube_ascii.stl"):
        tris = module.read_mesh(tmp / name)
        if tris is None or tris.shape != (12, 3, 3) or not np.allclose(np.sort(tris.reshape(-1, 3), axis=0), want):
            problems.append(f"mesh formats: {name} read as {None if tris is None else tris.shape}, not the cube's 12 triangles")
    scenario = tmp / "cubes.yaml"
    scenario.write_text(
        "name: cubes\nduration: 0.5\ncontroller: {type: geometric, rate: 1000}\ninitial_state: {position: [0, 0, 1]}\n"
        "trajectory: {type: setpoints, points: [{t: 0, position: [0, 0, 1], rpy: [0, 0, 0]}]}\n"
        "world:\n  meshes:\n    - {file: cube.obj, name: a}\n    - {file: cube.stl, name: b, position: [0, 3, 0]}\n")
    out = tmp / "cubes"
    run = subprocess.run([sim, str(scenario), "--out", str(out), "--quiet"], capture_output=True, text=True)
    if run.returncode != 0:
        problems.append(f"mesh formats: morpheus-sim exit {run.returncode}: {run.stderr.strip()}")
        return
    res = subprocess.run([sys.executable, str(plot), str(out)], capture_output=True, text=True, cwd="/")
    if res.returncode != 0 or "mesh" in res.stderr:
        problems.append(f"mesh formats: plot exit {res.returncode}: {res.stderr.strip()}")
    check_figures(out / "figures", ["path3d.png"], problems, "mesh formats")


def check_rerun_removes_figures(plot, tmp, outs, problems):
    by_name = {o.name: o for o in outs}
    if "water_tower" not in by_name or "hover" not in by_name:
        problems.append("rerun: the water tower and hover runs are needed")
        return
    figs = tmp / "shared_figures"
    for run in ("water_tower", "hover"):
        res = subprocess.run([sys.executable, str(plot), str(by_name[run]), "--out", str(figs)], capture_output=True, text=True)
        if res.returncode != 0:
            problems.append(f"rerun: plot of {run} exit {res.returncode}: {res.stderr.strip()}")
            return
    left = sorted(p.name for p in figs.glob("*.png"))
    if left != sorted(EXPECTED_ALWAYS + ["psi.png"]):
        problems.append(f"rerun: after the hover's plot the directory holds {left} (the tower's contact and clearance must go)")


def main():
    sim, source = sys.argv[1], pathlib.Path(sys.argv[2])
    plot = source / "tools" / "plot"
    problems = []
    with tempfile.TemporaryDirectory(prefix="morpheus-plot-") as tmp:
        tmp = pathlib.Path(tmp)
        outs = []
        for scenario in sorted((source / "scenarios").glob("*.yaml")):
            out = tmp / scenario.stem
            run = subprocess.run([sim, f"scenarios/{scenario.name}", "--out", str(out), "--quiet"], capture_output=True,
                                 text=True, cwd=source)
            if run.returncode not in (0, 1):
                problems.append(f"{scenario.name}: morpheus-sim exit {run.returncode}: {run.stderr.strip()}")
                continue
            figs = out / "figures"
            res = subprocess.run([sys.executable, str(plot), str(out), "--out", str(figs)], capture_output=True, text=True,
                                 cwd=tmp)
            if res.returncode != 0:
                problems.append(f"{scenario.name}: plot exit {res.returncode}: {res.stderr.strip()}")
                continue
            if "mesh" in res.stderr:
                problems.append(f"{scenario.name}: a mesh was not drawn: {res.stderr.strip()}")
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
        check_mesh_formats(sim, plot, tmp, problems)
        check_rerun_removes_figures(plot, tmp, outs, problems)
    for p in problems:
        print("FAIL", p)
    print(f"{len(outs)} scenarios plotted, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
