#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "handsim/gfo/exact_solver.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/sigma_solver.h"
#include "handsim/scenario/grasp_file.h"
#include "handsim/scenario/load_error.h"

namespace handsim::cli {
namespace {

using gfo::SolveStatus;

struct Timing {
  double median_us = 0;
  double min_us = 0;
  long repeat = 0;
};

// Times `repeat` cold solves in one solver object (its workspace reused, as in a control
// loop). A microsecond solve is close to the cost of reading the clock, so solves are
// timed in blocks of kBlock and each block gives one sample of the time per solve.
template <class Solver, class Params>
Timing time_solves(Solver& solver, const gfo::GraspProblem& p, const Params& params, long repeat) {
  using Clock = std::chrono::steady_clock;
  constexpr long kBlock = 32;
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(repeat / kBlock + 1));
  long sink = 0;  // keeps the solves observable
  for (long done = 0; done < repeat;) {
    const long n = std::min(kBlock, repeat - done);
    const auto t0 = Clock::now();
    for (long k = 0; k < n; ++k) sink += solver.solve(p, params).iterations;
    const auto t1 = Clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / n);
    done += n;
  }
  Timing timing;
  timing.repeat = repeat + (sink < 0);  // sink is never negative
  std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
  timing.median_us = us[us.size() / 2];
  timing.min_us = *std::min_element(us.begin(), us.end());
  return timing;
}

template <class Result>
nlohmann::ordered_json to_json(const scenario::GraspFile& g, const Result& r, const Timing* timing,
                               const std::string& file) {
  nlohmann::ordered_json j;
  j["file"] = file;
  j["model"] = gfo::to_string(g.model);
  j["status"] = gfo::to_string(r.status);
  j["message"] = std::string(r.message.data());
  j["iterations"] = r.iterations;
  j["norm"] = r.norm;
  auto forces = nlohmann::ordered_json::array();
  auto ratios = nlohmann::ordered_json::array();
  for (int i = 0; i < r.num_contacts(); ++i) {
    const Eigen::VectorXd f = r.force(i);
    forces.push_back(std::vector<double>(f.data(), f.data() + f.size()));
    // A contact that does not push has no friction ratio.
    if (r.ratios(i) == gfo::kRatioNotPushing)
      ratios.push_back(nullptr);
    else
      ratios.push_back(r.ratios(i));
  }
  j["forces"] = forces;
  j["ratios"] = ratios;
  if constexpr (requires { r.sigma; }) {
    j["method"] = "sigma";
    j["sigma"] = std::vector<double>(r.sigma.data(), r.sigma.data() + r.sigma.size());
  } else {
    j["method"] = "exact";
    if (r.status != gfo::ExactStatus::kInfeasible) {
      j["gap"] = r.gap;
      j["primal_residual"] = r.primal_residual;
      j["dual_residual"] = r.dual_residual;
    } else {
      j["certificate"] = std::vector<double>(r.certificate.data(), r.certificate.data() + 6);
      j["certificate_bound"] = r.certificate_bound;
    }
  }
  std::vector<double> mu;
  for (const auto& c : g.contacts) mu.push_back(c.mu);
  j["friction"] = mu;
  if (r.forces.size() > 0)
    j["equilibrium_error"] = gfo::equilibrium_error(g.model, g.contacts, r.forces, g.wrench);
  if constexpr (requires { r.sigma; })
    j["solver"] = {{"alpha", g.solver.alpha},
                   {"dead_band", g.solver.dead_band},
                   {"max_iterations", g.solver.max_iterations},
                   {"gravity", g.solver.gravity}};
  if (timing != nullptr)
    j["time_us"] = {
        {"median", timing->median_us}, {"min", timing->min_us}, {"repeat", timing->repeat}};
  return j;
}

