#include "handsim/scenario/grasp_file.h"

#include <optional>

#include "yaml_reader.h"

namespace handsim::scenario {
namespace {

GraspFile read(const YamlNode& root) {
  root.check_keys({"model", "mass", "gravity", "wrench", "friction", "torsional_friction",
                   "max_normal_force", "contacts", "solver"});
  GraspFile g;
  g.model = root.at("model").as_choice({"point", "soft"}) == "point" ? gfo::ContactModel::kPoint
                                                                     : gfo::ContactModel::kSoft;
  g.mass = root.at("mass").as_positive();
  g.solver.gravity = root.get_positive("gravity", g.solver.gravity);
  g.wrench = root.at("wrench").as_vector(6);

  std::optional<double> mu, mut;
  if (auto f = root.find("friction")) mu = f->as_positive();
  if (auto f = root.find("torsional_friction")) mut = f->as_positive();
  const double f_max = root.get_positive("max_normal_force", gfo::Contact{}.max_normal_force);

  const YamlNode list = root.at("contacts");
  const auto items = list.as_list();
  if (items.size() > kMaxGraspContacts)
    list.error(std::to_string(items.size()) + " contacts; at most " +
               std::to_string(kMaxGraspContacts));
  for (const YamlNode& item : items) {
    item.check_keys({"position", "normal", "friction", "torsional_friction", "max_normal_force"});
    gfo::Contact c;
    c.max_normal_force = item.get_positive("max_normal_force", f_max);
    c.p_OC_W = item.at("position").as_vector(3);
    const YamlNode normal = item.at("normal");
    c.n_W = normal.as_vector(3);
    // Below this the normal has no direction (the solver normalises the others).
    constexpr double kMinNormalNorm = 1e-9;
    if (!(c.n_W.norm() > kMinNormalNorm)) normal.error("normal must not be zero");
    if (auto f = item.find("friction")) {
      c.mu = f->as_positive();
    } else if (mu) {
      c.mu = *mu;
    } else {
      item.error("no friction: give 'friction' here or at the top level");
    }
    if (auto f = item.find("torsional_friction")) {
      c.mu_torsion = f->as_positive();
    } else if (mut) {
      c.mu_torsion = *mut;
    } else if (g.model == gfo::ContactModel::kSoft) {
      item.error("no torsional_friction for a soft contact: give it here or at the top level");
    }
    g.contacts.push_back(c);
  }
  const int m = static_cast<int>(g.contacts.size());
  if (m < gfo::min_contacts(g.model))
    list.error(std::to_string(m) + " contact(s): the " + gfo::to_string(g.model) +
               " model needs at least " + std::to_string(gfo::min_contacts(g.model)));

  if (auto s = root.find("solver")) {
    s->check_keys({"alpha", "dead_band", "max_iterations"});
    if (auto a = s->find("alpha")) g.solver.alpha = a->as_in(0, 1, true, true);
    if (auto b = s->find("dead_band")) g.solver.dead_band = b->as_in(0, 1, true, false);
    if (auto n = s->find("max_iterations")) {
      g.solver.max_iterations = n->as_int();
      if (g.solver.max_iterations < 1 || g.solver.max_iterations > kMaxSigmaIterations)
        n->error("must be in [1, " + std::to_string(kMaxSigmaIterations) + "]");
    }
  }
  return g;
}

}  // namespace

GraspFile load_grasp_file(const std::string& path) { return read(YamlNode::load_file(path)); }

GraspFile parse_grasp_file(const std::string& text, const std::string& name) {
  return read(YamlNode::parse(text, name));
}

}  // namespace handsim::scenario
