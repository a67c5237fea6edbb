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
#include "criteria_log.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/report.h"
#include "handsim/scenario/run_dir.h"
#include "log_view.h"
#include "summary_file.h"

namespace handsim::scenario {

bool within_limit(const std::string& op, double bound, double value) {
  return op == "<"    ? value < bound
         : op == "<=" ? value <= bound
         : op == ">=" ? value >= bound
         : op == ">"  ? value > bound
         : op == "="  ? value == bound
                      : false;
}

bool has_criteria(const Scenario& scenario) {
  return scenario.control.controller == control::ControllerKind::kGrasp;
}

namespace {

// What the criteria's groups read of a run: its log's columns, the scenario and its
// limits, its events, and the periods of the grasp (from the end of the first solve's
// squeeze ramp on).
struct RunView {
  RunView(const LogTable& table, const Scenario& scenario)
      : log(table),
        sc(scenario),
        L(scenario.criteria),
        grasp(scenario.control.grasp),
        n(static_cast<std::size_t>(log.rows())),
        fingers(static_cast<int>(scenario.world.fingers.size())),
        mu(scenario.world.object.friction) {}
  const Columns log;
  const Scenario& sc;
  const CriteriaLimits& L;
  const control::GraspConfig& grasp;
  const std::size_t n;
  const int fingers;
  const double mu;
  std::vector<double> t;
  std::vector<std::string> status, by, phase;
  std::vector<std::vector<double>> contact;  // per finger: its f<k>_contact column
  std::vector<TimedEvent> ev;
  std::vector<double> event_times;
  std::vector<std::size_t> solved, after;  // the periods the solver ran; those from t_grasp
  double t_grasp = 0;
  std::string ended_early;  // what a group the run ended before says
  std::vector<Vector3d> obj, des;
};

// Each function below is one group of the criteria over a RunView (RunFacts: what the
// run knew that its log does not say), in the order task_criteria() writes them; each
// starts by naming the view's parts it reads.

// The pose against the path after the grasp, at the end against the target, and the
// hold after the motion.
Json tracking_group(const RunView& v) {
  const CriteriaLimits& L = v.L;
  const control::GraspConfig& grasp = v.grasp;
  const Columns& log = v.log;
  const Scenario& sc = v.sc;
  const std::size_t n = v.n;
  const std::vector<double>& t = v.t;
  const std::vector<std::string>& phase = v.phase;
  const std::vector<std::size_t>& after = v.after;
  const std::string& ended_early = v.ended_early;
  const std::vector<Vector3d>& obj = v.obj;
  const std::vector<Vector3d>& des = v.des;
  Json result;
  const std::vector<double> oqw = log.numbers("obj_qw"), oqx = log.numbers("obj_qx"),
                            oqy = log.numbers("obj_qy"), oqz = log.numbers("obj_qz");
  const std::vector<double> dqw = log.numbers("des_qw"), dqx = log.numbers("des_qx"),
                            dqy = log.numbers("des_qy"), dqz = log.numbers("des_qz");
  if (after.empty()) {
    result = not_reached(ended_early);
  } else {
    double max_pos = 0, max_rot = 0;
    for (std::size_t i : after) {
      max_pos = std::max(max_pos, (obj[i] - des[i]).norm());
      // The angle of the rotation between the two, from its quaternion's vector part:
      // 2 acos(w) would take 6e-8 rad off a 6 mrad error from log.csv's 10 digits of w.
      const Eigen::Quaterniond e = Eigen::Quaterniond(dqw[i], dqx[i], dqy[i], dqz[i]).conjugate() *
                                   Eigen::Quaterniond(oqw[i], oqx[i], oqy[i], oqz[i]);
      max_rot = std::max(max_rot, 2 * std::atan2(e.vec().norm(), std::abs(e.w())));
    }
    const double end_pos = (obj[n - 1] - grasp.target_position_W).norm();
    const double end_yaw = 2 * std::atan2(oqz[n - 1], oqw[n - 1]);
    const double end_rot = std::abs(end_yaw - grasp.target_yaw);
    // The motion ends with the lift, or with the gait's last turn or regrasp (its force
    // ramped in): the hold is what follows.
    double end_of_motion = t[n - 1];
    for (const control::TimelineEvent& e : sc.timeline)
      if (e.event == control::Event::kLift) {
        end_of_motion = e.time + grasp.lift_duration;
        for (std::size_t i = 0; i < n; ++i)
          if (phase[i] == "turn" || phase[i] == "regrasp")
            end_of_motion = std::max(end_of_motion, t[i] + grasp.squeeze_ramp);
        break;
      }
    const double hold = t[n - 1] - end_of_motion;
    result = {
        {"max_position_error_mm", 1e3 * max_pos},
        {"max_orientation_error_rad", max_rot},
        {"end_position_error_mm", 1e3 * end_pos},
        {"end_orientation_error_rad", end_rot},
        {"hold_s", hold},
        {"limits",
         {{"max_position_error_mm", limit("<", L.max_position_error_mm)},
          {"max_orientation_error_rad", limit("<", L.max_orientation_error_rad)},
          {"end_position_error_mm", limit("<", L.end_position_error_mm)},
          {"end_orientation_error_rad", limit("<", L.end_orientation_error_rad)},
          {"hold_s", limit(">=", L.min_hold_s)}}},
        {"ok", 1e3 * max_pos < L.max_position_error_mm && max_rot < L.max_orientation_error_rad &&
                   1e3 * end_pos < L.end_position_error_mm &&
                   end_rot < L.end_orientation_error_rad && hold >= L.min_hold_s}};
  }

  return result;
}

// "no_slip" and "force_tracking" (one pass over the fingers gives both).
Json slip_and_force_groups(const RunView& v, const RunFacts& facts) {
  const CriteriaLimits& L = v.L;
  const control::GraspConfig& grasp = v.grasp;
  const Columns& log = v.log;
  const Scenario& sc = v.sc;
  const std::size_t n = v.n;
  const int fingers = v.fingers;
  const double mu = v.mu;
  const std::vector<double>& t = v.t;
  const std::vector<std::vector<double>>& contact = v.contact;
  const std::vector<double>& event_times = v.event_times;
  const std::vector<std::size_t>& after = v.after;
  const std::string& ended_early = v.ended_early;
  const std::vector<Vector3d>& obj = v.obj;
  const std::vector<Vector3d>& des = v.des;
  Json result;
  // No slip: the measured friction ratio below mu outside a window after every event (and
  // a finger's own ramp-out after it lets go), the fingertips' slide, no fall. A tip that
  // touches with no force asked of it is leaving or arriving, not holding. Force tracking
  // per finger, outside its own window.
  const std::vector<bool> slip_quiet_near = near(t, event_times, L.slip_window_s);
  const std::vector<bool> force_quiet_near = near(t, event_times, L.force_window_s);
  const double ramp_out = grasp.break_ramp + L.slip_window_s;
  double worst_ratio = 0, worst_t = 0;
  int worst_finger = -1;
  Json force = Json::object();
  bool force_ok = fingers > 0;
  std::vector<std::vector<double>> ratios(static_cast<std::size_t>(fingers),
                                          std::vector<double>(n, -kInf));
  for (int k = 0; k < fingers; ++k) {
    const std::string f = "f" + std::to_string(k + 1) + "_";
    const std::vector<Vector3d> F = log.vectors(f + "meas_"), nrm = log.vectors(f + "n_"),
                                D = log.vectors(f + "des_");
    std::vector<double> letting_go;
    for (const control::TimelineEvent& e : sc.timeline)
      if ((e.event == control::Event::kBreak || e.event == control::Event::kRegrasp) &&
          e.finger == k)
        letting_go.push_back(e.time);
    const std::vector<bool> ramping = near(t, letting_go, ramp_out);
    double err2 = 0, mags = 0;
    long tracked = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool holding = contact[static_cast<std::size_t>(k)][i] == 1 && !std::isnan(D[i].x());
      if (!holding) continue;
      const double fn = F[i].dot(nrm[i]);
      const double r = fn <= 0 ? kInf : (F[i] - fn * nrm[i]).norm() / fn;
      if (!slip_quiet_near[i] && !ramping[i] && !std::isnan(r))
        ratios[static_cast<std::size_t>(k)][i] = r;
      if (!force_quiet_near[i]) {
        err2 += (F[i] - D[i]).squaredNorm();
        mags += D[i].norm();
        ++tracked;
      }
    }
    if (tracked > 0) {
      const double rms = std::sqrt(err2 / static_cast<double>(tracked));
      const double mean = mags / static_cast<double>(tracked);
      force["f" + std::to_string(k + 1)] = {{"rms_error_N", rms},
                                            {"mean_desired_N", mean},
                                            {"fraction", rms / mean},
                                            {"periods", tracked}};
      force_ok = force_ok && rms / mean < L.force_rms_fraction;
    }
  }
  if (force.empty()) force_ok = false;
  // The worst ratio: the first period's, and its first finger's, on a tie.
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < fingers; ++k)
      if (ratios[static_cast<std::size_t>(k)][i] > worst_ratio) {
        worst_ratio = ratios[static_cast<std::size_t>(k)][i];
        worst_t = t[i];
        worst_finger = k + 1;
      }
  double max_slip = 0;
  for (double s : facts.slip_m) max_slip = std::max(max_slip, s);
  long link_periods = 0;
  const std::vector<double> links = log.numbers("link_contacts");
  for (double v : links) link_periods += v > 0;
  if (after.empty()) {
    result["no_slip"] = not_reached(ended_early);
  } else {
    // No fall: against the desired height (the box resting on the support after a lost
    // grasp is a fall, though it is no lower than at the start).
    double fall = -kInf;
    for (std::size_t i : after) fall = std::max(fall, des[i].z() - obj[i].z());
    Json worst_at = nullptr;
    if (worst_finger > 0) worst_at = {{"t", worst_t}, {"finger", worst_finger}};
    // Which link of which finger, which fingers: "f1.link3", "f1-f2" (UnplannedPlaces).
    Json places = Json::object();
    for (const auto& [place, periods] : facts.unplanned_places) places[place] = periods;
    result["no_slip"] = {
        {"max_friction_ratio", worst_ratio},
        {"friction", mu},
        {"worst_at", worst_at},
        {"max_slip_mm", 1e3 * max_slip},
        {"max_fall_below_desired_mm", 1e3 * fall},
        {"periods_with_link_contacts", link_periods},
        {"periods_with_finger_on_support", facts.finger_on_support_periods},
        {"periods_with_finger_on_finger", facts.finger_on_finger_periods},
        {"unplanned_contacts_at", places},
        {"limits",
         {{"max_friction_ratio", limit("<", mu)},
          {"max_slip_mm", limit("<", L.max_slip_mm)},
          {"max_fall_below_desired_mm", limit("<", L.max_fall_mm)},
          {"periods_with_link_contacts", limit("=", 0)},
          {"periods_with_finger_on_support", limit("=", 0)},
          {"periods_with_finger_on_finger", limit("=", 0)}}},
        {"ok", worst_ratio < mu && 1e3 * max_slip < L.max_slip_mm && 1e3 * fall < L.max_fall_mm &&
                   link_periods == 0 && facts.finger_on_support_periods == 0 &&
                   facts.finger_on_finger_periods == 0}};
  }
  force["limits"] = {{"fraction", limit("<", L.force_rms_fraction)}};
  force["ok"] = force_ok;
  result["force_tracking"] = force;

