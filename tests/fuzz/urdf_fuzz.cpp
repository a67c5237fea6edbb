// libFuzzer target: any bytes as a URDF, then every link of it as a finger's tip link from
// the root and from every other link as the palm, and every link's palm shapes. Must end
// in a LoadError or a problem named, or in a finger of 1 to 6 joints with finite, unit
// axes and a palm of finite shapes: never a crash, a hang or an allocation without end (a
// link that is its own ancestor once looped forever).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>

#include "handsim/scenario/load_error.h"
#include "urdf_hand.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim;
  if (size > 20000) return 0;  // bound the work per input
  std::optional<scenario::UrdfHand> hand;
  try {
    hand.emplace(std::string(reinterpret_cast<const char*>(data), size), "fuzz.urdf");
  } catch (const scenario::LoadError&) {
    return 0;
  }
  const std::vector<std::string> links = hand->link_names();
  if (links.size() > 50) return 0;
  for (const std::string& palm : links) {
    std::vector<model::LinkShape> shapes;
    std::vector<std::string> shape_links;
    if (hand->palm_shapes(palm, Eigen::Isometry3d::Identity(), 64, shapes, shape_links).empty()) {
      if (shapes.size() > 64 || shape_links.size() != shapes.size()) std::abort();
      for (const model::LinkShape& shape : shapes)
        if (!shape.position_F.allFinite() || !shape.rpy.allFinite()) std::abort();
    }
  }
  for (const std::string& palm : links)
    for (const std::string& tip : links) {
      model::FingerModel f;
      Eigen::Isometry3d tip_pose;
      scenario::UrdfHand::FingerSource source;
      if (!hand->finger(palm, tip, Eigen::Matrix3d::Identity(), f, tip_pose, source).empty())
        continue;
      if (f.dof() < 1 || f.dof() > model::kMaxJointsPerFinger) std::abort();
      if (source.joints.size() != f.joints.size() || source.links.size() != f.links.size())
        std::abort();
      if (f.links.size() != f.joints.size()) std::abort();
      for (const model::JointModel& j : f.joints)
        if (!j.anchor.allFinite() || !(std::abs(j.axis.norm() - 1) < 1e-9) || !(j.lower < j.upper))
          std::abort();
      for (const model::LinkModel& l : f.links)
        if (!(l.mass > 0) || !l.com.allFinite() || !l.inertia.allFinite() || l.shapes.empty())
          std::abort();
    }
  return 0;
}
