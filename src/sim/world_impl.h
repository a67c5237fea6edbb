// World::Impl, the ODE side of sim::World, private to the sim layer: the ODE objects
// and what the steps keep between them, with the helpers its parts share. Its parts:
// world_build.cpp (the bodies, geoms and joints of a WorldModel), world_contacts.cpp
// (collisions and the friction cone), world.cpp (the step and the public API).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <ode/ode.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handsim/sim/world.h"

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

// ODE's library state, once per process (world.cpp): initialised, its messages counted.
void ensure_ode();
long ode_messages();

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
inline int owner(const GeomTag& t) {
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
inline void fill(dMatrix3 m, const Eigen::Matrix3d& R) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[4 * i + j] = R(i, j);
    m[4 * i + 3] = 0;
  }
}
inline void set_rotation(dBodyID b, const Eigen::Matrix3d& R) {
  dMatrix3 m;
  fill(m, R);
  dBodySetRotation(b, m);
}
inline void set_offset_rotation(dGeomID g, const Eigen::Matrix3d& R) {
  dMatrix3 m;
  fill(m, R);
  dGeomSetOffsetRotation(g, m);
}

inline Eigen::Vector3d vec(const dReal* v) { return {v[0], v[1], v[2]}; }

// Speed of the tip's material point at p over the object's, along the contact plane.
inline double tangential_slip(dBodyID tip, dBodyID object, const Eigen::Vector3d& p,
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
inline void set_bits(dGeomID g, unsigned long category, unsigned long collide) {
  dGeomSetCategoryBits(g, category);
  dGeomSetCollideBits(g, collide);
}

// Keeps `wanted` of the first n contacts, spread over the patch: ODE's first, then each
// time the one farthest from those kept. ODE lists a patch's contacts in an order of its
// own (a cylinder on a face: around its rim), and its first few can all lie on one side,
// which rocks the object. A farther contact must be farther by a margin: a square's
// corners tie, and a rounding-level change of the state must not flip the choice. Returns
// how many are kept, at the front.
inline int keep_spread(std::array<dContactGeom, 8>& c, int n, int wanted) {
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
inline Eigen::Matrix3d z_to(const Eigen::Vector3d& d) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
}

// A finger's bodies and joints in ODE, and its servo.
struct FingerBodies {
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

// ---- The friction cone's rules (world_contacts.cpp) ----

// A sliding contact: its pair of geoms at kAtLimit of its friction or more at the last
// step, and slipping faster than kSlidingSpeed now (friction_axis()).
inline constexpr double kSlidingSpeed = 1e-5;  // m/s
inline constexpr double kAtLimit = 0.95;       // of mu x normal force

// ODE's Dantzig solver (dWorldStep) bounds a friction row by mu times its contact's
// normal force as that force stood when the solver reached the row, and the rows it
// solves later change that force. A contact then slides with its force inside its cone
// (a fingertip at 0.74-0.82 mu, sweep point 0040), or holds more than its cone. Where a
// step's forces show either, or a contact slides across its friction's axis
// (friction_consistent() false), the step is solved again from the same state: with
// ODE's own bounds, then with every contact's bound in newtons where its last solve
// put mu N (next_bound()), and with the axes of the contacts that were off turned
// (reaxis()). kMaxFrictionSolves solves at most; the run counts the steps that stay off.
inline constexpr int kMaxFrictionSolves = 8;
inline constexpr double kBoundTolerance = 0.02;  // of mu N
// m/s after the step: the contact slides. Far above a sticking contact's (1e-11, the
// solver's rounding); below the mm/s of a fingertip sliding off.
inline constexpr double kSlipping = 2e-5;
// m/s: the contact moves at all (100 times the solver's rounding). A contact over its
// cone that creeps (a box's corners under a twist, at 1e-8 m/s) is sliding.
inline constexpr double kCreeping = 1e-9;

// A contact that was there at the last step (the same geoms, within kSameContact) is
// bounded in newtons by mu times its last normal force; a new one by ODE's coefficient
// (-1 here). The solver then starts from bounds that the last step made consistent, and
// a step is solved again only where the load changed (friction_consistent()).
inline constexpr double kSameContact = 2e-3;  // m

// A sliding contact's friction acts along its first axis, which it takes from the slip
// at the start of the step. Coulomb's acts against the slip at the end of it: where the
// two differ by more than kSlideTurn, the axis lags the slip. Left to the next step, a
// contact then alternates between two directions either side of its true slip at every
// step (the friction across the slip overshoots, as an explicit step does).
inline constexpr double kSlideTurn = 0.0875;  // tan(5 degrees)

// One contact of a physics step, as the sensors and the friction checks read it.
struct ContactRecord {
  ContactPair pair;
  GeomKind kind;  // with the object: kTip, kLink or kSupport, what touches it
  // With the object: the finger (-1: the palm or the support) and its link. Between
  // two other geoms: the finger's side first (the palm's is -1) and other_finger the
  // other side's (-1: the palm or the support).
  int finger;
  int link;
  int other_finger;
  bool object_is_body1;
  Eigen::Vector3d point_W, normal_W;  // normal into the object
  dGeomID g1, g2;
  double mu;
  Eigen::Vector3d contact_normal_W;  // ODE's
};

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
  using Finger = FingerBodies;
  std::vector<Finger> fingers;
  std::vector<GeomTag> tags;  // sized before any geom points into it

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

  // The parts of the world, made once by World's constructor in this order
  // (world_build.cpp).
  void build_exclusions(const WorldModel& m);
  void build_world(const PhysicsModel& ph);
  void reserve_tags(const WorldModel& m);
  void build_support(const SupportModel& s);
  void build_object(const ObjectModel& ob, const model::ObjectGeometry& geometry);
  void build_palm(const std::vector<model::LinkShape>& shapes);
  Finger build_finger(int f, const FingerModel& fm, const FingerKinematics& kin);

  // The object's geoms on its body, in its frame (centre of mass at the origin, z up:
  // ODE's cylinders and capsules lie along their local z). A mesh is two: a convex geom
  // for the fingers (one contact on a face, its normal the face's) and a triangle mesh for
  // the support (a convex geom gets one contact against a box, and an object standing on
  // one point rocks; a triangle mesh gets the corners of its base).
  void create_object_geoms(const ObjectModel& o, const model::ObjectGeometry& geometry,
                           GeomTag* tag);

  // A geom of a shape in its own frame: `size` as model::LinkShape's, `mesh` for a mesh.
  dGeomID create_shape(ShapeKind kind, const Eigen::Vector3d& size, const model::ConvexMesh& mesh);

  // A convex geom of a mesh in its own frame.
  dGeomID create_convex(const model::ConvexMesh& mesh);

  static void near_callback(void* data, dGeomID a, dGeomID b);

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
  Friction friction_axis(const dContactGeom& g, dBodyID b1, dBodyID b2,
                         const Eigen::Vector3d& n) const;

  // After a step: what friction_axis() needs of it, and the run's largest friction ratio
  // per pair of geoms. A pair's contacts are consecutive (one dCollide() each), with
  // their geoms in one order, so their forces on the joints' first bodies add up.
  void remember_contacts();

  // A contact's bound for the first solve of the step (kSameContact).
  double friction_bound(const dContactGeom& g, double mu) const;

  void save_bodies();
  void restore_bodies();

  // Contact i's slip velocity in its tangent plane, body 1's against body 2's: each body's
  // material point at the contact as the step's constraint saw it, about the body's centre
  // before the step, x - h v (ODE moves the centre by h v). About the centre after it, a
  // fingertip turning at 0.3 rad/s shows 3e-5 m/s.
  Eigen::Vector3d slip_velocity(int i) const;

  // Contact i's normal and tangential force from its feedback, and its slip now. A
  // sliding contact (no friction across its first axis) counts along that axis only; its
  // slip across the axis is checked apart (slides_off_axis()).
  struct ContactState {
    double normal, tangential;  // N
    double slip;                // m/s, as counted
    Eigen::Vector3d slip_W;     // m/s, slip_velocity()
  };
  ContactState contact_state(int i) const;

  // Contact i slides, and its slip left its first axis (kSlideTurn).
  bool slides_off_axis(int i, const Eigen::Vector3d& slip_W) const;

  // Every contact inside its cone, at its edge where it slides, and sliding along its
  // friction's axis.
  bool friction_consistent() const;

  // Contact i's axes for the next solve of the step, from the last solve's:
  // - A sticking contact over its cone carried its force on its pyramid's diagonal: if
  //   it slips, it slides (its first axis along the slip, none across); if not, its first
  //   axis goes along that force, where the pyramid's bound is the cone's.
  // - A sliding contact that stopped along its axis sticks (friction on both axes again);
  //   one whose slip left its axis (slides_off_axis()) turns its axis halfway to the slip:
  //   the true one lies between the two, and halfway is where it lies when they
  //   alternate symmetrically.
  void reaxis(int i, bool over, const ContactState& state);

  // The bound in newtons for contact i's next solve, from its last, which bounded it by
  // `used` and gave it mu N = `target`. A bound moves the normal force it bounds against
  // (more friction, less normal force on a tipping finger), and mu N of one solve taken as
  // the bound of the next can alternate between two values without end. The secant
  // through the last two solves in newtons finds where the bound is mu N.
  double next_bound(int i, double target);

  // The step's contacts again, from the state before the step: bounded by ODE's
  // coefficient (Approx1), or in newtons (next_bound()); each with its axes turned where
  // its last solve was off (reaxis()).
  void recreate_contacts(bool coefficient);

  void collide(dGeomID a, dGeomID b);
};

}  // namespace handsim::sim
