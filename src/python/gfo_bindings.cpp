// handsim.gfo: the sigma method, the exact solver, the friction margin and the grasp
// matrix on numpy arrays. docs/python.md describes the calls.
#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/margin.h"
#include "handsim/gfo/sigma_solver.h"
#include "handsim/scenario/grasp_file.h"
#include "handsim/scenario/load_error.h"

namespace handsim::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

gfo::ContactModel model_of(const std::string& name) {
  for (std::size_t k = 0; k < gfo::kContactModelNames.size(); ++k)
    if (name == gfo::kContactModelNames[k]) return static_cast<gfo::ContactModel>(k);
  throw py::value_error("model: expected point or soft, got '" + name + "'");
}

// Checks that `a` has `dims` dimensions of the sizes given (-1: any), naming it.
void expect_shape(const Array& a, const char* name, std::initializer_list<py::ssize_t> dims) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(dims.size());
  std::string want = "(";
  int k = 0;
  for (const py::ssize_t d : dims) {
    if (ok && d >= 0 && a.shape(k) != d) ok = false;
    want += (k ? ", " : "") + (d >= 0 ? std::to_string(d) : std::string(k == 0 ? "m" : "n"));
    ++k;
  }
  want += dims.size() == 1 ? ",)" : ")";
  if (ok) return;
  std::string got = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
  got += a.ndim() == 1 ? ",)" : ")";
  throw py::value_error(std::string(name) + ": expected shape " + want + ", got " + got);
}

// A per-contact parameter: one number for every contact, or one per contact (m,).
class PerContact {
 public:
  PerContact(py::handle h, py::ssize_t m, const char* name) {
    if (PyFloat_Check(h.ptr()) || PyLong_Check(h.ptr())) {
      value_ = h.cast<double>();
      return;
    }
    array_ = Array::ensure(h);
    if (array_ && array_.ndim() == 0) {
      value_ = *array_.data();
      return;
    }
    if (!array_ || array_.ndim() != 1 || array_.shape(0) != m)
      throw py::value_error(std::string(name) + ": expected a number or one per contact (" +
                            std::to_string(m) + ")");
    data_ = array_.data();
  }
  explicit PerContact(double value) : value_(value) {}
  double operator[](py::ssize_t i) const { return data_ != nullptr ? data_[i] : value_; }

 private:
  Array array_;
  const double* data_ = nullptr;
  double value_ = 0;
};

