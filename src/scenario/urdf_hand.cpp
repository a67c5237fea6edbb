#include "urdf_hand.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "bounded_read.h"
#include "handsim/model/object_model.h"
#include "handsim/model/tolerances.h"
#include "handsim/scenario/load_error.h"
#include "mesh_file.h"

namespace handsim::scenario {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d vec(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

Isometry3d pose(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = vec(p.position);
  return T;
}

// urdfdom reports why a file does not parse through console_bridge, whose handler is
// process-wide: while one file is parsed, its messages are kept for the error.
class Collect final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) first = text;
  }
  std::string first;
};
std::mutex g_parse;

// "" if the XML text is within the bounds on depth, links and joints, else what is wrong,
// with its line. Scanned, not parsed: comments, CDATA, processing instructions and
// declarations are skipped, attribute values may hold '>' and '/'.
std::string xml_bounds_problem(const std::string& x) {
  const auto line_of = [&](std::size_t at) {
    return std::to_string(1 + std::count(x.begin(), x.begin() + static_cast<long>(at), '\n'));
  };
  const auto skip_past = [&](std::size_t at, const char* end) {
    const std::size_t e = x.find(end, at);
    return e == std::string::npos ? x.size() : e + std::strlen(end);
  };
  const auto name_is = [&](std::size_t at, const char* name) {
    const std::size_t n = std::strlen(name);
    return x.compare(at, n, name) == 0 &&
           (at + n >= x.size() || !std::isalnum(static_cast<unsigned char>(x[at + n])));
  };
  int depth = 0;
  long links = 0, joints = 0, elements = 0;
  for (std::size_t i = x.find('<'); i < x.size(); i = x.find('<', i)) {
    if (x.compare(i, 4, "<!--") == 0) {
      i = skip_past(i, "-->");
    } else if (x.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_past(i, "]]>");
    } else if (x.compare(i, 2, "<?") == 0) {
      i = skip_past(i, "?>");
    } else if (x.compare(i, 2, "<!") == 0) {
      i = skip_past(i, ">");
    } else if (x.compare(i, 2, "</") == 0) {
      --depth;
      i = skip_past(i, ">");
    } else {
      const std::size_t name = i + 1;
      std::size_t j = name;
      char quote = 0;
      for (; j < x.size() && (quote != 0 || x[j] != '>'); ++j)
        if (quote == 0 && (x[j] == '"' || x[j] == '\''))
          quote = x[j];
        else if (quote == x[j])
          quote = 0;
      const bool empty = j < x.size() && x[j - 1] == '/';
      if (depth == 1 && name_is(name, "link") && ++links > kMaxUrdfLinks)
        return "line " + line_of(i) + ": more than " + std::to_string(kMaxUrdfLinks) +
               " links (a hand has tens)";
      if (depth == 1 && name_is(name, "joint") && ++joints > kMaxUrdfJoints)
        return "line " + line_of(i) + ": more than " + std::to_string(kMaxUrdfJoints) +
               " joints (a hand has tens)";
      if (++elements > kMaxUrdfElements)
        return "line " + line_of(i) + ": more than " + std::to_string(kMaxUrdfElements) +
               " elements";
      if (!empty && ++depth > kMaxUrdfDepth)
        return "line " + line_of(i) + ": elements nested more than " +
               std::to_string(kMaxUrdfDepth) + " deep (a URDF is about 4)";
      i = j + 1;
    }
  }
  return "";
}

// Roll, pitch and yaw of R = Rz(yaw) Ry(pitch) Rx(roll).
Vector3d rpy(const Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
          std::atan2(R(1, 0), R(0, 0))};
}

}  // namespace

UrdfHand::UrdfHand(const std::filesystem::path& path) : path_(path.string()) { parse(nullptr); }

UrdfHand::UrdfHand(const std::string& xml, const std::string& name) : path_(name) { parse(&xml); }

