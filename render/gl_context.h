#pragma once
// Off-screen OpenGL 3.3 core contexts behind one interface: OSMesa (llvmpipe) today; EGL
// surfaceless is the successor once Mesa drops OSMesa (Mesa 25.1 removed it).

#include <memory>
#include <string>

namespace tstsim::render {

/// An off-screen GL 3.3 core context with a default framebuffer of width x height RGBA8 + depth.
/// Not copyable or movable; one per thread; the GL functions act on whichever context was made
/// current last.
class GlContext {
 public:
  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  virtual ~GlContext() = default;

  /// Binds the context and its framebuffer to the calling thread.
  virtual void make_current() = 0;
  /// Framebuffer size in pixels.
  [[nodiscard]] virtual int width() const = 0;
  [[nodiscard]] virtual int height() const = 0;
  /// "GL_VERSION / GL_RENDERER" as reported by the driver (after make_current).
  [[nodiscard]] virtual std::string description() const = 0;
};

/// Creates an OSMesa core-profile context (version 3.3 requested). Sets LP_NUM_THREADS (llvmpipe
/// rasterizer threads) to the machine's core count unless the environment already sets it.
/// Throws std::runtime_error when the driver refuses.
[[nodiscard]] std::unique_ptr<GlContext> create_osmesa_context(int width, int height);

/// The default off-screen implementation of this build (OSMesa).
[[nodiscard]] std::unique_ptr<GlContext> create_offscreen_context(int width, int height);

}  // namespace tstsim::render
