"""A sweep's results: the table (results.csv), each point's files, and the output
directory that holds them."""

import csv
import io
import json
import os
import shutil

from handsim._sweep_point import FAILED
from handsim._sweep_spec import SpecError
from handsim.screwing_report import write_atomically


MARKER = "sweep.json"
# Columns that measure the machine, not the run: left out when two runs are compared.
TIMING_COLUMNS = {"wall_s", "real_time_factor", "solver.solve_us_median", "solver.solve_us_max"}


# ---- The results ----

def flatten(criteria, prefix=""):
    """Criteria as {dotted.name: scalar}; lists joined by ';'. The solver's per-event
    detail and the worst period's place are left out: they differ in name from point to
    point (summary.json keeps them); so are the limits, the same at every point."""
    out = {}
    for k, v in criteria.items():
        name = prefix + k
        if name in ("solver.after_events", "no_slip.worst_at") or k == "limits":
            continue
        if isinstance(v, dict):
            out.update(flatten(v, name + "."))
        elif isinstance(v, list):
            out[name] = ";".join(str(x) for x in v)
        else:
            out[name] = v
    return out


def result_row(index, spec, point, result):
    row = {"point": index, "status": result["status"]}
    row.update({k: json.dumps(v) if isinstance(v, (list, dict)) else v for k, v in point.items()})
    c = result.get("criteria")
    row["ok"] = bool(c and c.get("ok"))
    row["message"] = result.get("message", "")
    if c:
        row.update(flatten(c))
    row["dir"] = f"points/{index:04d}" if result["status"] != FAILED else ""
    return row


def write_results(out, rows):
    columns = []
    for r in rows:
        for k in r:
            if k not in columns:
                columns.append(k)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for r in sorted(rows, key=lambda r: int(r["point"])):
        w.writerow(r)
    write_atomically(os.path.join(out, "results.csv"), buf.getvalue().encode())


def read_results(out):
    path = os.path.join(out, "results.csv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def store_point(out, index, files):
    """The point's files into points/NNNN, whole or not at all: written beside it, then
    renamed."""
    points = os.path.join(out, "points")
    os.makedirs(points, exist_ok=True)
    final = os.path.join(points, f"{index:04d}")
    staging = os.path.join(points, f".{index:04d}.partial")
    shutil.rmtree(staging, ignore_errors=True)
    os.mkdir(staging)
    for name, data in files.items():
        with open(os.path.join(staging, name), "wb") as f:
            f.write(data)
    if os.path.exists(final):  # a point this sweep ran before, tried again
        shutil.rmtree(final)
    os.rename(staging, final)


# ---- The output directory ----

def _marker_text(spec):
    marker = {"scenario": spec["scenario"], "fixed": spec["fixed"], "keys": spec["keys"],
              "points": spec["points"]}
    return json.dumps(marker, indent=1, sort_keys=True) + "\n"


def check_out(out, spec):
    """DIR must be new, empty, or a sweep of the same points (resumed). Returns the rows
    already finished; writes nothing."""
    path = os.path.join(out, MARKER)
    if os.path.exists(path):
        with open(path) as f:
            if f.read() != _marker_text(spec):
                raise SpecError(f"{out}: holds a sweep of other points; use another --out")
        return read_results(out)
    if os.path.exists(out) and (not os.path.isdir(out) or os.listdir(out)):
        raise SpecError(f"{out}: exists and is not a sweep's directory (never overwritten)")
    return []


def create_out(out, spec):
    """DIR as a sweep of these points, once they have all resolved: a spec refused earlier
    leaves nothing behind to refuse its correction."""
    path = os.path.join(out, MARKER)
    if not os.path.exists(path):
        os.makedirs(out, exist_ok=True)
        write_atomically(path, _marker_text(spec).encode())
