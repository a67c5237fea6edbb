"""handsim.load_scenario() and handsim.run(): the same scenario, log and summary as the
executable's, nothing written without `out`, and a force method of the user's in the loop."""

import csv
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

import handsim
from handsim import gfo

TIMING = {"wall_s", "real_time_factor", "controller_s", "render_s", "criteria_s"}


def cli_run(handsim_exe, scene, out, *sets):
    args = [handsim_exe, "run", str(scene), "--out", str(out), "--no-render", "--quiet"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True)
    with open(out / "log.csv") as f:
        rows = list(csv.DictReader(f))
    with open(out / "summary.json") as f:
        summary = json.load(f)
    return rows, summary


def test_a_run_in_memory_equals_the_executables_files(source, handsim_exe, tmp_path):
    scene = source / "scenes/screwing.yaml"
    rows, summary = cli_run(handsim_exe, scene, tmp_path / "cli", "object.mass=0.12")
    sc = handsim.load_scenario(scene, overrides={"object.mass": 0.12})
    r = handsim.run(sc)
    assert r["out"] is None
    log = r["log"]
    assert list(log) == list(rows[0])
    assert log["phase"].dtype.kind == "U" and log["t"].dtype == np.float64
    mine = rows_as_printed(log)
    assert len(mine) == len(rows)
    for a, b in zip(mine, rows):
        a.pop("solve_us"), b.pop("solve_us")
        assert a == b
    for k in summary:
        if k not in TIMING and k != "criteria":  # the criteria: below
            assert r["summary"][k] == summary[k], k
    # The criteria computed in memory are those of the files, to what the 10 digits log.csv
    # keeps of each number leave of a difference such as a tracking error.
    c_mem = handsim.criteria(r)
    c_file = handsim.criteria(str(tmp_path / "cli"))
    for c in (c_mem, c_file):
        for k in ("solve_us_median", "solve_us_max"):
            c["solver"].pop(k)
    assert_close(c_mem, c_file)
    assert c_mem["ok"]
    # A summary whose status is none of a run's words is refused, by name.
    bad = tmp_path / "cli" / "summary.json"
    summary_text = bad.read_text()
    bad.write_text(summary_text.replace('"status": "completed"', '"status": "finished"'))
    with pytest.raises(handsim.OutputError, match="status 'finished' is none of completed"):
        handsim.criteria(str(tmp_path / "cli"))