  return result;
}

// Every solve gives forces, and the solver settles after each event.
Json solver_group(const RunView& v) {
  const CriteriaLimits& L = v.L;
  const Columns& log = v.log;
  const Scenario& sc = v.sc;
  const std::size_t n = v.n;
  const std::vector<double>& t = v.t;
  const std::vector<std::string>& status = v.status;
  const std::vector<std::string>& by = v.by;
  const std::vector<TimedEvent>& ev = v.ev;
  const std::vector<std::size_t>& solved = v.solved;
  const double t_grasp = v.t_grasp;
  Json result;
  // The solver: every solve gives forces, and after the grasp and each break either the
  // sigma method's evaluations settle back to at most settle_iterations within settle_s,
  // or the exact solver or a user's method served in that window.
  const std::vector<double> iterations = log.numbers("iterations");
  const std::vector<double> solve_us = log.numbers("solve_us");
  std::vector<double> sigma_its(n, kInf);
  for (std::size_t i = 0; i < n; ++i)
    if (by[i] == "sigma") sigma_its[i] = iterations[i];
  int regrasps = 0;
  for (const control::TimelineEvent& e : sc.timeline)
    regrasps += e.event == control::Event::kRegrasp;
  std::vector<std::string> statuses;
  std::vector<double> its, us;
  long held = 0, periods_by[3] = {0, 0, 0};
  double first_held = std::nan("");
  for (std::size_t i : solved) {
    const std::string s(status[i]);
    if (std::find(statuses.begin(), statuses.end(), s) == statuses.end()) statuses.push_back(s);
    its.push_back(iterations[i]);
    us.push_back(solve_us[i]);
    if (by[i].empty()) {
      if (held == 0) first_held = t[i];
      ++held;
    }
    periods_by[0] += by[i] == "sigma";
    periods_by[1] += by[i] == "exact";
    periods_by[2] += by[i] == "user";
  }
  std::sort(statuses.begin(), statuses.end());
  Json settle = Json::object();
  bool settle_ok = true;
  for (const TimedEvent& e : ev) {
    const bool counts = e.what.rfind("break", 0) == 0 || e.what.rfind("regrasp", 0) == 0 ||
                        e.what == "grasp" ||
                        (regrasps > 0 && e.what.size() > 8 &&
                         e.what.compare(e.what.size() - 8, 8, " touches") == 0 && e.time > t_grasp);
    if (!counts) continue;
    std::vector<std::size_t> idx;
    for (std::size_t i : solved)
      if (t[i] >= e.time - kTimeTolerance) idx.push_back(i);
    if (idx.empty()) continue;
    double peak = -1;
    long exact_periods = 0, user_periods = 0;
    for (std::size_t i : idx) {
      if (!(t[i] < e.time + 0.5 - kTimeTolerance)) continue;
      peak = std::max(peak, iterations[i]);
      exact_periods += by[i] == "exact";
      user_periods += by[i] == "user";
    }
    const double first = t[idx.front()];
    const double back = settled_at(idx, t, sigma_its, L.settle_iterations) - first;
    const std::string key =
        settle.contains(e.what) ? e.what + " at " + seconds_text(e.time) + " s" : e.what;
    settle[key] = {{"peak_iterations", peak < 0 ? Json(nullptr) : Json(static_cast<long>(peak))},
                   {"first_solve_t", first},
                   {"back_to_2_after_s", number_or_null(back)},
                   {"exact_periods", exact_periods},
                   {"user_periods", user_periods}};
    settle_ok = settle_ok && ((!std::isnan(back) && back <= L.settle_s) || exact_periods > 0 ||
                              user_periods > 0);
  }
  std::vector<double> sorted_its = its;
  std::sort(sorted_its.begin(), sorted_its.end());
  result = {
      {"statuses", statuses},
      {"solves", static_cast<long>(solved.size())},
      {"periods_by_solver",
       {{"sigma", periods_by[0]}, {"exact", periods_by[1]}, {"user", periods_by[2]}}},
      {"held_periods", held},
      {"first_held_t", number_or_null(first_held)},
      {"iterations_median", static_cast<long>(median_of(its))},
      {"iterations_max", static_cast<long>(sorted_its.back())},
      {"solve_us_median", median_of(us)},
      {"solve_us_max", *std::max_element(us.begin(), us.end())},
      {"after_events", settle},
      {"limits", {{"held_periods", limit("=", 0)}, {"back_to_2_after_s", limit("<=", L.settle_s)}}},
      {"ok", held == 0 && settle_ok}};

  return result;
}

