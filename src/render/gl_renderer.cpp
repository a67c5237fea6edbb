// The GL half of the renderer, built as a module (libhandsim_render_gl.so) that
// renderer.cpp loads when a run first renders: a process that never draws never loads
// OSMesa and LLVM. Its one entry point is handsim_render_gl_create (backend.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>

#include <GL/gl.h>

#include "backend.h"
#include "gl_context.h"

namespace handsim::render {
namespace {

constexpr int kSlices = 20;  // around an axis: smooth enough at 640 x 480
constexpr int kStacks = 12;  // from pole to pole

void color(const Color& c) { glColor3f(c.r, c.g, c.b); }

void multiply(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d m = T.matrix();  // column-major, as GL wants
  glMultMatrixd(m.data());
}

void draw_box(const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = 0.5 * size;
  glBegin(GL_QUADS);
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n(axis) = side;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      glNormal3d(n.x(), n.y(), n.z());
      for (auto [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        Eigen::Vector3d p;
        p(axis) = side * h(axis);
        p(u) = a * h(u);
        p(v) = side * b * h(v);  // counter-clockwise seen from outside
        glVertex3d(p.x(), p.y(), p.z());
      }
    }
  glEnd();
}

// A sphere of radius r centred at z0 on the z axis; `half` = +1 upper, -1 lower, 0 whole.
void draw_sphere(double r, double z0, int half) {
  const int first = half > 0 ? kStacks / 2 : 0, last = half < 0 ? kStacks / 2 : kStacks;
  for (int i = first; i < last; ++i) {
    const double a0 = M_PI * (-0.5 + double(i) / kStacks),
                 a1 = M_PI * (-0.5 + double(i + 1) / kStacks);
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= kSlices; ++j) {
      const double b = 2 * M_PI * j / kSlices;
      for (double a : {a1, a0}) {
        const double x = std::cos(a) * std::cos(b), y = std::cos(a) * std::sin(b), z = std::sin(a);
        glNormal3d(x, y, z);
        glVertex3d(r * x, r * y, z0 + r * z);
      }
    }
    glEnd();
  }
}

// A cylinder of radius r from z0 to z1 (z1 > z0), radius r1 at z1 for a cone.
void draw_cylinder(double r, double r1, double z0, double z1) {
  const double slope = (r - r1) / (z1 - z0);
  glBegin(GL_QUAD_STRIP);
  for (int j = 0; j <= kSlices; ++j) {
    const double b = 2 * M_PI * j / kSlices, c = std::cos(b), s = std::sin(b);
    const Eigen::Vector3d n = Eigen::Vector3d(c, s, slope).normalized();
    glNormal3d(n.x(), n.y(), n.z());
    glVertex3d(r1 * c, r1 * s, z1);
    glVertex3d(r * c, r * s, z0);
  }
  glEnd();
}

// A unit disk at height z, facing +z (up = true) or -z, wound counter-clockwise seen from
// the side it faces.
void draw_disk(double z, bool up) {
  glBegin(GL_TRIANGLE_FAN);
  glNormal3d(0, 0, up ? 1 : -1);
  glVertex3d(0, 0, z);
  for (int j = 0; j <= kSlices; ++j) {
    const double b = (up ? 2 : -2) * M_PI * j / kSlices;
    glVertex3d(std::cos(b), std::sin(b), z);
  }
  glEnd();
}

// Flat-shaded triangles: each face keeps its own normal, so edges stay crisp.
void draw_mesh(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& tris) {
  glBegin(GL_TRIANGLES);
  for (const auto& t : tris) {
    const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
    glNormal3d(n.x(), n.y(), n.z());
    for (int i : t) glVertex3d(v[i].x(), v[i].y(), v[i].z());
  }
  glEnd();
}

// Unit meshes, compiled once per context into display lists: Mesa keeps them as vertex
// buffers, where immediate mode would send every vertex from the CPU every frame.
struct Meshes {
  GLuint base = 0;
  enum : GLuint { kSphere, kUpper, kLower, kCylinder, kCone, kOpenCone, kCount };
  Meshes() {
    base = glGenLists(kCount);
    glNewList(base + kSphere, GL_COMPILE);
    draw_sphere(1, 0, 0);
    glEndList();
    glNewList(base + kUpper, GL_COMPILE);
    draw_sphere(1, 0, 1);
    glEndList();
    glNewList(base + kLower, GL_COMPILE);
    draw_sphere(1, 0, -1);
    glEndList();
    glNewList(base + kCylinder, GL_COMPILE);  // closed: culled faces leave no holes
    draw_cylinder(1, 1, 0, 1);
    draw_disk(0, false);
    draw_disk(1, true);
    glEndList();
    glNewList(base + kCone, GL_COMPILE);
    draw_cylinder(1, 0, 0, 1);
    draw_disk(0, false);
    glEndList();
    glNewList(base + kOpenCone, GL_COMPILE);  // the mantle alone, for a friction cone
    draw_cylinder(1, 0, 0, 1);
    glEndList();
  }
  // Mesh `which` scaled by (r, r, h) after a shift of z0 along z (GL_NORMALIZE keeps the
  // normals right under the scaling).
  void draw(GLuint which, double r, double z0 = 0, double h = 0) const {
    glPushMatrix();
    glTranslated(0, 0, z0);
    glScaled(r, r, h > 0 ? h : r);
    glCallList(base + which);
    glPopMatrix();
  }
};

// `grow` (m) thickens every part, for the outline pass.
void draw_arrow(const Arrow& a, const Meshes& meshes, double grow) {
  const double len = a.vector_W.norm();
  if (!(len > kDrawnLength)) return;
  glPushMatrix();
  const Eigen::Quaterniond q =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a.vector_W / len);
  multiply(Eigen::Translation3d(a.tip_W - a.vector_W) * q);
  const double head = std::min(0.35 * len, 0.008), shaft_r = 0.0009 * a.thickness + grow,
               head_r = 0.0024 * a.thickness + grow;
  if (len - head > 0) meshes.draw(Meshes::kCylinder, shaft_r, -grow, len - head + grow);
  meshes.draw(Meshes::kCone, head_r, len - head, head + grow);
  glPopMatrix();
}

