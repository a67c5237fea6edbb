#!/usr/bin/env python3
"""Writes a URDF hand handsim has never seen, and the scene's hand block that uses it.

  tools/make_hand.py --seed 7 --out DIR          a hand drawn from seed 7
  tools/make_hand.py --held-out --out DIR        the fixed hand of docs/simulated-hand.md
  tools/make_hand.py --seed 7 --out DIR --scenes  and the task's scene for each object

A hand is a palm (a thin disc above the fingers, out of their first links' reach) and 3-5
fingers evenly spaced on a ring,
each an abduction joint about the palm's normal, then 1-4 flexion joints, then a fixed
tip link. Every link has collision geometry: a cylinder along each flexing link, a
sphere at the knuckle and on the tip link. Drawn from the seed: the number of fingers and
of joints, the ring's radius, the links' lengths and radius, the tip's radius.

DIR gets hand_<name>.urdf and hand_<name>.yaml, a hand block for a scene's `hand:`
(`hand: {file: DIR/hand_<name>.yaml}`): the URDF, the palm's place, and per finger its tip
link, its fingertip (the tip link's sphere), where it starts (a fingertip point, solved
by inverse kinematics from a posture elbow up and out; a finger of two joints, which
reaches only a circle, at a posture) and that posture. Nothing in it is tuned to a task
but the reach: the links are long enough for the task's object, 3 cm across.
"""

import argparse
import math
import os
import random
import sys

# m, s: where the hand is: the palm 10 cm above the support's base, as the shipped hands.
PALM_HEIGHT = 0.1
# m: the task's object (the paper's box, the cylinder): its half width and its middle.
OBJECT_RADIUS, OBJECT_MIDDLE = 0.015, 0.047
# Fingertips of three joints or more start this far out from the hand's axis and this
# high, solved by inverse kinematics; a finger of two starts pointing up and in. The height
# is above every object of OBJECTS (their tops at 7.7 cm, a tip's radius at most 1 cm
# below its centre), so that no link starts inside one (the loader refuses a scene whose
# hand does).
START_OUT, START_HEIGHT = 0.05, 0.085
DENSITY = 1000.0  # kg/m^3: a link's mass from its cylinder
EFFORT = 0.6  # N m, every joint
TIP_MASS = 0.005  # kg


def draw(seed):
    """The hand's numbers for `seed`: its flexing links are long enough together to reach
    below the object's middle from the ring, with a fifth to spare."""
    rng = random.Random(seed)
    fingers = rng.randint(3, 5)
    joints = rng.randint(2, 5)
    ring = rng.uniform(0.065, 0.10)
    radius = rng.uniform(0.004, 0.007)
    tip = rng.uniform(radius + 0.001, 0.010)
    flexing = joints - 1
    # The reach a fingertip needs: from its knuckle to below the object's middle, with
    # a fifth to spare, spread over the flexing links, the first the longest.
    need = 1.2 * math.hypot(ring - 0.015, PALM_HEIGHT - 0.03)
    weights = [rng.uniform(0.8, 1.2) * (1.6 if k == 0 else 1.0) for k in range(flexing)]
    lengths = [need * w / sum(weights) for w in weights]
    if flexing == 1:
        # One flexing link turns its tip on a circle: one that meets the side of the 3 cm
        # object at its middle, with the tip's depth to spare.
        lengths = [math.hypot(ring - OBJECT_RADIUS - tip / 2, PALM_HEIGHT - OBJECT_MIDDLE)]
    return {"name": f"seed{seed}", "fingers": fingers, "ring": ring, "radius": radius,
            "tip": tip, "lengths": lengths}


def held_out():
    """The hand of the issue that found the link contacts: three fingers at 120 degrees on
    a ring of 8.5 cm, an abduction and three flexion joints each, cylinder links of 6 mm
    radius, a fixed tip link with an 8 mm sphere."""
    return {"name": "held_out", "fingers": 3, "ring": 0.085, "radius": 0.006, "tip": 0.008,
            "lengths": [0.05, 0.025, 0.017]}


def number(v):
    return f"{v:.12g}"


def inertial(mass, at, ixx, iyy, izz):
    return (f'<inertial><origin xyz="{at}"/><mass value="{number(mass)}"/>'
            f'<inertia ixx="{number(ixx)}" iyy="{number(iyy)}" izz="{number(izz)}" '
            'ixy="0" ixz="0" iyz="0"/></inertial>')


