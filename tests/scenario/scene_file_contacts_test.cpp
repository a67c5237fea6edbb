// control.grasp.contacts: contacts chosen by hand. The loader checks each (on the surface,
// one per finger, within reach) and reports a mistake at its key with its place in the
// file; the controller grasps at the chosen points and, for the fingers without one,
// where it would have without any.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "handsim/control/contact_placement.h"
#include "handsim/control/finger_command.h"
#include "handsim/scenario/load_error.h"
#include "handsim/scenario/scene_file.h"
#include "handsim/sim/world.h"
#include "scene_fixture.h"
#include "scene_text.h"

namespace handsim::scenario {
namespace {

using Eigen::Vector3d;
using namespace testing_scenes;

// The screwing scene with `contacts` (YAML lines at the grasp block's indent) in its
// control.grasp block, as a file.
std::string with_contacts(const std::string& contacts) {
  std::string s = testing::scene_with_hand_inlined("screwing.yaml");
  const std::string grasp = "  grasp:\n";
  const auto at = s.find(grasp);
  EXPECT_NE(at, std::string::npos);
  s.insert(at + grasp.size(), "    contacts:\n" + contacts);
  return write_scene(s);
}

// The LoadError's message of loading `path`, or "".
std::string error_message(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    load_scenario(path, overrides);
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

// "path:line:" of the first line of file `path` that holds `text`.
std::string place_of(const std::string& path, const std::string& text) {
  const std::string s = slurp(path);
  const auto at = s.find(text);
  EXPECT_NE(at, std::string::npos) << text;
  return path + ":" + std::to_string(1 + std::count(s.begin(), s.begin() + at, '\n')) + ":";
}

// Fingers 2 and 4 1 cm above the centres of their faces and 5 mm to one side.
const std::string kRaised =
    "      - {finger: 2, point: [0.005, 0.015, 0.01]}\n"
    "      - {finger: 4, point: [0.005, -0.015, 0.01]}\n";

TEST(SceneFileContacts, ReadBackAsGiven) {
  const Scenario s = load_scenario(with_contacts(kRaised));
  ASSERT_EQ(s.control.grasp.contacts.size(), 2u);
  EXPECT_EQ(s.control.grasp.contacts[1].finger, 3);
  EXPECT_EQ(s.control.grasp.contacts[1].point_O, Vector3d(0.005, -0.015, 0.01));
  EXPECT_EQ(resolved_yaml(parse_scenario(resolved_yaml(s), "resolved.yaml")), resolved_yaml(s));
  EXPECT_TRUE(testing::load_scene("screwing.yaml").control.grasp.contacts.empty());
}

TEST(SceneFileContacts, MistakesAreReportedAtTheirKeyAndPlace) {
  const auto bad = [](const std::string& item, const std::string& why) {
    const std::string path = with_contacts("      - " + item + "\n");
    const std::string message = error_message(path, {});
    EXPECT_NE(message.find(place_of(path, item)), std::string::npos) << message;
    EXPECT_NE(message.find("control.grasp.contacts[1]"), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  };
  bad("{finger: 1, point: [0.02, 0, 0]}",
      "5.0 mm off the object's surface (at most 1 mm; the nearest surface point is [0.015, 0, 0]");
  bad("{finger: 5, point: [0.015, 0, 0]}", "no finger 5 (the hand has 4)");
  bad("{point: [0.015, 0, 0]}", "missing required key 'finger'");
  bad("{finger: 1}", "missing required key 'point'");
  // The box's far side from finger 1, and its bottom, inside the support.
  bad("{finger: 1, point: [-0.015, 0, 0]}",
      "finger f1 cannot reach this contact's pre-grasp point (clearance off the surface) within "
      "its joint limits");
  bad("{finger: 1, point: [0, 0, -0.03]}",
      "the fingertip on this point would be inside the support");
  const std::string twice = with_contacts(
      "      - {finger: 1, point: [0.015, 0, 0]}\n      - {finger: 1, point: [0.015, 0, 0.01]}\n");
  EXPECT_NE(error_message(twice, {}).find("key 'control.grasp.contacts[2].finger': two contacts "
                                          "for finger 1"),
            std::string::npos)
      << error_message(twice, {});
  const std::string gait = error_message(with_contacts(kRaised), {"control.grasp.gait.plan=true"});
  EXPECT_NE(
      gait.find("key 'control.grasp.contacts': the gait planner chooses every contact itself"),
      std::string::npos)
      << gait;
}

// Each finger's contact point, object frame, where the hand holds the box before the lift.
std::vector<Vector3d> contacts_at_lift(const Scenario& sc) {
  sim::World world(sc.world);
  control::ControlOutput out;
  testing::step_scene_to(sc, world, out, 0.79);
  const model::Sensors& s = world.sensors();
  std::vector<Vector3d> points;
  for (const model::FingerSensors& fs : s.fingers) {
    EXPECT_TRUE(fs.in_contact);
    points.push_back(s.q_WO.conjugate() * (fs.contact_point_W - s.p_WO));
  }
  return points;
}

TEST(SceneFileContacts, TheHandGraspsWhereTheyAreChosen) {
  const std::vector<Vector3d> chosen = contacts_at_lift(load_scenario(with_contacts(kRaised)));
  const std::vector<Vector3d> auto_ = contacts_at_lift(testing::load_scene("screwing.yaml"));
  ASSERT_EQ(chosen.size(), 4u);
  ASSERT_EQ(auto_.size(), 4u);
  // Within 0.2 mm of the chosen points: the tip sinks and rolls a little under its force.
  EXPECT_LT((chosen[1] - Vector3d(0.005, 0.015, 0.01)).norm(), 2e-4) << chosen[1].transpose();
  EXPECT_LT((chosen[3] - Vector3d(0.005, -0.015, 0.01)).norm(), 2e-4) << chosen[3].transpose();
  // The others at their faces' centres, as without any choice.
  for (int f : {0, 2}) {
    EXPECT_LT((chosen[f] - auto_[f]).norm(), 2e-4) << f;
    EXPECT_LT((auto_[f] - Vector3d(f == 0 ? 0.015 : -0.015, 0, 0)).norm(), 2e-4) << f;
  }
}

// Automatic placement (contact_placement.h): where the default points serve, nothing
// moves; the allegro cup's fingers, whose links come within the margin of the cup at the
// centre's height, go 5 mm lower, where every link clears it; an object out of reach at
// every level is refused, naming the finger.
TEST(ContactPlacement, TheDefaultPointsStayWhereTheyServe) {
  const Scenario screwing = testing::load_scene("screwing.yaml");
  const control::PlacedContacts same = control::place_contacts(
      screwing.control, screwing.world, model::ObjectGeometry(screwing.world.object));
  EXPECT_EQ(same.refusal, "");
  EXPECT_EQ(same.level, 0);
  EXPECT_GE(same.gap, control::kLinkMargin);
  for (const auto& p : same.points) EXPECT_FALSE(p);
}

TEST(ContactPlacement, ALevelWhereTheLinksClearIsChosen) {
  const Scenario cup = testing::load_scene("allegro_cup.yaml");
  const control::PlacedContacts moved =
      control::place_contacts(cup.control, cup.world, model::ObjectGeometry(cup.world.object));
  EXPECT_EQ(moved.refusal, "");
  EXPECT_DOUBLE_EQ(moved.level, -control::kLevelStep);
  EXPECT_GE(moved.gap, control::kLinkMargin);
  for (const auto& p : moved.points) {
    ASSERT_TRUE(p);
    // The cup's sides slope: the surface point nearest 5 mm below lies a little off it.
    EXPECT_NEAR(p->point_O.z(), -control::kLevelStep, 1e-4);
  }
  // A contact the scene chose stays the scene's.
  Scenario chosen = cup;
  chosen.control.grasp.contacts = {{0, moved.points[0]->point_O}};
  const control::PlacedContacts rest = control::place_contacts(
      chosen.control, chosen.world, model::ObjectGeometry(chosen.world.object));
  EXPECT_FALSE(rest.points[0]);
}

TEST(ContactPlacement, AnObjectOutOfReachAtEveryLevelIsRefused) {
  const Scenario far = testing::load_scene("screwing.yaml", {"object.position=[0.3, 0, 0.047]"});
  const control::PlacedContacts none =
      control::place_contacts(far.control, far.world, model::ObjectGeometry(far.world.object));
  EXPECT_NE(none.refusal.find("finger f"), std::string::npos) << none.refusal;
  EXPECT_NE(none.refusal.find("cannot reach its pre-grasp point within its joint limits at any "
                              "height of the object"),
            std::string::npos)
      << none.refusal;
}

// Fingers 2 and 3 of the screwing hand moved round to face the box's -x side together (at
// 150 and 210 degrees): their default points, both the side's centre, are spread along it
// in the order of their roots, fingertips kTipSpacing apart; on a box too narrow for both
// the run is refused, naming them.
constexpr const char* kTwoOnOneSide[] = {"hand.fingers[2].base=[-0.077942, 0.045, 0.1]",
                                         "hand.fingers[2].yaw_deg=-30",
                                         "hand.fingers[2].initial_tip=[-0.043301, 0.025, 0.06]",
                                         "hand.fingers[3].base=[-0.077942, -0.045, 0.1]",
                                         "hand.fingers[3].yaw_deg=30",
                                         "hand.fingers[3].initial_tip=[-0.043301, -0.025, 0.06]"};

TEST(ContactPlacement, FingersFacingOneSideOfABoxAreSpreadAlongIt) {
  const std::vector<std::string> moved(std::begin(kTwoOnOneSide), std::end(kTwoOnOneSide));
  const Scenario s = testing::load_scene("screwing.yaml", moved);
  const model::ObjectGeometry geometry(s.world.object);
  const control::PlacedContacts placed = control::place_contacts(s.control, s.world, geometry);
  ASSERT_EQ(placed.refusal, "");
  ASSERT_TRUE(placed.points[1] && placed.points[2]);
  const model::SurfacePoint& f2 = *placed.points[1];
  const model::SurfacePoint& f3 = *placed.points[2];
  for (const model::SurfacePoint* c : {&f2, &f3}) {
    EXPECT_NEAR(c->normal_O.x(), -1, 1e-12);
    EXPECT_NEAR(c->point_O.x(), -0.5 * s.world.object.size.x(), 1e-12);
  }
  const double apart =
      s.world.fingers[1].tip_radius + s.world.fingers[2].tip_radius + control::kTipSpacing;
  EXPECT_NEAR(f2.point_O.y() - f3.point_O.y(), apart, 1e-12);  // f2's root is at +y
  EXPECT_NEAR(f2.point_O.y() + f3.point_O.y(), 0, 1e-12);
  EXPECT_NEAR(f2.point_O.z(), placed.level, 1e-12);
  // Fingers 1 and 4 face sides of their own.
  for (int f : {0, 3})
    if (placed.points[f])
      EXPECT_NEAR(placed.points[f]->point_O.head<2>().norm(), 0.5 * s.world.object.size.x(), 1e-12);

  std::vector<std::string> narrow = moved;
  narrow.push_back("object.size=[0.02, 0.02, 0.06]");
  const Scenario n = testing::load_scene("screwing.yaml", narrow);
  const control::PlacedContacts none =
      control::place_contacts(n.control, n.world, model::ObjectGeometry(n.world.object));
  EXPECT_EQ(none.refusal,
            "fingers f2 and f3 face one side of the box, too narrow for their fingertips side "
            "by side");
}

}  // namespace
}  // namespace handsim::scenario
