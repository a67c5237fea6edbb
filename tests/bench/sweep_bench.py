#!/usr/bin/python3
"""Sweep throughput: N headless screwing variants (the box's mass over a range)
  serial   run one after another with `handsim run`;
  1 worker the same N points as one `handsim sweep --workers 1`: one after another, with
           what a sweep adds per point (its criteria, the files sent back, the table);
  sweep    `handsim sweep` on the local cluster, one worker per core;
  parallel the serial runs, as many at a time as there are cores, with nothing between
           them: how far this machine's cores bring N runs down, with no scheduler.
The four alternate for --rounds rounds; printed per round: the wall times and the ratios
of the sweep and of the parallel runs to the serial runs.

    tests/bench/sweep_bench.py build/handsim [--points 200] [--rounds 2] [--run-in worker|process]
"""

import argparse
import os
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.normpath(os.path.join(HERE, "..", "..", "scenes", "screwing.yaml"))


def masses(n):
    return [round(0.05 + 0.25 * k / (n - 1), 9) for k in range(n)]


def run_args(exe, tmp, k, m):
    return [exe, "run", SCENE, "--no-render", "--quiet", "--out", os.path.join(tmp, f"run-{k}"),
            "--set", f"object.mass={m}"]


def serial(exe, n, tmp):
    t0 = time.perf_counter()
    for k, m in enumerate(masses(n)):
        subprocess.run(run_args(exe, tmp, k, m), check=False, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def parallel(exe, n, tmp, jobs):
    """The serial runs, `jobs` processes at a time, each started as soon as one ends."""
    from concurrent.futures import ThreadPoolExecutor
    t0 = time.perf_counter()
    with ThreadPoolExecutor(jobs) as pool:
        list(pool.map(lambda km: subprocess.run(run_args(exe, tmp, *km), check=False,
                                                stdout=subprocess.DEVNULL),
                      enumerate(masses(n))))
    return time.perf_counter() - t0


def swept(exe, n, tmp, workers, run_in):
    spec = os.path.join(tmp, "spec.yaml")
    with open(spec, "w") as f:
        f.write(f"scenario: {SCENE}\ngrid:\n  object.mass: {masses(n)}\n")
    out = os.path.join(tmp, "sweep")
    args = [exe, "sweep", spec, "--out", out, "--quiet", "--run-in", run_in]
    if workers:
        args += ["--workers", str(workers)]
    t0 = time.perf_counter()
    subprocess.run(args, check=True)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("handsim")
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--workers", type=int)
    ap.add_argument("--run-in", default="worker", choices=("worker", "process"))
    a = ap.parse_args()
    exe = os.path.abspath(a.handsim)
    print(f"{a.points} screwing variants, {os.cpu_count()} cores, points run in the "
          f"{a.run_in}:")
    for r in range(a.rounds):
        times = []
        for run in (lambda tmp: serial(exe, a.points, tmp),
                    lambda tmp: swept(exe, a.points, tmp, 1, a.run_in),
                    lambda tmp: swept(exe, a.points, tmp, a.workers, a.run_in),
                    lambda tmp: parallel(exe, a.points, tmp, a.workers or os.cpu_count())):
            with tempfile.TemporaryDirectory() as tmp:
                times.append(run(tmp))
        s, one, w, p = times
        print(f"  round {r + 1}: serial {s:6.1f} s, 1 worker {one:6.1f} s, sweep {w:6.1f} s,"
              f" parallel {p:6.1f} s; sweep / serial {w / s:.3f}, sweep / 1 worker"
              f" {w / one:.3f}, parallel / serial {p / s:.3f}")


if __name__ == "__main__":
    main()
