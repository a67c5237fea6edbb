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
import io
import json
import math
import os
import sys

import numpy as np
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
# s: two times closer than this are the same period's (the runner's kTimeTolerance), so
# that a log in memory (full precision) and log.csv (10 digits) give the same periods.
TIME_TOLERANCE_S = 1e-9


# libyaml's loader where python3-yaml has it: a run's scenario.yaml parses 20 times faster.
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


# The log's columns of words; every other column is numbers (blank: NaN).
TEXT_COLUMNS = ("phase", "solver", "solve_status")
# The criteria's groups, the first part of a dotted criterion (tracking.max_pos_error_m).
CRITERIA_GROUPS = ("run", "tracking", "no_slip", "force_tracking", "solver", "gait")

# What is read of a run, as handsim itself bounds it (src/scenario/bounded_read.h).
MAX_LOG_BYTES = 256 << 20
MAX_TEXT_BYTES = 1 << 20  # summary.json, scenario.yaml, a sweep spec


def read_bounded(path, max_bytes):
    """The text of the file at `path`, at most max_bytes of it: the bytes are counted as
    they are read, so that a device (/dev/zero) ends the read as a file does. Raises
    ValueError (more than max_bytes, not UTF-8) or OSError."""
    with open(path, "rb") as f:
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ValueError(f"{path}: more than {max_bytes} bytes")
    try:
        return data.decode()
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text (byte {e.start})") from None


def columns_of_csv(path):
    """log.csv as {column: numpy array}, as handsim.run() returns the log: numbers as
    floats (blank NaN), the TEXT_COLUMNS as str arrays."""
    reader = csv.reader(io.StringIO(read_bounded(path, MAX_LOG_BYTES), newline=""))
    header = next(reader, None)
    body = list(reader)
    if not header or not body:
        raise ValueError(f"{path} has no rows")
    for n, row in enumerate(body):
        if len(row) != len(header):
            raise ValueError(f"{path}:{n + 2}: {len(row)} cells, the header has {len(header)}")
    log = {}
    for name, cells in zip(header, zip(*body)):
        if name in TEXT_COLUMNS:
            log[name] = np.array(cells)
            continue
        try:
            log[name] = np.array(list(map(float, cells)))
        except ValueError:  # blank cells
            log[name] = np.array([float(x) if x else math.nan for x in cells])
    return log


def load(run_dir):
    log = columns_of_csv(os.path.join(run_dir, "log.csv"))
    scenario = yaml.load(read_bounded(os.path.join(run_dir, "scenario.yaml"), MAX_TEXT_BYTES),
                         Loader=SAFE_LOADER)
    return log, scenario


def fingers(log):
    return sorted(int(k[1:].split("_")[0]) for k in log
                  if k.startswith("f") and k.endswith("_contact"))


def vec(log, prefix):
    """The (rows, 3) columns prefix + x, y, z."""
    return np.stack([log[prefix + a] for a in "xyz"], axis=1)


def norm(v):
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def events(log, scenario):
    """Scripted events and every finger's contact changes: (time, what), in time order."""
    ev = [(float(e["time"]), e["event"] + (f" {e['finger']}" if "finger" in e else ""))
          for e in scenario.get("timeline") or []]
    t = log["t"]
    for k in fingers(log):
        c = log[f"f{k}_contact"]
        for i in np.flatnonzero(c != np.concatenate(([0.0], c[:-1]))):
            ev.append((float(t[i]), f"finger {k} {'touches' if c[i] == 1 else 'leaves'}"))
    return sorted(ev)


def near(t, times, window):
    """Per period: whether some time in `times` lies within (t - window, t]."""
    hit = np.zeros(len(t), dtype=bool)
    for te in times:
        d = t - te
        hit |= (d >= -TIME_TOLERANCE_S) & (d < window - TIME_TOLERANCE_S)
    return hit


def settled_at(idx, t, its):
    """The first time among the periods idx (in time order) from which the evaluations
    stay <= SETTLE_ITERATIONS for 0.1 s, or None. t, its: lists by period."""
    for a, i in enumerate(idx):
        if its[i] > SETTLE_ITERATIONS:
            continue
        for j in idx[a:]:
            if t[j] >= t[i] + 0.1 - TIME_TOLERANCE_S:
                return t[i]
            if its[j] > SETTLE_ITERATIONS:
                break
        else:
            return t[i]
    return None


