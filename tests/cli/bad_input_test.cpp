// The bad-input suite, end to end through the executable: every case is a row of a table
// (a file made from a shipped one by one edit, or a command line), and every row checks
// the exit code, a message that names the file, line, column and key, and that nothing
// was written that a later tool could take for a good run.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "handsim/scenario/csv.h"
#include "scene_fixture.h"

namespace {
namespace fs = std::filesystem;

using handsim::testing::CliRun;
using handsim::testing::fresh_path;
using handsim::testing::handsim;
using handsim::testing::slurp;

// `base` with its first `from` replaced by `to` (the text must be there), or `text` whole.
void replace_all(std::string& s, const std::string& what, const std::string& with) {
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size()))
    s.replace(at, what.size(), with);
}

// A shipped file with its first `from` replaced by `to`, to be written elsewhere: a hand
// file it names is named by its absolute path, so that it still resolves.
std::string edited(const std::string& base, const std::string& from, const std::string& to) {
  std::string s = slurp(std::string(HANDSIM_SOURCE_DIR) + "/" + base);
  replace_all(s, "file: ../config/", std::string("file: ") + HANDSIM_SOURCE_DIR + "/config/");
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << base << " has no '" << from << "'";
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

// The screwing scene with its hand file written into it (hand: and the file's lines
// indented), then `from` replaced by `to`: errors in the hand then have places in the
// scene's file.
std::string edited_hand(const char* from, const char* to) {
  std::string s = handsim::testing::scene_with_hand_inlined("screwing.yaml");
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "'";
  return at == std::string::npos ? s : s.replace(at, std::strlen(from), to);
}

struct FileCase {
  const char* name;
  std::string text;     // the whole file
  const char* message;  // "{file}" stands for its path
};

const char* kScene = "scenes/screwing.yaml";
const char* kGrasp = "scenes/grasps/paper_example1.yaml";

// Where the cases' mesh files go: "{dir}" in a message.
std::string mesh_dir() { return ::testing::TempDir() + std::to_string(getpid()) + "_"; }

// A mesh file with `text`, in mesh_dir(); its path.
std::string mesh_file(const std::string& name, const std::string& text) {
  const std::string path = mesh_dir() + name;
  std::ofstream(path) << text;
  return path;
}

// The cup scene naming `mesh` (relative paths: to /nonexistent, where the scene is not).
std::string cup(const std::string& mesh) {
  const std::string path = mesh[0] == '/' ? mesh : "/nonexistent/" + mesh;
  return edited("scenes/cup.yaml", "mesh: meshes/cup.obj", "mesh: " + path);
}

std::vector<FileCase> scenario_cases() {
  auto e = [](const char* from, const char* to) { return edited(kScene, from, to); };
  return {
      {"empty", "", "{file}:1:1: the document is empty"},
      {"only_comments", "# nothing here\n", "{file}:1:1: the document is empty"},
      {"not_yaml", "name: [screwing\nduration: 3\n", "{file}:2:9: YAML syntax error"},
      {"binary",
       std::string("\x7f"
                   "ELF\x02\x01\x01\x00\x00",
                   9),
       "{file}:1:10: YAML syntax error"},
      {"a_list", "- name\n- duration\n", "{file}:1:1: expected a mapping of keys to values"},
      {"tabs", "name: x\n\tduration: 3\n", "{file}:"},
      {"wrong_type_number", e("mass: 0.1", "mass: heavy"),
       "{file}:15:9: key 'object.mass': expected a number, got 'heavy'"},
      {"wrong_type_list", e("size: [0.03, 0.03, 0.06]", "size: 0.03"),
       "{file}:14:9: key 'object.size': expected a list of 3 numbers"},
      {"wrong_type_map",
       e("physics:\n  time_step: 0.001\n  gravity: 9.81\n  contact_stiffness: 2000     # N/m\n  "
         "contact_damping: 20         # N s/m\n  stepper: step\n",
         "physics: fast\n"),
       "{file}:6:10: key 'physics': expected a mapping"},
      {"wrong_type_bool", e("warm_start: true", "warm_start: sometimes"),
       "{file}:36:17: key 'control.grasp.warm_start': expected true or false"},
      {"wrong_type_integer", e("width: 640", "width: 640.5"),
       "{file}:46:93: key 'render.cameras[1].width': expected an integer"},
      {"not_finite", e("gravity: 9.81", "gravity: .inf"),
       "{file}:8:12: key 'physics.gravity': expected a finite number"},
      {"unknown_key_top", e("duration: 3.0", "duration: 3.0\nwind: 3"),
       "{file}:6:1: key 'wind': unknown key"},
      {"unknown_key_nested", e("  friction: 1.0\nhand:", "  friction: 1.0\n  colour: red\nhand:"),
       "{file}:18:3: key 'object.colour': unknown key"},
      {"unknown_key_in_list",
       e("target: [0, 0, 0.075], fov_deg: 32", "target: [0, 0, 0.075], fov: 32"),
       "{file}:46:73: key 'render.cameras[1].fov': unknown key"},
      {"duplicate_key", e("  mass: 0.1\n", "  mass: 0.1\n  mass: 0.2\n"),
       "{file}:16:3: key 'object.mass': duplicate key"},
      {"missing_name", e("name: screwing\n", ""), "{file}:4:1: missing required key 'name'"},
      {"missing_nested", e("  mass: 0.1\n", ""),
       "{file}:14:3: key 'object': missing required key 'mass'"},
      {"negative_mass", e("mass: 0.1", "mass: -0.1"),
       "{file}:15:9: key 'object.mass': must be in [1e-05, 1000] kg, got -0.1"},
      {"negative_link_mass", edited_hand("radius: 0.006, mass: 0.02", "radius: 0.006, mass: -0.02"),
       "{file}:26:66: key 'hand.finger.links[2].mass': must be in [1e-05, 1000] kg"},
      {"negative_size", e("size: [0.03, 0.03, 0.06]", "size: [0.03, -0.03, 0.06]"),
       "{file}:14:9: key 'object.size': every component must be in [0.0001, 10] m"},
      {"negative_radius",
       edited_hand("tip: {position: [0.1, 0, 0], radius: 0.008",
                   "tip: {position: [0.1, 0, 0], radius: -0.008"),
       "{file}:28:42: key 'hand.finger.tip.radius': must be in [0.0001, 10] m"},
      {"negative_time_step", e("time_step: 0.001", "time_step: -0.001"),
       "{file}:7:14: key 'physics.time_step': must be in [1e-06, 0.1] s"},
      {"zero_duration", e("duration: 3.0", "duration: 0"),
       "{file}:5:11: key 'duration': must be positive"},
      {"period_not_multiple", e("period: 0.01", "period: 0.0105"),
       "{file}:20:11: key 'control.period': must be a whole number of physics steps"},
      {"period_below_step", e("period: 0.01", "period: 0.0005"),
       "{file}:20:11: key 'control.period'"},
      {"events_out_of_order",
       e("  - {time: 1.5, event: break, finger: 1}", "  - {time: 0.7, event: break, finger: 1}"),
       "{file}:41:12: key 'timeline[3].time': events must be in time order"},
      {"event_after_end",
       e("  - {time: 1.5, event: break, finger: 1}", "  - {time: 3.5, event: break, finger: 1}"),
       "{file}:41:12: key 'timeline[3].time': must be in [0, 3]"},
      {"event_before_start", e("  - {time: 0.5, event: grasp}", "  - {time: -0.5, event: grasp}"),
       "{file}:39:12: key 'timeline[1].time': must be in [0, 3]"},
      {"finger_out_of_range", e("event: break, finger: 1}", "event: break, finger: 5}"),
       "{file}:41:39: key 'timeline[3].finger': no finger 5 (the hand has 4)"},
      {"finger_zero", e("event: break, finger: 1}", "event: break, finger: 0}"),
       "{file}:41:39: key 'timeline[3].finger': no finger 0 (the hand has 4)"},
      {"finger_missing", e("event: break, finger: 1}", "event: break}"),
       "{file}:41:5: key 'timeline[3]': missing required key 'finger'"},
      {"unknown_event", e("event: break,", "event: snap,"),
       "{file}:41:24: key 'timeline[3].event': expected one of"},
      {"unreachable_tip",
       edited_hand("initial_tip: [0.05, 0, 0.06]", "initial_tip: [0.5, 0, 0.06]"),
       "{file}:33:67: key 'hand.fingers[1].initial_tip': the fingertip cannot reach this point"},
      // Objects: a key of another shape, an impossible inertia, meshes that are missing,
      // do not parse or are not convex.
      {"shape_key",
       e("  size: [0.03, 0.03, 0.06]\n", "  shape: cylinder\n  size: [0.03, 0.03, 0.06]\n"),
       "{file}:15:9: key 'object.size': 'size' belongs to a box object, not to a cylinder"},
      {"negative_inertia", e("  mass: 0.1\n", "  mass: 0.1\n  inertia: [1e-5, -1e-5, 1e-5]\n"),
       "{file}:16:12: key 'object.inertia': not positive definite"},
      {"mesh_missing", cup("meshes/missing.obj"),
       "{file}:16:9: key 'object.mesh': /nonexistent/meshes/missing.obj: no such file"},
      {"mesh_not_parsed", cup(mesh_file("unparsed.obj", "v 0 0 0\nv 1 0\n")),
       "{file}:16:9: key 'object.mesh': {dir}unparsed.obj: line 2: expected 'v x y z'"},
      {"mesh_not_convex",
       cup(mesh_file("dented.obj",
                     "v 0 0 0\nv 0.02 0 0\nv 0.02 0.02 0\nv 0 0.02 0\nv 0 0 0.02\nv 0.02 0 0.02\n"
                     "v 0.01 0.01 0.01\nv 0 0.02 0.02\nf 4 3 2 1\nf 5 6 7 8\nf 1 2 6 5\n"
                     "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")),
       "{file}:16:9: key 'object.mesh': {dir}dented.obj: not convex: vertex"},
      {"mesh_open",  // a cube without its top
       cup(mesh_file("open.obj",
                     "v 0 0 0\nv 0.02 0 0\nv 0.02 0.02 0\nv 0 0.02 0\nv 0 0 0.02\nv 0.02 0 0.02\n"
                     "v 0.02 0.02 0.02\nv 0 0.02 0.02\nf 4 3 2 1\nf 1 2 6 5\n"
                     "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")),
       "{file}:16:9: key 'object.mesh': {dir}open.obj: triangle"},
      {"bad_stepper", e("stepper: step", "stepper: euler"),
       "{file}:11:12: key 'physics.stepper': expected one of step, quickstep"},
      // Finite values outside the physical ranges, which would make ODE abort.
      {"tiny_mass", e("mass: 0.1", "mass: 1e-9"),
       "{file}:15:9: key 'object.mass': must be in [1e-05, 1000] kg, got 1e-9"},
      {"huge_mass", e("mass: 0.1", "mass: 1e300"),
       "{file}:15:9: key 'object.mass': must be in [1e-05, 1000] kg, got 1e300"},
      {"tiny_size", e("size: [0.03, 0.03, 0.06]", "size: [1e-300, 0.03, 0.06]"),
       "{file}:14:9: key 'object.size': every component must be in [0.0001, 10] m"},
      {"huge_size", e("size: [0.03, 0.03, 0.06]", "size: [1e300, 0.03, 0.06]"),
       "{file}:14:9: key 'object.size': every component must be in [0.0001, 10] m"},
      {"tiny_link_radius", edited_hand("radius: 0.006, mass: 0.015", "radius: 1e-300, mass: 0.015"),
       "{file}:27:57: key 'hand.finger.links[3].radius': must be in [0.0001, 10] m, got 1e-300"},
      {"far_object", e("position: [0, 0, 0.047]", "position: [0, 0, 1e200]"),
       "{file}:16:13: key 'object.position': every coordinate must be within +-100 m"},
      // Durations, periods and events, validated after the defaults.
      {"duration_huge", e("duration: 3.0", "duration: 1e20"),
       "{file}:5:11: key 'duration': at most 10000000 physics steps (10000 s at time_step 0.001 "
       "s)"},
      {"duration_1e300", e("duration: 3.0", "duration: 1e300"),
       "{file}:5:11: key 'duration': at most 10000000 physics steps"},
      {"duration_not_whole", e("duration: 3.0", "duration: 3.015"),
       "{file}:5:11: key 'duration': must be a whole number of control periods (0.01 s)"},
      {"duration_under_half_period", e("duration: 3.0", "duration: 0.004"),
       "{file}:5:11: key 'duration': must be a whole number of control periods (0.01 s)"},
      {"event_at_end",
       e("  - {time: 1.5, event: break, finger: 1}", "  - {time: 3.0, event: break, finger: 1}"),
       "{file}:41:12: key 'timeline[3].time': never fires: events fire at the start of a control "
       "period, the last at t = 2.99 s"},
      {"default_period_odd_step",
       [] {
         std::string t = edited(kScene, "  period: 0.01\n", "");
         return t.replace(t.find("time_step: 0.001"), 16, "time_step: 0.003");
       }(),
       "{file}:7:14: key 'physics.time_step': control.period 0.01 s must be a whole number of "
       "physics steps (time_step 0.003 s); set control.period too"},
      // YAML: one document, YAML 1.2 core scalars, messages a user can act on.
      {"second_document",
       edited(kScene, "name: screwing\n", "name: screwing\n") + "---\nname: other\n",
       "{file}:48:1: a second YAML document (after '---'): a file holds one"},
      {"second_document_bad",
       edited(kScene, "name: screwing\n", "name: screwing\n") + "---\nname: [other\n",
       "YAML syntax error"},
      {"yaml_1_1_bool", e("warm_start: true", "warm_start: yes"),
       "{file}:36:17: key 'control.grasp.warm_start': expected true or false, got 'yes'"},
      {"quoted_number", e("mass: 0.1", "mass: \"0.1\""),
       "{file}:15:9: key 'object.mass': expected a number, got the string '0.1'"},
      // run_fuzz found it: yaml-cpp's LoadAll returns documents for ever on this stream.
      {"endless_documents",
       slurp(std::string(HANDSIM_SOURCE_DIR) +
             "/tests/fuzz/corpus/scenario/regression-yaml-cpp-loadall-loop"),
       "{file}:4:5: a second YAML document (after '---'): a file holds one"},
      {"deep_nesting", "name: " + std::string(600, '[') + std::string(600, ']') + "\n",
       "YAML nesting deeper than"},
      {"long_value", edited(kScene, "mass: 0.1", "mass: " + std::string(100000, '7') + "x"),
       "key 'object.mass': expected a number, got "
       "'777777777777777777777777777777777777777777777777777777777777... (100001 characters)'"},
      {"cr_only_error",
       [] {
         std::string t = edited(kScene, "mass: 0.1", "mass: heavy");
         std::replace(t.begin(), t.end(), '\n', '\r');
         return t;
       }(),
       "{file}:15:9: key 'object.mass': expected a number, got 'heavy'"},
  };
}

std::vector<FileCase> grasp_cases() {
  auto e = [](const char* from, const char* to) { return edited(kGrasp, from, to); };
  return {
      {"empty", "", "{file}:1:1: the document is empty"},
      {"not_yaml", "model: [point\n", "{file}:2:1: YAML syntax error"},
      {"a_list", "- 1\n- 2\n", "{file}:1:1: expected a mapping"},
      {"wrong_type", e("mass: 1.0", "mass: heavy"),
       "{file}:6:7: key 'mass': expected a number, got 'heavy'"},
      {"unknown_key", e("mass: 1.0", "mas: 1.0"), "{file}:6:1: key 'mas': unknown key"},
      {"missing_mass", e("mass: 1.0                      # kg\n", ""),
       "{file}:5:1: missing required key 'mass'"},
      {"negative_mass", e("mass: 1.0", "mass: -1.0"), "{file}:6:7: key 'mass': must be positive"},
      {"nan", e("mass: 1.0", "mass: .nan"), "{file}:6:7: key 'mass': expected a finite number"},
      {"zero_normal", e("normal: [-1, 0, 0]", "normal: [0, 0, 0]"),
       "{file}:12:38: key 'contacts[3].normal': normal must not be zero"},
      {"negative_friction", e("friction: 0.6", "friction: -0.6"),
       "{file}:8:11: key 'friction': must be positive"},
      {"bad_alpha", e("alpha: 0.9", "alpha: 1.5"),
       "{file}:14:17: key 'solver.alpha': must be in (0, 1)"},
  };
}

std::string case_file(const std::string& suite, const FileCase& c) {
  const fs::path f = fresh_path(suite + "_" + c.name + ".yaml");
  std::ofstream(f, std::ios::binary) << c.text;
  return f.string();
}

std::string expected(const FileCase& c, const std::string& file) {
  std::string m = c.message;
  replace_all(m, "{file}", file);
  replace_all(m, "{dir}", mesh_dir());
  return m;
}

TEST(BadInput, ScenarioFilesExitTwoNamePositionAndKeyAndWriteNothing) {
  for (const FileCase& c : scenario_cases()) {
    SCOPED_TRACE(c.name);
    const std::string file = case_file("scene", c);
    const fs::path out = fresh_path(std::string("scene_out_") + c.name);
    const CliRun r = handsim("run '" + file + "' --quiet --out '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(expected(c, file)), std::string::npos)
        << "got: " << r.err << "expected: " << expected(c, file);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line, no trace: " << r.err;
    EXPECT_LT(r.err.size(), 400u) << "a message a user can read";
    EXPECT_FALSE(fs::exists(out)) << "a rejected scenario created its output directory";
  }
}

TEST(BadInput, GraspFilesExitTwoForSolveAndMarginAndPrintNoResult) {
  for (const FileCase& c : grasp_cases()) {
    SCOPED_TRACE(c.name);
    const std::string file = case_file("grasp", c);
    for (const char* cmd : {"solve", "solve --method exact --json", "margin --json"}) {
      SCOPED_TRACE(cmd);
      const std::string verb = std::string(cmd).substr(0, std::string(cmd).find(' '));
      const std::string rest =
          std::string(cmd).size() > verb.size() ? std::string(cmd).substr(verb.size()) : "";
      const CliRun r = handsim(verb + " '" + file + "'" + rest);
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_NE(r.err.find(expected(c, file)), std::string::npos)
          << "got: " << r.err << "expected: " << expected(c, file);
      EXPECT_TRUE(r.out.empty()) << "a rejected file printed a result: " << r.out;
    }
  }
}

struct CommandCase {
  const char* name;
  const char* args;
  int exit_code;
  const char* message;
};

TEST(BadInput, CommandLinesExitTwoWithTheOptionNamed) {
  const std::vector<CommandCase> cases = {
      {"set_bad_value", "run scenes/screwing.yaml --set object.mass=heavy", 2,
       "--set object.mass: key 'object.mass': expected a number, got 'heavy'"},
      {"set_negative", "run scenes/screwing.yaml --set object.mass=-1", 2,
       "--set object.mass: key 'object.mass': must be in [1e-05, 1000] kg"},
      {"set_unknown_key", "run scenes/screwing.yaml --set object.colour=red", 2,
       "--set object.colour: key 'object.colour': unknown key"},
      {"set_no_value", "run scenes/screwing.yaml --set object.mass", 2,
       "--set object.mass: expected KEY=VALUE"},
      {"set_period", "run scenes/screwing.yaml --set control.period=0.0015", 2,
       "--set control.period: key 'control.period': must be a whole number of physics steps"},
      {"set_event_late", "run scenes/screwing.yaml --set timeline[3].time=9", 2,
       "--set timeline[3].time: key 'timeline[3].time': must be in [0, 3]"},
      {"set_finger", "run scenes/screwing.yaml --set timeline[3].finger=7", 2,
       "key 'timeline[3].finger': no finger 7 (the hand has 4)"},
      {"missing_file", "run /nonexistent/scene.yaml", 2,
       "/nonexistent/scene.yaml: cannot open file"},
      {"directory_as_file", "run scenes", 2, "scenes: cannot open file: it is a directory"},
      {"no_file", "run", 2, "handsim run: missing argument"},
      {"unknown_option", "run scenes/screwing.yaml --frobnicate", 2, "unknown option --frobnicate"},
      {"unknown_command", "transmogrify", 2, "unknown command 'transmogrify'"},
      {"solve_bad_alpha", "solve scenes/grasps/paper_example1.yaml --alpha 1.5", 2,
       "alpha must be in (0, 1)"},
      {"solve_bad_method", "solve scenes/grasps/paper_example1.yaml --method best", 2, "--method"},
      {"compare_directory", "compare scenes scenes", 2,
       "scenes: cannot open file: it is a directory"},
      {"compare_missing", "compare /nonexistent/a.csv /nonexistent/b.csv", 2,
       "/nonexistent/a.csv: cannot open file: No such file or directory"},
      // A device's size is 0: the bytes read are counted instead.
      {"compare_device", "compare /dev/zero /dev/zero", 2, "/dev/zero: more than 268435456 bytes"},
      {"run_device", "run /dev/zero", 2, "/dev/zero: more than 1048576 bytes"},
      // --set indices: whole numbers from 1, one per name.
      {"set_index_zero", "run scenes/screwing.yaml --set timeline[0].time=1", 2,
       "--set timeline[0].time: malformed index '[0]': one [N] per name, list items count from 1"},
      {"set_index_negative", "run scenes/screwing.yaml --set timeline[-1].time=1", 2,
       "malformed index '[-1]'"},
      {"set_index_trailing", "run scenes/screwing.yaml --set timeline[1x].time=1", 2,
       "malformed index '[1x]'"},
      {"set_index_twice", "run scenes/screwing.yaml --set 'timeline[1][2].time=1'", 2,
       "malformed index '[1][2]'"},
      // Steps bounded, and steps times the solver's iterations too.
      {"set_sweeps",
       "run scenes/box_on_table.yaml --set physics.time_step=1e-5 --set control.period=0.01 "
       "--set physics.quickstep_iterations=10000",
       2,
       "--set physics.quickstep_iterations: key 'physics.quickstep_iterations': at most 2e+08 "
       "physics steps x QuickStep iterations, here 100000 x 10000"},
      {"set_odd_step_default_period",
       "run scenes/box_on_table.yaml --set control.period=0.01 --set physics.time_step=0.003", 2,
       "must be a whole number of physics steps (time_step 0.003 s)"},
  };
  for (const CommandCase& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path out = fresh_path(std::string("cmd_out_") + c.name);
    const std::string args =
        std::string(c.args) +
        (std::string(c.args).rfind("run ", 0) == 0 ? " --quiet --out '" + out.string() + "'" : "");
    const CliRun r = handsim(args);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos)
        << "got: " << r.err << "expected: " << c.message;
    EXPECT_FALSE(fs::exists(out));
  }
}

// Output directories a run must not use: it says so, exits 2, and touches nothing there.
TEST(BadInput, UnusableOutputDirectories) {
  CliRun r = handsim("run scenes/box_on_table.yaml --quiet --no-render --out /proc/forbidden");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/proc/forbidden"), std::string::npos) << r.err;

  const fs::path file = fresh_path("a_file");
  std::ofstream(file) << "not a directory\n";
  r = handsim("run scenes/box_on_table.yaml --quiet --no-render --out '" + file.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file.string()), "not a directory\n");

  if (geteuid() != 0) {  // root writes anywhere
    const fs::path ro = fresh_path("read_only");
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    r = handsim("run scenes/box_on_table.yaml --quiet --no-render --out '" + (ro / "run").string() +
                "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find((ro / "run").string()), std::string::npos) << r.err;
    fs::permissions(ro, fs::perms::owner_all);
  }

  // A directory that holds a run: refused without --force, and the run there is intact.
  const fs::path held = fresh_path("held");
  ASSERT_EQ(
      handsim("run scenes/box_on_table.yaml --quiet --no-render --out '" + held.string() + "'")
          .exit_code,
      0);
  const std::string log = slurp((held / "log.csv").string()),
                    summary = slurp((held / "summary.json").string());
  r = handsim("run scenes/finger_press.yaml --quiet --no-render --out '" + held.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("holds a previous run (use --force"), std::string::npos) << r.err;
  EXPECT_EQ(slurp((held / "log.csv").string()), log);
  EXPECT_EQ(slurp((held / "summary.json").string()), summary);
  // A directory that holds other files: safe_outputs_test.cpp.
}

// Every physical value at the ends of its accepted range, alone and in the harshest
// combinations, reaches ODE and ends as completed, diverged, or a controller that cannot
// work there: never an ODE assertion (exit 134) or another signal.
TEST(BadInput, PhysicalExtremesEndInAStatusNeverAnAbort) {
  const std::vector<std::string> cases = {
      "object.mass=1e-5",
      "object.mass=1e3",
      "object.size=[1e-4,1e-4,1e-4]",
      "object.size=[10,10,10]",
      "object.friction=100",
      "support.size=[1e-4,1e-4,1e-4]",
      "support.friction=100",
      "hand.finger.links[2].radius=1e-4",
      "hand.finger.links[2].radius=10",
      "hand.finger.links[3].mass=1e-5",
      "hand.finger.links[3].mass=1e3",
      "hand.finger.tip.radius=1e-4",
      "hand.finger.tip.radius=10",
      "hand.finger.tip.mass=1e-5",
      "hand.finger.tip.mass=1e3",
      "hand.finger.joints[2].torque_limit=1e4",
      "physics.gravity=1000",
      "physics.gravity=-1000",
      "physics.contact_stiffness=1e9",
      "physics.contact_damping=1e9",
      "physics.contact_damping=0",
      "physics.max_correcting_velocity=1e4",
      "physics.max_speed=1e4",
      "physics.surface_layer=0.01",
      "physics.time_step=1e-6 --set control.period=1e-5 --set duration=0.001 --set timeline=[]",
      "physics.time_step=0.1 --set control.period=0.1",
      "object.mass=1e-5 --set physics.contact_stiffness=1e9 --set physics.max_speed=1e4 --set "
      "physics.max_correcting_velocity=1e4",
      "object.mass=1e3 --set physics.gravity=1000 --set hand.finger.joints[1].torque_limit=1e4 "
      "--set physics.max_speed=1e4",
      "physics.time_step=0.1 --set control.period=0.1 --set object.mass=1e-5 --set "
      "physics.contact_stiffness=1e9 --set physics.max_speed=1e4",
      "hand.finger.tip.mass=1e-5 --set hand.finger.links[1].mass=1e-5 --set "
      "hand.finger.links[2].mass=1e-5 --set hand.finger.links[3].mass=1e-5 --set "
      "physics.contact_stiffness=1e9 --set physics.max_speed=1e4",
      "physics.stepper=quickstep --set object.mass=1e-5 --set physics.contact_stiffness=1e9 --set "
      "physics.max_speed=1e4",
  };
  for (const std::string& c : cases) {
    SCOPED_TRACE(c);
    const fs::path out = fresh_path("extreme");
    // 1 s: the grasp at 0.5 s puts the fingers on the box, the lift at 0.8 s moves it.
    std::string sets = " --set duration=1 --set render.snapshots=[] --set " +
                       handsim::testing::shell_quoted(
                           "timeline=[{time: 0.5, event: grasp}, {time: 0.8, event: lift}]");
    for (std::size_t at = 0, next; at != std::string::npos; at = next) {
      next = c.find(" --set ", at);
      sets += " --set " + handsim::testing::shell_quoted(
                              c.substr(at, next == std::string::npos ? next : next - at));
      if (next != std::string::npos) next += 7;
    }
    const CliRun r = handsim("run scenes/screwing.yaml --quiet --no-render" + sets + " --out '" +
                             out.string() + "'");
    // 3: a 1000 kg box sinks into the support out of the fingers' reach, a lost grasp.
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2 || r.exit_code == 3 || r.exit_code == 4)
        << r.exit_code << ": " << r.err;
    // 2: a finger that cannot reach the box, one that starts inside it (a 10 m box, a
    // 10 m link), or links that would lie inside it at the grasp (a fingertip shrunk
    // inside its link).
    if (r.exit_code == 2)
      EXPECT_TRUE(r.err.find("cannot reach") != std::string::npos ||
                  r.err.find("inside the object") != std::string::npos ||
                  r.err.find("cannot keep their links off the object") != std::string::npos)
          << r.err;
    if (r.exit_code == 3) EXPECT_NE(r.err.find("grasp lost at t ="), std::string::npos) << r.err;
  }
}

