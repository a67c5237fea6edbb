// What a frame shows, described without GL: shapes with poses and colours, force arrows,
// a camera, and a marker for time and phase. Filled from the simulation by the scenario
// layer; drawn by render/renderer.h. Nothing here knows ODE or OpenGL.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace handsim::render {

struct Color {
  float r = 0.8f, g = 0.8f, b = 0.8f;
};

struct Shape {
  enum class Kind { kBox, kSphere, kCapsule, kCylinder, kMesh };
  Kind kind = Kind::kBox;
  // The shape's frame: its centre, the axis of a capsule or a cylinder along local z.
  Eigen::Isometry3d pose_W = Eigen::Isometry3d::Identity();
  // box: edges; sphere: (radius); capsule: (radius, length between the caps' centres);
  // cylinder: (radius, height).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Color color;
  // false for the fingers (their own force arrows start inside them) and the floor
  bool hides_arrows = true;
  // mesh: closed triangles, wound counter-clockwise seen from outside, in the shape's
  // frame. Owned by whoever filled the scene, alive until it is drawn.
  const std::vector<Eigen::Vector3d>* vertices = nullptr;
  const std::vector<std::array<int, 3>>* triangles = nullptr;
};

// An arrow whose head ends at `tip_W`: drawn from tip_W - vector_W to tip_W, with a thin
// dark outline, hidden where shapes are in front of it.
struct Arrow {
  Eigen::Vector3d tip_W = Eigen::Vector3d::Zero();     // m
  Eigen::Vector3d vector_W = Eigen::Vector3d::Zero();  // m (a force times a scale)
  Color color;
  double thickness = 1.0;  // relative: a thicker arrow stays visible under a thinner one
};

// A friction cone: its apex at a contact, opening along `axis_W` (unit) by `half_angle`
// (rad, atan mu) over `length` (m); drawn translucent, after everything else.
struct Cone {
  Eigen::Vector3d apex_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();
  double half_angle = 0;
  double length = 0;
  Color color;
};

struct Camera {
  std::string name = "main";  // frames go to frames/<name>/
  // Framing the paper's hand and box with little empty space.
  Eigen::Vector3d position_W = Eigen::Vector3d(0.2, -0.24, 0.17);
  Eigen::Vector3d target_W = Eigen::Vector3d(0, 0, 0.075);
  double fov_deg = 32;  // vertical field of view
  int width = 640;
  int height = 480;
};

struct Scene {
  std::vector<Shape> shapes;
  std::vector<Arrow> arrows;
  std::vector<Cone> cones;
  double progress = 0;  // 0..1: drawn as a bar along the image's top edge (the time)
  Color progress_color{0.2f, 0.6f, 0.9f};  // the phase's colour
};

// An 8-bit RGB image, rows from the top.
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // width * height * 3
  const unsigned char* pixel(int x, int y) const { return &rgb[3 * (y * width + x)]; }
};

}  // namespace handsim::render
