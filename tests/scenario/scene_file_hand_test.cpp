// The scene files' hands: fingers of one to six joints, fingers of their own design,
// links of shapes, URDF hands and their palms, hand files relative to their scene.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "handsim/scenario/load_error.h"
#include "handsim/scenario/scene_file.h"
#include "scene_fixture.h"
#include "scene_text.h"

namespace handsim::scenario {
namespace {

using namespace testing_scenes;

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
  const Scenario s = testing::load_scene(
      "box_on_table.yaml",
      {hand(good, "tip_link: tip, " + tip + ", initial_joints_deg: [-40, 20]")});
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
  const std::string finger = "tip_link: tip, " + tip + ", initial_joints_deg: [-40, 20]";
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

// A finger whose links start inside the object is an error at its start: the paper's box
// grown to 10 cm across has finger 1's third link 7.5 mm inside it; at 5 cm every link is
// clear.
TEST(SceneFile, AFingerStartingInsideTheObjectIsAnError) {
  const std::string path = testing::scene_path("screwing.yaml");
  expect_error(path, {"object.size=[0.1, 0.1, 0.06]"},
               "paper_hand.yaml:18:65: key 'hand.fingers[1].initial_tip': finger f1 starts "
               "with its link 3 7.5 mm inside the object: start it clear of the object");
  EXPECT_NO_THROW(load_scenario(path, {"object.size=[0.05, 0.05, 0.06]"}));
}

}  // namespace
}  // namespace handsim::scenario
