#include "trail/render/gl_context.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <malloc.h>

#include <algorithm>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace trail::render {
namespace detail {
bool MesaFenceGuardLinked();  // mesa_fence_guard.cpp
}
namespace {
constexpr int kPlaceholderSize = 16;
}

GlContext::GlContext() : placeholder_(kPlaceholderSize * kPlaceholderSize * 4) {
  // llvmpipe's fences need the guard against their use-after-free.
  if (!detail::MesaFenceGuardLinked()) throw std::logic_error("OSMesa: the fence guard is not linked");
  // llvmpipe allocates and frees large buffers every frame; glibc's default
  // trim threshold returns them to the kernel each time and makes rendering
  // about 3x slower (measured; docs/performance.md).
  // Setting the trim threshold also freezes glibc's adaptive mmap threshold
  // at 128 kB, which would send every frame-sized buffer to mmap/munmap and
  // page-fault it anew: raise that too.
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  // In the loop the tracker's thread shares the cores with llvmpipe's
  // rasteriser threads; with one rasteriser thread more than cores, the
  // frame's tiles keep flowing while the tracker holds a core (measured on 2
  // cores: real-time factor 11.3-12.0 with 3 threads against 9.6-10.4 with
  // 2, interleaved runs). Only a default: a set LP_NUM_THREADS is kept. The
  // images do not depend on it (tests/integration/determinism_across_threads).
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  setenv("LP_NUM_THREADS", std::to_string(cores + 1).c_str(), 0);
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                         OSMESA_DEPTH_BITS, 24,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3,
                         0};
  context_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!context_)
    throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core context (is libosmesa6 installed?)");
  MakeCurrent();
}

GlContext::~GlContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void GlContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), placeholder_.data(),
                         GL_UNSIGNED_BYTE, kPlaceholderSize, kPlaceholderSize))
    throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
}

std::string GlContext::Version() const {
  const auto* s = glGetString(GL_VERSION);
  return s ? reinterpret_cast<const char*>(s) : "";
}

std::string GlContext::RendererName() const {
  const auto* s = glGetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace trail::render
