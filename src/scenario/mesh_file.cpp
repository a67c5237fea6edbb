#include "mesh_file.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "bounded_read.h"
#include "handsim/scenario/load_error.h"
#include "yaml_reader.h"

namespace handsim::scenario {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

class Parser {
 public:
  Parser(const std::filesystem::path& path, double scale) : path_(path.string()), scale_(scale) {}

  [[noreturn]] void fail(const std::string& what, long line = 0) const {
    throw LoadError(path_ + ": " + (line > 0 ? "line " + std::to_string(line) + ": " : "") + what);
  }

  std::string read_all() const { return read_bounded(path_, kMaxMeshFileBytes); }

  void add_triangle(int a, int b, int c, long line) {
    if (mesh_.triangles.size() >= kMaxMeshTriangles)
      fail("more than " + std::to_string(kMaxMeshTriangles) +
               " triangles (simplify the mesh: a grasped object needs hundreds)",
           line);
    mesh_.triangles.push_back({a, b, c});
  }

  Eigen::Vector3d point(double x, double y, double z, long line) const {
    const Eigen::Vector3d v = scale_ * Eigen::Vector3d(x, y, z);
    if (!v.allFinite() || v.cwiseAbs().maxCoeff() > 1e3)
      fail("a coordinate that is not finite or beyond 1000 m", line);
    return v;
  }

  // A vertex of an STL, merged with an earlier one at the same coordinates.
  int weld(const Eigen::Vector3d& v) {
    const auto [it, inserted] = welded_.emplace(std::array<double, 3>{v.x(), v.y(), v.z()},
                                                static_cast<int>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(v);
    return it->second;
  }

  void obj(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::istringstream words(line);
      std::string tag;
      if (!(words >> tag)) continue;
      if (tag == "v") {
        double x, y, z;
        if (!(words >> x >> y >> z)) fail("expected 'v x y z'", number);
        mesh_.vertices.push_back(point(x, y, z, number));
      } else if (tag == "f") {
        std::vector<int> corners;
        std::string corner;
        while (words >> corner) {
          // v, v/vt, v//vn or v/vt/vn: the vertex is before the first '/'.
          const std::string index = corner.substr(0, corner.find('/'));
          char* end = nullptr;
          errno = 0;
          const long i = std::strtol(index.c_str(), &end, 10);
          if (index.empty() || *end != '\0' || errno != 0 || i == 0)
            fail("'" + cut_for_message(corner) + "' is not a vertex index", number);
          const long n = static_cast<long>(mesh_.vertices.size());
          const long k = i > 0 ? i - 1 : n + i;  // negative: counted back from the last
          if (k < 0 || k >= n)
            fail("vertex " + std::to_string(i) + " is not defined before this face (" +
                     std::to_string(n) + " so far)",
                 number);
          corners.push_back(static_cast<int>(k));
        }
        if (corners.size() < 3) fail("a face needs at least 3 corners", number);
        for (std::size_t j = 1; j + 1 < corners.size(); ++j)
          add_triangle(corners[0], corners[j], corners[j + 1], number);
      }
    }
  }

  void binary_stl(const std::string& data, std::uint32_t count) {
    for (std::uint32_t t = 0; t < count; ++t) {
      const char* p = data.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;  // past the normal
      std::array<int, 3> corner{};
      for (int k = 0; k < 3; ++k) {
        float xyz[3];
        std::memcpy(xyz, p + 12 * k, sizeof xyz);
        corner[k] = weld(point(xyz[0], xyz[1], xyz[2], 0));
      }
      add_triangle(corner[0], corner[1], corner[2], 0);
    }
  }

  void ascii_stl(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    long number = 0;
    std::vector<int> facet;
    bool ended = false;  // an ASCII STL ends with 'endsolid': without it, the file was cut
    while (std::getline(in, line)) {
      ++number;
      std::istringstream words(line);
      std::string tag;
      if (!(words >> tag)) continue;
      tag = lower(tag);
      if (ended) fail("'" + cut_for_message(tag) + "' after 'endsolid'", number);
      if (tag == "vertex") {
        double x, y, z;
        if (!(words >> x >> y >> z)) fail("expected 'vertex x y z'", number);
        facet.push_back(weld(point(x, y, z, number)));
      } else if (tag == "endfacet") {
        if (facet.size() != 3) fail("a facet needs exactly 3 vertices", number);
        add_triangle(facet[0], facet[1], facet[2], number);
        facet.clear();
      } else if (tag == "endsolid") {
        ended = true;
      } else if (tag != "solid" && tag != "facet" && tag != "outer" && tag != "endloop") {
        fail("'" + cut_for_message(tag) + "' is not STL", number);
      }
    }
    if (!ended) fail("no 'endsolid': the file ends early (cut short?)", number);
  }

  model::ConvexMesh parse(const std::string& data) {
    const std::string ext = lower(std::filesystem::path(path_).extension().string());
    if (ext == ".obj") {
      obj(data);
    } else if (ext == ".stl") {
      std::uint32_t count = 0;
      if (data.size() >= 84) std::memcpy(&count, data.data() + 80, sizeof count);
      if (data.size() >= 84 && data.size() == 84 + 50 * static_cast<std::size_t>(count))
        binary_stl(data, count);
      else if (data.compare(0, 5, "solid") == 0)
        ascii_stl(data);
      else
        fail("neither binary STL (its size does not match its triangle count) nor ASCII STL");
    } else {
      fail("expected an .obj or .stl file");
    }
    return mesh_;
  }

 private:
  std::string path_;
  double scale_;
  model::ConvexMesh mesh_;
  std::map<std::array<double, 3>, int> welded_;
};

}  // namespace

model::ConvexMesh read_mesh_file(const std::filesystem::path& path, double scale) {
  Parser parser(path, scale);
  return parser.parse(parser.read_all());
}

model::ConvexMesh parse_mesh(const std::string& data, const std::string& name, double scale) {
  if (data.size() > kMaxMeshFileBytes)
    throw LoadError(name + ": more than " + std::to_string(kMaxMeshFileBytes) + " bytes");
  return Parser(name, scale).parse(data);
}

}  // namespace handsim::scenario
