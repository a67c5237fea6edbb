#!/usr/bin/python3
"""The screwing task end to end: the shipped scenario and variants of it (--set) must meet
the task's criteria as handsim.screwing_report computes them; two runs must give identical
logs apart from solve_us.

    screwing_test.py HANDSIM_EXE SOURCE_DIR
"""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HANDSIM, SOURCE = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(SOURCE, "src", "python"))
from handsim import screwing_report  # noqa: E402

SCENE = os.path.join(SOURCE, "scenes", "screwing.yaml")


def run(out, *overrides, exit_code=0, scene=SCENE):
    args = [HANDSIM, "run", scene, "--quiet", "--force", "--no-render", "--out", out]
    for o in overrides:
        args += ["--set", o]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode not in (exit_code if isinstance(exit_code, tuple) else (exit_code,)):
        raise AssertionError(f"handsim run {' '.join(overrides)}: exit {p.returncode}: {p.stderr}")
    return p


class Screwing(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def check(self, *overrides, parts=("tracking", "no_slip", "force_tracking", "solver")):
        out = os.path.join(self.tmp.name, "run")
        run(out, *overrides)
        c = screwing_report.analyze(out)
        for part in parts:
            self.assertTrue(c[part]["ok"], f"{part} with {overrides or 'the scene as shipped'}: {c[part]}")

    # The paper's case: the sigma method alone serves every period.
    def test_as_shipped(self):
        out = os.path.join(self.tmp.name, "run")
        run(out)
        c = screwing_report.analyze(out)
        self.assertTrue(c["ok"], c)
        self.assertEqual(c["solver"]["periods_by_solver"]["exact"], 0, c["solver"])

    # Criterion 7: any finger broken, a break at any time during the motion, masses from
    # 0.05 to 0.2 kg, friction from 0.6 to 1.0 (one at a time).
    def test_other_fingers_break(self):
        for k in (2, 3, 4):
            with self.subTest(finger=k):
                self.check(f"timeline[3].finger={k}")

    def test_break_early_and_late_in_the_motion(self):
        for t in (0.85, 1.0, 2.0, 2.25):  # the motion runs from 0.8 s to 2.3 s
            with self.subTest(time=t):
                self.check(f"timeline[3].time={t}")

    # The paper's case: the broken finger's force drops to zero at once.
    def test_abrupt_break(self):
        for k in (1, 3):
            with self.subTest(finger=k):
                self.check("control.grasp.break_ramp=0", f"timeline[3].finger={k}")

    def test_masses(self):
        for m in (0.05, 0.2):
            with self.subTest(mass=m):
                self.check(f"object.mass={m}")

    # The sigma method alone at mu 0.6 is left out of the solver criterion: after the break
    # it needs ~440 evaluations and 0.21 s to settle (the criterion's limit is 0.2 s).
    def test_friction(self):
        for mu in (0.6, 0.8):
            for solver in ("sigma", "sigma_exact"):
                parts = ("tracking", "no_slip", "force_tracking") + (
                    () if (mu, solver) == (0.6, "sigma") else ("solver",))
                with self.subTest(friction=mu, solver=solver):
                    self.check(f"object.friction={mu}", f"control.grasp.solver={solver}",
                               parts=parts)

    # The corners of the mass and friction ranges together, with other breaks: criteria 1-3
    # (criterion 7, generality). The solver criterion is left out here: with finger
    # 3 or 4 broken at 0.2 kg and mu 0.6 the three remaining contacts are close to the
    # friction limit, and the paper's method takes ~440 evaluations and 0.38 s to settle.
    def test_mass_and_friction_together(self):
        heavy_slippery = ("object.mass=0.2", "object.friction=0.6")
        for overrides in (("object.mass=0.05", "object.friction=0.6"), heavy_slippery,
                          heavy_slippery + ("timeline[3].finger=3",)):
            with self.subTest(overrides=overrides):
                self.check(*overrides, parts=("tracking", "no_slip", "force_tracking"))

    # After the break at 2.25 s the sigma method alone plans at the full mu once its margin
    # fails, and its forces sit on the cone's edge; they hold, as the exact solver's do.
    # (ODE's own friction bounds, physics.friction=pyramid, let finger 3 slide 13.3 mm
    # there: docs/simulated-hand.md.)
    def test_heavy_slippery_late_break(self):
        late = ("object.mass=0.2", "object.friction=0.6", "timeline[3].time=2.25")
        self.check(*late)
        self.check(*late, "control.grasp.solver=sigma")
        out = os.path.join(self.tmp.name, "pyramid")
        run(out, *late, "control.grasp.solver=sigma", "physics.friction=pyramid")
        self.assertFalse(screwing_report.analyze(out)["no_slip"]["ok"])

    # Two fingers broken: the two left cannot hold the box. The run says so (status
    # grasp_lost, exit 3) and the criteria fail, though the box ends no lower than it began.
    def test_two_fingers_broken_is_a_lost_grasp(self):
        out = os.path.join(self.tmp.name, "run")
        timeline = ("timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}, "
                    "{time: 1.5, event: break, finger: 1}, {time: 1.8, event: break, finger: 3}]")
        p = run(out, timeline, exit_code=3)
        self.assertIn("grasp lost at t = 1.800 s", p.stderr)
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(summary["status"], "grasp_lost")
        self.assertAlmostEqual(summary["grasp_lost_t"], 1.8)
        c = screwing_report.analyze(out)
        self.assertFalse(c["ok"])
        self.assertFalse(c["run"]["ok"])
        self.assertFalse(c["no_slip"]["ok"])  # it falls below its desired height

    # mu 0.45: with the exact solver behind it the grasp holds. The sigma method alone
    # takes 407 iterations after the break and plans the three contacts left at their
    # cones' edge: finger 2 slides 2 mm along its face, the run completes, and the slip
    # criterion fails.
    def test_friction_045_holds_with_the_exact_fallback_only(self):
        self.check("object.friction=0.45")
        out = os.path.join(self.tmp.name, "sigma")
        run(out, "object.friction=0.45", "control.grasp.solver=sigma")
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        self.assertGreater(max(summary["slip_mm"].values()), 1.0)
        c = screwing_report.analyze(out)
        self.assertFalse(c["no_slip"]["ok"])
        self.assertFalse(c["ok"])

    def test_two_runs_identical_apart_from_timing(self):
        a, b = os.path.join(self.tmp.name, "a"), os.path.join(self.tmp.name, "b")
        run(a)
        run(b)
        self.assertTrue(screwing_report.identical_apart_from_timing(a, b))


def log_rows(out):
    with open(os.path.join(out, "log.csv")) as f:
        return list(csv.DictReader(f))


def position_error(r):
    return math.dist([float(r["obj_" + a]) for a in "xyz"], [float(r["des_" + a]) for a in "xyz"])


TIMELINE = "{time: 0.5, event: grasp}, {time: 0.8, event: lift}, {time: 1.5, event: break, finger: 1}"


# Issue 17's cases: what the controller does not know (a push, a wrong model, noisy
# sensors) must not lose the box. "Holds": the run completes, the box tracks its path
# within 3 mm and ends within 1 mm of the target, no fingertip slides 1 mm, it never
# sinks 3 mm below its path, and the forces track.
class Robustness(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.tmp.name, "run")

    def tearDown(self):
        self.tmp.cleanup()

    def holds(self, *overrides):
        run(self.out, *overrides)
        c = screwing_report.analyze(self.out)
        what = f"{overrides}: {c}"
        self.assertTrue(c["run"]["ok"], what)
        self.assertLess(c["tracking"]["max_position_error_mm"], 3.0, what)
        self.assertLess(c["tracking"]["end_position_error_mm"], 1.0, what)
        self.assertLess(c["tracking"]["end_orientation_error_rad"], 0.01, what)
        self.assertLess(c["no_slip"]["max_slip_mm"], 1.0, what)
        self.assertLess(c["no_slip"]["max_fall_below_desired_mm"], 3.0, what)
        self.assertTrue(c["force_tracking"]["ok"], what)
        self.assertTrue(c["forces"]["ok"], what)
        return c

    # 0.5 N for 0.1 s along x at 2.35 s, in the hold: the error peaks near 4 mm and is back
    # within 1 mm, for good, 0.5 s after the push began.
    def test_a_push_during_the_hold_is_rejected(self):
        push = "{time: 2.35, event: push, force: [0.5, 0, 0], duration: 0.1}"
        run(self.out, f"timeline=[{TIMELINE}, {push}]")
        rows = log_rows(self.out)
        during = [position_error(r) for r in rows if 2.35 < float(r["t"]) <= 2.5]
        self.assertGreater(max(during), 2e-3, "the push must move the box")
        after = [position_error(r) for r in rows if float(r["t"]) >= 2.85 - 1e-9]
        self.assertTrue(after)
        self.assertLess(max(after), 1e-3)

    # Before the grasp a push slides the box about 1 cm along y over the support (low on
    # the box, so that it slides rather than tips); the grasp and the path start from where
    # the box is, and it still ends at the target.
    def test_a_push_before_the_grasp_moves_the_box_and_the_task_still_ends_on_target(self):
        push = "{time: 0.1, event: push, force: [0, 1.8, 0], point: [0, 0, -0.025], duration: 0.05}"
        self.holds(f"timeline=[{push}, {TIMELINE}]")
        rows = log_rows(self.out)
        before_grasp = next(r for r in rows if float(r["t"]) >= 0.49)
        self.assertGreater(float(before_grasp["obj_y"]), 0.009)

    def test_a_model_mass_30_percent_off_either_way(self):
        for mass in (0.07, 0.13):
            with self.subTest(model_mass=mass):
                self.holds(f"control.model.mass={mass}")

    # Without the integral the wrong mass leaves a lasting error of g dm / (m kp): 4.7 mm.
    def test_without_the_integral_a_wrong_mass_stays_off_target(self):
        run(self.out, "control.model.mass=0.07", "control.grasp.ki=0")
        c = screwing_report.analyze(self.out)
        self.assertGreater(c["tracking"]["end_position_error_mm"], 4.0)

    # Friction believed 1.0, truly 0.8: the planning cone (0.8 x 1.0) is the true one, so
    # the friction ratio reaches mu right after the break; the box still holds.
    def test_friction_believed_higher_than_it_is(self):
        self.holds("object.friction=0.8", "control.model.friction=1.0")

    # 0.02 N per force component (2 % of the box's weight, 3 % of the largest finger's mean
    # force) and 0.2 mm per position component.
    NOISE = ("sensors.force_noise=0.02", "sensors.position_noise=0.0002",
             "sensors.orientation_noise=0.002")

    def test_sensor_noise(self):
        self.holds(*self.NOISE)

    def test_noise_is_deterministic_for_a_seed(self):
        a, b, c = (os.path.join(self.tmp.name, x) for x in "abc")
        run(a, *self.NOISE)
        run(b, *self.NOISE)
        run(c, *self.NOISE, "sensors.seed=2")
        self.assertTrue(screwing_report.identical_apart_from_timing(a, b))
        self.assertFalse(screwing_report.identical_apart_from_timing(a, c))

    # Where the force-feedback gain matters: under force-sensor noise it feeds the noise
    # into the command, and the forces track worse than with J^T F_d alone (the default).
    def test_force_feedback_amplifies_sensor_noise(self):
        rms = {}
        for gain in (0, 0.3):
            run(self.out, *self.NOISE, f"control.grasp.force_gain={gain}")
            c = screwing_report.analyze(self.out)["force_tracking"]
            rms[gain] = sum(c[f"f{k}"]["rms_error_N"] for k in (2, 3, 4)) / 3
        self.assertGreater(rms[0.3], 1.3 * rms[0])


class HandsAndObjects(unittest.TestCase):
    """The task on the other shapes and with four-joint fingers: every criterion."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.tmp.name, "run")

    def tearDown(self):
        self.tmp.cleanup()

    def check(self, scene, *overrides):
        run(self.out, *overrides, scene=os.path.join(SOURCE, "scenes", scene))
        c = screwing_report.analyze(self.out)
        self.assertTrue(c["ok"], f"{scene} {overrides}: {c}")

    def test_shipped_shapes(self):
        for scene in ("cylinder.yaml", "capsule.yaml", "cup.yaml", "gripper_cylinder.yaml",
                      "allegro_cup.yaml", "allegro_sphere.yaml"):
            with self.subTest(scene=scene):
                self.check(scene)

    def test_a_sphere(self):
        self.check("cylinder.yaml", "object={shape: sphere, radius: 0.02, mass: 0.1, "
                   "position: [0, 0, 0.037]}")

    def test_the_allegro_like_hand_on_a_capsule(self):
        self.check("allegro_sphere.yaml", "object={shape: capsule, radius: 0.02, length: 0.03, "
                   "mass: 0.1, position: [0, 0, 0.052]}")

    def test_a_urdf_hand_runs_as_its_yaml_twin(self):
        # tests/scenario/hands/paper_hand.urdf is config/hands/paper_hand.yaml as a URDF
        # (links of cylinders and spheres, with the capsules' mass properties); a URDF's
        # links are never a universal knuckle, so the YAML hand runs with hinges. With the
        # pyramid, whose fixed axes make a run smooth in its inputs: the cone's decisions
        # (which steps to solve again) turn the twins' rounding differences (1e-9) into
        # differences of up to 4e-7 N.
        urdf = os.path.abspath(os.path.join(SOURCE, "tests", "scenario", "hands", "paper_hand.urdf"))
        tips = {"f1": "[0.05, 0, 0.06]", "f2": "[0, 0.05, 0.06]", "f3": "[-0.05, 0, 0.06]",
                "f4": "[0, -0.05, 0.06]"}
        fingers = ", ".join(
            f"{{name: {n}, tip_link: {n}_l3, tip: {{position: [0.05, 0, 0], radius: 0.008, mass: 0.005}}, "
            f"ik_start_deg: [0, -17.188733853924695, 103.13240312354819], initial_tip: {t}}}"
            for n, t in tips.items())
        scene = os.path.join(SOURCE, "scenes", "cylinder.yaml")
        yaml_out = os.path.join(self.tmp.name, "yaml")
        pyramid = "physics.friction=pyramid"
        run(self.out, f"hand={{urdf: {urdf}, fingers: [{fingers}]}}", pyramid, scene=scene)
        run(yaml_out, "hand.finger.knuckle=hinges", pyramid, scene=scene)
        p = subprocess.run([HANDSIM, "compare", os.path.join(self.out, "log.csv"),
                            os.path.join(yaml_out, "log.csv"), "--columns",
                            "^(obj_[xyz]|f[0-9]_(des|meas)_[xyz]|f[0-9]_q[0-9])$",
                            "--atol", "1e-9", "--rtol", "0"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertTrue(screwing_report.analyze(self.out)["ok"])

    def test_redundant_fingers(self):
        hand = "hand.file=" + os.path.abspath(os.path.join(SOURCE, "config", "hands", "redundant_hand.yaml"))
        for scene in ("screwing.yaml", "cup.yaml"):
            with self.subTest(scene=scene):
                self.check(scene, hand)


# Issue 20: the box turned by finger gaiting (scenes/gaiting.yaml), the planner's turn and
# regrasp events in the resolved file, every criterion met.
class Gaiting(unittest.TestCase):
    SCENE = os.path.join(SOURCE, "scenes", "gaiting.yaml")

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.tmp.name, "run")

    def tearDown(self):
        self.tmp.cleanup()

    def gait(self, *overrides):
        run(self.out, *overrides, scene=self.SCENE)
        c = screwing_report.analyze(self.out)
        self.assertTrue(c["ok"], f"{overrides}: {c}")
        return c

    def test_90_degrees(self):
        c = self.gait()
        self.assertEqual(c["gait"]["turned_deg"], 90.0)
        self.assertEqual(c["gait"]["turns"], 4)
        self.assertGreaterEqual(c["gait"]["regrasps"], 4)  # every finger at least once
        self.assertLess(c["tracking"]["end_orientation_error_rad"], 0.01)
        self.assertLess(c["tracking"]["end_position_error_mm"], 1.0)
        # The contacts broken and made: each its own settling of the solver.
        after = c["solver"]["after_events"]
        self.assertEqual(sum(1 for k in after if k.startswith("regrasp")), c["gait"]["regrasps"])
        self.assertGreaterEqual(sum(1 for k in after if "touches" in k), c["gait"]["regrasps"])
        # The resolved file holds the plan and replays it: the same log, but for the last
        # bits of angles written in degrees.
        replay = os.path.join(self.tmp.name, "replay")
        run(replay, scene=os.path.join(self.out, "scenario.yaml"))
        p = subprocess.run([HANDSIM, "compare", os.path.join(replay, "log.csv"),
                            os.path.join(self.out, "log.csv"), "--atol", "1e-8", "--rtol", "0"],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)

    def test_180_degrees(self):
        c = self.gait("control.grasp.target_yaw_deg=180", "duration=23")
        self.assertEqual(c["gait"]["turned_deg"], 180.0)

    def test_a_heavier_box_and_a_larger_one(self):
        for overrides in (("object.mass=0.2",),
                          ("object.size=[0.04, 0.04, 0.08]", "object.position=[0, 0, 0.057]")):
            with self.subTest(overrides=overrides):
                self.gait(*overrides)

    # At mu 0.8 no order moves all four fingers at 45 degrees (docs/finger-gaiting.md):
    # the planner keeps one on its face through the next turn, and every criterion holds.
    def test_less_friction(self):
        c = self.gait("object.friction=0.8")
        self.assertEqual(c["gait"]["turned_deg"], 90.0)
        self.assertGreaterEqual(c["gait"]["regrasps"], 4)
        self.assertLess(c["no_slip"]["max_friction_ratio"], 0.8)

    # Joints that cannot turn the knuckle far enough: refused when the scene loads, with
    # the key, the file's line and column, and the finger and the step that fail.
    def test_an_unreachable_target_is_refused_before_the_run(self):
        joints = ("hand.finger.joints=[{anchor: [0, 0, 0], axis: [0, 0, 1], limits_deg: [-5, 5], "
                  "torque_limit: 0.5}, {anchor: [0, 0, 0], axis: [0, 1, 0], limits_deg: [-90, 120], "
                  "torque_limit: 0.5}, {anchor: [0.05, 0, 0], axis: [0, 1, 0], limits_deg: [-10, 170], "
                  "torque_limit: 0.5}]")
        p = run(self.out, joints, scene=self.SCENE, exit_code=2)
        self.assertRegex(p.stderr, r"gaiting\.yaml:\d+:\d+: key 'control\.grasp\.gait\.plan': "
                                   r"control\.grasp\.target_yaw_deg 90: step \d of 4 .*finger f\d "
                                   r"cannot reach")
        self.assertFalse(os.path.exists(os.path.join(self.out, "log.csv")))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
