#include <ostream>
#include <string>

#include "args.h"
#include "commands.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"

namespace handsim::cli {

void print_report_help(std::ostream& out) {
  out << "usage: handsim report RUN\n"
         "\n"
         "Writes RUN/report.html again from the run's files: the run on one page that opens\n"
         "with no network (status, the criteria of summary.json against their limits, the\n"
         "3D replay of replay.json, plots, the snapshot sheet, the video, a link to every\n"
         "file). handsim run writes it too; run this after tools/screwing_report.py has\n"
         "added the criteria. Only a directory that handsim run wrote is accepted, and only\n"
         "report.html in it is written, holding the directory's lock.\n"
         "Exit: 0 written, 2 not a run, its lock held, or a file of it unreadable or\n"
         "malformed (summary.json over 1 MiB or 16 levels, or a key of the wrong type: the\n"
         "message names it), 5 the page not written. A replay.json over 64 MiB leaves the\n"
         "replay out, and the page says why.\n";
}

int report_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_report_help(out);
      return kExitOk;
    }
    const std::string dir = args.positional(1, 1)[0];
    try {
      scenario::write_report(dir);
    } catch (const scenario::WriteError& e) {
      err << "handsim report: " << e.what() << "\n";
      return kExitResource;
    } catch (const scenario::OutputError& e) {
      throw UsageError(e.what());
    }
    out << dir << "/report.html\n";
    return kExitOk;
  } catch (const UsageError& e) {
    err << "handsim report: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
