"""handsim sweep: every point once, the same through a Dask cluster of separate worker
processes as run serially, a killed worker losing nothing, resuming, failures recorded,
and spec mistakes reported with their place."""

import csv
import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import pytest

from handsim import sweep as sweep_module

TIMING = sweep_module.TIMING_COLUMNS | {"message"}
HERE = pathlib.Path(__file__).resolve().parent


def spec_file(tmp_path, source, body, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(f"scenario: {source / 'scenes/screwing.yaml'}\n" + body)
    return p


def run_sweep(handsim_exe, spec, out, *extra, check=True):
    p = subprocess.run([handsim_exe, "sweep", str(spec), "--out", str(out), "--quiet", *extra],
                       capture_output=True, text=True, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError(f"sweep exit {p.returncode}: {p.stderr}")
    return p


def rows_of(out):
    with open(out / "results.csv") as f:
        return list(csv.DictReader(f))


def without(d, keys):
    return {k: v for k, v in d.items() if k not in keys}


def log_without_timing(path):
    with open(path) as f:
        return [without(r, {"solve_us"}) for r in csv.DictReader(f)]


def summary_without_timing(path):
    with open(path) as f:
        s = json.load(f)
    for k in ("wall_s", "real_time_factor", "controller_s", "render_s", "criteria_s"):
        s.pop(k)
    for k in ("solve_us_median", "solve_us_max"):
        s["criteria"]["solver"].pop(k)
    return s


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """A dask scheduler and workers on 127.0.0.1, each a process of its own."""

    def __init__(self, tmp_path, workers=2, preload=None, allowed_failures=None, env=None):
        self.port = free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        # PYTHONPATH: the package, for the workers to import; the preload's settings.
        env = dict(os.environ, **(env or {}))
        if allowed_failures is not None:  # tries of a point whose worker dies, less one
            env["DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES"] = str(allowed_failures)
        # As docs/sweeps.md asks of a cluster: a worker holds only the point it runs.
        env["DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION"] = "1.0"
        self.logs = tmp_path / "dask-logs"
        self.logs.mkdir()
        self.scheduler = self._start(["scheduler", "--host", "127.0.0.1", "--port",
                                      str(self.port), "--no-dashboard"], "scheduler", env)
        self._wait_for_port()
        self.workers = [self._start(["worker", self.address, "--nthreads", "1", "--nworkers", "1",
                                     "--no-dashboard", "--name", f"w{k}"] +
                                    (["--preload", str(preload)] if preload else []),
                                    f"worker{k}", env)
                        for k in range(workers)]
        self._wait_for_workers(workers)

    def _start(self, args, name, env):
        log = open(self.logs / f"{name}.log", "w")
        # Debian's dask command (python3-distributed), with this interpreter.
        return subprocess.Popen([sys.executable, "/usr/bin/dask"] + args, stdout=log,
                                stderr=subprocess.STDOUT, env=env, start_new_session=True)

    def _wait_for_port(self):
        for _ in range(300):
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", self.port)) == 0:
                    return
            time.sleep(0.1)
        raise RuntimeError("the dask scheduler did not start")

    def _wait_for_workers(self, n):
        from distributed import Client
        with Client(self.address, timeout=30) as c:
            c.wait_for_workers(n, timeout=60)

    def close(self):
        for p in self.workers + [self.scheduler]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in self.workers + [self.scheduler]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    yield c
    c.close()


GRID = """grid:
  object.mass: [0.08, 0.1, 0.14]
  object.friction: [0.6, 1.0]
"""


def test_a_cluster_of_worker_processes_gives_the_serial_sweep(tmp_path, source, handsim_exe,
                                                              cluster):
    spec = spec_file(tmp_path, source, GRID)
    run_sweep(handsim_exe, spec, tmp_path / "cluster", "--scheduler", cluster.address)
    run_sweep(handsim_exe, spec, tmp_path / "serial", "--workers", "1")
    a, b = rows_of(tmp_path / "cluster"), rows_of(tmp_path / "serial")
    assert [r["point"] for r in a] == [str(k) for k in range(6)]
    assert [(r["object.mass"], r["object.friction"]) for r in a] == [
        (m, f) for m in ("0.08", "0.1", "0.14") for f in ("0.6", "1.0")]
    assert all(r["status"] == "completed" for r in a)
    assert [without(r, TIMING) for r in a] == [without(r, TIMING) for r in b]
    for r in a:
        d = r["dir"]
        assert log_without_timing(tmp_path / "cluster" / d / "log.csv") == \
            log_without_timing(tmp_path / "serial" / d / "log.csv")
        assert summary_without_timing(tmp_path / "cluster" / d / "summary.json") == \
            summary_without_timing(tmp_path / "serial" / d / "summary.json")
        assert (tmp_path / "cluster" / d / "scenario.yaml").read_text() == \
            (tmp_path / "serial" / d / "scenario.yaml").read_text()
    # The points are the scenario with their keys set.
    with open(tmp_path / "serial" / "points/0005/scenario.yaml") as f:
        import yaml
        sc = yaml.safe_load(f)
    assert sc["object"]["mass"] == 0.14 and sc["object"]["friction"] == 1.0
    assert (tmp_path / "cluster" / "heatmap.png").stat().st_size > 1000
    # The index links each point's report, which shows the point's criteria.
    index = (tmp_path / "cluster" / "index.html").read_text()
    assert "src='data:image/png;base64," in index
    for k in range(6):
        assert f"<a href='points/{k:04d}/report.html'>{k:04d}</a>" in index
        report = (tmp_path / "cluster" / f"points/{k:04d}/report.html").read_text()
        assert "Criteria: <span class='pass'>every one met</span>" in report
        # Kept small: no 3D replay, and a note on how to get one.
        assert "<script" not in report and "runs it again with one" in report


def wait_until(condition, process, what, timeout_s=300):
    """Polls condition() while process runs; fails, killing it, if it ends first or the
    condition does not hold within timeout_s (a bound for a broken build, not a timing
    the test relies on: the gates below decide what has run when it holds)."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if process.poll() is not None or time.monotonic() > deadline:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
            raise AssertionError(f"{what}: not reached (exit {process.poll()})")
        time.sleep(0.02)


def gated_handsim(tmp_path, handsim_exe, free_runs):
    """A handsim whose runs after the first free_runs wait while the returned gate file
    exists: a sweep stopped then has finished exactly free_runs points."""
    gate, runs = tmp_path / "gate", tmp_path / "gate.runs"
    gate.touch()
    runs.mkdir()
    fake = tmp_path / "gated-handsim"
    fake.write_text(f"""#!/bin/sh
n=0
while ! mkdir "{runs}/$n" 2>/dev/null; do n=$((n + 1)); done
if [ "$n" -ge {free_runs} ]; then
  i=0
  while [ -e "{gate}" ] && [ "$i" -lt 15000 ]; do sleep 0.02; i=$((i + 1)); done
fi
exec "{handsim_exe}" "$@"
""")
    fake.chmod(0o755)
    return fake, gate


def test_a_killed_worker_loses_and_duplicates_nothing(tmp_path, source, handsim_exe):
    # Two points run; then each worker waits inside its third point until the gate opens,
    # and one of them is killed there.
    gate = tmp_path / "gate"
    gate.touch()
    (tmp_path / "gate.runs").mkdir()
    cluster = Cluster(tmp_path, preload=HERE / "gated_worker_preload.py",
                      env={"HANDSIM_TEST_GATE": str(gate), "HANDSIM_TEST_FREE_RUNS": "2"})
    try:
        spec = spec_file(tmp_path, source, "grid:\n  object.mass: {from: 0.06, to: 0.17, num: 12}\n")
        out = tmp_path / "out"
        p = subprocess.Popen([handsim_exe, "sweep", str(spec), "--out", str(out), "--quiet",
                              "--scheduler", cluster.address], stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
        wait_until(lambda: (out / "results.csv").exists() and len(rows_of(out)) == 2 and
                   len(list((tmp_path / "gate.runs").glob("waiting-*"))) == 2, p,
                   "two points finished and both workers inside a third")
        os.killpg(cluster.workers[0].pid, signal.SIGKILL)
        gate.unlink()
        assert p.wait(timeout=300) == 0, p.stderr.read()
    finally:
        cluster.close()
    rows = rows_of(out)
    assert sorted(int(r["point"]) for r in rows) == list(range(12))
    assert all(r["status"] == "completed" for r in rows)
    assert sorted(os.listdir(out / "points")) == [f"{k:04d}" for k in range(12)]


def test_a_stopped_sweep_resumes_without_rerunning_what_finished(tmp_path, source, handsim_exe):
    spec = spec_file(tmp_path, source, "grid:\n  object.mass: {from: 0.06, to: 0.2, num: 8}\n")
    out = tmp_path / "out"
    fake, gate = gated_handsim(tmp_path, handsim_exe, free_runs=3)
    how = ["--run-in", "process", "--handsim", str(fake), "--workers", "1"]
    p = subprocess.Popen([handsim_exe, "sweep", str(spec), "--out", str(out), "--quiet", *how],
                         start_new_session=True)
    # The fourth point waits at the gate: the table shows the three before it.
    wait_until(lambda: (out / "results.csv").exists() and len(rows_of(out)) == 3, p,
               "three points in results.csv")
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    gate.unlink()
    before = {r["point"]: os.stat(out / r["dir"] / "log.csv").st_mtime_ns for r in rows_of(out)}
    assert len(before) == 3
    run_sweep(handsim_exe, spec, out, *how)
    rows = rows_of(out)
    assert sorted(int(r["point"]) for r in rows) == list(range(8))
    for k, t in before.items():
        assert os.stat(out / f"points/{int(k):04d}/log.csv").st_mtime_ns == t, k
    assert not [n for n in os.listdir(out / "points") if n.startswith(".")]
    # Done: a third run runs nothing and changes nothing.
    snapshot = (out / "results.csv").read_text()
    run_sweep(handsim_exe, spec, out, *how)
    assert (out / "results.csv").read_text() == snapshot


def test_a_point_that_crashes_its_worker_or_hangs_is_recorded_and_the_rest_run(
        tmp_path, source, handsim_exe):
    # Workers whose handsim.run dies of SIGSEGV on one point's scenario (the preload), as
    # a crash in the simulator would take the worker's process with it.
    cluster = Cluster(tmp_path, preload=HERE / "crashing_worker_preload.py", allowed_failures=1)
    try:
        spec = spec_file(tmp_path, source, "timeout_s: 3\ngrid:\n"
                         "  object.mass: [0.1, 0.12]\n  duration: [3, 1000]\n")
        p = run_sweep(handsim_exe, spec, tmp_path / "out", "--scheduler", cluster.address,
                      check=False)
        # The workers died and were restarted; both are there to take more.
        from distributed import Client
        with Client(cluster.address, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
    finally:
        cluster.close()
    assert p.returncode == 1, p.stderr
    rows = {(r["object.mass"], r["duration"]): r for r in rows_of(tmp_path / "out")}
    assert len(rows) == 4
    assert rows[("0.1", "3")]["status"] == "completed", rows[("0.1", "3")]["message"]
    assert rows[("0.1", "3")]["ok"] == "True"
    for d in ("3", "1000"):
        assert rows[("0.12", d)]["status"] == "failed"
        assert "the worker running it died each time" in rows[("0.12", d)]["message"]
        assert rows[("0.12", d)]["dir"] == ""
    assert rows[("0.1", "1000")]["status"] == "failed"
    assert rows[("0.1", "1000")]["message"] == "timed out after 3 s"
    assert sorted(os.listdir(tmp_path / "out" / "points")) == ["0000"]
    index = (tmp_path / "out" / "index.html").read_text()
    assert "<a href='points/0000/report.html'>0000</a>" in index
    assert "<tr><td>0002</td><td>0.12</td><td>3</td><td>failed</td>" in index


def test_a_point_whose_process_crashes_or_hangs_is_recorded_and_the_rest_run(
        tmp_path, source, handsim_exe):
    # A handsim that dies of SIGSEGV on one point's scenario and never ends on another's,
    # for the sweep to survive.
    fake = tmp_path / "crashing-handsim"
    fake.write_text("#!/bin/sh\nif grep -q 'mass: 0.12$' \"$2\"; then kill -SEGV $$; fi\n"
                    "if grep -q '^duration: 1000$' \"$2\"; then exec sleep 600; fi\n"
                    f"exec {handsim_exe} \"$@\"\n")
    fake.chmod(0o755)
    spec = spec_file(tmp_path, source, "timeout_s: 3\ngrid:\n"
                     "  object.mass: [0.1, 0.12]\n  duration: [3, 1000]\n")
    p = run_sweep(str(fake), spec, tmp_path / "out", "--handsim", str(fake), "--run-in",
                  "process", check=False)
    assert p.returncode == 1, p.stderr
    rows = {(r["object.mass"], r["duration"]): r for r in rows_of(tmp_path / "out")}
    assert len(rows) == 4
    assert rows[("0.1", "3")]["status"] == "completed" and rows[("0.1", "3")]["ok"] == "True"
    assert rows[("0.12", "3")]["status"] == "failed"
    assert "SIGSEGV" in rows[("0.12", "3")]["message"]
    assert rows[("0.1", "1000")]["status"] == "failed"
    assert "timed out after 3 s" in rows[("0.1", "1000")]["message"]
    assert rows[("0.12", "3")]["dir"] == ""


@pytest.mark.parametrize("body,message", [
    ("grid:\n  object.mass: [0.1]\nflavour: x\n", r"spec\.yaml:4:1: flavour: unknown key"),
    ("grid:\n  object.mass: {from: 0.1, to: 0.2}\n", r"spec\.yaml:3:16: grid\.object\.mass: missing num"),
    ("grid:\n  object.mass: {from: 0.1, to: 0.2, num: 0}\n",
     r"spec\.yaml:3:42: grid\.object\.mass\.num: expected a whole number"),
    ("random:\n  samples: 4\n  keys:\n    object.mass: {normal: [0, 1]}\n",
     r"spec\.yaml:5:19: random\.keys\.object\.mass\.normal: unknown kind"),
    ("grid:\n  object.mass: [0.1]\nrandom: {samples: 2, keys: {}}\n", r"grid or random: give exactly one"),
    # Bounded before anything is built: 10^10 points took 24 GB before the kernel killed it.
    ("grid:\n  object.mass: {from: 0.1, to: 0.2, num: 100000}\n"
     "  object.friction: {from: 0.5, to: 1, num: 100000}\n",
     r"spec\.yaml:3:3: grid: 100000 x 100000 = 10000000000 points; at most 100000"),
    ("grid:\n  object.mass: !!python/object:os.system [0.1]\n",
     r"spec\.yaml:3:16: the tag tag:yaml\.org,2002:python/object:os\.system is not plain "
     r"YAML"),
    ("timeout_s: 0\ngrid:\n  object.mass: [0.1]\n",
     r"spec\.yaml:2:12: timeout_s: expected a number of seconds in \(0, 86400\], got 0"),
    ("plot: {value: nosuch}\ngrid:\n  object.mass: [0.1]\n",
     r"spec\.yaml:2:15: plot.value: expected ok or a criterion's column"),
])
def test_a_mistake_in_the_spec_names_its_place(tmp_path, source, handsim_exe, body, message):
    spec = spec_file(tmp_path, source, body)
    p = run_sweep(handsim_exe, spec, tmp_path / "out", check=False)
    assert p.returncode == 2
    import re
    assert re.search(message, p.stderr), p.stderr
    assert not (tmp_path / "out").exists()


def test_a_spec_refused_before_any_point_runs_leaves_nothing_behind(tmp_path, source,
                                                                    handsim_exe):
    out = tmp_path / "out"
    spec = spec_file(tmp_path, source, "grid:\n  object.colour: [red]\n")
    p = run_sweep(handsim_exe, spec, out, check=False)
    assert p.returncode == 2 and "object.colour" in p.stderr
    missing = tmp_path / "missing.yaml"
    missing.write_text("scenario: nowhere.yaml\ngrid:\n  object.mass: [0.1]\n")
    p = run_sweep(handsim_exe, missing, out, check=False)
    assert p.returncode == 2 and "nowhere.yaml: cannot open file" in p.stderr, p.stderr
    unreachable = spec_file(tmp_path, source, "grid:\n  object.mass: [0.1]\n", "later.yaml")
    p = run_sweep(handsim_exe, unreachable, out, "--scheduler", f"tcp://127.0.0.1:{free_port()}",
                  check=False)
    assert p.returncode == 2, p.stderr
    p = run_sweep(handsim_exe, "/dev/zero", out, check=False)
    assert p.returncode == 2 and "/dev/zero: more than 1048576 bytes" in p.stderr, p.stderr
    assert not out.exists()
    # The corrected spec runs into the same directory.
    run_sweep(handsim_exe, unreachable, out, "--workers", "1")
    assert [r["status"] for r in rows_of(out)] == ["completed"]


def test_workers_are_bounded(tmp_path, source, handsim_exe):
    spec = spec_file(tmp_path, source, "grid:\n  object.mass: [0.1]\n")
    p = run_sweep(handsim_exe, spec, tmp_path / "out", "--workers", "1000000", check=False)
    assert p.returncode == 2 and "--workers must be in [1, 256], got 1000000" in p.stderr
    assert not (tmp_path / "out").exists()


def test_an_interrupted_sweep_says_how_to_resume_it(tmp_path, source, handsim_exe):
    spec = spec_file(tmp_path, source, "grid:\n  object.mass: [0.1, 0.12, 0.14]\n")
    out = tmp_path / "out"
    fake, gate = gated_handsim(tmp_path, handsim_exe, free_runs=1)
    p = subprocess.Popen([handsim_exe, "sweep", str(spec), "--out", str(out), "--quiet",
                          "--run-in", "process", "--handsim", str(fake), "--workers", "1"],
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    wait_until(lambda: (out / "results.csv").exists() and len(rows_of(out)) == 1, p,
               "one point in results.csv")
    p.send_signal(signal.SIGINT)
    gate.unlink()  # the point at the gate ends, and its worker with it
    _, err = p.communicate(timeout=300)
    assert p.returncode == 130, err
    assert f"handsim sweep: interrupted; the same command resumes it in {out}" in err
    assert "Traceback" not in err


def test_the_output_directory_is_never_taken_over(tmp_path, source, handsim_exe):
    spec = spec_file(tmp_path, source, "grid:\n  object.mass: [0.1]\n")
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    p = run_sweep(handsim_exe, spec, other, check=False)
    assert p.returncode == 2 and "not a sweep's directory" in p.stderr
    assert os.listdir(other) == ["notes.txt"]
    run_sweep(handsim_exe, spec, tmp_path / "out")
    spec2 = spec_file(tmp_path, source, "grid:\n  object.mass: [0.2]\n", name="spec2.yaml")
    p = run_sweep(handsim_exe, spec2, tmp_path / "out", check=False)
    assert p.returncode == 2 and "holds a sweep of other points" in p.stderr


def test_random_samples_are_reproducible(tmp_path, source):
    body = ("random:\n  samples: 5\n  seed: 7\n  keys:\n    object.mass: {uniform: [0.05, 0.2]}\n"
            "    sensors.seed: {integers: [1, 100]}\n")
    a = sweep_module.load_spec(spec_file(tmp_path, source, body))
    b = sweep_module.load_spec(spec_file(tmp_path, source, body, name="again.yaml"))
    assert a["points"] == b["points"] and len(a["points"]) == 5
    assert all(0.05 <= p["object.mass"] <= 0.2 and 1 <= p["sensors.seed"] <= 100
               for p in a["points"])
    c = sweep_module.load_spec(spec_file(tmp_path, source, body.replace("seed: 7", "seed: 8"),
                                         name="other.yaml"))
    assert c["points"] != a["points"]
