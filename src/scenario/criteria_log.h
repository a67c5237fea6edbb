// What the criteria read of a run's log (criteria.cpp): its columns by name, the events
// in time order with every contact change, the windows near them, and the JSON helpers
// the groups share. Included by criteria.cpp alone, into its unnamed namespace.
#pragma once

#include "handsim/scenario/criteria.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "criteria_json.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"
#include "log_view.h"
#include "summary_file.h"

namespace handsim::scenario {
namespace {

using Json = nlohmann::ordered_json;
using Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();
// s: the sigma method's evaluations must stay at most settle_iterations this long.
constexpr double kSettledFor = 0.1;

// The log by column name; every column read must be there.
class Columns {
 public:
  explicit Columns(const LogTable& t) : view_{t} {}
  long rows() const { return view_.table.rows; }
  std::vector<double> numbers(const std::string& name) const {
    view_.require(name);
    return view_.column(name);
  }
  std::vector<std::string> words(const std::string& name) const {
    view_.require(name);
    return view_.words(name);
  }
  std::vector<Vector3d> vectors(const std::string& prefix) const {
    const std::vector<double> x = numbers(prefix + "x"), y = numbers(prefix + "y"),
                              z = numbers(prefix + "z");
    std::vector<Vector3d> v(x.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = {x[i], y[i], z[i]};
    return v;
  }

 private:
  LogView view_;
};

struct TimedEvent {
  double time;
  std::string what;  // "break 1", "finger 2 touches", "grasp", ...
};

// Scripted events and every finger's contact changes, in time order.
std::vector<TimedEvent> events(const Scenario& sc, const std::vector<double>& t,
                               const std::vector<std::vector<double>>& contact) {
  std::vector<TimedEvent> ev;
  for (const control::TimelineEvent& e : sc.timeline) {
    std::string what = control::to_string(e.event);
    if (control::event_has_finger(e.event)) what += " " + std::to_string(e.finger + 1);
    ev.push_back({e.time, what});
  }
  for (std::size_t k = 0; k < contact.size(); ++k)
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double before = i == 0 ? 0.0 : contact[k][i - 1];
      if (contact[k][i] != before)
        ev.push_back({t[i], "finger " + std::to_string(k + 1) +
                                (contact[k][i] == 1 ? " touches" : " leaves")});
    }
  std::sort(ev.begin(), ev.end(), [](const TimedEvent& a, const TimedEvent& b) {
    return a.time != b.time ? a.time < b.time : a.what < b.what;
  });
  return ev;
}

// Per period: whether some time in `times` lies within (t - window, t].
std::vector<bool> near(const std::vector<double>& t, const std::vector<double>& times,
                       double window) {
  std::vector<bool> hit(t.size(), false);
  for (std::size_t i = 0; i < t.size(); ++i)
    for (double te : times) {
      const double d = t[i] - te;
      if (d >= -kTimeTolerance && d < window - kTimeTolerance) hit[i] = true;
    }
  return hit;
}

// The first time among the periods idx (in time order) from which the evaluations stay
// at most `limit` for kSettledFor, or NaN.
double settled_at(const std::vector<std::size_t>& idx, const std::vector<double>& t,
                  const std::vector<double>& its, int limit) {
  for (std::size_t a = 0; a < idx.size(); ++a) {
    const std::size_t i = idx[a];
    if (its[i] > limit) continue;
    bool broke = false;
    for (std::size_t b = a; b < idx.size(); ++b) {
      const std::size_t j = idx[b];
      if (t[j] >= t[i] + kSettledFor - kTimeTolerance) return t[i];
      if (its[j] > limit) {
        broke = true;
        break;
      }
    }
    if (!broke) return t[i];
  }
  return std::nan("");
}

Json limit(const char* op, double bound) { return Json::array({op, bound}); }

Json not_reached(const std::string& why) {
  return Json{{"reached", false}, {"why", why}, {"ok", false}};
}

// A number, or null where there is none (NaN).
Json number_or_null(double v) { return std::isnan(v) ? Json(nullptr) : Json(v); }

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string seconds_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", t);
  return buf;
}

}  // namespace
}  // namespace handsim::scenario