// The contacts of one grasp into `out` (its storage reused): positions (m, 3) relative
// to the centre of mass, inward normals (m, 3), friction, torsional friction and
// normal-force bounds per contact.
void fill_contacts(std::vector<gfo::Contact>& out, const Array& positions, const Array& normals,
                   const PerContact& mu, const PerContact& mu_torsion,
                   const PerContact& max_normal_force) {
  const py::ssize_t m = positions.shape(0);
  out.resize(static_cast<std::size_t>(m));
  const double* P = positions.data();
  const double* N = normals.data();
  for (py::ssize_t i = 0; i < m; ++i) {
    gfo::Contact& k = out[static_cast<std::size_t>(i)];
    k.p_OC_W = Eigen::Vector3d(P[3 * i], P[3 * i + 1], P[3 * i + 2]);
    // The solvers normalise; a zero or non-finite normal is theirs to reject.
    k.n_W = Eigen::Vector3d(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
    k.mu = mu[i];
    k.mu_torsion = mu_torsion[i];
    k.max_normal_force = max_normal_force[i];
  }
}
// As many contacts as a grasp file may hold, checked before anything is allocated.
void check_contact_count(py::ssize_t m) {
  if (m > scenario::kMaxGraspContacts)
    throw py::value_error("positions: " + std::to_string(m) + " contacts; at most " +
                          std::to_string(scenario::kMaxGraspContacts) + " (as in a grasp file)");
}
void check_contact_shapes(const Array& positions, const Array& normals) {
  expect_shape(positions, "positions", {-1, 3});
  check_contact_count(positions.shape(0));
  expect_shape(normals, "normals", {positions.shape(0), 3});
}

// The settings' domains, as the solvers check them, and the iteration bound of a grasp
// file: a ValueError when the object is made, not at its first solve.
template <class Params>
Params checked(const Params& params) {
  char why[160];
  if (!gfo::check_params(params, why, sizeof why)) throw py::value_error(why);
  if (params.max_iterations > scenario::kMaxSigmaIterations)
    throw py::value_error("max_iterations must be at most " +
                          std::to_string(scenario::kMaxSigmaIterations) + ", got " +
                          std::to_string(params.max_iterations));
  return params;
}

gfo::Vector6d wrench_of(const double* w) {
  gfo::Vector6d q;
  for (int k = 0; k < 6; ++k) q(k) = w[k];
  return q;
}

gfo::SigmaParams sigma_params(double alpha, double dead_band, int max_iterations, double gravity) {
  return checked(gfo::SigmaParams{alpha, dead_band, max_iterations, gravity});
}

// The solvers' invalid-input message, as the CLI prints it, raised as ValueError.
template <class Result>
void raise_if_invalid(const Result& r, int grasp = -1) {
  if constexpr (requires { r.sigma; }) {
    if (r.status != gfo::SolveStatus::kInvalidInput) return;
  } else {
    if (r.status != gfo::ExactStatus::kInvalidInput) return;
  }
  const std::string where = grasp >= 0 ? "grasp " + std::to_string(grasp) + ": " : "";
  throw py::value_error(where + r.message.data());
}

template <class Vec>
py::array_t<double> vector_array(const Vec& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}
// Stacked per-contact forces as (m, d).
template <class Vec>
py::array_t<double> force_array(const Vec& forces, int m) {
  const py::ssize_t d = m > 0 ? forces.size() / m : 3;
  py::array_t<double> a({static_cast<py::ssize_t>(m), d});
  std::copy(forces.data(), forces.data() + forces.size(), a.mutable_data());
  return a;
}
// Friction ratios, None where a contact does not push (its ratio is kRatioNotPushing).
template <class Vec>
py::array_t<double> ratio_array(const Vec& ratios) {
  py::array_t<double> a(static_cast<py::ssize_t>(ratios.size()));
  for (int i = 0; i < ratios.size(); ++i)
    a.mutable_data()[i] =
        ratios(i) == gfo::kRatioNotPushing ? std::numeric_limits<double>::infinity() : ratios(i);
  return a;
}

template <class Result>
py::dict sigma_dict(const Result& r) {
  return py::dict(
      "status"_a = gfo::to_string(r.status), "message"_a = std::string(r.message.data()),
      "iterations"_a = r.iterations, "forces"_a = force_array(r.forces, r.num_contacts()),
      "sigma"_a = vector_array(r.sigma), "ratios"_a = ratio_array(r.ratios), "norm"_a = r.norm);
}

template <class Result>
py::dict exact_dict(const Result& r) {
  py::dict d("status"_a = gfo::to_string(r.status), "message"_a = std::string(r.message.data()),
             "iterations"_a = r.iterations, "forces"_a = force_array(r.forces, r.num_contacts()),
             "ratios"_a = ratio_array(r.ratios), "norm"_a = r.norm, "gap"_a = r.gap,
             "primal_residual"_a = r.primal_residual, "dual_residual"_a = r.dual_residual);
  if (r.status == gfo::ExactStatus::kInfeasible) {
    d["certificate"] = vector_array(r.certificate);
    d["certificate_bound"] = r.certificate_bound;
  }
  return d;
}

constexpr double kNoBound = std::numeric_limits<double>::infinity();

// The sigma method with its settings and a kept workspace: the hand's fixed-size solver
// up to its capacity, the general one beyond, as `handsim solve` chooses. The settings are
// the object's, so that a call in a loop passes only the grasp.
class PySigmaSolver {
 public:
  PySigmaSolver(const std::string& model, double alpha, double dead_band, int max_iterations,
                double gravity)
      : model_(model_of(model)), params_(sigma_params(alpha, dead_band, max_iterations, gravity)) {}

  py::dict solve(const Array& positions, const Array& normals, py::handle mu, const Array& wrench,
                 double mass, py::handle mu_torsion, py::handle sigma0) {
    check_contact_shapes(positions, normals);
    expect_shape(wrench, "wrench", {6});
    const py::ssize_t m = positions.shape(0);
    fill_contacts(contacts_, positions, normals, PerContact(mu, m, "mu"),
                  PerContact(mu_torsion, m, "mu_torsion"), PerContact(kNoBound));
    const gfo::GraspProblem p{model_, contacts_, wrench_of(wrench.data()), mass};
    if (!sigma0.is_none()) {
      const PerContact s0(sigma0, m, "sigma0");
      sigma0_.resize(static_cast<std::size_t>(m));
      for (py::ssize_t i = 0; i < m; ++i) sigma0_[static_cast<std::size_t>(i)] = s0[i];
    }
    const auto run = [&](auto& solver) {
      const auto& r =
          sigma0.is_none() ? solver.solve(p, params_) : solver.solve(p, params_, sigma0_);
      raise_if_invalid(r);
      return sigma_dict(r);
    };
    return m <= gfo::kHandMaxContacts ? run(hand_) : run(any_);
  }

  gfo::ContactModel model_;
  gfo::SigmaParams params_;

 private:
  std::vector<gfo::Contact> contacts_;
  std::vector<double> sigma0_;
  gfo::HandSigmaSolver hand_;
  gfo::SigmaSolver any_;
};

class PyExactSolver {
 public:
  PyExactSolver(const std::string& model, const gfo::ExactParams& params)
      : model_(model_of(model)), params_(checked(params)) {}

  py::dict solve(const Array& positions, const Array& normals, py::handle mu, const Array& wrench,
                 py::handle mu_torsion, py::handle max_normal_force) {
    check_contact_shapes(positions, normals);
    expect_shape(wrench, "wrench", {6});
    const py::ssize_t m = positions.shape(0);
    fill_contacts(contacts_, positions, normals, PerContact(mu, m, "mu"),
                  PerContact(mu_torsion, m, "mu_torsion"),
                  max_normal_force.is_none() ? PerContact(kNoBound)
                                             : PerContact(max_normal_force, m, "max_normal_force"));
    const gfo::GraspProblem p{model_, contacts_, wrench_of(wrench.data()), 0.0};
    const auto run = [&](auto& solver) {
      const auto& r = solver.solve(p, params_);
      raise_if_invalid(r);
      return exact_dict(r);
    };
    return m <= gfo::kHandMaxContacts ? run(hand_) : run(any_);
  }

  gfo::ContactModel model_;
  gfo::ExactParams params_;

 private:
  std::vector<gfo::Contact> contacts_;
  gfo::HandExactSolver hand_;
  gfo::ExactSolver any_;
};

gfo::ExactParams exact_params(double gap_tolerance, double feasibility_tolerance,
                              int max_iterations, double warm_start) {
  gfo::ExactParams p;
  p.gap_tolerance = gap_tolerance;
  p.feasibility_tolerance = feasibility_tolerance;
  p.max_iterations = max_iterations;
  p.warm_start = warm_start;
  return p;
}

// N grasps of m contacts each: positions and normals (N, m, 3), mu a number, (m,) or
// (N, m), wrench (N, 6) or (6,), mass a number or (N,).
struct Batch {
  py::ssize_t n = 0, m = 0;
  Array positions, normals, mu, wrench, mass;
  Batch(const Array& p, const Array& nrm, const Array& mu_, const Array& w, const Array& mass_)
      : positions(p), normals(nrm), mu(mu_), wrench(w), mass(mass_) {
    if (p.ndim() != 3 || p.shape(2) != 3)
      throw py::value_error("positions: expected shape (N, m, 3)");
    n = p.shape(0);
    m = p.shape(1);
    check_contact_count(m);
    if (nrm.ndim() != 3 || nrm.shape(0) != n || nrm.shape(1) != m || nrm.shape(2) != 3)
      throw py::value_error("normals: expected the shape of positions (N, m, 3)");
    const bool mu_ok = mu.ndim() == 0 || (mu.ndim() == 1 && mu.shape(0) == m) ||
                       (mu.ndim() == 2 && mu.shape(0) == n && mu.shape(1) == m);
    if (!mu_ok) throw py::value_error("mu: expected a number, (m,) or (N, m)");
    const bool w_ok =
        (w.ndim() == 1 && w.shape(0) == 6) || (w.ndim() == 2 && w.shape(0) == n && w.shape(1) == 6);
    if (!w_ok) throw py::value_error("wrench: expected (6,) or (N, 6)");
    if (!(mass.ndim() == 0 || (mass.ndim() == 1 && mass.shape(0) == n)))
      throw py::value_error("mass: expected a number or (N,)");
  }
  // Grasp g's contacts into `c` (sized m), its wrench and mass.
  void grasp(py::ssize_t g, std::vector<gfo::Contact>& c, gfo::Vector6d& Q, double& M,
             double mu_torsion) const {
    const double* P = positions.data() + g * m * 3;
    const double* N = normals.data() + g * m * 3;
    for (py::ssize_t i = 0; i < m; ++i) {
      gfo::Contact& k = c[static_cast<std::size_t>(i)];
      k.p_OC_W = Eigen::Vector3d(P[3 * i], P[3 * i + 1], P[3 * i + 2]);
      k.n_W = Eigen::Vector3d(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
      k.mu = mu.ndim() == 0 ? *mu.data() : mu.ndim() == 1 ? mu.data()[i] : mu.data()[g * m + i];
      k.mu_torsion = mu_torsion;
    }
    Q = wrench_of(wrench.data() + (wrench.ndim() == 1 ? 0 : g * 6));
    M = mass.ndim() == 0 ? *mass.data() : mass.data()[g];
  }
};

// Copies n values to `to`, or NaN where the solve gave none (`from` empty).
template <class Vec>
void copy_or_nan(const Vec& from, py::ssize_t n, double* to) {
  if (from.size() == n)
    std::copy(from.data(), from.data() + n, to);
  else
    std::fill(to, to + n, std::numeric_limits<double>::quiet_NaN());
}

// Every grasp of a batch by one solver, its workspace reused: the hand's when m fits its
// capacity, the general one beyond. The sigma method's weights come too.
template <class Hand, class Any, class Params>
py::dict solve_batch(const Batch& b, gfo::ContactModel cm, double mu_torsion,
                     const Params& params) {
  const py::ssize_t d = gfo::vars_per_contact(cm);
  constexpr bool kSigma = std::is_same_v<Params, gfo::SigmaParams>;
  py::array_t<double> forces({b.n, b.m, d}), sigma({kSigma ? b.n : 0, b.m}), norms(b.n);
  py::array_t<int> iterations(b.n);
  std::vector<std::string> status(static_cast<std::size_t>(b.n));
  std::vector<gfo::Contact> c(static_cast<std::size_t>(b.m));
  const auto run = [&](auto& solver) {
    for (py::ssize_t g = 0; g < b.n; ++g) {
      gfo::Vector6d Q;
      double M;
      b.grasp(g, c, Q, M, mu_torsion);
      const auto& r = solver.solve({cm, c, Q, M}, params);
      raise_if_invalid(r, static_cast<int>(g));
      copy_or_nan(r.forces, b.m * d, forces.mutable_data() + g * b.m * d);
      if constexpr (kSigma) copy_or_nan(r.sigma, b.m, sigma.mutable_data() + g * b.m);
      iterations.mutable_data()[g] = r.iterations;
      // No forces (an infeasible or degenerate grasp): no norm either.
      norms.mutable_data()[g] =
          r.forces.size() == b.m * d ? r.norm : std::numeric_limits<double>::quiet_NaN();
      status[static_cast<std::size_t>(g)] = gfo::to_string(r.status);
    }
  };
  if (b.m <= gfo::kHandMaxContacts) {
    Hand solver;
    run(solver);
  } else {
    Any solver;
    run(solver);
  }
  py::dict out("status"_a = py::array(py::cast(status)), "iterations"_a = iterations,
               "forces"_a = forces, "norm"_a = norms);
  if constexpr (kSigma) out["sigma"] = sigma;
  return out;
}

py::dict sigma_batch(const Array& positions, const Array& normals, const Array& mu,
                     const Array& wrench, const Array& mass, const std::string& model,
                     double mu_torsion, double alpha, double dead_band, int max_iterations,
                     double gravity) {
  return solve_batch<gfo::HandSigmaSolver, gfo::SigmaSolver>(
      Batch(positions, normals, mu, wrench, mass), model_of(model), mu_torsion,
      sigma_params(alpha, dead_band, max_iterations, gravity));
}

// The exact solver ignores the mass.
py::dict exact_batch(const Array& positions, const Array& normals, const Array& mu,
                     const Array& wrench, const std::string& model, double mu_torsion,
                     const gfo::ExactParams& params) {
  return solve_batch<gfo::HandExactSolver, gfo::ExactSolver>(
      Batch(positions, normals, mu, wrench, Array(py::float_(0.0))), model_of(model), mu_torsion,
      checked(params));
}

py::dict margin(const Array& positions, const Array& normals, const Array& wrench, double mass,
                const std::string& model, py::handle mu_torsion, double alpha, double dead_band,
                int max_iterations, double gravity, double tolerance) {
  check_contact_shapes(positions, normals);
  expect_shape(wrench, "wrench", {6});
  std::vector<gfo::Contact> contacts;
  // The margin replaces mu; an SFCE contact keeps mu_torsion / mu, here mu_torsion.
  fill_contacts(contacts, positions, normals, PerContact(1.0),
                PerContact(mu_torsion, positions.shape(0), "mu_torsion"), PerContact(kNoBound));
  const gfo::GraspProblem p{model_of(model), contacts, wrench_of(wrench.data()), mass};
  gfo::MarginParams mp;
  mp.tolerance = tolerance;
  gfo::ExactSolver exact;
  gfo::SigmaSolver sigma;
  const auto r = gfo::friction_margin(p, sigma_params(alpha, dead_band, max_iterations, gravity),
                                      mp, exact, sigma);
  const auto or_none = [](bool found, double v) -> py::object {
    return found ? py::object(py::float_(v)) : py::none();
  };
  return py::dict("mu_min_exact"_a = or_none(r.exact_found, r.mu_min_exact),
                  "mu_min_sigma"_a = or_none(r.sigma_found, r.mu_min_sigma),
                  "sigma_monotone"_a = r.sigma_monotone, "exact_solves"_a = r.exact_solves,
                  "sigma_solves"_a = r.sigma_solves);
}

py::array_t<double> grasp_matrix(const Array& positions, const std::optional<Array>& normals,
                                 const std::string& model) {
  expect_shape(positions, "positions", {-1, 3});
  check_contact_count(positions.shape(0));
  const py::ssize_t m = positions.shape(0);
  const gfo::ContactModel cm = model_of(model);
  if (cm == gfo::ContactModel::kSoft && !normals)
    throw py::value_error("normals: the soft model's W needs them");
  if (normals) expect_shape(*normals, "normals", {m, 3});
  std::vector<gfo::Contact> c(static_cast<std::size_t>(m));
  for (py::ssize_t i = 0; i < m; ++i) {
    c[i].p_OC_W = Eigen::Vector3d(positions.at(i, 0), positions.at(i, 1), positions.at(i, 2));
    if (normals) {
      c[i].n_W =
          Eigen::Vector3d(normals->at(i, 0), normals->at(i, 1), normals->at(i, 2)).normalized();
    }
  }
  const Eigen::MatrixXd W = gfo::grasp_matrix(cm, c);
  py::array_t<double> a({static_cast<py::ssize_t>(6), static_cast<py::ssize_t>(W.cols())});
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < W.cols(); ++k) a.mutable_at(r, k) = W(r, k);
  return a;
}

// A grasp file as the keyword arguments of sigma() and exact().
py::dict load_grasp(const std::string& path) {
  const scenario::GraspFile g = scenario::load_grasp_file(path);
  const py::ssize_t m = static_cast<py::ssize_t>(g.contacts.size());
  py::array_t<double> positions({m, static_cast<py::ssize_t>(3)}),
      normals({m, static_cast<py::ssize_t>(3)});
  py::array_t<double> mu(m), torsion(m), fmax(m), wrench(6);
  for (py::ssize_t i = 0; i < m; ++i) {
    const gfo::Contact& c = g.contacts[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      positions.mutable_at(i, k) = c.p_OC_W(k);
      normals.mutable_at(i, k) = c.n_W(k);
    }
    mu.mutable_at(i) = c.mu;
    torsion.mutable_at(i) = c.mu_torsion;
    fmax.mutable_at(i) = c.max_normal_force;
  }
  for (int k = 0; k < 6; ++k) wrench.mutable_at(k) = g.wrench(k);
  return py::dict("model"_a = gfo::to_string(g.model), "mass"_a = g.mass, "wrench"_a = wrench,
                  "positions"_a = positions, "normals"_a = normals, "mu"_a = mu,
                  "mu_torsion"_a = torsion, "max_normal_force"_a = fmax, "alpha"_a = g.solver.alpha,
                  "dead_band"_a = g.solver.dead_band, "max_iterations"_a = g.solver.max_iterations,
                  "gravity"_a = g.solver.gravity);
}

}  // namespace