def assert_close(a, b, where="criteria"):
    """Equal, numbers to a relative 1e-6."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), where
        for k in a:
            assert_close(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert b == pytest.approx(a, rel=1e-6, abs=1e-8), where
    else:
        assert a == b, where


def rows_as_printed(log):
    """A log held as {column: numpy array} as rows of text cells, as log.csv prints them
    (%.10g, blank for NaN)."""
    cells = {c: [str(x) for x in v] if v.dtype.kind == "U" else
             ["" if np.isnan(x) else f"{x:.10g}" for x in v.tolist()] for c, v in log.items()}
    return [{c: cells[c][i] for c in cells} for i in range(len(log["t"]))]


def test_a_run_without_out_writes_nothing(source, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = handsim.run(str(source / "scenes/screwing.yaml"))
    assert r["summary"]["status"] == "completed"
    assert os.listdir(tmp_path) == []


def test_a_run_with_out_writes_what_the_executable_does(source, tmp_path):
    sc = handsim.load_scenario(source / "scenes/screwing.yaml")
    r = handsim.run(sc, out=tmp_path / "run")
    assert sorted(os.listdir(tmp_path / "run")) == [".handsim-run", "log.csv", "replay.json",
                                                      "report.html", "scenario.yaml",
                                                      "summary.json"]
    with open(tmp_path / "run" / "log.csv") as f:
        assert len(list(csv.DictReader(f))) == len(r["log"]["t"])
    # In Python's words: force=True, not the command line's --force.
    with pytest.raises(handsim.OutputError, match=r"holds a previous run \(force=True replaces "
                                                  r"it\)$"):
        handsim.run(sc, out=tmp_path / "run")
    handsim.run(sc, out=tmp_path / "run", force=True)


def test_overrides_are_the_command_lines(source, handsim_exe, tmp_path):
    scene = source / "scenes/screwing.yaml"
    cli_run(handsim_exe, scene, tmp_path / "cli", "object.mass=0.2",
            "control.grasp.solver=exact", "object.size=[0.05, 0.05, 0.07]")
    sc = handsim.load_scenario(scene, overrides={
        "object.mass": 0.2, "control.grasp.solver": "exact", "object.size": [0.05, 0.05, 0.07]})
    written = (tmp_path / "cli" / "scenario.yaml").read_text()
    assert written.split("\n", 1)[1] == sc.resolved_yaml()
    listed = handsim.load_scenario(scene, overrides=["object.mass=0.2"])
    assert yaml.safe_load(listed.resolved_yaml())["object"]["mass"] == 0.2


def test_overrides_that_are_not_key_values_raise_with_the_reason(source):
    scene = source / "scenes/screwing.yaml"
    with pytest.raises(ValueError, match=r"overrides: expected a dict or a list of 'KEY=VALUE' "
                                         r"strings, got the str 'object.mass=0.2'"):
        handsim.load_scenario(scene, overrides="object.mass=0.2")
    for value, kind in [(1j, "complex"), (float("nan"), "float"), ({1, 2}, "set")]:
        with pytest.raises(ValueError, match=rf"overrides\['object.mass'\]: a {kind} has no "
                                             "YAML form"):
            handsim.load_scenario(scene, overrides={"object.mass": value})
    with pytest.raises(ValueError, match=r"expected 'KEY=VALUE' strings, got 3"):
        handsim.load_scenario(scene, overrides=[3])
    # A file name that is not UTF-8 is named in the message, not dropped from it.
    with pytest.raises(handsim.LoadError, match=r"^\\xff\\xfe\.yaml: cannot open file"):
        gfo.load_grasp(b"\xff\xfe.yaml")
    with pytest.raises(ValueError, match="is not UTF-8: pass the name as a str"):
        handsim.load_scenario(b"\xff.yaml")


def test_a_bad_key_raises_the_executables_message(source, handsim_exe, tmp_path):
    scene = source / "scenes/screwing.yaml"
    cli = subprocess.run([handsim_exe, "run", str(scene), "--set", "object.colour=red",
                          "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert cli.returncode == 2
    with pytest.raises(handsim.LoadError) as e:
        handsim.load_scenario(scene, overrides={"object.colour": "red"})
    assert str(e.value) == cli.stderr.strip()
    # From text, named as a file beside the scene (its relative paths resolve from there).
    text = scene.read_text().replace("duration:", "duration: -1\nx_duration:", 1)
    with pytest.raises(handsim.LoadError, match=r"bad\.yaml:\d+:\d+: .*duration"):
        handsim.parse_scenario(text, str(source / "scenes/bad.yaml"))


class SigmaInPython:
    """The controller's sigma method (policy sigma) rebuilt from handsim.gfo: the weights
    kept per finger, cold ones by the method's rule M g / (mu_i m)."""

    def __init__(self, grasp):
        self.solver = gfo.SigmaSolver(alpha=grasp["alpha"], dead_band=grasp["dead_band"],
                                      max_iterations=grasp["max_iterations"])
        self.weights = {}
        self.calls, self.previous_ok = 0, True
        self.last = {}

    def __call__(self, contacts, wrench, previous):
        self.calls += 1
        p, n, mu, fingers = (contacts[k] for k in ("position", "normal", "mu", "finger"))
        m, mass = len(p), contacts["mass"]
        # previous: what this method gave each finger in the period before.
        for i, f in enumerate(fingers):
            want = self.last.get((self.calls - 1, int(f)))
            got = previous[i]
            self.previous_ok &= (np.all(np.isnan(got)) if want is None else
                                 np.array_equal(got, want))
        sigma0 = [self.weights.get(int(f), mass * 9.81 / (mu[i] * m)) for i, f in enumerate(fingers)]
        r = self.solver.solve(p, n, mu, wrench, mass, sigma0=sigma0)
        if r["status"] != "converged":
            return None
        for i, f in enumerate(fingers):
            self.weights[int(f)] = r["sigma"][i]
            self.last[(self.calls, int(f))] = r["forces"][i]
        # The forces apply the wrench (W F = Q).
        W = gfo.grasp_matrix(p)
        assert np.allclose(W @ r["forces"].ravel(), wrench, atol=1e-9)
        return r["forces"]


