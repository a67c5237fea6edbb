// log.csv and its table in memory: the cells a row is written into (a CSV line or a
// LogTable row), the columns, each with what it writes, and the file's writer.
#pragma once

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "handsim/control/controller.h"
#include "handsim/model/sensors.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"

namespace handsim::scenario {
namespace fs = std::filesystem;

// Where a log row's cells go: a CSV line (Row) or the in-memory table (TableRow).
class Cells {
 public:
  virtual void number(double v) = 0;
  virtual void blank() = 0;
  virtual void text(const char* s) = 0;  // a static string (a status or phase name)

 protected:
  ~Cells() = default;
};

// A CSV row built in a fixed buffer: no allocation per period.
class Row final : public Cells {
 public:
  // As printf's %.10g (the standard defines to_chars so), at a fraction of its cost.
  void number(double v) override {
    sep();
    const auto r = std::to_chars(buf_ + n_, end(), v, std::chars_format::general, 10);
    if (r.ec != std::errc()) throw std::length_error("log row longer than its buffer");
    n_ = static_cast<int>(r.ptr - buf_);
  }
  void blank() override { sep(); }
  void text(const char* s) override {
    sep();
    const std::size_t len = std::strlen(s);
    if (len > static_cast<std::size_t>(end() - (buf_ + n_)))
      throw std::length_error("log row longer than its buffer");
    std::memcpy(buf_ + n_, s, len);
    n_ += static_cast<int>(len);
  }
  void write(std::FILE* f) {
    buf_[n_++] = '\n';
    std::fwrite(buf_, 1, n_, f);
    n_ = 0;
    first_ = true;
  }

 private:
  void sep() {
    if (!first_) {
      if (buf_ + n_ == end()) throw std::length_error("log row longer than its buffer");
      buf_[n_++] = ',';
    }
    first_ = false;
  }
  char* end() { return buf_ + sizeof buf_ - 1; }  // one byte kept for the newline
  char buf_[8192];
  int n_ = 0;
  bool first_ = true;
};

// A row of LogTable: numbers as they are (not rounded as the CSV's), blanks NaN, text by
// its index in LogTable::words. The table's storage is reserved for the whole run, so a
// row allocates only for a word not seen before.
class TableRow final : public Cells {
 public:
  explicit TableRow(LogTable& table) : table_(table) {}
  void number(double v) override { put(v); }
  void blank() override { put(std::numeric_limits<double>::quiet_NaN()); }
  void text(const char* s) override {
    std::size_t k = 0;
    while (k < table_.words.size() && table_.words[k] != s) ++k;
    if (k == table_.words.size()) table_.words.emplace_back(s);
    table_.text[col_] = true;
    put(static_cast<double>(k));
  }
  void end_row() {
    col_ = 0;
    ++table_.rows;
  }