def rod(name, length, radius):
    """A flexing link along x: a cylinder of `length` from its joint."""
    mass = DENSITY * math.pi * radius ** 2 * length
    along = mass * radius ** 2 / 2
    across = mass * (3 * radius ** 2 + length ** 2) / 12
    mid = f"{number(length / 2)} 0 0"
    return (f'  <link name="{name}">{inertial(mass, mid, along, across, across)}'
            f'<collision><origin xyz="{mid}" rpy="0 {number(math.pi / 2)} 0"/>'
            f'<geometry><cylinder radius="{number(radius)}" length="{number(length)}"/>'
            '</geometry></collision></link>\n')


def ball(name, radius, mass):
    i = 0.4 * mass * radius ** 2
    return (f'  <link name="{name}">{inertial(mass, "0 0 0", i, i, i)}'
            f'<collision><geometry><sphere radius="{number(radius)}"/></geometry></collision>'
            '</link>\n')


def joint(name, parent, child, xyz, rpy, axis, lower, upper):
    return (f'  <joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
            f'<limit lower="{number(lower)}" upper="{number(upper)}" effort="{EFFORT}" '
            'velocity="8"/></joint>\n')


def palm_offset(h):
    """m: the palm disc's centre above the knuckles. The first flexion may turn its link
    straight up (its limit is -90 degrees), so the disc sits above that link's reach,
    its own half thickness, the link's radius and 5 mm to spare: no finger's first link
    can meet it."""
    return h["lengths"][0] + 0.003 + h["radius"] + 0.005


def urdf(h):
    out = [f'<?xml version="1.0"?>\n<!-- Written by tools/make_hand.py ({h["name"]}). '
           'Metres, kilograms, radians. -->\n<robot name="' + h["name"] + '">\n',
           f'  <link name="palm"><collision><origin xyz="0 0 {number(palm_offset(h))}"/><geometry>'
           f'<cylinder radius="{number(h["ring"] - 0.01)}" length="0.006"/></geometry>'
           '</collision></link>\n']
    for i in range(h["fingers"]):
        a = 2 * math.pi * i / h["fingers"]
        f = f"f{i + 1}"
        at = f"{number(h['ring'] * math.cos(a))} {number(h['ring'] * math.sin(a))} 0"
        # The finger's x toward the hand's axis.
        out.append(joint(f"{f}_abduct", "palm", f"{f}_knuckle", at, f"0 0 {number(a + math.pi)}",
                         "0 0 1", -math.pi / 3, math.pi / 3))
        out.append(ball(f"{f}_knuckle", h["radius"] + 0.001, 0.01))
        parent, x = f"{f}_knuckle", 0.0
        for k, length in enumerate(h["lengths"]):
            child = f"{f}_link{k + 1}"
            lower, upper = (-math.pi / 2, 2 * math.pi / 3) if k == 0 else (-math.pi / 18, 17 * math.pi / 18)
            out.append(joint(f"{f}_flex{k + 1}", parent, child, f"{number(x)} 0 0", "0 0 0",
                             "0 1 0", lower, upper))
            out.append(rod(child, length, h["radius"]))
            parent, x = child, length
        out.append(f'  <joint name="{f}_tip_joint" type="fixed"><parent link="{parent}"/>'
                   f'<child link="{f}_tip"/><origin xyz="{number(x)} 0 0"/></joint>\n')
        out.append(ball(f"{f}_tip", h["tip"], TIP_MASS))
    out.append("</robot>\n")
    return "".join(out)


def start_out(h):
    """m: the start's distance from the hand's axis. Two flexing links fold no nearer their
    knuckle than the difference of their lengths: where START_OUT is nearer than that (and
    a twentieth), the start moves in toward the axis until it is not."""
    drop = PALM_HEIGHT - START_HEIGHT
    if len(h["lengths"]) == 2:
        least = 1.05 * abs(h["lengths"][0] - h["lengths"][1])
        if math.hypot(h["ring"] - START_OUT, drop) < least:
            return h["ring"] - math.sqrt(least ** 2 - drop ** 2)
    return START_OUT


