"""One point of a sweep, run on a worker: in its process (handsim.run) or as a `handsim
run` process of its own, its files and criteria sent back."""

import functools
import json
import os
import signal
import subprocess
import tempfile

from handsim import screwing_report
from handsim.screwing_report import write_atomically


FAILED = "failed"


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