 private:
  void put(double v) {
    table_.cells.push_back(v);
    ++col_;
  }
  LogTable& table_;
  std::size_t col_ = 0;
};

// ---- log.csv: its columns, each with what it writes, in one table. ----

// What one row of the log shows: the command held over the period, what was measured
// over it, and the pose at its end.
struct Period {
  double t;
  const model::Sensors& sensors;
  const control::ControlOutput& out;
};

// A blank cell where the controller has no desired pose.
inline void desired(Cells& row, const Period& p, double v) {
  if (p.out.has_desired_pose)
    row.number(v);
  else
    row.blank();
}

inline void checked(Cells& row, const Period& p, double v) {
  if (p.out.force_check.checked)
    row.number(v);
  else
    row.blank();
}

struct Column {
  const char* name;
  void (*write)(Cells&, const Period&);
};
constexpr Column kColumns[] = {
    {"t", [](Cells& r, const Period& p) { r.number(p.t); }},
    {"phase", [](Cells& r, const Period& p) { r.text(to_string(p.out.phase)); }},
    {"obj_x", [](Cells& r, const Period& p) { r.number(p.sensors.p_WO.x()); }},
    {"obj_y", [](Cells& r, const Period& p) { r.number(p.sensors.p_WO.y()); }},
    {"obj_z", [](Cells& r, const Period& p) { r.number(p.sensors.p_WO.z()); }},
    {"obj_qw", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.w()); }},
    {"obj_qx", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.x()); }},
    {"obj_qy", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.y()); }},
    {"obj_qz", [](Cells& r, const Period& p) { r.number(p.sensors.q_WO.z()); }},
    {"des_x", [](Cells& r, const Period& p) { desired(r, p, p.out.p_des_W.x()); }},
    {"des_y", [](Cells& r, const Period& p) { desired(r, p, p.out.p_des_W.y()); }},
    {"des_z", [](Cells& r, const Period& p) { desired(r, p, p.out.p_des_W.z()); }},
    {"des_qw", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.w()); }},
    {"des_qx", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.x()); }},
    {"des_qy", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.y()); }},
    {"des_qz", [](Cells& r, const Period& p) { desired(r, p, p.out.q_des_W.z()); }},
    {"iterations", [](Cells& r, const Period& p) { r.number(p.out.iterations); }},
    {"exact_iterations", [](Cells& r, const Period& p) { r.number(p.out.exact_iterations); }},
    // Which solver gave this period's forces: sigma, exact, or blank (none: no solve, or
    // the last forces held).
    {"solver", [](Cells& r, const Period& p) { r.text(to_string(p.out.forces_from)); }},
    {"solve_us", [](Cells& r, const Period& p) { r.number(p.out.solve_us); }},
    {"solve_status",
     [](Cells& r, const Period& p) { r.text(control::to_string(p.out.solve_status)); }},
    // The commanded forces checked, whoever gave them (ControlOutput::ForceCheck): blank
    // where no grasp's forces were commanded.
    {"residual_force",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.residual_force); }},
    {"residual_moment",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.residual_moment); }},
    {"cone_excess",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.cone_excess); }},
    {"torque_limited",
     [](Cells& r, const Period& p) { checked(r, p, p.out.force_check.torque_limited); }},
    {"support_fz", [](Cells& r, const Period& p) { r.number(p.sensors.support_force_W.z()); }},
    {"link_contacts", [](Cells& r, const Period& p) { r.number(p.sensors.link_contacts); }},
    {"palm_on_object",
     [](Cells& r, const Period& p) { r.number(p.sensors.palm_on_object ? 1 : 0); }},
    // Contacts no controller plans: a finger on the support, fingers on each other.
    {"finger_support_contacts",
     [](Cells& r, const Period& p) { r.number(p.sensors.finger_support_contacts); }},
    {"finger_finger_contacts",
     [](Cells& r, const Period& p) { r.number(p.sensors.finger_finger_contacts); }},
};

