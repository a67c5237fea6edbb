#!/usr/bin/python3
"""Start-up: the whole headless screwing process against its stepping loop, and
`handsim --help`, in alternated runs.

    tests/bench/startup_bench.py [--build build] [--runs 10]

Prints the process's real-time factor (simulated time over the process's wall time, timed
from outside), the loop's (summary.json's real_time_factor), their ratio per run (min and
median), and the median and minimum time of `handsim --help`.
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--runs", type=int, default=10)
    args = ap.parse_args()
    exe = os.path.join(args.build, "handsim")
    scene = os.path.join(ROOT, "scenes", "screwing.yaml")
    process, loop, helps = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        for _ in range(args.runs):
            t0 = time.perf_counter()
            subprocess.run([exe, "run", scene, "--quiet", "--no-render", "--force", "--out", out],
                           check=True)
            t1 = time.perf_counter()
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            process.append(s["simulated_s"] / (t1 - t0))
            loop.append(s["real_time_factor"])
            t0 = time.perf_counter()
            subprocess.run([exe, "--help"], stdout=subprocess.DEVNULL, check=True)
            helps.append(time.perf_counter() - t0)
    ratio = [p / l for p, l in zip(process, loop)]
    med = statistics.median
    print(f"process real-time factor: min {min(process):.1f}, median {med(process):.1f}")
    print(f"loop real-time factor:    min {min(loop):.1f}, median {med(loop):.1f}")
    print(f"process / loop per run:   min {min(ratio):.3f}, median {med(ratio):.3f}")
    print(f"handsim --help:           median {1e3 * med(helps):.1f} ms, min {1e3 * min(helps):.1f} ms")


if __name__ == "__main__":
    main()
