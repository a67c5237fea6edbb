#include "replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "base64.h"
#include "handsim/scenario/scene_view.h"

namespace handsim::scenario {
namespace {

using Json = nlohmann::ordered_json;

const char* kind_name(render::Shape::Kind k) {
  switch (k) {
    case render::Shape::Kind::kBox:
      break;
    case render::Shape::Kind::kSphere:
      return "sphere";
    case render::Shape::Kind::kCapsule:
      return "capsule";
    case render::Shape::Kind::kCylinder:
      return "cylinder";
    case render::Shape::Kind::kMesh:
      return "mesh";
  }
  return "box";
}

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

}  // namespace

ReplayRecorder::ReplayRecorder(const Scenario& sc, const sim::World& world,
                               const model::Sensors& sensors)
    : sc_(sc) {
  control::ControlOutput idle;
  idle.fingers.resize(sc.world.fingers.size());
  // Room for each finger's two arrows, which describe() adds once it touches.
  scene_.arrows.reserve(2 * sc.world.fingers.size());
  describe(world, sensors, idle, 0, 1.0, scene_);
  Json shapes = Json::array();
  for (const render::Shape& s : scene_.shapes) {
    Json j{{"kind", kind_name(s.kind)}, {"size", vec(s.size)}, {"color", hex(s.color)}};
    if (s.kind == render::Shape::Kind::kMesh && s.vertices && s.triangles) {
      Json vertices = Json::array(), triangles = Json::array();
      for (const Eigen::Vector3d& v : *s.vertices)
        for (int i = 0; i < 3; ++i) vertices.push_back(static_cast<float>(v(i)));
      for (const auto& tri : *s.triangles)
        for (int i : tri) triangles.push_back(i);
      j["vertices"] = std::move(vertices);
      j["triangles"] = std::move(triangles);
    }
    shapes.push_back(std::move(j));
  }
  shapes_json_ = shapes.dump();
  shapes_ = scene_.shapes.size();
  fingers_ = sc.world.fingers.size();
  const auto periods = static_cast<std::size_t>(std::max(0L, sc.control_periods()));
  t_.reserve(periods);
  phase_.reserve(periods);
  poses_.reserve(periods * shapes_ * 7);
  forces_.reserve(periods * fingers_ * kForceFloats);
}

void ReplayRecorder::record(const sim::World& world, const model::Sensors& s,
                            const control::ControlOutput& out) {
  // The shapes' poses as the frames would draw them; the same shapes every period.
  describe(world, s, out, 0, 1.0, scene_);
  if (scene_.shapes.size() != shapes_)
    throw std::logic_error("replay: the scene's shapes changed during the run");
  t_.push_back(world.time());
  phase_.push_back(static_cast<unsigned char>(out.phase));
  for (const render::Shape& shape : scene_.shapes) {
    const Eigen::Vector3d p = shape.pose_W.translation();
    const Eigen::Quaterniond q(shape.pose_W.linear());
    for (double v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()})
      poses_.push_back(static_cast<float>(v));
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t f = 0; f < fingers_; ++f) {
    const model::FingerSensors& fs = s.fingers[f];
    const control::FingerCommand& cmd = out.fingers[f];
    const Eigen::Vector3d desired =
        cmd.has_desired_force ? cmd.desired_force_W : Eigen::Vector3d::Constant(kNaN);
    for (const Eigen::Vector3d* v : {&fs.contact_point_W, &desired, &fs.force_W})
      for (int i = 0; i < 3; ++i) forces_.push_back(static_cast<float>((*v)(i)));
    forces_.push_back(fs.in_contact ? 1.f : 0.f);
    for (int i = 0; i < 3; ++i) forces_.push_back(static_cast<float>(fs.normal_W(i)));
    if (fs.in_contact) {
      largest_force_ = std::max(largest_force_, fs.force_W.norm());
      if (cmd.has_desired_force) largest_force_ = std::max(largest_force_, desired.norm());
    }
  }
}

std::string ReplayRecorder::json(double arrow_scale) const {
  if (arrow_scale <= 0) arrow_scale = arrow_scale_for(sc_.render.arrow_scale, largest_force_);
  // The small members through the JSON library; the arrays, base64 (nothing in it to
  // escape), appended as they are.
  Json fingers = Json::array();
  for (std::size_t f = 0; f < fingers_; ++f)
    fingers.push_back(
        {{"name", "f" + std::to_string(f + 1)}, {"color", hex(finger_color(static_cast<int>(f)))}});
  Json cameras = Json::array();
  for (const render::Camera& c : sc_.render.cameras)
    cameras.push_back({{"name", c.name},
                       {"position", vec(c.position_W)},
                       {"target", vec(c.target_W)},
                       {"fov_deg", c.fov_deg}});
  std::string o = "{\"format\":\"handsim-replay 1\",\"scenario\":" + Json(sc_.name).dump();
  o += ",\"periods\":" + std::to_string(t_.size());
  o += ",\"period_s\":" + Json(sc_.control.period).dump();
  o += ",\"phases\":" + Json(control::kPhaseNames).dump();
  o += ",\"shapes\":" + shapes_json_;
  o += ",\"object\":" + std::to_string(object_);
  o += ",\"fingers\":" + fingers.dump();
  o += ",\"arrow_scale\":" + Json(arrow_scale).dump();
  o += ",\"friction\":" + Json(sc_.world.object.friction).dump();
  o += ",\"cone_length\":" + Json(kConeLength).dump();
  o += ",\"cameras\":" + cameras.dump();
  // The arrays straight into the text, which is sized for them first.
  const std::pair<const char*, std::pair<const void*, std::size_t>> arrays[] = {
      {"t", {t_.data(), t_.size() * sizeof(double)}},
      {"phase", {phase_.data(), phase_.size()}},
      {"poses", {poses_.data(), poses_.size() * sizeof(float)}},
      {"forces", {forces_.data(), forces_.size() * sizeof(float)}}};
  std::size_t size = o.size() + 2;
  for (const auto& [name, array] : arrays)
    size += std::strlen(name) + 6 + base64_size(array.second);
  o.reserve(size);
  for (const auto& [name, array] : arrays) {
    o += std::string(",\"") + name + "\":\"";
    append_base64(o, array.first, array.second);
    o += '"';
  }
  o += "}\n";
  return o;
}

}  // namespace handsim::scenario
