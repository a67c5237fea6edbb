#include "handsim/sim/world.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <ode/ode.h>
#include <Eigen/Cholesky>

namespace handsim::sim {

using model::FingerKinematics;
using model::FingerModel;
using model::FingerSensors;
using model::JointModel;
using model::JointVector;
using model::kMaxJointsPerFinger;
using model::Knuckle;
using model::LinkModel;
using model::ObjectModel;
using model::PhysicsModel;
using model::Sensors;
using model::ShapeKind;
using model::Stepper;
using model::SupportModel;
using model::WorldModel;

namespace {

// ODE's messages (warnings such as "LCP internal error, s <= 0", which its Dantzig solver
// prints for degenerate contact sets) are counted, not printed: the run's summary reports
// them. ODE's handler is process-wide, so the count is too.
std::atomic<long> g_ode_messages{0};
void count_message(int, const char*, va_list) { g_ode_messages.fetch_add(1); }

// ODE's library state is per process: initialise it once, close it at exit.
void ensure_ode() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&count_message);
    std::atexit([] { dCloseODE(); });
  });
  if (!dCheckConfiguration("ODE_double_precision"))
    throw std::runtime_error("ODE is not built in double precision (libode-dev is required)");
}

using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJointsPerFinger,
                                  kMaxJointsPerFinger>;

// Feedback storage: contact joints point into it during a step, so it never reallocates.
constexpr int kMaxContacts = 128;

enum class GeomKind { kSupport, kObject, kPalm, kTip, kLink };
struct GeomTag {
  GeomKind kind;
  int finger;    // -1 for support, object and palm
  int link = 0;  // the finger's link (the tip is on its last)
};

// What a contact is between, for the sensors.
enum class ContactPair { kObject, kFingerSupport, kFingerFinger };

// Who a geom belongs to, for the exclusion table: 0 the object, 1 the support, 2 the
// palm, 3 + f finger f.
int owner(const GeomTag& t) {
  switch (t.kind) {
    case GeomKind::kObject:
      return 0;
    case GeomKind::kSupport:
      return 1;
    case GeomKind::kPalm:
      return 2;
    case GeomKind::kTip:
    case GeomKind::kLink:
      break;
  }
  return 3 + t.finger;
}

// ODE's rotation matrices are 3x4, row-major.
void fill(dMatrix3 m, const Eigen::Matrix3d& R) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[4 * i + j] = R(i, j);
    m[4 * i + 3] = 0;
  }
}
void set_rotation(dBodyID b, const Eigen::Matrix3d& R) {
  dMatrix3 m;
  fill(m, R);
  dBodySetRotation(b, m);
}
void set_offset_rotation(dGeomID g, const Eigen::Matrix3d& R) {
  dMatrix3 m;
  fill(m, R);
  dGeomSetOffsetRotation(g, m);
}

Eigen::Vector3d vec(const dReal* v) { return {v[0], v[1], v[2]}; }

// Speed of the tip's material point at p over the object's, along the contact plane.
double tangential_slip(dBodyID tip, dBodyID object, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& n) {
  dVector3 v_tip, v_object;
  dBodyGetPointVel(tip, p.x(), p.y(), p.z(), v_tip);
  dBodyGetPointVel(object, p.x(), p.y(), p.z(), v_object);
  const Eigen::Vector3d rel = vec(v_tip) - vec(v_object);
  return (rel - n.dot(rel) * n).norm();
}

// The support, the object and the fingers meet each other; the support never meets
// itself. The space tests these bits before any bounding box. The object's geoms carry
// kObjectBit where the fingers meet them and kObjectBaseBit where the support does: one
// geom for both, except for a mesh (Impl::create_object_geoms()).
constexpr unsigned long kObjectBit = 1, kFingerBit = 2, kSupportBit = 4, kObjectBaseBit = 8,
                        kPalmBit = 16;
void set_bits(dGeomID g, unsigned long category, unsigned long collide) {
  dGeomSetCategoryBits(g, category);
  dGeomSetCollideBits(g, collide);
}

// Keeps `wanted` of the first n contacts, spread over the patch: ODE's first, then each
// time the one farthest from those kept. ODE lists a patch's contacts in an order of its
// own (a cylinder on a face: around its rim), and its first few can all lie on one side,
// which rocks the object. A farther contact must be farther by a margin: a square's
// corners tie, and a rounding-level change of the state must not flip the choice. Returns
// how many are kept, at the front.
int keep_spread(std::array<dContactGeom, 8>& c, int n, int wanted) {
  if (n <= wanted) return n;
  constexpr double kMargin = 1e-6;  // relative, on squared distances
  for (int k = 1; k < wanted; ++k) {
    int best = k;
    double best_d = -1;
    for (int i = k; i < n; ++i) {
      double d = HUGE_VAL;  // to the nearest contact kept so far
      for (int j = 0; j < k; ++j) d = std::min(d, (vec(c[i].pos) - vec(c[j].pos)).squaredNorm());
      if (d > best_d * (1 + kMargin)) {
        best_d = d;
        best = i;
      }
    }
    std::swap(c[k], c[best]);
  }
  return wanted;
}

// Rotation taking z to the unit vector d (ODE capsules lie along their local z).
Eigen::Matrix3d z_to(const Eigen::Vector3d& d) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
}

}  // namespace

// Owns the ODE objects: a constructor that throws halfway still frees what it made.
struct World::Impl {
  ~Impl();
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dGeomID support = nullptr;
  dBodyID object = nullptr;
  dGeomID object_geom = nullptr;
  dGeomID object_base_geom = nullptr;  // a mesh's triangles, for the support
  // Convex meshes' data, which their geoms point into (one per convex geom).
  struct ConvexData {
    std::vector<dReal> planes, points;
    std::vector<unsigned> polygons;
  };
  std::vector<std::unique_ptr<ConvexData>> convex;
  // A mesh object's points and triangles, which its triangle mesh points into.
  std::vector<dReal> mesh_points;
  std::vector<dTriIndex> mesh_indices;
  dTriMeshDataID mesh_data = nullptr;
  struct Finger {
    // bodies[0] is null with a universal knuckle: link 1 has no body then.
    std::array<dBodyID, kMaxJointsPerFinger> bodies{};
    // Hinges; with a universal knuckle joints[0] is the universal joint (ODE's axis 1 is
    // joint 2, fixed in link 2; axis 2 is joint 1, fixed in the world) and joints[1] is
    // null.
    std::array<dJointID, kMaxJointsPerFinger> joints{};
    bool universal = false;
    JointVector torque;   // feed-forward, within the torque limits
    JointVector applied;  // this step's: feed-forward and PD, within the limits
    // The servo's PD (set_servo(), servo_pd()).
    JointVector q_ref, qd_ref;
    double kp = 0, kd = 0;
    // Per body (link k; none for link 1 of a universal knuckle): mass, and inertia about
    // the centre of mass in the body's axes.
    std::array<double, kMaxJointsPerFinger> mass{};
    std::array<Eigen::Matrix3d, kMaxJointsPerFinger> inertia_B;
    // M + h kd I at the servo's last set_servo(), factored (servo_pd()).
    Eigen::LDLT<JointMatrix> spd;
    // Body origin (the centre of mass) in the link's frame at zero angles.
    std::array<Eigen::Vector3d, kMaxJointsPerFinger> com_F;
    int dof = 0;
  };
  std::vector<Finger> fingers;
  std::vector<GeomTag> tags;  // sized before any geom points into it