// A run that diverges (here an object loop 1000 times too stiff) stops with exit 4, a
// message, a complete log up to that point and a summary that says so.
TEST(BadInput, ADivergingRunLeavesACompleteLogAndItsStatus) {
  const fs::path dir = fresh_path("diverged");
  const CliRun r =
      handsim("run scenes/screwing.yaml --quiet --no-render --set control.grasp.kp=1e6 --out '" +
              dir.string() + "'");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("diverged at t ="), std::string::npos) << r.err;
  // Which body, in words: "the object: speed" or "link 3 of finger 2: speed".
  const bool names_body = r.err.find("s: the object: speed") != std::string::npos ||
                          (r.err.find(" of finger ") != std::string::npos &&
                           r.err.find("s: link ") != std::string::npos);
  EXPECT_TRUE(names_body) << r.err;
  ASSERT_TRUE(fs::exists(dir / "log.csv"));
  EXPECT_FALSE(fs::exists(dir / "log.csv.partial"));
  // The project's reader: it also throws on a row whose length differs from the header's.
  const handsim::scenario::CsvTable log = handsim::scenario::read_csv((dir / "log.csv").string());
  const auto& header = log.columns;
  const auto& rows = log.rows;
  ASSERT_GT(header.size(), 10u);
  const std::string text = slurp((dir / "log.csv").string());
  EXPECT_EQ(text.back(), '\n') << "the last row is cut";
  ASSERT_FALSE(rows.empty());
  double last_t = -1;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), header.size());
    for (std::size_t k = 0; k < row.size(); ++k) {
      // Text columns, and blank cells (a finger's desired force out of contact).
      if (header[k] == "phase" || header[k] == "solve_status" || header[k] == "solver" ||
          row[k].empty())
        continue;
      std::size_t used = 0;
      std::stod(row[k], &used);
      ASSERT_EQ(used, row[k].size()) << header[k] << " = " << row[k];
    }
    const double t = std::stod(row[0]);
    EXPECT_GT(t, last_t);
    last_t = t;
  }
  EXPECT_LT(last_t, 3.0);
  const auto summary = nlohmann::json::parse(slurp((dir / "summary.json").string()));
  EXPECT_EQ(summary["status"], "diverged");
  EXPECT_NE(summary["message"].get<std::string>().find("diverged"), std::string::npos);
  EXPECT_NEAR(summary["simulated_s"].get<double>(), last_t, 0.011);
}

}  // namespace
