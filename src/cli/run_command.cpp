#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <unistd.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/scenario/yaml_reader.h"

namespace handsim::cli {

void print_run_help(std::ostream& out) {
  out << "usage: handsim run FILE [--out DIR] [--set KEY=VALUE]... [--force] [--quiet]\n"
         "                   [--no-render]\n"
         "\n"
         "Runs a scenario (scenes/*.yaml) and writes log.csv, summary.json and scenario.yaml\n"
         "(every value resolved, replayable) to DIR (default: the scenario's output.dir, else\n"
         "runs/<name>/); unless --no-render, also frames/<camera>/, snapshots.png and, where\n"
         "ffmpeg is installed, run.mp4.\n"
         "\n"
         "  --out DIR         output directory\n"
         "  --set KEY=VALUE   override a value of the file, e.g. --set object.mass=0.2,\n"
         "                    --set hand.fingers[2].yaw_deg=90 (repeatable; VALUE is YAML)\n"
         "  --force           replace a previous run in DIR\n"
         "  --quiet           no progress bar\n"
         "  --no-render       no frames (DIR/frames/ at the scenario's render.fps otherwise)\n"
         "Warns on stderr (even with --quiet) of contacts dropped beyond the feedback capacity\n"
         "or whose spring force physics.max_correcting_velocity cut (summary.json counts both).\n"
         "Exit: 0 completed, 4 diverged (log up to the divergence), 2 bad input or usage.\n";
}

int run_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    Args args(argc, argv);
    if (args.flag("--help") || args.flag("-h")) {
      print_run_help(out);
      return kExitOk;
    }
    scenario::RunOptions options;
    if (auto d = args.value("--out")) options.out_dir = *d;
    const auto overrides = args.values("--set");
    options.force = args.flag("--force");
    options.render = !args.flag("--no-render");
    const bool quiet = args.flag("--quiet");
    const std::string file = args.positional(1, 1)[0];
    options.progress = !quiet && isatty(STDERR_FILENO);

    const scenario::Scenario sc = scenario::load_scenario(file, overrides);
    const scenario::RunSummary r = scenario::run_scenario(sc, options);
    if (!quiet) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "%s: %s, %.3f s simulated in %.3f s wall (%.0fx real time), %ld steps -> %s\n",
                    sc.name.c_str(), r.status.c_str(), r.simulated_s, r.wall_s,
                    r.wall_s > 0 ? r.simulated_s / r.wall_s : 0.0, r.physics_steps,
                    r.out_dir.c_str());
      out << line;
    }
    // The physics left its model: say so even when quiet.
    if (r.capped_contacts > 0)
      err << "handsim run: warning: in " << r.capped_contacts
          << " contact-steps ODE's correcting-velocity cap cut a contact's spring force "
             "(raise physics.max_correcting_velocity)\n";
    if (r.dropped_contacts > 0)
      err << "handsim run: warning: " << r.dropped_contacts << " contacts dropped beyond the feedback capacity\n";
    if (r.status != "completed") {
      err << "handsim run: " << file << ": " << r.message << "\n";
      return kExitDiverged;
    }
    return kExitOk;
  } catch (const UsageError& e) {
    err << "handsim run: " << e.what() << "\n(see handsim run --help)\n";
    return kExitBadInput;
  } catch (const scenario::LoadError& e) {
    err << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "handsim run: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace handsim::cli
