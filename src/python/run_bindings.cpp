// Scenarios and runs from Python: load_scenario(), run() with the log in memory, and a
// grasp-force method written in Python in the controller's loop (control::ForceMethod).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "handsim/control/controller.h"
#include "handsim/scenario/criteria.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"
#include "handsim/scenario/runner.h"
#include "handsim/scenario/scene_file.h"

namespace handsim::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

// What a force method returned, for the error: an array by its shape, anything else by
// its type (never the whole value, which may be large).
std::string described(const py::object& r, const py::array& as_array) {
  if (py::isinstance<py::array>(r) || (as_array && as_array.ndim() > 0)) {
    const py::array a = as_array ? as_array : py::array(r);
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
      shape += (i ? ", " : "") + std::to_string(a.shape(i));
    return "an array of shape " + shape + (a.ndim() == 1 ? ",)" : ")");
  }
  return "a " + py::str(py::type::of(r).attr("__name__")).cast<std::string>();
}

// Interrupts Python code that the run's thread runs past a time limit: a force method
// that computes for longer than the run may take gets a TimeoutError at its next Python
// instruction. A call blocked in C (time.sleep, I/O, a lock, a C extension) cannot be
// interrupted; the run stops when it returns. Destroyed (joined) without the GIL.
class PythonWatchdog {
 public:
  PythonWatchdog(double limit_s, unsigned long thread)
      : thread_(thread),
        deadline_(std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(limit_s))),
        watcher_([this] { watch(); }) {}
  ~PythonWatchdog() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_one();
    watcher_.join();
  }
  PythonWatchdog(const PythonWatchdog&) = delete;
  PythonWatchdog& operator=(const PythonWatchdog&) = delete;
  bool fired() const { return fired_; }

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wake_.wait_until(lock, deadline_, [this] { return done_; })) return;
    lock.unlock();
    const py::gil_scoped_acquire gil;
    PyThreadState_SetAsyncExc(thread_, PyExc_TimeoutError);
    fired_ = true;
  }
  const unsigned long thread_;
  const std::chrono::steady_clock::time_point deadline_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::atomic<bool> fired_{false};
  std::thread watcher_;  // last: starts once the rest is set
};

// Calls f(contacts, wrench, previous) each time the controller asks for forces.
//   contacts: {"position": (m, 3) relative to the object's centre, world axes, m;
//              "normal": (m, 3) inward unit normals; "mu": (m,) the planning friction;
//              "finger": (m,) 0-based finger indices; "mass": the object's mass the
//              controller believes, kg}
//   wrench:   (6,) force (N) then moment about the centre (N m) the contacts must apply
//   previous: (m, 3) the forces f gave these fingers in the period before, NaN rows where
//             it gave none
// f returns an (m, 3) array of forces on the object (N, world axes), or None for none this
// period (the fingers hold their last forces).
class PyForceMethod final : public control::ForceMethod {
 public:
  explicit PyForceMethod(py::function f) : f_(std::move(f)) {}

  bool forces(const control::ForceQuery& q, std::span<Eigen::Vector3d> out) override {
    const py::gil_scoped_acquire gil;  // run() released it
    const auto m = static_cast<py::ssize_t>(q.problem.contacts.size());
    py::array_t<double> position({m, py::ssize_t{3}}), normal({m, py::ssize_t{3}}), mu(m),
        previous({m, py::ssize_t{3}}), wrench(6);
    py::array_t<int> finger(m);
    for (py::ssize_t i = 0; i < m; ++i) {
      const gfo::Contact& c = q.problem.contacts[static_cast<std::size_t>(i)];
      for (int k = 0; k < 3; ++k) {
        position.mutable_at(i, k) = c.p_OC_W(k);
        normal.mutable_at(i, k) = c.n_W(k);
        previous.mutable_at(i, k) = q.previous[static_cast<std::size_t>(i)](k);
      }
      mu.mutable_at(i) = c.mu;
      finger.mutable_at(i) = q.fingers[static_cast<std::size_t>(i)];
    }
    for (int k = 0; k < 6; ++k) wrench.mutable_at(k) = q.problem.wrench_W(k);
    const py::dict contacts("position"_a = position, "normal"_a = normal, "mu"_a = mu,
                            "finger"_a = finger, "mass"_a = q.problem.mass);
    const py::object r = f_(contacts, wrench, previous);
    if (r.is_none()) return false;
    const auto F = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
    if (!F || F.ndim() != 2 || F.shape(0) != m || F.shape(1) != 3)
      throw py::value_error("force_method: expected an array of shape (" + std::to_string(m) +
                            ", 3) or None, got " + described(r, F));
    for (py::ssize_t i = 0; i < m; ++i)
      out[static_cast<std::size_t>(i)] = Eigen::Vector3d(F.at(i, 0), F.at(i, 1), F.at(i, 2));
    return true;
  }

 private:
  py::function f_;
};