void bind_gfo(py::module_& m) {
  const gfo::SigmaParams sp;
  const gfo::ExactParams ep;
  py::class_<PySigmaSolver>(m, "SigmaSolver",
                            "The sigma method with its settings, its workspace kept between "
                            "solves.")
      .def(py::init<const std::string&, double, double, int, double>(), py::kw_only(),
           "model"_a = "point", "alpha"_a = sp.alpha, "dead_band"_a = sp.dead_band,
           "max_iterations"_a = sp.max_iterations, "gravity"_a = sp.gravity)
      .def_property_readonly("model",
                             [](const PySigmaSolver& s) { return gfo::to_string(s.model_); })
      .def_property_readonly("alpha", [](const PySigmaSolver& s) { return s.params_.alpha; })
      .def_property_readonly("dead_band",
                             [](const PySigmaSolver& s) { return s.params_.dead_band; })
      .def_property_readonly("max_iterations",
                             [](const PySigmaSolver& s) { return s.params_.max_iterations; })
      .def_property_readonly("gravity", [](const PySigmaSolver& s) { return s.params_.gravity; })
      .def("solve", &PySigmaSolver::solve, "positions"_a, "normals"_a, "mu"_a, "wrench"_a, "mass"_a,
           "mu_torsion"_a = 1.0, "sigma0"_a = py::none(),
           "Forces of one grasp; sigma0 warm-starts the weights (one per contact).");
  py::class_<PyExactSolver>(m, "ExactSolver",
                            "The exact optimum (interior point) with its settings, its workspace "
                            "kept.")
      .def(py::init([](const std::string& model, double gap_tolerance, double feasibility_tolerance,
                       int max_iterations, double warm_start) {
             return PyExactSolver(model, exact_params(gap_tolerance, feasibility_tolerance,
                                                      max_iterations, warm_start));
           }),
           py::kw_only(), "model"_a = "point", "gap_tolerance"_a = ep.gap_tolerance,
           "feasibility_tolerance"_a = ep.feasibility_tolerance,
           "max_iterations"_a = ep.max_iterations, "warm_start"_a = ep.warm_start)
      .def_property_readonly("model",
                             [](const PyExactSolver& s) { return gfo::to_string(s.model_); })
      .def("solve", &PyExactSolver::solve, "positions"_a, "normals"_a, "mu"_a, "wrench"_a,
           "mu_torsion"_a = 1.0, "max_normal_force"_a = py::none(),
           "The optimum of one grasp; max_normal_force bounds each normal force (N).");
  m.def("sigma_batch", &sigma_batch, "positions"_a, "normals"_a, "mu"_a, "wrench"_a, "mass"_a,
        py::kw_only(), "model"_a = "point", "mu_torsion"_a = 1.0, "alpha"_a = sp.alpha,
        "dead_band"_a = sp.dead_band, "max_iterations"_a = sp.max_iterations,
        "gravity"_a = sp.gravity, "N grasps of m contacts in one call.");
  m.def(
      "exact_batch",
      [](const Array& positions, const Array& normals, const Array& mu, const Array& wrench,
         const std::string& model, double mu_torsion, double gap_tolerance,
         double feasibility_tolerance, int max_iterations) {
        return exact_batch(positions, normals, mu, wrench, model, mu_torsion,
                           exact_params(gap_tolerance, feasibility_tolerance, max_iterations, 0));
      },
      "positions"_a, "normals"_a, "mu"_a, "wrench"_a, py::kw_only(), "model"_a = "point",
      "mu_torsion"_a = 1.0, "gap_tolerance"_a = ep.gap_tolerance,
      "feasibility_tolerance"_a = ep.feasibility_tolerance, "max_iterations"_a = ep.max_iterations);
  m.def("margin", &margin, "positions"_a, "normals"_a, "wrench"_a, "mass"_a, py::kw_only(),
        "model"_a = "point", "mu_torsion"_a = 1.0, "alpha"_a = sp.alpha,
        "dead_band"_a = sp.dead_band, "max_iterations"_a = sp.max_iterations,
        "gravity"_a = sp.gravity, "tolerance"_a = gfo::MarginParams{}.tolerance,
        "The smallest common friction at which the grasp is feasible, and at which the sigma "
        "method converges (None where none up to 1000).");
  m.def("grasp_matrix", &grasp_matrix, "positions"_a, "normals"_a = py::none(), "model"_a = "point",
        "W (6 x 3m, or 6 x 4m for soft contacts), SI units.");
  m.def("load_grasp", &load_grasp, "path"_a,
        "A grasp file (scenes/grasps/*.yaml) as arrays and solver settings.");
}

}  // namespace handsim::python
