#pragma once
// An off-screen OpenGL context: OSMesa (Mesa's llvmpipe, no display, no GPU) with an
// OpenGL 3.3+ core profile, current on the creating thread. The GL entry points come
// straight from libOSMesa (it exports the whole API), so no loader is needed.
//
// Threads: a context is current on one thread only. create() makes the new context
// current on the calling thread (in place of the one current there before, if any). Make
// every GL call that should reach it (SceneRenderer's) on that thread while it is current,
// and destroy it there, after the SceneRenderers that use it. A thread that renders needs
// a GLContext of its own; a GLContext is not to be handed to or shared with another thread.
#include <memory>
#include <string>
#include <vector>

namespace tourgen {

class GLContext {
 public:
  /// nullptr with `why` when OSMesa cannot give a 3.3 core context.
  static std::unique_ptr<GLContext> create(std::string& why);
  ~GLContext();
  GLContext(const GLContext&) = delete;
  GLContext& operator=(const GLContext&) = delete;
  /// "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6"
  std::string description() const;

 private:
  GLContext() = default;
  void* ctx_ = nullptr;                 // OSMesaContext
  std::vector<unsigned char> buffer_;   // the 16 x 16 default framebuffer (frames use FBOs)
};

}  // namespace tourgen