def analyze(run_dir):
    """The criteria of the run in run_dir."""
    log, sc = load(run_dir)
    summary = json.loads(read_bounded(os.path.join(run_dir, "summary.json"), MAX_TEXT_BYTES))
    return analyze_run(log, sc, summary)


def analyze_run(log, sc, summary):
    """The criteria from a log ({column: numpy array}, as handsim.run() or
    columns_of_csv() give it), the resolved scenario (parsed YAML) and the summary
    (parsed JSON)."""
    t = log["t"]
    if len(t) == 0:
        raise ValueError("the log has no rows")
    n = len(t)
    finger_ids = fingers(log)
    grasp = sc["control"]["grasp"]
    timeline = sc.get("timeline") or []
    mu = float(sc["object"]["friction"])
    ev = events(log, sc)
    event_times = [te for te, _ in ev]
    solved = np.flatnonzero(log["solve_status"] != "")
    if len(solved) == 0:
        return {"ok": False, "why": "the solver never ran (no grasp)"}
    squeeze = float(grasp["squeeze_ramp"])
    # The grasp is established once the solver runs and the squeeze ramp is over.
    t_grasp = t[solved[0]] + squeeze
    after = t >= t_grasp - TIME_TOLERANCE_S
    obj, des = vec(log, "obj_"), vec(log, "des_")

    # 1 Tracking.
    pos_err = norm(obj[after] - des[after])
    q = np.stack([log[c] for c in ("obj_qw", "obj_qx", "obj_qy", "obj_qz")], axis=1)
    d = np.stack([log[c] for c in ("des_qw", "des_qx", "des_qy", "des_qz")], axis=1)
    dot = np.abs(np.einsum("ij,ij->i", q[after], d[after]))
    rot_err = 2 * np.arccos(np.where(dot < 1.0, dot, 1.0))
    target = np.array([float(x) for x in grasp["target_position"]])
    end_pos = float(np.linalg.norm(obj[-1] - target))
    end_yaw = 2 * math.atan2(log["obj_qz"][-1], log["obj_qw"][-1])
    end_rot = abs(end_yaw - math.radians(float(grasp["target_yaw_deg"])))
    lift = [float(e["time"]) for e in timeline if e["event"] == "lift"]
    # The motion ends with the lift, or with the gait's last turn or regrasp (its force
    # ramped in): the hold is what follows.
    moving = t[np.isin(log["phase"], ("turn", "regrasp"))] + squeeze
    end_of_motion = max([lift[0] + float(grasp["lift_duration"])] + moving.tolist()) \
        if lift else t[-1]
    hold = float(t[-1] - end_of_motion)
    max_pos, max_rot = float(pos_err.max()), float(rot_err.max())
    tracking = {
        "max_position_error_mm": 1e3 * max_pos, "max_orientation_error_rad": max_rot,
        "end_position_error_mm": 1e3 * end_pos, "end_orientation_error_rad": end_rot,
        "hold_s": hold,
        "limits": {"max_position_error_mm": ["<", 1e3 * TRACK_POS_M],
                   "max_orientation_error_rad": ["<", TRACK_ROT_RAD],
                   "end_position_error_mm": ["<", 1e3 * END_POS_M],
                   "end_orientation_error_rad": ["<", END_ROT_RAD], "hold_s": [">=", 0.5]},
        "ok": max_pos < TRACK_POS_M and max_rot < TRACK_ROT_RAD and
              end_pos < END_POS_M and end_rot < END_ROT_RAD and hold >= 0.5}

    # 2 No slip (measured friction ratio below mu outside 20 ms after events), no drop.
    # A tip that touches with no force asked of it is leaving or arriving, not holding;
    # a finger that lets go (break, regrasp) is out of it while its force ramps out.
    ramp_out = float(grasp.get("break_ramp", 0.05)) + SLIP_WINDOW_S
    slip_quiet = ~near(t, event_times, SLIP_WINDOW_S)
    force_quiet = ~near(t, event_times, FORCE_WINDOW_S)
    ratios = np.full((n, len(finger_ids)), -np.inf)  # periods x fingers; -inf: not counted
    force = {}
    for col, k in enumerate(finger_ids):
        holding = (log[f"f{k}_contact"] == 1) & ~np.isnan(log[f"f{k}_des_x"])
        letting_go = [float(e["time"]) for e in timeline
                      if e["event"] in ("break", "regrasp") and int(e["finger"]) == k]
        F, nrm, D = vec(log, f"f{k}_meas_"), vec(log, f"f{k}_n_"), vec(log, f"f{k}_des_")
        fn = np.einsum("ij,ij->i", F, nrm)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(fn <= 0, np.inf, norm(F - fn[:, None] * nrm) / fn)
        counted = holding & slip_quiet & ~near(t, letting_go, ramp_out) & ~np.isnan(r)
        ratios[counted, col] = r[counted]
        # 3 Force tracking per finger.
        tracked = holding & force_quiet
        if tracked.any():
            err2 = norm(F[tracked] - D[tracked]) ** 2
            mags = norm(D[tracked])
            rms = math.sqrt(float(err2.mean()))
            mean = float(mags.mean())
            force[f"f{k}"] = {"rms_error_N": rms, "mean_desired_N": mean, "fraction": rms / mean,
                              "periods": int(tracked.sum())}
    worst_ratio, worst_at = 0.0, None
    if ratios.size:
        at = int(np.argmax(ratios))  # the first period's, and its first finger's, on a tie
        if ratios.flat[at] > 0:
            worst_ratio = float(ratios.flat[at])
            worst_at = (float(t[at // len(finger_ids)]), finger_ids[at % len(finger_ids)])
    # No fall: against the desired height (the box resting on the support after a lost
    # grasp is a fall, though it is no lower than at the start).
    fall = float((log["des_z"][after] - log["obj_z"][after]).max())
    slip_mm = summary.get("slip_mm", {})
    max_slip = max(slip_mm.values(), default=0.0) * 1e-3
    # A finger link (not a fingertip) touching the box is a grasp the solver does not model;
    # a finger on the support or on another finger is a contact no controller planned.
    link_periods = int((log["link_contacts"] > 0).sum())
    unplanned = summary.get("unplanned_contact_periods", {})
    support_periods = unplanned.get("finger_on_support", 0)
    finger_periods = unplanned.get("finger_on_finger", 0)
    slip = {"max_friction_ratio": worst_ratio, "friction": mu,
            "worst_at": {"t": worst_at[0], "finger": worst_at[1]} if worst_at else None,
            "max_slip_mm": 1e3 * max_slip, "max_fall_below_desired_mm": 1e3 * fall,
            "periods_with_link_contacts": link_periods,
            "periods_with_finger_on_support": support_periods,
            "periods_with_finger_on_finger": finger_periods,
            "limits": {"max_friction_ratio": ["<", mu], "max_slip_mm": ["<", 1e3 * SLIP_M],
                       "max_fall_below_desired_mm": ["<", 1e3 * FALL_M],
                       "periods_with_link_contacts": ["=", 0],
                       "periods_with_finger_on_support": ["=", 0],
                       "periods_with_finger_on_finger": ["=", 0]},
            "ok": worst_ratio < mu and max_slip < SLIP_M and fall < FALL_M and link_periods == 0
                  and support_periods == 0 and finger_periods == 0}
    force_ok = all(v["fraction"] < FORCE_RMS_FRACTION for v in force.values()) and bool(force)

    regrasps = sum(1 for e in timeline if e["event"] == "regrasp")
    turns = [e for e in timeline if e["event"] == "turn"]
    # 4 The solver: every solve gives forces, and after the grasp and each break either the
    # sigma method's evaluations settle back to <= 2 within 0.2 s or the exact solver takes
    # over (policy sigma_exact) where the sigma method does not converge. A method of the
    # user's (handsim.run(force_method=...)) has no iterations to settle.
    by = log["solver"] if "solver" in log else np.full(n, "sigma")
    iterations = log["iterations"]
    its = iterations[solved].astype(int)
    t_list = t.tolist()
    sigma_its = np.where(by == "sigma", iterations, np.inf).tolist()
    held = t[solved][by[solved] == ""]
    us = np.sort(log["solve_us"][solved])
    statuses = sorted(set(log["solve_status"][solved].tolist()))
    settle = {}
    for te, what in ev:
        # The grasp, each break, and the gait's contacts broken and made.
        if what.startswith(("break", "regrasp")) or what == "grasp" or (
                regrasps and what.endswith("touches") and te > t_grasp):
            # From the first solve after the event: peak, and when it is back to <= 2.
            idx = solved[t[solved] >= te - TIME_TOLERANCE_S]
            if len(idx) == 0:
                continue
            window = idx[t[idx] < te + 0.5 - TIME_TOLERANCE_S]
            back = settled_at(idx.tolist(), t_list, sigma_its)
            first = float(t[idx[0]])
            settle[f"{what} at {te:g} s" if what in settle else what] = {
                "peak_iterations": int(iterations[window].max()) if len(window) else None,
                "first_solve_t": first,
                "back_to_2_after_s": None if back is None else back - first,
                "exact_periods": int((by[window] == "exact").sum()),
                "user_periods": int((by[window] == "user").sum())}
    periods_by = {name: int((by[solved] == name).sum()) for name in ("sigma", "exact", "user")}
    solver = {"statuses": statuses, "solves": len(solved), "periods_by_solver": periods_by,
              "held_periods": len(held), "first_held_t": float(held[0]) if len(held) else None,
              "iterations_median": int(np.sort(its)[len(its) // 2]), "iterations_max": int(its.max()),
              "solve_us_median": float(us[len(us) // 2]), "solve_us_max": float(us[-1]),
              "after_events": settle,
              "limits": {"held_periods": ["=", 0], "back_to_2_after_s": ["<=", SETTLE_S]},
              "ok": not len(held) and all(
                  (s["back_to_2_after_s"] is not None and s["back_to_2_after_s"] <= SETTLE_S)
                  or s["exact_periods"] > 0 or s["user_periods"] > 0 for s in settle.values())}
    # A run that lost its grasp fails, whatever the other criteria say.
    status = {"status": summary["status"], "message": summary["message"],
              "ok": summary["status"] == "completed"}
    result = {"run": status, "tracking": tracking, "no_slip": slip,
              "force_tracking": dict(force, limits={"fraction": ["<", FORCE_RMS_FRACTION]},
                                     ok=force_ok), "solver": solver,
              "ok": status["ok"] and tracking["ok"] and slip["ok"] and force_ok and solver["ok"]}
    if turns or regrasps:
        result["gait"] = {"turns": len(turns), "regrasps": regrasps,
                          "turned_deg": sum(float(e["yaw_deg"]) for e in turns)}
    return result


def warm_vs_cold(run_dir):
    """Iterations, largest step of desired force between periods, total normal force."""
    log, _ = load(run_dir)
    t = log["t"]
    its = np.sort(log["iterations"][log["solve_status"] != ""].astype(int))
    max_step, normal = 0.0, np.zeros(len(t))
    for k in fingers(log):
        D = vec(log, f"f{k}_des_")
        # A step between two periods that both asked this finger for a force.
        both = ~np.isnan(D[1:, 0]) & ~np.isnan(D[:-1, 0])
        if both.any():
            max_step = max(max_step, float(norm(D[1:][both] - D[:-1][both]).max()))
        touching = (log[f"f{k}_contact"] == 1) & ~np.isnan(D[:, 0])
        fn = np.einsum("ij,ij->i", vec(log, f"f{k}_meas_"), vec(log, f"f{k}_n_"))
        normal += np.where(touching, fn, 0.0)
    at = lambda time: float(normal[int(np.argmin(np.abs(t - time)))])
    return {"iterations_total": int(its.sum()),
            "iterations_median": int(its[len(its) // 2]) if len(its) else 0,
            "iterations_max": int(its[-1]) if len(its) else 0, "max_desired_force_step_N": max_step,
            "total_normal_force_N": {f"t={x}": at(x) for x in (1.0, 1.5, 2.0, 2.5, 3.0)}}


def identical_apart_from_timing(a, b):
    ra, rb = (list(csv.DictReader(io.StringIO(read_bounded(os.path.join(d, "log.csv"),
                                                           MAX_LOG_BYTES), newline="")))
              for d in (a, b))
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
    intro, usage, criteria = __doc__.split("\n\n")[:3]
    ap = argparse.ArgumentParser(prog="tools/screwing_report.py", description=intro,
                                 epilog="The criteria: " + criteria)
    ap.add_argument("run", metavar="RUN_DIR", help="a run's directory (handsim run --out)")
    ap.add_argument("--cold", metavar="COLD_RUN_DIR", help="the same scenario run cold, for 5")
    ap.add_argument("--repeat", metavar="REPEAT_RUN_DIR", help="the same scenario run again, for 6")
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
        summary = json.loads(read_bounded(path, MAX_TEXT_BYTES))
    except (OSError, ValueError, KeyError, yaml.YAMLError) as e:
        print(f"screwing_report: {e}", file=sys.stderr)
        sys.exit(2)
    summary["criteria"] = criteria
    write_atomically(path, json.dumps(summary, indent=2) + "\n")
    print(json.dumps(criteria, indent=2))
    sys.exit(0 if criteria["ok"] else 1)


if __name__ == "__main__":
    main()
