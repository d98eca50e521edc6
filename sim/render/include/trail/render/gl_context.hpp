#pragma once
/// An off-screen OpenGL context on OSMesa (Mesa's llvmpipe, on the CPU):
/// core profile 3.3 or newer. Rendering goes to framebuffer objects; the
/// context's own buffer is a small placeholder.

#include <string>
#include <vector>

namespace trail::render {

class GlContext {
 public:
  /// Creates the context and makes it current on this thread. Throws
  /// std::runtime_error when OSMesa cannot give a core 3.3 context.
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// Makes this context current on the calling thread.
  void MakeCurrent();
  /// GL_VERSION and GL_RENDERER strings.
  std::string Version() const;
  std::string RendererName() const;

 private:
  void* context_{nullptr};  // OSMesaContext
  std::vector<unsigned char> placeholder_;
};

}  // namespace trail::render
