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
#include "scene_text.h"

namespace handsim::scenario {
namespace {

using namespace testing_scenes;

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
