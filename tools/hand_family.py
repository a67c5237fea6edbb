#!/usr/bin/env python3
"""Runs the lift-and-turn task for a family of hands make_hand.py draws, and tabulates
which (hand, object) pairs meet every criterion, and why the others do not.

  tools/hand_family.py --handsim build/handsim --seeds 20 --out DIR [--jobs 2]

For each seed 0..N-1, make_hand.py --seed K --scenes writes the hand and its scenes into
DIR/hands/seedK; handsim runs the scenes of OBJECTS headless into DIR/runs/seedK_OBJECT.
Nothing is tuned per hand but what make_hand.py writes. DIR/family.md gets one row per
pair (the hand's fingers x joints, pass or the failed criteria, and the causes: the run's
refusal or status, and its unplanned contacts by place) and the count that passed; the
same table is printed. Nothing is overwritten: DIR must not hold a family already.
"""
import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys

OBJECTS = ("cylinder", "sphere5", "box")
HERE = os.path.dirname(os.path.abspath(__file__))


def causes(summary):
    """Why a run failed, from its summary.json: its status, then its unplanned contacts
    grouped by kind, each with its places."""
    out = []
    if summary["status"] != "completed":
        out.append(f"{summary['status']}: {summary['message']}")
    kinds = {}
    for place, periods in sorted(summary["unplanned_contact_periods"]["by_place"].items()):
        if ".link" in place:
            kind = "link on object"
        elif place == "palm":
            kind = "palm on object"
        elif place.endswith("-palm"):
            kind = "finger on palm"
        elif place.endswith("-support"):
            kind = "finger on support"
        else:
            kind = "finger on finger"
        kinds.setdefault(kind, []).append(f"{place} {periods}")
    out += [f"{kind} ({', '.join(places)})" for kind, places in kinds.items()]
    return out


def run_pair(handsim, scene, out):
    """(passed, failed criteria, causes) of one run."""
    p = subprocess.run([handsim, "run", scene, "--no-render", "--no-replay", "--quiet",
                        "--out", out], capture_output=True, text=True)
    summary_path = os.path.join(out, "summary.json")
    if not os.path.exists(summary_path):
        # handsim's message, without its "handsim run: SCENE: " prefix.
        last = (p.stderr.strip().splitlines() or ["no output"])[-1]
        return False, [], [last.split(scene + ": ", 1)[-1]]
    with open(summary_path) as f:
        summary = json.load(f)
    failed = [group for group, result in summary.get("criteria", {}).items()
              if isinstance(result, dict) and result.get("ok") is False]
    return not failed, failed, [] if not failed else causes(summary) or ["no unplanned contact"]


def shape(urdf_path):
    """'fingers x joints per finger' of a drawn URDF."""
    with open(urdf_path) as f:
        text = f.read()
    fingers = len(re.findall(r'_abduct" type="revolute"', text))
    joints = len(re.findall(r'type="revolute"', text)) // fingers
    return f"{fingers}x{joints}"


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--handsim", required=True, help="the handsim executable")
    p.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1 (default 20)")
    p.add_argument("--out", required=True, help="directory to write into (made if missing)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    a = p.parse_args(argv)
    if not 1 <= a.seeds <= 1000 or not 1 <= a.jobs <= 64:
        p.error("--seeds must be 1 to 1000 and --jobs 1 to 64")
    table_path = os.path.join(a.out, "family.md")
    if os.path.exists(table_path):
        print(f"hand_family.py: {table_path} exists: not replaced", file=sys.stderr)
        return 1
    pairs = []
    for seed in range(a.seeds):
        hands = os.path.join(a.out, "hands", f"seed{seed}")
        made = subprocess.run([sys.executable, os.path.join(HERE, "make_hand.py"), "--seed",
                               str(seed), "--out", hands, "--scenes"],
                              capture_output=True, text=True)
        if made.returncode != 0:
            print(made.stderr, end="", file=sys.stderr)
            return 1
        for name in OBJECTS:
            pairs.append((seed, shape(os.path.join(hands, f"hand_seed{seed}.urdf")), name,
                          os.path.join(hands, f"seed{seed}_{name}.yaml"),
                          os.path.join(a.out, "runs", f"seed{seed}_{name}")))
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda q: run_pair(os.path.abspath(a.handsim), q[3], q[4]),
                                pairs))
    passed = sum(r[0] for r in results)
    lines = [f"{passed} of {len(pairs)} (hand, object) pairs meet every criterion "
             f"({100 * passed / len(pairs):.0f} %).", "",
             "| seed | hand | object | result | causes |", "|---|---|---|---|---|"]
    for (seed, hand, name, _, _), (ok, failed, why) in zip(pairs, results):
        result = "pass" if ok else ("fail: " + ", ".join(failed) if failed else "refused")
        lines.append(f"| {seed} | {hand} | {name} | {result} | {'; '.join(why)} |")
    text = "\n".join(lines) + "\n"
    tmp = table_path + ".part"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, table_path)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