  // One physics step's contacts.
  struct ContactRecord {
    ContactPair pair;
    GeomKind kind;  // with the object: kTip, kLink or kSupport, what touches it
    int finger;
    bool object_is_body1;
    Eigen::Vector3d point_W, normal_W;  // normal into the object
    dGeomID g1, g2;
    double mu;
    Eigen::Vector3d contact_normal_W;  // ODE's
  };
  std::array<dJointFeedback, kMaxContacts> feedback{};
  std::array<ContactRecord, kMaxContacts> records{};
  int num_contacts = 0;
  // The last step's pairs of geoms in contact, for the friction direction of the next
  // (friction_axis()), and the sum of each pair's tangential forces (its axis matters, not
  // its sign).
  struct LastContact {
    dGeomID g1, g2;
    Eigen::Vector3d tangential_W;
    double ratio;  // |tangential| / (mu x normal), the pair's sums
  };
  std::array<LastContact, kMaxContacts> last{};
  int num_last = 0;
  // The last step's contacts one by one: their geoms, point and normal force, which a
  // contact of this step that matches one bounds its friction with (friction_bound()).
  struct LastPoint {
    dGeomID g1, g2;
    Eigen::Vector3d point_W;
    double normal;  // N
  };
  std::array<LastPoint, kMaxContacts> last_points{};
  int num_last_points = 0;
  // This step's contacts as created, for a second solve (recreate_contacts()).
  std::array<dContact, kMaxContacts> defs{};
  // Each contact's friction bound in newtons in this step's solves (next_bound()): the
  // last solve's (-1: ODE's coefficient), and the one before that was in newtons, with
  // mu N - bound in it.
  struct FrictionBound {
    double used = -1, previous = -1, previous_gap = 0;
  };
  std::array<FrictionBound, kMaxContacts> bounds{};
  // Every body's state and force accumulators before the step, to solve it again from.
  struct BodyState {
    dVector3 p, v, w, f, t;
    dQuaternion q;
  };
  std::vector<dBodyID> bodies;   // the object and every finger body, filled once
  std::vector<BodyState> saved;  // sized with `bodies`
  long resolved_steps = 0;       // steps solved again for their friction bounds
  long unresolved_steps = 0;     // ... and still off after the last solve
  // Over the run: the largest tangential force of a pair of geoms over mu x its normal force.
  double max_friction_ratio = 0;
  int dropped = 0;
  long capped = 0;
  // Sums over the physics steps of the current control period.
  Eigen::Vector3d support_sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> finger_sum;  // sized once

  dReal soft_erp = 0.2, soft_cfm = 1e-5;
  const WorldModel* model = nullptr;
  // excluded[a * owners + b]: owners a and b pass through each other (owner()).
  std::vector<char> excluded;
  int owners = 0;
  // Per finger: its last link jointed to the world (the first body's), which the palm
  // does not meet.
  std::vector<int> palm_adjacent;

  // The object's geoms on its body, in its frame (centre of mass at the origin, z up:
  // ODE's cylinders and capsules lie along their local z). A mesh is two: a convex geom
  // for the fingers (one contact on a face, its normal the face's) and a triangle mesh for
  // the support (a convex geom gets one contact against a box, and an object standing on
  // one point rocks; a triangle mesh gets the corners of its base).
  void create_object_geoms(const ObjectModel& o, const model::ObjectGeometry& geometry,
                           GeomTag* tag) {
    auto attach = [&](dGeomID g, unsigned long category, unsigned long collide) {
      dGeomSetBody(g, object);
      dGeomSetData(g, tag);
      set_bits(g, category, collide);
      return g;
    };
    if (o.shape != ShapeKind::kMesh) {
      object_geom = attach(create_shape(o.shape, model::shape_size(o), o.mesh),
                           kObjectBit | kObjectBaseBit, kFingerBit | kPalmBit | kSupportBit);
      return;
    }
    const model::ConvexMesh centred{geometry.mesh_vertices_O(), o.mesh.triangles};
    object_geom = attach(create_convex(centred), kObjectBit, kFingerBit | kPalmBit);
    for (const Eigen::Vector3d& v : centred.vertices)
      mesh_points.insert(mesh_points.end(), {v.x(), v.y(), v.z()});
    for (const auto& t : o.mesh.triangles)
      for (int i : t) mesh_indices.push_back(static_cast<dTriIndex>(i));
    mesh_data = dGeomTriMeshDataCreate();
    dGeomTriMeshDataBuildDouble(mesh_data, mesh_points.data(), 3 * sizeof(dReal),
                                static_cast<int>(centred.vertices.size()), mesh_indices.data(),
                                static_cast<int>(mesh_indices.size()), 3 * sizeof(dTriIndex));
    object_base_geom = attach(dCreateTriMesh(space, mesh_data, nullptr, nullptr, nullptr),
                              kObjectBaseBit, kSupportBit);
  }

  // A geom of a shape in its own frame: `size` as model::LinkShape's, `mesh` for a mesh.
  dGeomID create_shape(ShapeKind kind, const Eigen::Vector3d& size, const model::ConvexMesh& mesh) {
    switch (kind) {
      case ShapeKind::kBox:
        return dCreateBox(space, size.x(), size.y(), size.z());
      case ShapeKind::kCylinder:
        return dCreateCylinder(space, size.x(), size.y());
      case ShapeKind::kSphere:
        return dCreateSphere(space, size.x());
      case ShapeKind::kCapsule:
        return dCreateCapsule(space, size.x(), size.y());
      case ShapeKind::kMesh:
        break;
    }
    return create_convex(mesh);
  }

