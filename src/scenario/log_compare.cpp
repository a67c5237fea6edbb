#include "handsim/scenario/log_compare.h"
#include "handsim/model/tolerances.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include <re2/re2.h>

namespace handsim::scenario {
namespace {

// The whole cell as a number (from_chars: no locale, no leading blanks, no hex).
bool parse(const std::string& s, double& v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

double excess(const std::string& a_text, const std::string& b_text, const CompareOptions& o) {
  if (a_text == b_text) return -INFINITY;
  double a = 0, b = 0;
  if (parse(a_text, a) && parse(b_text, b) && std::isfinite(a) && std::isfinite(b))
    return std::abs(a - b) - (o.atol + o.rtol * std::abs(b));
  return INFINITY;
}

constexpr std::size_t kMaxPatternBytes = 4096;

}  // namespace

CompareResult compare_logs(const CsvTable& run, const CsvTable& golden, const CompareOptions& o) {
  if (!(o.atol >= 0) || !(o.rtol >= 0))
    throw std::invalid_argument("tolerances must not be negative");
  if (o.columns.size() > kMaxPatternBytes)
    throw std::invalid_argument("--columns: a pattern of at most " +
                                std::to_string(kMaxPatternBytes) + " bytes");
  RE2::Options re_options;
  re_options.set_log_errors(false);
  const RE2 re(o.columns.empty() ? ".*" : o.columns, re_options);
  if (!re.ok())
    throw std::invalid_argument("--columns: not a regular expression (RE2): " + re.error());
  std::vector<std::string> selected;
  for (const auto& c : golden.columns)
    if (RE2::FullMatch(c, re) && !(o.columns.empty() && c == "solve_us")) selected.push_back(c);
  if (selected.empty())
    throw std::invalid_argument("no column of the golden log matches --columns");
  std::string missing;
  for (const auto& c : selected)
    if (run.column(c) < 0) missing += " " + c;
  if (!missing.empty()) throw std::invalid_argument("the run's log lacks columns:" + missing);

  // Same time base: same rows at the same (finite) times.
  const int t_run = run.column("t"), t_gold = golden.column("t");
  if (t_run < 0 || t_gold < 0) throw std::invalid_argument("both logs need a 't' column");
  if (run.rows.size() != golden.rows.size())
    throw std::invalid_argument("different time bases: " + std::to_string(run.rows.size()) +
                                " rows vs " + std::to_string(golden.rows.size()));
  for (std::size_t r = 0; r < run.rows.size(); ++r) {
    double a = 0, b = 0;
    const bool ok = parse(run.rows[r][t_run], a) && parse(golden.rows[r][t_gold], b) &&
                    std::isfinite(a) && std::isfinite(b) &&
                    std::abs(a - b) <= model::kTimeTolerance * std::max(1.0, std::abs(b));
    if (!ok)
      throw std::invalid_argument("different time bases at row " + std::to_string(r + 1) +
                                  ": t = " + run.rows[r][t_run].substr(0, 40) + " vs " +
                                  golden.rows[r][t_gold].substr(0, 40));
  }

  CompareResult result;
  result.columns = selected.size();
  for (const auto& c : selected) {
    const int i = run.column(c), j = golden.column(c);
    ColumnWorst worst{-INFINITY, c, "", "", ""};
    for (std::size_t r = 0; r < run.rows.size(); ++r) {
      const double e = excess(run.rows[r][i], golden.rows[r][j], o);
      ++result.compared;
      if (e > 0) ++result.outside;
      if (e > worst.excess)
        worst = {e, c, golden.rows[r][t_gold], run.rows[r][i], golden.rows[r][j]};
    }
    result.worst.push_back(worst);
  }
  std::stable_sort(result.worst.begin(), result.worst.end(),
                   [](const ColumnWorst& x, const ColumnWorst& y) { return x.excess > y.excess; });
  return result;
}

}  // namespace handsim::scenario
