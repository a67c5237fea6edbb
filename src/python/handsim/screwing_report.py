"""The screwing task's criteria of a run, and the comparisons of several runs.

    tools/screwing_report.py RUN_DIR [--cold COLD_RUN_DIR] [--repeat REPEAT_RUN_DIR]

The criteria are handsim's own (src/scenario/criteria.cpp): `handsim run` writes them into
every grasp run's summary.json, and this prints them. Two comparisons of several runs are
computed here, as no single run has them: --cold, warm against cold start (the same
scenario run with control.grasp.warm_start=false: evaluations, the largest step of desired
force, the total normal force), and --repeat, determinism (a second run of the same
scenario: logs identical apart from solve_us). Nothing is written. Exit 0 if the criteria
(and the determinism, when given) hold, 1 if not, 2 on bad input.
"""

import argparse
import csv
import io
import json
import math
import os
import sys

import numpy as np

# The criteria's groups, the first part of a dotted criterion (tracking.max_pos_error_m).
CRITERIA_GROUPS = ("run", "tracking", "no_slip", "force_tracking", "solver", "forces", "gait")

# The log's columns of words; every other column is numbers (blank: NaN).
TEXT_COLUMNS = ("phase", "solver", "solve_status")

# What is read of a run, as handsim itself bounds it (src/scenario/bounded_read.h).
MAX_LOG_BYTES = 256 << 20
MAX_TEXT_BYTES = 1 << 20  # summary.json, scenario.yaml, a sweep spec


def read_bounded(path, max_bytes):
    """The text of the file at `path`, at most max_bytes of it: the bytes are counted as
    they are read, so that a device (/dev/zero) ends the read as a file does. Raises
    ValueError (more than max_bytes, not UTF-8) or OSError."""
    with open(path, "rb") as f:
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ValueError(f"{path}: more than {max_bytes} bytes")
    try:
        return data.decode()
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text (byte {e.start})") from None


def columns_of_csv(path):
    """log.csv as {column: numpy array}, as handsim.run() returns the log: numbers as
    floats (blank NaN), the TEXT_COLUMNS as str arrays."""
    reader = csv.reader(io.StringIO(read_bounded(path, MAX_LOG_BYTES), newline=""))
    header = next(reader, None)
    body = list(reader)
    if not header or not body:
        raise ValueError(f"{path} has no rows")
    for n, row in enumerate(body):
        if len(row) != len(header):
            raise ValueError(f"{path}:{n + 2}: {len(row)} cells, the header has {len(header)}")
    log = {}
    for name, cells in zip(header, zip(*body)):
        if name in TEXT_COLUMNS:
            log[name] = np.array(cells)
            continue
        try:
            log[name] = np.array(list(map(float, cells)))
        except ValueError:  # blank cells
            log[name] = np.array([float(x) if x else math.nan for x in cells])
    return log


def load(run_dir):
    return columns_of_csv(os.path.join(run_dir, "log.csv"))


def fingers(log):
    return sorted(int(k[1:].split("_")[0]) for k in log
                  if k.startswith("f") and k.endswith("_contact"))


def vec(log, prefix):
    """The (rows, 3) columns prefix + x, y, z."""
    return np.stack([log[prefix + a] for a in "xyz"], axis=1)


def norm(v):
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def analyze(run_dir):
    """The criteria of the run in run_dir: what handsim wrote into its summary.json. Raises
    ValueError for a run without criteria (not the grasp controller's)."""
    summary = json.loads(read_bounded(os.path.join(run_dir, "summary.json"), MAX_TEXT_BYTES))
    criteria = summary.get("criteria")
    if not isinstance(criteria, dict):
        raise ValueError(f"{run_dir}: its summary.json has no criteria (only a run of the "
                         "grasp controller has them)")
    return criteria


def warm_vs_cold(run_dir):
    """Iterations, largest step of desired force between periods, total normal force."""
    log = load(run_dir)
    t = log["t"]
    its = np.sort(log["iterations"][log["solve_status"] != ""].astype(int))
    max_step, normal = 0.0, np.zeros(len(t))
    for k in fingers(log):
        D = vec(log, f"f{k}_des_")
        # A step between two periods that both asked this finger for a force.
        both = ~np.isnan(D[1:, 0]) & ~np.isnan(D[:-1, 0])
        if both.any():
            max_step = max(max_step, float(norm(D[1:][both] - D[:-1][both]).max()))
        touching = (log[f"f{k}_contact"] == 1) & ~np.isnan(D[:, 0])
        fn = np.einsum("ij,ij->i", vec(log, f"f{k}_meas_"), vec(log, f"f{k}_n_"))
        normal += np.where(touching, fn, 0.0)
    at = lambda time: float(normal[int(np.argmin(np.abs(t - time)))])
    return {"iterations_total": int(its.sum()),
            "iterations_median": int(its[len(its) // 2]) if len(its) else 0,
            "iterations_max": int(its[-1]) if len(its) else 0, "max_desired_force_step_N": max_step,
            "total_normal_force_N": {f"t={x}": at(x) for x in (1.0, 1.5, 2.0, 2.5, 3.0)}}


def identical_apart_from_timing(a, b):
    ra, rb = (list(csv.DictReader(io.StringIO(read_bounded(os.path.join(d, "log.csv"),
                                                           MAX_LOG_BYTES), newline="")))
              for d in (a, b))
    if len(ra) != len(rb):
        return False
    return all({k: v for k, v in x.items() if k != "solve_us"} ==
               {k: v for k, v in y.items() if k != "solve_us"} for x, y in zip(ra, rb))


def write_atomically(path, data):
    """Writes str or bytes to path through a temporary file and a rename: readers never
    see half of it."""
    tmp = path + ".tmp"
    with open(tmp, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)
    os.replace(tmp, path)


def main():
    paragraphs = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="tools/screwing_report.py",
                                 description=paragraphs[0] + " " + paragraphs[2])
    ap.add_argument("run", metavar="RUN_DIR", help="a run's directory (handsim run --out)")
    ap.add_argument("--cold", metavar="COLD_RUN_DIR", help="the same scenario run cold")
    ap.add_argument("--repeat", metavar="REPEAT_RUN_DIR", help="the same scenario run again")
    args = ap.parse_args()
    try:
        report = {"criteria": analyze(args.run)}
        ok = report["criteria"].get("ok") is True
        if args.cold:
            report["warm_vs_cold"] = {"warm": warm_vs_cold(args.run), "cold": warm_vs_cold(args.cold)}
        if args.repeat:
            same = identical_apart_from_timing(args.run, args.repeat)
            report["determinism"] = {"identical_apart_from_solve_us": same, "ok": same}
            ok = ok and same
    except (OSError, ValueError, KeyError) as e:
        print(f"screwing_report: {e}", file=sys.stderr)
        sys.exit(2)
    print(json.dumps(report, indent=2))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