// Per finger k, as f<k>_<name>.
struct FingerView {
  const model::FingerSensors& sensors;
  const control::FingerCommand& command;
  Eigen::Vector3d p_O;  // the contact point in the object frame (if in contact)
};
using Finger = FingerView;
struct FingerColumn {
  const char* name;
  void (*write)(Cells&, const Finger&);
};
// The members of a bit set as the digits of a number, lowest first: bits 1 and 2 (links
// or fingers 2 and 3) read 23; none, 0.
inline double digits(std::uint32_t bits) {
  double v = 0;
  for (int k = 0; k < 32; ++k)
    if (bits & (1u << k)) v = 10 * v + (k + 1);
  return v;
}
// A blank cell where the finger has no force command, or no contact.
inline void commanded(Cells& row, const Finger& f, int axis) {
  if (f.command.has_desired_force)
    row.number(f.command.desired_force_W(axis));
  else
    row.blank();
}
inline void contact_point(Cells& row, const Finger& f, int axis) {
  if (f.sensors.in_contact)
    row.number(f.p_O(axis));
  else
    row.blank();
}
constexpr FingerColumn kFingerColumns[] = {
    {"contact", [](Cells& r, const Finger& f) { r.number(f.sensors.in_contact ? 1 : 0); }},
    {"des_x", [](Cells& r, const Finger& f) { commanded(r, f, 0); }},
    {"des_y", [](Cells& r, const Finger& f) { commanded(r, f, 1); }},
    {"des_z", [](Cells& r, const Finger& f) { commanded(r, f, 2); }},
    {"meas_x", [](Cells& r, const Finger& f) { r.number(f.sensors.force_W.x()); }},
    {"meas_y", [](Cells& r, const Finger& f) { r.number(f.sensors.force_W.y()); }},
    {"meas_z", [](Cells& r, const Finger& f) { r.number(f.sensors.force_W.z()); }},
    {"sigma", [](Cells& r, const Finger& f) { r.number(f.command.sigma); }},
    // The inward normal of the finger's last contact.
    {"n_x", [](Cells& r, const Finger& f) { r.number(f.sensors.normal_W.x()); }},
    {"n_y", [](Cells& r, const Finger& f) { r.number(f.sensors.normal_W.y()); }},
    {"n_z", [](Cells& r, const Finger& f) { r.number(f.sensors.normal_W.z()); }},
    // Where it touches the object, in the object's frame: slip shows as motion here.
    {"p_x", [](Cells& r, const Finger& f) { contact_point(r, f, 0); }},
    {"p_y", [](Cells& r, const Finger& f) { contact_point(r, f, 1); }},
    {"p_z", [](Cells& r, const Finger& f) { contact_point(r, f, 2); }},
    // How far the fingertip slid over the object this period, m (rolling excluded).
    {"slip", [](Cells& r, const Finger& f) { r.number(f.sensors.slip); }},
    // What it touches that no controller plans, at any step of the period: its links on
    // the object and the fingers on it, as digits (23: links, or fingers, 2 and 3; 0:
    // none); the palm; the support.
    {"links", [](Cells& r, const Finger& f) { r.number(digits(f.sensors.links_on_object)); }},
    {"touches", [](Cells& r, const Finger& f) { r.number(digits(f.sensors.fingers_touching)); }},
    {"on_palm", [](Cells& r, const Finger& f) { r.number(f.sensors.touches_palm ? 1 : 0); }},
    {"on_support", [](Cells& r, const Finger& f) { r.number(f.sensors.on_support ? 1 : 0); }},
};
// Then the finger's joint angles, q1 to qn.

// The contact point of finger f in the object frame.
inline Eigen::Vector3d point_in_object(const model::Sensors& s, int f) {
  return s.q_WO.conjugate() * (s.fingers[f].contact_point_W - s.p_WO);
}

// One period's cells, in the order of log_columns().
inline void write_cells(Cells& cells, const Period& p) {
  for (const Column& c : kColumns) c.write(cells, p);
  for (std::size_t f = 0; f < p.sensors.fingers.size(); ++f) {
    const int k = static_cast<int>(f);
    const FingerView finger{p.sensors.fingers[f], p.out.fingers[f], point_in_object(p.sensors, k)};
    for (const FingerColumn& c : kFingerColumns) c.write(cells, finger);
    for (int j = 0; j < finger.sensors.q.size(); ++j) cells.number(finger.sensors.q(j));
  }
}

// log.csv, growing as log.csv.partial and renamed when complete.
class LogWriter {
 public:
  LogWriter(const fs::path& dir, const std::vector<model::FingerModel>& fingers)
      : dir_(dir), partial_(dir / "log.csv.partial") {
    file_.reset(std::fopen(partial_.c_str(), "wb"));
    if (file_ == nullptr)
      throw WriteError(partial_.string() + ": cannot write: " + std::strerror(errno));
    std::string header;
    for (const auto& c : log_columns(fingers)) header += (header.empty() ? "" : ",") + c;
    header += "\n";
    std::fputs(header.c_str(), file_.get());
  }
  void write(const Period& p) {
    write_cells(row_, p);
    row_.write(file_.get());
  }
  void finish() {
    std::FILE* f = file_.get();
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    const int err = errno;
    if (!ok) throw WriteError(partial_.string() + ": cannot write: " + std::strerror(err));
    fs::rename(partial_, dir_ / "log.csv");
  }

 private:
  fs::path dir_, partial_;
  // Closed on every path out, an exception included (the staging directory then goes).
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
  Row row_;
};

}  // namespace handsim::scenario
