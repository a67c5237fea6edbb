#include "handsim/scenario/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base64.h"
#include "bounded_read.h"
#include "handsim/scenario/criteria.h"
#include "handsim/scenario/csv.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "log_view.h"
#include "replay_script.h"
#include "report_charts.h"
#include "report_parts.h"
#include "summary_file.h"

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

// ---- The 3D replay ----

// The replay's section, appended to `o`: its data (with every '<' as \u003c, so that
// nothing in it can end the script element) and the bundled viewer.
void append_replay_section(std::string& o, const fs::path& dir, const ReportInput& input) {
  std::error_code ec;
  const fs::path file = dir / "replay.json";
  if (!input.replay || (input.replay_json == nullptr && !fs::is_regular_file(file, ec))) {
    o += "<h2>3D replay</h2>\n<p class='note'>Not recorded for this run (<code>--no-replay</code>; "
         "a sweep's points leave it out to keep their pages small): <code>handsim run "
         "scenario.yaml</code> runs it again with one.</p>\n";
    return;
  }
  std::string from_file;
  const std::string* data = input.replay_json;
  if (data == nullptr) {
    try {
      from_file = read_bounded(file.string(), kMaxReplayBytes);
    } catch (const LoadError& e) {
      o += "<h2>3D replay</h2>\n<p class='note'>" + escape(e.what()) + ": no replay.</p>\n";
      return;
    }
    data = &from_file;
  }
  o += "<h2>3D replay</h2>\n";
  if (kReplayScript.empty()) {
    o += "<p class='note'>This handsim was built without the 3D replay (HANDSIM_REPLAY off); "
         "replay.json holds its data.</p>\n";
    return;
  }
  if (data == &from_file && !Json::accept(from_file)) {
    o += "<p class='note'>replay.json is not JSON: no replay.</p>\n";
    return;
  }
  o += "<div id='replay' class='replay'></div>\n"
       "<p class='note'>Drag to orbit, scroll to zoom, right-drag to pan. Space plays and "
       "pauses, the arrow keys step one control period; a marker under the slider seeks to "
       "its event.</p>\n"
       "<script type='application/json' id='handsim-replay-data'>";
  o.reserve(o.size() + data->size() + kReplayScript.size() + 64);
  for (std::size_t at = 0;;) {
    const std::size_t lt = data->find('<', at);
    o.append(*data, at, lt == std::string::npos ? std::string::npos : lt - at);
    if (lt == std::string::npos) break;
    o += "\\u003c";
    at = lt + 1;
  }
  o += "</script>\n<script>";
  o += kReplayScript;
  o += "</script>\n";
}

// ---- Criteria and figures ----

// A limit as the criteria write it: [op, number].
std::string limit_verdict(const Json& limit, const Json& value, std::string& text) {
  if (!limit.is_array() || limit.size() != 2 || !limit[0].is_string() || !limit[1].is_number())
    return "";
  const std::string op = limit[0];
  const double bound = limit[1];
  text = op + " " + number(bound);
  if (!value.is_number()) return "";
  return within_limit(op, bound, value.get<double>()) ? "pass" : "fail";
}

void criteria_rows(const Json& group, const Json& limits, const std::string& prefix,
                   std::ostringstream& o) {
  for (const auto& [key, v] : group.items()) {
    if (key == "ok" || key == "limits") continue;
    const std::string name = prefix + key;
    if (v.is_object() && !limits.contains(key)) {
      criteria_rows(v, v.contains("limits") ? v["limits"] : limits, name + ".", o);
      continue;
    }
    std::string limit_text;
    const std::string verdict =
        limits.contains(key) ? limit_verdict(limits[key], v, limit_text) : "";
    o << "<tr><td>" << escape(name) << "</td><td>" << escape(value_text(v)) << "</td><td>"
      << escape(limit_text) << "</td><td class='" << verdict << "'>" << verdict << "</td></tr>\n";
  }
}

// A criterion's "ok": met only when it is true; a value of another type is not met.
bool met(const Json& group) {
  const auto it = group.find("ok");
  return it != group.end() && it->is_boolean() && it->get<bool>();
}

std::string criteria_table(const Json& criteria) {
  std::ostringstream o;
  const bool ok = met(criteria);
  o << "<h2>Criteria: <span class='" << (ok ? "pass" : "fail") << "'>"
    << (ok ? "every one met" : "not all met") << "</span></h2>\n"
    << "<table><tr><th>criterion</th><th>value</th><th>limit</th><th></th></tr>\n";
  for (const auto& [name, group] : criteria.items()) {
    if (!group.is_object()) continue;
    const bool has_ok = group.contains("ok");
    const bool g_ok = met(group);
    o << "<tr class='group'><th colspan='3'>" << escape(name) << "</th><th class='"
      << (has_ok ? (g_ok ? "pass" : "fail") : "") << "'>"
      << (has_ok ? (g_ok ? "pass" : "fail") : "") << "</th></tr>\n";
    criteria_rows(group, group.contains("limits") ? group["limits"] : Json::object(), "", o);
  }
  o << "</table>\n";
  return o.str();
}

