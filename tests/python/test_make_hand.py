"""tools/make_hand.py: every hand it draws loads (its URDF parses, every finger's start is
within its joint limits and reach), its draws stay in their ranges, the same seed writes
the same files, and it never replaces a file."""

import csv
import json
import re
import subprocess
import sys

import pytest

import handsim


def make(source, out, *args):
    return subprocess.run([sys.executable, str(source / "tools" / "make_hand.py"), *args,
                           "--out", str(out)], capture_output=True, text=True)


def scene_with(source, hand_yaml):
    """scenes/gripper_cylinder.yaml with its hand block replaced by a hand file."""
    text = (source / "scenes" / "gripper_cylinder.yaml").read_text()
    start, end = text.index("\nhand:"), text.index("\ncontrol:")
    return text[:start] + f"\nhand: {{file: {hand_yaml}}}" + text[end:]


@pytest.mark.parametrize("seed", range(20))
def test_every_drawn_hand_loads(source, tmp_path, seed):
    p = make(source, tmp_path, "--seed", str(seed))
    assert p.returncode == 0, p.stderr
    hand_yaml = p.stdout.strip()
    urdf = (tmp_path / f"hand_seed{seed}.urdf").read_text()
    fingers = len(re.findall(r'_abduct" type="revolute"', urdf))
    joints = len(re.findall(r'type="revolute"', urdf)) // fingers
    assert 3 <= fingers <= 5 and 2 <= joints <= 5
    # Collision geometry on every link, the tip link's included.
    links = re.findall(r'<link name="([^"]+)">(.*?)</link>', urdf)
    assert all("<collision>" in body for name, body in links), [n for n, b in links]
    assert sum(name.endswith("_tip") for name, body in links) == fingers
    # The palm disc's underside is above the first link's reach straight up (and its
    # radius): the first flexion may turn the link vertical.
    palm_z = float(re.search(r'<link name="palm"><collision><origin xyz="0 0 ([0-9.]+)"', urdf)[1])
    first = re.search(r'<link name="f1_link1">.*?<cylinder radius="([0-9.]+)" length="([0-9.]+)"',
                      urdf)
    assert palm_z - 0.003 > float(first[2]) + float(first[1])
    scene = tmp_path / "scene.yaml"
    scene.write_text(scene_with(source, hand_yaml))
    assert handsim.load_scenario(str(scene)).fingers == fingers


