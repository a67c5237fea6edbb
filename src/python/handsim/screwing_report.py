"""The screwing task's criteria, computed from a run's log.csv and scenario.yaml, and
written into its summary.json (key "criteria", atomically).

    tools/screwing_report.py RUN_DIR [--cold COLD_RUN_DIR] [--repeat REPEAT_RUN_DIR]

0 the run's status (a lost grasp fails), 1 tracking, 2 no slip (friction ratio and the
fingertips' slip) and no fall below the desired height (and no finger link touching the
box), 3 force tracking, 4 solver, 5 warm against cold start (with --cold: the same
scenario run with control.grasp.warm_start=false), 6 determinism (with --repeat: a second
run of the same scenario). Exit 0 if criteria 0-4 (and 6 when given) hold, 1 if not, 2 on
bad input.
"""

import argparse
import csv
import json
import math
import os
import sys

import yaml

# The task's thresholds (docs/screwing-task.md).
TRACK_POS_M, TRACK_ROT_RAD = 3e-3, 0.03      # after the grasp
END_POS_M, END_ROT_RAD = 1e-3, 0.01          # at the end, after a hold >= 0.5 s
SLIP_WINDOW_S = 0.02                          # friction ratio checked outside this after events
FORCE_WINDOW_S = 0.05                         # force tracking excludes this after events
FORCE_RMS_FRACTION = 0.10
SETTLE_ITERATIONS, SETTLE_S = 2, 0.2          # iterations back to <= 2 within 0.2 s
FALL_M = 3e-3                                 # the box never sinks this far below its desired height
SLIP_M = 1e-3                                 # no fingertip slides this far during one contact


# libyaml's loader where python3-yaml has it: a run's scenario.yaml parses 20 times faster.
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def num(s):
    return float(s) if s != "" else math.nan


