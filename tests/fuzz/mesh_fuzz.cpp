// libFuzzer target: any bytes as an OBJ or an STL file (the first byte picks), then the
// checks, the mass properties and a world with the mesh as its object, stepped. Must end
// in a LoadError or a mesh problem, or in finite properties, a positive-definite inertia,
// finite grasp points and steps that report a status: never a crash or a hang.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "handsim/model/object_model.h"
#include "handsim/scenario/load_error.h"
#include "handsim/sim/world.h"
#include "mesh_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsim;
  if (size < 1) return 0;
  const std::string name = data[0] & 1 ? "fuzz.stl" : "fuzz.obj";
  model::ObjectModel o;
  o.shape = model::ShapeKind::kMesh;
  try {
    o.mesh = scenario::parse_mesh(std::string(reinterpret_cast<const char*>(data) + 1, size - 1),
                                  name, 0.01);
  } catch (const scenario::LoadError&) {
    return 0;
  }
  if (o.mesh.triangles.size() > 200) return 0;  // bound the work per input
  if (!model::mesh_problem(o.mesh).empty()) return 0;
  const model::MeshProperties p = model::mesh_properties(o.mesh);
  if (!(p.volume > 0) || !p.centroid.allFinite() || !p.unit_inertia.allFinite()) std::abort();
  // A closed convex solid has an inertia some rigid body has.
  if (!model::inertia_problem(model::object_inertia(o)).empty()) std::abort();
  const model::ObjectGeometry g(o);
  for (double a = 0; a < 6.3; a += 0.7) {
    const model::SurfacePoint sp = g.grasp_point(Eigen::Vector3d(std::cos(a), std::sin(a), 0));
    if (!sp.point_O.allFinite() || !(std::abs(sp.normal_O.norm() - 1) < 1e-9)) std::abort();
  }
  model::WorldModel w;
  w.object = o;
  w.object.position_W = Eigen::Vector3d(0, 0, 0.2);
  sim::World world(w);
  for (int k = 0; k < 50; ++k)
    if (world.step() != sim::StepStatus::kOk) break;
  return 0;
}
