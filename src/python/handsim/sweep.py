"""Parameter sweeps: one scenario run headless at every point of a grid or of random
samples of its `--set` keys, on a Dask cluster, into one results table.

    handsim sweep SPEC.yaml --out DIR [--scheduler tcp://HOST:PORT] [--workers N]

docs/sweeps.md describes the spec and the outputs. The client resolves every point's
scenario (its keys checked before anything runs) and sends the resolved YAML to a worker,
which runs it in a temporary directory, computes the criteria and sends the files back:
nothing assumes a shared file system. A point runs in the worker's own process (--run-in
worker, the default: handsim.run) or as a `handsim run` process of its own (--run-in
process). DIR gets

    sweep.json        the points, for resuming (a sweep into DIR resumes only these)
    results.csv       one row per finished point: parameters, status, criteria, directory
    points/NNNN/      each point's log.csv, summary.json (with its criteria), scenario.yaml
                      and report.html
    heatmap.png       two swept keys: the plotted criterion over them (plot.png for one)
    index.html        the results as a sortable table, the plot, a link to each report
"""

import argparse
import base64
import csv
import functools
import hashlib
import io
import json
import math
import os
import queue
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

from handsim import _override, screwing_report
from handsim.screwing_report import write_atomically

SPEC_KEYS = {"scenario", "set", "grid", "random", "plot", "timeout_s"}
MAX_POINTS = 100_000     # a sweep's points, grid or random
MAX_TIMEOUT_S = 86_400   # s: one point's limit
MAX_WORKERS = 256        # a local cluster's workers
MARKER = "sweep.json"
# Columns that measure the machine, not the run: left out when two runs are compared.
TIMING_COLUMNS = {"wall_s", "real_time_factor", "solver.solve_us_median", "solver.solve_us_max"}
FAILED = "failed"
# s: results.csv is rewritten at most this often while points finish, and at most this
# long after one does.
RESULTS_EVERY_S = 0.5


class SpecError(ValueError):
    """A mistake in a sweep spec: file:line:col: key: what."""


# ---- The spec ----

def _where(path, node):
    m = node.start_mark
    return f"{path}:{m.line + 1}:{m.column + 1}"


def _mapping(path, node, key):
    if not isinstance(node, yaml.MappingNode):
        raise SpecError(f"{_where(path, node)}: {key}: expected a mapping")
    out = {}
    for k, v in node.value:
        out[k.value] = (k, v)
    return out


def _value(node):
    return yaml.safe_load(yaml.serialize(node))


def _number(path, node, key):
    v = _value(node)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SpecError(f"{_where(path, node)}: {key}: expected a number, got {v!r}")
    return v


def _count(path, node, key, low=1, high=None):
    high = MAX_POINTS if high is None else high
    v = _value(node)
    if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
        raise SpecError(f"{_where(path, node)}: {key}: expected a whole number in [{low}, {high}],"
                        f" got {v!r}")
    return v


def _grid_values(path, node, key):
    """A grid axis: a list, {from, to, num} (evenly spaced, ends included) or {seeds: N,
    first: 1} (N whole numbers)."""
    if isinstance(node, yaml.SequenceNode):
        values = _value(node)
        if not values:
            raise SpecError(f"{_where(path, node)}: grid.{key}: the list is empty")
        return values
    fields = _mapping(path, node, f"grid.{key}")
    if "seeds" in fields:
        unknown = set(fields) - {"seeds", "first"}
        if unknown:
            raise SpecError(f"{_where(path, fields[min(unknown)][0])}: grid.{key}.{min(unknown)}:"
                            " unknown key (seeds takes seeds and first)")
        n = _count(path, fields["seeds"][1], f"grid.{key}.seeds")
        first = _count(path, fields["first"][1], f"grid.{key}.first", 0, 2**31) \
            if "first" in fields else 1
        return list(range(first, first + n))
    unknown = set(fields) - {"from", "to", "num"}
    missing = {"from", "to", "num"} - set(fields)
    if unknown:
        raise SpecError(f"{_where(path, fields[min(unknown)][0])}: grid.{key}.{min(unknown)}: "
                        "unknown key (a range takes from, to and num)")
    if missing:
        raise SpecError(f"{_where(path, node)}: grid.{key}: missing {', '.join(sorted(missing))}")
    lo = _number(path, fields["from"][1], f"grid.{key}.from")
    hi = _number(path, fields["to"][1], f"grid.{key}.to")
    n = _count(path, fields["num"][1], f"grid.{key}.num")
    if n == 1:
        return [lo]
    # Rounded to 12 significant digits, so that 0.1 + k 0.05 prints as it reads.
    return [float(f"{lo + (hi - lo) * k / (n - 1):.12g}") for k in range(n)]