std::vector<std::string> UrdfHand::link_names() const {
  std::vector<urdf::LinkSharedPtr> links;
  model_->getLinks(links);
  std::vector<std::string> names;
  for (const auto& l : links) names.push_back(l->name);
  return names;
}

// From the text if given, else from the file.
void UrdfHand::parse(const std::string* xml) {
  std::string text;
  if (xml == nullptr) {
    text = read_bounded(path_, kMaxUrdfBytes);
    xml = &text;
  } else if (xml->size() > kMaxUrdfBytes) {
    throw LoadError(path_ + ": more than " + std::to_string(kMaxUrdfBytes) + " bytes");
  }
  if (const std::string why = xml_bounds_problem(*xml); !why.empty())
    throw LoadError(path_ + ": " + why);
  Collect messages;
  {
    std::lock_guard<std::mutex> lock(g_parse);
    console_bridge::useOutputHandler(&messages);
    model_ = urdf::parseURDF(*xml);
    console_bridge::restorePreviousOutputHandler();
  }
  if (!model_)
    throw LoadError(path_ + ": not a URDF that parses" +
                    (messages.first.empty() ? std::string() : ": " + messages.first));
  if (const std::string why = tree_problem(); !why.empty()) {
    cut_cycles();
    throw LoadError(path_ + ": " + why);
  }
}

// urdfdom keeps one parent per link and does not look for loops: a link's second parent
// joint, or a loop of links, would be left out of the hand without a word.
std::string UrdfHand::tree_problem() const {
  std::map<std::string, std::string> parent_joint;  // child link -> joint
  for (const auto& [name, joint] : model_->joints_) {
    if (!joint) continue;
    const auto [it, fresh] = parent_joint.emplace(joint->child_link_name, name);
    if (!fresh)
      return "link '" + joint->child_link_name + "' is the child of joints '" + it->second +
             "' and '" + name + "'; a link has one parent";
  }
  for (const auto& [name, link] : model_->links_) {
    std::size_t up = 0;
    for (urdf::LinkConstSharedPtr l = link; l; l = l->getParent())
      if (++up > model_->links_.size())
        return "a closed loop of joints through link '" + name + "'";
  }
  return "";
}

// urdfdom's links hold their children by shared pointers: a loop of links (which it
// accepts, and parse() refuses) would keep itself alive. Cutting every link's children
// frees any model.
void UrdfHand::cut_cycles() {
  for (auto& [name, link] : model_->links_) {
    link->child_links.clear();
    link->child_joints.clear();
  }
}

UrdfHand::~UrdfHand() {
  if (model_) cut_cycles();
}

std::string UrdfHand::collision_shapes(const urdf::Link& l, const Isometry3d& T,
                                       std::vector<model::LinkShape>& shapes) const {
  for (const urdf::CollisionSharedPtr& col : l.collision_array) {
    if (!col || !col->geometry) continue;
    const Isometry3d G = T * pose(col->origin);
    model::LinkShape shape;
    shape.position_F = G.translation();
    shape.rpy = rpy(G.linear());
    switch (col->geometry->type) {
      case urdf::Geometry::BOX: {
        shape.kind = model::ShapeKind::kBox;
        shape.size = vec(static_cast<const urdf::Box&>(*col->geometry).dim);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*col->geometry);
        shape.kind = model::ShapeKind::kCylinder;
        shape.size = Vector3d(c.radius, c.length, 0);
        break;
      }
      case urdf::Geometry::SPHERE:
        shape.kind = model::ShapeKind::kSphere;
        shape.size = Vector3d(static_cast<const urdf::Sphere&>(*col->geometry).radius, 0, 0);
        break;
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*col->geometry);
        const std::string where =
            "link '" + l.name + "': mesh '" + m.filename + "' (" + path_ + ")";
        std::string file = m.filename;
        if (file.rfind("file://", 0) == 0) file = file.substr(7);
        if (file.find("://") != std::string::npos)
          return where + ": only paths, absolute or relative to the URDF, are read (not " +
                 file.substr(0, file.find("://") + 3) + " URIs)";
        std::filesystem::path mesh_path(file);
        if (mesh_path.is_relative())
          mesh_path = std::filesystem::path(path_).parent_path() / mesh_path;
        std::error_code ec;
        if (!std::filesystem::exists(mesh_path, ec)) return where + ": no such file";
        if (!std::filesystem::is_regular_file(mesh_path, ec))
          return where + ": not a regular file (a mesh is an .obj or .stl file)";
        try {
          shape.mesh = read_mesh_file(mesh_path, 1.0);
        } catch (const LoadError& e) {
          return where + ": " + e.what();
        }
        for (Vector3d& v : shape.mesh.vertices) v = v.cwiseProduct(vec(m.scale));
        if (const std::string why = model::mesh_problem(shape.mesh); !why.empty())
          return where + ": " + why;
        shape.kind = model::ShapeKind::kMesh;
        break;
      }
    }
    shapes.push_back(shape);
  }
  return "";
}

