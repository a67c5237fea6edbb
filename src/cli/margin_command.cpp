#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "handsim/gfo/margin.h"
#include "handsim/scenario/grasp_file.h"
#include "handsim/scenario/load_error.h"

namespace handsim::cli {

void print_margin_help(std::ostream& out) {
  out << "usage: handsim margin FILE [--json] [--repeat N]\n"
         "\n"
         "Feasibility margin of a grasp file in friction, every contact given the same\n"
         "coefficient mu (an SFCE contact keeps its ratio mut / mu):\n"
         "  mu_min_exact  the smallest mu with which admissible forces apply the wrench\n"
         "                (exact solver, bisection to 1e-5);\n"
         "  mu_min_sigma  the smallest mu with which the sigma method converges with the\n"
         "                file's alpha, dead band and iteration bound (a scan of 200 points\n"
         "                above mu_min_exact, then bisection to 1e-5). 'monotone' is false\n"
         "                when the scan found a larger mu at which it fails.\n"
         "Also the total time of the exact solves of the search: the first search of the\n"
         "process, and with --repeat N the median and minimum of N more (caches warm; N x\n"
         "contacts at most 20000).\n"
         "Exit: 0 both found, 3 one of them not found, 2 bad input or usage, 5 out of memory,\n"
         "6 internal error.\n";
}

int margin_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_margin_help(out);
      return kExitOk;
    }
    const bool json = args.flag("--json");
    long repeat = 0;
    if (auto v = args.value("--repeat")) {
      repeat = parse_integer(*v, "--repeat");
      if (repeat < 1) throw UsageError("--repeat must be at least 1");
    }
    const std::string file = args.positional(1, 1)[0];
    const scenario::GraspFile g = scenario::load_grasp_file(file);
    // Bounded in work: the largest accepted --repeat runs in seconds.
    constexpr long kMaxRepeatContacts = 20'000;
    if (repeat * static_cast<long>(g.contacts.size()) > kMaxRepeatContacts)
      throw UsageError("--repeat " + std::to_string(repeat) + " with " +
                       std::to_string(g.contacts.size()) +
                       " contacts: --repeat times the contacts must be at most " +
                       std::to_string(kMaxRepeatContacts));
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
    std::vector<double> again_us;
    for (long k = 0; k < repeat; ++k) {
      gfo::ExactSolver fresh;  // the same warm-start chain as the first search
      const auto a0 = std::chrono::steady_clock::now();
      const gfo::MarginResult x = gfo::exact_friction_margin(problem, params, fresh);
      const auto a1 = std::chrono::steady_clock::now();
      if (x.mu_min_exact != e.mu_min_exact)
        throw std::logic_error("margin search is not deterministic");
      again_us.push_back(std::chrono::duration<double, std::micro>(a1 - a0).count());
    }
    std::sort(again_us.begin(), again_us.end());
    const double median_us = repeat ? again_us[again_us.size() / 2] : 0,
                 min_us = repeat ? again_us.front() : 0;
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
      j["exact_iterations"] = e.exact_iterations;
      j["exact_search_us"] = exact_us;
      if (repeat) {
        j["exact_search_repeat"] = repeat;
        j["exact_search_median_us"] = median_us;
        j["exact_search_min_us"] = min_us;
      }
      j["sigma_solves"] = r.sigma_solves;
      j["solver"] = {{"alpha", g.solver.alpha},
                     {"dead_band", g.solver.dead_band},
                     {"max_iterations", g.solver.max_iterations}};
      out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    } else {
      char line[200];
      out << file << ": friction margin, every contact with the same mu\n";
      if (e.exact_found)
        std::snprintf(line, sizeof line, "mu_min_exact = %.6f", e.mu_min_exact);
      else
        std::snprintf(line, sizeof line, "mu_min_exact: none up to mu = %g", params.mu_high);
      out << line << "  (" << e.exact_solves << " exact solves, " << e.exact_iterations
          << " iterations, " << static_cast<long>(exact_us + 0.5) << " us in all";
      if (repeat)
        out << "; over " << repeat << " more searches: median "
            << static_cast<long>(median_us + 0.5) << " us, min " << static_cast<long>(min_us + 0.5)
            << " us";
      out << ")\n";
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
