#include "handsim/scenario/scene_file.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "handsim/scenario/load_error.h"
#include "scene_fixture.h"

namespace handsim::scenario {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string write_scene(const std::string& s) {
  const std::string path = ::testing::TempDir() + std::to_string(getpid()) + "_scene.yaml";
  std::ofstream(path) << s;
  return path;
}

// The shipped box_on_table scene, its hand written in, as text.
std::string inlined_scene() { return testing::scene_with_hand_inlined("box_on_table.yaml"); }

// That scene with its first `from` replaced by `to`, as a file.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = inlined_scene();
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  return write_scene(s);
}

// The scene with `text` appended at its end (a new top-level key).
std::string appended(const std::string& text) { return write_scene(inlined_scene() + text); }

void expect_error(const std::string& path, const std::vector<std::string>& overrides,
                  const std::string& expected) {
  try {
    load_scenario(path, overrides);
    ADD_FAILURE() << "no error, expected: " << expected;
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
        << "got: " << e.what() << "\nexpected: " << expected;
  }
}

TEST(SceneFile, ShippedScenesLoadWithTheTaskGeometry) {
  const Scenario s = testing::load_scene("box_on_table.yaml");
  EXPECT_EQ(s.name, "box_on_table");
  EXPECT_EQ(s.world.object.size, Eigen::Vector3d(0.03, 0.03, 0.06));
  EXPECT_DOUBLE_EQ(s.world.object.mass, 0.1);
  EXPECT_DOUBLE_EQ(s.world.object.position_W.z(), 0.047);
  // Bottom of the box on top of the support.
  EXPECT_NEAR(s.world.support.position_W.z() + 0.5 * s.world.support.size.z(),
              s.world.object.position_W.z() - 0.5 * s.world.object.size.z(), 1e-12);
  ASSERT_EQ(s.world.fingers.size(), 4u);
  EXPECT_DOUBLE_EQ(s.control.period, 0.01);
  EXPECT_EQ(s.output_dir, "runs/box_on_table");
  const Scenario p = testing::load_scene("finger_press.yaml");
  ASSERT_EQ(p.timeline.size(), 1u);
  EXPECT_EQ(p.timeline[0].finger, 0);
}

TEST(SceneFile, InitialTipIsReachedByInverseKinematics) {
  const Scenario s = testing::load_scene("finger_press.yaml");
  const auto& f = s.world.fingers[0];
  EXPECT_LT((model::FingerKinematics(f).tip_W(f.initial_joints) - Eigen::Vector3d(0.024, 0, 0.035))
                .norm(),
            1e-6);
}

TEST(SceneFile, OverridesChangeValuesAndNameThemselvesInErrors) {
  const Scenario s = testing::load_scene(
      "box_on_table.yaml",
      {"object.mass=0.2", "hand.fingers[2].base=[0, 0.091, 0.1]", "physics.stepper=quickstep"});
  EXPECT_DOUBLE_EQ(s.world.object.mass, 0.2);
  EXPECT_DOUBLE_EQ(s.world.fingers[1].base_W.y(), 0.091);
  EXPECT_EQ(s.world.physics.stepper, model::Stepper::kQuickStep);
  const std::string path = testing::scene_path("box_on_table.yaml");
  expect_error(path, {"object.mass=-1"},
               "--set object.mass: key 'object.mass': must be in [1e-05, 1000] kg, got -1");
  expect_error(path, {"object.colour=red"},
               "--set object.colour: key 'object.colour': unknown key");
  expect_error(path, {"hand.fingers[9].yaw_deg=1"},
               "--set hand.fingers[9].yaw_deg: 'hand.fingers' has no item 9");
  expect_error(path, {"object.mass"}, "expected KEY=VALUE");
  expect_error(path, {"duration.x=1"}, "'duration' is not a mapping");
  expect_error(path, {"render.cameras=[{name: a, width: 0}]"},
               "--set render.cameras: key 'render.cameras[1].width': must be in [1, 4096]");
  expect_error(path, {"render.cameras=[{name: a, fov_deg: 180}]"},
               "key 'render.cameras[1].fov_deg': must be in (0, 180)");
  expect_error(path, {"render.cameras=[{name: a, target: [0.2, -0.24, 0.17]}]"},
               "key 'render.cameras[1]': target must differ from position");
  expect_error(path, {"render.cameras=[{name: a, fov_deg: .nan}]"},
               "key 'render.cameras[1].fov_deg': expected a finite number");
  expect_error(path, {"render.cameras=[{name: a}, {name: a}]"}, "two cameras named 'a'");
  expect_error(path, {"render.cameras=[]"}, "key 'render.cameras': 0 cameras; at least 1");
  expect_error(path, {"render.snapshots=[0, 0.1, 0.2, 0.3, 0.4]"},
               "key 'render.snapshots': 5 snapshots; at most 4 (one per panel)");
  expect_error(path, {"hand.fingers=[]"}, "key 'hand.fingers': 0 fingers; at least 1");
}

// The resolved scenario holds every value: loading it gives the same scenario.
TEST(SceneFile, ResolvedScenarioLoadsBackToTheSameValues) {
  for (const char* name :
       {"box_on_table.yaml", "finger_press.yaml", "screwing.yaml", "cylinder.yaml", "capsule.yaml",
        "cup.yaml", "gripper_cylinder.yaml", "allegro_cup.yaml"}) {
    const Scenario a = testing::load_scene(name, {"physics.max_speed=40"});
    const std::string path = write_scene(resolved_yaml(a));
    const Scenario b = load_scenario(path);
    EXPECT_EQ(resolved_yaml(b), resolved_yaml(a)) << name;
    EXPECT_DOUBLE_EQ(b.world.physics.max_speed, 40);
    EXPECT_EQ(b.world.fingers[0].knuckle, a.world.fingers[0].knuckle);
    EXPECT_DOUBLE_EQ(b.world.physics.surface_layer, a.world.physics.surface_layer);  // a default
    ASSERT_EQ(b.world.fingers.size(), a.world.fingers.size());
    for (std::size_t f = 0; f < a.world.fingers.size(); ++f)
      EXPECT_LT((b.world.fingers[f].initial_joints - a.world.fingers[f].initial_joints).norm(),
                1e-14);
    EXPECT_EQ(b.timeline.size(), a.timeline.size());
    EXPECT_EQ(b.world.object.mesh.vertices, a.world.object.mesh.vertices) << name;
    EXPECT_EQ(b.world.object.mesh.triangles, a.world.object.mesh.triangles) << name;
  }
}