  // A convex geom of a mesh in its own frame.
  dGeomID create_convex(const model::ConvexMesh& mesh) {
    auto data = std::make_unique<ConvexData>();
    for (const Eigen::Vector3d& v : mesh.vertices)
      data->points.insert(data->points.end(), {v.x(), v.y(), v.z()});
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d& p = mesh.vertices[t[0]];
      const Eigen::Vector3d n =
          (mesh.vertices[t[1]] - p).cross(mesh.vertices[t[2]] - p).normalized();
      data->planes.insert(data->planes.end(), {n.x(), n.y(), n.z(), n.dot(p)});
      data->polygons.push_back(3);  // a count, then the indices
      for (int i : t) data->polygons.push_back(static_cast<unsigned>(i));
    }
    dGeomID g = dCreateConvex(space, data->planes.data(),
                              static_cast<unsigned>(mesh.triangles.size()), data->points.data(),
                              static_cast<unsigned>(mesh.vertices.size()), data->polygons.data());
    convex.push_back(std::move(data));
    return g;
  }

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    static_cast<Impl*>(data)->collide(a, b);
  }

  // ODE's friction is a pyramid: with Approx1 each of two axes takes up to mu x normal
  // force, so along a diagonal the tangential force reaches sqrt(2) mu N. Turning the
  // axes each step bounds the force by the cone instead:
  // - A sliding contact (its pair of geoms at its friction limit at the last step, and
  //   slipping now) gets its first axis along its slip and no friction across it (mu2 =
  //   0): Coulomb's sliding friction, mu N against the slip, which a push across the slip
  //   turns. Per contact: the points of a turning patch slip each their own way.
  // - A sticking one gets its first axis along the tangential force that its pair carried
  //   at the last step, and mu on both axes: where the force does not turn it lies along
  //   the first axis, whose bound is the cone's, and the second carries only what it
  //   turned by in one step. The pair's force, not the contact's own: ODE splits a patch's
  //   load among its contacts unevenly from step to step, contacts whose axes fan out
  //   hold more together than their cone, and they build twists nothing outside asked for.
  // - A new pair, or one that carried no tangential force, gets a fixed axis.
  // Sliding needs the limit as well as the slip: on the slip alone, the fingertip of
  // scenes/finger_press.yaml, at a third of its cone, was taken for sliding at nearly
  // every step, and with no friction across its slip it crept on.
  struct Friction {
    Eigen::Vector3d axis;
    bool sliding;
  };
  static constexpr double kSlidingSpeed = 1e-5;  // m/s
  static constexpr double kAtLimit = 0.95;       // of mu x normal force
  Friction friction_axis(const dContactGeom& g, dBodyID b1, dBodyID b2,
                         const Eigen::Vector3d& n) const {
    const LastContact* pair = nullptr;
    for (int i = 0; i < num_last && !pair; ++i)
      if ((last[i].g1 == g.g1 && last[i].g2 == g.g2) || (last[i].g1 == g.g2 && last[i].g2 == g.g1))
        pair = &last[i];
    if (!pair) return {n.unitOrthogonal(), false};
    if (pair->ratio >= kAtLimit) {
      const Eigen::Vector3d p = vec(g.pos);
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      dVector3 u;
      if (b1) {
        dBodyGetPointVel(b1, p.x(), p.y(), p.z(), u);
        v += vec(u);
      }
      if (b2) {
        dBodyGetPointVel(b2, p.x(), p.y(), p.z(), u);
        v -= vec(u);
      }
      const Eigen::Vector3d slip = v - n.dot(v) * n;
      if (slip.norm() > kSlidingSpeed) return {slip.normalized(), true};
    }
    const Eigen::Vector3d t = pair->tangential_W - n.dot(pair->tangential_W) * n;
    if (t.norm() > 1e-9) return {t.normalized(), false};  // N
    return {n.unitOrthogonal(), false};
  }

  // After a step: what friction_axis() needs of it, and the run's largest friction ratio
  // per pair of geoms. A pair's contacts are consecutive (one dCollide() each), with
  // their geoms in one order, so their forces on the joints' first bodies add up.
  void remember_contacts() {
    num_last = 0;
    num_last_points = num_contacts;
    for (int first = 0; first < num_contacts;) {
      int end = first;
      Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
      double sum_normal = 0;
      for (; end < num_contacts && records[end].g1 == records[first].g1 &&
             records[end].g2 == records[first].g2;
           ++end) {
        // f1 is the force on the joint's first body, whichever geom's that is.
        const Eigen::Vector3d f = vec(feedback[end].f1);
        const Eigen::Vector3d& n = records[end].contact_normal_W;
        sum_t += f - n.dot(f) * n;
        sum_normal += std::abs(n.dot(f));
        last_points[end] = {records[end].g1, records[end].g2, records[end].point_W,
                            std::abs(n.dot(f))};
      }
      // Below a millinewton of normal force the ratio is the solver's noise.
      const double mu = records[first].mu;
      const double ratio = mu > 0 && sum_normal > 1e-3 ? sum_t.norm() / (mu * sum_normal) : 0;
      last[num_last++] = {records[first].g1, records[first].g2, sum_t, ratio};
      max_friction_ratio = std::max(max_friction_ratio, ratio);
      first = end;
    }
  }

  // ODE's Dantzig solver (dWorldStep) bounds a friction row by mu times its contact's
  // normal force as that force stood when the solver reached the row, and the rows it
  // solves later change that force. A contact then slides with its force inside its cone
  // (a fingertip at 0.74-0.82 mu, sweep point 0040), or holds more than its cone. Where a
  // step's forces show either, or a contact slides across its friction's axis
  // (friction_consistent() false), the step is solved again from the same state: with
  // ODE's own bounds, then with every contact's bound in newtons where its last solve
  // put mu N (next_bound()), and with the axes of the contacts that were off turned
  // (reaxis()). kMaxFrictionSolves solves at most; the run counts the steps that stay off.
  static constexpr int kMaxFrictionSolves = 8;
  static constexpr double kBoundTolerance = 0.02;  // of mu N
  // m/s after the step: the contact slides. Far above a sticking contact's (1e-11, the
  // solver's rounding); below the mm/s of a fingertip sliding off.
  static constexpr double kSlipping = 2e-5;
  // m/s: the contact moves at all (100 times the solver's rounding). A contact over its
  // cone that creeps (a box's corners under a twist, at 1e-8 m/s) is sliding.
  static constexpr double kCreeping = 1e-9;

  // A contact that was there at the last step (the same geoms, within kSameContact) is
  // bounded in newtons by mu times its last normal force; a new one by ODE's coefficient
  // (-1 here). The solver then starts from bounds that the last step made consistent, and
  // a step is solved again only where the load changed (friction_consistent()).
  static constexpr double kSameContact = 2e-3;  // m
  double friction_bound(const dContactGeom& g, double mu) const {
    const Eigen::Vector3d p = vec(g.pos);
    double best = kSameContact * kSameContact, bound = -1;
    for (int i = 0; i < num_last_points; ++i) {
      const LastPoint& l = last_points[i];
      if (!((l.g1 == g.g1 && l.g2 == g.g2) || (l.g1 == g.g2 && l.g2 == g.g1))) continue;
      const double d = (l.point_W - p).squaredNorm();
      if (d < best) {
        best = d;
        bound = mu * l.normal;
      }
    }
    return bound;
  }

  void save_bodies() {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      BodyState& st = saved[i];
      const dBodyID b = bodies[i];
      std::copy_n(dBodyGetPosition(b), 3, st.p);
      std::copy_n(dBodyGetLinearVel(b), 3, st.v);
      std::copy_n(dBodyGetAngularVel(b), 3, st.w);
      std::copy_n(dBodyGetForce(b), 3, st.f);
      std::copy_n(dBodyGetTorque(b), 3, st.t);
      std::copy_n(dBodyGetQuaternion(b), 4, st.q);
    }
  }
  void restore_bodies() {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const BodyState& st = saved[i];
      const dBodyID b = bodies[i];
      dBodySetPosition(b, st.p[0], st.p[1], st.p[2]);
      dBodySetQuaternion(b, st.q);
      dBodySetLinearVel(b, st.v[0], st.v[1], st.v[2]);
      dBodySetAngularVel(b, st.w[0], st.w[1], st.w[2]);
      dBodySetForce(b, st.f[0], st.f[1], st.f[2]);
      dBodySetTorque(b, st.t[0], st.t[1], st.t[2]);
    }
  }

  // Contact i's slip velocity in its tangent plane, body 1's against body 2's: each body's
  // material point at the contact as the step's constraint saw it, about the body's centre
  // before the step, x - h v (ODE moves the centre by h v). About the centre after it, a
  // fingertip turning at 0.3 rad/s shows 3e-5 m/s.
  Eigen::Vector3d slip_velocity(int i) const {
    const Eigen::Vector3d n = vec(defs[i].geom.normal);
    const Eigen::Vector3d p = vec(defs[i].geom.pos);
    const auto point_velocity = [&](dBodyID b) {
      const Eigen::Vector3d v = vec(dBodyGetLinearVel(b));
      const Eigen::Vector3d before = vec(dBodyGetPosition(b)) - model->physics.time_step * v;
      return Eigen::Vector3d(v + vec(dBodyGetAngularVel(b)).cross(p - before));
    };
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (const dBodyID b1 = dGeomGetBody(defs[i].geom.g1)) v += point_velocity(b1);
    if (const dBodyID b2 = dGeomGetBody(defs[i].geom.g2)) v -= point_velocity(b2);
    return v - n.dot(v) * n;
  }

  // Contact i's normal and tangential force from its feedback, and its slip speed now. A
  // sliding contact (no friction across its first axis) counts along that axis only; its
  // slip across the axis is checked apart (slides_off_axis()).
  void contact_forces(int i, double& normal, double& tangential, double& slip) const {
    const Eigen::Vector3d f = vec(feedback[i].f1);
    const Eigen::Vector3d n = vec(defs[i].geom.normal);
    const Eigen::Vector3d axis = vec(defs[i].fdir1);
    const bool sliding = defs[i].surface.mu2 == 0;
    normal = std::abs(n.dot(f));
    tangential = sliding ? std::abs(axis.dot(f)) : (f - n.dot(f) * n).norm();
    const Eigen::Vector3d v = slip_velocity(i);
    slip = sliding ? std::abs(axis.dot(v)) : v.norm();
  }

  // A sliding contact's friction acts along its first axis, which it takes from the slip
  // at the start of the step. Coulomb's acts against the slip at the end of it: where the
  // two differ by more than kSlideTurn, the axis lags the slip. Left to the next step, a
  // contact then alternates between two directions either side of its true slip at every
  // step (the friction across the slip overshoots, as an explicit step does).
  static constexpr double kSlideTurn = 0.0875;  // tan(5 degrees)
  bool slides_off_axis(int i) const {
    if (defs[i].surface.mu2 != 0) return false;
    const Eigen::Vector3d v = slip_velocity(i);
    if (v.norm() <= kSlipping) return false;
    const double along = vec(defs[i].fdir1).dot(v);
    return along <= 0 || (v - along * vec(defs[i].fdir1)).norm() > kSlideTurn * along;
  }

  // Every contact inside its cone, at its edge where it slides, and sliding along its
  // friction's axis.
  bool friction_consistent() const {
    for (int i = 0; i < num_contacts; ++i) {
      double normal, tangential, slip;
      contact_forces(i, normal, tangential, slip);
      const double bound = records[i].mu * normal;
      if (bound < 1e-9) continue;
      if (tangential > (1 + kBoundTolerance) * bound) return false;
      if (slip > kSlipping && tangential < (1 - kBoundTolerance) * bound) return false;
      if (slides_off_axis(i)) return false;
    }
    return true;
  }

  // Contact i's axes for the next solve of the step, from the last solve's:
  // - A sticking contact over its cone carried its force on its pyramid's diagonal: if
  //   it slips, it slides (its first axis along the slip, none across); if not, its first
  //   axis goes along that force, where the pyramid's bound is the cone's.
  // - A sliding contact that stopped along its axis sticks (friction on both axes again);
  //   one whose slip left its axis (slides_off_axis()) turns its axis halfway to the slip:
  //   the true one lies between the two, and halfway is where it lies when they
  //   alternate symmetrically.
  void reaxis(int i, bool over, double slip) {
    dContact& c = defs[i];
    const Eigen::Vector3d n = vec(c.geom.normal);
    Eigen::Vector3d axis = vec(c.fdir1);
    if (c.surface.mu2 != 0) {
      if (!over) return;
      const Eigen::Vector3d f = vec(feedback[i].f1);
      const Eigen::Vector3d t = slip > kCreeping ? slip_velocity(i) : f - n.dot(f) * n;
      if (t.norm() < 1e-12) return;
      axis = t.normalized();
      if (slip > kCreeping) c.surface.mu2 = 0;
    } else if (slip <= kCreeping) {
      c.surface.mu2 = c.surface.mu;  // recreate_contacts() sets its bound
    } else if (slides_off_axis(i)) {
      const Eigen::Vector3d v = slip_velocity(i).normalized();
      const Eigen::Vector3d mid = axis + v;
      axis = mid.norm() > 1e-6 ? mid.normalized() : v;
    } else {
      return;
    }
    for (int k = 0; k < 3; ++k) c.fdir1[k] = axis[k];
  }

  // The bound in newtons for contact i's next solve, from its last, which bounded it by
  // `used` and gave it mu N = `target`. A bound moves the normal force it bounds against
  // (more friction, less normal force on a tipping finger), and mu N of one solve taken as
  // the bound of the next can alternate between two values without end. The secant
  // through the last two solves in newtons finds where the bound is mu N.
  double next_bound(int i, double target) {
    FrictionBound& b = bounds[i];
    if (b.used < 0) return target;  // the last solve took ODE's coefficient
    const double gap = target - b.used;
    double next = target;
    if (b.previous >= 0 && std::abs(gap - b.previous_gap) > 1e-12) {
      const double secant = b.used - gap * (b.used - b.previous) / (gap - b.previous_gap);
      if (secant > 0 && secant < 2 * target) next = secant;
    }
    b.previous = b.used;
    b.previous_gap = gap;
    return next;
  }

  // The step's contacts again, from the state before the step: bounded by ODE's
  // coefficient (Approx1), or in newtons (next_bound()); each with its axes turned where
  // its last solve was off (reaxis()).
  void recreate_contacts(bool coefficient) {
    std::array<double, kMaxContacts> bound{};
    for (int i = 0; i < num_contacts; ++i) {
      double normal, tangential, slip;
      contact_forces(i, normal, tangential, slip);
      bound[i] = next_bound(i, records[i].mu * normal);
      reaxis(i, tangential > (1 + kBoundTolerance) * records[i].mu * normal, slip);
    }
    dJointGroupEmpty(contacts);
    restore_bodies();
    for (int i = 0; i < num_contacts; ++i) {
      dContact c = defs[i];
      const bool across = c.surface.mu2 > 0;  // a sliding contact has none across its slip
      if (coefficient) {
        c.surface.mode |= dContactApprox1;
        c.surface.mu = records[i].mu;
      } else {
        c.surface.mode &= ~dContactApprox1;
        c.surface.mu = bound[i];
      }
      bounds[i].used = coefficient ? -1 : bound[i];
      c.surface.mu2 = across ? c.surface.mu : 0.0;
      const dJointID j = dJointCreateContact(world, contacts, &c);
      dJointAttach(j, dGeomGetBody(c.geom.g1), dGeomGetBody(c.geom.g2));
      dJointSetFeedback(j, &feedback[i]);
    }
  }

  void collide(dGeomID a, dGeomID b) {
    const GeomTag* ta = static_cast<const GeomTag*>(dGeomGetData(a));
    const GeomTag* tb = static_cast<const GeomTag*>(dGeomGetData(b));
    // A finger's adjacent links share a joint: they never meet. Nor does the palm meet
    // the links that hang from it (palm_adjacent).
    if (ta->finger >= 0 && ta->finger == tb->finger && std::abs(ta->link - tb->link) < 2) return;
    if (ta->kind == GeomKind::kPalm && tb->finger >= 0 && tb->link <= palm_adjacent[tb->finger])
      return;
    if (tb->kind == GeomKind::kPalm && ta->finger >= 0 && ta->link <= palm_adjacent[ta->finger])
      return;
    if (excluded[owner(*ta) * owners + owner(*tb)]) return;
    const bool with_object = ta->kind == GeomKind::kObject || tb->kind == GeomKind::kObject;
    const GeomTag* other = ta->kind == GeomKind::kObject ? tb : ta;
    ContactPair pair = ContactPair::kObject;
    double mu =
        other->kind == GeomKind::kSupport ? model->support.friction : model->object.friction;
    if (!with_object) {  // a finger on the support, another finger or the palm
      const bool support = ta->kind == GeomKind::kSupport || tb->kind == GeomKind::kSupport;
      pair = support ? ContactPair::kFingerSupport : ContactPair::kFingerFinger;
      mu = support ? model->support.friction : model->collisions.finger_friction;
    }
    std::array<dContactGeom, 8> geoms{};
    const int n = keep_spread(
        geoms, dCollide(a, b, static_cast<int>(geoms.size()), geoms.data(), sizeof(dContactGeom)),
        model->physics.max_contacts_per_pair);
    for (int i = 0; i < n; ++i) {
      if (num_contacts >= kMaxContacts) {
        ++dropped;
        continue;
      }
      dContact c{};
      c.geom = geoms[i];
      // ODE's contact row asks for soft_erp (depth - layer) / h, cut at the cap: where it is
      // cut, the spring's force is too.
      const PhysicsModel& ph = model->physics;
      if (soft_erp * (c.geom.depth - ph.surface_layer) / ph.time_step > ph.max_correcting_velocity)
        ++capped;
      c.surface.mode = dContactApprox1 | dContactFDir1 | dContactSoftERP | dContactSoftCFM;
      // With Approx1, mu bounds each friction axis's force by mu x normal force: a
      // pyramid, which friction_axis() turns to bound the force in the cone.
      c.surface.mu = mu;
      c.surface.soft_erp = soft_erp;
      c.surface.soft_cfm = soft_cfm;
      const Eigen::Vector3d normal = vec(c.geom.normal);
      const dBodyID b1 = dGeomGetBody(c.geom.g1);
      const dBodyID b2 = dGeomGetBody(c.geom.g2);
      // The pyramid's axes are fixed: explicit, deterministic.
      const Friction fr = model->physics.friction == model::FrictionModel::kCone
                              ? friction_axis(c.geom, b1, b2, normal)
                              : Friction{normal.unitOrthogonal(), false};
      c.surface.mode |= dContactMu2;
      c.surface.mu2 = fr.sliding ? 0.0 : mu;
      if (model->physics.friction == model::FrictionModel::kCone &&
          model->physics.stepper == Stepper::kStep) {
        const double bound = friction_bound(c.geom, mu);
        if (bound > 0) {
          c.surface.mode &= ~dContactApprox1;
          c.surface.mu = bound;
          c.surface.mu2 = fr.sliding ? 0.0 : bound;
        }
      }
      c.fdir1[0] = fr.axis.x();
      c.fdir1[1] = fr.axis.y();
      c.fdir1[2] = fr.axis.z();
      defs[num_contacts] = c;
      bounds[num_contacts] = {(c.surface.mode & dContactApprox1) ? -1.0 : c.surface.mu, -1, 0};
      const dJointID j = dJointCreateContact(world, contacts, &c);
      dJointAttach(j, b1, b2);
      dJointSetFeedback(j, &feedback[num_contacts]);
      ContactRecord& r = records[num_contacts];
      r.g1 = c.geom.g1;
      r.g2 = c.geom.g2;
      r.mu = mu;
      r.contact_normal_W = normal;
      r.pair = pair;
      r.kind = other->kind;
      r.finger = other->finger;
      r.object_is_body1 = b1 == object;
      r.point_W = vec(c.geom.pos);
      if (with_object) {
        // Orient the normal into the object, whatever ODE's convention for this pair.
        const Eigen::Vector3d p_O = vec(dBodyGetPosition(object));
        r.normal_W = normal.dot(p_O - r.point_W) >= 0 ? normal : -normal;
      } else {
        r.normal_W = normal;
      }
      ++num_contacts;
    }
  }
};