std::string figures_table(const Json& s) {
  std::ostringstream o;
  o << "<h2>The run</h2>\n<p class='note'>No task criteria: only a run of the grasp "
       "controller has them.</p>\n<table>\n";
  for (const auto& [key, v] : s.items()) {
    if (key == "finger_colors" || key == "scenario") continue;
    if (v.is_object()) {
      for (const auto& [k2, v2] : v.items())
        o << "<tr><td>" << escape(key + "." + k2) << "</td><td>" << escape(value_text(v2))
          << "</td></tr>\n";
    } else {
      o << "<tr><td>" << escape(key) << "</td><td>" << escape(value_text(v)) << "</td></tr>\n";
    }
  }
  o << "</table>\n";
  return o.str();
}

std::string size_text(std::uintmax_t bytes) {
  char buf[32];
  if (bytes >= (1u << 20))
    std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / (1 << 20));
  else if (bytes >= 1024)
    std::snprintf(buf, sizeof buf, "%.1f kB", static_cast<double>(bytes) / 1024);
  else
    std::snprintf(buf, sizeof buf, "%ju B", bytes);
  return buf;
}

// Every output file but the page itself and the marker; a directory of frames as one
// entry.
std::string files_list(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> entries;  // href, description
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name == RunDirectory::kMarker || name == "report.html" ||
        (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0))
      continue;
    if (e.is_directory(ec)) {
      for (const auto& sub : fs::directory_iterator(e.path(), ec)) {
        const std::string sname = name + "/" + sub.path().filename().string();
        if (sub.is_directory(ec)) {
          const auto n =
              std::distance(fs::directory_iterator(sub.path(), ec), fs::directory_iterator());
          entries.push_back({sname + "/", std::to_string(n) + " files"});
        } else {
          entries.push_back({sname, size_text(sub.file_size(ec))});
        }
      }
    } else {
      entries.push_back({name, size_text(e.file_size(ec))});
    }
  }
  std::sort(entries.begin(), entries.end());
  std::ostringstream o;
  o << "<h2>Files</h2>\n<ul class='files'>\n";
  for (const auto& [href, what] : entries)
    o << "<li><a href='" << escape(href) << "'>" << escape(href) << "</a> " << escape(what)
      << "</li>\n";
  o << "</ul>\n";
  return o.str();
}

