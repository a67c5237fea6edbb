#!/usr/bin/python3
"""The behaviour lock: every golden scene and every scenario variant the tests run
(variants.json) runs headless, and each column of its log.csv but `solve_us` and each
key of its summary.json but the timing ones must equal, byte for byte, what lock.json
recorded. A change of behaviour shows as the variants and the columns it moved.

    lock_test.py HANDSIM SOURCE_DIR [--regenerate] [--jobs N]

lock.json keeps, per variant, the run's exit code and a SHA-256 (first 16 hex digits)
of each column's cells and of each summary key's JSON. It is tied to the toolchain that
made it (compiler, ODE, Eigen, libm): another one may round differently, which is what
the golden logs' tolerance is for (tests/golden/README.md). Regenerate it only in a
commit that changes behaviour on purpose, and say why there.
"""

import argparse
import concurrent.futures
import csv
import hashlib
import json
import os
import subprocess
import sys
import tempfile

TIMING_KEYS = ("wall_s", "real_time_factor", "controller_s", "render_s", "criteria_s")
TIMING_SOLVER_KEYS = ("solve_us_median", "solve_us_max")
TIMING_COLUMNS = ("solve_us",)


def digest(text):
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def fingerprint(out, exit_code):
    """{exit, log: {column: hash}, summary: {key: hash}} of a run directory."""
    result = {"exit": exit_code, "log": {}, "summary": {}}
    log = os.path.join(out, "log.csv")
    if os.path.exists(log):
        with open(log, newline="") as f:
            rows = list(csv.reader(f))
        for i, column in enumerate(rows[0]):
            if column not in TIMING_COLUMNS:
                result["log"][column] = digest("\n".join(r[i] for r in rows[1:]))
        result["log"]["(rows)"] = digest(str(len(rows) - 1))
    summary = os.path.join(out, "summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            s = json.load(f)
        for k in TIMING_KEYS:
            s.pop(k, None)
        solver = s.get("criteria", {}).get("solver")
        if isinstance(solver, dict):
            for k in TIMING_SOLVER_KEYS:
                solver.pop(k, None)
        for k, v in s.items():
            result["summary"][k] = digest(json.dumps(v, sort_keys=True))
    return result


def run_variant(handsim, source, variant, out):
    args = [handsim, "run", os.path.join(source, variant["scene"]), "--quiet", "--force",
            "--no-render", "--no-replay", "--out", out]
    for o in variant["overrides"]:
        args += ["--set", o.replace("{source}", source)]
    p = subprocess.run(args, capture_output=True, text=True)
    return fingerprint(out, p.returncode)


def differences(name, want, got):
    """Lines that say what moved."""
    if want is None:
        return [f"{name}: not in lock.json (a new variant: regenerate)"]
    lines = []
    if want["exit"] != got["exit"]:
        lines.append(f"{name}: exit {got['exit']}, locked {want['exit']}")
    for part in ("log", "summary"):
        moved = sorted(k for k in set(want[part]) | set(got[part])
                       if want[part].get(k) != got[part].get(k))
        if moved:
            lines.append(f"{name}: {part} differs in {len(moved)}: {', '.join(moved[:12])}"
                         + (" ..." if len(moved) > 12 else ""))
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("handsim")
    ap.add_argument("source")
    ap.add_argument("--regenerate", action="store_true", help="rewrite lock.json from these runs")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    source = os.path.abspath(a.source)
    here = os.path.join(source, "tests", "lock")
    with open(os.path.join(here, "variants.json")) as f:
        variants = json.load(f)
    names = [v["name"] for v in variants]
    if len(set(names)) != len(names):
        print("lock: variants.json names a variant twice", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
            futures = {v["name"]: pool.submit(run_variant, a.handsim, source, v,
                                              os.path.join(tmp, v["name"])) for v in variants}
            got = {name: fut.result() for name, fut in futures.items()}
    for v in variants:
        if got[v["name"]]["exit"] != v["exit"]:
            print(f"lock: {v['name']} exits {got[v['name']]['exit']}, variants.json says "
                  f"{v['exit']}", file=sys.stderr)
            return 1
    path = os.path.join(here, "lock.json")
    if a.regenerate:
        with open(path + ".tmp", "w") as f:
            f.write("{\n" + ",\n".join(f"{json.dumps(n)}: {json.dumps(got[n], sort_keys=True)}"
                                        for n in names) + "\n}\n")
        os.replace(path + ".tmp", path)
        print(f"lock: {len(names)} variants written to {path}")
        return 0
    with open(path) as f:
        locked = json.load(f)
    lines = []
    for n in names:
        lines += differences(n, locked.get(n), got[n])
    for n in sorted(set(locked) - set(names)):
        lines.append(f"{n}: in lock.json, not in variants.json (regenerate)")
    if lines:
        print("lock: behaviour changed (tests/lock/lock_test.py, --regenerate in a commit "
              "that means it):", file=sys.stderr)
        for line in lines:
            print("  " + line, file=sys.stderr)
        return 1
    print(f"lock: {len(names)} variants as locked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
