#!/usr/bin/env python3
"""The library's folders form layers; a file may include only its own folder and lower layers.

    io (YAML reading, CSV/JSON writing), link (the MAVLink codec)  <  model (vehicle, dynamics, actuators)
    <  control (trajectory, controller, allocation), integrate (SUNDIALS, RK4), world (meshes, FCL),
       sensors (IMU, GNSS, ... models)
    <  scenario (loading a scenario)  <  export (glTF replay export, manifest)
    <  sim (the run loop)  <  batch (batches, sweeps, baselines, merging shards)

Exits 1 naming every include that reaches up (or sideways between control and integrate), and
every folder missing from the table, so that a new folder must be placed in a layer.
"""
import pathlib
import re
import sys

LAYER = {"io": 0, "link": 0, "model": 1, "control": 2, "integrate": 2, "world": 2, "sensors": 2, "scenario": 3, "export": 4, "sim": 5, "batch": 6}
ROOT = pathlib.Path(__file__).resolve().parent.parent / "lib" / "morpheus"
INCLUDE = re.compile(r'#include\s+"morpheus/([a-z_]+)/[a-z_]+\.hpp"')


def main() -> int:
    problems = []
    files = sorted(p for p in ROOT.rglob("*") if p.suffix in (".hpp", ".cpp"))
    for path in files:
        folder = path.parent.name
        if folder not in LAYER:
            problems.append(f"{path}: folder '{folder}' is in no layer (tests/check_layers.py)")
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.search(line)
            if not m or m.group(1) == folder:
                continue
            dep = m.group(1)
            if dep not in LAYER or LAYER[dep] >= LAYER[folder]:
                problems.append(f"{path}:{n}: {folder} (layer {LAYER[folder]}) includes {dep}"
                                f" (layer {LAYER.get(dep, '?')})")
    for p in problems:
        print(p)
    print(f"{len(files)} files checked, {len(problems)} layer violations")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
