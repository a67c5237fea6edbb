#!/usr/bin/python3
"""The screwing task's envelope: variants of scenes/screwing.yaml (friction, mass, turn,
which finger breaks and when), each run headless with the solver policies `sigma` and
`sigma_exact` side by side, judged by their own criteria (summary.json), as Markdown tables.

    tools/envelope.py --out DIR [--handsim build/handsim] [--jobs 2] [--quick]
                      [--set KEY=VALUE]...

Each run goes to DIR/<variant>-<policy>/ (DIR must not exist yet, or hold only an earlier
envelope: a run directory is replaced with --force). The tables go to stdout and to
DIR/envelope.md. A cell reads

    ok                 every criterion holds (run status, tracking, slip, force tracking,
                       solver)
    fails: A, B        the criteria that do not hold (see docs/screwing-task.md)
    lost t / diverged  the run's status, when it is not "completed"

followed by the periods whose forces the exact solver gave, when there are any. Exit 0
when every run ran (whatever its criteria), 1 if a run could not be started.
"""

import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src", "python"))
from handsim import screwing_report  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SCENE = os.path.join(ROOT, "scenes", "screwing.yaml")
POLICIES = ("sigma", "sigma_exact")
PARTS = ("tracking", "no_slip", "force_tracking", "solver")


def tables(quick):
    """(title, row label, column label, [(row, column, overrides)])."""
    mus = (0.4, 0.6, 1.0) if quick else (0.4, 0.45, 0.5, 0.6, 0.8, 1.0)
    masses = (0.05, 0.2) if quick else (0.05, 0.1, 0.2, 0.5, 1.0)
    turns = (22.5, 45.0) if quick else (22.5, 30.0, 37.5, 45.0)
    times = (1.0, 2.25) if quick else (1.0, 1.5, 2.0, 2.25)
    return [
        ("Friction and mass (finger 1 breaks at 1.5 s, turn pi/8)", "mu", "mass kg",
         [(mu, m, (f"object.friction={mu}", f"object.mass={m}")) for mu in mus for m in masses]),
        ("Friction and turn (0.1 kg)", "mu", "turn deg",
         [(mu, y, (f"object.friction={mu}", f"control.grasp.target_yaw_deg={y}"))
          for mu in mus for y in turns]),
        ("Which finger breaks, and when (0.1 kg, mu 0.6)", "finger", "break s",
         [(k, t, ("object.friction=0.6", f"timeline[3].finger={k}", f"timeline[3].time={t}"))
          for k in (1, 2, 3, 4) for t in times]),
    ]


def cell(run_dir, returncode):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return f"no summary (exit {returncode})"
    status = summary["status"]
    exact = summary.get("solver_periods", {}).get("exact", 0)
    tail = f"; exact {exact}" if exact else ""
    if status == "diverged":
        return "diverged" + tail
    c = screwing_report.analyze(run_dir)
    failed = [p for p in PARTS if not c.get(p, {}).get("ok", False)]
    if status == "grasp_lost":
        return f"lost {summary['grasp_lost_t']:.2f} s" + tail
    return ("ok" if not failed else "fails: " + ", ".join(failed)) + tail


def run_one(handsim, out, overrides):
    args = [handsim, "run", SCENE, "--quiet", "--force", "--no-render", "--out", out]
    for o in overrides:
        args += ["--set", o]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode == 2:  # bad input: the envelope asked for something the loader refuses
        raise RuntimeError(f"{' '.join(overrides)}: {p.stderr.strip()}")
    return cell(out, p.returncode)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="directory for the runs and envelope.md")
    ap.add_argument("--handsim", default=os.path.join(ROOT, "build", "handsim"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="a smaller grid")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a value for every run, as handsim run --set "
                         "(e.g. physics.friction=pyramid); repeatable")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    work = []
    for ti, (_, _, _, cells) in enumerate(tables(a.quick)):
        for row, col, overrides in cells:
            for policy in POLICIES:
                name = f"t{ti}-{row}-{col}-{policy}".replace(".", "_")
                work.append((ti, row, col, policy, os.path.join(a.out, name),
                             tuple(a.set) + overrides + (f"control.grasp.solver={policy}",)))
    results = {}
    try:
        with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
            futures = {pool.submit(run_one, a.handsim, w[4], w[5]): w for w in work}
            for done, fut in enumerate(concurrent.futures.as_completed(futures), 1):
                ti, row, col, policy, _, _ = futures[fut]
                results[ti, row, col, policy] = fut.result()
                print(f"\r{done}/{len(work)} runs", end="", file=sys.stderr, flush=True)
    except (OSError, RuntimeError) as e:
        print(f"\nenvelope: {e}", file=sys.stderr)
        return 1
    print(file=sys.stderr)
    lines = []
    for ti, (title, row_label, col_label, cells) in enumerate(tables(a.quick)):
        cols = sorted({c for _, c, _ in cells})
        rows = sorted({r for r, _, _ in cells})
        lines += [f"### {title}", "",
                  "| " + row_label + " \\ " + col_label + " | " +
                  " | ".join(f"{c}: {p}" for c in cols for p in POLICIES) + " |",
                  "|---" * (1 + len(cols) * len(POLICIES)) + "|"]
        for r in rows:
            lines.append(f"| {r} | " + " | ".join(results[ti, r, c, p] for c in cols
                                                  for p in POLICIES) + " |")
        lines.append("")
    text = "\n".join(lines)
    with open(os.path.join(a.out, "envelope.md"), "w") as f:
        f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