def _random_sampler(path, node, key):
    """A random axis: {uniform: [lo, hi]}, {log_uniform: [lo, hi]}, {integers: [lo, hi]}
    (both ends included) or {choice: [values]}."""
    fields = _mapping(path, node, f"random.keys.{key}")
    if len(fields) != 1:
        raise SpecError(f"{_where(path, node)}: random.keys.{key}: expected one of uniform, "
                        "log_uniform, integers, choice")
    (kind, (knode, vnode)), = fields.items()
    v = _value(vnode)
    name = f"random.keys.{key}.{kind}"
    if kind == "choice":
        if not isinstance(v, list) or not v:
            raise SpecError(f"{_where(path, vnode)}: {name}: expected a non-empty list")
        return lambda rng: rng.choice(v)
    if kind not in ("uniform", "log_uniform", "integers"):
        raise SpecError(f"{_where(path, knode)}: {name}: unknown kind (uniform, log_uniform, "
                        "integers, choice)")
    if (not isinstance(v, list) or len(v) != 2 or
            not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) or v[0] > v[1]):
        raise SpecError(f"{_where(path, vnode)}: {name}: expected [low, high] with low <= high")
    lo, hi = v
    if kind == "uniform":
        return lambda rng: float(f"{rng.uniform(lo, hi):.12g}")
    if kind == "log_uniform":
        if lo <= 0:
            raise SpecError(f"{_where(path, vnode)}: {name}: the bounds must be positive")
        return lambda rng: float(f"{math.exp(rng.uniform(math.log(lo), math.log(hi))):.12g}")
    if not all(isinstance(x, int) for x in v):
        raise SpecError(f"{_where(path, vnode)}: {name}: expected whole numbers")
    return lambda rng: rng.randint(lo, hi)


_PLAIN_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq",
                                                 "map", "merge")}


def _plain_yaml(path, root):
    """Refuses a node with a tag outside YAML's own (!!python/object and the like): a spec
    holds numbers, strings, lists and mappings."""
    todo = [root]
    while todo:
        node = todo.pop()
        if node.tag not in _PLAIN_TAGS:
            raise SpecError(f"{_where(path, node)}: the tag {node.tag} is not plain YAML (a spec "
                            "holds numbers, strings, lists and mappings)")
        if isinstance(node, yaml.SequenceNode):
            todo.extend(node.value)
        elif isinstance(node, yaml.MappingNode):
            todo.extend(n for kv in node.value for n in kv)


