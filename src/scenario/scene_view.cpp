#include "handsim/scenario/scene_view.h"

#include <cstring>

namespace handsim::scenario {
namespace {

// A readable palette: warm object, cool hand, neutral support.
constexpr render::Color kSupport{0.62f, 0.6f, 0.56f};
constexpr render::Color kObject{0.93f, 0.55f, 0.18f};
constexpr render::Color kLink{0.35f, 0.45f, 0.6f};
constexpr render::Color kTip{0.2f, 0.25f, 0.32f};
constexpr render::Color kDesired{0.1f, 0.35f, 0.95f};
constexpr render::Color kMeasured{0.9f, 0.1f, 0.1f};

render::Color phase_color(control::Phase phase) {
  switch (phase) {
    case control::Phase::kApproach:
      return {0.6f, 0.6f, 0.6f};
    case control::Phase::kGrasp:
      return {0.95f, 0.75f, 0.1f};
    case control::Phase::kLift:
      return {0.2f, 0.7f, 0.3f};
    case control::Phase::kBroken:
      return {0.85f, 0.2f, 0.2f};
    case control::Phase::kLost:
      return {0.45f, 0.1f, 0.5f};
    case control::Phase::kHold:
    case control::Phase::kPress:
      break;
  }
  return {0.2f, 0.55f, 0.9f};
}

}  // namespace

void describe(const sim::World& world, const model::Sensors& s, const control::ControlOutput& out,
              double progress, double arrow_scale, render::Scene& scene) {
  scene.shapes.clear();
  scene.arrows.clear();
  const model::WorldModel& m = world.model();
  render::Shape shape;
  shape.kind = render::Shape::Kind::kBox;
  shape.pose_W = Eigen::Isometry3d(Eigen::Translation3d(m.support.position_W));
  shape.size = m.support.size;
  shape.color = kSupport;
  scene.shapes.push_back(shape);
  shape.pose_W = Eigen::Translation3d(s.p_WO) * s.q_WO;
  shape.size = m.box.size;
  shape.color = kObject;
  scene.shapes.push_back(shape);
  for (int f = 0; f < static_cast<int>(m.fingers.size()); ++f) {
    const model::FingerModel& fm = m.fingers[f];
    for (int k = 0; k < model::kJointsPerFinger; ++k) {
      const Eigen::Isometry3d T = world.link_pose(f, k);
      const model::LinkModel& l = fm.links[k];
      const Eigen::Vector3d a = T * l.from, b = T * l.to;
      const double len = (b - a).norm();
      render::Shape link;
      link.color = kLink;
      if (len > 1e-9) {
        link.kind = render::Shape::Kind::kCapsule;
        link.pose_W = Eigen::Translation3d(0.5 * (a + b)) *
                      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / len);
        link.size = Eigen::Vector3d(l.radius, len, 0);
      } else {
        link.kind = render::Shape::Kind::kSphere;
        link.pose_W = Eigen::Isometry3d(Eigen::Translation3d(a));
        link.size = Eigen::Vector3d(l.radius, 0, 0);
      }
      scene.shapes.push_back(link);
    }
    render::Shape tip;
    tip.kind = render::Shape::Kind::kSphere;
    tip.pose_W = Eigen::Isometry3d(
        Eigen::Translation3d(world.link_pose(f, model::kJointsPerFinger - 1) * fm.tip_F));
    tip.size = Eigen::Vector3d(fm.tip_radius, 0, 0);
    tip.color = kTip;
    scene.shapes.push_back(tip);
    const model::FingerSensors& fs = s.fingers[f];
    if (!fs.in_contact) continue;
    const control::FingerCommand& cmd = out.fingers[f];
    if (cmd.has_desired_force)
      scene.arrows.push_back(
          {fs.contact_point_W, arrow_scale * cmd.desired_force_W, kDesired, 2.2});
    scene.arrows.push_back({fs.contact_point_W, arrow_scale * fs.force_W, kMeasured, 1.0});
  }
  scene.progress = progress;
  scene.progress_color = phase_color(out.phase);
}

void put_panel(const render::Image& frame, int panel, render::Image& sheet) {
  const int w = frame.width / 2, h = frame.height / 2;
  const int x0 = (panel % 2) * w, y0 = (panel / 2) * h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const int sum = frame.pixel(2 * x, 2 * y)[c] + frame.pixel(2 * x + 1, 2 * y)[c] +
                        frame.pixel(2 * x, 2 * y + 1)[c] + frame.pixel(2 * x + 1, 2 * y + 1)[c];
        sheet.rgb[3 * ((y0 + y) * sheet.width + x0 + x) + c] =
            static_cast<unsigned char>((sum + 2) / 4);
      }
  // A thin white frame line between the panels.
  for (int x = 0; x < sheet.width; ++x)
    for (int c = 0; c < 3; ++c) sheet.rgb[3 * (h * sheet.width + x) + c] = 255;
  for (int y = 0; y < sheet.height; ++y)
    for (int c = 0; c < 3; ++c) sheet.rgb[3 * (y * sheet.width + w) + c] = 255;
}

}  // namespace handsim::scenario
