// report.html's charts: the log's series as inline SVG plots, their ticks and colours.
// Included by report.cpp alone (into its unnamed namespace).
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
#include "handsim/model/tolerances.h"
#include "handsim/scenario/criteria.h"
#include "handsim/scenario/csv.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "log_view.h"
#include "replay_script.h"
#include "report_parts.h"
#include "summary_file.h"

namespace handsim::scenario {
namespace fs = std::filesystem;
namespace {

struct Series {
  std::string label;
  std::string color;
  std::vector<double> y;
  double width = 1.2;  // px
};

// 1, 2 or 5 times a power of ten, about a sixth of `range` or more.
double tick_step(double range) {
  const double raw = range / 6, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string chart(const std::string& title, const std::vector<double>& t,
                  const std::vector<Series>& series, const std::vector<Marker>& markers) {
  constexpr double W = 680, H = 210, L = 56, R = 12, T = 26, B = 30;
  // A series whose range is below kFlat (in its own unit) is drawn flat, one unit either
  // side; a tick label within kTickZero of a tick step from 0 reads 0, not 1e-17.
  constexpr double kFlat = 1e-12, kTickZero = 1e-6;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : series)
    for (double v : s.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi) || t.empty()) return "";
  if (hi - lo < kFlat) lo -= 1, hi += 1;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  const double t0 = t.front(), t1 = std::max(t.back(), t0 + model::kTimeTolerance);
  const auto x = [&](double v) { return L + (W - L - R) * (v - t0) / (t1 - t0); };
  const auto y = [&](double v) { return T + (H - T - B) * (hi - v) / (hi - lo); };
  std::ostringstream o;
  o.precision(5);
  o << "<figure><svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 " << W << ' ' << H
    << "' width='" << W << "' height='" << H << "' role='img'><title>" << escape(title)
    << "</title>\n<text x='" << L << "' y='16' class='title'>" << escape(title) << "</text>\n";
  // Ticks counted, not stepped: at 1e17 a step of 0.5 would leave v where it is.
  const double ys = tick_step(hi - lo), y_first = std::ceil(lo / ys) * ys;
  for (int i = 0; i < kMaxTicks; ++i) {
    const double v = y_first + i * ys;
    if (!(v <= hi)) break;
    o << "<line x1='" << L << "' x2='" << W - R << "' y1='" << y(v) << "' y2='" << y(v)
      << "' class='grid'/><text x='" << L - 4 << "' y='" << y(v) + 4
      << "' class='tick' text-anchor='end'>" << number(std::abs(v) < ys * kTickZero ? 0 : v)
      << "</text>\n";
  }
  const double xs = tick_step(t1 - t0), x_first = std::ceil(t0 / xs) * xs;
  for (int i = 0; i < kMaxTicks; ++i) {
    const double v = x_first + i * xs;
    if (!(v <= t1 + model::kTimeTolerance)) break;
    o << "<text x='" << x(v) << "' y='" << H - B + 16 << "' class='tick' text-anchor='middle'>"
      << number(v) << "</text>\n";
  }
  o << "<text x='" << W - R << "' y='" << H - 2
    << "' class='tick' text-anchor='end'>t (s)</text>\n";
  for (const Marker& m : markers) {
    if (m.t < t0 || m.t > t1) continue;
    if (m.color.empty())
      o << "<line x1='" << x(m.t) << "' x2='" << x(m.t) << "' y1='" << T << "' y2='" << H - B
        << "' class='event'><title>" << number(m.t) << " s: " << escape(m.label)
        << "</title></line><text x='" << x(m.t) + 2 << "' y='" << T + 9 << "' class='event'>"
        << escape(m.label) << "</text>\n";
    else
      o << "<path d='M" << x(m.t) << ' ' << H - B << " l-4 7 h8 z' fill='" << m.color << "'><title>"
        << number(m.t) << " s: " << escape(m.label) << "</title></path>\n";
  }
  double lx = L + 8;
  for (const Series& s : series) {
    // One polyline per run of finite values.
    std::string points;
    const auto flush = [&] {
      if (!points.empty())
        o << "<polyline fill='none' stroke='" << s.color << "' stroke-width='" << s.width
          << "' points='" << points << "'/>\n";
      points.clear();
    };
    for (std::size_t i = 0; i < t.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) {
        flush();
        continue;
      }
      char p[48];
      std::snprintf(p, sizeof p, "%.1f,%.1f ", x(t[i]), y(s.y[i]));
      points += p;
    }
    flush();
    o << "<rect x='" << lx << "' y='" << H - 9 << "' width='14' height='" << s.width + 1
      << "' fill='" << s.color << "'/><text x='" << lx + 18 << "' y='" << H - 5 << "' class='tick'>"
      << escape(s.label) << "</text>\n";
    lx += 30 + 6.5 * static_cast<double>(s.label.size());
  }
  o << "<rect x='" << L << "' y='" << T << "' width='" << W - L - R << "' height='" << H - T - B
    << "' class='frame'/></svg></figure>\n";
  return o.str();
}