World::World(const WorldModel& model)
    : model_(model), geometry_(model_.object), impl_(std::make_unique<Impl>()) {
  for (const FingerModel& fm : model_.fingers)
    if (fm.knuckle == Knuckle::kUniversal && !universal_knuckle_fits(fm))
      throw std::invalid_argument("finger " + fm.name +
                                  ": a universal knuckle does not fit its joints 1 and 2");
  ensure_ode();
  ode_messages_at_start_ = g_ode_messages.load();
  // QuickStep reorders constraints with ODE's process-wide dRandInt: seed it per world so
  // that a run's log does not depend on what ran before it in the process.
  dRandSetSeed(0);
  Impl& w = *impl_;
  w.model = &model_;
  // The exclusion table, by owner(); the names were checked when the scene loaded.
  w.owners = 3 + static_cast<int>(model_.fingers.size());
  w.excluded.assign(static_cast<std::size_t>(w.owners * w.owners), 0);
  auto owner_of = [&](const std::string& name) {
    if (name == "object") return 0;
    if (name == "support") return 1;
    if (name == "palm") return 2;
    for (std::size_t f = 0; f < model_.fingers.size(); ++f)
      if (model_.fingers[f].name == name) return 3 + static_cast<int>(f);
    throw std::invalid_argument("collisions.exclude: no body named '" + name + "'");
  };
  for (const auto& [x, y] : model_.collisions.exclude) {
    const int i = owner_of(x), j = owner_of(y);
    w.excluded[i * w.owners + j] = w.excluded[j * w.owners + i] = 1;
  }
  const PhysicsModel& ph = model_.physics;
  w.world = dWorldCreate();
  dWorldSetGravity(w.world, 0, 0, -ph.gravity);
  dWorldSetContactSurfaceLayer(w.world, ph.surface_layer);
  dWorldSetContactMaxCorrectingVel(w.world, ph.max_correcting_velocity);
  dWorldSetQuickStepNumIterations(w.world, ph.quickstep_iterations);
  // Contact spring-damper at step h: ERP = h kp / (h kp + kd), CFM = 1 / (h kp + kd).
  const double hk = ph.time_step * ph.contact_stiffness;
  w.soft_erp = hk / (hk + ph.contact_damping);
  w.soft_cfm = 1.0 / (hk + ph.contact_damping);
  w.space = dSimpleSpaceCreate(nullptr);  // insertion order: deterministic pair order
  w.contacts = dJointGroupCreate(0);
  // Tags: support, object, the palm's shapes, then per finger its links' geoms and its
  // tip. Reserved, and never reallocated: geoms point in.
  std::size_t tags = 2 + model_.palm.size();
  for (const FingerModel& fm : model_.fingers) {
    tags += 1;
    for (const LinkModel& l : fm.links)
      tags += l.capsule() ? ((l.to - l.from).norm() > 1e-9 ? 1 : 0) : l.shapes.size();
  }
  w.tags.reserve(tags);

  w.tags.push_back({GeomKind::kSupport, -1});
  const SupportModel& s = model_.support;
  w.support = dCreateBox(w.space, s.size.x(), s.size.y(), s.size.z());
  dGeomSetPosition(w.support, s.position_W.x(), s.position_W.y(), s.position_W.z());
  dGeomSetData(w.support, &w.tags.back());
  set_bits(w.support, kSupportBit, kObjectBaseBit | kFingerBit);

  const ObjectModel& ob = model_.object;
  w.object = dBodyCreate(w.world);
  const Eigen::Matrix3d I = model::object_inertia(ob);
  dMass mass;
  dMassSetParameters(&mass, ob.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  dBodySetMass(w.object, &mass);
  dBodySetPosition(w.object, ob.position_W.x(), ob.position_W.y(), ob.position_W.z());
  set_rotation(w.object, Eigen::AngleAxisd(ob.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  w.tags.push_back({GeomKind::kObject, -1});
  w.create_object_geoms(ob, geometry_, &w.tags.back());

  // The palm: fixed geoms, no body.
  for (const model::LinkShape& shape : model_.palm) {
    w.tags.push_back({GeomKind::kPalm, -1});
    dGeomID g = w.create_shape(shape.kind, shape.size, shape.mesh);
    dGeomSetPosition(g, shape.position_F.x(), shape.position_F.y(), shape.position_F.z());
    dMatrix3 R;
    fill(R, shape.rotation_F());
    dGeomSetRotation(g, R);
    dGeomSetData(g, &w.tags.back());
    set_bits(g, kPalmBit, kObjectBit | kFingerBit);
  }

  sensors_.fingers.resize(model_.fingers.size());
  w.finger_sum.assign(model_.fingers.size(), Eigen::Vector3d::Zero());
  for (int f = 0; f < static_cast<int>(model_.fingers.size()); ++f) {
    const FingerModel& fm = model_.fingers[f];
    kinematics_.emplace_back(fm);
    const FingerKinematics& kin = kinematics_.back();
    Impl::Finger fg;
    fg.universal = uses_universal_knuckle(fm);
    w.palm_adjacent.push_back(fg.universal ? 1 : 0);
    fg.dof = fm.dof();
    fg.torque = JointVector::Zero(fg.dof);
    fg.applied = JointVector::Zero(fg.dof);
    fg.q_ref = fm.initial_joints;
    fg.qd_ref = JointVector::Zero(fg.dof);
    const JointVector q0 = fm.initial_joints;
    const int last = fg.dof - 1;
    for (int k = 0; k < fg.dof; ++k) {
      const LinkModel& l = fm.links[k];
      if (fg.universal && k == 0) continue;  // its mass goes to link 2, below
      dBodyID b = dBodyCreate(w.world);
      // Mass: capsule (or sphere) of the link, plus the fingertip on the last; the body's
      // origin must be its centre of mass.
      dMass m;
      const Eigen::Vector3d d = l.to - l.from;
      const double len = d.norm();
      const Eigen::Vector3d mid = 0.5 * (l.from + l.to);
      if (!l.capsule()) {
        const Eigen::Matrix3d& I = l.inertia;
        dMassSetParameters(&m, l.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                           I(1, 2));
        dMassTranslate(&m, l.com.x(), l.com.y(), l.com.z());
      } else if (len > 1e-9) {
        dMassSetCapsuleTotal(&m, l.mass, 3, l.radius, len);
        dMatrix3 R;
        fill(R, z_to(d / len));
        dMassRotate(&m, R);
        dMassTranslate(&m, mid.x(), mid.y(), mid.z());
      } else {
        dMassSetSphereTotal(&m, l.mass, l.radius);
        dMassTranslate(&m, mid.x(), mid.y(), mid.z());
      }
      if (fg.universal && k == 1) {  // link 1: a sphere on the knuckle's centre
        dMass l1;
        dMassSetSphereTotal(&l1, fm.links[0].mass, fm.links[0].radius);
        dMassTranslate(&l1, fm.links[0].from.x(), fm.links[0].from.y(), fm.links[0].from.z());
        dMassAdd(&m, &l1);
      }
      if (k == last) {
        dMass tip;
        dMassSetSphereTotal(&tip, fm.tip_mass, fm.tip_radius);
        dMassTranslate(&tip, fm.tip_F.x(), fm.tip_F.y(), fm.tip_F.z());
        dMassAdd(&m, &tip);
      }
      const Eigen::Vector3d com(m.c[0], m.c[1], m.c[2]);
      dMassTranslate(&m, -com.x(), -com.y(), -com.z());
      dBodySetMass(b, &m);
      fg.com_F[k] = com;
      fg.mass[k] = m.mass;
      fg.inertia_B[k] << m.I[0], m.I[1], m.I[2], m.I[4], m.I[5], m.I[6], m.I[8], m.I[9], m.I[10];
      const Eigen::Isometry3d T = kin.link_pose(q0, k);
      const Eigen::Vector3d p = T * com;
      dBodySetPosition(b, p.x(), p.y(), p.z());
      set_rotation(b, T.linear());
      // Geoms, offset from the centre of mass, in the link's frame.
      for (const model::LinkShape& shape : l.shapes) {
        w.tags.push_back({GeomKind::kLink, f, k});
        dGeomID g = w.create_shape(shape.kind, shape.size, shape.mesh);
        dGeomSetBody(g, b);
        const Eigen::Vector3d o = shape.position_F - com;
        dGeomSetOffsetPosition(g, o.x(), o.y(), o.z());
        set_offset_rotation(g, shape.rotation_F());
        dGeomSetData(g, &w.tags.back());
        set_bits(g, kFingerBit, kObjectBit | kSupportBit | kFingerBit | kPalmBit);
      }
      if (l.capsule() && len > 1e-9) {
        w.tags.push_back({GeomKind::kLink, f, k});
        dGeomID g = dCreateCapsule(w.space, l.radius, len);
        dGeomSetBody(g, b);
        dGeomSetOffsetPosition(g, mid.x() - com.x(), mid.y() - com.y(), mid.z() - com.z());
        set_offset_rotation(g, z_to(d / len));
        dGeomSetData(g, &w.tags.back());
        set_bits(g, kFingerBit, kObjectBit | kSupportBit | kFingerBit | kPalmBit);
      }
      if (k == last) {
        w.tags.push_back({GeomKind::kTip, f, k});
        dGeomID g = dCreateSphere(w.space, fm.tip_radius);
        dGeomSetBody(g, b);
        const Eigen::Vector3d o = fm.tip_F - com;
        dGeomSetOffsetPosition(g, o.x(), o.y(), o.z());
        dGeomSetData(g, &w.tags.back());
        set_bits(g, kFingerBit, kObjectBit | kSupportBit | kFingerBit | kPalmBit);
      }
      fg.bodies[k] = b;
    }
    // Joints: joint k between link k (body 1) and its parent (body 2; the world for k = 0),
    // or joints 1 and 2 as one universal joint between link 2 and the world. ODE measures
    // angles from the pose at creation: q = q0 + ODE's angle.
    if (fg.universal) {
      const Eigen::Isometry3d base = kin.link_pose(q0, -1), l1 = kin.link_pose(q0, 0);
      const Eigen::Vector3d a = base * fm.joints[0].anchor;
      const Eigen::Vector3d axis1 = l1.linear() * fm.joints[1].axis.normalized();
      const Eigen::Vector3d axis2 = base.linear() * fm.joints[0].axis.normalized();
      dJointID j = dJointCreateUniversal(w.world, nullptr);
      dJointAttach(j, fg.bodies[1], nullptr);
      dJointSetUniversalAnchor(j, a.x(), a.y(), a.z());
      // Axis 2 first: ODE's default axis 2 is y, and an axis 1 along it makes ODE warn.
      dJointSetUniversalAxis2(j, axis2.x(), axis2.y(), axis2.z());
      dJointSetUniversalAxis1(j, axis1.x(), axis1.y(), axis1.z());
      dJointSetUniversalParam(j, dParamLoStop, fm.joints[1].lower - q0(1));
      dJointSetUniversalParam(j, dParamHiStop, fm.joints[1].upper - q0(1));
      dJointSetUniversalParam(j, dParamLoStop2, fm.joints[0].lower - q0(0));
      dJointSetUniversalParam(j, dParamHiStop2, fm.joints[0].upper - q0(0));
      fg.joints[0] = j;
    }
    for (int k = fg.universal ? 2 : 0; k < fg.dof; ++k) {
      const JointModel& jm = fm.joints[k];
      dJointID j = dJointCreateHinge(w.world, nullptr);
      dJointAttach(j, fg.bodies[k], k == 0 ? nullptr : fg.bodies[k - 1]);
      const Eigen::Isometry3d parent = kin.link_pose(q0, k - 1);
      const Eigen::Vector3d a = parent * jm.anchor;
      const Eigen::Vector3d axis = parent.linear() * jm.axis.normalized();
      dJointSetHingeAnchor(j, a.x(), a.y(), a.z());
      dJointSetHingeAxis(j, axis.x(), axis.y(), axis.z());
      dJointSetHingeParam(j, dParamLoStop, jm.lower - q0(k));
      dJointSetHingeParam(j, dParamHiStop, jm.upper - q0(k));
      fg.joints[k] = j;
    }
    w.fingers.push_back(fg);
  }
  w.bodies.push_back(w.object);
  for (const Impl::Finger& f : w.fingers)
    for (int k = 0; k < f.dof; ++k)
      if (f.bodies[k]) w.bodies.push_back(f.bodies[k]);
  w.saved.resize(w.bodies.size());
  begin_period();
}

model::RunCounters World::counters() const {
  return {impl_->dropped,
          impl_->capped,
          g_ode_messages.load() - ode_messages_at_start_,
          impl_->max_friction_ratio,
          impl_->resolved_steps,
          impl_->unresolved_steps};
}

World::~World() = default;

World::Impl::~Impl() {
  if (contacts) dJointGroupDestroy(contacts);
  if (space) dSpaceDestroy(space);                    // destroys its geoms
  if (mesh_data) dGeomTriMeshDataDestroy(mesh_data);  // after the mesh geom
  if (world) dWorldDestroy(world);                    // destroys bodies and joints
}

void World::set_torques(int finger, const JointVector& tau) {
  set_servo(finger, tau, impl_->fingers[finger].q_ref, impl_->fingers[finger].qd_ref, 0, 0);
}

void World::set_servo(int finger, const JointVector& tau_ff, const JointVector& q_ref,
                      const JointVector& qd_ref, double kp, double kd) {
  // ODE aborts on NaN in its own assertions: a non-finite command never reaches it.
  const int n = model_.fingers[finger].dof();
  const bool sized = tau_ff.size() == n && q_ref.size() == n && qd_ref.size() == n;
  if (!sized || !tau_ff.allFinite() || !q_ref.allFinite() || !qd_ref.allFinite() ||
      !std::isfinite(kp) || !std::isfinite(kd) || kp < 0 || kd < 0) {
    if (bad_command_ < 0) bad_command_ = finger;
    return;
  }
  const FingerModel& fm = model_.fingers[finger];
  Impl::Finger& f = impl_->fingers[finger];
  for (int k = 0; k < n; ++k) {
    const double lim = fm.joints[k].torque_limit;
    f.torque(k) = std::clamp(tau_ff(k), -lim, lim);
  }
  f.q_ref = q_ref;
  f.qd_ref = qd_ref;
  f.kp = kp;
  f.kd = kd;
  if (kd > 0) factor_servo(finger);
}

// The servo's PD as a stable PD controller (Tan, Liu and Turk 2011): the torque that the PD
// gives at the end of the step, kp (q_ref - q - h qd') + kd (qd_ref - qd'), with qd' =
// qd + h qdd and qdd predicted from the finger's joint-space inertia M:
//   (M + h kd I) qdd = kp (q_ref - q - h qd) + kd (qd_ref - qd).
// It is stable for any gains on any links; a PD on the state at the start of the step is
// not once kd h or kp h^2 exceed the smallest inertia a joint moves (light distal links).
// The prediction leaves out gravity, contacts and the feed-forward, which the PD does not
// cause. M is that of the simulated bodies (their poses and ODE's joint axes) when the
// servo was set, once per control period: a finger's pose changes little over one, and
// the stability does not need M exactly.
JointVector World::servo_pd(int finger) const {
  const Impl::Finger& f = impl_->fingers[finger];
  JointVector q, qd;
  joint_state(finger, q, qd);
  const JointVector b =
      f.kp * (f.q_ref - q - model_.physics.time_step * qd) + f.kd * (f.qd_ref - qd);
  if (f.kd == 0) return b;
  return b - model_.physics.time_step * f.kd * f.spd.solve(b);
}

// M + h kd I of finger `finger` now, factored into its servo.
void World::factor_servo(int finger) {
  Impl::Finger& f = impl_->fingers[finger];
  const int n = f.dof;
  // Each joint's axis and anchor in world axes, in joint order.
  std::array<Eigen::Vector3d, kMaxJointsPerFinger> axis, anchor;
  dVector3 v;
  int k = 0;
  if (f.universal) {
    dJointGetUniversalAnchor(f.joints[0], v);
    anchor[0] = anchor[1] = vec(v);
    dJointGetUniversalAxis2(f.joints[0], v);
    axis[0] = vec(v);
    dJointGetUniversalAxis1(f.joints[0], v);
    axis[1] = vec(v);
    k = 2;
  }
  for (; k < n; ++k) {
    dJointGetHingeAnchor(f.joints[k], v);
    anchor[k] = vec(v);
    dJointGetHingeAxis(f.joints[k], v);
    axis[k] = vec(v);
  }
  JointMatrix M = JointMatrix::Zero(n, n);
  for (int body = 0; body < n; ++body) {
    if (!f.bodies[body]) continue;
    const Eigen::Vector3d c = vec(dBodyGetPosition(f.bodies[body]));
    const dReal* R = dBodyGetRotation(f.bodies[body]);
    Eigen::Matrix3d Rw;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rw(i, j) = R[4 * i + j];
    const Eigen::Matrix3d I_W = Rw * f.inertia_B[body] * Rw.transpose();
    model::PointJacobian Jv = model::PointJacobian::Zero(3, n);
    model::PointJacobian Jw = model::PointJacobian::Zero(3, n);
    for (int j = 0; j <= body; ++j) {
      Jv.col(j) = axis[j].cross(c - anchor[j]);
      Jw.col(j) = axis[j];
    }
    M += f.mass[body] * Jv.transpose() * Jv + Jw.transpose() * I_W * Jw;
  }
  M.diagonal().array() += model_.physics.time_step * f.kd;
  f.spd.compute(M);
}

Eigen::Isometry3d World::link_pose(int finger, int link) const {
  const dBodyID b = impl_->fingers[finger].bodies[link];
  if (!b) {  // link 1 of a universal knuckle: it turns with joint 1 alone
    JointVector q, qd;
    joint_state(finger, q, qd);
    return kinematics_[finger].link_pose(q, link);
  }
  const dReal* R = dBodyGetRotation(b);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = R[4 * i + j];
  // Body origin is the centre of mass; the link frame's origin is where the finger frame's
  // origin goes, so subtract the rotated offset.
  T.translation() = vec(dBodyGetPosition(b)) - T.linear() * impl_->fingers[finger].com_F[link];
  return T;
}

void World::joint_state(int finger, JointVector& q, JointVector& qd) const {
  const Impl::Finger& f = impl_->fingers[finger];
  const JointVector& q0 = model_.fingers[finger].initial_joints;
  q.resize(f.dof);
  qd.resize(f.dof);
  // ODE measures the angles from the pose at creation.
  int k = 0;
  if (f.universal) {
    q(0) = q0(0) + dJointGetUniversalAngle2(f.joints[0]);
    q(1) = q0(1) + dJointGetUniversalAngle1(f.joints[0]);
    qd(0) = dJointGetUniversalAngle2Rate(f.joints[0]);
    qd(1) = dJointGetUniversalAngle1Rate(f.joints[0]);
    k = 2;
  }
  for (; k < f.dof; ++k) {
    q(k) = q0(k) + dJointGetHingeAngle(f.joints[k]);
    qd(k) = dJointGetHingeAngleRate(f.joints[k]);
  }
}

int World::contacts() const { return impl_->num_contacts; }

void World::push_object(const Eigen::Vector3d& force_W, const Eigen::Vector3d& point_O) {
  dBodyAddForceAtRelPos(impl_->object, force_W.x(), force_W.y(), force_W.z(), point_O.x(),
                        point_O.y(), point_O.z());
}

StepStatus World::step() {
  Impl& w = *impl_;
  if (bad_command_ >= 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "diverged at t = %.4f s: a non-finite or ill-sized servo command for finger %d",
                  time_, bad_command_ + 1);
    divergence_ = buf;
    return StepStatus::kDiverged;
  }
  for (int fi = 0; fi < static_cast<int>(w.fingers.size()); ++fi) {
    Impl::Finger& f = w.fingers[fi];
    const FingerModel& fm = model_.fingers[fi];
    const JointVector tau = f.torque + servo_pd(fi);
    for (int k = 0; k < f.dof; ++k)
      f.applied(k) = std::clamp(tau(k), -fm.joints[k].torque_limit, fm.joints[k].torque_limit);
    int k = 0;
    if (f.universal) {
      dJointAddUniversalTorques(f.joints[0], f.applied(1), f.applied(0));
      k = 2;
    }
    for (; k < f.dof; ++k) dJointAddHingeTorque(f.joints[k], f.applied(k));
  }
  w.num_contacts = 0;
  dSpaceCollide(w.space, &w, &Impl::near_callback);
  const bool cone = model_.physics.friction == model::FrictionModel::kCone;
  if (model_.physics.stepper == Stepper::kStep) {
    if (cone) w.save_bodies();
    dWorldStep(w.world, model_.physics.time_step);
    // Friction bounds consistent with the normal forces (Impl::friction_consistent()).
    // The first solve bounds the contacts the last step had by their last normal forces;
    // where that is off (a load that changed), ODE's own bounds, then those of each solve.
    if (cone && !w.friction_consistent()) {
      ++w.resolved_steps;
      bool consistent = false;
      for (int solves = 1; solves < Impl::kMaxFrictionSolves && !consistent; ++solves) {
        w.recreate_contacts(solves == 1);
        dWorldStep(w.world, model_.physics.time_step);
        consistent = w.friction_consistent();
      }
      if (!consistent) ++w.unresolved_steps;
    }
  } else {
    dWorldQuickStep(w.world, model_.physics.time_step);
  }
  time_ += model_.physics.time_step;
  ++steps_;
  ++period_steps_;

  // Feedback is valid now, until the contact group is emptied.
  sensors_.link_contacts = 0;
  sensors_.finger_support_contacts = 0;
  sensors_.finger_finger_contacts = 0;
  std::vector<FingerSensors>& fs = sensors_.fingers;
  for (auto& f : fs) f.in_contact = false;
  for (int i = 0; i < w.num_contacts; ++i) {
    const Impl::ContactRecord& r = w.records[i];
    if (r.pair == ContactPair::kFingerSupport) {
      ++sensors_.finger_support_contacts;
      continue;
    }
    if (r.pair == ContactPair::kFingerFinger) {
      ++sensors_.finger_finger_contacts;
      continue;
    }
    const dJointFeedback& fb = w.feedback[i];
    const Eigen::Vector3d on_object = r.object_is_body1 ? vec(fb.f1) : vec(fb.f2);
    if (r.kind == GeomKind::kSupport) {
      w.support_sum += on_object;
    } else if (r.kind == GeomKind::kTip) {
      FingerSensors& s = fs[r.finger];
      w.finger_sum[r.finger] += on_object;
      if (!s.in_contact) {
        ++s.contact_steps;
        s.slip += tangential_slip(w.fingers[r.finger].bodies[w.fingers[r.finger].dof - 1], w.object,
                                  r.point_W, r.normal_W) *
                  model_.physics.time_step;
      }
      s.in_contact = true;
      s.contact_point_W = r.point_W;
      s.normal_W = r.normal_W;
    } else {
      ++sensors_.link_contacts;  // a finger's link, or the palm
      // A link pushing the object is still that finger's force on it.
      if (r.finger >= 0) w.finger_sum[r.finger] += on_object;
    }
  }
  w.remember_contacts();
  dJointGroupEmpty(w.contacts);

  // Divergence: every body's state finite and slower than max_speed.
  const double vmax = model_.physics.max_speed;
  auto check = [&](dBodyID b, const char* what, int finger, int link) {
    const Eigen::Vector3d p = vec(dBodyGetPosition(b));
    const Eigen::Vector3d v = vec(dBodyGetLinearVel(b));
    const Eigen::Vector3d om = vec(dBodyGetAngularVel(b));
    if (p.allFinite() && v.allFinite() && om.allFinite() && v.norm() < vmax && om.norm() < vmax)
      return true;
    char body[64];
    if (finger >= 0)
      std::snprintf(body, sizeof body, "%s %d of finger %d", what, link + 1, finger + 1);
    else
      std::snprintf(body, sizeof body, "%s", what);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "diverged at t = %.4g s: %s: speed %.3g m/s, %.3g rad/s (limit %g)", time_, body,
                  v.norm(), om.norm(), vmax);
    divergence_ = buf;
    return false;
  };
  if (!check(w.object, "the object", -1, -1)) return StepStatus::kDiverged;
  for (int f = 0; f < static_cast<int>(w.fingers.size()); ++f)
    for (int k = 0; k < w.fingers[f].dof; ++k)
      if (w.fingers[f].bodies[k] && !check(w.fingers[f].bodies[k], "link", f, k))
        return StepStatus::kDiverged;
  return StepStatus::kOk;
}

void World::begin_period() {
  period_steps_ = 0;
  impl_->support_sum.setZero();
  for (auto& f : impl_->finger_sum) f.setZero();
  for (auto& f : sensors_.fingers) {
    f.contact_steps = 0;
    f.slip = 0;
  }
}

const Sensors& World::sensors() {
  Impl& w = *impl_;
  sensors_.time = time_;
  sensors_.p_WO = vec(dBodyGetPosition(w.object));
  const dReal* q = dBodyGetQuaternion(w.object);
  sensors_.q_WO = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  sensors_.v_WO = vec(dBodyGetLinearVel(w.object));
  sensors_.w_WO = vec(dBodyGetAngularVel(w.object));
  for (int f = 0; f < static_cast<int>(w.fingers.size()); ++f)
    joint_state(f, sensors_.fingers[f].q, sensors_.fingers[f].qd);
  // Averages over the steps of the period so far.
  const double inv = period_steps_ > 0 ? 1.0 / period_steps_ : 0.0;
  sensors_.support_force_W = w.support_sum * inv;
  for (std::size_t f = 0; f < sensors_.fingers.size(); ++f)
    sensors_.fingers[f].force_W = w.finger_sum[f] * inv;
  return sensors_;
}

}  // namespace handsim::sim