// The log as {column: array}: numbers as float arrays (NaN for blank cells), the text
// columns (phase, solver, solve_status) as str arrays.
py::dict log_arrays(const scenario::LogTable& t) {
  py::dict log;
  const auto rows = static_cast<py::ssize_t>(t.rows);
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    if (t.text[c]) {
      std::vector<std::string> words(static_cast<std::size_t>(rows));
      for (py::ssize_t r = 0; r < rows; ++r)
        words[static_cast<std::size_t>(r)] = t.words[static_cast<std::size_t>(t.at(r, c))];
      log[t.columns[c].c_str()] = py::array(py::cast(words));
    } else {
      py::array_t<double> a(rows);
      for (py::ssize_t r = 0; r < rows; ++r) a.mutable_at(r) = t.at(r, c);
      log[t.columns[c].c_str()] = a;
    }
  }
  return log;
}

py::dict run(const scenario::Scenario& sc, const std::optional<std::string>& out, bool force,
             bool render, const std::optional<py::function>& force_method, double time_limit_s,
             bool report, bool replay) {
  scenario::RunOptions options;
  options.report = report;
  options.replay = replay;
  options.wall_limit_s = time_limit_s;
  options.write_files = out.has_value();
  if (out) options.out_dir = *out;
  options.force = force;
  options.render = render;
  scenario::LogTable table;
  options.table = &table;
  std::optional<PyForceMethod> method;
  if (force_method) {
    method.emplace(*force_method);
    options.force_method = &*method;
  }
  scenario::RunSummary s;
  const unsigned long thread = PyThread_get_thread_ident();
  bool interrupted = false;
  try {
    // Other Python threads run meanwhile; the force method takes the GIL back to call f.
    const py::gil_scoped_release released;
    std::optional<PythonWatchdog> watchdog;
    if (force_method && time_limit_s > 0) watchdog.emplace(time_limit_s, thread);
    try {
      s = scenario::run_scenario(sc, options);
    } catch (...) {
      interrupted = watchdog && watchdog->fired();
      throw;
    }
  } catch (py::error_already_set& e) {
    PyThreadState_SetAsyncExc(thread, nullptr);  // one not yet delivered goes too
    if (interrupted && e.matches(PyExc_TimeoutError))
      throw scenario::TimeLimitExceeded("stopped in force_method: over the time limit of " +
                                        py::repr(py::float_(time_limit_s)).cast<std::string>() +
                                        " s");
    throw;
  } catch (...) {
    PyThreadState_SetAsyncExc(thread, nullptr);
    throw;
  }
  PyThreadState_SetAsyncExc(thread, nullptr);
  const py::object json = py::module_::import("json");
  return py::dict("summary"_a = json.attr("loads")(scenario::summary_json(sc, s)),
                  "log"_a = log_arrays(table),
                  "out"_a = out ? py::object(py::str(s.out_dir)) : py::none());
}

}  // namespace

void bind_run(py::module_& m) {
  static py::exception<scenario::LoadError> load_error(m, "LoadError", PyExc_ValueError);
  static py::exception<scenario::OutputError> output_error(m, "OutputError", PyExc_OSError);
  static py::exception<scenario::WriteError> write_error(m, "WriteError", output_error.ptr());
  // A message may quote a file name or a value that is not UTF-8: its bytes are kept as
  // \xNN escapes (PyErr_SetString would leave the message empty).
  py::register_exception_translator([](std::exception_ptr p) {
    const auto raise = [](PyObject* type, const char* what) {
      PyObject* text = PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)),
                                            "backslashreplace");
      PyErr_SetObject(type, text);
      Py_XDECREF(text);
    };
    try {
      if (p) std::rethrow_exception(p);
    } catch (const scenario::TimeLimitExceeded& e) {
      raise(PyExc_TimeoutError, e.what());
    } catch (const scenario::WriteError& e) {  // derived from OutputError: first
      raise(write_error.ptr(), e.what());
    } catch (const scenario::OutputError& e) {
      raise(output_error.ptr(), e.what());
    } catch (const scenario::LoadError& e) {
      raise(load_error.ptr(), e.what());
    }
  });

  py::class_<scenario::Scenario>(m, "Scenario", "A loaded, validated scenario.")
      .def_readonly("name", &scenario::Scenario::name)
      .def_readonly("file", &scenario::Scenario::file)
      .def_readonly("duration", &scenario::Scenario::duration)
      .def_property_readonly("fingers",
                             [](const scenario::Scenario& s) { return s.world.fingers.size(); })
      .def("resolved_yaml", &scenario::resolved_yaml,
           "The scenario with every value resolved, as handsim run writes scenario.yaml.")
      .def("__repr__", [](const scenario::Scenario& s) {
        return "<handsim.Scenario '" + s.name + "' from " + s.file + ">";
      });
  m.def(
      "_load_scenario",
      [](const std::string& path, const std::vector<std::string>& overrides) {
        return scenario::load_scenario(path, overrides);
      },
      "path"_a, "overrides"_a);
  m.def("_parse_scenario", &scenario::parse_scenario, "text"_a, "name"_a, "overrides"_a);
  m.def(
      "_write_report",
      [](const std::string& dir, bool replay) {
        scenario::ReportInput input;
        input.replay = replay;
        scenario::write_report(dir, input);
      },
      "dir"_a, "replay"_a);
  m.def(
      "_run_criteria", [](const std::string& dir) { return scenario::run_criteria_json(dir); },
      "dir"_a);
  m.def("_run", &run, "scenario"_a, "out"_a, "force"_a, "render"_a, "force_method"_a,
        "time_limit_s"_a, "report"_a, "replay"_a);
}

}  // namespace handsim::python
