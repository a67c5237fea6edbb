"""handsim.gfo against the paper's published numbers, the executable's answers, the
physics (W F = Q, forces in their cones) and its own single-grasp calls."""

import json
import subprocess

import numpy as np
import pytest

import handsim
from handsim import gfo


@pytest.fixture
def example1(source):
    return gfo.load_grasp(str(source / "scenes/grasps/paper_example1.yaml"))


def sigma_args(g):
    return dict(alpha=g["alpha"], dead_band=g["dead_band"], max_iterations=g["max_iterations"],
                gravity=g["gravity"])


def test_example_1_gives_the_papers_numbers(example1):
    r = gfo.SigmaSolver(**sigma_args(example1)).solve(
        example1["positions"], example1["normals"], example1["mu"], example1["wrench"],
        example1["mass"])
    assert r["status"] == "converged"
    assert r["iterations"] == 32
    assert round(r["norm"], 2) == 19.57
    assert r["forces"].shape == (4, 3)


def test_sigma_and_exact_equal_the_executables_answers(example1, source, handsim_exe):
    path = str(source / "scenes/grasps/paper_example1.yaml")
    cli = json.loads(subprocess.run([handsim_exe, "solve", path, "--method", "sigma", "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    r = gfo.SigmaSolver(**sigma_args(example1)).solve(
        example1["positions"], example1["normals"], example1["mu"], example1["wrench"],
        example1["mass"])
    assert r["iterations"] == cli["iterations"]
    np.testing.assert_array_equal(r["forces"], np.array(cli["forces"]))
    np.testing.assert_array_equal(r["sigma"], np.array(cli["sigma"]))
    cli = json.loads(subprocess.run([handsim_exe, "solve", path, "--method", "exact", "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    e = gfo.ExactSolver().solve(example1["positions"], example1["normals"], example1["mu"],
                                example1["wrench"])
    assert e["status"] == "optimal" and e["iterations"] == cli["iterations"]
    np.testing.assert_array_equal(e["forces"], np.array(cli["forces"]))


def test_the_forces_apply_the_wrench_inside_their_cones(example1):
    g = example1
    W = gfo.grasp_matrix(g["positions"])
    for r in (gfo.SigmaSolver().solve(g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"]),
              gfo.ExactSolver().solve(g["positions"], g["normals"], g["mu"], g["wrench"])):
        F = r["forces"]
        np.testing.assert_allclose(W @ F.ravel(), g["wrench"], atol=1e-9)
        n = g["normals"] / np.linalg.norm(g["normals"], axis=1, keepdims=True)
        fn = np.sum(F * n, axis=1)
        ft = np.linalg.norm(F - fn[:, None] * n, axis=1)
        assert np.all(fn > 0) and np.all(ft <= g["mu"] * fn * (1 + 1e-9))
        np.testing.assert_allclose(r["ratios"], ft / fn, rtol=1e-12)


def test_the_grasp_matrix_is_the_papers_block_form():
    p = np.array([[0.1, -0.2, 0.3], [0.0, 0.5, -1.0]])
    W = gfo.grasp_matrix(p)
    for i, (x, y, z) in enumerate(p):
        np.testing.assert_array_equal(W[:3, 3 * i:3 * i + 3], np.eye(3))
        np.testing.assert_array_equal(W[3:, 3 * i:3 * i + 3], [[0, -z, y], [z, 0, -x], [-y, x, 0]])
    n = np.array([[0, 0, 1.0], [1.0, 0, 0]])
    Ws = gfo.grasp_matrix(p, n, model="soft")
    assert Ws.shape == (6, 8)
    np.testing.assert_array_equal(Ws[3:, 3], n[0])


def test_a_warm_start_from_the_last_weights_converges_at_once(example1):
    g, s = example1, gfo.SigmaSolver()
    first = s.solve(g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"])
    again = s.solve(g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"],
                    sigma0=first["sigma"])
    assert first["iterations"] > 10 and again["iterations"] == 1


def test_the_soft_model_solves_example_2(source):
    g = gfo.load_grasp(str(source / "scenes/grasps/paper_example2.yaml"))
    assert g["model"] == "soft"
    r = gfo.SigmaSolver(model="soft", **sigma_args(g)).solve(
        g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"], mu_torsion=g["mu_torsion"])
    assert r["status"] == "converged" and r["forces"].shape == (4, 4)
    W = gfo.grasp_matrix(g["positions"], g["normals"], model="soft")
    np.testing.assert_allclose(W @ r["forces"].ravel(), g["wrench"], atol=1e-9)


def test_the_margin_equals_the_executables(example1, source, handsim_exe):
    cli = json.loads(subprocess.run(
        [handsim_exe, "margin", str(source / "scenes/grasps/paper_example1.yaml"), "--json"],
        check=True, capture_output=True, text=True).stdout)
    g = example1
    m = gfo.margin(g["positions"], g["normals"], g["wrench"], g["mass"], **sigma_args(g))
    assert m["mu_min_exact"] == cli["mu_min_exact"] and m["mu_min_sigma"] == cli["mu_min_sigma"]


def random_grasps(n, m, seed):
    """Contacts on a unit sphere, normals inward, a random wrench of moderate size."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, m, 3))
    p /= np.linalg.norm(p, axis=2, keepdims=True)
    q = np.concatenate([rng.normal(0, 1, (n, 3)) + [0, 0, 9.81], rng.normal(0, 0.3, (n, 3))], 1)
    return p, -p, q


@pytest.mark.parametrize("m", [3, 4, 6])
def test_a_batch_equals_its_grasps_solved_one_by_one(m):
    p, nrm, q = random_grasps(40, m, seed=m)
    mu = np.linspace(0.4, 1.2, 40)[:, None] * np.ones(m)
    b = gfo.sigma_batch(p, nrm, mu, q, 1.0)
    e = gfo.exact_batch(p, nrm, mu, q)
    s, x = gfo.SigmaSolver(), gfo.ExactSolver()
    statuses = set()
    for k in range(40):
        r = s.solve(p[k], nrm[k], mu[k], q[k], 1.0)
        assert b["status"][k] == r["status"] and b["iterations"][k] == r["iterations"]
        statuses.add(r["status"])
        if r["forces"].size:
            np.testing.assert_array_equal(b["forces"][k], r["forces"])
        r = x.solve(p[k], nrm[k], mu[k], q[k])
        assert e["status"][k] == r["status"]
        if r["forces"].size:
            np.testing.assert_array_equal(e["forces"][k], r["forces"])
    assert "converged" in statuses


def test_a_degenerate_or_hopeless_grasp_is_a_status_never_nan():
    collinear = np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]])
    r = gfo.SigmaSolver().solve(collinear, [[1, 0, 0]] * 3, 0.5, [0, 0, 9.81, 0, 0, 0], 1.0)
    assert r["status"] == "degenerate_grasp"
    assert np.all(np.isfinite(r["forces"]))
    # Two contacts pushing from one side cannot hold anything up: the exact solver proves it.
    p = np.array([[-1, 0, 0.0], [-1, 1, 0], [-1, -1, 0.5]])
    e = gfo.ExactSolver().solve(p, [[1, 0, 0]] * 3, 0.3, [0, 0, 9.81, 0, 0, 0])
    assert e["status"] == "infeasible" and "certificate" in e
    s = gfo.SigmaSolver(max_iterations=500).solve(p, [[1, 0, 0]] * 3, 0.3,
                                                  [0, 0, 9.81, 0, 0, 0], 1.0)
    assert s["status"] == "not_converged" and np.all(np.isfinite(s["forces"]))
    # In a batch, the infeasible grasp has no forces and no norm: NaN, as the docs say.
    b = gfo.exact_batch(p[None], np.array([[[1.0, 0, 0]] * 3]), 0.3, [0, 0, 9.81, 0, 0, 0])
    assert b["status"][0] == "infeasible"
    assert np.all(np.isnan(b["forces"][0])) and np.isnan(b["norm"][0])


def test_forces_beyond_a_double_are_a_status_never_nan(example1):
    g = example1
    with pytest.raises(ValueError, match="the forces overflow a double"):
        gfo.SigmaSolver(gravity=1e300).solve(g["positions"], g["normals"], g["mu"], g["wrench"],
                                             g["mass"])
    with pytest.raises(ValueError, match="grasp 0: the forces overflow a double"):
        gfo.sigma_batch(g["positions"][None], g["normals"][None], g["mu"], g["wrench"], g["mass"],
                        gravity=1e300)


def test_settings_are_checked_when_the_solver_is_made():
    for kwargs, message in [({"alpha": 2}, r"alpha must be in \(0, 1\), got 2"),
                            ({"dead_band": 0}, "dead_band must be in"),
                            ({"max_iterations": 10**6}, "max_iterations must be at most 10000"),
                            ({"gravity": -1}, "gravity must be positive")]:
        with pytest.raises(ValueError, match=message):
            gfo.SigmaSolver(**kwargs)
    with pytest.raises(ValueError, match="gap_tolerance must be in"):
        gfo.ExactSolver(gap_tolerance=2)
    with pytest.raises(ValueError, match="alpha must be in"):
        gfo.sigma_batch(np.zeros((1, 3, 3)), np.ones((1, 3, 3)), 0.5, np.zeros(6), 1.0, alpha=2)


def test_more_contacts_than_a_grasp_file_holds_are_refused_before_any_allocation(example1):
    s = gfo.SigmaSolver()
    for m in (65, 100_000):
        p = np.tile([0.01, 0, 0], (m, 1))
        with pytest.raises(ValueError, match=f"positions: {m} contacts; at most 64"):
            s.solve(p, p, 0.8, np.zeros(6), 0.1)
        with pytest.raises(ValueError, match="at most 64"):
            gfo.ExactSolver().solve(p, p, 0.8, np.zeros(6))
    with pytest.raises(ValueError, match="at most 64"):
        gfo.sigma_batch(np.zeros((1, 65, 3)), np.ones((1, 65, 3)), 0.5, np.zeros(6), 1.0)
    with pytest.raises(ValueError, match="at most 64"):
        gfo.grasp_matrix(np.zeros((65, 3)))
    # The solver is as it was.
    g = example1
    r = s.solve(g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"])
    assert r["status"] == "converged"


def test_a_solver_keeps_its_settings():
    s = gfo.SigmaSolver(alpha=0.5, dead_band=0.6, max_iterations=7, gravity=9.8)
    assert (s.model, s.alpha, s.dead_band, s.max_iterations, s.gravity) == ("point", 0.5, 0.6, 7, 9.8)
    p = np.array([[-1, 0, 0.0], [-1, 1, 0], [-1, -1, 0.5]])
    assert s.solve(p, [[1, 0, 0]] * 3, 0.3, [0, 0, 9.81, 0, 0, 0], 1.0)["iterations"] == 7
    assert gfo.ExactSolver(model="soft").model == "soft"


def test_bad_input_raises_with_the_reason():
    p = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"normals: expected shape \(3, 3\), got \(2, 3\)"):
        gfo.SigmaSolver().solve(p, np.ones((2, 3)), 0.5, np.zeros(6), 1.0)
    with pytest.raises(ValueError, match="mu: expected a number or one per contact"):
        gfo.SigmaSolver().solve(p, np.ones((3, 3)), [0.5, 0.5], np.zeros(6), 1.0)
    with pytest.raises(ValueError, match="model: expected point or soft"):
        gfo.grasp_matrix(p, model="hard")
    # The solver's own check, with its message.
    with pytest.raises(ValueError, match="friction"):
        gfo.SigmaSolver().solve(p + np.eye(3), -np.eye(3), -0.5, np.zeros(6), 1.0)
    with pytest.raises(ValueError, match="grasp 1: "):
        pp, nn, q = random_grasps(3, 3, seed=1)
        mu = np.array([[0.5] * 3, [0.5, -1, 0.5], [0.5] * 3])
        gfo.sigma_batch(pp, nn, mu, q, 1.0)


def test_a_bad_grasp_file_raises_the_executables_message(tmp_path, handsim_exe):
    bad = tmp_path / "bad.yaml"
    bad.write_text("model: point\nmass: 1\nwrench: [0, 0, 9.81, 0, 0, 0]\nfriction: 0.5\n"
                   "contacts:\n  - {position: [0, 0, 1], normal: [0, 0, -1], colour: red}\n")
    cli = subprocess.run([handsim_exe, "solve", str(bad)], capture_output=True, text=True)
    assert cli.returncode == 2
    with pytest.raises(handsim.LoadError) as e:
        gfo.load_grasp(str(bad))
    assert str(e.value) == cli.stderr.strip()
    assert "bad.yaml:6:" in str(e.value) and "colour" in str(e.value)