template <class Result>
void print_table(const scenario::GraspFile& g, const Result& r, const Timing* timing,
                 const std::string& file, std::ostream& out) {
  const bool soft = g.model == gfo::ContactModel::kSoft;
  char line[200];
  out << file << ": " << g.contacts.size() << " "
      << (soft ? "soft-finger contacts (elliptic cone)" : "point contacts with friction");
  if constexpr (requires { r.sigma; })
    out << ", sigma method, alpha " << g.solver.alpha << ", dead band " << g.solver.dead_band
        << "\n";
  else
    out << ", exact optimum (interior point)\n";
  if (r.forces.size() > 0) {
    std::snprintf(line, sizeof line, "%7s %10s %10s %10s%s %8s %6s\n", "contact", "F_x", "F_y",
                  "F_z", soft ? "          m" : "", "ratio", "mu");
    out << line;
    for (int i = 0; i < r.num_contacts(); ++i) {
      const Eigen::VectorXd f = r.force(i);
      char ratio[16];
      if (r.ratios(i) == gfo::kRatioNotPushing)
        std::snprintf(ratio, sizeof ratio, "f_n<=0");
      else
        std::snprintf(ratio, sizeof ratio, "%.4f", r.ratios(i));
      char moment[16] = "";
      if (soft) std::snprintf(moment, sizeof moment, " %10.4f", f(3));
      std::snprintf(line, sizeof line, "%7d %10.4f %10.4f %10.4f%s %8s %6.3g\n", i + 1, f(0), f(1),
                    f(2), moment, ratio, g.contacts[i].mu);
      out << line;
    }
    std::snprintf(line, sizeof line, "sqrt(F^T F) = %.4f\n", r.norm);
    out << line;
  }
  out << "iterations = " << r.iterations << ", status = " << gfo::to_string(r.status);
  if constexpr (!requires { r.sigma; })
    if (r.status != gfo::ExactStatus::kInfeasible) {
      std::snprintf(line, sizeof line, ", relative gap = %.2g", r.gap);
      out << line;
    }
  if (r.message[0] != '\0') out << " (" << r.message.data() << ")";
  out << "\n";
  if constexpr (!requires { r.sigma; })
    if (r.status == gfo::ExactStatus::kInfeasible) {
      const auto& y = r.certificate;
      std::snprintf(line, sizeof line,
                    "certificate y = (%.4f, %.4f, %.4f, %.4f, %.4f, %.4f): y.Q = %.4g < -%.4g <= "
                    "y.(W F) for every admissible F\n",
                    y(0), y(1), y(2), y(3), y(4), y(5), y.dot(g.wrench), r.certificate_bound);
      out << line;
    }
  if (timing != nullptr) {
    std::snprintf(line, sizeof line,
                  "time per solve over %ld solves: median %.3f us, min %.3f us\n", timing->repeat,
                  timing->median_us, timing->min_us);
    out << line;
  }
}

enum class Method { kSigma, kExact, kBoth };

constexpr long kMaxRepeatContacts = 2'000'000;

struct SolveOptions {
  bool json = false;
  long repeat = 0;  // 0: no timing
  Method method = Method::kSigma;
  std::string file;
};

struct Solved {
  nlohmann::ordered_json json;
  bool ok = false;        // converged / optimal
  bool at_bound = false;  // the sigma method's weights_at_bound
  bool invalid = false;   // bad input found by the solver
  double norm = 0;
  Timing timing;
};

template <class Solver, class Params>
Solved solve_one(Solver& solver, const Params& params, const scenario::GraspFile& g,
                 const SolveOptions& o, std::ostream& out, std::ostream& err) {
  const gfo::GraspProblem problem = g.problem();
  Solved s;
  if (o.repeat > 0) s.timing = time_solves(solver, problem, params, o.repeat);
  const auto& r = solver.solve(problem, params);
  using Status = std::decay_t<decltype(r.status)>;
  if (r.status == Status::kInvalidInput) {
    err << "handsim solve: " << o.file << ": " << r.message.data() << "\n";
    s.invalid = true;
    return s;
  }
  const Timing* t = o.repeat > 0 ? &s.timing : nullptr;
  if (o.json)
    s.json = to_json(g, r, t, o.file);
  else
    print_table(g, r, t, o.file, out);
  if constexpr (requires { r.sigma; }) {
    s.ok = r.converged();
    s.at_bound = r.status == gfo::SolveStatus::kWeightsAtBound;
  } else {
    s.ok = r.optimal();
  }
  s.norm = r.norm;
  return s;
}

// The hand's fixed-capacity solvers where the grasp fits, as a controller would use them.
template <class Hand, class General, class Params>
Solved solve_with(const Params& params, const scenario::GraspFile& g, const SolveOptions& o,
                  std::ostream& out, std::ostream& err) {
  if (g.contacts.size() <= static_cast<std::size_t>(gfo::kHandMaxContacts)) {
    Hand solver;
    return solve_one(solver, params, g, o, out, err);
  }
  General solver;
  return solve_one(solver, params, g, o, out, err);
}