def load_spec(path):
    """The spec as {scenario, fixed, keys, points, plot, timeout_s}: points is a list of
    {key: value}, in a fixed order (grid: the last key varies fastest)."""
    try:
        text = screwing_report.read_bounded(path, screwing_report.MAX_TEXT_BYTES)
    except OSError as e:
        raise SpecError(f"{path}: cannot read: {e.strerror}") from None
    except ValueError as e:
        raise SpecError(str(e)) from None
    try:
        root = yaml.compose(text)
    except yaml.YAMLError as e:
        m = getattr(e, "problem_mark", None)
        where = f"{path}:{m.line + 1}:{m.column + 1}" if m else path
        raise SpecError(f"{where}: {getattr(e, 'problem', e)}") from None
    if root is None:
        raise SpecError(f"{path}: empty spec")
    _plain_yaml(path, root)
    top = _mapping(path, root, "the spec")
    for k, (knode, _) in top.items():
        if k not in SPEC_KEYS:
            raise SpecError(f"{_where(path, knode)}: {k}: unknown key (known: "
                            f"{', '.join(sorted(SPEC_KEYS))})")
    if "scenario" not in top:
        raise SpecError(f"{path}:1:1: scenario: missing (the scenario file the points vary)")
    scenario = _value(top["scenario"][1])
    if not isinstance(scenario, str):
        raise SpecError(f"{_where(path, top['scenario'][1])}: scenario: expected a file name")
    scenario = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), scenario))
    fixed = {}
    if "set" in top:
        fixed = {k: _value(v) for k, (_, v) in _mapping(path, top["set"][1], "set").items()}
    if ("grid" in top) == ("random" in top):
        raise SpecError(f"{path}:1:1: grid or random: give exactly one")
    if "grid" in top:
        axes = {k: _grid_values(path, v, k)
                for k, (_, v) in _mapping(path, top["grid"][1], "grid").items()}
        if not axes:
            raise SpecError(f"{_where(path, top['grid'][1])}: grid: no keys")
        size = math.prod(len(v) for v in axes.values())
        if size > MAX_POINTS:  # before a point is built
            raise SpecError(f"{_where(path, top['grid'][1])}: grid: "
                            f"{' x '.join(str(len(v)) for v in axes.values())} = {size} points; "
                            f"at most {MAX_POINTS}")
        points = [{}]
        for k, values in axes.items():
            points = [dict(p, **{k: v}) for p in points for v in values]
        keys = list(axes)
    else:
        r = _mapping(path, top["random"][1], "random")
        for k, (knode, _) in r.items():
            if k not in ("samples", "seed", "keys"):
                raise SpecError(f"{_where(path, knode)}: random.{k}: unknown key "
                                "(samples, seed, keys)")
        if "samples" not in r or "keys" not in r:
            raise SpecError(f"{_where(path, top['random'][1])}: random: needs samples and keys")
        samples = _count(path, r["samples"][1], "random.samples")
        seed = _count(path, r["seed"][1], "random.seed", 0, 2**63) if "seed" in r else 0
        samplers = {k: _random_sampler(path, v, k)
                    for k, (_, v) in _mapping(path, r["keys"][1], "random.keys").items()}
        rng = random.Random(seed)
        points = [{k: s(rng) for k, s in samplers.items()} for _ in range(samples)]
        keys = list(samplers)
    plot = {"value": "ok"}
    if "plot" in top:
        for k, (knode, v) in _mapping(path, top["plot"][1], "plot").items():
            if k != "value":
                raise SpecError(f"{_where(path, knode)}: plot.{k}: unknown key (value)")
            value = _value(v)
            groups = screwing_report.CRITERIA_GROUPS
            if value != "ok" and not (isinstance(value, str) and "." in value and
                                      value.split(".", 1)[0] in groups):
                raise SpecError(f"{_where(path, v)}: plot.value: expected ok or a criterion's "
                                f"column of results.csv (a name in {', '.join(groups)}, such as "
                                f"no_slip.max_friction_ratio), got {value!r}")
            plot["value"] = value
    timeout = 600
    if "timeout_s" in top:
        timeout = _number(path, top["timeout_s"][1], "timeout_s")
        if not 0 < timeout <= MAX_TIMEOUT_S:
            raise SpecError(f"{_where(path, top['timeout_s'][1])}: timeout_s: expected a number "
                            f"of seconds in (0, {MAX_TIMEOUT_S}], got {timeout!r}")
    return {"scenario": scenario, "fixed": fixed, "keys": keys, "points": points, "plot": plot,
            "timeout_s": timeout}