// The shipped objects: their dimensions, and the cup's mesh read from its OBJ file beside
// the scene, with the centre of mass of its solid.
TEST(SceneFile, ObjectShapesAndAMeshFile) {
  const Scenario cyl = testing::load_scene("cylinder.yaml");
  EXPECT_EQ(cyl.world.object.shape, model::ShapeKind::kCylinder);
  EXPECT_EQ(cyl.world.object.radius, 0.015);
  EXPECT_EQ(cyl.world.object.length, 0.06);
  EXPECT_EQ(testing::load_scene("capsule.yaml").world.object.shape, model::ShapeKind::kCapsule);
  const Scenario cup = testing::load_scene("cup.yaml");
  const model::ObjectModel& o = cup.world.object;
  ASSERT_EQ(o.shape, model::ShapeKind::kMesh);
  EXPECT_EQ(o.mesh.vertices.size(), 16u);
  EXPECT_EQ(o.mesh.triangles.size(), 28u);  // 8 side quads and two octagons, as fans
  // A frustum of face areas A0 below and A1 above, height h: its centroid is
  // h (A0 + 2 sqrt(A0 A1) + 3 A1) / (4 (A0 + sqrt(A0 A1) + A1)) above its base, and the
  // areas go as the square of the faces' distance to the axis (1.4 and 1.8 cm).
  const double a0 = 0.014 * 0.014, a1 = 0.018 * 0.018, g = std::sqrt(a0 * a1), h = 0.06;
  const model::MeshProperties p = model::mesh_properties(o.mesh);
  EXPECT_NEAR(p.centroid.z(), h * (a0 + 2 * g + 3 * a1) / (4 * (a0 + g + a1)), 1e-8);
  EXPECT_NEAR(p.volume, 8 * std::tan(M_PI / 8) * h / 3 * (a0 + g + a1), 1e-12);
  // The scene puts that centre where the cup's bottom rests on the support's top.
  const double top = cup.world.support.position_W.z() + 0.5 * cup.world.support.size.z();
  EXPECT_NEAR(o.position_W.z() - p.centroid.z(), top, 2e-5);
}

TEST(SceneFile, ShapeKeysAndMeshesAreChecked) {
  const std::string box = "  size: [0.03, 0.03, 0.06]\n";
  expect_error(edited(box, "  shape: cylinder\n" + box), {},
               "key 'object.size': 'size' belongs to a box object, not to a cylinder");
  expect_error(edited(box, "  shape: sphere\n"), {}, "key 'object': a sphere needs 'radius'");
  expect_error(edited(box, "  shape: capsule\n  radius: 0.01\n"), {},
               "key 'object': a capsule needs 'length'");
  expect_error(
      edited(box, box + "  radius: 0.01\n"), {},
      "key 'object.radius': 'radius' belongs to a cylinder, sphere, capsule object, not to a box");
  expect_error(edited(box, "  shape: mesh\n"), {},
               "a mesh needs either 'mesh' (a file) or 'vertices' and 'triangles'");
  expect_error(edited(box, "  shape: mesh\n  mesh: nothing_here.obj\n"), {},
               "nothing_here.obj: no such file");
  // A cube with one corner pushed in, beside the scene.
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "dented.obj")
      << "v 0 0 0\nv 0.02 0 0\nv 0.02 0.02 0\nv 0 0.02 0\nv 0 0 0.02\nv 0.02 0 0.02\n"
         "v 0.01 0.01 0.01\nv 0 0.02 0.02\n"
         "f 4 3 2 1\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  expect_error(edited(box, "  shape: mesh\n  mesh: dented.obj\n"), {},
               "key 'object.mesh': " + dir + "dented.obj: not convex: vertex");
  expect_error(edited(box, "  shape: cube\n  mesh: dented.obj\n"), {},
               "key 'object.shape': expected one of");
  expect_error(edited(box, "  shape: mesh\n  vertices: [[0, 0, 0]]\n"), {},
               "key 'object.vertices': 1 vertices; at least 4");
  expect_error(
      edited(box, "  shape: mesh\n  vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"), {},
      "key 'object.vertices': a mesh needs both 'vertices' and 'triangles'");
  expect_error(edited(box, box + "  inertia: [1e-5, -1e-5, 1e-5]\n"), {},
               "key 'object.inertia': not positive definite");
  expect_error(edited(box, box + "  inertia: [1e-5, 1e-5]\n"), {},
               "key 'object.inertia': expected 3 numbers (the diagonal) or 6");
  // A given inertia, with products of inertia, is the world's and the controller's.
  const Scenario s =
      load_scenario(edited(box, box + "  inertia: [2e-5, 3e-5, 4e-5, 1e-6, 0, -2e-6]\n"));
  ASSERT_TRUE(s.world.object.inertia);
  EXPECT_EQ((*s.world.object.inertia)(1, 2), -2e-6);
  EXPECT_EQ(s.control.model.inertia, *s.world.object.inertia);
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
}

// Variants of a scene run with --set do not share the scene's default directory.
TEST(SceneFile, EachSetOfOverridesHasItsOwnDefaultDirectory) {
  const std::string path = testing::scene_path("box_on_table.yaml");
  const std::string plain = load_scenario(path).output_dir;
  const std::string a = load_scenario(path, {"object.mass=0.2"}).output_dir;
  const std::string b = load_scenario(path, {"object.mass=0.3"}).output_dir;
  EXPECT_EQ(plain, "runs/box_on_table");
  EXPECT_EQ(a.rfind("runs/box_on_table-set-", 0), 0u) << a;
  EXPECT_NE(a, b);
  EXPECT_EQ(a, load_scenario(path, {"object.mass=0.2"}).output_dir)
      << "the same overrides, the same directory";
  EXPECT_EQ(load_scenario(path, {"output.dir=mine"}).output_dir, "mine");
}

// A scenario resolved with the default period, and one with a time step that only
// divides a period it sets, both load back.
TEST(SceneFile, ResolvedScenariosAlwaysLoadBack) {
  const std::string path = testing::scene_path("box_on_table.yaml");
  for (const std::vector<std::string>& o : std::vector<std::vector<std::string>>{
           {},
           {"physics.time_step=0.002"},
           {"physics.time_step=0.003", "control.period=0.009", "duration=0.999"}}) {
    const Scenario s = load_scenario(path, o);
    const std::string yaml = resolved_yaml(s);
    EXPECT_EQ(resolved_yaml(parse_scenario(yaml, "resolved.yaml")), yaml);
  }
  EXPECT_THROW(load_scenario(path, {"physics.time_step=0.003"}), LoadError);
}