std::string UrdfHand::palm_shapes(const std::string& palm, const Isometry3d& palm_pose,
                                  std::size_t max_shapes, std::vector<model::LinkShape>& shapes,
                                  std::vector<std::string>& shape_links) const {
  const std::string root = palm.empty() ? model_->getRoot()->name : palm;
  const urdf::LinkConstSharedPtr link = model_->getLink(root);
  if (!link) return "no link '" + root + "' in " + path_;
  shapes.clear();
  shape_links.clear();
  // The palm and what hangs from it by fixed joints, depth first (a tree: parse() refused
  // loops and second parents).
  std::vector<std::pair<urdf::LinkConstSharedPtr, Isometry3d>> open{{link, palm_pose}};
  while (!open.empty()) {
    const auto [l, T] = open.back();
    open.pop_back();
    if (const std::string why = collision_shapes(*l, T, shapes); !why.empty()) return why;
    if (shapes.size() > max_shapes)
      return "more than " + std::to_string(max_shapes) + " collision shapes on the palm '" + root +
             "' and the links fixed to it, at link '" + l->name + "' (" + path_ + ")";
    shape_links.resize(shapes.size(), l->name);
    for (const urdf::JointSharedPtr& j : l->child_joints)
      if (j && j->type == urdf::Joint::FIXED)
        if (const urdf::LinkConstSharedPtr child = model_->getLink(j->child_link_name))
          open.emplace_back(child, T * pose(j->parent_to_joint_origin_transform));
  }
  return "";
}