def overrides_of(spec, point):
    """The --set strings of a point: the spec's fixed keys, then the point's."""
    return [_override(k, v) for k, v in {**spec["fixed"], **point}.items()]


# ---- One point, on a worker ----

RUN_IN = ("worker", "process")


def _failed(message):
    return {"status": FAILED, "message": message, "criteria": None, "files": {}}


def _criteria_or_why(compute):
    try:
        return compute()
    except (ValueError, KeyError, IndexError) as e:
        return {"ok": False, "why": f"criteria: {e}"}


POINT_FILES = ("log.csv", "scenario.yaml", "summary.json", "report.html")


def _point_result(summary, criteria, out):
    """What a worker sends back: the run's files, its summary.json with the criteria and
    its report.html written again with them, without the 3D replay (three.js and every
    period's poses would make each point's page about 0.9 MB; the point's scenario.yaml
    runs it again with one)."""
    import handsim
    summary["criteria"] = criteria
    write_atomically(os.path.join(out, "summary.json"), json.dumps(summary, indent=2) + "\n")
    handsim.write_report(out, replay=False)
    files = {}
    for name in POINT_FILES:
        with open(os.path.join(out, name), "rb") as f:
            files[name] = f.read()
    return {"status": summary["status"], "message": summary["message"], "criteria": criteria,
            "files": files}


def _never_raises(point):
    """A point function that returns a failed point for any exception: an exception sent
    back through Dask is one more thing that can go wrong (a traceback that does not
    pickle leaves the client waiting for ever, distributed 2022.12)."""
    @functools.wraps(point)
    def wrapped(*args):
        try:
            return point(*args)
        except Exception as e:
            return _failed(f"{type(e).__name__}: {e}")
    return wrapped


@_never_raises
def run_point_here(scenario_yaml, label, timeout_s):
    """Runs one resolved scenario with handsim.run() in this process (a Dask worker's),
    writing into a temporary directory; `label` names it as its file. Returns what
    run_point() does. A crash takes the worker with it: Dask restarts the worker and
    tries the point again elsewhere, and records it failed (KilledWorker) after
    distributed.scheduler.allowed-failures tries."""
    import handsim
    with tempfile.TemporaryDirectory(prefix="handsim-point-") as tmp:
        out = os.path.join(tmp, "run")
        try:
            sc = handsim.parse_scenario(scenario_yaml, label)
            # The report is written once the criteria are in summary.json, without the
            # replay (_point_result), whose data is then not needed.
            result = handsim.run(sc, out, time_limit_s=timeout_s, report=False, replay=False)
        except TimeoutError:
            return _failed(f"timed out after {timeout_s:g} s")
        except (ValueError, OSError) as e:  # LoadError, OutputError
            return _failed(str(e))
        criteria = _criteria_or_why(lambda: handsim.criteria(result, sc))
        return _point_result(result["summary"], criteria, out)


