// Private to the scenario layer: a hand from a URDF file (urdfdom). Each finger is the
// chain of joints from the palm to a tip link that the scene names; fixed joints are
// folded into the links they join, and the chain's links become the finger's links with
// their collision shapes and mass properties (model::LinkModel).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "handsim/model/hand_model.h"

namespace urdf {
class ModelInterface;
class Link;
}  // namespace urdf

namespace handsim::scenario {

// At most this much of a URDF is parsed: a hand is tens of kilobytes, tens of links, a few
// levels of elements deep. urdfdom's XML parser recurses once per level.
inline constexpr std::size_t kMaxUrdfBytes = 4u << 20;
inline constexpr int kMaxUrdfDepth = 32;
inline constexpr long kMaxUrdfLinks = 512;
inline constexpr long kMaxUrdfJoints = 512;
inline constexpr long kMaxUrdfElements = 100'000;

class UrdfHand {
 public:
  // Where a finger's values came from: the URDF element behind each item of the YAML
  // hand's lists, for messages.
  struct FingerSource {
    std::vector<std::string> joints;  // joints[k]: the revolute joint's name
    std::vector<std::string> links;   // links[k]: the URDF links folded into it, "a + b"
    std::vector<std::vector<std::string>> shapes;  // links[k].shapes[s]: its URDF link
  };

  // Reads and parses `path`. Throws LoadError ("PATH: ...", with urdfdom's own message)
  // if it does not parse, or is larger, deeper or holds more links or joints than the
  // bounds above.
  explicit UrdfHand(const std::filesystem::path& path);
  // The same from a file's text, named `name` in messages.
  UrdfHand(const std::string& xml, const std::string& name);
  ~UrdfHand();
  // The names of its links, for tests and fuzzing.
  std::vector<std::string> link_names() const;

  // Fills `f`'s joints and links with the chain from link `palm` ("" for the URDF's root)
  // to `tip_link`, in the palm's frame turned by `palm_rotation` (world axes), and sets
  // `tip_link_pose` to the tip link's frame in those axes at zero angles. Returns "" or
  // what is wrong, naming the URDF element: no such link, a chain that does not reach the
  // palm, a joint that is not revolute, continuous or fixed, more than 6 joints or none,
  // a link without mass or with an impossible inertia, a collision mesh that cannot be
  // read or is not a closed convex solid, an effort limit that is not positive. Collision
  // meshes are read from paths relative to the URDF's directory, at their scale.
  // `source` gets the element behind each joint, link and shape.
  std::string finger(const std::string& palm, const std::string& tip_link,
                     const Eigen::Matrix3d& palm_rotation, model::FingerModel& f,
                     Eigen::Isometry3d& tip_link_pose, FingerSource& source) const;

  // Fills `shapes` with the collision shapes of link `palm` ("" for the root) and of the
  // links fixed to it (through fixed joints only), in world axes for the palm at
  // `palm_pose`, and `shape_links` with the URDF link of each. Returns "" or what is
  // wrong, as finger() does; more than `max_shapes` shapes is wrong.
  std::string palm_shapes(const std::string& palm, const Eigen::Isometry3d& palm_pose,
                          std::size_t max_shapes, std::vector<model::LinkShape>& shapes,
                          std::vector<std::string>& shape_links) const;

  const std::string& path() const { return path_; }

 private:
  void parse(const std::string* xml);
  std::string tree_problem() const;  // "" or a link with two parents, or a loop
  void cut_cycles();
  // Appends link l's collision shapes, with l's frame at T, to `shapes`.
  std::string collision_shapes(const urdf::Link& l, const Eigen::Isometry3d& T,
                               std::vector<model::LinkShape>& shapes) const;
  std::string path_;
  std::shared_ptr<urdf::ModelInterface> model_;
};

}  // namespace handsim::scenario