TEST(SceneFile, BadValuesNameFileLineAndKey) {
  expect_error(edited("mass: 0.1", "mass: -0.1"), {},
               "_scene.yaml:14:9: key 'object.mass': must be in [1e-05, 1000] kg, got -0.1");
  expect_error(edited("time_step: 0.001", "time_step: fast"), {},
               "key 'physics.time_step': expected a number, got 'fast'");
  expect_error(edited("time_step: 0.001", "time_step: -0.001"), {},
               "key 'physics.time_step': must be in [1e-06, 0.1] s, got -0.001");
  expect_error(edited("  period: 0.01", "  period: 0.0105"), {},
               "key 'control.period': must be a whole number of physics steps");
  expect_error(edited("size: [0.03, 0.03, 0.06]", "size: [0.03, -0.03, 0.06]"), {},
               "key 'object.size': every component must be in [0.0001, 10] m");
  expect_error(edited("duration: 1.0", "duration: 1.0\nwind: 3"), {}, "key 'wind': unknown key");
  expect_error(edited("name: box_on_table\n", ""), {}, "missing required key 'name'");
  expect_error(edited("stepper: step", "stepper: euler"), {},
               "key 'physics.stepper': expected one of step, quickstep");
  expect_error(edited("initial_tip: [0.05, 0, 0.06]", "initial_tip: [0.5, 0, 0.06]"), {},
               "key 'hand.fingers[1].initial_tip': the fingertip cannot reach this point");
  expect_error(appended("timeline:\n  - {time: 0.5, event: press, finger: 5}\n"), {},
               "key 'timeline[1].finger': no finger 5 (the hand has 4)");
  expect_error(appended("timeline:\n  - {time: 0.5, event: press, finger: 1}\n  - {time: 0.2, "
                        "event: release, finger: 1}\n"),
               {}, "key 'timeline[2].time': events must be in time order");
  expect_error(appended("timeline:\n  - {time: 5, event: press, finger: 1}\n"), {},
               "key 'timeline[1].time': must be in [0, 1]");
  expect_error("/nonexistent/scene.yaml", {}, "/nonexistent/scene.yaml: cannot open file");
  expect_error(edited("knuckle: auto", "knuckle: elbow"), {},
               "key 'hand.finger.knuckle': expected one of auto, universal, hinges");
  expect_error(edited("knuckle: auto", "knuckle: universal"),
               {"hand.finger.links[1].to=[0.01, 0, 0]"},
               "key 'hand.finger.knuckle': a universal knuckle needs joints 1 and 2 on one anchor");
}

