#!/usr/bin/python3
"""handsim's exact solver against CVXOPT on random grasps (CTest: exact_vs_cvxopt).

    tests/gfo/exact_oracle_test.py HANDSIM_EXE [--grasps N] [--seed S]

N random grasps (default 240), a quarter each of PCWF and SFCE, feasible and infeasible,
3-5 contacts on the faces of the task's box, a quarter with normal-force bounds (on every
contact, or on every other one). Each is written
as a grasp file and solved by `handsim solve --method both --json`; CVXOPT (Debian's
python3-cvxopt) classifies it (conelp) and gives the optimum (coneqp). Checks:
  - the same status: optimal <-> feasible, infeasible <-> infeasible;
  - the optimum norm to 1e-6 relative;
  - W F = Q and the cones for the exact forces, and for the sigma method's when it
    converged, with norm_sigma >= norm_exact;
  - on infeasible grasps, the certificate: y.Q < -bound and W_i^T y in each dual cone.
Grasps whose CVXOPT status changes under a 1e-3 change of friction sit on the feasibility
boundary, where either answer is right: they are regenerated, and their count is printed.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../oracle"))
import grasp_oracle  # noqa: E402

HALF = np.array([0.015, 0.015, 0.03])  # the task's 3 x 3 x 6 cm box


def random_grasp(rng, soft, infeasible, bounded):
    m = int(rng.integers(3, 6))
    contacts, F = [], []
    for i in range(m):
        axis, side = (i // 2) % 2, 1.0 if i % 2 == 0 else -1.0
        p = rng.uniform(-1, 1, 3) * HALF
        p[axis] = side * HALF[axis]
        n = np.zeros(3)
        n[axis] = -side
        mu = rng.uniform(0.4, 1.2)
        mut = 0.5 * mu * 0.01
        t1, t2 = grasp_oracle.tangents(n)
        fn, k, a, b = rng.uniform(0.1, 2.0), rng.uniform(0, 0.9), rng.uniform(0, 2 * np.pi), \
            rng.uniform(0, 2 * np.pi)
        t = np.cos(a) * t1 + np.sin(a) * t2
        if soft:
            F += list(fn * n + k * mu * fn * np.cos(b) * t) + [k * mut * fn * np.sin(b)]
        else:
            F += list(fn * n + k * mu * fn * t)
        c = {"position": p.tolist(), "normal": n.tolist(), "friction": mu}
        if soft:
            c["torsional_friction"] = mut
        if bounded == "all" or (bounded == "some" and i % 2 == 0):
            c["max_normal_force"] = float(rng.uniform(1.0, 3.0) * fn)
        contacts.append(c)
    g = {"model": "soft" if soft else "point", "mass": 0.1, "contacts": contacts,
         "wrench": [0.0] * 6}
    W = grasp_oracle.grasp_matrix(to_oracle(g))
    g["wrench"] = (W @ np.array(F)).tolist()
    if infeasible:
        # Less friction than the forces above used: often, not always, infeasible.
        scale = rng.uniform(0.05, 0.4)
        for c in contacts:
            c["friction"] *= scale
            if soft:
                c["torsional_friction"] *= scale
    return g


def to_oracle(g):
    soft = g["model"] == "soft"
    cs = []
    for c in g["contacts"]:
        n = np.array(c["normal"], float)
        cs.append({"r": np.array(c["position"], float), "n": n / np.linalg.norm(n),
                   "mu": c["friction"], "mut": c.get("torsional_friction", 1.0),
                   "fmax": c.get("max_normal_force")})
    return {"soft": soft, "Q": np.array(g["wrench"], float), "contacts": cs}


def with_friction(oracle, factor):
    o = {**oracle, "contacts": [dict(c) for c in oracle["contacts"]]}
    for c in o["contacts"]:
        c["mu"] *= factor
        c["mut"] *= factor
    return o


def dual_cone_ok(oracle, y, tol):
    """W_i^T y in the dual cone of every contact (the certificate without bounds)."""
    W = grasp_oracle.grasp_matrix(oracle)
    g = W.T @ y
    d = 4 if oracle["soft"] else 3
    for i, c in enumerate(oracle["contacts"]):
        gi = g[d * i:d * i + d]
        gn = gi[:3] @ c["n"]
        dual = c["mu"] * np.linalg.norm(gi[:3] - gn * c["n"])
        if oracle["soft"]:
            dual = np.hypot(dual, c["mut"] * gi[3])
        if dual > gn + tol:
            return False
    return True


def admissible(oracle, F, tol):
    d = 4 if oracle["soft"] else 3
    for i, c in enumerate(oracle["contacts"]):
        f = F[d * i:d * i + d]
        fn = f[:3] @ c["n"]
        t = np.linalg.norm(f[:3] - fn * c["n"])
        if oracle["soft"]:
            t = np.hypot(t, c["mu"] / c["mut"] * f[3])
        if t > c["mu"] * fn + tol * max(1.0, abs(fn)):
            return False
        if c.get("fmax") is not None and fn > c["fmax"] * (1 + tol):
            return False
    return True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("handsim")
    ap.add_argument("--grasps", type=int, default=240)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    failures, boundary, counts = [], 0, {}
    worst_rel = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        k = 0
        while k < args.grasps:
            soft, infeasible = bool(k % 2), bool((k // 2) % 2)
            # Bounds on every contact, or on every other one (so that the solver's lanes
            # hold a bounded and an unbounded contact side by side).
            bounded = {6: "all", 7: "some"}.get(k % 8, "none")
            g = random_grasp(rng, soft, infeasible, bounded)
            oracle = to_oracle(g)
            status = grasp_oracle.feasible(oracle)
            if status not in ("feasible", "infeasible") or any(
                    grasp_oracle.feasible(with_friction(oracle, f)) != status
                    for f in (1 - 1e-3, 1 + 1e-3)):
                boundary += 1
                continue
            path = os.path.join(tmp, f"g{k}.yaml")
            with open(path, "w") as f:
                json.dump(g, f)  # JSON is YAML
            run = subprocess.run([args.handsim, "solve", path, "--method", "both", "--json"],
                                 capture_output=True, text=True)
            # 3: a solver found no forces; 4: the sigma method's weights_at_bound.
            if run.returncode not in (0, 3, 4):
                failures.append(f"grasp {k}: exit {run.returncode}: {run.stderr.strip()}")
                k += 1
                continue
            out = json.loads(run.stdout)
            exact, sigma = out["exact"], out["sigma"]
            key = (g["model"], status)
            counts[key] = counts.get(key, 0) + 1
            want = "optimal" if status == "feasible" else "infeasible"
            if exact["status"] != want:
                failures.append(f"grasp {k} ({key}): handsim {exact['status']}, cvxopt {status}")
            elif want == "optimal":
                _, x = grasp_oracle.solve(oracle)
                ref = np.linalg.norm(x)
                rel = abs(exact["norm"] - ref) / ref
                worst_rel = max(worst_rel, rel)
                F = np.concatenate([np.array(f, float) for f in exact["forces"]])
                W = grasp_oracle.grasp_matrix(oracle)
                if rel > 1e-6:
                    failures.append(f"grasp {k}: norm {exact['norm']:.9g} vs cvxopt {ref:.9g}")
                if np.linalg.norm(W @ F - oracle["Q"]) > 1e-8 * max(1, np.linalg.norm(oracle["Q"])):
                    failures.append(f"grasp {k}: exact W F != Q")
                if not admissible(oracle, F, 1e-6):
                    failures.append(f"grasp {k}: exact forces outside a cone or bound")
                if sigma["status"] == "converged":
                    Fs = np.concatenate([np.array(f, float) for f in sigma["forces"]])
                    if sigma["norm"] < exact["norm"] * (1 - 1e-9):
                        failures.append(f"grasp {k}: sigma {sigma['norm']} below the optimum")
                    # Relative to the forces too: the method may squeeze far above |Q|.
                    scale = max(1, np.linalg.norm(oracle["Q"]), np.linalg.norm(Fs))
                    if np.linalg.norm(W @ Fs - oracle["Q"]) > 1e-9 * scale:
                        failures.append(f"grasp {k}: sigma W F != Q")
                    # Bounds are not the sigma method's: cones only.
                    if not admissible({**oracle, "contacts": [{**c, "fmax": None} for c in oracle["contacts"]]}, Fs, 0):
                        failures.append(f"grasp {k}: sigma forces outside a cone")
            else:
                y = np.array(exact["certificate"], float)
                bound = exact["certificate_bound"]
                if not y @ oracle["Q"] < -bound:
                    failures.append(f"grasp {k}: certificate y.Q = {y @ oracle['Q']} >= -{bound}")
                if bound == 0 and not dual_cone_ok(oracle, y, 1e-8):
                    failures.append(f"grasp {k}: certificate not in the dual cones")
            k += 1
    print(f"{args.grasps} grasps: " + ", ".join(f"{m} {s}: {n}" for (m, s), n in sorted(counts.items())))
    print(f"worst relative difference of the optimum norm: {worst_rel:.2e}")
    print(f"regenerated (on the feasibility boundary or cvxopt undecided): {boundary}")
    for f in failures[:20]:
        print("FAIL", f)
    if len(failures) > 20:
        print(f"... and {len(failures) - 20} more")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