// The commanded forces: balanced, inside the cones, within the torques, given.
Json forces_group(const RunView& v) {
  const CriteriaLimits& L = v.L;
  const Columns& log = v.log;
  const std::vector<double>& t = v.t;
  const std::vector<std::string>& status = v.status;
  const std::vector<std::size_t>& after = v.after;
  const std::string& ended_early = v.ended_early;
  Json result;
  // The commanded forces after the grasp, whoever gave them: W F = Q, inside the cones
  // at the object's friction, within the fingers' torques; and the periods a user's
  // method gave nothing.
  if (after.empty()) {
    result = not_reached(ended_early);
  } else {
    const std::vector<double> rf = log.numbers("residual_force"),
                              rm = log.numbers("residual_moment"), ce = log.numbers("cone_excess"),
                              tl = log.numbers("torque_limited");
    double max_rf = 0, max_rm = 0, max_ce = 0;
    long checked = 0, limited = 0, not_given = 0;
    double worst_rf_t = std::nan(""), worst_ce_t = std::nan("");
    for (std::size_t i : after) {
      not_given += status[i] == "not_given";
      if (std::isnan(rf[i])) continue;
      ++checked;
      if (rf[i] > max_rf) {
        max_rf = rf[i];
        worst_rf_t = t[i];
      }
      max_rm = std::max(max_rm, rm[i]);
      if (ce[i] > max_ce) {
        max_ce = ce[i];
        worst_ce_t = t[i];
      }
      limited += tl[i] > 0;
    }
    result = {{"periods_checked", checked},
              {"max_residual_force_N", max_rf},
              {"max_residual_force_t", number_or_null(worst_rf_t)},
              {"max_residual_moment_Nm", max_rm},
              {"max_cone_excess_N", max_ce},
              {"max_cone_excess_t", number_or_null(worst_ce_t)},
              {"periods_torque_limited", limited},
              {"not_given_periods", not_given},
              {"limits",
               {{"max_residual_force_N", limit("<", L.max_residual_force)},
                {"max_residual_moment_Nm", limit("<", L.max_residual_moment)},
                {"max_cone_excess_N", limit("<", L.max_cone_excess)},
                {"periods_torque_limited", limit("=", 0)},
                {"not_given_periods", limit("=", 0)}}},
              {"ok", max_rf < L.max_residual_force && max_rm < L.max_residual_moment &&
                         max_ce < L.max_cone_excess && limited == 0 && not_given == 0}};
  }

  return result;
}

}  // namespace

