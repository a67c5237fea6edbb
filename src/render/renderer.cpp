// The renderer's front: it loads the GL module (gl_renderer.cpp) when the first Renderer
// is made, so that OSMesa, and the LLVM it pulls in, are mapped only into a process that
// draws. Also the two things every program may need without GL: the camera check and PNG.
#include "handsim/render/renderer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <png.h>
#include <stdlib.h>

#include "backend.h"

namespace handsim::render {
namespace {

constexpr const char* kModuleName = "libhandsim_render_gl.so";

// Where the module is: beside the running executable's install tree
// (HANDSIM_RENDER_MODULE_RELATIVE, from the binary directory to the module's), else where
// the build tree put it (HANDSIM_RENDER_MODULE_BUILD).
std::vector<std::filesystem::path> module_candidates() {
  std::vector<std::filesystem::path> paths;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    paths.push_back(exe.parent_path() / HANDSIM_RENDER_MODULE_RELATIVE / kModuleName);
    paths.push_back(exe.parent_path() / kModuleName);
  }
  paths.emplace_back(HANDSIM_RENDER_MODULE_BUILD);
  return paths;
}

// The module's entry point; dlopen counts references, so each Renderer opens it and
// closes it again.
struct Module {
  void* handle = nullptr;
  HandsimRenderGlCreate create = nullptr;
  Module() {
    // llvmpipe rasterises on threads of its own, one per core, unless LP_NUM_THREADS says
    // otherwise; it reads the variable once, when OSMesa makes its first context. A run
    // draws on the simulation's thread while PNG encoding and ffmpeg fill the other
    // core, so those threads only contend with them: drawing on the calling thread is
    // faster (docs/benchmarks.md, "Rendering speed"). A value the user set is kept.
    setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
    std::string tried;
    for (const auto& path : module_candidates()) {
      if (!std::filesystem::exists(path)) {
        tried += "\n  " + path.string() + ": not there";
        continue;
      }
      handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle == nullptr) {
        tried += "\n  " + path.string() + ": " + dlerror();
        continue;
      }
      create = reinterpret_cast<HandsimRenderGlCreate>(dlsym(handle, "handsim_render_gl_create"));
      if (create != nullptr) return;
      tried += "\n  " + path.string() + ": no handsim_render_gl_create";
      dlclose(handle);
      handle = nullptr;
    }
    throw std::runtime_error(std::string("rendering needs ") + kModuleName +
                             ", not loaded:" + tried);
  }
  ~Module() {
    if (handle != nullptr) dlclose(handle);
  }
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;
};

}  // namespace

struct Renderer::Impl {
  Module module;
  std::unique_ptr<Backend> backend;
};

Renderer::Renderer(int width, int height)
    : width_(width), height_(height), impl_(std::make_unique<Impl>()) {
  char error[256] = "";
  Backend* backend = nullptr;
  const HandsimRenderGlStatus status =
      impl_->module.create(width, height, &backend, error, sizeof error);
  if (status == kOutOfMemory) throw std::bad_alloc();
  if (status != kCreated) throw std::runtime_error(error);
  impl_->backend.reset(backend);
}

// The backend goes before the module that holds its code.
Renderer::~Renderer() {
  if (impl_) impl_->backend.reset();
}

void Renderer::render(const Scene& scene, const Camera& camera, Image& out) {
  if (camera.width != width_ || camera.height != height_)
    throw std::invalid_argument("camera size differs from the renderer's");
  impl_->backend->render(scene, camera, out);
}

std::string camera_problem(const Camera& c) {
  if (c.width <= 0 || c.height <= 0 || c.width > kMaxImageSide || c.height > kMaxImageSide)
    return "image size must be in [1, " + std::to_string(kMaxImageSide) + "] pixels";
  if (!c.position_W.allFinite() || !c.target_W.allFinite() || !std::isfinite(c.fov_deg))
    return "camera numbers must be finite";
  if ((c.target_W - c.position_W).norm() < kDrawnLength) return "target must differ from position";
  if (!(c.fov_deg > 0 && c.fov_deg < 180)) return "fov_deg must be in (0, 180)";
  return "";
}

void write_png(const std::string& path, const Image& image) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error(tmp + ": cannot write");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  png_init_io(png, f);
  png_set_compression_level(png, 1);        // fast: frames are many, disks are large
  png_set_filter(png, 0, PNG_FILTER_NONE);  // adaptive filtering costs more than it saves here
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, &image.rgb[static_cast<std::size_t>(y) * image.width * 3]);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw std::runtime_error(tmp + ": write error");
  std::filesystem::rename(tmp, path);
}

}  // namespace handsim::render
