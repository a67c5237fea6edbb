#!/usr/bin/python3
"""Your own grasp-force method in handsim's loop: a linearised-cone least-squares method
against the paper's sigma method, on the same scenario.

The method: each friction cone is replaced by the pyramid of its K inscribed edges,
F_i = sum_j l_ij (n_i + mu t_ij) with l_ij >= 0, and the forces are the least-squares
ones, min sum |F_i|^2 subject to W F = Q and a normal force of at least MIN_NORMAL_N on
every contact (a contact planned to go slack slides): a quadratic program in the l_ij,
solved by CVXOPT (Debian python3-cvxopt). Every force it returns is inside the true cone.

    PYTHONPATH=build/python python3 docs/examples/pyramid_force_method.py [SCENARIO]
"""

import math
import sys
import time

import numpy as np
from cvxopt import matrix, solvers

import handsim

solvers.options["show_progress"] = False
EDGES = 8  # pyramid edges per cone
MIN_NORMAL_N = 0.1  # as the controller's exact solver plans (control.grasp.min_normal_force)


def tangents(n):
    """Two unit vectors that make (n, t1, t2) orthonormal."""
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


class PyramidLeastSquares:
    """force_method(contacts, wrench, previous) for handsim.run()."""

    def __init__(self, edges=EDGES, min_normal=MIN_NORMAL_N):
        self.edges, self.min_normal = edges, min_normal
        self.calls, self.seconds, self.failures = 0, 0.0, 0

    def __call__(self, contacts, wrench, previous):
        t0 = time.perf_counter()
        p, n, mu = contacts["position"], contacts["normal"], contacts["mu"]
        m, k = len(p), self.edges
        E = np.zeros((3 * m, m * k))  # column (i, j): edge j of cone i
        for i in range(m):
            t1, t2 = tangents(n[i])
            # Inscribed: the pyramid's faces touch the cone where mu cos(pi/k) does.
            r = mu[i] * math.cos(math.pi / k)
            for j in range(k):
                a = 2 * math.pi * j / k
                E[3 * i:3 * i + 3, i * k + j] = n[i] + r * (math.cos(a) * t1 + math.sin(a) * t2)
        A = handsim.gfo.grasp_matrix(p) @ E
        P = E.T @ E + 1e-9 * np.eye(m * k)  # the small ridge makes the edge weights unique
        # l >= 0, and n_i . F_i = sum_j l_ij >= min_normal (each edge has n . e = 1).
        G = np.vstack([-np.eye(m * k), -np.kron(np.eye(m), np.ones((1, k)))])
        h = np.concatenate([np.zeros(m * k), -self.min_normal * np.ones(m)])
        sol = solvers.qp(matrix(P), matrix(np.zeros(m * k)), matrix(G), matrix(h), matrix(A),
                         matrix(np.asarray(wrench, float)))
        self.calls += 1
        self.seconds += time.perf_counter() - t0
        if sol["status"] != "optimal":
            self.failures += 1
            return None  # no forces this period: the fingers hold their last ones
        return (E @ np.array(sol["x"]).ravel()).reshape(m, 3)


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "scenes/screwing.yaml"
    scenario = handsim.load_scenario(path)
    pyramid = PyramidLeastSquares()
    runs = {"sigma method": handsim.run(scenario), "pyramid least squares": handsim.run(
        scenario, force_method=pyramid)}
    print(f"{path}: {scenario.name}, {scenario.duration:g} s")
    for name, r in runs.items():
        c = handsim.criteria(r, scenario)
        log = r["log"]
        solved = log["solve_status"] != ""
        failed = [k for k, v in c.items() if isinstance(v, dict) and v.get("ok") is False]
        print(f"  {name:22s} {r['summary']['status']}, criteria"
              f" {'met' if c['ok'] else 'NOT met (' + ', '.join(failed) + ')'}:"
              f" tracking {c['tracking']['max_position_error_mm']:.3f} mm,"
              f" friction ratio {c['no_slip']['max_friction_ratio']:.3f} (mu"
              f" {c['no_slip']['friction']:g}), slip {c['no_slip']['max_slip_mm']:.3f} mm,"
              f" solve {np.median(log['solve_us'][solved]):.1f} us median")
    print(f"  pyramid: {pyramid.calls} calls, {1e3 * pyramid.seconds / max(pyramid.calls, 1):.2f} ms"
          f" per call, {pyramid.failures} without a solution")


if __name__ == "__main__":
    main()
