#include "handsim/scenario/scene_view.h"
#include "handsim/model/tolerances.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace handsim::scenario {
namespace {

// A readable palette: warm object, cool hand, neutral support.
constexpr render::Color kSupport{0.62f, 0.6f, 0.56f};
constexpr render::Color kObject{0.93f, 0.55f, 0.18f};
constexpr render::Color kLink{0.35f, 0.45f, 0.6f};
// Okabe and Ito's colour-blind-safe set, without the orange of the object: blue, bluish
// green, reddish purple, yellow, sky blue, vermillion, grey, brown.
constexpr render::Color kFingers[8] = {
    {0.0f, 0.45f, 0.70f},  {0.0f, 0.62f, 0.45f}, {0.80f, 0.47f, 0.65f}, {0.94f, 0.89f, 0.26f},
    {0.34f, 0.71f, 0.91f}, {0.84f, 0.37f, 0.0f}, {0.45f, 0.45f, 0.45f}, {0.55f, 0.35f, 0.2f}};

// What the renderer draws for a shape of the model (sizes as model::LinkShape's).
render::Shape::Kind drawn_as(model::ShapeKind k) {
  switch (k) {
    case model::ShapeKind::kBox:
      break;
    case model::ShapeKind::kCylinder:
      return render::Shape::Kind::kCylinder;
    case model::ShapeKind::kSphere:
      return render::Shape::Kind::kSphere;
    case model::ShapeKind::kCapsule:
      return render::Shape::Kind::kCapsule;
    case model::ShapeKind::kMesh:
      return render::Shape::Kind::kMesh;
  }
  return render::Shape::Kind::kBox;
}

// A hand's shape, of a link at T (the palm's: the identity), as the renderer draws it.
render::Shape drawn(const Eigen::Isometry3d& T, const model::LinkShape& part) {
  render::Shape shape;
  shape.color = kLink;
  shape.hides_arrows = false;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  local.linear() = part.rotation_F();
  local.translation() = part.position_F;
  shape.pose_W = T * local;
  shape.size = part.size;
  shape.kind = drawn_as(part.kind);
  shape.vertices = &part.mesh.vertices;
  shape.triangles = &part.mesh.triangles;
  return shape;
}

render::Color darker(const render::Color& c) { return {0.55f * c.r, 0.55f * c.g, 0.55f * c.b}; }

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
    case control::Phase::kTurn:
      return {0.1f, 0.6f, 0.6f};
    case control::Phase::kRegrasp:
      return {0.9f, 0.5f, 0.1f};
    case control::Phase::kHold:
    case control::Phase::kPress:
      break;
  }
  return {0.2f, 0.55f, 0.9f};
}

}  // namespace

render::Color finger_color(int k) { return kFingers[k % 8]; }