@_never_raises
def run_point(handsim_exe, scenario_yaml, label, timeout_s):
    """Runs one resolved scenario as a `handsim run` process in a temporary directory of
    this machine; `label` names it in place of the temporary file. Returns {"status",
    "message", "criteria", "files": {name: bytes}}: status is the run's (completed,
    grasp_lost, diverged) or "failed" (bad input, a crash, a timeout). Never raises for a
    failed run."""
    with tempfile.TemporaryDirectory(prefix="handsim-point-") as tmp:
        scene = os.path.join(tmp, "scenario.yaml")
        with open(scene, "w") as f:
            f.write(scenario_yaml)
        out = os.path.join(tmp, "run")
        try:
            p = subprocess.run([handsim_exe, "run", scene, "--out", out, "--no-render", "--quiet",
                                "--no-replay"],
                               capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return _failed(f"timed out after {timeout_s:g} s")
        except OSError as e:
            return _failed(f"{handsim_exe}: {e.strerror}")
        if p.returncode < 0:
            return _failed(f"handsim run died of signal {signal.Signals(-p.returncode).name}")
        if not os.path.exists(os.path.join(out, "summary.json")):
            return _failed(p.stderr.strip() or f"exit {p.returncode}")
        criteria = _criteria_or_why(lambda: screwing_report.analyze(out))
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        result = _point_result(summary, criteria, out)
        # Its first line names the file run: the point, not this machine's temporary file.
        result["files"]["scenario.yaml"] = result["files"]["scenario.yaml"].replace(
            scene.encode(), label.encode(), 1)
        return result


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


# ---- The plot ----

def plot(out, spec, rows):
    """heatmap.png for two swept keys, plot.png for one; nothing for more."""
    keys, value = spec["keys"], spec["plot"]["value"]
    if len(keys) not in (1, 2) or not rows:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def number(r, k):
        try:
            return float(r[k])
        except (KeyError, TypeError, ValueError):
            return math.nan

    def val(r):
        v = r.get(value, "")
        if v in ("True", "False"):
            return 1.0 if v == "True" else 0.0
        return number(r, value)

    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)
    name = os.path.basename(spec["scenario"])
    if len(keys) == 1:
        pts = sorted((number(r, keys[0]), val(r)) for r in rows)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-")
        ax.set_xlabel(keys[0])
        ax.set_ylabel(value)
        target = "plot.png"
    else:
        xs = sorted({number(r, keys[0]) for r in rows})
        ys = sorted({number(r, keys[1]) for r in rows})
        grid = len(xs) * len(ys) == len(rows)
        if grid:
            import numpy as np
            z = np.full((len(ys), len(xs)), np.nan)
            for r in rows:
                z[ys.index(number(r, keys[1])), xs.index(number(r, keys[0]))] = val(r)
            binary = value == "ok"
            im = ax.pcolormesh(_edges(xs), _edges(ys), z, shading="flat",
                               cmap="RdYlGn" if binary else "viridis",
                               vmin=0 if binary else None, vmax=1 if binary else None)
            if binary and len(xs) <= 15 and len(ys) <= 15:
                for r in rows:  # why a point fails, in its cell
                    why = _why(r)
                    if why:
                        ax.text(number(r, keys[0]), number(r, keys[1]), why, ha="center",
                                va="center", fontsize=7)
        else:
            im = ax.scatter([number(r, keys[0]) for r in rows], [number(r, keys[1]) for r in rows],
                            c=[val(r) for r in rows], cmap="viridis")
        cb = fig.colorbar(im, ax=ax)
        cb.set_label("met (1) or not (0); a failing cell says why" if value == "ok" else value)
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
        target = "heatmap.png"
    what = "every criterion met" if value == "ok" else value
    ax.set_title(f"{name}: {what}, {len(rows)} points")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_atomically(os.path.join(out, target), buf.getvalue())
    return target


# Short names of the criteria, for a failing cell of the heatmap.
_SHORT = {"tracking": "track", "no_slip": "slip", "force_tracking": "force", "solver": "solver",
          "forces": "forces"}


def _why(row):
    """'' for a point that meets every criterion, else its status or failed criteria."""
    if str(row.get("ok")) == "True":
        return ""
    if row["status"] != "completed":
        return {"grasp_lost": "lost"}.get(row["status"], row["status"])
    return "\n".join(v for k, v in _SHORT.items() if str(row.get(k + ".ok")) == "False")


def _edges(v):
    """Cell edges around sorted centres, for pcolormesh."""
    if len(v) == 1:
        return [v[0] - 0.5, v[0] + 0.5]
    mids = [(a + b) / 2 for a, b in zip(v, v[1:])]
    return [2 * v[0] - mids[0]] + mids + [2 * v[-1] - mids[-1]]


# ---- The index page ----

