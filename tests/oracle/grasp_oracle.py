"""The exact grasp-force problem solved with CVXOPT (Debian python3-cvxopt): an
independent oracle for handsim's solvers.

    minimise F^T F  subject to  W F = Q  and every contact in its friction cone

PCWF cone: ||F_t|| <= mu f_n. SFCE cone: sqrt(||F_t||^2/mu^2 + m^2/mut^2) <= f_n. Both are
second-order cones, so the problem is a cone QP (cvxopt.solvers.coneqp).

Run with Debian's interpreter (/usr/bin/python3): a python3 from elsewhere on PATH does
not see Debian's cvxopt.
"""

import numpy as np
import yaml
from cvxopt import matrix, solvers


def load_grasp(path):
    """Reads a handsim grasp file into plain numpy arrays (no validation: handsim does it)."""
    with open(path) as f:
        g = yaml.safe_load(f)
    mu0 = g.get("friction")
    mut0 = g.get("torsional_friction")
    fmax0 = g.get("max_normal_force")
    contacts = []
    for c in g["contacts"]:
        n = np.array(c["normal"], float)
        contacts.append({
            "r": np.array(c["position"], float),
            "n": n / np.linalg.norm(n),
            "mu": float(c.get("friction", mu0)),
            "mut": float(c.get("torsional_friction", mut0 if mut0 is not None else 1.0)),
            "fmax": c.get("max_normal_force", fmax0),
        })
    return {"soft": g["model"] == "soft", "Q": np.array(g["wrench"], float),
            "contacts": contacts}


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def tangents(n):
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def grasp_matrix(grasp):
    d = 4 if grasp["soft"] else 3
    cs = grasp["contacts"]
    W = np.zeros((6, d * len(cs)))
    for i, c in enumerate(cs):
        W[:3, d * i:d * i + 3] = np.eye(3)
        W[3:, d * i:d * i + 3] = skew(c["r"])
        if grasp["soft"]:
            W[3:, d * i + 3] = c["n"]
    return W


def build(grasp):
    """The cone QP in cvxopt's form: P, q, G, h, dims, A, b. Normal-force bounds
    (max_normal_force) are linear inequalities f_n <= f_max."""
    d = 4 if grasp["soft"] else 3
    cs = grasp["contacts"]
    nvar = d * len(cs)
    lin_G, lin_h = [], []
    for i, c in enumerate(cs):
        if c.get("fmax") is not None:
            row = np.zeros(nvar)
            row[d * i:d * i + 3] = c["n"]
            lin_G.append(row)
            lin_h.append(float(c["fmax"]))
    G = np.zeros((d * len(cs), nvar))
    for i, c in enumerate(cs):
        t1, t2 = tangents(c["n"])
        rows = slice(d * i, d * i + d)
        block = np.zeros((d, d))
        if grasp["soft"]:
            # (f_n, F_t/mu, m/mut) in the cone of dimension 4.
            block[0, :3] = c["n"]
            block[1, :3] = t1 / c["mu"]
            block[2, :3] = t2 / c["mu"]
            block[3, 3] = 1.0 / c["mut"]
        else:
            block[0] = c["mu"] * c["n"]
            block[1] = t1
            block[2] = t2
        G[rows, d * i:d * i + d] = -block  # s = h - G x = block x in the cone
    if lin_G:
        G = np.vstack([np.array(lin_G), G])
    h = np.concatenate([np.array(lin_h), np.zeros(d * len(cs))])
    return (matrix(2.0 * np.eye(nvar)), matrix(np.zeros(nvar)), matrix(G), matrix(h),
            {"l": len(lin_G), "q": [d] * len(cs), "s": []},
            matrix(grasp_matrix(grasp)), matrix(grasp["Q"]))


def feasible(grasp, tol=1e-9):
    """'feasible', 'infeasible' or cvxopt's own word: conelp on a zero objective, which
    (unlike coneqp) certifies primal infeasibility."""
    _, _, G, h, dims, A, b = build(grasp)
    c = matrix(np.zeros(G.size[1]))
    sol = solvers.conelp(c, G, h, dims, A, b, options=options(tol))
    return {"optimal": "feasible", "primal infeasible": "infeasible"}.get(sol["status"],
                                                                         sol["status"])


def options(tol=1e-8):
    return {"show_progress": False, "abstol": tol, "reltol": tol, "feastol": tol,
            "maxiters": 200}


def solve(grasp, tol=1e-8):
    """Returns (status, F or None). status is cvxopt's: 'optimal', 'unknown', ...

    1e-8 is the tightest tolerance at which cvxopt still reports 'optimal' on the paper's
    examples; the optimum norm then agrees with tighter runs to about 1e-9 relative.
    """
    P, q, G, h, dims, A, b = build(grasp)
    sol = solvers.coneqp(P, q, G, h, dims, A, b, options=options(tol))
    x = None if sol["x"] is None else np.array(sol["x"]).ravel()
    return sol["status"], x
