#include "render/gl_context.h"

#include <GL/osmesa.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"

namespace tstsim::render {
namespace {

struct OsMesaDeleter {
  void operator()(osmesa_context* ctx) const { OSMesaDestroyContext(ctx); }
};

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(int width, int height) : width_(width), height_(height) {
    TSTSIM_DEMAND(width > 0 && height > 0);
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    ctx_.reset(OSMesaCreateContextAttribs(attribs, nullptr));
    if (!ctx_) throw std::runtime_error("OSMesa: cannot create a GL 3.3 core context");
    buffer_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
    make_current();
  }

  void make_current() override {
    if (!OSMesaMakeCurrent(ctx_.get(), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
      throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
    // Rows bottom-up, like every GL framebuffer (glReadPixels order).
    OSMesaPixelStore(OSMESA_Y_UP, 1);
  }

  [[nodiscard]] int width() const override { return width_; }
  [[nodiscard]] int height() const override { return height_; }
  [[nodiscard]] std::string description() const override {
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return std::string(version ? version : "?") + " / " + (renderer ? renderer : "?");
  }

 private:
  int width_;
  int height_;
  std::unique_ptr<osmesa_context, OsMesaDeleter> ctx_;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> create_osmesa_context(int width, int height) {
  if (std::getenv("LP_NUM_THREADS") == nullptr) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    setenv("LP_NUM_THREADS", std::to_string(cores).c_str(), 0);
  }
  return std::make_unique<OsMesaContext>(width, height);
}

std::unique_ptr<GlContext> create_offscreen_context(int width, int height) {
  return create_osmesa_context(width, height);
}

}  // namespace tstsim::render
