// Private to the scenario layer: reading an object's mesh from a Wavefront OBJ or an STL
// (ASCII or binary) file.
#pragma once

#include <filesystem>
#include <string>

#include "handsim/model/object_model.h"

namespace handsim::scenario {

// At most this many bytes of a mesh file are read, and at most this many triangles kept:
// a grasped object needs hundreds, and the world's convex collision tests every face.
inline constexpr std::size_t kMaxMeshFileBytes = 16u << 20;
inline constexpr std::size_t kMaxMeshTriangles = 5000;

// The mesh of `path`, every coordinate times `scale`. OBJ: `v` and `f` lines (a face of
// more than three corners becomes a fan of triangles; `v/vt/vn` corners and negative
// indices are read; other lines are skipped). STL: binary when its size is 84 bytes plus
// 50 per triangle as its header says, else ASCII; corners at the same coordinates become
// one vertex. Throws LoadError ("PATH: line N: ...") for a file that cannot be read or
// parsed, or that has more than kMaxMeshTriangles triangles. Whether the mesh is a closed
// convex solid is model::mesh_problem()'s to say.
model::ConvexMesh read_mesh_file(const std::filesystem::path& path, double scale);
// The same for a file's bytes; `name`'s extension says the format, and messages name it.
model::ConvexMesh parse_mesh(const std::string& data, const std::string& name, double scale);

}  // namespace handsim::scenario
