// handsim: grasp forces for multi-fingered hands. Dispatches to the subcommands.
#include <cstring>
#include <exception>
#include <iostream>
#include <new>

#include "commands.h"
#include "handsim/version.h"

namespace {

void print_help(std::ostream& out) {
  out << "usage: handsim COMMAND [ARGS]\n"
         "\n"
         "commands:\n"
         "  solve FILE              grasp forces of a grasp file (sigma method, exact, both)\n"
         "  margin FILE             smallest friction for which the grasp is feasible, and for\n"
         "                          which the sigma method converges\n"
         "  run FILE                run a scenario: log, summary, resolved scenario, frames\n"
         "  compare RUN GOLDEN      compare two logs within tolerances\n"
         "  report RUN              write a run's report.html again (after its criteria)\n"
         "  sweep SPEC --out DIR    run a scenario over a grid or random samples of its keys,\n"
         "                          on a Dask cluster (the Python package's handsim.sweep)\n"
         "\n"
         "handsim COMMAND --help shows the options of a command.\n"
         "Exit codes of every command: 0 success, 2 bad input or usage, 5 out of memory or a\n"
         "failed write, 6 internal error; 1, 3 and 4 as each command's help says.\n";
}

int dispatch(int argc, char** argv) {
  using namespace handsim::cli;
  if (argc < 2) {
    print_help(std::cerr);
    return kExitBadInput;
  }
  const char* command = argv[1];
  if (!std::strcmp(command, "--help") || !std::strcmp(command, "-h") ||
      !std::strcmp(command, "help")) {
    print_help(std::cout);
    return kExitOk;
  }
  if (!std::strcmp(command, "--version")) {
    std::cout << "handsim " HANDSIM_VERSION "\n";
    return kExitOk;
  }
  if (!std::strcmp(command, "solve"))
    return solve_command(argc - 2, argv + 2, std::cout, std::cerr);
  if (!std::strcmp(command, "margin"))
    return margin_command(argc - 2, argv + 2, std::cout, std::cerr);
  if (!std::strcmp(command, "run")) return run_command(argc - 2, argv + 2, std::cout, std::cerr);
  if (!std::strcmp(command, "sweep")) return sweep_command(argc - 2, argv + 2, std::cerr);
  if (!std::strcmp(command, "report"))
    return report_command(argc - 2, argv + 2, std::cout, std::cerr);
  if (!std::strcmp(command, "compare"))
    return compare_command(argc - 2, argv + 2, std::cout, std::cerr);
  std::cerr << "handsim: unknown command '" << command << "'\n";
  print_help(std::cerr);
  return kExitBadInput;
}

}  // namespace

// The last resort: whatever a command let through is one line and its own exit code,
// never an abort.
int main(int argc, char** argv) {
  using namespace handsim::cli;
  try {
    return dispatch(argc, argv);
  } catch (const std::bad_alloc&) {
    std::cerr << "handsim: out of memory\n";
    return kExitResource;
  } catch (const std::exception& e) {
    std::cerr << "handsim: internal error: " << e.what() << "\n";
    return kExitInternal;
  } catch (...) {
    std::cerr << "handsim: internal error\n";
    return kExitInternal;
  }
}