Json task_criteria(const LogTable& table, const Scenario& sc, const RunFacts& facts) {
  RunView v(table, sc);
  const std::size_t n = v.n;

  Json result;
  result["run"] = {{"status", to_string(facts.status)},
                   {"message", facts.message},
                   {"ok", facts.status == RunStatus::kCompleted}};
  const char* const kGroups[] = {"tracking", "no_slip", "force_tracking", "solver", "forces"};
  auto all_not_reached = [&](const std::string& why) {
    for (const char* g : kGroups) result[g] = not_reached(why);
    result["ok"] = false;
    return result;
  };
  if (n == 0) return all_not_reached("the log has no rows");

  v.t = v.log.numbers("t");
  v.status = v.log.words("solve_status");
  v.by = v.log.words("solver");
  v.phase = v.log.words("phase");
  v.contact.resize(static_cast<std::size_t>(v.fingers));
  for (int k = 0; k < v.fingers; ++k)
    v.contact[static_cast<std::size_t>(k)] =
        v.log.numbers("f" + std::to_string(k + 1) + "_contact");
  v.ev = events(sc, v.t, v.contact);
  for (const TimedEvent& e : v.ev) v.event_times.push_back(e.time);

  for (std::size_t i = 0; i < n; ++i)
    if (!v.status[i].empty()) v.solved.push_back(i);
  if (v.solved.empty()) {
    // Where no fingertip grasped, what touched instead says why.
    std::string why = "the solver never ran (no grasp)";
    for (std::size_t i = 0; i < facts.unplanned_places.size(); ++i)
      why += (i == 0 ? "; contacts no controller plans: " : ", ") +
             facts.unplanned_places[i].first + " in " +
             std::to_string(facts.unplanned_places[i].second) + " periods";
    return all_not_reached(why);
  }
  // The grasp is established once the solver runs and the squeeze ramp is over.
  v.t_grasp = v.t[v.solved.front()] + v.grasp.squeeze_ramp;
  for (std::size_t i = 0; i < n; ++i)
    if (v.t[i] >= v.t_grasp - kTimeTolerance) v.after.push_back(i);
  v.ended_early =
      "the run ended before the grasp was established at " + seconds_text(v.t_grasp) + " s";
  v.obj = v.log.vectors("obj_");
  v.des = v.log.vectors("des_");

  result["tracking"] = tracking_group(v);
  const Json slip_force = slip_and_force_groups(v, facts);
  result["no_slip"] = slip_force["no_slip"];
  result["force_tracking"] = slip_force["force_tracking"];
  result["solver"] = solver_group(v);
  result["forces"] = forces_group(v);

  int regrasps = 0, turns = 0;
  double turned = 0;
  for (const control::TimelineEvent& e : sc.timeline) {
    regrasps += e.event == control::Event::kRegrasp;
    if (e.event == control::Event::kTurn) {
      ++turns;
      turned += e.yaw;
    }
  }
  bool ok = true;
  for (const char* g : {"run", "tracking", "no_slip", "force_tracking", "solver", "forces"})
    ok = ok && result[g]["ok"].get<bool>();
  if (turns > 0 || regrasps > 0)
    result["gait"] = {
        {"turns", turns}, {"regrasps", regrasps}, {"turned_deg", turned * 180 / M_PI}};
  result["ok"] = ok;
  return result;
}