_SORT_SCRIPT = """
for (const th of document.querySelectorAll("th")) th.addEventListener("click", () => {
  const table = th.closest("table"), body = table.tBodies[0], k = th.cellIndex;
  const up = th.dataset.order !== "up";
  for (const other of table.querySelectorAll("th")) delete other.dataset.order;
  th.dataset.order = up ? "up" : "down";
  const key = (row) => {
    const text = row.cells[k].textContent, x = parseFloat(text);
    return isNaN(x) ? text : x;
  };
  const rows = [...body.rows].sort((a, b) => {
    const x = key(a), y = key(b);
    const c = typeof x === typeof y ? (x < y ? -1 : x > y ? 1 : 0) : typeof x === "number" ? -1 : 1;
    return up ? c : -c;
  });
  for (const r of rows) body.appendChild(r);
});
"""


def write_index(out, spec, rows, figure):
    """DIR/index.html: one page that opens with no network: the plot, and a row per
    point (its keys, status, what failed, message) linking its report; a click on a
    column's head sorts by it."""
    from html import escape
    keys = spec["keys"]
    ok = sum(1 for r in rows if str(r.get("ok")) == "True")
    failed = sum(1 for r in rows if r["status"] == FAILED)
    parts = [
        "<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n<title>",
        escape(f"sweep of {os.path.basename(spec['scenario'])}"), "</title>\n<style>\n"
        "body { font: 14px/1.4 system-ui, sans-serif; margin: 24px; color: #222; }\n"
        "table { border-collapse: collapse; } td, th { padding: 2px 8px; text-align: left; }\n"
        "th { cursor: pointer; border-bottom: 1px solid #999; user-select: none; }\n"
        "th[data-order=up]::after { content: ' \\25b2'; } "
        "th[data-order=down]::after { content: ' \\25bc'; }\n"
        "tr:nth-child(even) td { background: #f4f4f6; } .pass { color: #11803a; } "
        ".fail { color: #c0262d; } img { max-width: 100%; }\n</style>\n</head>\n<body>\n",
        f"<h1>{escape(os.path.basename(spec['scenario']))}: {len(rows)} points</h1>\n",
        f"<p>{ok} meet every criterion, {failed} failed to run. Keys: "
        f"{escape(', '.join(keys))}. The table as CSV: <a href='results.csv'>results.csv</a>."
        "</p>\n"]
    if figure:
        with open(os.path.join(out, figure), "rb") as f:
            data = base64.b64encode(f.read()).decode()
        parts.append(f"<img alt='{escape(figure)}' src='data:image/png;base64,{data}'>\n")
    parts.append("<table>\n<thead><tr><th>point</th>" +
                 "".join(f"<th>{escape(k)}</th>" for k in keys) +
                 "<th>status</th><th>criteria</th><th>why</th><th>message</th></tr></thead>\n"
                 "<tbody>\n")
    for r in rows:
        point = f"{int(r['point']):04d}"
        link = (f"<a href='{escape(r['dir'])}/report.html'>{point}</a>"
                if r.get("dir") else point)
        met = str(r.get("ok")) == "True"
        parts.append(
            f"<tr><td>{link}</td>" + "".join(f"<td>{escape(str(r.get(k, '')))}</td>" for k in keys) +
            f"<td>{escape(r['status'])}</td><td class='{'pass' if met else 'fail'}'>"
            f"{'met' if met else 'not met'}</td><td>{escape(_why(r).replace(chr(10), ', '))}</td>"
            f"<td>{escape(str(r.get('message', '')))}</td></tr>\n")
    parts.append(f"</tbody>\n</table>\n<script>{_SORT_SCRIPT}</script>\n</body>\n</html>\n")
    write_atomically(os.path.join(out, "index.html"), "".join(parts))


# ---- The sweep ----