// Push events carry a force, a point and a duration; no other event does. They, the
// controller's object model and the sensor noise survive the resolved file.
TEST(SceneFile, PushesTheObjectModelAndNoise) {
  const std::string path = testing::scene_path("screwing.yaml");
  const Scenario s = load_scenario(
      path, {"timeline=[{time: 0.5, event: grasp}, {time: 1, event: push, force: [0.5, 0, 0], "
             "point: [0, 0, 0.01], duration: 0.2}]",
             "control.model.mass=0.13", "sensors.force_noise=0.02", "sensors.seed=7"});
  ASSERT_EQ(s.timeline.size(), 2u);
  EXPECT_EQ(s.timeline[1].event, control::Event::kPush);
  EXPECT_EQ(s.timeline[1].force_W, Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(s.timeline[1].point_O, Eigen::Vector3d(0, 0, 0.01));
  EXPECT_DOUBLE_EQ(s.timeline[1].duration, 0.2);
  EXPECT_DOUBLE_EQ(s.control.model.mass, 0.13);
  EXPECT_DOUBLE_EQ(s.control.model.friction, s.world.object.friction) << "the truth by default";
  const control::ObjectBelief truth = control::true_object_model(s.world.object);
  EXPECT_EQ(s.control.model.inertia, truth.inertia);
  EXPECT_EQ(s.sensors.seed, 7u);
  const Scenario back = parse_scenario(resolved_yaml(s), "resolved.yaml");
  EXPECT_EQ(resolved_yaml(back), resolved_yaml(s));
  EXPECT_EQ(back.timeline[1].force_W, s.timeline[1].force_W);
  const std::string yaml = resolved_yaml(s);
  EXPECT_NE(yaml.find("event: push, force: [0.5, 0, 0], point: [0, 0, 0.01], duration: 0.2}"),
            std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("{time: 0.5, event: grasp}"), std::string::npos) << "only a push has a force";

  expect_error(path, {"timeline=[{time: 0.5, event: grasp, force: [1, 0, 0]}]"},
               "key 'timeline[1]': 'force' belongs to a push event, not to 'grasp'");
  expect_error(path, {"timeline=[{time: 0.5, event: push}]"},
               "key 'timeline[1]': missing required key 'force'");
  expect_error(path, {"timeline=[{time: 0.5, event: push, force: [1, 0], duration: 1}]"},
               "key 'timeline[1].force'");
  expect_error(path, {"timeline=[{time: 0.5, event: push, force: [1, 0, 0], duration: 0}]"},
               "key 'timeline[1].duration': must be in (0, 3] s");
  expect_error(path, {"control.model.mass=0"}, "key 'control.model.mass'");
  expect_error(path, {"control.grasp.solver=cvx"},
               "key 'control.grasp.solver': expected one of sigma, exact, sigma_exact");
  expect_error(path, {"sensors.seed=-1"}, "key 'sensors.seed': expected a whole number");
}

// hand: {file: ...} takes the hand from a file, relative to the file that names it; the
// scene's own keys win, --set reaches the included values, and errors inside the hand
// file name that file.
// Fingers of any number of joints from 1 to 6: the redundant hand loads, round-trips, and
// its per-joint keys are checked against the number of joints.
TEST(SceneFile, FingersHaveOneToSixJoints) {
  const std::string redundant =
      "hand.file=" + testing::scene_path("../config/hands/redundant_hand.yaml");
  const Scenario s = testing::load_scene("screwing.yaml", {redundant});
  ASSERT_EQ(s.world.fingers[2].dof(), 4);
  EXPECT_EQ(s.world.fingers[2].initial_joints.size(), 4);
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
  // The initial tip is where inverse kinematics put it.
  const model::FingerKinematics kin(s.world.fingers[0]);
  EXPECT_LT((kin.tip_W(s.world.fingers[0].initial_joints) - Eigen::Vector3d(0.05, 0, 0.06)).norm(),
            1e-6);
  const std::string path = testing::scene_path("screwing.yaml");
  expect_error(path,
               {redundant,
                "hand.finger.links=[{from: [0, 0, 0], to: [0, 0, 0], radius: 0.008, mass: 0.01}]"},
               "key 'hand.finger.links': 1 links for 4 joints: joint k moves link k");
  expect_error(path, {redundant, "hand.finger.ik_start_deg=[0, 0, 0]"},
               "key 'hand.finger.ik_start_deg': expected 4 numbers, one per joint of the finger");
  expect_error(path, {redundant, "hand.finger.ik_start_deg=[0, 0, 0, 100]"},
               "key 'hand.finger.ik_start_deg': joint 4 is outside its limits");
  expect_error(
      path,
      {"hand.fingers[2]={name: f3, base: [-0.09, 0, 0.1], yaw_deg: 0, initial_joints_deg: [0, "
       "10]}"},
      "key 'hand.fingers[2].initial_joints_deg': expected 3 numbers, one per joint of the finger");
  const std::string joint =
      "{anchor: [0, 0, 0], axis: [0, 1, 0], limits_deg: [-90, 90], torque_limit: 0.5}";
  std::string seven = "hand.finger.joints=[" + joint;
  for (int k = 1; k < 7; ++k) seven += ", " + joint;
  expect_error(path, {seven + "]"}, "key 'hand.finger.joints': 7 joints; at most 6");
}

// A finger may have a design of its own (a thumb): keys it gives replace hand.finger's
// for it alone, and the resolved file writes them for that finger only.
TEST(SceneFile, AFingerMayHaveItsOwnDesign) {
  const std::string joint =
      "{anchor: [0, 0, 0], axis: [0, 0, 1], limits_deg: [-60, 60], torque_limit: 0.5}, "
      "{anchor: [0, 0, 0], axis: [0, 1, 0], limits_deg: [-90, 120], torque_limit: 0.5}, "
      "{anchor: [0.05, 0, 0], axis: [0, 1, 0], limits_deg: [-10, 170], torque_limit: 0.5}, "
      "{anchor: [0.07, 0, 0], axis: [0, 1, 0], limits_deg: [-30, 90], torque_limit: 0.5}";
  const std::string link =
      "{from: [0, 0, 0], to: [0, 0, 0], radius: 0.008, mass: 0.01}, "
      "{from: [0, 0, 0], to: [0.05, 0, 0], radius: 0.006, mass: 0.02}, "
      "{from: [0.05, 0, 0], to: [0.07, 0, 0], radius: 0.006, mass: 0.008}, "
      "{from: [0.07, 0, 0], to: [0.092, 0, 0], radius: 0.006, mass: 0.008}";
  const std::string f4 =
      "hand.fingers[4]={name: thumb, base: [0, -0.09, 0.1], yaw_deg: 90, joints: [" + joint +
      "], links: [" + link + "], ik_start_deg: [0, -17, 80, 20], initial_tip: [0, -0.05, 0.06]}";
  const Scenario s = testing::load_scene("screwing.yaml", {f4});
  ASSERT_EQ(s.world.fingers[3].dof(), 4);
  EXPECT_EQ(s.world.fingers[0].dof(), 3);
  EXPECT_EQ(s.world.fingers[3].tip_radius, s.world.fingers[0].tip_radius) << "hand.finger's tip";
  const std::string yaml = resolved_yaml(s);
  EXPECT_EQ(resolved_yaml(parse_scenario(yaml, "resolved.yaml")), yaml);
  // joints: in hand.finger and in the thumb's item, not in the other three fingers'.
  std::size_t count = 0;
  for (auto at = yaml.find("joints:"); at != std::string::npos; at = yaml.find("joints:", at + 1))
    ++count;
  EXPECT_EQ(count, 2u) << yaml;
  expect_error(testing::scene_path("screwing.yaml"),
               {"hand.fingers[4]={name: f4, base: [0, -0.09, 0.1], yaw_deg: 90, joints: [" + joint +
                "], initial_tip: [0, -0.05, 0.06]}"},
               "key 'hand.fingers[4].joints': 3 links for 4 joints");
}

// Links made of shapes with their own mass properties: they load, round-trip, and their
// keys are checked.
TEST(SceneFile, LinksOfShapes) {
  const std::string link =
      "hand.finger.links[3]={mass: 0.015, shapes: [{shape: cylinder, size: [0.006, 0.042], "
      "position: [0.071, 0, 0], rpy_deg: [0, 90, 0]}], com: [0.071, 0, 0], "
      "inertia: [2.7e-7, 2.34e-6, 2.34e-6]}";
  const Scenario s = testing::load_scene("screwing.yaml", {link});
  const model::LinkModel& l = s.world.fingers[1].links[2];
  ASSERT_EQ(l.shapes.size(), 1u);
  EXPECT_EQ(l.shapes[0].kind, model::ShapeKind::kCylinder);
  EXPECT_NEAR(l.shapes[0].rpy.y(), M_PI / 2, 1e-15);
  EXPECT_EQ(l.inertia(1, 1), 2.34e-6);
  EXPECT_TRUE(s.world.fingers[1].links[1].capsule());
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
  const std::string path = testing::scene_path("screwing.yaml");
  auto bad = [&](const std::string& value, const std::string& message) {
    expect_error(path, {"hand.finger.links[3]=" + value}, message);
  };
  bad("{mass: 0.015, shapes: [{shape: box, size: [0.01, 0.01, 0.01]}], com: [0, 0, 0], "
      "inertia: [1e-6, 1e-6, 1e-6], radius: 0.01}",
      "'radius' is a capsule link's; a link with shapes has com and inertia");
  bad("{mass: 0.015, shapes: [{shape: box, size: [0.01, 0.01, 0.01]}], inertia: [1e-6, 1e-6, "
      "1e-6]}",
      "missing required key 'com'");
  bad("{mass: 0.015, shapes: [{shape: cylinder, size: [0.01, 0.01, 0.01]}], com: [0, 0, 0], "
      "inertia: [1e-6, 1e-6, 1e-6]}",
      "key 'hand.finger.links[3].shapes[1].size': expected 2 numbers for a cylinder");
  bad("{mass: 0.015, shapes: [{shape: mesh, size: [0.01]}], com: [0, 0, 0], inertia: [1e-6, 1e-6, "
      "1e-6]}",
      "key 'hand.finger.links[3].shapes[1].size': a mesh has no 'size'");
  bad("{mass: 0.015, shapes: [{shape: cone, size: [0.01]}], com: [0, 0, 0], inertia: [1e-6, 1e-6, "
      "1e-6]}",
      "key 'hand.finger.links[3].shapes[1].shape': expected one of box, cylinder, sphere, capsule, "
      "mesh");
  // A mesh part, from its vertices and triangles: a tetrahedron.
  const Scenario meshed = testing::load_scene(
      "screwing.yaml",
      {"hand.finger.links[3]={mass: 0.015, shapes: [{shape: mesh, position: [0.06, 0, 0], "
       "vertices: "
       "[[0, 0, 0], [0.02, 0, 0], [0, 0.01, 0], [0, 0, 0.01]], triangles: [[1, 3, 2], [1, 2, 4], "
       "[1, 4, 3], [2, 3, 4]]}], com: [0.065, 0, 0], inertia: [1e-6, 1e-6, 1e-6]}"});
  EXPECT_EQ(meshed.world.fingers[0].links[2].shapes[0].mesh.triangles.size(), 4u);
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(meshed), "resolved.yaml")),
            resolved_yaml(meshed));
  bad("{mass: 0.015, shapes: [{shape: sphere, size: [0.01]}], com: [0, 0, 0], inertia: [1e-6, "
      "1e-6, 3e-6]}",
      "key 'hand.finger.links[3].inertia': no rigid body has these principal moments");
  bad("{mass: 0.015, to: [0.09, 0, 0], radius: 0.006}", "missing required key 'from'");
}

