"""handsim from Python: the grasp-force solvers, scenarios and runs, and sweeps.

    import handsim
    r = handsim.gfo.SigmaSolver().solve(positions, normals, mu, wrench, mass)
    sc = handsim.load_scenario("scenes/screwing.yaml", overrides={"object.mass": 0.2})
    run = handsim.run(sc)            # run["summary"]: summary.json; run["log"]: arrays

docs/python.md describes every call. The compiled part (_core) is built by CMake into
build/python/handsim/ beside these files; scripts run from the source tree (tools/) use
only the pure-Python modules (screwing_report, sweep).
"""

import json as _json
import os as _os
import sys as _sys

try:
    import numpy as _numpy  # noqa: F401  the solvers, runs and criteria need it
except ImportError:
    raise ImportError("handsim needs numpy (Debian: python3-numpy, which /usr/bin/python3 "
                      "finds)") from None

try:
    from handsim import _core
except ImportError as _e:  # the source tree, or a build without HANDSIM_PYTHON
    _core = None
    _core_error = _e

__all__ = ["gfo", "load_scenario", "parse_scenario", "run", "criteria", "Scenario", "LoadError",
           "OutputError", "WriteError", "__version__"]


def __getattr__(name):
    if name in __all__ and _core is None:
        raise ImportError(f"handsim.{name} needs the compiled module, which is not importable "
                          f"here ({_core_error}); build handsim and use PYTHONPATH=build/python")
    raise AttributeError(f"module 'handsim' has no attribute '{name}'")


def _override(key, value):
    """One --set KEY=VALUE from a Python value: JSON is YAML, so numbers, lists, dicts,
    booleans and strings keep their type; a str is taken as YAML text as it is."""
    if not isinstance(key, str):
        raise ValueError(f"overrides: a key is a str such as 'object.mass', got {key!r}")
    if isinstance(value, str):
        return f"{key}={value}"
    try:
        return f"{key}={_json.dumps(value, allow_nan=False)}"
    except (TypeError, ValueError):
        raise ValueError(f"overrides[{key!r}]: a {type(value).__name__} has no YAML form (give a "
                         "finite number, a str, a bool, or a list or dict of them)") from None


def _overrides(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [_override(k, v) for k, v in overrides.items()]
    if isinstance(overrides, (str, bytes)):
        raise ValueError(f"overrides: expected a dict or a list of 'KEY=VALUE' strings, got the "
                         f"{type(overrides).__name__} {overrides[:60]!r} (write [{overrides[:60]!r}])")
    items = list(overrides)  # "KEY=VALUE" strings, as the command line's
    for o in items:
        if not isinstance(o, str):
            raise ValueError(f"overrides: expected 'KEY=VALUE' strings, got {o!r}")
    return items


def _path(path, what="path"):
    """A file name as the C++ side takes it: a str, or an os.PathLike or bytes that
    decodes to one."""
    p = _os.fspath(path)
    if isinstance(p, bytes):
        try:
            p = p.decode()
        except UnicodeDecodeError:
            raise ValueError(f"{what}: {p!r} is not UTF-8: pass the name as a str") from None
    return p


if _core is not None:
    gfo = _core.gfo
    _sys.modules[__name__ + ".gfo"] = gfo  # import handsim.gfo works too
    Scenario = _core.Scenario
    LoadError = _core.LoadError
    OutputError = _core.OutputError
    WriteError = _core.WriteError
    __version__ = _core.__version__

    def load_scenario(path, overrides=None):
        """Loads and validates a scenario file. `overrides`: {key: value} with the keys of
        `handsim run --set` (a str value is YAML text), or a list of "KEY=VALUE" strings.
        Raises LoadError with the CLI's message (file:line:col: key ...: what)."""
        return _core._load_scenario(_path(path), _overrides(overrides))

    def parse_scenario(text, name="<string>", overrides=None):
        """The same from YAML text; `name` stands for the file in messages."""
        return _core._parse_scenario(text, name, _overrides(overrides))

    def run(scenario, out=None, *, force=False, render=False, force_method=None,
            time_limit_s=None, report=True, replay=True):
        """Runs a scenario. Returns {"summary": summary.json as a dict, "log": {column:
        numpy array} (text columns as str arrays, blank cells NaN), "out": the directory
        or None}. Writes nothing unless `out` is given; then it writes what `handsim run`
        does (with `render`, frames and video too), replacing a previous run there only
        with `force`.

        force_method(contacts, wrench, previous) -> (m, 3) array or None: called in place
        of the grasp controller's solver every control period (docs/python.md).

        time_limit_s: the run raises TimeoutError, writing nothing, once it has taken this
        much wall time. report=False: no report.html in `out` (write_report() writes it
        later). replay=False: no replay.json in `out`, and so no 3D replay in its page."""
        if render and out is None:
            raise ValueError("render=True needs out: frames, snapshots and the video are files")
        if isinstance(scenario, (str, bytes)) or hasattr(scenario, "__fspath__"):
            scenario = load_scenario(scenario)
        if time_limit_s is not None and not time_limit_s > 0:
            raise ValueError(f"time_limit_s: expected a positive number, got {time_limit_s!r}")
        try:
            return _core._run(scenario, None if out is None else _path(out, "out"), force,
                              render, force_method, time_limit_s or 0.0, report, replay)
        except OutputError as e:  # the command line's words for the option
            message = str(e).replace("(use --force to replace it)", "(force=True replaces it)")
            if message == str(e):
                raise
            raise OutputError(message) from None

    def write_report(run_dir, replay=True):
        """Writes run_dir/report.html again from the run's files, as `handsim report`
        does; replay=False leaves out the
        3D replay. Raises OutputError when run_dir is not a run handsim wrote."""
        _core._write_report(_path(run_dir, "run_dir"), bool(replay))

    def criteria(run, scenario=None):
        """The task's criteria (docs/screwing-task.md) of a grasp run: `run` is what
        handsim.run() returned (its summary's "criteria", which the run computed), or a
        run's directory (computed again from its files, with the limits of its
        scenario.yaml). `scenario` is not needed. Raises ValueError for a run without
        criteria (not the grasp controller's), OutputError for a directory that is not a
        run."""
        if isinstance(run, dict):
            c = run.get("summary", {}).get("criteria")
            if not isinstance(c, dict):
                raise ValueError("this run has no criteria: only a run of the grasp "
                                 "controller has them")
            return c
        try:
            return _json.loads(_core._run_criteria(_path(run, "run")))
        except OutputError as e:
            if "has no task criteria" in str(e):
                raise ValueError(str(e)) from None
            raise