std::string UrdfHand::finger(const std::string& palm, const std::string& tip_link,
                             const Matrix3d& palm_rotation, model::FingerModel& f,
                             Isometry3d& tip_link_pose, FingerSource& source) const {
  const std::string root = palm.empty() ? model_->getRoot()->name : palm;
  if (!model_->getLink(root)) return "no link '" + root + "' in " + path_;
  urdf::LinkConstSharedPtr tip = model_->getLink(tip_link);
  if (!tip) return "no link '" + tip_link + "' in " + path_;
  // The chain, from the tip up to the palm.
  std::vector<urdf::LinkConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = tip; l->name != root; l = l->getParent()) {
    if (!l->getParent() || !l->parent_joint)
      return "link '" + tip_link + "' does not hang from the palm '" + root + "' in " + path_;
    chain.push_back(l);
  }
  std::reverse(chain.begin(), chain.end());  // palm side first
  // Each link's frame in the palm's at zero angles, turned into world axes.
  Isometry3d T = Isometry3d::Identity();
  T.linear() = palm_rotation;
  f.joints.clear();
  f.links.clear();
  source = {};
  for (const urdf::LinkConstSharedPtr& l : chain) {
    const urdf::JointConstSharedPtr j = l->parent_joint;
    T = T * pose(j->parent_to_joint_origin_transform);
    const std::string where = "joint '" + j->name + "' of " + path_;
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      if (static_cast<int>(f.joints.size()) == model::kMaxJointsPerFinger)
        return "more than " + std::to_string(model::kMaxJointsPerFinger) +
               " revolute joints from the palm to '" + tip_link + "' (" + where + ")";
      model::JointModel jm;
      jm.anchor = T.translation();
      const Vector3d axis = vec(j->axis);
      if (!(axis.norm() > model::kMinAxisNorm)) return "no axis (" + where + ")";
      jm.axis = (T.linear() * axis).normalized();
      if (j->type == urdf::Joint::REVOLUTE) {
        if (!j->limits) return "a revolute joint without limits (" + where + ")";
        jm.lower = std::max(j->limits->lower, -M_PI);
        jm.upper = std::min(j->limits->upper, M_PI);
        if (!(jm.lower < jm.upper)) return "its limits leave no motion (" + where + ")";
      } else {
        jm.lower = -M_PI;
        jm.upper = M_PI;
      }
      if (!j->limits || !(j->limits->effort > 0))
        return "an effort limit that is not positive (" + where + ")";
      jm.torque_limit = j->limits->effort;
      f.joints.push_back(jm);
      f.links.emplace_back();
      f.links.back().mass = 0;
      source.joints.push_back(j->name);
      source.links.emplace_back();
      source.shapes.emplace_back();
    } else if (j->type != urdf::Joint::FIXED) {
      const char* kind = j->type == urdf::Joint::PRISMATIC  ? "prismatic"
                         : j->type == urdf::Joint::FLOATING ? "floating"
                         : j->type == urdf::Joint::PLANAR   ? "planar"
                                                            : "of an unknown type";
      return std::string("a ") + kind +
             " joint; a finger's joints are revolute, continuous or fixed (" + where + ")";
    } else if (f.joints.empty()) {
      continue;  // fixed to the palm: not part of the moving finger
    }
    if (f.joints.empty()) continue;
    // The link joins the last revolute joint's link: its mass and its shapes.
    model::LinkModel& link = f.links.back();
    std::string& names = source.links.back();
    names += (names.empty() ? "" : " + ") + l->name;
    if (l->inertial) {
      const urdf::Inertial& in = *l->inertial;
      if (!(in.mass > 0)) return "link '" + l->name + "' has no mass (" + path_ + ")";
      Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      if (const std::string why = model::inertia_problem(I); !why.empty())
        return "link '" + l->name + "': inertia " + why + " (" + path_ + ")";
      const Isometry3d C = T * pose(in.origin);
      const Matrix3d I_F = C.linear() * I * C.linear().transpose();
      // Combined about the new centre of mass (parallel axes).
      const double m0 = link.mass, m = m0 + in.mass;
      const Vector3d c = (m0 * link.com + in.mass * C.translation()) / m;
      auto shift = [](double mass, const Vector3d& d) {
        return Matrix3d(mass * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose()));
      };
      const Matrix3d I0 = m0 > 0 ? link.inertia : Matrix3d::Zero();
      link.inertia = I0 + shift(m0, link.com - c) + I_F + shift(in.mass, C.translation() - c);
      link.com = c;
      link.mass = m;
    }
    if (const std::string why = collision_shapes(*l, T, link.shapes); !why.empty()) return why;
    source.shapes.back().resize(link.shapes.size(), l->name);
  }
  if (f.joints.empty())
    return "no revolute joint from the palm '" + root + "' to '" + tip_link + "' in " + path_;
  for (std::size_t k = 0; k < f.links.size(); ++k) {
    model::LinkModel& link = f.links[k];
    if (!(link.mass > 0))
      return "the links moved by revolute joint " + std::to_string(k + 1) + " toward '" + tip_link +
             "' have no mass (" + path_ + ")";
    if (link.shapes.empty()) {  // nothing to collide with: a point of its mass
      model::LinkShape point;
      point.kind = model::ShapeKind::kSphere;
      point.size = Vector3d(1e-3, 0, 0);
      point.position_F = link.com;
      link.shapes.push_back(point);
    }
  }
  tip_link_pose = T;
  return "";
}

}  // namespace handsim::scenario