// Arrows with a dark outline: each drawn slightly thicker in dark grey with its front
// faces culled (only the rim behind the arrow shows), then as it is.
void draw_arrows(const std::vector<Arrow>& arrows, const Meshes& meshes) {
  constexpr double kOutline = 0.0004;  // m
  glCullFace(GL_FRONT);
  glDisable(GL_LIGHTING);
  glColor3f(0.12f, 0.12f, 0.14f);
  for (const Arrow& a : arrows) draw_arrow(a, meshes, kOutline);
  glEnable(GL_LIGHTING);
  glCullFace(GL_BACK);
  for (const Arrow& a : arrows) {
    color(a.color);
    draw_arrow(a, meshes, 0);
  }
}

// Translucent, both sides, over what is drawn and hidden by the object alone (the depth
// buffer holds only the shapes that hide arrows), writing no depth.
void draw_cones(const std::vector<Cone>& cones, const Meshes& meshes) {
  if (cones.empty()) return;
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDisable(GL_CULL_FACE);
  glDepthMask(GL_FALSE);
  for (const Cone& c : cones) {
    glPushMatrix();
    // The mesh's base at z = -length, its apex at the origin, opening along -z: the
    // cone's axis is the frame's -z.
    multiply(Eigen::Translation3d(c.apex_W) *
             Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), -c.axis_W));
    glColor4f(c.color.r, c.color.g, c.color.b, 0.35f);
    meshes.draw(Meshes::kOpenCone, c.length * std::tan(c.half_angle), -c.length, c.length);
    glPopMatrix();
  }
  glDepthMask(GL_TRUE);
  glEnable(GL_CULL_FACE);
  glDisable(GL_BLEND);
}

void draw_shape(const Shape& s, const Meshes& meshes) {
  glPushMatrix();
  multiply(s.pose_W);
  color(s.color);
  switch (s.kind) {
    case Shape::Kind::kBox:
      draw_box(s.size);
      break;
    case Shape::Kind::kSphere:
      meshes.draw(Meshes::kSphere, s.size.x());
      break;
    case Shape::Kind::kCapsule: {
      const double r = s.size.x(), half = 0.5 * s.size.y();
      if (half > 0) meshes.draw(Meshes::kCylinder, r, -half, 2 * half);
      meshes.draw(Meshes::kUpper, r, half);
      meshes.draw(Meshes::kLower, r, -half);
      break;
    }
    case Shape::Kind::kCylinder:
      meshes.draw(Meshes::kCylinder, s.size.x(), -0.5 * s.size.y(), s.size.y());
      break;
    case Shape::Kind::kMesh:
      if (s.vertices != nullptr && s.triangles != nullptr) draw_mesh(*s.vertices, *s.triangles);
      break;
  }
  glPopMatrix();
}

