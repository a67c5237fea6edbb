// The subcommands of the handsim executable. Each returns the process exit code:
// 0 success, 2 bad input or usage, 5 out of memory or a failed write, 6 internal error,
// others as documented per command. main() catches what a command did not.
#pragma once

#include <iosfwd>

namespace handsim::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitCompareMismatch = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNotConverged = 3;
inline constexpr int kExitGraspLost = 3;  // run: the controller lost the grasp
inline constexpr int kExitDiverged = 4;
inline constexpr int kExitWeightsAtBound = 4;  // solve: the sigma method's weights_at_bound
inline constexpr int kExitResource = 5;        // out of memory, a write that failed (disk full)
inline constexpr int kExitInternal = 6;        // a bug: an exception no command expected
inline constexpr int kExitCriteriaFailed = 7;  // run --check: completed, a criterion failed

// `handsim solve FILE [...]`; argv holds the arguments after "solve".
int solve_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
void print_solve_help(std::ostream& out);

// `handsim margin FILE [...]`: 3 if a margin was not found.
int margin_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
void print_margin_help(std::ostream& out);

// `handsim run FILE [...]`: a scenario; 4 if the simulation diverged.
int run_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
void print_run_help(std::ostream& out);

// `handsim compare RUN GOLDEN [...]`: 1 if outside tolerance.
int compare_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
void print_compare_help(std::ostream& out);

// `handsim report RUN`: writes RUN/report.html again from the run's files.
int report_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
void print_report_help(std::ostream& out);

// `handsim sweep SPEC --out DIR [...]`: replaces the process with the Python package's
// sweep (handsim.sweep); returns only when that cannot start.
int sweep_command(int argc, const char* const* argv, std::ostream& err);

}  // namespace handsim::cli
