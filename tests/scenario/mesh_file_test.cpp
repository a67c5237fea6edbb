// Reading meshes from OBJ and STL files: the formats' variants, and errors that name the
// file and the line.
#include "mesh_file.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bounded_read.h"
#include "error_of.h"

namespace handsim::scenario {
namespace {

using testing::error_of;

std::filesystem::path write(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p =
      std::filesystem::path(::testing::TempDir()) / (std::to_string(getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

// A unit tetrahedron, counter-clockwise seen from outside.
const char* kTetraObj = R"(# comment
o tetra
v 0 0 0
v 1 0 0
v 0 1 0
vt 0 0
vn 0 0 1
v 0 0 1
f 1 3 2
f 1/1 2/1 4/1
f 1//1 4//1 3//1
f -3 -2 -1
)";

TEST(MeshFile, ObjWithTextureAndNormalIndicesAndNegativeIndices) {
  const model::ConvexMesh m = read_mesh_file(write("t.obj", kTetraObj), 2.0);
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.vertices[3], Eigen::Vector3d(0, 0, 2));  // scaled
  ASSERT_EQ(m.triangles.size(), 4u);
  EXPECT_EQ(m.triangles[3], (std::array<int, 3>{1, 2, 3}));
  EXPECT_EQ(model::mesh_problem(m), "");
  EXPECT_NEAR(model::mesh_properties(m).volume, 8.0 / 6.0, 1e-12);
}

// The fuzzer's find (tests/fuzz/corpus/mesh/sliver_obj: the cup's OBJ with a few bytes
// changed): a sliver 4.45 m tall and 0.4 mm across, closed and convex to the checks'
// tolerance, whose computed inertia no rigid body has. It is refused by the mesh checks,
// not by an abort when the world is built.
TEST(MeshFile, ASliverWhoseInertiaNoBodyHasIsRefused) {
  std::ifstream in(std::string(HANDSIM_SOURCE_DIR) + "/tests/fuzz/corpus/mesh/sliver_obj",
                   std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1u);
  const model::ConvexMesh m = parse_mesh(bytes.substr(1), "sliver.obj", 0.01);  // byte 0: OBJ
  EXPECT_EQ(model::mesh_problem(m).rfind("too thin for its inertia to be a rigid body's", 0), 0u)
      << model::mesh_problem(m);
}

TEST(MeshFile, PolygonsBecomeFans) {
  const std::string cube =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "f 4 3 2 1\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const model::ConvexMesh m = read_mesh_file(write("c.obj", cube), 1.0);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(model::mesh_problem(m), "");
  EXPECT_NEAR(model::mesh_properties(m).volume, 1.0, 1e-12);
}

TEST(MeshFile, AsciiAndBinaryStlWeldTheirCorners) {
  const float tri[4][3][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},
                              {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},
                              {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                              {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  std::string ascii = "solid t\n";
  std::string binary(80, ' ');
  const std::uint32_t count = 4;
  binary.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : tri) {
    ascii += " facet normal 0 0 0\n  outer loop\n";
    const float normal[3] = {0, 0, 0};
    binary.append(reinterpret_cast<const char*>(normal), sizeof normal);
    for (const auto& v : t) {
      ascii += "   vertex " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " +
               std::to_string(v[2]) + "\n";
      binary.append(reinterpret_cast<const char*>(v), sizeof v);
    }
    ascii += "  endloop\n endfacet\n";
    binary.append(2, '\0');
  }
  ascii += "endsolid t\n";
  for (const auto& [name, bytes] : {std::pair{"a.stl", ascii}, std::pair{"b.STL", binary}}) {
    SCOPED_TRACE(name);
    const model::ConvexMesh m = read_mesh_file(write(name, bytes), 1.0);
    EXPECT_EQ(m.vertices.size(), 4u);
    EXPECT_EQ(m.triangles.size(), 4u);
    EXPECT_EQ(model::mesh_problem(m), "");
  }
}

TEST(MeshFile, ErrorsNameTheFileAndTheLine) {
  const auto bad = [](const std::string& name, const std::string& text) {
    const std::filesystem::path p = write(name, text);
    std::string e = error_of([&] { read_mesh_file(p, 1.0); });
    const std::string prefix = p.string() + ": ";
    EXPECT_EQ(e.rfind(prefix, 0), 0u) << e;
    return e.substr(std::min(e.size(), prefix.size()));
  };
  EXPECT_EQ(bad("v.obj", "v 0 0 0\nv 1 x 0\n"), "line 2: expected 'v x y z'");
  EXPECT_EQ(bad("f.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n"),
            "line 3: vertex 3 is not defined before this face (2 so far)");
  EXPECT_EQ(bad("z.obj", "v 0 0 0\nf 1 0 1\n"), "line 2: '0' is not a vertex index");
  EXPECT_EQ(bad("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"), "line 3: a face needs at least 3 corners");
  EXPECT_EQ(bad("big.obj", "v 1e300 0 0\n"),
            "line 1: a coordinate that is not finite or beyond 1000 m");
  EXPECT_EQ(bad("s.stl",
                "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
                "  endloop\n endfacet\n"),
            "line 6: a facet needs exactly 3 vertices");
  // Cut short: no endsolid (a whole file's facets parse, so only the end can tell).
  const std::string facet =
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
      "  endloop\n endfacet\n";
  EXPECT_EQ(bad("cut.stl", "solid x\n" + facet),
            "line 8: no 'endsolid': the file ends early (cut short?)");
  EXPECT_EQ(bad("after.stl", "solid x\n" + facet + "endsolid x\n" + facet),
            "line 10: 'facet' after 'endsolid'");
  EXPECT_EQ(bad("junk.stl", "nothing here"),
            "neither binary STL (its size does not match its triangle count) nor ASCII STL");
  EXPECT_EQ(bad("m.ply", "ply\n"), "expected an .obj or .stl file");
  EXPECT_NE(error_of([] { read_mesh_file("/nonexistent/x.obj", 1.0); }).find("cannot open"),
            std::string::npos);
}

// Files are read through one bounded reader: a device or a FIFO ends the read as a file
// would, whatever its size says.
TEST(BoundedRead, DevicesAndPipesAreBoundedByTheBytesRead) {
  EXPECT_EQ(error_of([] { read_bounded("/dev/zero", 1000); }), "/dev/zero: more than 1000 bytes");
  EXPECT_EQ(read_bounded("/dev/null", 1000), "");
  const std::filesystem::path fifo =
      std::filesystem::path(::testing::TempDir()) / (std::to_string(getpid()) + "_fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(read_bounded(fifo.string(), 1000), "") << "a FIFO with no writer blocked?";
  std::filesystem::remove(fifo);
  const std::filesystem::path p = write("ten.txt", std::string(10, 'x'));
  EXPECT_EQ(read_bounded(p.string(), 10), std::string(10, 'x'));
  EXPECT_EQ(error_of([&] { read_bounded(p.string(), 9); }),
            p.string() + ": 10 bytes; at most 9 are read");
  EXPECT_EQ(error_of([] { read_bounded("/tmp", 9); }), "/tmp: cannot open file: it is a directory");
}

TEST(MeshFile, TooManyTrianglesIsAnError) {
  std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (std::size_t i = 0; i <= kMaxMeshTriangles; ++i) text += "f 1 2 3\n";
  const std::string e = error_of([&] { read_mesh_file(write("many.obj", text), 1.0); });
  EXPECT_NE(e.find("more than 5000 triangles"), std::string::npos) << e;
}

}  // namespace
}  // namespace handsim::scenario