def hand_block(h, urdf_name):
    """The scene's hand block: YAML text."""
    flexing = len(h["lengths"])
    # Elbow up and out: the first flexion up, the others bent down in equal shares.
    start = [0.0, -17.0] + [100.0 / max(1, flexing - 1)] * (flexing - 1)
    lines = [f"# Written by tools/make_hand.py ({h['name']}): a hand block for a scene's hand key.",
             f"urdf: {urdf_name}",
             f"position: [0, 0, {PALM_HEIGHT}]",
             "fingers:"]
    if flexing == 1:
        start = [0.0, -60.0]
    posture = ", ".join(number(v) for v in start)
    for i in range(h["fingers"]):
        a = 2 * math.pi * i / h["fingers"]
        f = f"f{i + 1}"
        out = start_out(h)
        tip0 = [out * math.cos(a), out * math.sin(a), START_HEIGHT]
        where = (f"initial_joints_deg: [{posture}]" if flexing == 1 else
                 f"initial_tip: [{', '.join(number(round(v, 6)) for v in tip0)}]")
        lines.append(
            f"  - {{name: {f}, tip_link: {f}_tip, tip: {{position: [0, 0, 0], radius: "
            f"{number(h['tip'])}, mass: {TIP_MASS}}}, ik_start_deg: [{posture}], {where}}}")
    return "\n".join(lines) + "\n"


# The task's objects (--scenes): the shipped 3 cm cylinder, and the shapes the hand issue
# found link contacts on. Centres at mid-height on the support (top at 1.7 cm).
OBJECTS = {
    "cylinder": {"shape": "cylinder", "radius": 0.015, "length": 0.06, "position": [0, 0, 0.047]},
    "cylinder4": {"shape": "cylinder", "radius": 0.02, "length": 0.06, "position": [0, 0, 0.047]},
    "sphere5": {"shape": "sphere", "radius": 0.025, "position": [0, 0, 0.042]},
    "box": {"size": [0.04, 0.04, 0.06], "position": [0, 0, 0.047]},
    "capsule": {"shape": "capsule", "radius": 0.015, "length": 0.03, "position": [0, 0, 0.047]},
}


def scenes(h, hand_yaml_name):
    """{file name: YAML text}: scenes/gripper_cylinder.yaml's task (grasp, lift to 8 cm
    turning by 30 degrees, hold) with this hand, for each object of OBJECTS."""
    import yaml
    template = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes",
                            "gripper_cylinder.yaml")
    with open(template) as f:
        task = yaml.safe_load(f)
    out = {}
    for name, shape in OBJECTS.items():
        sc = dict(task)
        sc["name"] = f"{h['name']}_{name}"
        sc["hand"] = {"file": hand_yaml_name}
        sc["object"] = dict(shape, mass=0.1, friction=1.0)
        sc.pop("render", None)  # headless: the criteria are the point
        out[f"{h['name']}_{name}.yaml"] = (
            f"# Written by tools/make_hand.py: scenes/gripper_cylinder.yaml's task with hand "
            f"{h['name']} on a {name}.\n" + yaml.safe_dump(sc, sort_keys=False))
    return out


def write_new(path, text):
    """Writes `text` to `path`, which must not exist: a run never overwrites what it did
    not write."""
    with open(path, "x") as f:
        f.write(text)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--seed", type=int, help="draw the hand from this seed")
    which.add_argument("--held-out", action="store_true", help="the fixed held-out hand")
    p.add_argument("--out", required=True, help="directory to write into (made if missing)")
    p.add_argument("--scenes", action="store_true",
                   help="also write the lift-and-turn task's scene for each object")
    a = p.parse_args(argv)
    h = held_out() if a.held_out else draw(a.seed)
    os.makedirs(a.out, exist_ok=True)
    urdf_name = f"hand_{h['name']}.urdf"
    try:
        write_new(os.path.join(a.out, urdf_name), urdf(h))
        write_new(os.path.join(a.out, f"hand_{h['name']}.yaml"), hand_block(h, urdf_name))
        if a.scenes:
            for name, text in scenes(h, f"hand_{h['name']}.yaml").items():
                write_new(os.path.join(a.out, name), text)
    except FileExistsError as e:
        print(f"make_hand.py: {e.filename} exists: not replaced", file=sys.stderr)
        return 1
    print(os.path.join(a.out, f"hand_{h['name']}.yaml"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