std::string run_criteria_json(const std::filesystem::path& dir) {
  const Json summary = read_summary(dir / "summary.json");
  Scenario sc;
  try {
    sc = load_scenario((dir / "scenario.yaml").string());
  } catch (const LoadError& e) {
    throw OutputError(e.what());
  }
  if (!has_criteria(sc))
    throw OutputError(dir.string() + ": a run of the " +
                      std::string(control::to_string(sc.control.controller)) +
                      " controller has no task criteria");
  RunFacts facts;
  const auto text = [&](const char* key) {
    return summary.contains(key) && summary[key].is_string() ? summary[key].get<std::string>()
                                                             : std::string();
  };
  const std::string status = text("status");
  const auto* known = std::find(kRunStatusNames.begin(), kRunStatusNames.end(), status);
  if (known == kRunStatusNames.end())
    throw OutputError((dir / "summary.json").string() + ": status '" + status +
                      "' is none of completed, diverged, grasp_lost");
  facts.status = static_cast<RunStatus>(known - kRunStatusNames.begin());
  facts.message = text("message");
  if (summary.contains("slip_mm") && summary["slip_mm"].is_object())
    for (const auto& [finger, mm] : summary["slip_mm"].items())
      if (mm.is_number()) facts.slip_m.push_back(1e-3 * mm.get<double>());
  if (summary.contains("unplanned_contact_periods") &&
      summary["unplanned_contact_periods"].is_object()) {
    const Json& u = summary["unplanned_contact_periods"];
    if (u.contains("finger_on_support") && u["finger_on_support"].is_number())
      facts.finger_on_support_periods = u["finger_on_support"].get<long>();
    if (u.contains("finger_on_finger") && u["finger_on_finger"].is_number())
      facts.finger_on_finger_periods = u["finger_on_finger"].get<long>();
    if (u.contains("by_place") && u["by_place"].is_object())
      for (const auto& [place, periods] : u["by_place"].items())
        if (periods.is_number()) facts.unplanned_places.emplace_back(place, periods.get<long>());
  }
  try {
    return task_criteria(read_log(dir), sc, facts).dump(2);
  } catch (const std::invalid_argument& e) {
    throw OutputError((dir / "log.csv").string() + ": " + e.what());
  }
}

}  // namespace handsim::scenario
