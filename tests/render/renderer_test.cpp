#include "handsim/render/renderer.h"
#include "png_reader.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

namespace handsim::render {
namespace {

Scene red_box() {
  Scene s;
  Shape box;
  box.kind = Shape::Kind::kBox;
  box.size = Eigen::Vector3d(0.03, 0.03, 0.06);
  box.pose_W.translation() = Eigen::Vector3d(0, 0, 0.05);
  box.color = {0.85f, 0.2f, 0.15f};
  s.shapes.push_back(box);
  s.progress = 0.5;
  s.progress_color = {0.1f, 0.8f, 0.1f};
  return s;
}

Camera camera(int w, int h) {
  Camera c;
  c.position_W = Eigen::Vector3d(0.2, -0.25, 0.12);
  c.target_W = Eigen::Vector3d(0, 0, 0.05);
  c.width = w;
  c.height = h;
  return c;
}

TEST(Renderer, DrawsTheBoxWhereItIsInAnImageOfTheRightSize) {
  Renderer r(160, 120);
  Image img;
  r.render(red_box(), camera(160, 120), img);
  ASSERT_EQ(img.width, 160);
  ASSERT_EQ(img.height, 120);
  ASSERT_EQ(img.rgb.size(), 160u * 120u * 3u);
  // The camera looks at the box's centre: the image centre is box-coloured (red, lit).
  const unsigned char* c = img.pixel(80, 60);
  EXPECT_GT(c[0], 100);
  EXPECT_GT(c[0], 2 * c[1]);
  EXPECT_GT(c[0], 2 * c[2]);
  // A corner is background (light grey), not the box.
  const unsigned char* corner = img.pixel(5, 110);
  EXPECT_GT(corner[1], 200);
  // The time bar is at the top (rows are top-down): green on its left half, grey after.
  EXPECT_GT(img.pixel(20, 2)[1], 150);
  EXPECT_LT(img.pixel(20, 2)[0], 100);
  EXPECT_LT(img.pixel(140, 2)[1], 230);
  EXPECT_GT(img.pixel(140, 2)[0], 150);
}

// A cylinder and a mesh (a cube's twelve triangles) drawn where they are: red over the
// camera's target, background beside it.
TEST(Renderer, DrawsCylindersAndMeshes) {
  const std::vector<Eigen::Vector3d> corners = {{-0.015, -0.015, -0.015}, {0.015, -0.015, -0.015},
                                                {-0.015, 0.015, -0.015},  {0.015, 0.015, -0.015},
                                                {-0.015, -0.015, 0.015},  {0.015, -0.015, 0.015},
                                                {-0.015, 0.015, 0.015},   {0.015, 0.015, 0.015}};
  const std::vector<std::array<int, 3>> triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},
                                                     {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},
                                                     {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  std::array<int, 2> red_rows{};  // the cylinder's, the mesh's
  for (const Shape::Kind kind : {Shape::Kind::kCylinder, Shape::Kind::kMesh}) {
    SCOPED_TRACE(static_cast<int>(kind));
    Scene scene = red_box();
    Shape& s = scene.shapes.front();
    s.kind = kind;
    s.size = Eigen::Vector3d(0.015, 0.06, 0);  // the cylinder's radius and height
    s.vertices = &corners;
    s.triangles = &triangles;
    Renderer r(160, 120);
    Image img;
    r.render(scene, camera(160, 120), img);
    const unsigned char* c = img.pixel(80, 60);
    EXPECT_GT(c[0], 100);
    EXPECT_GT(c[0], 2 * c[1]);
    EXPECT_GT(img.pixel(20, 60)[1], 200) << "beside it: background";
    for (int y = 0; y < 120; ++y)
      red_rows[kind == Shape::Kind::kMesh] += img.pixel(80, y)[0] > 2 * img.pixel(80, y)[1];
  }
  // The cylinder is 6 cm tall, the cube 3 cm: about twice as many rows of the image.
  EXPECT_GT(red_rows[0], 1.6 * red_rows[1]) << red_rows[0] << " " << red_rows[1];
  EXPECT_GT(red_rows[1], 10);
}

TEST(Renderer, NotBlankAndWritesAPng) {
  Renderer r(64, 48);
  Image img;
  r.render(red_box(), camera(64, 48), img);
  int distinct = 0;
  for (std::size_t i = 3; i < img.rgb.size(); i += 3)
    distinct += img.rgb[i] != img.rgb[0] || img.rgb[i + 1] != img.rgb[1];
  EXPECT_GT(distinct, 100);
  const std::string path = ::testing::TempDir() + std::to_string(getpid()) + "_frame.png";
  write_png(path, img);
  // The file decodes to the very image: same size, every byte.
  Image back;
  ASSERT_TRUE(read_png(path, back)) << path;
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.height, img.height);
  EXPECT_TRUE(back.rgb == img.rgb);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(Renderer, BadCamerasAreNamed) {
  Camera c = camera(640, 480);
  EXPECT_EQ(camera_problem(c), "");
  c.width = 0;
  EXPECT_NE(camera_problem(c).find("image size"), std::string::npos);
  c = camera(640, 480);
  c.target_W = c.position_W;
  EXPECT_NE(camera_problem(c).find("target must differ"), std::string::npos);
  c = camera(640, 480);
  c.fov_deg = std::nan("");
  EXPECT_NE(camera_problem(c).find("finite"), std::string::npos);
  c = camera(640, 480);
  c.fov_deg = 180;
  EXPECT_NE(camera_problem(c).find("fov_deg"), std::string::npos);
}

}  // namespace
}  // namespace handsim::render