class Progress:
    def __init__(self, total, done, enabled):
        self.total, self.done, self.failed, self.enabled = total, done, 0, enabled
        self.t0 = time.monotonic()
        self.started = done

    def update(self, failed):
        self.done += 1
        self.failed += failed
        if not self.enabled:
            return
        width = 40
        filled = int(width * self.done / max(self.total, 1))
        rate = (self.done - self.started) / max(time.monotonic() - self.t0, 1e-9)
        left = (self.total - self.done) / rate if rate > 0 else 0
        sys.stderr.write(f"\r[{'#' * filled}{' ' * (width - filled)}] {self.done}/{self.total}"
                         f" points, {self.failed} failed, {left:.0f} s left ")
        sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")


def resolved_points(spec, todo):
    """Each point's resolved scenario (every key checked before anything runs)."""
    import handsim
    texts = {}
    for i in todo:
        sc = handsim.load_scenario(spec["scenario"], overrides_of(spec, spec["points"][i]))
        texts[i] = sc.resolved_yaml()
    return texts


def label_of(spec, index):
    sets = " ".join(f"--set {s}" for s in overrides_of(spec, spec["points"][index]))
    return f"{spec['scenario']} {sets} (sweep point {index:04d})"


def sweep(spec_path, out, handsim_exe, scheduler=None, workers=None, progress=True,
          run_in="worker"):
    """Runs the sweep; returns (rows, plot file). Points already in results.csv (not
    failed) are not run again. run_in: "worker" (handsim.run in the worker's process) or
    "process" (a `handsim run` process per point)."""
    if run_in not in RUN_IN:
        raise ValueError(f"run_in: expected one of {', '.join(RUN_IN)}, got {run_in!r}")
    spec = load_spec(spec_path)
    done_rows = check_out(out, spec)
    finished = {int(r["point"]): r for r in done_rows if r["status"] != FAILED}
    todo = [i for i in range(len(spec["points"])) if i not in finished]
    rows = dict(finished)
    bar = Progress(len(spec["points"]), len(finished), progress)
    if todo:
        # The cluster starts (its workers' interpreters boot) while this thread resolves
        # the points; a point that does not resolve ends the sweep before any runs.
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as starter:
            starting = starter.submit(_connect, scheduler, workers, run_in)
            try:
                texts = resolved_points(spec, todo)
            except BaseException:
                try:
                    _disconnect(*starting.result())
                except Exception:  # the cluster did not start either: the point's error counts
                    pass
                raise
            client, cluster = starting.result()
        try:
            create_out(out, spec)
            futures = {}
            for i in todo:
                args = (texts[i], label_of(spec, i), spec["timeout_s"])
                f = client.submit(*((run_point_here,) + args if run_in == "worker" else
                                    (run_point, handsim_exe) + args),
                                  key=f"handsim-point-{i:04d}-{_hash(texts[i])}", pure=False)
                futures[f] = i
            # Each future hands itself to this queue when it ends, however it ends (a
            # result, an error, a lost worker); waiting on it with a timeout lets the
            # table be written while no point finishes.
            ended = queue.SimpleQueue()
            for f in futures:
                f.add_done_callback(ended.put)
            written, unwritten = time.monotonic(), False
            for _ in range(len(futures)):
                while True:
                    try:
                        f = ended.get(timeout=RESULTS_EVERY_S)
                        break
                    except queue.Empty:
                        if unwritten:
                            write_results(out, list(rows.values()))
                            written, unwritten = time.monotonic(), False
                i = futures[f]
                try:
                    result = f.result()
                except Exception as e:  # the worker died running it too often, or worse
                    result = _failed(_why_lost(e))
                if result["files"]:
                    store_point(out, i, result["files"])
                rows[i] = result_row(i, spec, spec["points"][i], result)
                unwritten = True
                # At most twice a second, and at most half a second after a point ends: a
                # stop loses at most that much of the table, and those points run again
                # on resuming.
                if time.monotonic() - written >= RESULTS_EVERY_S:
                    write_results(out, list(rows.values()))
                    written, unwritten = time.monotonic(), False
                bar.update(result["status"] == FAILED)
        finally:
            _disconnect(client, cluster)
    bar.close()
    create_out(out, spec)  # a sweep with nothing to run: new and empty, or finished
    ordered = [rows[i] for i in sorted(rows)]
    write_results(out, ordered)
    figure = plot(out, spec, ordered)
    write_index(out, spec, ordered, figure)
    return ordered, figure


