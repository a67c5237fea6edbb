// Collisions and the friction cone (World::Impl, world_impl.h): the contacts of a step,
// their friction axes and bounds, and the check and re-solve that keep each inside its
// cone.
#include <algorithm>
#include <cmath>

#include "handsim/model/tolerances.h"
#include "world_impl.h"

namespace handsim::sim {

void World::Impl::near_callback(void* data, dGeomID a, dGeomID b) {
  static_cast<Impl*>(data)->collide(a, b);
}

World::Impl::Friction World::Impl::friction_axis(const dContactGeom& g, dBodyID b1, dBodyID b2,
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
  if (t.norm() > model::kForceTolerance) return {t.normalized(), false};
  return {n.unitOrthogonal(), false};
}

void World::Impl::remember_contacts() {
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
    constexpr double kRatioMinNormal = 1e-3;  // N
    const double mu = records[first].mu;
    const double ratio =
        mu > 0 && sum_normal > kRatioMinNormal ? sum_t.norm() / (mu * sum_normal) : 0;
    last[num_last++] = {records[first].g1, records[first].g2, sum_t, ratio};
    max_friction_ratio = std::max(max_friction_ratio, ratio);
    first = end;
  }
}

double World::Impl::friction_bound(const dContactGeom& g, double mu) const {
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

void World::Impl::save_bodies() {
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

void World::Impl::restore_bodies() {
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

Eigen::Vector3d World::Impl::slip_velocity(int i) const {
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

World::Impl::ContactState World::Impl::contact_state(int i) const {
  const Eigen::Vector3d f = vec(feedback[i].f1);
  const Eigen::Vector3d n = vec(defs[i].geom.normal);
  const Eigen::Vector3d axis = vec(defs[i].fdir1);
  const bool sliding = defs[i].surface.mu2 == 0;
  ContactState c;
  c.normal = std::abs(n.dot(f));
  c.tangential = sliding ? std::abs(axis.dot(f)) : (f - n.dot(f) * n).norm();
  c.slip_W = slip_velocity(i);
  c.slip = sliding ? std::abs(axis.dot(c.slip_W)) : c.slip_W.norm();
  return c;
}

bool World::Impl::slides_off_axis(int i, const Eigen::Vector3d& v) const {
  if (defs[i].surface.mu2 != 0) return false;
  if (v.norm() <= kSlipping) return false;
  const double along = vec(defs[i].fdir1).dot(v);
  return along <= 0 || (v - along * vec(defs[i].fdir1)).norm() > kSlideTurn * along;
}

bool World::Impl::friction_consistent() const {
  for (int i = 0; i < num_contacts; ++i) {
    const ContactState c = contact_state(i);
    const double bound = records[i].mu * c.normal;
    if (bound < model::kForceTolerance) continue;
    if (c.tangential > (1 + kBoundTolerance) * bound) return false;
    if (c.slip > kSlipping && c.tangential < (1 - kBoundTolerance) * bound) return false;
    if (slides_off_axis(i, c.slip_W)) return false;
  }
  return true;
}

void World::Impl::reaxis(int i, bool over, const ContactState& state) {
  const double slip = state.slip;
  dContact& c = defs[i];
  const Eigen::Vector3d n = vec(c.geom.normal);
  Eigen::Vector3d axis = vec(c.fdir1);
  if (c.surface.mu2 != 0) {
    if (!over) return;
    const Eigen::Vector3d f = vec(feedback[i].f1);
    const Eigen::Vector3d t = slip > kCreeping ? state.slip_W : f - n.dot(f) * n;
    if (t.norm() < model::kForceRounding) return;
    axis = t.normalized();
    if (slip > kCreeping) c.surface.mu2 = 0;
  } else if (slip <= kCreeping) {
    c.surface.mu2 = c.surface.mu;  // recreate_contacts() sets its bound
  } else if (slides_off_axis(i, state.slip_W)) {
    const Eigen::Vector3d v = state.slip_W.normalized();
    const Eigen::Vector3d mid = axis + v;
    axis = mid.norm() > model::kOppositeDirections ? mid.normalized() : v;
  } else {
    return;
  }
  for (int k = 0; k < 3; ++k) c.fdir1[k] = axis[k];
}

double World::Impl::next_bound(int i, double target) {
  FrictionBound& b = bounds[i];
  if (b.used < 0) return target;  // the last solve took ODE's coefficient
  const double gap = target - b.used;
  double next = target;
  if (b.previous >= 0 && std::abs(gap - b.previous_gap) > model::kForceRounding) {
    const double secant = b.used - gap * (b.used - b.previous) / (gap - b.previous_gap);
    if (secant > 0 && secant < 2 * target) next = secant;
  }
  b.previous = b.used;
  b.previous_gap = gap;
  return next;
}

void World::Impl::recreate_contacts(bool coefficient) {
  std::array<double, kMaxContacts> bound{};
  for (int i = 0; i < num_contacts; ++i) {
    const ContactState c = contact_state(i);
    bound[i] = next_bound(i, records[i].mu * c.normal);
    reaxis(i, c.tangential > (1 + kBoundTolerance) * records[i].mu * c.normal, c);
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

void World::Impl::collide(dGeomID a, dGeomID b) {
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
  double mu = other->kind == GeomKind::kSupport ? model->support.friction : model->object.friction;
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
    r.link = other->link;
    r.other_finger = -1;
    if (!with_object) {
      const GeomTag* first = ta->finger >= 0 ? ta : tb;
      const GeomTag* second = first == ta ? tb : ta;
      r.finger = first->finger;
      r.link = first->link;
      r.other_finger = second->finger;
    }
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

}  // namespace handsim::sim
