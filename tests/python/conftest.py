# Shared fixtures of the morpheus_sim tests: the CLI (MORPHEUS_SIM), the source tree
# (MORPHEUS_SOURCE_DIR), and a CLI run's parsed trajectory.csv. ctest sets both variables and
# PYTHONPATH=build/python (tests/CMakeLists.txt); a missing one fails with what is missing.
import csv
import os
import subprocess

import numpy as np
import pytest


def _env(name):
    value = os.environ.get(name)
    if not value:
        pytest.fail(f"{name} is not set (ctest sets it: see tests/CMakeLists.txt, PythonModule)")
    return value


@pytest.fixture(scope="session")
def source_dir():
    return _env("MORPHEUS_SOURCE_DIR")


@pytest.fixture(scope="session")
def cli():
    return _env("MORPHEUS_SIM")


def read_csv(path):
    """trajectory.csv -> {column: float64 array}; float() parses the shortest round-trip text exactly."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {c: np.array([float(r[i]) for r in body], dtype=np.float64) for i, c in enumerate(header)}, header


def run_cli(cli, scenario, out_dir, sets=()):
    """The CLI's run of a scenario into out_dir: (exit code, trajectory dict, header, stderr)."""
    cmd = [cli, scenario, "--out", str(out_dir), "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    path = os.path.join(out_dir, "trajectory.csv")
    if not os.path.exists(path):
        return p.returncode, None, None, p.stderr
    traj, header = read_csv(path)
    return p.returncode, traj, header, p.stderr


def same_bits(a, b):
    """Bit-for-bit equality of two float64 arrays (-0.0 != 0.0, NaN == NaN of the same pattern)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))