def _why_lost(e):
    """A point's message when Dask gave up on it."""
    from distributed import KilledWorker
    if isinstance(e, KilledWorker):
        return ("the worker running it died each time it was tried (a crash; with --run-in "
                "process, its signal is recorded)")
    return f"{type(e).__name__}: {e}"


def _connect(scheduler, workers, run_in):
    """(client, the local cluster or None)."""
    from distributed import Client, LocalCluster
    if scheduler is not None:
        return Client(scheduler, timeout=30), None
    # Points run in the workers' processes: a worker process per core, so that they run
    # in parallel and a crash takes only its worker (Dask restarts it). Points run as
    # handsim processes: the workers are threads of this process, which start in a
    # fraction of a second.
    import dask
    # A worker holds only the point it runs, so that a crash counts against that point
    # alone (Dask's default sends a worker a second one to queue).
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=run_in == "worker", dashboard_address=None)
    return Client(cluster), cluster


def _disconnect(client, cluster):
    client.close()
    if cluster is not None:
        cluster.close()


def _hash(text):
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="handsim sweep",
        description="Runs a scenario at every point of a sweep spec (docs/sweeps.md) on a Dask "
                    "cluster: DIR/results.csv, DIR/points/NNNN/, DIR/heatmap.png. A sweep into a "
                    "DIR that holds the same points resumes: finished points are not run again, "
                    "failed ones are.",
        epilog="Exit: 0 every point ran (whatever its criteria), 1 some point failed to run, "
               "2 bad input or an unusable DIR.")
    ap.add_argument("spec", help="the sweep spec (YAML)")
    ap.add_argument("--out", required=True, metavar="DIR", help="output directory")
    ap.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a running Dask scheduler "
                    "(default: a local cluster, one worker per core)")
    ap.add_argument("--workers", type=int, metavar="N",
                    help=f"workers of the local cluster, at most {MAX_WORKERS} (default: cores)")
    ap.add_argument("--run-in", choices=RUN_IN, default="worker",
                    help="where a point runs: in the worker's process (default; a crash "
                         "restarts the worker) or as a handsim run process of its own")
    ap.add_argument("--handsim", default=os.environ.get("HANDSIM_EXE", "handsim"), metavar="PATH",
                    help="with --run-in process: the handsim executable the workers run (the "
                         "same path on every worker)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    if a.workers is not None and not 1 <= a.workers <= MAX_WORKERS:
        ap.error(f"--workers must be in [1, {MAX_WORKERS}], got {a.workers}")
    try:
        rows, figure = sweep(a.spec, a.out, a.handsim, a.scheduler, a.workers,
                             progress=not a.quiet and sys.stderr.isatty(), run_in=a.run_in)
    except KeyboardInterrupt:
        print(f"\nhandsim sweep: interrupted; the same command resumes it in {a.out}",
              file=sys.stderr)
        return 130
    except SpecError as e:
        print(f"handsim sweep: {e}", file=sys.stderr)
        return 2
    except ValueError as e:  # handsim.LoadError: a point's key, with the CLI's message
        print(f"{e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"handsim sweep: {e}", file=sys.stderr)
        return 2
    failed = sum(1 for r in rows if r["status"] == FAILED)
    ok = sum(1 for r in rows if str(r["ok"]) == "True")
    if not a.quiet:
        print(f"{a.spec}: {len(rows)} points, {ok} meet every criterion, {failed} failed to run"
              f" -> {os.path.join(a.out, 'results.csv')}" + (f", {figure}" if figure else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    # Through the package, so that the workers get run_point by reference to
    # handsim.sweep (which they import) rather than as __main__'s, pickled by value.
    from handsim import sweep as _sweep
    sys.exit(_sweep.main())