def test_the_sigma_method_rebuilt_in_python_flies_the_same_run(source):
    sc = handsim.load_scenario(source / "scenes/screwing.yaml",
                               overrides={"control.grasp.solver": "sigma"})
    grasp = yaml.safe_load(sc.resolved_yaml())["control"]["grasp"]
    method = SigmaInPython(grasp)
    mine = handsim.run(sc, force_method=method)["log"]
    builtin = handsim.run(sc)["log"]
    assert method.calls == np.count_nonzero(builtin["solve_status"] != "") and method.previous_ok
    assert set(mine["solver"][mine["solve_status"] != ""]) == {"user"}
    assert set(builtin["solver"][builtin["solve_status"] != ""]) == {"sigma"}
    for c in builtin:
        if c.endswith(("meas_x", "meas_y", "meas_z", "des_x", "des_z")) or c.startswith("obj_"):
            np.testing.assert_array_equal(mine[c], builtin[c], err_msg=c)


def test_a_method_that_gives_nothing_or_fails_is_handled(source, tmp_path):
    sc = handsim.load_scenario(source / "scenes/screwing.yaml")
    r = handsim.run(sc, force_method=lambda c, w, p: None)
    log = r["log"]
    assert set(log["solve_status"][log["solve_status"] != ""]) == {"not_given"}
    assert r["summary"]["solver_periods"]["user"] == 0

    def nan_forces(c, w, p):
        return np.full((len(c["position"]), 3), np.nan)
    log = handsim.run(sc, force_method=nan_forces)["log"]
    assert set(log["solve_status"][log["solve_status"] != ""]) == {"not_given"}
    assert np.all(np.isfinite(log["obj_z"]))

    # The error names the shape or type it got, not the whole value.
    with pytest.raises(ValueError, match=r"force_method: expected an array of shape \(4, 3\) or "
                                         r"None, got an array of shape \(2, 3\)$"):
        handsim.run(sc, force_method=lambda c, w, p: np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"or None, got an array of shape \(4, 100000\)$"):
        handsim.run(sc, force_method=lambda c, w, p: np.zeros((4, 100000)))
    with pytest.raises(ValueError, match=r"or None, got a dict$"):
        handsim.run(sc, force_method=lambda c, w, p: {"forces": 1})

    class Oops(Exception):
        pass

    def raises(c, w, p):
        raise Oops("from the method")
    with pytest.raises(Oops, match="from the method"):
        handsim.run(sc, out=tmp_path / "run", force_method=raises)
    assert not (tmp_path / "run").exists()
    assert os.listdir(tmp_path) == []


# The criteria check every method's forces: balanced against the planned wrench, inside
# the cones at the object's friction, given at all. An exact optimum at twice the planning
# friction leaves the cone, and the fingers slide off until the grasp is lost; 0.9 of the
# optimum leaves a tenth of the wrench unbalanced; None every period gives nothing.
def test_the_criteria_catch_a_method_that_leaves_the_cone_breaks_the_balance_or_gives_nothing(
        source):
    sc = handsim.load_scenario(source / "scenes/screwing.yaml")
    exact = handsim.gfo.ExactSolver()

    def optimum(c, w, scale=1.0):
        r = exact.solve(c["position"], c["normal"], c["mu"] * scale, w)
        return r["forces"] if r["status"] == "optimal" else None

    def forces(method):
        c = handsim.criteria(handsim.run(sc, force_method=method))
        assert not c["ok"]
        return c["forces"]
    balanced = handsim.criteria(handsim.run(sc, force_method=lambda c, w, p: optimum(c, w)))
    assert balanced["forces"]["ok"], balanced["forces"]
    assert balanced["forces"]["max_residual_force_N"] < 1e-9
    wide_run = handsim.run(sc, force_method=lambda c, w, p: optimum(c, w, 2.0))
    assert wide_run["summary"]["status"] == "grasp_lost"
    wide = handsim.criteria(wide_run)["forces"]
    assert wide["max_cone_excess_N"] > 0.1 and wide["max_cone_excess_t"] < wide_run["summary"]["grasp_lost_t"]
    short = forces(lambda c, w, p: None if optimum(c, w) is None else 0.9 * optimum(c, w))
    assert short["max_residual_force_N"] > 0.05 and short["max_cone_excess_N"] == 0
    nothing = forces(lambda c, w, p: None)
    assert nothing["not_given_periods"] > 200 and not nothing["ok"]


