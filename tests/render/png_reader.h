// Decodes an 8-bit RGB PNG (what write_png writes) with libpng, for tests that check
// what a file holds rather than its signature.
#pragma once

#include <csetjmp>
#include <cstdio>
#include <string>

#include <png.h>

#include "handsim/render/renderer.h"

namespace handsim::render {

// False if the file cannot be opened, is not a PNG, or is not 8-bit RGB.
inline bool read_png(const std::string& path, Image& img) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  img.width = static_cast<int>(png_get_image_width(png, info));
  img.height = static_cast<int>(png_get_image_height(png, info));
  if (png_get_color_type(png, info) != PNG_COLOR_TYPE_RGB || png_get_bit_depth(png, info) != 8)
    png_error(png, "expected 8-bit RGB");
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (int y = 0; y < img.height; ++y)
    png_read_row(png, &img.rgb[static_cast<std::size_t>(y) * img.width * 3], nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return true;
}

}  // namespace handsim::render
