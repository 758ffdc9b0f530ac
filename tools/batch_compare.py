#!/usr/bin/python3
"""Compare two morpheus-sim batch summaries (batch.csv, and batch.json when both have one).

    tools/batch_compare.py A B [--ignore REGEX]...

A and B are batch output directories (or batch.csv files). Equal means: the same columns and the
same rows in the same order, every cell byte for byte (runs, sweep indices, parameters, statuses,
exit codes, metrics), except the columns that measure the machine rather than the simulation:
wall time and real-time factor (and any column matching --ignore). batch.json is compared the same
way, key by key with those keys dropped (and each run's `dir`, the place of its outputs). Exit 0 when equal, 1 with each difference listed.
Used by the cluster tests (tests/cluster/) and tools/batch_speedup.py.
"""
import argparse
import csv
import json
import os
import re
import sys

# Columns/keys that depend on the machine and the moment, not on the simulation (wall time,
# real-time factor), and batch.json's per-run `dir`: where the run's outputs are, which after a merge
# is the shard's directory.
DEFAULT_IGNORE = [r"^wall_time$", r"^real_time_factor$", r"^dir$"]


def summary_path(arg, name):
    return os.path.join(arg, name) if os.path.isdir(arg) else \
        os.path.join(os.path.dirname(arg), name)


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SystemExit(f"batch_compare: {path}: empty (no header)")
    return rows[0], rows[1:]


def kept_columns(header, ignore):
    return [i for i, name in enumerate(header) if not any(r.search(name) for r in ignore)]


def compare_csv(a, b, ignore):
    (ha, ra), (hb, rb) = read_csv(a), read_csv(b)
    diffs = []
    ka, kb = kept_columns(ha, ignore), kept_columns(hb, ignore)
    cols_a, cols_b = [ha[i] for i in ka], [hb[i] for i in kb]
    if cols_a != cols_b:
        return [f"columns differ:\n  {a}: {cols_a}\n  {b}: {cols_b}"]
    if len(ra) != len(rb):
        diffs.append(f"{len(ra)} runs in {a}, {len(rb)} in {b}")
    for n, (x, y) in enumerate(zip(ra, rb), start=1):
        for i, j, name in zip(ka, kb, cols_a):
            vx = x[i] if i < len(x) else "<missing>"
            vy = y[j] if j < len(y) else "<missing>"
            if vx != vy:
                diffs.append(f"row {n} ({x[0] if x else '?'}), column {name}: {vx!r} != {vy!r}")
    return diffs


def strip(value, ignore):
    if isinstance(value, dict):
        return {k: strip(v, ignore) for k, v in value.items()
                if not any(r.search(k) for r in ignore)}
    if isinstance(value, list):
        return [strip(v, ignore) for v in value]
    return value


def compare_json(a, b, ignore):
    with open(a, encoding="utf-8") as f:
        ja = strip(json.load(f), ignore)
    with open(b, encoding="utf-8") as f:
        jb = strip(json.load(f), ignore)
    if ja == jb:
        return []
    ra, rb = ja.get("runs", ja), jb.get("runs", jb)
    if isinstance(ra, list) and isinstance(rb, list):
        out = [f"batch.json run {n} key {k!r}: {x.get(k)!r} != {y.get(k)!r}"
               for n, (x, y) in enumerate(zip(ra, rb)) if x != y
               for k in sorted(set(x) | set(y)) if x.get(k) != y.get(k)]
        if len(ra) != len(rb):
            out.append(f"batch.json: {len(ra)} runs != {len(rb)}")
        if out:
            return out[:20]
    keys = sorted(set(ja) | set(jb)) if isinstance(ja, dict) and isinstance(jb, dict) else []
    return [f"batch.json key {k!r}: {ja.get(k)!r} != {jb.get(k)!r}" for k in keys
            if ja.get(k) != jb.get(k)][:20] or ["batch.json differs"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--ignore", action="append", default=[],
                    help="also ignore columns/keys matching this regular expression")
    ap.add_argument("--csv-only", action="store_true", help="do not compare batch.json")
    args = ap.parse_args()
    ignore = [re.compile(r) for r in DEFAULT_IGNORE + args.ignore]
    ca, cb = summary_path(args.a, "batch.csv"), summary_path(args.b, "batch.csv")
    diffs = compare_csv(ca, cb, ignore)
    ja, jb = summary_path(args.a, "batch.json"), summary_path(args.b, "batch.json")
    if not args.csv_only and os.path.exists(ja) and os.path.exists(jb):
        diffs += compare_json(ja, jb, ignore)
    if diffs:
        print(f"batch_compare: {ca} and {cb} differ ({len(diffs)} differences):", file=sys.stderr)
        for d in diffs[:40]:
            print("  " + d, file=sys.stderr)
        return 1
    _, rows = read_csv(ca)
    print(f"batch_compare: equal ({len(rows)} runs; timing columns ignored)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
