// The ODE world of a WorldModel (World::Impl, world_impl.h): the support, the object, the
// palm, and each finger's bodies, geoms and joints.
#include <stdexcept>

#include "handsim/model/tolerances.h"
#include "world_impl.h"

namespace handsim::sim {

void World::Impl::create_object_geoms(const ObjectModel& o, const model::ObjectGeometry& geometry,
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

dGeomID World::Impl::create_shape(ShapeKind kind, const Eigen::Vector3d& size,
                                  const model::ConvexMesh& mesh) {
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

dGeomID World::Impl::create_convex(const model::ConvexMesh& mesh) {
  auto data = std::make_unique<ConvexData>();
  for (const Eigen::Vector3d& v : mesh.vertices)
    data->points.insert(data->points.end(), {v.x(), v.y(), v.z()});
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - p).cross(mesh.vertices[t[2]] - p).normalized();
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

World::Impl::~Impl() {
  if (contacts) dJointGroupDestroy(contacts);
  if (space) dSpaceDestroy(space);                    // destroys its geoms
  if (mesh_data) dGeomTriMeshDataDestroy(mesh_data);  // after the mesh geom
  if (world) dWorldDestroy(world);                    // destroys bodies and joints
}

// The bodies that pass through each other (collisions.exclude), by owner(); the names
// were checked when the scene loaded.
void World::Impl::build_exclusions(const WorldModel& m) {
  owners = 3 + static_cast<int>(m.fingers.size());
  excluded.assign(static_cast<std::size_t>(owners * owners), 0);
  auto owner_of = [&](const std::string& name) {
    if (name == "object") return 0;
    if (name == "support") return 1;
    if (name == "palm") return 2;
    for (std::size_t f = 0; f < m.fingers.size(); ++f)
      if (m.fingers[f].name == name) return 3 + static_cast<int>(f);
    throw std::invalid_argument("collisions.exclude: no body named '" + name + "'");
  };
  for (const auto& [x, y] : m.collisions.exclude) {
    const int i = owner_of(x), j = owner_of(y);
    excluded[i * owners + j] = excluded[j * owners + i] = 1;
  }
}

// The ODE world, its space and contact group, and the contacts' spring-damper.
void World::Impl::build_world(const PhysicsModel& ph) {
  world = dWorldCreate();
  dWorldSetGravity(world, 0, 0, -ph.gravity);
  dWorldSetContactSurfaceLayer(world, ph.surface_layer);
  dWorldSetContactMaxCorrectingVel(world, ph.max_correcting_velocity);
  dWorldSetQuickStepNumIterations(world, ph.quickstep_iterations);
  // Contact spring-damper at step h: ERP = h kp / (h kp + kd), CFM = 1 / (h kp + kd).
  const double hk = ph.time_step * ph.contact_stiffness;
  soft_erp = hk / (hk + ph.contact_damping);
  soft_cfm = 1.0 / (hk + ph.contact_damping);
  space = dSimpleSpaceCreate(nullptr);  // insertion order: deterministic pair order
  contacts = dJointGroupCreate(0);
}

// Tags: support, object, the palm's shapes, then per finger its links' geoms and its
// tip. Reserved, and never reallocated: geoms point in.
void World::Impl::reserve_tags(const WorldModel& m) {
  std::size_t count = 2 + m.palm.size();
  for (const FingerModel& fm : m.fingers) {
    count += 1;
    for (const LinkModel& l : fm.links)
      count += l.capsule() ? ((l.to - l.from).norm() > model::kLengthTolerance ? 1 : 0)
                           : l.shapes.size();
  }
  tags.reserve(count);
}

// The support: a static box.
void World::Impl::build_support(const SupportModel& s) {
  tags.push_back({GeomKind::kSupport, -1});
  support = dCreateBox(space, s.size.x(), s.size.y(), s.size.z());
  dGeomSetPosition(support, s.position_W.x(), s.position_W.y(), s.position_W.z());
  dGeomSetData(support, &tags.back());
  set_bits(support, kSupportBit, kObjectBaseBit | kFingerBit);
}

// The object: its body at its pose, with its geoms.
void World::Impl::build_object(const ObjectModel& ob, const model::ObjectGeometry& geometry) {
  object = dBodyCreate(world);
  const Eigen::Matrix3d I = model::object_inertia(ob);
  dMass mass;
  dMassSetParameters(&mass, ob.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  dBodySetMass(object, &mass);
  dBodySetPosition(object, ob.position_W.x(), ob.position_W.y(), ob.position_W.z());
  set_rotation(object, Eigen::AngleAxisd(ob.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  tags.push_back({GeomKind::kObject, -1});
  create_object_geoms(ob, geometry, &tags.back());
}

// The palm: fixed geoms, no body.
void World::Impl::build_palm(const std::vector<model::LinkShape>& shapes) {
  for (const model::LinkShape& shape : shapes) {
    tags.push_back({GeomKind::kPalm, -1});
    dGeomID g = create_shape(shape.kind, shape.size, shape.mesh);
    dGeomSetPosition(g, shape.position_F.x(), shape.position_F.y(), shape.position_F.z());
    dMatrix3 R;
    fill(R, shape.rotation_F());
    dGeomSetRotation(g, R);
    dGeomSetData(g, &tags.back());
    set_bits(g, kPalmBit, kObjectBit | kFingerBit);
  }
}

// Finger f's bodies (a link's capsule or shapes, the tip on the last), their geoms, and
// its joints, at its initial joint angles.
World::Impl::Finger World::Impl::build_finger(int f, const FingerModel& fm,
                                              const FingerKinematics& kin) {
  Finger fg;
  fg.universal = uses_universal_knuckle(fm);
  palm_adjacent.push_back(fg.universal ? 1 : 0);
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
    dBodyID b = dBodyCreate(world);
    // Mass: capsule (or sphere) of the link, plus the fingertip on the last; the body's
    // origin must be its centre of mass.
    dMass m;
    const Eigen::Vector3d d = l.to - l.from;
    const double len = d.norm();
    const Eigen::Vector3d mid = 0.5 * (l.from + l.to);
    if (!l.capsule()) {
      const Eigen::Matrix3d& I = l.inertia;
      dMassSetParameters(&m, l.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
      dMassTranslate(&m, l.com.x(), l.com.y(), l.com.z());
    } else if (len > model::kLengthTolerance) {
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
      if (k == last && model::within_tip(fm, shape)) continue;  // the fingertip's own
      tags.push_back({GeomKind::kLink, f, k});
      dGeomID g = create_shape(shape.kind, shape.size, shape.mesh);
      dGeomSetBody(g, b);
      const Eigen::Vector3d o = shape.position_F - com;
      dGeomSetOffsetPosition(g, o.x(), o.y(), o.z());
      set_offset_rotation(g, shape.rotation_F());
      dGeomSetData(g, &tags.back());
      set_bits(g, kFingerBit, kObjectBit | kSupportBit | kFingerBit | kPalmBit);
    }
    if (l.capsule() && len > model::kLengthTolerance) {
      tags.push_back({GeomKind::kLink, f, k});
      dGeomID g = dCreateCapsule(space, l.radius, len);
      dGeomSetBody(g, b);
      dGeomSetOffsetPosition(g, mid.x() - com.x(), mid.y() - com.y(), mid.z() - com.z());
      set_offset_rotation(g, z_to(d / len));
      dGeomSetData(g, &tags.back());
      set_bits(g, kFingerBit, kObjectBit | kSupportBit | kFingerBit | kPalmBit);
    }
    if (k == last) {
      tags.push_back({GeomKind::kTip, f, k});
      dGeomID g = dCreateSphere(space, fm.tip_radius);
      dGeomSetBody(g, b);
      const Eigen::Vector3d o = fm.tip_F - com;
      dGeomSetOffsetPosition(g, o.x(), o.y(), o.z());
      dGeomSetData(g, &tags.back());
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
    dJointID j = dJointCreateUniversal(world, nullptr);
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
    dJointID j = dJointCreateHinge(world, nullptr);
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
  return fg;
}

World::World(const WorldModel& model)
    : model_(model), geometry_(model_.object), impl_(std::make_unique<Impl>()) {
  for (const FingerModel& fm : model_.fingers)
    if (fm.knuckle == Knuckle::kUniversal && !universal_knuckle_fits(fm))
      throw std::invalid_argument("finger " + fm.name +
                                  ": a universal knuckle does not fit its joints 1 and 2");
  ensure_ode();
  ode_messages_at_start_ = ode_messages();
  // QuickStep reorders constraints with ODE's process-wide dRandInt: seed it per world so
  // that a run's log does not depend on what ran before it in the process.
  dRandSetSeed(0);
  Impl& w = *impl_;
  w.model = &model_;
  w.build_exclusions(model_);
  w.build_world(model_.physics);
  w.reserve_tags(model_);
  w.build_support(model_.support);
  w.build_object(model_.object, geometry_);
  w.build_palm(model_.palm);
  sensors_.fingers.resize(model_.fingers.size());
  w.finger_sum.assign(model_.fingers.size(), Eigen::Vector3d::Zero());
  for (int f = 0; f < static_cast<int>(model_.fingers.size()); ++f) {
    kinematics_.emplace_back(model_.fingers[f]);
    w.fingers.push_back(w.build_finger(f, model_.fingers[f], kinematics_.back()));
  }
  w.bodies.push_back(w.object);
  for (const Impl::Finger& f : w.fingers)
    for (int k = 0; k < f.dof; ++k)
      if (f.bodies[k]) w.bodies.push_back(f.bodies[k]);
  w.saved.resize(w.bodies.size());
  begin_period();
}

}  // namespace handsim::sim
