#include "handsim/scenario/grasp_file.h"

#include <cmath>

#include "fields.h"
#include "yaml_reader.h"

namespace handsim::scenario {
namespace {

// Top-level values that every contact takes unless it gives its own.
struct ContactDefaults {
  double mu = NAN, mu_torsion = NAN;
  double max_normal_force = gfo::Contact{}.max_normal_force;
  bool has_mu = false, has_mu_torsion = false;
};

template <typename A>
void contact_fields(A& a, gfo::Contact& c, gfo::ContactModel model, const ContactDefaults& d) {
  a.field("position", c.p_OC_W, Vector3{}, Presence::kRequired);
  a.field("normal", c.n_W, Direction{.what = "normal", .normalise = false}, Presence::kRequired);
  a.field("friction", c.mu, Positive{});
  a.field("torsional_friction", c.mu_torsion, Positive{"m"});
  a.field("max_normal_force", c.max_normal_force, Positive{"N"});
  a.check(nullptr, [&]() -> std::string {
    if (!a.has("friction") && !d.has_mu)
      return "no friction: give 'friction' here or at the top level";
    if (model == gfo::ContactModel::kSoft && !a.has("torsional_friction") && !d.has_mu_torsion)
      return "no torsional_friction for a soft contact: give it here or at the top level";
    return "";
  });
}

template <typename A>
void grasp_fields(A& a, GraspFile& g) {
  a.field("model", g.model, choice<gfo::ContactModel>(gfo::kContactModelNames),
          Presence::kRequired);
  a.field("mass", g.mass, Positive{"kg"}, Presence::kRequired);
  a.field("gravity", g.solver.gravity, Positive{"m/s^2"});
  a.field("wrench", g.wrench, Vector6{}, Presence::kRequired);
  ContactDefaults d;
  a.field("friction", d.mu, Positive{});
  a.field("torsional_friction", d.mu_torsion, Positive{"m"});
  a.field("max_normal_force", d.max_normal_force, Positive{"N"});
  d.has_mu = a.has("friction");
  d.has_mu_torsion = a.has("torsional_friction");
  a.list(
      "contacts", g.contacts, Count{0, kMaxGraspContacts, "contacts"},
      [&](auto& item, gfo::Contact& c) { contact_fields(item, c, g.model, d); },
      Presence::kRequired,
      [&] {
        gfo::Contact c;
        if (d.has_mu) c.mu = d.mu;
        if (d.has_mu_torsion) c.mu_torsion = d.mu_torsion;
        c.max_normal_force = d.max_normal_force;
        return c;
      });
  a.check("contacts", [&]() -> std::string {
    const int m = static_cast<int>(g.contacts.size());
    if (m >= gfo::min_contacts(g.model)) return "";
    return std::to_string(m) + " contact(s): the " + gfo::to_string(g.model) +
           " model needs at least " + std::to_string(gfo::min_contacts(g.model));
  });
  a.section("solver", [&](auto& s) {
    s.field("alpha", g.solver.alpha, Number{.lo = 0, .hi = 1, .lo_open = true, .hi_open = true});
    s.field("dead_band", g.solver.dead_band, Number{.lo = 0, .hi = 1, .lo_open = true});
    s.field("max_iterations", g.solver.max_iterations, Integer{.lo = 1, .hi = kMaxSigmaIterations});
  });
}

GraspFile read(const YamlNode& root) {
  GraspFile g;
  Reader::map(root, [&](auto& a) { grasp_fields(a, g); });
  return g;
}

}  // namespace

GraspFile load_grasp_file(const std::string& path) { return read(YamlNode::load_file(path)); }

GraspFile parse_grasp_file(const std::string& text, const std::string& name) {
  return read(YamlNode::parse(text, name));
}

}  // namespace handsim::scenario
