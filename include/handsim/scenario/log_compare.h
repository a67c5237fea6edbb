// Comparing a run's log with a golden log, column by column within tolerances: the gate
// that CI puts on logged forces. Column names are selected by an RE2 regular expression,
// which matches in linear time and cannot overflow the stack, whatever the pattern.
#pragma once

#include <string>
#include <vector>

#include "handsim/scenario/csv.h"

namespace handsim::scenario {

struct CompareOptions {
  std::string columns;  // RE2, matched against whole names; empty: every column but solve_us
  double atol = 1e-9;
  double rtol = 1e-9;
};

struct ColumnWorst {
  double excess;  // |run - golden| - (atol + rtol |golden|); +inf for a value that cannot match
  std::string column, time, run, golden;
};

struct CompareResult {
  long compared = 0;
  long outside = 0;
  std::size_t columns = 0;
  std::vector<ColumnWorst> worst;  // one per column, worst first
};

// Two cells match if their text is identical (blanks, phase names, and the same non-finite
// value), or if both are finite numbers within the tolerance. A NaN or an infinity against
// anything else is a mismatch. Throws std::invalid_argument on bad input: a pattern that
// is not RE2, no column selected, columns missing from the run, another time base (row
// count, or a `t` that differs or is not a finite number).
CompareResult compare_logs(const CsvTable& run, const CsvTable& golden,
                           const CompareOptions& options);

}  // namespace handsim::scenario
