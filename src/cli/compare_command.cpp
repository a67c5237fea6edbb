#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "handsim/scenario/csv.h"

namespace handsim::cli {
namespace {

using scenario::CsvTable;

CsvTable read_table(const std::string& path) {
  try {
    return scenario::read_csv(path);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

bool parse(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

int index_of(const CsvTable& c, const std::string& name) { return c.column(name); }

struct Difference {
  double excess;  // |a - b| - (atol + rtol |b|), > 0 outside tolerance
  std::string column, time, run, golden;
};

}  // namespace

void print_compare_help(std::ostream& out) {
  out << "usage: handsim compare RUN.csv GOLDEN.csv [--columns REGEX] [--atol A] [--rtol R]\n"
         "\n"
         "Compares two logs column by column: |run - golden| <= atol + rtol |golden| for every\n"
         "row of every selected column (default: every column but solve_us). Prints the worst\n"
         "differences (column, time, values).\n"
         "Exit: 0 within tolerance, 1 not, 2 bad input (missing columns, other time bases).\n";
}

int compare_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_compare_help(out);
      return kExitOk;
    }
    const std::string pattern = args.value("--columns").value_or("");
    const double atol = args.number("--atol").value_or(1e-9);
    const double rtol = args.number("--rtol").value_or(1e-9);
    if (atol < 0 || rtol < 0) throw UsageError("tolerances must not be negative");
    const auto files = args.positional(2, 2);
    const CsvTable run = read_table(files[0]), golden = read_table(files[1]);

    std::regex re;
    try {
      re = std::regex(pattern.empty() ? "^(?!solve_us$).*" : pattern);
    } catch (const std::regex_error&) {
      throw UsageError("--columns: not a regular expression: " + pattern);
    }
    std::vector<std::string> selected;
    for (const auto& c : golden.columns)
      if (std::regex_match(c, re)) selected.push_back(c);
    if (selected.empty()) throw UsageError("no column of " + files[1] + " matches " + pattern);
    std::vector<std::string> missing;
    for (const auto& c : selected)
      if (index_of(run, c) < 0) missing.push_back(c);
    if (!missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += " " + m;
      throw UsageError(files[0] + " lacks columns:" + list);
    }
    // Same time base: same rows at the same times.
    const int t_run = index_of(run, "t"), t_gold = index_of(golden, "t");
    if (t_run < 0 || t_gold < 0) throw UsageError("both logs need a 't' column");
    if (run.rows.size() != golden.rows.size())
      throw UsageError("different time bases: " + std::to_string(run.rows.size()) + " rows vs " +
                       std::to_string(golden.rows.size()));
    for (std::size_t r = 0; r < run.rows.size(); ++r) {
      double a = 0, b = 0;
      if (!parse(run.rows[r][t_run], a) || !parse(golden.rows[r][t_gold], b) ||
          std::abs(a - b) > 1e-9 * std::max(1.0, std::abs(b)))
        throw UsageError("different time bases at row " + std::to_string(r + 1) + ": t = " +
                         run.rows[r][t_run] + " vs " + golden.rows[r][t_gold]);
    }

    std::vector<Difference> worst;
    long compared = 0, outside = 0;
    for (const auto& c : selected) {
      const int i = index_of(run, c), j = index_of(golden, c);
      Difference col_worst{-INFINITY, c, "", "", ""};
      for (std::size_t r = 0; r < run.rows.size(); ++r) {
        const std::string& sa = run.rows[r][i];
        const std::string& sb = golden.rows[r][j];
        double a = 0, b = 0;
        double excess;
        const bool na = parse(sa, a), nb = parse(sb, b);
        if (na && nb) excess = std::abs(a - b) - (atol + rtol * std::abs(b));
        else excess = sa == sb ? -INFINITY : INFINITY;  // text or blank: must match exactly
        ++compared;
        if (excess > 0) ++outside;
        if (excess > col_worst.excess)
          col_worst = {excess, c, golden.rows[r][t_gold], sa, sb};
      }
      worst.push_back(col_worst);
    }
    std::sort(worst.begin(), worst.end(),
              [](const Difference& x, const Difference& y) { return x.excess > y.excess; });
    char line[512];
    std::snprintf(line, sizeof line,
                  "%ld values in %zu columns compared (atol %g, rtol %g): %ld outside tolerance\n",
                  compared, selected.size(), atol, rtol, outside);
    out << line;
    out << "worst per column (column, t, run, golden):\n";
    for (std::size_t k = 0; k < std::min<std::size_t>(10, worst.size()); ++k) {
      const Difference& d = worst[k];
      if (d.excess == -INFINITY) break;
      std::snprintf(line, sizeof line, "  %-16s t=%-8s run=%-16s golden=%-16s %s\n",
                    d.column.c_str(), d.time.c_str(), d.run.c_str(), d.golden.c_str(),
                    d.excess > 0 ? "OUTSIDE" : "ok");
      out << line;
    }
    return outside == 0 ? kExitOk : kExitCompareMismatch;
  } catch (const UsageError& e) {
    err << "handsim compare: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
