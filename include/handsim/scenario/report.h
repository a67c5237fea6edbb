// report.html: a run on one page that opens from the file system with no network and no
// server. It shows the scenario's name and status, the criteria of summary.json (those
// tools/screwing_report.py adds, each against its limit) or, before they are computed,
// the run's own figures; plots of the log as inline SVG (each finger's desired against
// measured force, the sigma method's evaluations, the object's tracking), with the
// phase changes and the contacts made and lost marked; the snapshot sheet inline; the
// video; and a link to every output file.
#pragma once

#include <filesystem>
#include <string>

namespace handsim::scenario {

struct LogTable;

// What a page is written from besides the run's directory.
struct ReportInput {
  const LogTable* log = nullptr;  // the run's log; null: dir/log.csv
  // replay.json's text as the run wrote it; null: dir/replay.json, checked to be JSON.
  const std::string* replay_json = nullptr;
  // false: no 3D replay (--no-replay, a sweep's point), and a note on how to get one; so
  // too when replay_json is null and dir has no replay.json
  bool replay = true;
  // write_report() takes the directory's RunLock, so that it writes nothing while a run or
  // another report does; false for a run writing its own page (it holds the lock).
  bool lock = true;
};

// The page of the run whose files are in `dir` (summary.json at least; replay.json,
// snapshots.png, run.mp4 and the rest where they are), with its log. Throws OutputError
// naming summary.json when it cannot be read or parsed.
std::string report_html(const std::filesystem::path& dir, const LogTable& log,
                        const ReportInput& input = {});

// dir/log.csv as a LogTable (a column of words where a cell is not a number). Throws
// OutputError naming the file.
LogTable read_log(const std::filesystem::path& dir);

// Writes dir/report.html (report_html()) through a temporary file and a rename. Throws
// OutputError when `dir` is not a handsim run (no run marker), another process holds its
// lock or a file cannot be read, WriteError when the page cannot be written.
void write_report(const std::filesystem::path& dir, const ReportInput& input = {});

}  // namespace handsim::scenario