// #rrggbb: what a colour from summary.json must be to go into the page's markup.
bool is_hex_color(const std::string& s) {
  return s.size() == 7 && s[0] == '#' &&
         s.find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos;
}

std::string darker(const std::string& hex) {
  if (!is_hex_color(hex)) return hex;
  char out[8];
  const unsigned v = static_cast<unsigned>(std::strtoul(hex.c_str() + 1, nullptr, 16));
  std::snprintf(out, sizeof out, "#%02x%02x%02x", ((v >> 16) & 255) * 55 / 100,
                ((v >> 8) & 255) * 55 / 100, (v & 255) * 55 / 100);
  return out;
}

std::vector<double> magnitude(const Log& log, const std::string& prefix,
                              const std::vector<double>* mask) {
  const auto x = log.column(prefix + "x"), y = log.column(prefix + "y"),
             z = log.column(prefix + "z");
  std::vector<double> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    out[i] = (mask && (*mask)[i] != 1) ? kNaN : std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
  return out;
}

std::string plots(const Log& log, const std::map<int, std::string>& colors) {
  const std::vector<Marker> markers = markers_of(log, colors);
  std::string out;
  for (int k : fingers_of(log)) {
    const std::string f = "f" + std::to_string(k);
    const std::string color = colors.count(k) ? colors.at(k) : "#0073b3";
    const std::vector<double> contact = log.column(f + "_contact");
    // The phases, and this finger's contacts made and lost.
    std::vector<Marker> own;
    for (const Marker& m : markers)
      if (m.color.empty() || m.label.compare(0, f.size() + 1, f + " ") == 0) own.push_back(m);
    out += chart(f + ": contact force |F| (N)", log.t,
                 {{"desired", color, magnitude(log, f + "_des_", nullptr), 2.4},
                  {"measured", darker(color), magnitude(log, f + "_meas_", &contact), 1.2}},
                 own);
  }
  // A user's method has no evaluations: its periods are gaps, not zeros.
  std::vector<double> evaluations = log.column("iterations");
  const std::vector<std::string> by = log.words("solver");
  for (std::size_t i = 0; i < evaluations.size(); ++i)
    if (by[i] == "user") evaluations[i] = kNaN;
  out += chart("Sigma method: evaluations per control period", log.t,
               {{"evaluations", "#333", evaluations, 1.2}}, markers);
  std::vector<double> err = magnitude(log, "obj_", nullptr);
  {
    const auto ox = log.column("obj_x"), oy = log.column("obj_y"), oz = log.column("obj_z"),
               dx = log.column("des_x"), dy = log.column("des_y"), dz = log.column("des_z");
    for (std::size_t i = 0; i < err.size(); ++i)
      err[i] =
          1e3 * std::sqrt((ox[i] - dx[i]) * (ox[i] - dx[i]) + (oy[i] - dy[i]) * (oy[i] - dy[i]) +
                          (oz[i] - dz[i]) * (oz[i] - dz[i]));
  }
  out += chart("Object: position error against the desired pose (mm)", log.t,
               {{"|p - p_des|", "#e8891f", err, 1.4}}, markers);
  const auto yaw = [&](const std::string& p) {
    const auto w = log.column(p + "qw"), z = log.column(p + "qz");
    std::vector<double> v(w.size());
    for (std::size_t i = 0; i < w.size(); ++i) v[i] = 2 * std::atan2(z[i], w[i]) * 180 / M_PI;
    return v;
  };
  out += chart("Object: yaw (deg)", log.t,
               {{"desired", "#999", yaw("des_"), 2.4}, {"measured", "#e8891f", yaw("obj_"), 1.4}},
               markers);
  return out;
}

}  // namespace
}  // namespace handsim::scenario
