#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/args.h"
#include "cli/commands.h"
#include "handsim/gfo/grasp_matrix.h"
#include "handsim/gfo/sigma_solver.h"
#include "handsim/scenario/grasp_file.h"
#include "handsim/scenario/yaml_reader.h"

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
template <class Solver>
Timing time_solves(Solver& solver, const gfo::GraspProblem& p, const gfo::SigmaParams& params,
                   long repeat) {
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
nlohmann::ordered_json to_json(const scenario::GraspFile& g, const Result& r,
                               const Timing* timing, const std::string& file) {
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
    if (r.ratios(i) == gfo::kRatioNotPushing) ratios.push_back(nullptr);
    else ratios.push_back(r.ratios(i));
  }
  j["forces"] = forces;
  j["ratios"] = ratios;
  j["sigma"] = std::vector<double>(r.sigma.data(), r.sigma.data() + r.sigma.size());
  std::vector<double> mu;
  for (const auto& c : g.contacts) mu.push_back(c.mu);
  j["friction"] = mu;
  if (r.forces.size() > 0)
    j["equilibrium_error"] = gfo::equilibrium_error(g.model, g.contacts, r.forces, g.wrench);
  j["solver"] = {{"alpha", g.solver.alpha},
                 {"dead_band", g.solver.dead_band},
                 {"max_iterations", g.solver.max_iterations},
                 {"gravity", g.solver.gravity}};
  if (timing != nullptr)
    j["time_us"] = {{"median", timing->median_us}, {"min", timing->min_us},
                    {"repeat", timing->repeat}};
  return j;
}

template <class Result>
void print_table(const scenario::GraspFile& g, const Result& r, const Timing* timing,
                 const std::string& file, std::ostream& out) {
  const bool soft = g.model == gfo::ContactModel::kSoft;
  char line[200];
  out << file << ": " << g.contacts.size() << " "
      << (soft ? "soft-finger contacts (elliptic cone)" : "point contacts with friction")
      << ", alpha " << g.solver.alpha << ", dead band " << g.solver.dead_band << "\n";
  if (r.forces.size() > 0) {
    std::snprintf(line, sizeof line, "%7s %10s %10s %10s%s %8s %6s\n", "contact", "F_x", "F_y",
                  "F_z", soft ? "          m" : "", "ratio", "mu");
    out << line;
    for (int i = 0; i < r.num_contacts(); ++i) {
      const Eigen::VectorXd f = r.force(i);
      char ratio[16];
      if (r.ratios(i) == gfo::kRatioNotPushing) std::snprintf(ratio, sizeof ratio, "f_n<=0");
      else std::snprintf(ratio, sizeof ratio, "%.4f", r.ratios(i));
      char moment[16] = "";
      if (soft) std::snprintf(moment, sizeof moment, " %10.4f", f(3));
      std::snprintf(line, sizeof line, "%7d %10.4f %10.4f %10.4f%s %8s %6.3g\n", i + 1, f(0),
                    f(1), f(2), moment, ratio, g.contacts[i].mu);
      out << line;
    }
    std::snprintf(line, sizeof line, "sqrt(F^T F) = %.4f\n", r.norm);
    out << line;
  }
  out << "iterations = " << r.iterations << ", status = " << gfo::to_string(r.status);
  if (r.message[0] != '\0') out << " (" << r.message.data() << ")";
  out << "\n";
  if (timing != nullptr) {
    std::snprintf(line, sizeof line, "time per solve over %ld solves: median %.3f us, min %.3f us\n",
                  timing->repeat, timing->median_us, timing->min_us);
    out << line;
  }
}

struct SolveOptions {
  bool json = false;
  long repeat = 0;  // 0: no timing
  std::string file;
};

template <class Solver>
int solve_and_print(Solver& solver, const scenario::GraspFile& g, const SolveOptions& o,
                    std::ostream& out, std::ostream& err) {
  const gfo::GraspProblem problem = g.problem();
  Timing timing;
  if (o.repeat > 0) timing = time_solves(solver, problem, g.solver, o.repeat);
  const auto& r = solver.solve(problem, g.solver);
  if (r.status == SolveStatus::kInvalidInput) {
    err << "handsim solve: " << o.file << ": " << r.message.data() << "\n";
    return kExitBadInput;
  }
  const Timing* t = o.repeat > 0 ? &timing : nullptr;
  if (o.json) out << to_json(g, r, t, o.file).dump(2) << "\n";
  else print_table(g, r, t, o.file, out);
  return r.status == SolveStatus::kConverged ? kExitOk : kExitNotConverged;
}

}  // namespace

void print_solve_help(std::ostream& out) {
  out << "usage: handsim solve FILE [--alpha A] [--dead-band B] [--max-iterations N]\n"
         "                     [--friction MU] [--repeat N] [--json]\n"
         "\n"
         "Solves the grasp-force problem of a grasp file (YAML, see scenes/grasps/) with the\n"
         "paper's sigma method and prints the forces per contact, friction ratios,\n"
         "sqrt(F^T F), iterations and status.\n"
         "\n"
         "  --alpha A           weight factor, in (0, 1)\n"
         "  --dead-band B       dead band b, in (0, 1]\n"
         "  --max-iterations N  bound on evaluations of F(sigma)\n"
         "  --friction MU       friction coefficient of every contact\n"
         "  --repeat N          time N cold solves (in blocks of 32); prints the median and\n"
         "                      minimum time per solve over the blocks\n"
         "  --json              one JSON object instead of the table\n"
         "Options override the file.\n"
         "Exit: 0 converged, 3 not converged or degenerate grasp, 2 bad input or usage.\n";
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
    const auto friction = args.number("--friction");
    const auto repeat = args.integer("--repeat", 1);
    const bool json = args.flag("--json");
    const std::string file = args.positional(1, 1)[0];

    scenario::GraspFile g = scenario::load_grasp_file(file);
    if (alpha) g.solver.alpha = *alpha;
    if (dead_band) g.solver.dead_band = *dead_band;
    if (max_iterations) g.solver.max_iterations = static_cast<int>(std::min<long>(*max_iterations, 1 << 30));
    if (friction)
      for (auto& c : g.contacts) c.mu = *friction;

    const SolveOptions options{json, repeat ? *repeat : 0, file};
    // The hand's fixed-capacity solver where the grasp fits, as a controller would use it.
    if (g.contacts.size() <= static_cast<std::size_t>(gfo::kHandMaxContacts)) {
      gfo::HandSigmaSolver solver;
      return solve_and_print(solver, g, options, out, err);
    }
    gfo::SigmaSolver solver;
    return solve_and_print(solver, g, options, out, err);
  } catch (const UsageError& e) {
    err << "handsim solve: " << e.what() << "\n(see handsim solve --help)\n";
    return kExitBadInput;
  } catch (const scenario::LoadError& e) {
    err << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