std::string hex(const render::Color& c) {
  char s[8];
  auto byte = [](float v) {
    return static_cast<unsigned>(std::lround(255 * std::clamp(v, 0.f, 1.f)));
  };
  std::snprintf(s, sizeof s, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return s;
}

void describe(const sim::World& world, const model::Sensors& s, const control::ControlOutput& out,
              double progress, double arrow_scale, render::Scene& scene, bool cones) {
  scene.shapes.clear();
  scene.arrows.clear();
  scene.cones.clear();
  const model::WorldModel& m = world.model();
  render::Shape shape;
  shape.kind = render::Shape::Kind::kBox;
  shape.pose_W = Eigen::Isometry3d(Eigen::Translation3d(m.support.position_W));
  shape.size = m.support.size;
  shape.color = kSupport;
  shape.hides_arrows = false;  // arrows are drawn above it: no second pass over the floor
  scene.shapes.push_back(shape);
  shape.hides_arrows = true;
  shape.pose_W = Eigen::Translation3d(s.p_WO) * s.q_WO;
  const model::ObjectModel& o = m.object;
  shape.kind = drawn_as(o.shape);
  shape.size = model::shape_size(o);
  shape.vertices = &world.object_geometry().mesh_vertices_O();
  shape.triangles = &o.mesh.triangles;
  shape.color = kObject;
  scene.shapes.push_back(shape);
  for (const model::LinkShape& part : m.palm)
    scene.shapes.push_back(drawn(Eigen::Isometry3d::Identity(), part));
  for (int f = 0; f < static_cast<int>(m.fingers.size()); ++f) {
    const model::FingerModel& fm = m.fingers[f];
    for (int k = 0; k < fm.dof(); ++k) {
      const Eigen::Isometry3d T = world.link_pose(f, k);
      const model::LinkModel& l = fm.links[k];
      const Eigen::Vector3d a = T * l.from, b = T * l.to;
      const double len = (b - a).norm();
      render::Shape link;
      link.color = kLink;
      link.hides_arrows = false;
      for (const model::LinkShape& part : l.shapes) scene.shapes.push_back(drawn(T, part));
      if (!l.capsule()) continue;
      if (len > model::kLengthTolerance) {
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
    tip.pose_W =
        Eigen::Isometry3d(Eigen::Translation3d(world.link_pose(f, fm.dof() - 1) * fm.tip_F));
    tip.size = Eigen::Vector3d(fm.tip_radius, 0, 0);
    tip.color = finger_color(f);
    tip.hides_arrows = false;
    scene.shapes.push_back(tip);
    const model::FingerSensors& fs = s.fingers[f];
    if (!fs.in_contact) continue;
    const control::FingerCommand& cmd = out.fingers[f];
    if (cmd.has_desired_force)
      scene.arrows.push_back(
          {fs.contact_point_W, arrow_scale * cmd.desired_force_W, finger_color(f), 2.2});
    scene.arrows.push_back(
        {fs.contact_point_W, arrow_scale * fs.force_W, darker(finger_color(f)), 1.0});
    if (cones && fs.normal_W.norm() > 0.5)
      scene.cones.push_back({fs.contact_point_W, -fs.normal_W.normalized(),
                             std::atan(m.object.friction), kConeLength, finger_color(f)});
  }
  scene.progress = progress;
  scene.progress_color = phase_color(out.phase);
}

namespace {

// A 5 x 7 pixel font for the legend's characters: rows from the top, bit 4 the leftmost.
struct Glyph {
  char c;
  unsigned char rows[7];
};
constexpr Glyph kFont[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
    {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {30, 1, 1, 14, 1, 1, 30}},
    {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
    {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
    {'.', {0, 0, 0, 0, 0, 12, 12}},      {'=', {0, 0, 31, 0, 31, 0, 0}},
    {'-', {0, 0, 0, 31, 0, 0, 0}},       {'e', {0, 0, 14, 17, 31, 16, 14}},
    {'f', {6, 9, 8, 28, 8, 8, 8}},       {'d', {1, 1, 13, 19, 17, 19, 13}},
    {'s', {0, 0, 15, 16, 14, 1, 30}},    {'i', {4, 0, 12, 4, 4, 4, 14}},
    {'r', {0, 0, 22, 25, 16, 16, 16}},   {'m', {0, 0, 26, 21, 21, 17, 17}},
    {'a', {0, 0, 14, 1, 15, 17, 15}},    {'u', {0, 0, 17, 17, 17, 19, 13}},
    {'c', {0, 0, 14, 16, 16, 17, 14}},   {'N', {17, 25, 21, 19, 17, 17, 17}},
    {'h', {16, 16, 22, 25, 17, 17, 17}}, {'o', {0, 0, 14, 17, 17, 17, 14}},
    {'l', {12, 4, 4, 4, 4, 4, 14}},      {'p', {0, 0, 30, 17, 30, 16, 16}},
    {'g', {0, 0, 15, 17, 15, 1, 14}},    {'t', {8, 8, 28, 8, 8, 9, 6}},
    {'b', {16, 16, 22, 25, 17, 17, 30}}, {'k', {16, 16, 18, 20, 24, 20, 18}},
    {'n', {0, 0, 22, 25, 17, 17, 17}},
};

void put(render::Image& img, int x, int y, const render::Color& c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  unsigned char* p = &img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)];
  p[0] = static_cast<unsigned char>(255 * c.r);
  p[1] = static_cast<unsigned char>(255 * c.g);
  p[2] = static_cast<unsigned char>(255 * c.b);
}

void fill(render::Image& img, int x0, int y0, int w, int h, const render::Color& c) {
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) put(img, x, y, c);
}

// `text` from (x, y), its top-left corner, each font pixel `scale` x `scale` pixels;
// characters without a glyph are spaces.
void text(render::Image& img, int x, int y, const char* s, const render::Color& c, int scale = 1) {
  for (; *s != '\0'; ++s) {
    for (const Glyph& g : kFont)
      if (g.c == *s)
        for (int row = 0; row < 7; ++row)
          for (int col = 0; col < 5; ++col)
            if (g.rows[row] & (16 >> col))
              fill(img, x + scale * col, y + scale * row, scale, scale, c);
    x += 6 * scale;
  }
}

}  // namespace

void draw_legend(int fingers, double arrow_scale, render::Image& sheet) {
  const render::Color ink{0.15f, 0.15f, 0.17f}, paper{1.f, 1.f, 1.f};
  const int shown = std::min(fingers, 8);
  const int w = std::max(4 + shown * 30, 96), h = 46;
  const int x0 = 4, y0 = sheet.height - h - 4;
  fill(sheet, x0, y0, w, h, paper);
  for (int f = 0; f < shown; ++f) {
    fill(sheet, x0 + 4 + 30 * f, y0 + 4, 8, 8, finger_color(f));
    text(sheet, x0 + 14 + 30 * f, y0 + 5, ("f" + std::to_string(f + 1)).c_str(), ink);
  }
  fill(sheet, x0 + 4, y0 + 18, 16, 4, ink);  // thick: desired
  text(sheet, x0 + 24, y0 + 16, "desired", ink);
  fill(sheet, x0 + 4, y0 + 28, 16, 2, darker(ink));  // thin: measured
  text(sheet, x0 + 24, y0 + 25, "measured", ink);
  char scale[48];
  std::snprintf(scale, sizeof scale, "1 cm = %.2g N", 0.01 / arrow_scale);
  text(sheet, x0 + 4, y0 + 36, scale, ink);
}

void draw_caption(double t, const char* phase, render::Image& frame) {
  char caption[64];
  std::snprintf(caption, sizeof caption, "t = %.2f s  %s", t, phase);
  const int scale = 2, x0 = 8, y0 = 10;  // even: a snapshot panel halves it to scale 1
  const int w = scale * (6 * static_cast<int>(std::strlen(caption)) + 3), h = scale * 10;
  fill(frame, x0, y0, w, h, {1.f, 1.f, 1.f});
  text(frame, x0 + 2 * scale, y0 + 2 * scale, caption, {0.15f, 0.15f, 0.17f}, scale);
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