def test_the_documented_example_holds_the_box(source):
    """docs/examples/pyramid_force_method.py: the linearised-cone method in the loop."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "pyramid", source / "docs/examples/pyramid_force_method.py")
    pyramid = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(pyramid)
    sc = handsim.load_scenario(source / "scenes/screwing.yaml")
    method = pyramid.PyramidLeastSquares()
    worst = {"normal": np.inf, "ratio_over_mu": 0.0, "equilibrium": 0.0}

    def checked(contacts, wrench, previous):
        F = method(contacts, wrench, previous)
        n, mu = contacts["normal"], contacts["mu"]
        fn = np.sum(F * n, 1)
        ft = np.linalg.norm(F - fn[:, None] * n, axis=1)
        worst["normal"] = min(worst["normal"], fn.min())
        worst["ratio_over_mu"] = max(worst["ratio_over_mu"], np.max(ft / fn / mu))
        W = gfo.grasp_matrix(contacts["position"])
        worst["equilibrium"] = max(worst["equilibrium"], np.abs(W @ F.ravel() - wrench).max())
        return F
    r = handsim.run(sc, force_method=checked)
    c = handsim.criteria(r, sc)
    assert c["ok"], c
    assert method.calls > 200 and method.failures == 0
    # Every force is inside the pyramid, so inside the planning cone, above the floor, and
    # together they apply the wrench.
    assert worst["normal"] >= pyramid.MIN_NORMAL_N - 1e-6
    assert worst["ratio_over_mu"] <= 1 + 1e-6
    assert worst["equilibrium"] < 1e-6


def test_the_time_limit_interrupts_a_force_method_that_computes_too_long(source, tmp_path):
    sc = handsim.load_scenario(source / "scenes/screwing.yaml")
    calls = []

    def computes(contacts, wrench, previous):  # 30 s of Python on its first call
        calls.append(1)
        t = time.monotonic()
        while len(calls) == 1 and time.monotonic() - t < 30:
            pass

    with pytest.raises(TimeoutError, match=r"^stopped in force_method: over the time limit of "
                                           r"0\.5 s$"):
        handsim.run(sc, out=tmp_path / "run", force_method=computes, time_limit_s=0.5)
    assert calls == [1] and os.listdir(tmp_path) == []
    # Nothing is left pending for the next Python code: the same thread runs on.
    assert handsim.run(sc, time_limit_s=600)["summary"]["status"] == "completed"


def test_a_run_over_its_time_limit_raises_and_writes_nothing(source, tmp_path):
    sc = handsim.load_scenario(source / "scenes/screwing.yaml")
    with pytest.raises(TimeoutError, match=r"stopped at t = [0-9.]+ s: over the time limit "
                                           r"of 1e-09 s"):
        handsim.run(sc, out=tmp_path / "run", time_limit_s=1e-9)
    assert os.listdir(tmp_path) == []
    with pytest.raises(ValueError, match="time_limit_s: expected a positive number"):
        handsim.run(sc, time_limit_s=0)
    assert handsim.run(sc, time_limit_s=600)["summary"]["status"] == "completed"


def test_import_says_at_once_that_numpy_is_missing():
    # numpy made unimportable, as in an interpreter without Debian's python3-numpy.
    p = subprocess.run([sys.executable, "-c", "import sys; sys.modules['numpy'] = None; "
                        "import handsim"], capture_output=True, text=True)
    assert p.returncode == 1
    assert p.stderr.strip().endswith("ImportError: handsim needs numpy (Debian: python3-numpy, "
                                     "which /usr/bin/python3 finds)"), p.stderr


def test_the_readmes_python_block_runs(source, monkeypatch):
    text = (source / "README.md").read_text()
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(source)
    names = {}
    exec(compile(block, "README.md", "exec"), names)
    assert names["mine"]["summary"]["status"] == "completed"
    assert names["mine"]["summary"]["solver_periods"]["user"] > 200


def test_the_criteria_tool_says_what_it_does_and_exits_2_on_bad_input(source, tmp_path):
    tool = str(source / "tools/screwing_report.py")
    p = subprocess.run([sys.executable, tool, "--help"], capture_output=True, text=True)
    assert p.returncode == 0
    help_text = " ".join(p.stdout.split())
    assert "writes them into every grasp run's summary.json, and this prints them" in help_text
    assert "Exit 0 if the criteria (and the determinism, when given) hold, 1 if not, 2 on bad "\
        "input." in help_text, help_text
    p = subprocess.run([sys.executable, tool, str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.startswith("screwing_report: "), p.stderr
