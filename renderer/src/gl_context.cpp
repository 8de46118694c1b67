#include "tourgen/renderer/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

namespace tourgen {

std::unique_ptr<GLContext> GLContext::create(std::string& why) {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) {
    why = "OSMesa cannot create an OpenGL 3.3 core context (is Mesa's libosmesa6 installed?)";
    return nullptr;
  }
  std::unique_ptr<GLContext> c(new GLContext);
  c->ctx_ = ctx;
  c->buffer_.assign(16 * 16 * 4, 0);
  if (!OSMesaMakeCurrent(ctx, c->buffer_.data(), GL_UNSIGNED_BYTE, 16, 16)) {
    why = "OSMesa cannot make its context current";
    return nullptr;
  }
  return c;
}

GLContext::~GLContext() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

std::string GLContext::description() const {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + ", OpenGL " + (v ? v : "?");
}

}  // namespace tourgen
