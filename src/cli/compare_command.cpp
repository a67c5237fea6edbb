#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>

#include "args.h"
#include "commands.h"
#include "handsim/scenario/csv.h"
#include "handsim/scenario/log_compare.h"

namespace handsim::cli {
namespace {

scenario::CsvTable read_table(const std::string& path) {
  try {
    return scenario::read_csv(path);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

void print_compare_help(std::ostream& out) {
  out << "usage: handsim compare RUN.csv GOLDEN.csv [--columns REGEX] [--atol A] [--rtol R]\n"
         "\n"
         "Compares two logs column by column: |run - golden| <= atol + rtol |golden| for every\n"
         "row of every selected column (default: every column but solve_us; REGEX is RE2,\n"
         "matched against whole names). Two cells also match when their text is identical; a\n"
         "NaN or infinity against anything else does not. Prints the worst difference of\n"
         "each column that differs (column, time, values). Logs may end lines in LF or CRLF;\n"
         "each is read up to 256 MiB, a device or a pipe too.\n"
         "Exit: 0 within tolerance, 1 not, 2 bad input (missing columns, other time bases).\n";
}

int compare_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_compare_help(out);
      return kExitOk;
    }
    scenario::CompareOptions options;
    options.columns = args.value("--columns").value_or("");
    options.atol = args.number("--atol").value_or(options.atol);
    options.rtol = args.number("--rtol").value_or(options.rtol);
    const auto files = args.positional(2, 2);
    const scenario::CsvTable run = read_table(files[0]), golden = read_table(files[1]);
    scenario::CompareResult r;
    try {
      r = scenario::compare_logs(run, golden, options);
    } catch (const std::invalid_argument& e) {
      throw UsageError(files[0] + " vs " + files[1] + ": " + e.what());
    }
    char line[512];
    std::snprintf(line, sizeof line,
                  "%ld values in %zu columns compared (atol %g, rtol %g): %ld outside tolerance\n",
                  r.compared, r.columns, options.atol, options.rtol, r.outside);
    out << line;
    // Columns whose values all agree exactly have no worst value: no table for them.
    std::size_t shown = 0;
    while (shown < std::min<std::size_t>(10, r.worst.size()) && r.worst[shown].excess != -INFINITY)
      ++shown;
    if (shown > 0) out << "worst per column (column, t, run, golden):\n";
    for (std::size_t k = 0; k < shown; ++k) {
      const scenario::ColumnWorst& d = r.worst[k];
      auto cut = [](const std::string& s) { return s.size() > 40 ? s.substr(0, 40) + "..." : s; };
      std::snprintf(line, sizeof line, "  %-16s t=%-8s run=%-16s golden=%-16s %s\n",
                    cut(d.column).c_str(), cut(d.time).c_str(), cut(d.run).c_str(),
                    cut(d.golden).c_str(), d.excess > 0 ? "OUTSIDE" : "ok");
      out << line;
    }
    return r.outside == 0 ? kExitOk : kExitCompareMismatch;
  } catch (const UsageError& e) {
    err << "handsim compare: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
