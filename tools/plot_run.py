#!/usr/bin/python3
"""Plots of a run (python3-matplotlib), written to RUN_DIR/plots/:

    forces_finger<k>.png  desired against measured contact force of finger k, by default
                          the finger that breaks its contact (the paper's Fig. 6)
    iterations.png        grasp-force evaluations per control period (the paper's Fig. 7)
    pose.png              the box's height and yaw against the desired path and targets
    schedule.png          with regrasp events (finger gaiting): per finger, when it holds,
                          ramps its force out or in, and moves, under the box's yaw

    tools/plot_run.py RUN_DIR [--finger K]
"""

import argparse
import csv
import json
import math
import os

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402


def num(s):
    return float(s) if s != "" else math.nan


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)  # a crash never leaves half a picture under the real name


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--finger", type=int)
    args = ap.parse_args()
    with open(os.path.join(args.run, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(args.run, "scenario.yaml")) as f:
        sc = yaml.safe_load(f)
    events = sc.get("timeline") or []
    finger = args.finger or next((e["finger"] for e in events if e["event"] == "break"), 1)
    # The finger's colour in the frames (summary.json), its measured force a darker shade.
    try:
        with open(os.path.join(args.run, "summary.json")) as f:
            colour = json.load(f).get("finger_colors", {}).get(f"f{finger}")
    except (OSError, ValueError):
        colour = None
    colour = colour or "#0073b3"
    dark = "#" + "".join(f"{int(0.55 * int(colour[i:i + 2], 16)):02x}" for i in (1, 3, 5))
    out = os.path.join(args.run, "plots")
    os.makedirs(out, exist_ok=True)
    t = [float(r["t"]) for r in rows]

    def mark_events(ax):
        for e in events:
            ax.axvline(float(e["time"]), color="0.75", lw=0.8, zorder=0)

    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, comp in zip(axes, "xyz"):
        ax.plot(t, [num(r[f"f{finger}_des_{comp}"]) for r in rows], color=colour, lw=2.2,
                label="desired (the solver's)")
        ax.plot(t, [num(r[f"f{finger}_meas_{comp}"]) for r in rows], "--", color=dark, lw=1.0,
                label="measured (ODE)")
        ax.set_ylabel(f"F_{comp} (N)")
        mark_events(ax)
    mag = lambda r, kind: math.sqrt(sum(num(r[f"f{finger}_{kind}_{c}"]) ** 2 for c in "xyz"))
    axes[3].plot(t, [mag(r, "des") for r in rows], color=colour, lw=2.2, label="desired")
    axes[3].plot(t, [mag(r, "meas") for r in rows], "--", color=dark, lw=1.0, label="measured")
    axes[3].set_ylabel("|F| (N)")
    axes[3].set_xlabel("t (s)")
    mark_events(axes[3])
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title(f"{sc['name']}: contact force of finger {finger}, on the object, world frame")
    fig.tight_layout()
    save(fig, os.path.join(out, f"forces_finger{finger}.png"))

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.step(t, [int(r["iterations"]) for r in rows], where="post")
    ax.set_yscale("symlog", linthresh=10)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("evaluations of F(sigma)")
    ax.set_title("grasp-force iterations per control period (warm start)")
    mark_events(ax)
    fig.tight_layout()
    save(fig, os.path.join(out, "iterations.png"))

    g = sc["control"].get("grasp", {})
    yaw = lambda r, p: 2 * math.atan2(num(r[p + "qz"]), num(r[p + "qw"]))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    a1.plot(t, [100 * num(r["obj_z"]) for r in rows], label="box")
    a1.plot(t, [100 * num(r["des_z"]) for r in rows], "--", label="desired")
    if "target_position" in g:
        a1.axhline(100 * g["target_position"][2], color="0.5", lw=0.8, label="target")
    a1.set_ylabel("height (cm)")
    a1.legend(loc="upper left", fontsize=8)
    a2.plot(t, [math.degrees(yaw(r, "obj_")) for r in rows], label="box")
    a2.plot(t, [math.degrees(yaw(r, "des_")) if r["des_qw"] != "" else math.nan for r in rows], "--",
            label="desired")
    if "target_yaw_deg" in g:
        a2.axhline(g["target_yaw_deg"], color="0.5", lw=0.8, label="target")
    a2.set_ylabel("yaw (deg)")
    a2.set_xlabel("t (s)")
    for ax in (a1, a2):
        mark_events(ax)
    fig.tight_layout()
    save(fig, os.path.join(out, "pose.png"))
    if any(e["event"] == "regrasp" for e in events):
        schedule(rows, sc, t, yaw, mark_events, os.path.join(out, "schedule.png"))
    print(f"plots in {out}/")


def schedule(rows, sc, t, yaw, mark_events, path):
    """One row per finger: holding, ramping out (from its regrasp or break event, over
    break_ramp), moving (until its tip touches again), ramping in (squeeze_ramp after the
    touch); the box's yaw below."""
    g = sc["control"]["grasp"]
    ramp_out, ramp_in = float(g.get("break_ramp", 0.05)), float(g.get("squeeze_ramp", 0.1))
    fingers = sorted({int(k[1:].split("_")[0]) for k in rows[0] if k.endswith("_contact")})
    colours = {"holding": "#4c9a2a", "ramping": "#f0a030", "moving": "#c0392b"}
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True,
                                 gridspec_kw={"height_ratios": [len(fingers), 3]})
    end = t[-1]
    for row, k in enumerate(fingers):
        y = len(fingers) - 1 - row
        touches = [t[i] for i in range(1, len(rows))
                   if rows[i][f"f{k}_contact"] == "1" and rows[i - 1][f"f{k}_contact"] != "1"]
        lets_go = [float(e["time"]) for e in sc.get("timeline") or []
                   if e["event"] in ("regrasp", "break") and int(e["finger"]) == k]
        spans = []  # (start, end, what)
        first = touches[0] if touches else end
        spans.append((first, min(first + ramp_in, end), "ramping"))
        held_from = min(first + ramp_in, end)
        for go in lets_go:
            spans.append((held_from, go, "holding"))
            back = next((x for x in touches if x > go), end)
            spans += [(go, go + ramp_out, "ramping"), (go + ramp_out, back, "moving"),
                      (back, min(back + ramp_in, end), "ramping")]
            held_from = min(back + ramp_in, end)
        spans.append((held_from, end, "holding"))
        for a, b, what in spans:
            if b > a:
                a1.broken_barh([(a, b - a)], (y - 0.35, 0.7), color=colours[what])
    a1.set_yticks(range(len(fingers)))
    a1.set_yticklabels([f"f{k}" for k in reversed(fingers)])
    a1.set_title(f"{sc['name']}: contact schedule (green holds, orange ramps, red moves)")
    a2.plot(t, [math.degrees(yaw(r, "obj_")) for r in rows], label="box")
    a2.plot(t, [math.degrees(yaw(r, "des_")) if r["des_qw"] != "" else math.nan for r in rows], "--",
            label="desired")
    a2.set_ylabel("yaw (deg)")
    a2.set_xlabel("t (s)")
    a2.legend(loc="upper left", fontsize=8)
    for ax in (a1, a2):
        mark_events(ax)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
