#!/usr/bin/python3
"""Prints a grasp file of N random point contacts on the faces of a 2 x 2 x 2 box, each
pushing inward, holding 1 kg (mu 0.6): inputs for timing the solvers at a size.

    tools/random_grasp.py N [--seed S] > grasp.yaml
"""
import argparse
import random


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("contacts", type=int)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    print("model: point\nmass: 1.0\nwrench: [0, 0, 9.81, 0, 0, 0]\nfriction: 0.6\ncontacts:")
    for _ in range(args.contacts):
        axis, side = rng.randrange(3), rng.choice([-1, 1])
        p = [rng.uniform(-1, 1) for _ in range(3)]
        p[axis] = side
        n = [0, 0, 0]
        n[axis] = -side
        print(f"  - {{position: [{p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}], normal: [{n[0]}, {n[1]}, {n[2]}]}}")
    print("solver: {alpha: 0.9, dead_band: 0.7, max_iterations: 10000}")


if __name__ == "__main__":
    main()