def test_the_same_seed_writes_the_same_hand_and_nothing_is_replaced(source, tmp_path):
    assert make(source, tmp_path / "a", "--seed", "7").returncode == 0
    assert make(source, tmp_path / "b", "--seed", "7").returncode == 0
    for name in ("hand_seed7.urdf", "hand_seed7.yaml"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    before = (tmp_path / "a" / "hand_seed7.urdf").read_bytes()
    again = make(source, tmp_path / "a", "--seed", "7")
    assert again.returncode == 1 and "exists: not replaced" in again.stderr
    assert (tmp_path / "a" / "hand_seed7.urdf").read_bytes() == before


def test_the_held_out_hand_is_the_issues(source, tmp_path):
    p = make(source, tmp_path, "--held-out")
    assert p.returncode == 0, p.stderr
    urdf = (tmp_path / "hand_held_out.urdf").read_text()
    assert len(re.findall(r'_abduct"', urdf)) == 3
    assert len(re.findall(r'type="revolute"', urdf)) == 12
    links = re.findall(r'<link name="f\d_link\d">.*?<cylinder radius="([0-9.]+)"', urdf)
    assert len(links) == 9 and set(links) == {"0.006"}
    assert re.search(r'<link name="f1_tip">.*?<sphere radius="0.008"/>', urdf)


def test_the_scenes_are_the_task_with_the_hand_on_each_object(source, tmp_path):
    p = make(source, tmp_path, "--held-out", "--scenes")
    assert p.returncode == 0, p.stderr
    for name in ("cylinder", "cylinder4", "sphere5", "box", "capsule"):
        sc = handsim.load_scenario(str(tmp_path / f"held_out_{name}.yaml"))
        assert sc.name == f"held_out_{name}" and sc.fingers == 3 and sc.duration == 3.0


def run_headless(handsim_exe, scene, out):
    """The run's summary.json, after `handsim run SCENE --no-render --no-replay`."""
    p = subprocess.run([handsim_exe, "run", str(scene), "--no-render", "--no-replay", "--quiet",
                        "--out", str(out)], capture_output=True, text=True)
    assert (out / "summary.json").exists(), p.stderr
    return json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def held_out(source, tmp_path_factory):
    out = tmp_path_factory.mktemp("held_out")
    p = make(source, out, "--held-out", "--scenes")
    assert p.returncode == 0, p.stderr
    return out


# The issue's hand, never tuned, on every object: only its fingertips touch (no link, palm,
# support or other finger in any period) and every criterion of the task is met.
@pytest.mark.parametrize("name", ["cylinder", "cylinder4", "sphere5", "box", "capsule"])
def test_the_held_out_hand_grasps_lifts_and_turns_with_its_fingertips_alone(
        handsim_exe, held_out, tmp_path, name):
    summary = run_headless(handsim_exe, held_out / f"held_out_{name}.yaml", tmp_path / "run")
    unplanned = summary["unplanned_contact_periods"]
    assert unplanned["by_place"] == {}, unplanned
    failed = {group: result for group, result in summary["criteria"].items()
              if isinstance(result, dict) and result.get("ok") is False}
    assert summary["status"] == "completed" and not failed, (summary["message"], failed)


def test_the_family_table_has_a_row_per_pair_and_a_cause_per_failure(source, handsim_exe,
                                                                      tmp_path):
    """tools/hand_family.py on two seeds: seed 1 is a two-joint hand the controller refuses,
    seed 4 a redundant one that passes."""
    tool = str(source / "tools" / "hand_family.py")
    args = [sys.executable, tool, "--handsim", handsim_exe, "--out", str(tmp_path)]
    p = subprocess.run(args + ["--seeds", "5"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    table = (tmp_path / "family.md").read_text()
    assert table == p.stdout
    rows = [line.split(" | ") for line in table.splitlines() if re.match(r"\| \d", line)]
    assert len(rows) == 15
    for seed, hand, name, result, why in rows:
        assert result == "pass" or why.strip(" |"), (seed, name, result)
    assert [r[3] for r in rows if r[0] == "| 1"] == ["refused"] * 3
    assert "cannot reach its pre-grasp point" in rows[3][4]
    assert "its 2 joints move its fingertip over a surface" in rows[3][4]
    assert [r[3] for r in rows if r[0] == "| 4"] == ["pass"] * 3
    # Seed 3's three-joint fingers lie on the cylinder and the box at every height tried:
    # refused, saying so, rather than run.
    seed3 = {r[2]: r for r in rows if r[0] == "| 3"}
    for name in ("cylinder", "box"):
        assert seed3[name][3] == "refused", seed3[name]
        assert "without a joint to spare cannot keep their links off" in seed3[name][4]
    assert seed3["sphere5"][3] == "pass"
    assert table.startswith(f"{sum(r[3] == 'pass' for r in rows)} of 15 ")
    again = subprocess.run(args + ["--seeds", "1"], capture_output=True, text=True)
    assert again.returncode == 1 and "exists: not replaced" in again.stderr
    assert (tmp_path / "family.md").read_text() == table


def test_a_redundant_finger_keeps_its_joints_off_their_limits(source, handsim_exe, tmp_path):
    """Seed 0 (four fingers of five joints) on the cylinder: its last flexion was held at
    its limit through the lift and the hold, and the limit's torque took the yaw correction
    the fingers were to push (end orientation error 0.014 rad). Kept off the limits, every
    criterion is met."""
    p = make(source, tmp_path, "--seed", "0", "--scenes")
    assert p.returncode == 0, p.stderr
    summary = run_headless(handsim_exe, tmp_path / "seed0_cylinder.yaml", tmp_path / "run")
    failed = {group: result for group, result in summary["criteria"].items()
              if isinstance(result, dict) and result.get("ok") is False}
    assert summary["status"] == "completed" and not failed, (summary["message"], failed)
    urdf = (tmp_path / "hand_seed0.urdf").read_text()
    with open(tmp_path / "run" / "log.csv") as f:
        rows = list(csv.DictReader(f))
    for finger in range(1, 5):
        limits = re.findall(rf'<joint name="f{finger}_(?:abduct|flex\d)".*?lower="([^"]+)" '
                            r'upper="([^"]+)"', urdf)
        assert len(limits) == 5
        for row in rows:
            # From the lift on: it touches with the joint at its limit (the approach and
            # the closing do not look at the limits) and moves it off within 0.2 s.
            if row["phase"] not in ("lift", "hold"):
                continue
            for j, (lower, upper) in enumerate(limits, start=1):
                q = float(row[f"f{finger}_q{j}"])
                assert float(lower) + 0.05 < q < float(upper) - 0.05, (row["t"], finger, j, q)


def test_five_fingers_on_a_box_keep_apart(source, handsim_exe, tmp_path):
    """Seed 5 (five fingers of four joints) on the box: two fingers face one side. Spread
    along it (contact_placement.cpp), and with their postures carried along the approach
    rather than arriving elsewhere, they never touch each other (before both: 35 periods
    of f3 on f4, at the tips; with the spread alone 6, their middle links in the
    approach), and every criterion is met."""
    p = make(source, tmp_path, "--seed", "5", "--scenes")
    assert p.returncode == 0, p.stderr
    summary = run_headless(handsim_exe, tmp_path / "seed5_box.yaml", tmp_path / "run")
    assert summary["unplanned_contact_periods"]["by_place"] == {}, summary["unplanned_contact_periods"]
    failed = {group: result for group, result in summary["criteria"].items()
              if isinstance(result, dict) and result.get("ok") is False}
    assert summary["status"] == "completed" and not failed, (summary["message"], failed)
