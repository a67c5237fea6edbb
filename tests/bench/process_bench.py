#!/usr/bin/env python3
"""Whole `handsim run` processes of two (or more) builds, interleaved, on one scene.

usage: process_bench.py HANDSIM [HANDSIM...] [--scene FILE] [--pairs N] [--render]

Runs each executable in turn, N rounds (default 15), each into a fresh directory, and
prints per executable the median and minimum wall time of the process, and per
executable after the first the median of its per-round ratio to the first (the machine's
speed drifts between minutes, so a ratio within a round is what to read). Headless
(--no-render) unless --render.
"""
import argparse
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
    a = p.parse_args()
    times = {h: [] for h in a.handsim}
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        for _ in range(a.pairs):
            for h in a.handsim:
                shutil.rmtree(out, ignore_errors=True)
                cmd = [h, "run", a.scene, "--out", str(out), "--quiet"]
                if not a.render:
                    cmd.append("--no-render")
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True)
                times[h].append(time.perf_counter() - t0)
    first = a.handsim[0]
    for h in a.handsim:
        v = times[h]
        line = f"{h}: median {1000 * statistics.median(v):.1f} ms, min {1000 * min(v):.1f} ms"
        if h != first:
            ratio = statistics.median(x / y for x, y in zip(v, times[first]))
            line += f", per-round ratio to the first: median {ratio:.3f}"
        print(line)


if __name__ == "__main__":
    main()
