#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <new>
#include <ostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "handsim/scenario/criteria.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_file.h"

namespace handsim::cli {

void print_run_help(std::ostream& out) {
  out << "usage: handsim run FILE [--out DIR] [--set KEY=VALUE]... [--force] [--quiet]\n"
         "                   [--no-render | --frames none|png] [--no-replay] [--check]\n"
         "\n"
         "Runs a scenario (scenes/*.yaml) and writes log.csv, summary.json, scenario.yaml\n"
         "(every value resolved, replayable), replay.json and report.html (the run on one\n"
         "page, with a 3D replay) to DIR (default: the scenario's output.dir, else\n"
         "runs/<name>/, or runs/<name>-set-<hash>/ with --set); unless --no-render, also\n"
         "frames/<camera>/, snapshots.png and, where ffmpeg is installed, run.mp4.\n"
         "The run is written beside DIR (.DIR.handsim-staging) and moved to DIR in one rename\n"
         "when it ends; a killed run leaves DIR as it was. DIR must not exist, be empty or hold\n"
         "a previous run; only a run's own files are ever deleted. A second run into a DIR\n"
         "that a live run writes fails at once.\n"
         "\n"
         "  --out DIR         output directory\n"
         "  --set KEY=VALUE   override a value of the file, e.g. --set object.mass=0.2,\n"
         "                    --set hand.fingers[2].yaw_deg=90 (repeatable; VALUE is YAML)\n"
         "  --force           replace a previous run in DIR (when this run ends)\n"
         "  --quiet           no progress bar\n"
         "  --no-render       no frames, snapshots or video (headless)\n"
         "  --frames none|png keep each frame as DIR/frames/<camera>/frame_NNNNN.png (png,\n"
         "                    the default) or only the video and snapshots (none)\n"
         "  --no-replay       no replay.json, and report.html without the 3D replay\n"
         "  --check           exit 7 when the run completed but a task criterion failed\n"
         "                    (a grasp run's criteria: summary.json, docs/screwing-task.md);\n"
         "                    the failed ones on stderr\n"
         "Warns on stderr (even with --quiet) of contacts dropped beyond the feedback capacity\n"
         "or whose spring force physics.max_correcting_velocity cut (summary.json counts both).\n"
         "Exit: 0 completed, 3 grasp lost (the run went on to its end; summary.json gives\n"
         "when and why), 4 diverged (log up to the divergence), 7 with --check: completed\n"
         "but a criterion failed, 2 bad input or usage (or an unusable DIR; --check on a\n"
         "controller without criteria), 5 out of memory or a failed write, 6 internal error.\n";
}

namespace {

using Json = nlohmann::ordered_json;

// The values of `node` (nested per finger, per event) that fail their limit in `limits`,
// one line each: "  no_slip.max_slip_mm = 4.71 (limit < 1)".
void failed_values(const Json& node, const Json& limits, const std::string& path,
                   std::string& lines) {
  for (const auto& [key, value] : node.items()) {
    if (key == "limits" || key == "ok") continue;
    if (value.is_object()) {
      failed_values(value, limits, path + key + ".", lines);
      continue;
    }
    if (!limits.contains(key)) continue;
    const std::string op = limits[key][0];
    const double bound = limits[key][1];
    if (scenario::within_limit(op, bound, value.is_number() ? value.get<double>() : std::nan("")))
      continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", bound);
    lines += "  " + path + key + " = " + value.dump() + " (limit " + op + " " + buf + ")\n";
  }
}

// What failed: its values, or "not reached" and why for a group the run ended before.
std::string failed_criteria(const Json& criteria) {
  std::string lines;
  for (const auto& [group, g] : criteria.items()) {
    if (!g.is_object() || !g.contains("ok") || g["ok"] == true) continue;
    if (g.contains("reached") && g["reached"] == false) {
      lines += "  " + group + ": not reached: " + g.value("why", std::string()) + "\n";
      continue;
    }
    const std::size_t before = lines.size();
    failed_values(g, g.contains("limits") ? g["limits"] : Json::object(), group + ".", lines);
    if (lines.size() == before) lines += "  " + group + ": failed\n";
  }
  return lines;
}

}  // namespace

int run_command(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  std::string file_for_errors;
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
    options.replay = !args.flag("--no-replay");
    if (auto f = args.value("--frames")) {
      if (*f == "none")
        options.frames = scenario::FrameFiles::kNone;
      else if (*f != "png")
        throw UsageError("--frames: expected none or png, got '" + *f + "'");
      if (!options.render) throw UsageError("--frames and --no-render exclude each other");
    }
    const bool quiet = args.flag("--quiet");
    const bool check = args.flag("--check");
    const std::string file = args.positional(1, 1)[0];
    file_for_errors = file;
    options.progress = !quiet && isatty(STDERR_FILENO);

    const scenario::Scenario sc = scenario::load_scenario(file, overrides);
    if (check && sc.control.controller != control::ControllerKind::kGrasp)
      throw UsageError(std::string("--check: ") + file + ": a run of the " +
                       control::to_string(sc.control.controller) +
                       " controller has no task criteria");
    const scenario::RunSummary r = scenario::run_scenario(sc, options);
    if (!quiet) {
      // The real-time factor to three significant digits (or more, at 100 and up), without
      // an exponent: "0.0123", "1.50", "10.0", "2345". %g would drop the zeros ("10").
      const double factor = r.wall_s > 0 ? r.simulated_s / r.wall_s : 0.0;
      int decimals = 0;
      if (factor > 0 && factor < 100)
        decimals = std::min(12, 2 - static_cast<int>(std::floor(std::log10(factor))));
      char line[200];
      std::snprintf(line, sizeof line,
                    ": %s, %.3f s simulated in %.3f s wall (%.*fx real time), %ld steps -> ",
                    to_string(r.status), r.simulated_s, r.wall_s, decimals, factor,
                    r.physics_steps);
      out << sc.name << line << r.out_dir << "\n";
    }
    if (!r.video_message.empty())
      err << "handsim run: warning: no run.mp4: " << r.video_message << "\n";
    // The physics left its model: say so even when quiet.
    if (r.counters.capped_contacts > 0)
      err << "handsim run: warning: in " << r.counters.capped_contacts
          << " contact-steps ODE's correcting-velocity cap cut a contact's spring force "
             "(raise physics.max_correcting_velocity)\n";
    if (r.counters.dropped_contacts > 0)
      err << "handsim run: warning: " << r.counters.dropped_contacts
          << " contacts dropped beyond the feedback capacity\n";
    if (r.status != scenario::RunStatus::kCompleted) {
      err << "handsim run: " << file << ": " << r.message << "\n";
      return r.status == scenario::RunStatus::kGraspLost ? kExitGraspLost : kExitDiverged;
    }
    if (check && !r.criteria_met) {
      err << "handsim run: " << file << ": criteria not met:\n"
          << failed_criteria(Json::parse(r.criteria_json));
      return kExitCriteriaFailed;
    }
    return kExitOk;
  } catch (const UsageError& e) {
    err << "handsim run: " << e.what() << "\n(see handsim run --help)\n";
    return kExitBadInput;
  } catch (const scenario::LoadError& e) {
    err << e.what() << "\n";
    return kExitBadInput;
  } catch (const scenario::WriteError& e) {
    err << "handsim run: " << e.what() << "\n";
    return kExitResource;
  } catch (const scenario::OutputError& e) {
    err << "handsim run: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {  // a controller that cannot work in this scene
    err << "handsim run: " << file_for_errors << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    err << "handsim run: out of memory\n";
    return kExitResource;
  }
}

}  // namespace handsim::cli