constexpr const char* kStyle = R"(<style>
body { font: 14px/1.4 system-ui, sans-serif; margin: 24px auto; max-width: 720px; color: #222; }
h1 { font-size: 22px; margin-bottom: 4px; } h2 { font-size: 17px; margin-top: 28px; }
.status { font-weight: 600; } .pass { color: #11803a; } .fail { color: #c0262d; }
table { border-collapse: collapse; width: 100%; } td, th { padding: 2px 8px; text-align: left; }
tr:nth-child(even) td { background: #f4f4f6; } tr.group th { border-top: 1px solid #bbb; padding-top: 8px; }
td:nth-child(2) { font-variant-numeric: tabular-nums; }
.note { color: #555; } figure { margin: 8px 0; }
svg text { font: 11px system-ui, sans-serif; fill: #333; } svg .title { font-size: 13px; font-weight: 600; }
svg .grid { stroke: #e4e4e8; } svg .frame { fill: none; stroke: #999; }
svg line.event { stroke: #aaa; stroke-dasharray: 3 3; } svg text.event { fill: #888; font-size: 10px; }
img, video { max-width: 100%; } ul.files { columns: 2; }
.replay canvas { display: block; border: 1px solid #ddd; outline: none; }
.replay-controls { display: flex; gap: 8px; align-items: flex-start; margin-top: 6px; }
.replay-controls > button { min-width: 64px; } .replay-timeline { flex: 1; }
.replay-timeline input { width: 100%; margin: 4px 0 0 0; }
.replay-time { font-variant-numeric: tabular-nums; min-width: 150px; padding-top: 3px; }
.replay-events { position: relative; height: 14px; margin: 0 7px; }
.replay-event { position: absolute; top: 0; width: 3px; height: 12px; padding: 0; border: 0;
  transform: translateX(-1px); cursor: pointer; } .replay-event.phase { height: 14px; }
.replay-event.lost { opacity: 0.55; }
.replay-key { display: flex; flex-wrap: wrap; gap: 4px 14px; margin-top: 4px; font-size: 12px;
  color: #555; } .replay-key .swatch { display: inline-block; width: 10px; height: 10px;
  margin-right: 3px; }
</style>
)";

}  // namespace

// summary.json, with the type of every key the page reads checked: the error names the
// file and the key.
Json read_summary(const fs::path& file) {
  const std::string text = slurp(file, kMaxSummaryBytes);
  int depth = 0;
  Json summary;
  try {
    summary = Json::parse(text, [&](int d, Json::parse_event_t, Json&) {
      depth = std::max(depth, d);
      return true;
    });
  } catch (const Json::exception& e) {
    throw OutputError(file.string() + ": " + e.what());
  }
  const auto fail = [&](const std::string& what) {
    throw OutputError(file.string() + ": " + what);
  };
  if (depth > kMaxSummaryDepth)
    fail("nested " + std::to_string(depth) + " deep; a run's summary is at most " +
         std::to_string(kMaxSummaryDepth));
  if (!summary.is_object()) fail("expected a JSON object");
  const auto expect = [&](const char* key, bool (Json::*is)() const noexcept, const char* what) {
    if (summary.contains(key) && !(summary[key].*is)())
      fail(std::string("key '") + key + "': expected " + what + ", got " +
           summary[key].type_name());
  };
  for (const char* key : {"scenario", "status", "message", "video", "video_message"})
    expect(key, &Json::is_string, "a string");
  for (const char* key : {"simulated_s", "control_periods", "wall_s", "real_time_factor"})
    expect(key, &Json::is_number, "a number");
  for (const char* key : {"finger_colors", "criteria"}) expect(key, &Json::is_object, "an object");
  return summary;
}

std::string report_html(const fs::path& dir, const LogTable& table, const ReportInput& input) {
  const Json summary = read_summary(dir / "summary.json");
  Log log{{table}, {}};
  log.t = log.column("t");
  std::map<int, std::string> colors;
  if (summary.contains("finger_colors") && summary["finger_colors"].is_object())
    for (const auto& [k, v] : summary["finger_colors"].items())
      if (k.size() > 1 && v.is_string() && is_hex_color(v.get<std::string>()))
        colors[std::atoi(k.c_str() + 1)] = v.get<std::string>();

  const std::string name = summary.value("scenario", std::string("run"));
  const std::string status = summary.value("status", std::string("?"));
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n<title>" << escape(name)
    << ": " << escape(status) << "</title>\n"
    << kStyle << "</head>\n<body>\n<h1>" << escape(name) << "</h1>\n<p class='status "
    << (status == "completed" ? "pass" : "fail") << "'>" << escape(status);
  const std::string message = summary.value("message", std::string());
  if (!message.empty()) o << ": " << escape(message);
  o << "</p>\n<p class='note'>" << number(summary.value("simulated_s", kNaN)) << " s simulated in "
    << summary.value("control_periods", 0L) << " control periods.</p>\n";
  // The replay first, where the page opens; its section, most of the page, goes in
  // without another copy.
  std::string page = o.str();
  append_replay_section(page, dir, input);
  o.str("");
  if (summary.contains("criteria") && summary["criteria"].is_object())
    o << criteria_table(summary["criteria"]);
  else
    o << figures_table(summary);
  o << "<h2>Plots</h2>\n" << plots(log, colors);
  std::error_code ec;
  const fs::path snapshots = dir / "snapshots.png";
  if (fs::is_regular_file(snapshots, ec)) {
    o << "<h2>Snapshots</h2>\n";
    if (fs::file_size(snapshots, ec) <= kMaxInlined)
      o << "<img alt='four moments of the run' src='data:image/png;base64,"
        << base64(slurp(snapshots, kMaxInlined)) << "'>\n";
    else
      o << "<p><a href='snapshots.png'>snapshots.png</a></p>\n";
  }
  if (fs::is_regular_file(dir / "run.mp4", ec))
    o << "<h2>Video</h2>\n<video controls preload='metadata' src='run.mp4'></video>\n";
  o << files_list(dir) << "</body>\n</html>\n";
  page += o.view();
  return page;
}

LogTable read_log(const fs::path& dir) {
  try {
    return table_of(read_csv((dir / "log.csv").string()));
  } catch (const std::runtime_error& e) {
    throw OutputError(e.what());
  }
}

void write_report(const fs::path& dir, const ReportInput& input) {
  std::optional<RunLock> lock;
  if (input.lock) lock.emplace(resolve_run_path(dir), dir);
  std::error_code ec;
  if (!fs::is_regular_file(dir / RunDirectory::kMarker, ec))
    throw OutputError(dir.string() + ": not a handsim run (no " +
                      std::string(RunDirectory::kMarker) + ")");
  std::string page;
  try {
    page = input.log ? report_html(dir, *input.log, input) : report_html(dir, read_log(dir), input);
  } catch (const Json::exception& e) {  // a criterion of summary.json of an unexpected type
    throw OutputError((dir / "summary.json").string() + ": " + e.what());
  }
  write_atomically(dir / "report.html", page);
}

}  // namespace handsim::scenario
