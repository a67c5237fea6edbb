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
import hashlib
import os
import queue
import sys
import time

from handsim._sweep_page import plot, write_index
from handsim._sweep_point import FAILED, RUN_IN, _failed, run_point, run_point_here
from handsim._sweep_results import TIMING_COLUMNS  # noqa: F401 (handsim.sweep.TIMING_COLUMNS)
from handsim._sweep_results import check_out, create_out, result_row, store_point, write_results
from handsim._sweep_spec import SpecError, load_spec, overrides_of

MAX_WORKERS = 256        # a local cluster's workers
# s: results.csv is rewritten at most this often while points finish, and at most this
# long after one does.
RESULTS_EVERY_S = 0.5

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