int solve_and_print(const scenario::GraspFile& g, const SolveOptions& o, std::ostream& out,
                    std::ostream& err) {
  const bool sigma = o.method != Method::kExact;
  const bool exact = o.method != Method::kSigma;
  Solved rs, re;
  if (sigma) {
    rs = solve_with<gfo::HandSigmaSolver, gfo::SigmaSolver>(g.solver, g, o, out, err);
    if (rs.invalid) return kExitBadInput;
  }
  if (exact) {
    if (sigma && !o.json) out << "\n";
    re = solve_with<gfo::HandExactSolver, gfo::ExactSolver>(gfo::ExactParams{}, g, o, out, err);
    if (re.invalid) return kExitBadInput;
  }
  // Sub-optimality of the sigma method: both must have an answer.
  const bool ratio = sigma && exact && rs.ok && re.ok && re.norm > 0;
  if (o.json) {
    if (!(sigma && exact)) {
      out << (sigma ? rs.json : re.json)
                 .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
          << "\n";
    } else {
      nlohmann::ordered_json j;
      j["sigma"] = rs.json;
      j["exact"] = re.json;
      j["suboptimality"] = ratio ? nlohmann::ordered_json(rs.norm / re.norm) : nullptr;
      if (o.repeat > 0 && rs.timing.median_us > 0)
        j["time_ratio_exact_sigma"] = re.timing.median_us / rs.timing.median_us;
      out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    }
  } else if (sigma && exact) {
    char line[160];
    if (ratio) {
      std::snprintf(line, sizeof line,
                    "\nsub-optimality: sqrt(F^T F) sigma / exact = %.4f / %.4f = %.4f\n", rs.norm,
                    re.norm, rs.norm / re.norm);
      out << line;
    }
    if (o.repeat > 0 && rs.timing.median_us > 0) {
      std::snprintf(line, sizeof line, "time per solve, exact / sigma (medians): %.1f\n",
                    re.timing.median_us / rs.timing.median_us);
      out << line;
    }
  }
  if ((!sigma || rs.ok) && (!exact || re.ok)) return kExitOk;
  return sigma && rs.at_bound && (!exact || re.ok) ? kExitWeightsAtBound : kExitNotConverged;
}

}  // namespace

void print_solve_help(std::ostream& out) {
  out << "usage: handsim solve FILE [--method sigma|exact|both] [--alpha A] [--dead-band B]\n"
         "                     [--max-iterations N] [--friction MU] [--repeat N] [--json]\n"
         "\n"
         "Solves the grasp-force problem of a grasp file (YAML, see scenes/grasps/) and prints\n"
         "the forces per contact, friction ratios, sqrt(F^T F), iterations and status.\n"
         "\n"
         "  --method M          sigma (default): the paper's method; exact: the optimum of\n"
         "                      min F^T F (interior point; prints the relative duality gap, or\n"
         "                      a certificate when no admissible forces exist; honours\n"
         "                      max_normal_force); both: the two and the sub-optimality\n"
         "                      ratio sqrt(F^T F) sigma / exact\n"
         "  --alpha A           weight factor, in (0, 1)\n"
         "  --dead-band B       dead band b, in (0, 1]\n"
         "  --max-iterations N  bound on evaluations of F(sigma) (sigma method), at most 10000\n"
         "  --friction MU       friction coefficient of every contact\n"
         "  --repeat N          time N cold solves (in blocks of 32); prints the median and\n"
         "                      minimum time per solve over the blocks; N x contacts at most\n"
         "                      2000000\n"
         "  --json              one JSON object instead of the table\n"
         "Options override the file. A grasp file has at most 64 contacts.\n"
         "Exit: 0 converged (every method run), 3 not converged, infeasible or degenerate\n"
         "grasp, 2 bad input or usage, 5 out of memory, 6 internal error.\n";
}

int solve_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_solve_help(out);
      return kExitOk;
    }
    const auto alpha = args.number("--alpha");
    const auto dead_band = args.number("--dead-band");
    const auto max_iterations = args.integer("--max-iterations", 1);
    if (max_iterations && *max_iterations > scenario::kMaxSigmaIterations)
      throw UsageError("--max-iterations must be at most " +
                       std::to_string(scenario::kMaxSigmaIterations));
    const auto friction = args.number("--friction");
    const auto repeat = args.integer("--repeat", 1);
    const bool json = args.flag("--json");
    const std::string method_name = args.value("--method").value_or("sigma");
    if (method_name != "sigma" && method_name != "exact" && method_name != "both")
      throw UsageError("--method must be sigma, exact or both, got '" + method_name + "'");
    const Method method = method_name == "sigma"   ? Method::kSigma
                          : method_name == "exact" ? Method::kExact
                                                   : Method::kBoth;
    const std::string file = args.positional(1, 1)[0];

    scenario::GraspFile g = scenario::load_grasp_file(file);
    if (alpha) g.solver.alpha = *alpha;
    if (dead_band) g.solver.dead_band = *dead_band;
    if (max_iterations) g.solver.max_iterations = static_cast<int>(*max_iterations);
    // Timing is bounded in work: the largest accepted --repeat runs in seconds.
    if (repeat && *repeat * static_cast<long>(g.contacts.size()) > kMaxRepeatContacts)
      throw UsageError("--repeat " + std::to_string(*repeat) + " with " +
                       std::to_string(g.contacts.size()) +
                       " contacts: --repeat times the contacts must be at most " +
                       std::to_string(kMaxRepeatContacts));
    if (friction)
      for (auto& c : g.contacts) c.mu = *friction;

    const SolveOptions options{json, repeat ? *repeat : 0, method, file};
    return solve_and_print(g, options, out, err);
  } catch (const UsageError& e) {
    err << "handsim solve: " << e.what() << "\n(see handsim solve --help)\n";
    return kExitBadInput;
  } catch (const scenario::LoadError& e) {
    err << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
