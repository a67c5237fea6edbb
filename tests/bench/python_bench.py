#!/usr/bin/python3
"""The cost of calling the sigma method from Python, against the same solve in C++.

Per round, interleaved so that a change of the machine's load moves both sides:
  C++      `handsim solve FILE --repeat N --json` (its median time per cold solve);
  Python   handsim.gfo.SigmaSolver().solve(...) called N times (median over blocks of 32);
  batch    handsim.gfo.sigma_batch() on N copies of the grasp, divided by N.
Prints per side the median over rounds, and the ratios Python / C++ and batch / C++ per
round (min and median): the numbers docs/benchmarks.md reports.

    PYTHONPATH=build/python tests/bench/python_bench.py build/handsim [--rounds 7] [--repeat 20000]
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import handsim
from handsim import gfo

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE1 = os.path.join(HERE, "..", "..", "scenes", "grasps", "paper_example1.yaml")


def python_us(g, repeat):
    s = gfo.SigmaSolver(alpha=g["alpha"], dead_band=g["dead_band"],
                        max_iterations=g["max_iterations"])
    args = (g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"])
    samples = []
    for _ in range(repeat // 32):
        t0 = time.perf_counter()
        for _ in range(32):
            r = s.solve(*args)
            r["forces"]
        samples.append((time.perf_counter() - t0) / 32 * 1e6)
    return statistics.median(samples)


def batch_us(g, n):
    P = np.broadcast_to(g["positions"], (n,) + g["positions"].shape).copy()
    N = np.broadcast_to(g["normals"], (n,) + g["normals"].shape).copy()
    Q = np.broadcast_to(g["wrench"], (n, 6)).copy()
    t0 = time.perf_counter()
    r = gfo.sigma_batch(P, N, g["mu"], Q, g["mass"], alpha=g["alpha"], dead_band=g["dead_band"],
                        max_iterations=g["max_iterations"])
    dt = time.perf_counter() - t0
    assert (r["iterations"] == r["iterations"][0]).all()
    return dt / n * 1e6


def cpp_us(exe, repeat):
    out = subprocess.run([exe, "solve", EXAMPLE1, "--repeat", str(repeat), "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["time_us"]["median"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("handsim")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=20000)
    a = ap.parse_args()
    g = gfo.load_grasp(EXAMPLE1)
    cpp, py, batch = [], [], []
    for _ in range(a.rounds):
        cpp.append(cpp_us(a.handsim, a.repeat))
        py.append(python_us(g, a.repeat))
        batch.append(batch_us(g, a.repeat))
    med = statistics.median
    spread = lambda v: f"min {min(v):.2f}, median {med(v):.2f}"
    print(f"Example 1 (cold, 32 iterations), {a.rounds} interleaved rounds of {a.repeat} solves:")
    print(f"  C++ (handsim solve --repeat)  {med(cpp):7.3f} us/solve (median over rounds)")
    print(f"  Python SigmaSolver.solve      {med(py):7.3f} us/call")
    print(f"  Python sigma_batch            {med(batch):7.3f} us/grasp")
    print(f"  ratio Python / C++ per round: {spread([p / c for p, c in zip(py, cpp)])}")
    print(f"  ratio batch / C++ per round:  {spread([b / c for b, c in zip(batch, cpp)])}")
    print(f"  handsim {handsim.__version__}")


if __name__ == "__main__":
    main()