// Hands from URDF files: what each finger's chain becomes, and every way a URDF or its
// use can be wrong, named with the file and the element.
TEST(SceneFile, UrdfHands) {
  const std::string dir = ::testing::TempDir() + std::to_string(getpid()) + "_";
  // One finger of two revolute joints and a fixed one to a fingertip link.
  const auto urdf = [&](const std::string& name, const std::string& middle) {
    std::ofstream(dir + name)
        << "<robot name='r'><link name='palm'/>"
           "<joint name='j1' type='revolute'><parent link='palm'/><child link='l1'/>"
           "<origin xyz='0.09 0 0.1' rpy='0 0 3.141592653589793'/><axis xyz='0 1 0'/>"
           "<limit lower='-1' upper='2' effort='0.5' velocity='1'/></joint>"
           "<link name='l1'><inertial><origin xyz='0.025 0 0'/><mass value='0.02'/>"
           "<inertia ixx='1e-6' iyy='5e-6' izz='5e-6' ixy='0' ixz='0' iyz='0'/></inertial>"
           "<collision><origin xyz='0.025 0 0'/><geometry><box size='0.05 0.01 0.01'/></geometry>"
           "</collision></link>" +
               middle +
               "<joint name='tipj' type='fixed'><parent link='l2'/><child link='tip'/>"
               "<origin xyz='0.04 0 0'/></joint>"
               "<link name='tip'><inertial><mass value='0.005'/>"
               "<inertia ixx='1e-7' iyy='1e-7' izz='1e-7' ixy='0' ixz='0' "
               "iyz='0'/></inertial></link>"
               "</robot>";
    return dir + name;
  };
  const std::string joint2 =
      "<joint name='j2' type='revolute'><parent link='l1'/><child link='l2'/>"
      "<origin xyz='0.05 0 0'/><axis xyz='0 1 0'/><limit lower='-1' upper='2' effort='0.5' "
      "velocity='1'/></joint>";
  const std::string link2 =
      "<link name='l2'><inertial><origin xyz='0.02 0 0'/><mass value='0.015'/>"
      "<inertia ixx='1e-6' iyy='3e-6' izz='3e-6' ixy='0' ixz='0' iyz='0'/></inertial>"
      "<collision><origin xyz='0.02 0 0' rpy='0 1.5707963267948966 0'/><geometry>"
      "<cylinder radius='0.006' length='0.04'/></geometry></collision></link>";
  const auto hand = [&](const std::string& file, const std::string& finger) {
    return "hand={urdf: " + file + ", fingers: [{name: a, " + finger + "}]}";
  };
  const std::string tip = "tip: {position: [0.01, 0, 0], radius: 0.008, mass: 0.005}";
  const std::string good = urdf("good.urdf", joint2 + link2);
  const Scenario s =
      testing::load_scene("box_on_table.yaml",
                          {hand(good, "tip_link: tip, " + tip + ", initial_joints_deg: [10, 20]")});
  ASSERT_EQ(s.world.fingers.size(), 1u);
  const model::FingerModel& f = s.world.fingers[0];
  ASSERT_EQ(f.dof(), 2);
  // Joint 2's anchor: 5 cm from joint 1 along the palm's turned x, i.e. toward -x.
  EXPECT_LT((f.joints[1].anchor - Eigen::Vector3d(0.04, 0, 0.1)).norm(), 1e-12);
  EXPECT_LT((f.joints[1].axis - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
  // The fixed tip link's 5 g folds into link 2, and the tip sphere sits 1 cm beyond it.
  EXPECT_NEAR(f.links[1].mass, 0.02, 1e-15);
  EXPECT_LT((f.tip_F - Eigen::Vector3d(-0.01, 0, 0.1)).norm(), 1e-12);
  EXPECT_EQ(f.links[0].shapes.at(0).kind, model::ShapeKind::kBox);
  EXPECT_EQ(f.links[1].shapes.at(0).kind, model::ShapeKind::kCylinder);
  // The resolved file replays without the URDF.
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
  EXPECT_EQ(resolved_yaml(s).find("urdf"), std::string::npos);

  const std::string path = testing::scene_path("box_on_table.yaml");
  const std::string finger = "tip_link: tip, " + tip + ", initial_joints_deg: [10, 20]";
  std::ofstream(dir + "broken.urdf") << "<robot name='r'><link name='palm'>";
  expect_error(path, {hand(dir + "broken.urdf", finger)},
               dir + "broken.urdf: not a URDF that parses");
  expect_error(path, {hand(dir + "none.urdf", finger)},
               "key 'hand.urdf': " + dir + "none.urdf: no such file");
  std::string prismatic = joint2;
  prismatic.replace(prismatic.find("revolute"), 8, "prismatic");
  expect_error(path, {hand(urdf("prismatic.urdf", prismatic + link2), finger)},
               "key 'hand.fingers[1].tip_link': a prismatic joint; a finger's joints are "
               "revolute, continuous or fixed (joint 'j2' of " +
                   dir + "prismatic.urdf)");
  expect_error(path, {hand(good, "tip_link: thumb, " + tip)}, "no link 'thumb' in " + good);
  expect_error(
      path,
      {"hand={urdf: " + good + ", palm: l2, fingers: [{name: a, tip_link: l1, " + tip + "}]}"},
      "link 'l1' does not hang from the palm 'l2' in " + good);
  // Collision meshes: read beside the URDF, at its scale; missing, not convex, or a URI.
  std::ofstream(dir + "part.obj")
      << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const auto with_mesh = [&](const std::string& name, const std::string& file) {
    std::string l = link2;
    l.replace(l.find("<cylinder radius='0.006' length='0.04'/>"), 40,
              "<mesh filename='" + file + "' scale='0.02 0.01 0.01'/>");
    return urdf(name, joint2 + l);
  };
  const Scenario with_part = testing::load_scene(
      "box_on_table.yaml",
      {hand(with_mesh("meshed.urdf", std::to_string(getpid()) + "_part.obj"), finger)});
  const model::LinkShape& part = with_part.world.fingers[0].links[1].shapes.at(0);
  EXPECT_EQ(part.kind, model::ShapeKind::kMesh);
  EXPECT_EQ(part.mesh.vertices.at(1), Eigen::Vector3d(0.02, 0, 0)) << "scaled as the URDF says";
  expect_error(path, {hand(with_mesh("missing_mesh.urdf", "nothing.stl"), finger)},
               "link 'l2': mesh 'nothing.stl' (" + dir + "missing_mesh.urdf): no such file");
  expect_error(path, {hand(with_mesh("device_mesh.urdf", "/dev/zero"), finger)},
               "link 'l2': mesh '/dev/zero' (" + dir +
                   "device_mesh.urdf): not a regular file (a mesh is an .obj or .stl file)");
  expect_error(path, {hand(with_mesh("uri_mesh.urdf", "package://hand/part.stl"), finger)},
               "only paths, absolute or relative to the URDF, are read (not package:// URIs)");
  std::ofstream(dir + "dent.obj")
      << "v 0 0 0\nv 0.02 0 0\nv 0.02 0.02 0\nv 0 0.02 0\nv 0 0 0.02\nv 0.02 0 0.02\n"
         "v 0.01 0.01 0.01\nv 0 0.02 0.02\nf 4 3 2 1\nf 5 6 7 8\nf 1 2 6 5\n"
         "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  expect_error(path, {hand(with_mesh("dent_mesh.urdf", dir + "dent.obj"), finger)}, "not convex");
  std::string massless = link2;
  massless.replace(massless.find("value='0.015'"), 13, "value='0'");
  expect_error(path, {hand(urdf("massless.urdf", joint2 + massless), finger)},
               "link 'l2' has no mass");
  std::string flat = link2;
  flat.replace(flat.find("ixx='1e-6'"), 10, "ixx='-1e-6'");
  expect_error(path, {hand(urdf("flat.urdf", joint2 + flat), finger)},
               "link 'l2': inertia not positive definite");
  // A link that is its own ancestor, through a second parent (urdfdom takes both).
  std::ofstream(dir + "loop.urdf")
      << "<robot name='r'><link name='palm'/><link name='a'/><link name='b'/>"
         "<joint name='j1' type='revolute'><parent link='palm'/><child link='a'/><axis xyz='0 1 "
         "0'/>"
         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
         "<joint name='j2' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 1 0'/>"
         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
         "<joint name='j3' type='revolute'><parent link='b'/><child link='a'/><axis xyz='0 1 0'/>"
         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  expect_error(path, {hand(dir + "loop.urdf", "tip_link: b, " + tip)},
               "link 'a' is the child of joints 'j1' and 'j3'; a link has one parent");
  // A loop that hangs from nothing: urdfdom takes it, and would leave it out.
  std::ofstream(dir + "island.urdf")
      << "<robot name='r'><link name='palm'/><link name='a'/><link name='b'/>"
         "<joint name='j2' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 1 0'/>"
         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
         "<joint name='j3' type='revolute'><parent link='b'/><child link='a'/><axis xyz='0 1 0'/>"
         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  expect_error(path, {hand(dir + "island.urdf", "tip_link: b, " + tip)},
               "a closed loop of joints through link 'a'");
  expect_error(path, {hand(good, "base: [0, 0, 0], " + finger)}, "placed by hand.position");
  expect_error(path, {hand(good, tip + ", initial_joints_deg: [10, 20]")},
               "missing required key 'tip_link'");
  expect_error(path, {"hand.palm=l1"}, "'palm' places a hand from hand.urdf");
}

// Every value a URDF gives passes the rules a YAML hand's does (the resolved scenario.yaml
// holds them), named by the URDF file, element and link; and a URDF is bounded in size,
// depth and links before it is parsed.
TEST(SceneFile, UrdfValuesKeepTheYamlHandsRules) {
  const std::string dir = ::testing::TempDir() + std::to_string(getpid()) + "_rules_";
  const std::string path = testing::scene_path("box_on_table.yaml");
  const std::string good =
      "<robot name='r'><link name='palm'><collision><geometry><cylinder radius='0.02' "
      "length='0.01'/></geometry></collision></link>"
      "<joint name='j1' type='revolute'><parent link='palm'/><child link='l1'/>"
      "<origin xyz='0.09 0 0.1'/><axis xyz='0 1 0'/>"
      "<limit lower='-1' upper='2' effort='0.5' velocity='1'/></joint>"
      "<link name='l1'><inertial><mass value='0.02'/>"
      "<inertia ixx='1e-6' iyy='5e-6' izz='5e-6' ixy='0' ixz='0' iyz='0'/></inertial>"
      "<collision><geometry><box size='0.05 0.01 0.01'/></geometry></collision></link>"
      "<joint name='tipj' type='fixed'><parent link='l1'/><child link='tip'/></joint>"
      "<link name='tip'><inertial><mass value='0.005'/>"
      "<inertia ixx='1e-7' iyy='1e-7' izz='1e-7' ixy='0' ixz='0' iyz='0'/></inertial></link>"
      "</robot>";
  const auto with = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string text = good;  // every `from` replaced
    for (std::size_t at = from.empty() ? std::string::npos : text.find(from);
         at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
    std::ofstream(dir + name) << text;
    return "hand={urdf: " + dir + name +
           ", fingers: [{name: a, tip_link: tip, tip: {position: [0.06, 0, 0], radius: 0.008, "
           "mass: 0.005}, initial_joints_deg: [10]}]}";
  };
  EXPECT_NO_THROW(load_scenario(path, {with("good.urdf", "", "")}));
  struct Case {
    std::string name, from, to, expected;
  };
  const std::vector<Case> cases = {
      {"heavy.urdf", "value='0.02'", "value='1e300'",
       "link 'l1 + tip' of " + dir + "heavy.urdf: links[1].mass: must be in [1e-05, 1000] kg"},
      {"light.urdf", "<mass value='0.0", "<mass value='1e-12' was='0.0",
       "links[1].mass: must be in [1e-05, 1000] kg, got 2e-12"},
      {"effort.urdf", "effort='0.5'", "effort='1e300'",
       "joint 'j1' of " + dir + "effort.urdf: joints[1].torque_limit: must be in (0, 10000] N m"},
      {"negative.urdf", "size='0.05 0.01 0.01'", "size='-0.05 0.01 0.01'",
       "link 'l1' (collision shape 1) of " + dir + "negative.urdf: links[1].shapes[1].size"},
      {"huge.urdf", "size='0.05 0.01 0.01'", "size='1e6 0.01 0.01'",
       "links[1].shapes[1].size: every number must be in [0.0001, 10] m"},
      {"zero.urdf", "size='0.05 0.01 0.01'", "size='0 0.01 0.01'", "links[1].shapes[1].size"},
      {"inertia.urdf", "ixx='1e-6' iyy='5e-6' izz='5e-6'", "ixx='1e30' iyy='1e30' izz='1e30'",
       "links[1].inertia"},
      {"palm.urdf", "radius='0.02'", "radius='-0.02'",
       "link 'palm' of " + dir + "palm.urdf: palm_shapes[1].size"},
  };
  for (const Case& c : cases) expect_error(path, {with(c.name, c.from, c.to)}, c.expected);

  // More palm shapes than a YAML hand may have: refused while they are gathered.
  std::string shapes;
  for (int k = 0; k < 70; ++k)
    shapes += "<collision><origin xyz='0 0 " + std::to_string(0.01 * k) +
              "'/><geometry><sphere radius='0.005'/></geometry></collision>";
  expect_error(path,
               {with("many.urdf", "</collision></link><joint name='j1'",
                     "</collision>" + shapes + "</link><joint name='j1'")},
               "more than 64 collision shapes on the palm 'palm'");
  // Bounds checked before urdfdom parses: depth (its parser recurses), links, size.
  {
    std::ofstream deep(dir + "deep.urdf");
    deep << "<robot name='r'>\n";
    for (int k = 0; k < 100000; ++k) deep << "<a>";
    deep << "</robot>";
  }
  expect_error(path,
               {"hand={urdf: " + dir +
                "deep.urdf, fingers: [{name: a, tip_link: tip, tip: "
                "{position: [0, 0, 0], radius: 0.008, mass: 0.005}}]}"},
               dir + "deep.urdf: line 2: elements nested more than 32 deep");
  std::string links;
  for (int k = 0; k < 600; ++k) links += "<link name='x" + std::to_string(k) + "'/>";
  expect_error(path, {with("links.urdf", "<link name='palm'>", links + "<link name='palm'>")},
               "links.urdf: line 1: more than 512 links");
}

// A URDF hand's palm: its collision shapes and those of the links fixed to it, placed in
// the world by hand.position and hand.rpy_deg, written into the resolved file.
TEST(SceneFile, UrdfPalmsCollideWhereTheHandPutsThem) {
  const std::string file = ::testing::TempDir() + std::to_string(getpid()) + "_palm.urdf";
  std::ofstream(file)
      << "<robot name='r'><link name='palm'><collision><origin xyz='0.01 0 0'/>"
         "<geometry><box size='0.04 0.02 0.01'/></geometry></collision></link>"
         "<joint name='c' type='fixed'><parent link='palm'/><child link='cover'/>"
         "<origin xyz='0 0 0.02'/></joint>"
         "<link name='cover'><collision><geometry><sphere radius='0.03'/></geometry>"
         "</collision></link>"
         "<joint name='j1' type='revolute'><parent link='palm'/><child link='l1'/>"
         "<origin xyz='0.09 0 0' rpy='0 0 3.141592653589793'/><axis xyz='0 1 0'/>"
         "<limit lower='-1' upper='2' effort='0.5' velocity='1'/></joint>"
         "<link name='l1'><inertial><origin xyz='0.025 0 0'/><mass value='0.02'/>"
         "<inertia ixx='1e-6' iyy='5e-6' izz='5e-6' ixy='0' ixz='0' iyz='0'/></inertial>"
         "<collision><origin xyz='0.025 0 0'/><geometry><box size='0.05 0.01 0.01'/></geometry>"
         "</collision></link></robot>";
  const std::string hand = "hand={urdf: " + file +
                           ", position: [0, 0, 0.2], rpy_deg: [0, 0, 90], fingers: [{name: a, "
                           "tip_link: l1, tip: {position: [0.05, 0, 0], radius: 0.008, mass: "
                           "0.005}, initial_joints_deg: [10]}]}";
  const Scenario s = testing::load_scene("box_on_table.yaml", {hand});
  const std::vector<model::LinkShape>& palm = s.world.palm;
  ASSERT_EQ(palm.size(), 2u);
  EXPECT_EQ(palm[0].kind, model::ShapeKind::kBox);
  EXPECT_LT((palm[0].position_F - Eigen::Vector3d(0, 0.01, 0.2)).norm(), 1e-12);
  EXPECT_LT((palm[0].rotation_F() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            1e-12);
  EXPECT_EQ(palm[1].kind, model::ShapeKind::kSphere);
  EXPECT_LT((palm[1].position_F - Eigen::Vector3d(0, 0, 0.22)).norm(), 1e-12);
  // The finger's own shapes are not the palm's.
  EXPECT_EQ(s.world.fingers[0].links[0].shapes.size(), 1u);
  const Scenario replayed = parse_scenario(resolved_yaml(s), "resolved.yaml");
  EXPECT_EQ(replayed.world.palm.size(), 2u);
  EXPECT_EQ(resolved_yaml(replayed), resolved_yaml(s));
  const std::string path = testing::scene_path("box_on_table.yaml");
  expect_error(path,
               {hand.substr(0, hand.size() - 1) +
                ", palm_shapes: [{shape: sphere, size: [0.01], position: [0, 0, 0.3]}]}"},
               "a URDF hand's palm shapes come from hand.urdf");
  expect_error(path, {"collisions.exclude=[[palm, hand]]"}, "no body named 'hand'");
}

TEST(SceneFile, HandFilesAreIncludedRelativeToTheirScene) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / (std::to_string(getpid()) + "_include");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "hands");
  const std::string hand = slurp(testing::scene_path("../config/hands/paper_hand.yaml"));
  std::ofstream(dir / "hands" / "h.yaml") << hand;
  std::string scene = slurp(testing::scene_path("box_on_table.yaml"));
  const auto at = scene.find("hand: {file:");
  scene.replace(at, scene.find('\n', at) - at, "hand: {file: hands/h.yaml}");
  std::ofstream(dir / "scene.yaml") << scene;
  const Scenario s = load_scenario((dir / "scene.yaml").string());
  const Scenario shipped = testing::load_scene("box_on_table.yaml");
  EXPECT_EQ(resolved_yaml(s), resolved_yaml(shipped));
  EXPECT_EQ(s.world.fingers.size(), 4u);

  // The scene's own keys win over the file's.
  std::string local = scene;
  local.replace(local.find("hand: {file: hands/h.yaml}"), 26,
                "hand:\n  file: hands/h.yaml\n  fingers:\n    - {name: only, base: [0.09, 0, "
                "0.1], yaw_deg: 180, initial_joints_deg: [0, 0, 90]}");
  std::ofstream(dir / "local.yaml") << local;
  const Scenario l = load_scenario((dir / "local.yaml").string());
  ASSERT_EQ(l.world.fingers.size(), 1u);
  EXPECT_EQ(l.world.fingers[0].name, "only");
  EXPECT_DOUBLE_EQ(l.world.fingers[0].tip_radius, shipped.world.fingers[0].tip_radius);

  const std::string path = (dir / "scene.yaml").string();
  EXPECT_DOUBLE_EQ(load_scenario(path, {"hand.finger.tip.mass=0.007"}).world.fingers[2].tip_mass,
                   0.007);
  std::string bad = hand;
  bad.replace(bad.find("mass: 0.005}"), 12, "mass: -1}");
  std::ofstream(dir / "hands" / "bad.yaml") << bad;
  expect_error(path, {"hand.file=hands/bad.yaml"},
               (dir / "hands" / "bad.yaml").string() +
                   ":13:53: key 'hand.finger.tip.mass': must be in [1e-05, 1000] kg, got -1");
  expect_error(path, {"hand.file=hands/none.yaml"},
               "--set hand.file: key 'hand.file': " + (dir / "hands" / "none.yaml").string() +
                   ": no such file");
  expect_error(path, {"hand.file=hands"}, "not a regular file");
  std::ofstream(dir / "hands" / "list.yaml") << "- 1\n- 2\n";
  expect_error(path, {"hand.file=hands/list.yaml"}, "list.yaml: expected a mapping");
  expect_error(path, {"hand.file=[1]"}, "key 'hand.file': expected");
}

// collisions.exclude names pairs of bodies that exist; the pairs survive the resolved file.
TEST(SceneFile, CollisionExclusionsNameBodies) {
  const std::string path = testing::scene_path("screwing.yaml");
  const Scenario s = load_scenario(
      path, {"collisions.exclude=[[f1, f2], [f3, support]]", "collisions.finger_friction=0.3"});
  ASSERT_EQ(s.world.collisions.exclude.size(), 2u);
  EXPECT_EQ(s.world.collisions.exclude[1][0], "f3");
  EXPECT_EQ(s.world.collisions.exclude[1][1], "support");
  EXPECT_DOUBLE_EQ(s.world.collisions.finger_friction, 0.3);
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
  expect_error(path, {"collisions.exclude=[[f1, f9]]"},
               "key 'collisions.exclude[1][2]': no body named 'f9' (a finger's name, support, "
               "object or palm)");
  expect_error(path, {"collisions.exclude=[[f1]]"}, "expected a pair [a, b] of body names");
  expect_error(path, {"collisions.exclude=[[f1, f1]]"}, "a body does not collide with itself");
}

// docs/scenario-format.md holds the table of every key, generated from the same field list
// that reads and writes scenarios: a key added to the list but not to the page fails here.
// HANDSIM_REGENERATE_DOCS=1 rewrites the table in the source tree instead.
TEST(SceneFile, TheKeyTableOfTheDocsIsTheFieldList) {
  const std::string path = std::string(HANDSIM_SOURCE_DIR) + "/docs/scenario-format.md";
  std::string doc = slurp(path);
  const std::string begin = "<!-- key table: generated, see docs/CONTRIBUTING.md -->\n";
  const std::string end = "<!-- end of key table -->";
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const std::size_t from = b + begin.size();
  const std::string table = scenario_key_table();
  if (std::getenv("HANDSIM_REGENERATE_DOCS") != nullptr) {
    doc.replace(from, e - from, table);
    std::ofstream(path) << doc;
    return;
  }
  EXPECT_EQ(doc.substr(from, e - from), table)
      << "run HANDSIM_REGENERATE_DOCS=1 ctest --test-dir build -R KeyTable";
  // Spot checks of the generator itself.
  EXPECT_NE(table.find("| `physics.time_step` | `0.001` | [1e-06, 0.1] s |"), std::string::npos);
  EXPECT_NE(table.find("| `object.mass` | required | [1e-05, 1000] kg |"), std::string::npos);
  EXPECT_NE(table.find("| `hand.fingers[].initial_tip` |"), std::string::npos);
  EXPECT_NE(table.find("| `control.controller` | `hold` | hold \\| press \\| grasp |"),
            std::string::npos);
}

}  // namespace
}  // namespace handsim::scenario
