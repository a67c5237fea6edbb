#!/usr/bin/env python3
"""Whole `handsim run` processes of two (or more) builds, interleaved, on one scene.

usage: process_bench.py HANDSIM [HANDSIM...] [--scene FILE] [--pairs N] [--render]
                        [--frames none|png]

Runs each executable in turn, N rounds (default 15), each into a fresh directory, and
prints per executable the median and minimum wall time of the process and the range of
its runs' real-time factors (summary.json: simulated time over the run's own wall time,
start-up and the files after it left out), and per executable after the first the median
of its per-round ratio to the first (the machine's speed drifts between minutes, so a
ratio within a round is what to read). Headless (--no-render) unless --render or
--frames.
"""
import argparse
import json
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("handsim", nargs="+")
    p.add_argument("--scene", default=str(pathlib.Path(__file__).resolve().parents[2] /
                                          "scenes/screwing.yaml"))
    p.add_argument("--pairs", type=int, default=15)
    p.add_argument("--render", action="store_true")
    p.add_argument("--frames", choices=("none", "png"))
    a = p.parse_args()
    times = {h: [] for h in a.handsim}
    factors = {h: [] for h in a.handsim}
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        for _ in range(a.pairs):
            for h in a.handsim:
                shutil.rmtree(out, ignore_errors=True)
                cmd = [h, "run", a.scene, "--out", str(out), "--quiet"]
                if a.frames:
                    cmd += ["--frames", a.frames]
                elif not a.render:
                    cmd.append("--no-render")
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True)
                times[h].append(time.perf_counter() - t0)
                factors[h].append(json.loads((out / "summary.json").read_text())["real_time_factor"])
    first = a.handsim[0]
    for h in a.handsim:
        v = times[h]
        line = (f"{h}: median {1000 * statistics.median(v):.1f} ms, min {1000 * min(v):.1f} ms;"
                f" real-time factor {min(factors[h]):.2f}-{max(factors[h]):.2f}, median"
                f" {statistics.median(factors[h]):.2f}")
        if h != first:
            ratio = statistics.median(x / y for x, y in zip(v, times[first]))
            line += f", per-round ratio to the first: median {ratio:.3f}"
        print(line)


if __name__ == "__main__":
    main()
