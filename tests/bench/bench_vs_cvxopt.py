#!/usr/bin/python3
"""Speed of handsim's grasp-force solve against CVXOPT solving the exact problem, measured
in one run on the same grasp; and, from the Google Benchmark binary in the same run, the
cost of a cold solve against building W+ alone.

    tests/bench/bench_vs_cvxopt.py [--build build] [GRASP.yaml ...]

Prints per grasp: handsim's median time per solve for the sigma method and the exact
solver (`handsim solve --method both --repeat`), CVXOPT's median time per solve, the
ratios, and the norms (the sigma method is sub-optimal by design).
Ratios are what to compare: absolute times on a shared machine are not stable. Load on a
shared machine only adds time, and it moves CVXOPT's time more than handsim's, so the
ratio of the medians moves with it; the ratio of the minima (each side's fastest sample)
is printed too, as the steadier estimate.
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
    """Times per solve: medians (from contacts to forces, coneqp alone), minima (the same),
    status, forces.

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
    return ((statistics.median(full), statistics.median(alone)), (min(full), min(alone)),
            sol["status"], x)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--repeat", type=int, default=20000, help="handsim solves per grasp and method")
    ap.add_argument("--cvxopt-repeat", type=int, default=200)
    ap.add_argument("grasps", nargs="*", default=[
        os.path.join(ROOT, "scenes/grasps/paper_example1.yaml"),
        os.path.join(ROOT, "scenes/grasps/paper_example2.yaml")])
    args = ap.parse_args()
    handsim = os.path.join(args.build, "handsim")

    for path in args.grasps:
        out = subprocess.run([handsim, "solve", path, "--method", "both", "--repeat",
                              str(args.repeat), "--json"], capture_output=True, text=True)
        if out.returncode not in (0, 3):
            sys.exit(f"handsim solve failed: {out.stderr}")
        both = json.loads(out.stdout)
        r, e = both["sigma"], both["exact"]
        grasp = grasp_oracle.load_grasp(path)
        (full_us, alone_us), (full_min, alone_min), status, x = time_cvxopt(grasp, args.cvxopt_repeat)
        sigma_us = r["time_us"]["median"]
        exact_us = e["time_us"]["median"]
        print(f"{os.path.basename(path)}:")
        print(f"  handsim sigma, cold       {sigma_us:10.3f} us/solve (median, {args.repeat}"
              f" solves), {r['iterations']} iterations, {r['status']}")
        print(f"  handsim exact             {exact_us:10.3f} us/solve (median, {args.repeat}"
              f" solves), {e['iterations']} iterations, {e['status']}")
        print(f"  cvxopt from contacts      {full_us:10.1f} us/solve (median of"
              f" {args.cvxopt_repeat}), {status}")
        print(f"  cvxopt coneqp alone       {alone_us:10.1f} us/solve")
        print(f"  speed ratio cvxopt/sigma: {full_us / sigma_us:,.0f} from contacts,"
              f" {alone_us / sigma_us:,.0f} coneqp alone")
        print(f"  speed ratio cvxopt/exact: {full_us / exact_us:,.1f} from contacts,"
              f" {alone_us / exact_us:,.1f} coneqp alone; exact/sigma {exact_us / sigma_us:.1f}")
        exact_min = e["time_us"]["min"]
        print(f"  minima: handsim exact {exact_min:.3f} us, cvxopt {full_min:.1f} us from contacts,"
              f" {alone_min:.1f} us coneqp alone; ratio {full_min / exact_min:,.1f} from contacts,"
              f" {alone_min / exact_min:,.1f} coneqp alone")
        if x is not None:
            exact = float(np.linalg.norm(x))
            print(f"  norms: sigma {r['norm']:.4f}, handsim exact {e['norm']:.6f}, cvxopt"
                  f" {exact:.6f}, sub-optimality sigma/exact = {r['norm'] / e['norm']:.4f}")

    bench = os.path.join(args.build, "tests/bench/gfo_bench")
    if os.path.exists(bench):
        out = subprocess.run([bench, "--benchmark_format=json", "--benchmark_repetitions=10"],
                             capture_output=True, text=True, check=True)
        runs = {}
        for b in json.loads(out.stdout)["benchmarks"]:
            if b.get("run_type") == "iteration":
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


if __name__ == "__main__":
    main()