void look_at(const Camera& c) {
  const Eigen::Vector3d f = (c.target_W - c.position_W).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(f.dot(up)) > 0.999) up = Eigen::Vector3d::UnitY();  // looking straight down
  const Eigen::Vector3d s = f.cross(up).normalized(), u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m.block<3, 1>(0, 3) = -m.block<3, 3>(0, 0) * c.position_W;
  glLoadMatrixd(m.data());
}

}  // namespace

class GlBackend final : public Backend {
 public:
  // meshes_ is made after context_, in the context current from its construction, which
  // is then released: render() makes it current on whichever thread calls it.
  GlBackend(int width, int height) : width_(width), height_(height), context_(width, height) {
    context_.release();
  }
  void render(const Scene& scene, const Camera& camera, Image& out) override;

 private:
  int width_, height_;
  GlContext context_;
  Meshes meshes_;
};

void GlBackend::render(const Scene& scene, const Camera& camera, Image& out) {
  context_.make_current();
  glViewport(0, 0, width_, height_);
  glClearColor(0.93f, 0.94f, 0.96f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);  // every mesh is closed and wound counter-clockwise outside

  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  const double near = 0.005, far = 5.0;  // m: the hand is centimetres from the camera
  const double h = near * std::tan(0.5 * camera.fov_deg * M_PI / 180), w = h * width_ / height_;
  glFrustum(-w, w, -h, h, near, far);
  glMatrixMode(GL_MODELVIEW);
  look_at(camera);

  // A key light from above and behind the camera, and some ambient light.
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_NORMALIZE);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const Eigen::Vector3d light =
      (camera.position_W - camera.target_W).normalized() + Eigen::Vector3d(0, 0, 1.5);
  const GLfloat dir[4] = {float(light.x()), float(light.y()), float(light.z()), 0.0f};
  const GLfloat diffuse[4] = {0.75f, 0.75f, 0.72f, 1}, ambient[4] = {0.35f, 0.35f, 0.38f, 1};
  glLightfv(GL_LIGHT0, GL_POSITION, dir);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);

  for (const Shape& s : scene.shapes) draw_shape(s, meshes_);
  // The arrows are hidden by the shapes that hide arrows (the object),
  // not by the fingers they start in: the depth buffer is made again from those alone.
  glClear(GL_DEPTH_BUFFER_BIT);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  for (const Shape& s : scene.shapes)
    if (s.hides_arrows) draw_shape(s, meshes_);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  draw_arrows(scene.arrows, meshes_);
  draw_cones(scene.cones, meshes_);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);

  // The time as a bar along the top edge, in the phase's colour.
  glDisable(GL_LIGHTING);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, 1, 0, 1, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  const double bar = 8.0 / height_;  // 8 pixels high
  glColor3f(0.8f, 0.8f, 0.82f);
  glRectd(0, 1 - bar, 1, 1);
  color(scene.progress_color);
  glRectd(0, 1 - bar, std::clamp(scene.progress, 0.0, 1.0), 1);
  glFinish();

  // GL reads bottom-up: flip into rows from the top, RGBA to RGB.
  out.width = width_;
  out.height = height_;
  out.rgb.resize(static_cast<std::size_t>(width_) * height_ * 3);
  const unsigned char* src = context_.pixels();
  for (int y = 0; y < height_; ++y) {
    const unsigned char* row = src + static_cast<std::size_t>(height_ - 1 - y) * width_ * 4;
    unsigned char* dst = &out.rgb[static_cast<std::size_t>(y) * width_ * 3];
    // Four bytes per pixel copied, three kept: each copy's alpha byte is overwritten by
    // the next pixel's red. The row's last pixel is copied byte by byte, so that nothing
    // is written past the row.
    for (int x = 0; x + 1 < width_; ++x) std::memcpy(dst + 3 * x, row + 4 * x, 4);
    const int last = width_ - 1;
    dst[3 * last] = row[4 * last];
    dst[3 * last + 1] = row[4 * last + 1];
    dst[3 * last + 2] = row[4 * last + 2];
  }
  context_.release();
}

}  // namespace handsim::render

extern "C" HandsimRenderGlStatus handsim_render_gl_create(int width, int height,
                                                          handsim::render::Backend** out,
                                                          char* error, std::size_t size) {
  try {
    *out = new handsim::render::GlBackend(width, height);
    return kCreated;
  } catch (const std::bad_alloc&) {
    return kOutOfMemory;
  } catch (const std::exception& e) {
    std::snprintf(error, size, "%s", e.what());
    return kFailed;
  }
}