def load(run_dir):
    with open(os.path.join(run_dir, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(run_dir, "scenario.yaml")) as f:
        scenario = yaml.load(f, Loader=SAFE_LOADER)
    if not rows:
        raise ValueError(f"{run_dir}/log.csv has no rows")
    return rows, scenario


def fingers(rows):
    return sorted({int(k[1:].split("_")[0]) for k in rows[0] if k.startswith("f") and k.endswith("_contact")})


def vec(r, prefix):
    return [num(r[prefix + a]) for a in "xyz"]


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def quat_angle(r):
    q = [num(r[c]) for c in ("obj_qw", "obj_qx", "obj_qy", "obj_qz")]
    d = [num(r[c]) for c in ("des_qw", "des_qx", "des_qy", "des_qz")]
    dot = abs(sum(a * b for a, b in zip(q, d)))
    return 2 * math.acos(min(1.0, dot))


def yaw(r):
    return 2 * math.atan2(num(r["obj_qz"]), num(r["obj_qw"]))


def events(rows, scenario):
    """Scripted events and every finger's contact changes: (time, what)."""
    ev = [(float(e["time"]), e["event"] + (f" {e['finger']}" if "finger" in e else ""))
          for e in scenario.get("timeline") or []]
    for k in fingers(rows):
        prev = "0"
        for r in rows:
            c = r[f"f{k}_contact"]
            if c != prev:
                ev.append((float(r["t"]), f"finger {k} {'touches' if c == '1' else 'leaves'}"))
            prev = c
    return sorted(ev)


def settled_at(idx, t, its):
    """The first time among the periods idx (in time order) from which the evaluations
    stay <= SETTLE_ITERATIONS for 0.1 s, or None."""
    for a, i in enumerate(idx):
        if its(i) > SETTLE_ITERATIONS:
            continue
        for j in idx[a:]:
            if t[j] >= t[i] + 0.1:
                return t[i]
            if its(j) > SETTLE_ITERATIONS:
                break
        else:
            return t[i]
    return None


def analyze(run_dir):
    """The criteria of the run in run_dir."""
    rows, sc = load(run_dir)
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    return analyze_run(rows, sc, summary)


def rows_of_log(log):
    """The rows of log.csv (dicts of its cells as text) from a log held as {column: numpy
    array}, as handsim.run() returns it: numbers as the CSV writes them (%.10g), NaN blank."""
    columns = list(log)
    n = len(log[columns[0]]) if columns else 0
    cells = {}
    for c in columns:
        v = log[c]
        if v.dtype.kind in "US":
            cells[c] = [str(x) for x in v]
        else:
            cells[c] = ["" if math.isnan(x) else f"{x:.10g}" for x in v.tolist()]
    return [{c: cells[c][i] for c in columns} for i in range(n)]


def analyze_run(rows, sc, summary):
    """The criteria from a log's rows (text cells, as csv.DictReader gives them), the
    resolved scenario (parsed YAML) and the summary (parsed JSON)."""
    if not rows:
        raise ValueError("the log has no rows")
    finger_ids = fingers(rows)
    grasp = sc["control"]["grasp"]
    mu = float(sc["object"]["friction"])
    ev = events(rows, sc)
    t = [float(r["t"]) for r in rows]
    solved = [i for i, r in enumerate(rows) if r["solve_status"] != ""]
    if not solved:
        return {"ok": False, "why": "the solver never ran (no grasp)"}
    # The grasp is established once the solver runs and the squeeze ramp is over.
    t_grasp = t[solved[0]] + float(grasp["squeeze_ramp"])
    after = [i for i in range(len(rows)) if t[i] >= t_grasp]

    # 1 Tracking.
    pos_err = [norm(sub(vec(rows[i], "obj_"), vec(rows[i], "des_"))) for i in after]
    rot_err = [quat_angle(rows[i]) for i in after]
    end = rows[-1]
    target = [float(x) for x in grasp["target_position"]]
    end_pos = norm(sub(vec(end, "obj_"), target))
    end_rot = abs(yaw(end) - math.radians(float(grasp["target_yaw_deg"])))
    lift = [float(e["time"]) for e in sc.get("timeline") or [] if e["event"] == "lift"]
    # The motion ends with the lift, or with the gait's last turn or regrasp (its force
    # ramped in): the hold is what follows.
    moving = [t[i] + float(grasp["squeeze_ramp"]) for i, r in enumerate(rows)
              if r["phase"] in ("turn", "regrasp")]
    end_of_motion = max([lift[0] + float(grasp["lift_duration"])] + moving) if lift else t[-1]
    hold = t[-1] - end_of_motion
    tracking = {
        "max_position_error_mm": 1e3 * max(pos_err), "max_orientation_error_rad": max(rot_err),
        "end_position_error_mm": 1e3 * end_pos, "end_orientation_error_rad": end_rot,
        "hold_s": hold,
        "ok": max(pos_err) < TRACK_POS_M and max(rot_err) < TRACK_ROT_RAD and
              end_pos < END_POS_M and end_rot < END_ROT_RAD and hold >= 0.5}

    # 2 No slip (measured friction ratio below mu outside 20 ms after events), no drop.
    def quiet(ti, window):
        return all(not (0 <= ti - te < window) for te, _ in ev)
    worst_ratio, worst_at = 0.0, None
    # A finger that lets go (break, regrasp) is out of it while its force ramps out.
    ramp_out = float(grasp.get("break_ramp", 0.05)) + SLIP_WINDOW_S
    letting_go = {k: [float(e["time"]) for e in sc.get("timeline") or []
                      if e["event"] in ("break", "regrasp") and int(e["finger"]) == k]
                  for k in finger_ids}
    for i, r in enumerate(rows):
        if not quiet(t[i], SLIP_WINDOW_S):
            continue
        for k in finger_ids:
            # A tip that touches with no force asked of it is leaving or arriving, not
            # holding.
            if r[f"f{k}_contact"] != "1" or r[f"f{k}_des_x"] == "":
                continue
            if any(0 <= t[i] - te < ramp_out for te in letting_go[k]):
                continue
            F, n = vec(r, f"f{k}_meas_"), vec(r, f"f{k}_n_")
            fn = sum(a * b for a, b in zip(F, n))
            ratio = math.inf if fn <= 0 else norm(sub(F, [fn * x for x in n])) / fn
            if ratio > worst_ratio:
                worst_ratio, worst_at = ratio, (t[i], k)
    # No fall: against the desired height (the box resting on the support after a lost
    # grasp is a fall, though it is no lower than at the start).
    fall = max(num(rows[i]["des_z"]) - num(rows[i]["obj_z"]) for i in after)
    slip_mm = summary.get("slip_mm", {})
    max_slip = max(slip_mm.values(), default=0.0) * 1e-3
    # A finger link (not a fingertip) touching the box is a grasp the solver does not model;
    # a finger on the support or on another finger is a contact no controller planned.
    link_periods = sum(1 for r in rows if int(r["link_contacts"]) > 0)
    unplanned = summary.get("unplanned_contact_periods", {})
    support_periods = unplanned.get("finger_on_support", 0)
    finger_periods = unplanned.get("finger_on_finger", 0)
    slip = {"max_friction_ratio": worst_ratio, "friction": mu,
            "worst_at": {"t": worst_at[0], "finger": worst_at[1]} if worst_at else None,
            "max_slip_mm": 1e3 * max_slip, "max_fall_below_desired_mm": 1e3 * fall,
            "periods_with_link_contacts": link_periods,
            "periods_with_finger_on_support": support_periods,
            "periods_with_finger_on_finger": finger_periods,
            "ok": worst_ratio < mu and max_slip < SLIP_M and fall < FALL_M and link_periods == 0
                  and support_periods == 0 and finger_periods == 0}

    # 3 Force tracking per finger.
    force = {}
    for k in finger_ids:
        err2, mags = [], []
        for i, r in enumerate(rows):
            if r[f"f{k}_contact"] != "1" or r[f"f{k}_des_x"] == "" or not quiet(t[i], FORCE_WINDOW_S):
                continue
            d, m = vec(r, f"f{k}_des_"), vec(r, f"f{k}_meas_")
            err2.append(norm(sub(m, d)) ** 2)
            mags.append(norm(d))
        if mags:
            rms = math.sqrt(sum(err2) / len(err2))
            mean = sum(mags) / len(mags)
            force[f"f{k}"] = {"rms_error_N": rms, "mean_desired_N": mean, "fraction": rms / mean,
                              "periods": len(mags)}
    force_ok = all(v["fraction"] < FORCE_RMS_FRACTION for v in force.values()) and bool(force)

    regrasps = sum(1 for e in sc.get("timeline") or [] if e["event"] == "regrasp")
    turns = [e for e in sc.get("timeline") or [] if e["event"] == "turn"]
    # 4 The solver: every solve gives forces, and after the grasp and each break either the
    # sigma method's evaluations settle back to <= 2 within 0.2 s or the exact solver takes
    # over (policy sigma_exact) where the sigma method does not converge. A method of the
    # user's (handsim.run(force_method=...)) has no iterations to settle.
    by = lambda i: rows[i].get("solver", "sigma")
    held = [t[i] for i in solved if by(i) == ""]
    sigma_its = lambda i: int(rows[i]["iterations"]) if by(i) == "sigma" else math.inf
    its = [int(rows[i]["iterations"]) for i in solved]
    us = sorted(float(rows[i]["solve_us"]) for i in solved)
    statuses = sorted({rows[i]["solve_status"] for i in solved})
    settle = {}
    for te, what in ev:
        # The grasp, each break, and the gait's contacts broken and made.
        if what.startswith(("break", "regrasp")) or what == "grasp" or (
                regrasps and what.endswith("touches") and te > t_grasp):
            # From the first solve after the event: peak, and when it is back to <= 2.
            idx = [i for i in solved if t[i] >= te]
            if not idx:
                continue
            window = [i for i in idx if t[i] < te + 0.5]
            peak = max(int(rows[i]["iterations"]) for i in window)
            first = t[idx[0]]
            back = settled_at(idx, t, sigma_its)
            settle[f"{what} at {te:g} s" if what in settle else what] = {"peak_iterations": peak, "first_solve_t": first,
                            "back_to_2_after_s": None if back is None else back - first,
                            "exact_periods": sum(1 for i in window if by(i) == "exact"),
                            "user_periods": sum(1 for i in window if by(i) == "user")}
    median = lambda v: v[len(v) // 2]
    periods_by = {name: sum(1 for i in solved if by(i) == name)
                  for name in ("sigma", "exact", "user")}
    solver = {"statuses": statuses, "solves": len(solved), "periods_by_solver": periods_by,
              "held_periods": len(held), "first_held_t": held[0] if held else None,
              "iterations_median": median(sorted(its)), "iterations_max": max(its),
              "solve_us_median": median(us), "solve_us_max": us[-1], "after_events": settle,
              "ok": not held and all(
                  (s["back_to_2_after_s"] is not None and s["back_to_2_after_s"] <= SETTLE_S)
                  or s["exact_periods"] > 0 or s["user_periods"] > 0 for s in settle.values())}
    # A run that lost its grasp fails, whatever the other criteria say.
    status = {"status": summary["status"], "message": summary["message"],
              "ok": summary["status"] == "completed"}
    result = {"run": status, "tracking": tracking, "no_slip": slip,
              "force_tracking": dict(force, ok=force_ok), "solver": solver,
              "ok": status["ok"] and tracking["ok"] and slip["ok"] and force_ok and solver["ok"]}
    if turns or regrasps:
        result["gait"] = {"turns": len(turns), "regrasps": regrasps,
                          "turned_deg": sum(float(e["yaw_deg"]) for e in turns)}
    return result


def warm_vs_cold(run_dir):
    """Iterations, largest step of desired force between periods, total normal force."""
    rows, _ = load(run_dir)
    solved = [r for r in rows if r["solve_status"] != ""]
    its = sorted(int(r["iterations"]) for r in solved)
    max_step, prev = 0.0, {}
    normal = []
    for r in rows:
        total = 0.0
        for k in fingers(rows):
            if r[f"f{k}_des_x"] == "":
                prev.pop(k, None)
                continue
            d = vec(r, f"f{k}_des_")
            if k in prev:
                max_step = max(max_step, norm(sub(d, prev[k])))
            prev[k] = d
            if r[f"f{k}_contact"] == "1":
                total += sum(a * b for a, b in zip(vec(r, f"f{k}_meas_"), vec(r, f"f{k}_n_")))
        normal.append((float(r["t"]), total))
    at = lambda time: min(normal, key=lambda p: abs(p[0] - time))[1]
    return {"iterations_total": sum(its), "iterations_median": its[len(its) // 2] if its else 0,
            "iterations_max": its[-1] if its else 0, "max_desired_force_step_N": max_step,
            "total_normal_force_N": {f"t={x}": at(x) for x in (1.0, 1.5, 2.0, 2.5, 3.0)}}


def identical_apart_from_timing(a, b):
    with open(os.path.join(a, "log.csv")) as fa, open(os.path.join(b, "log.csv")) as fb:
        ra, rb = list(csv.DictReader(fa)), list(csv.DictReader(fb))
    if len(ra) != len(rb):
        return False
    return all({k: v for k, v in x.items() if k != "solve_us"} ==
               {k: v for k, v in y.items() if k != "solve_us"} for x, y in zip(ra, rb))


def write_atomically(path, data):
    """Writes str or bytes to path through a temporary file and a rename: readers never
    see half of it."""
    tmp = path + ".tmp"
    with open(tmp, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--cold")
    ap.add_argument("--repeat")
    args = ap.parse_args()
    try:
        criteria = analyze(args.run)
        if args.cold:
            criteria["warm_vs_cold"] = {"warm": warm_vs_cold(args.run), "cold": warm_vs_cold(args.cold)}
        if args.repeat:
            same = identical_apart_from_timing(args.run, args.repeat)
            criteria["determinism"] = {"identical_apart_from_solve_us": same, "ok": same}
            criteria["ok"] = criteria["ok"] and same
        path = os.path.join(args.run, "summary.json")
        with open(path) as f:
            summary = json.load(f)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"screwing_report: {e}")
    summary["criteria"] = criteria
    write_atomically(path, json.dumps(summary, indent=2) + "\n")
    print(json.dumps(criteria, indent=2))
    sys.exit(0 if criteria["ok"] else 1)


if __name__ == "__main__":
    main()
