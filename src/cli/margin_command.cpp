#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/args.h"
#include "cli/commands.h"
#include "handsim/gfo/margin.h"
#include "handsim/scenario/grasp_file.h"
#include "handsim/scenario/yaml_reader.h"

namespace handsim::cli {

void print_margin_help(std::ostream& out) {
  out << "usage: handsim margin FILE [--json]\n"
         "\n"
         "Feasibility margin of a grasp file in friction, every contact given the same\n"
         "coefficient mu (an SFCE contact keeps its ratio mut / mu):\n"
         "  mu_min_exact  the smallest mu with which admissible forces apply the wrench\n"
         "                (exact solver, bisection to 1e-5);\n"
         "  mu_min_sigma  the smallest mu with which the sigma method converges with the\n"
         "                file's alpha, dead band and iteration bound (a scan of 200 points\n"
         "                above mu_min_exact, then bisection to 1e-5). 'monotone' is false\n"
         "                when the scan found a larger mu at which it fails.\n"
         "Also the total time of the exact solves of the search.\n"
         "Exit: 0 both found, 3 one of them not found, 2 bad input or usage.\n";
}

int margin_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_margin_help(out);
      return kExitOk;
    }
    const bool json = args.flag("--json");
    const std::string file = args.positional(1, 1)[0];
    const scenario::GraspFile g = scenario::load_grasp_file(file);
    const gfo::GraspProblem problem = g.problem();
    const gfo::MarginParams params;
    gfo::ExactSolver exact;
    gfo::SigmaSolver sigma;
    // The exact search timed alone (the figure the paper compares with its LMI toolbox).
    const auto t0 = std::chrono::steady_clock::now();
    const gfo::MarginResult e = gfo::exact_friction_margin(problem, params, exact);
    const auto t1 = std::chrono::steady_clock::now();
    const double exact_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    const gfo::MarginResult r = gfo::sigma_friction_margin(problem, g.solver, params, e, sigma);
    const auto value = [](bool found, double v) {
      return found ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
    };
    if (json) {
      nlohmann::ordered_json j;
      j["file"] = file;
      j["model"] = gfo::to_string(g.model);
      j["mu_min_exact"] = value(e.exact_found, e.mu_min_exact);
      j["mu_min_sigma"] = value(r.sigma_found, r.mu_min_sigma);
      j["sigma_monotone"] = r.sigma_monotone;
      j["sigma_scan_high"] = r.sigma_scan_high;
      j["exact_solves"] = e.exact_solves;
      j["exact_search_us"] = exact_us;
      j["sigma_solves"] = r.sigma_solves;
      j["solver"] = {{"alpha", g.solver.alpha}, {"dead_band", g.solver.dead_band},
                     {"max_iterations", g.solver.max_iterations}};
      out << j.dump(2) << "\n";
    } else {
      char line[200];
      out << file << ": friction margin, every contact with the same mu\n";
      if (e.exact_found) std::snprintf(line, sizeof line, "mu_min_exact = %.6f", e.mu_min_exact);
      else std::snprintf(line, sizeof line, "mu_min_exact: none up to mu = %g", params.mu_high);
      out << line << "  (" << e.exact_solves << " exact solves, " << static_cast<long>(exact_us + 0.5)
          << " us in all)\n";
      if (r.sigma_found)
        std::snprintf(line, sizeof line, "mu_min_sigma = %.6f  (alpha %g, dead band %g%s)\n",
                      r.mu_min_sigma, g.solver.alpha, g.solver.dead_band,
                      r.sigma_monotone ? "" : "; not monotone: fails again at some larger mu");
      else if (e.exact_found)
        std::snprintf(line, sizeof line, "mu_min_sigma: does not converge for mu up to %g\n",
                      r.sigma_scan_high);
      else
        std::snprintf(line, sizeof line, "mu_min_sigma: not searched\n");
      out << line;
    }
    return e.exact_found && r.sigma_found ? kExitOk : kExitNotConverged;
  } catch (const UsageError& e) {
    err << "handsim margin: " << e.what() << "\n(see handsim margin --help)\n";
    return kExitBadInput;
  } catch (const scenario::LoadError& e) {
    err << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
