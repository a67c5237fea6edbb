// report.html's parts that its sections share: the bounds of what it reads, HTML
// escaping and numbers, and the log as the page reads it (Log, its fingers, the event
// markers). Included by report.cpp and report_charts.h, each into its unnamed namespace:
// report.cpp is their only translation unit.
#pragma once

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
#include "summary_file.h"

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxTicks = 12;  // per axis: tick_step() gives at most about seven
constexpr std::uintmax_t kMaxInlined = 16u << 20;  // bytes: a larger snapshot sheet is linked

// Bounds on what the page reads of a run: a run's summary.json is about 1 kB (5 kB with
// criteria), its replay.json about 0.1 MB per second simulated.
constexpr std::size_t kMaxSummaryBytes = 1u << 20;
constexpr int kMaxSummaryDepth = 16;
constexpr std::size_t kMaxReplayBytes = 64u << 20;

std::string slurp(const fs::path& p, std::size_t max_bytes) {
  try {
    return read_bounded(p.string(), max_bytes);
  } catch (const LoadError& e) {
    throw OutputError(e.what());
  }
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v) {
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string value_text(const Json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number()) return number(v.get<double>());
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// ---- The log ----

// The log, and its times.
struct Log : LogView {
  std::vector<double> t;
};

// log.csv as a LogTable: a column is words where a cell of it is not a number.
LogTable table_of(const CsvTable& csv) {
  LogTable t;
  t.columns = csv.columns;
  t.rows = static_cast<long>(csv.rows.size());
  const std::size_t n = t.columns.size();
  t.text.assign(n, false);
  t.cells.assign(n * csv.rows.size(), kNaN);
  for (std::size_t c = 0; c < n; ++c)
    for (const auto& row : csv.rows) {
      const std::string& cell = row[c];
      char* end = nullptr;
      if (!cell.empty() && (std::strtod(cell.c_str(), &end), *end != '\0')) {
        t.text[c] = true;
        break;
      }
    }
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    for (std::size_t c = 0; c < n; ++c) {
      const std::string& cell = csv.rows[r][c];
      if (cell.empty()) continue;
      double& v = t.cells[r * n + c];
      if (!t.text[c]) {
        v = std::strtod(cell.c_str(), nullptr);
        continue;
      }
      auto w = std::find(t.words.begin(), t.words.end(), cell);
      if (w == t.words.end()) w = t.words.insert(w, cell);
      v = static_cast<double>(w - t.words.begin());
    }
  return t;
}

// Finger numbers (1-based, as the log names them) of the columns f<k>_contact.
std::vector<int> fingers_of(const Log& log) {
  std::vector<int> out;
  for (const std::string& c : log.table.columns)
    if (c.size() > 9 && c[0] == 'f' && c.compare(c.size() - 8, 8, "_contact") == 0)
      out.push_back(std::atoi(c.c_str() + 1));
  return out;
}

struct Marker {
  double t;
  std::string label;
  std::string color;  // "" for a phase change (grey, labelled on the chart)
};

// Where the phase changes, and where each finger's contact is made or lost.
std::vector<Marker> markers_of(const Log& log, const std::map<int, std::string>& colors) {
  std::vector<Marker> out;
  const std::vector<std::string> phase = log.words("phase");
  for (std::size_t r = 1; r < phase.size(); ++r)
    if (phase[r] != phase[r - 1]) out.push_back({log.t[r], phase[r], ""});
  for (int k : fingers_of(log)) {
    const std::vector<double> c = log.column("f" + std::to_string(k) + "_contact");
    double before = 0;
    for (std::size_t r = 0; r < c.size(); ++r) {
      if (c[r] != before && !std::isnan(c[r]))
        out.push_back({log.t[r], "f" + std::to_string(k) + (c[r] == 1 ? " touches" : " leaves"),
                       colors.count(k) ? colors.at(k) : "#444"});
      if (!std::isnan(c[r])) before = c[r];
    }
  }
  return out;
}

}  // namespace
}  // namespace handsim::scenario
