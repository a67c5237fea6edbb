// A fixed scene rendered headless against tests/golden/render_scene.png: 99% of channel
// values within 2 (as Drake compares software renderings). Regenerate, when a change of the
// renderer's look is intended, with HANDSIM_REGENERATE_GOLDEN=1 build/tests/render_golden_test.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "handsim/render/renderer.h"
#include "png_reader.h"

namespace handsim::render {
namespace {

const std::string kGolden = std::string(HANDSIM_SOURCE_DIR) + "/tests/golden/render_scene.png";

Scene fixed_scene() {
  Scene s;
  Shape support{Shape::Kind::kBox,
                Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.0085)),
                Eigen::Vector3d(0.2, 0.2, 0.017),
                {0.62f, 0.6f, 0.56f}};
  Shape box{Shape::Kind::kBox,
            Eigen::Translation3d(0, 0, 0.047) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()),
            Eigen::Vector3d(0.03, 0.03, 0.06),
            {0.93f, 0.55f, 0.18f}};
  Shape tip{Shape::Kind::kSphere,
            Eigen::Isometry3d(Eigen::Translation3d(0.026, 0.008, 0.05)),
            Eigen::Vector3d(0.008, 0, 0),
            {0.2f, 0.25f, 0.32f}};
  Shape link{
      Shape::Kind::kCapsule,
      Eigen::Translation3d(0.04, 0.01, 0.075) * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()),
      Eigen::Vector3d(0.006, 0.05, 0),
      {0.35f, 0.45f, 0.6f}};
  tip.hides_arrows = link.hides_arrows = false;  // the force arrows start inside the finger
  s.shapes = {support, box, tip, link};
  s.arrows = {{Eigen::Vector3d(0.018, 0.008, 0.05),
               Eigen::Vector3d(-0.02, 0.0, 0.015),
               {0.1f, 0.35f, 0.95f},
               2.2},
              {Eigen::Vector3d(0.018, 0.008, 0.05),
               Eigen::Vector3d(-0.019, 0.0, 0.014),
               {0.9f, 0.1f, 0.1f},
               1.0}};
  s.progress = 0.6;
  return s;
}

TEST(RenderGolden, FixedSceneMatchesTheGoldenImage) {
  Camera cam;
  cam.width = 320;
  cam.height = 240;
  Renderer r(cam.width, cam.height);
  Image img;
  r.render(fixed_scene(), cam, img);
  if (std::getenv("HANDSIM_REGENERATE_GOLDEN") != nullptr) {
    write_png(kGolden, img);
    GTEST_SKIP() << "regenerated " << kGolden;
  }
  Image golden;
  ASSERT_TRUE(read_png(kGolden, golden)) << kGolden;
  ASSERT_EQ(golden.width, img.width);
  ASSERT_EQ(golden.height, img.height);
  std::size_t close = 0;
  for (std::size_t i = 0; i < img.rgb.size(); ++i)
    close += std::abs(int(img.rgb[i]) - int(golden.rgb[i])) <= 2;
  EXPECT_GE(close, img.rgb.size() * 99 / 100)
      << close << " of " << img.rgb.size() << " channel values within 2";
}

}  // namespace
}  // namespace handsim::render
