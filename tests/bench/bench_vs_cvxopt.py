#!/usr/bin/python3
"""Speed of handsim's grasp-force solve against CVXOPT solving the exact problem, measured
in one run on the same grasp; and, from the Google Benchmark binary in the same run, the
cost of a cold solve against building W+ alone.

    tests/bench/bench_vs_cvxopt.py [--build build] [--rounds 7] [GRASP.yaml ...]

The two sides are timed in interleaved rounds: each round times handsim (`handsim solve
--method both --repeat`, median per solve) and then CVXOPT (median per solve), and its
ratio is taken within the round, so that a change of the machine's load between the two
moves both. Printed per grasp: the ratios' minimum and median over the rounds, each side's
median time over the rounds, and the norms (the sigma method is sub-optimal by design).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../oracle"))
import grasp_oracle  # noqa: E402
import numpy as np  # noqa: E402
from cvxopt import solvers  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def time_cvxopt(grasp, repeat):
    """Median times per solve from the contacts to the forces, and of coneqp alone; status
    and forces of the last solve.

    From contacts: W, G, h built with numpy and solved, as a controller using cvxopt would
    do for each new grasp; handsim's cold solve also starts from the contacts. coneqp
    alone: its matrices prebuilt, the conservative figure.
    """
    opts = grasp_oracle.options()
    full, alone = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        P, q, G, h, dims, A, b = grasp_oracle.build(grasp)
        t1 = time.perf_counter()
        sol = solvers.coneqp(P, q, G, h, dims, A, b, options=opts)
        t2 = time.perf_counter()
        full.append((t2 - t0) * 1e6)
        alone.append((t2 - t1) * 1e6)
    x = None if sol["x"] is None else np.array(sol["x"]).ravel()
    return statistics.median(full), statistics.median(alone), sol["status"], x


def time_handsim(handsim, path, repeat):
    out = subprocess.run([handsim, "solve", path, "--method", "both", "--repeat", str(repeat),
                          "--json"], capture_output=True, text=True)
    if out.returncode not in (0, 3):
        sys.exit(f"handsim solve failed: {out.stderr}")
    return json.loads(out.stdout)


def spread(values):
    return f"min {min(values):,.1f}, median {statistics.median(values):,.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--rounds", type=int, default=7, help="interleaved rounds per grasp")
    ap.add_argument("--repeat", type=int, default=20000, help="handsim solves per round and method")
    ap.add_argument("--cvxopt-repeat", type=int, default=100, help="CVXOPT solves per round")
    ap.add_argument("grasps", nargs="*", default=[
        os.path.join(ROOT, "scenes/grasps/paper_example1.yaml"),
        os.path.join(ROOT, "scenes/grasps/paper_example2.yaml")])
    args = ap.parse_args()
    handsim = os.path.join(args.build, "handsim")

    for path in args.grasps:
        grasp = grasp_oracle.load_grasp(path)
        sigma_us, exact_us, full_us, alone_us = [], [], [], []
        for _ in range(args.rounds):
            both = time_handsim(handsim, path, args.repeat)
            full, alone, status, x = time_cvxopt(grasp, args.cvxopt_repeat)
            sigma_us.append(both["sigma"]["time_us"]["median"])
            exact_us.append(both["exact"]["time_us"]["median"])
            full_us.append(full)
            alone_us.append(alone)
        r, e = both["sigma"], both["exact"]
        ratio = lambda a, b: [x / y for x, y in zip(a, b)]
        med = statistics.median
        print(f"{os.path.basename(path)}: {args.rounds} interleaved rounds of {args.repeat} handsim"
              f" solves per method and {args.cvxopt_repeat} CVXOPT solves")
        print(f"  handsim sigma, cold       {med(sigma_us):10.3f} us/solve (median over rounds),"
              f" {r['iterations']} iterations, {r['status']}")
        print(f"  handsim exact             {med(exact_us):10.3f} us/solve, {e['iterations']}"
              f" iterations, {e['status']}")
        print(f"  cvxopt from contacts      {med(full_us):10.1f} us/solve, {status}")
        print(f"  cvxopt coneqp alone       {med(alone_us):10.1f} us/solve")
        print(f"  ratio cvxopt/sigma per round: {spread(ratio(full_us, sigma_us))} from contacts;"
              f" {spread(ratio(alone_us, sigma_us))} coneqp alone")
        print(f"  ratio cvxopt/exact per round: {spread(ratio(full_us, exact_us))} from contacts;"
              f" {spread(ratio(alone_us, exact_us))} coneqp alone")
        print(f"  ratio exact/sigma per round:  {spread(ratio(exact_us, sigma_us))}")
        if x is not None:
            exact = float(np.linalg.norm(x))
            print(f"  norms: sigma {r['norm']:.4f}, handsim exact {e['norm']:.6f}, cvxopt"
                  f" {exact:.6f}, sub-optimality sigma/exact = {r['norm'] / e['norm']:.4f}")

    bench = os.path.join(args.build, "tests/bench/gfo_bench")
    if os.path.exists(bench):
        out = subprocess.run([bench, "--benchmark_format=json", "--benchmark_repetitions=10"],
                             capture_output=True, text=True, check=True)
        runs, per_eval = {}, {}
        for b in json.loads(out.stdout)["benchmarks"]:
            if b.get("run_type") != "iteration":
                continue
            if "PerEvaluation" in b["run_name"]:
                per_eval.setdefault(b["run_name"], []).append(b["ns_per_eval"])
            else:
                runs.setdefault(b["run_name"], []).append(b["real_time"])
        med = {k: statistics.median(v) for k, v in runs.items()}
        low = {k: min(v) for k, v in runs.items()}
        print("gfo_bench, 10 repetitions in one run (noise only adds time: the minimum is"
              " the steadier estimate):")
        for name in runs:
            print(f"  {name:28s} median {med[name]:8.1f} ns   min {low[name]:8.1f} ns")
        for label, t in (("median", med), ("min", low)):
            print(f"  Example 1 cold solve / building W+ alone = "
                  f"{t['BM_Example1Cold'] / t['BM_Example1PseudoInverse']:.2f} ({label})")
        print(f"  Example 1 cold / warm = {low['BM_Example1Cold'] / low['BM_Example1Warm']:.2f}"
              " (min)")
        print("  sigma method, ns per evaluation by contacts (min of 10), and / at 4 contacts:")
        for solver in ("BM_SigmaPerEvaluation", "BM_HandSigmaPerEvaluation"):
            sizes = sorted(int(k.split("/")[1]) for k in per_eval if k.split("/")[0] == solver)
            at = {m: min(per_eval[f"{solver}/{m}"]) for m in sizes}
            print(f"    {solver}: " + ", ".join(f"{m}: {at[m]:.1f} ({at[m] / at[4]:.2f})"
                                               for m in sizes))


if __name__ == "__main__":
    main()
