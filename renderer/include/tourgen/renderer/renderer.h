#pragma once
// tourgen::renderer — the off-screen renderer, the one public header of the component
// (renderer/ at the top level; swap it for another backend behind the same calls).
// It knows scenes, cameras and the guide's figure, nothing of planners: the frame poses
// between planner steps are the pipeline's (tourgen/pipeline/frame_poses.h).
//
// Three parts, in the order a caller needs them:
//   GLContext      an OSMesa context, current on the creating thread;
//   SceneRenderer  a Scene drawn for a RenderCamera, with the guide's avatar and its
//                  visibility counted (FrameStats);
//   the avatar     the guide as a procedural figure posed for a walk cycle.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

// ---- The guide's avatar ------------------------------------------------------------
// The guide's avatar: a simple, recognisable human figure built in code (head, hair,
// torso, arms, legs, shoes), posed for one frame of a walk cycle. World frame (DESIGN.md):
// +Y up, metres; the figure stands on its feet point and faces its heading.

enum class AvatarPart : uint8_t { Skin = 0, Shirt = 1, Trousers = 2, Shoes = 3, Hair = 4 };
constexpr int kAvatarParts = 5;

struct AvatarPose {
  double x_m = 0, y_m = 0, z_m = 0;  ///< the point between the feet, on the floor (world)
  double heading_rad = 0;            ///< map frame: counter-clockwise seen from above, 0 = +x,
                                     ///< so the figure faces world (cos h, 0, -sin h)
  double phase_rad = 0;              ///< walk cycle phase: 2 pi per two steps
  double stride = 0;                 ///< swing amplitude 0 (standing still) .. 1 (full walk)
};

/// Triangles like Scene's (9 floats per triangle, positions and unit normals at the same
/// offsets, counter-clockwise seen from outside), one part per triangle for its colour.
struct AvatarMesh {
  std::vector<float> positions, normals;
  std::vector<AvatarPart> parts;
  std::size_t triangleCount() const { return parts.size(); }
};

/// The figure `height_m` tall (head top), posed. Deterministic; a few thousand triangles.
AvatarMesh buildAvatar(const AvatarPose& pose, double height_m = 1.75);

/// The part colours (linear RGB in [0, 1]): a high-visibility vest, dark trousers, so the
/// guide stands out in a grey factory.
void avatarColour(AvatarPart part, float rgb[3]);

// ---- The off-screen context ----------------------------------------------------------
// An off-screen OpenGL context: OSMesa (Mesa's llvmpipe, no display, no GPU) with an
// OpenGL 3.3+ core profile, current on the creating thread. The GL entry points come
// straight from libOSMesa (it exports the whole API), so no loader is needed.
//
// Threads: a context is current on one thread only. create() makes the new context
// current on the calling thread (in place of the one current there before, if any). Make
// every GL call that should reach it (SceneRenderer's) on that thread while it is current,
// and destroy it there, after the SceneRenderers that use it. A thread that renders needs
// a GLContext of its own; a GLContext is not to be handed to or shared with another thread.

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

// ---- The scene renderer --------------------------------------------------------------
// Frames of a Scene and the guide's avatar, drawn off-screen with OpenGL 3.3 core into a
// multisampled framebuffer and read back as RGB. The Scene goes to the GL once: one
// vertex buffer, triangles grouped by object and material and split into compact
// chunks, a draw per chunk; per-pixel lighting
// with the VRML/X3D material model (diffuse, specular, emissive, shininess,
// transparency), a headlight plus the model's own lights, textures where the model has
// them. Needs a current GLContext on the calling thread.
//
// Threads: not thread-safe. A SceneRenderer calls into whichever GL context is current,
// so construct it, draw with it and destroy it on the thread of its GLContext, while that
// context is current and alive. Renderers sharing one context draw one after the other
// (draw() sets all the GL state it uses). The Scene is held by reference: it must outlive
// the renderer and not change meanwhile. Renderers on different threads, each with its own
// GLContext, share no state of tourgen's (stb_image's flip flag is set per thread);
// whether OSMesa then renders them concurrently is not tested here.

/// A pinhole camera in world coordinates (+Y up, metres).
struct RenderCamera {
  double eye[3] = {0, 1.7, 5};
  double target[3] = {0, 1.3, 0};
  double up[3] = {0, 1, 0};
  double fov_y_rad = 1.0471976;  ///< vertical field of view
  double near_m = 0.05, far_m = 1000;
};

/// Column-major 4 x 4 matrices of a camera for an aspect ratio (OpenGL conventions).
void viewMatrix(const RenderCamera& cam, float out[16]);
void projectionMatrix(const RenderCamera& cam, double aspect, float out[16]);

struct FrameStats {
  long guide_visible_samples = 0;  ///< the avatar's samples that pass the depth test
  long guide_samples = 0;          ///< the avatar's samples drawn alone (0: out of frame)
  int chunks_drawn = 0;            ///< opaque chunks drawn
  int chunks_culled = 0;           ///< opaque chunks outside the view, not drawn
  double visibleFraction() const { return guide_samples > 0 ? double(guide_visible_samples) / guide_samples : 0.0; }
};

// ---- The object-ID pass ----------------------------------------------------------------
// One 16-bit value per pixel naming what the pixel shows: 0 the background, object k of
// the Scene (Scene::objects[k]) the value k + 1, the guide's avatar kIdGuide. A Scene of more
// objects than values shares kIdMoreObjects among the rest (objectIdValue).
constexpr uint16_t kIdBackground = 0;
constexpr uint16_t kIdGuide = 65535;
constexpr uint16_t kIdMoreObjects = 65534;
/// The ID value of Scene object `object` (its index): object + 1, at most kIdMoreObjects.
inline uint16_t objectIdValue(uint32_t object) {
  return object + 1u >= kIdMoreObjects ? kIdMoreObjects : static_cast<uint16_t>(object + 1u);
}

class SceneRenderer {
 public:
  /// width, height: pixels [Limit: 1..8192]; samples: multisampling (1 = none, default 4).
  /// Unreadable textures are warnings in `diag` (the material renders untextured).
  SceneRenderer(const Scene& scene, int width, int height, int samples, Diagnostics& diag);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;
  /// False (with error()) when the GL could not give the framebuffer or the shaders.
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  int width() const { return w_; }
  int height() const { return h_; }

  /// Draws the scene and (when given) the avatar from `cam`; `rgb` gets width x height x 3
  /// bytes, rows top first. The avatar's visibility against the scene is counted with
  /// occlusion queries in the same pass (the paper plans in 2D; this is the 3D check).
  /// Opaque chunks whose box is outside the view are not drawn; the rest are drawn
  /// nearest first. The backs of one-sided triangles (Scene::one_sided) are not drawn. The frame depends on `cam` and the world time (setWorldTime) alone, so shards give one run's bytes.
  FrameStats draw(const RenderCamera& cam, const AvatarMesh* avatar, std::vector<uint8_t>& rgb);
  /// The object-ID pass of the same camera: `ids` gets width x height values (rows top
  /// first, objectIdValue / kIdGuide / kIdBackground) with the colour pass's geometry,
  /// culling, depth test and sample positions, each sample holding one value (never a
  /// blend of two). A pixel's value is the one most of its samples hold: what the colour
  /// pixel mostly shows. `others` (when given) gets, per pixel, another value some of its
  /// samples hold (an edge's other side, a sliver thinner than a pixel), 0 when all
  /// samples agree. Surfaces more than half transparent are looked through (they hold no
  /// value); less transparent ones hold theirs. Call after draw() with the same camera
  /// and avatar; the first call makes the pass's framebuffers and shaders (false with
  /// error() when the GL cannot).
  bool drawIds(const RenderCamera& cam, const AvatarMesh* avatar, std::vector<uint16_t>& ids,
               std::vector<uint16_t>* others = nullptr);
  /// Off: every opaque chunk and every back face is drawn (for comparisons). On by default.
  void setCulling(bool on) { culling_ = on; }
  /// The model's own animation (Scene::animation) as it is at world time t_s [s]: the next
  /// draw() and drawIds() move each animated object's chunks rigidly by its node's D(t)
  /// (normals with them, boxes re-bounded for culling), give routed material fields their
  /// values at t, and leave out objects a switch hides at t. The pose is evaluated here, once
  /// per call (no allocation after the first); t_s is 0 until this is called. A frame thus
  /// depends on the camera and t_s alone. A scene without animation draws as before (the
  /// same shaders, byte for byte); one whose animation is not valid (animationProblems) is
  /// drawn at rest, with a warning at construction.
  void setWorldTime(double t_s);
  double worldTime() const { return world_t_s_; }

 private:
  struct Batch {  // a chunk: triangles of one object and material, one draw
    int first = 0, count = 0;  // indices
    int material = 0;
    unsigned texture = 0;
    bool transparent = false;
    bool one_sided = false;  // its back faces are not drawn (Scene::one_sided)
    uint16_t id = 0;         // objectIdValue of its object
    float opacity = 1;       // 1 - transparency
    Bounds3f box;            // world box at the current pose (culling, order)
    // The animation: its object's AnimNode (-1: static), its box at rest, whether its
    // material's fields are routed, whether it is left out at the current pose.
    int node = -1;
    uint32_t object = 0;
    Bounds3f rest_box;
    bool material_animated = false;
    bool hidden = false;
    bool mirrored = false;   // its node's D(t) mirrors (both sides drawn)
  };
  /// The scene to the GL, once: textures, chunks (batches_), vertex and index buffers.
  void uploadScene(const Scene& scene, Diagnostics& diag);
  /// One GL texture per distinct image of the materials (into textures_); each material's
  /// texture (0: none). Images not drawn are warnings in `diag`.
  std::vector<unsigned> uploadTextures(const Scene& scene, Diagnostics& diag);
  /// One image file as a GL texture (0: not drawn, with a warning naming `file` in
  /// `source`'s diagnostics). Opened without waiting and read only as a regular file; its
  /// size read from its header first: skipped when decoding it does not fit the memory
  /// budget beside `resident_bytes` (the textures before it), halved until it fits with
  /// its mipmaps (w x h x 4 x 4/3) otherwise, with a warning naming the figure.
  unsigned uploadTexture(const std::string& file, const std::string& source, double& resident_bytes, Diagnostics& diag);
  /// A Batch per chunk of `order` (wholly transparent materials left out) into batches_.
  void makeBatches(const Scene& scene, const std::vector<uint32_t>& order,
                   const std::vector<std::pair<std::size_t, std::size_t>>& chunks,
                   const std::vector<unsigned>& material_texture);
  /// The scene's vertex and index buffers and the avatar's (empty) vertex buffer, each in its VAO.
  void uploadBuffers(const std::vector<float>& vertices, const std::vector<uint32_t>& indices);
  void drawBatch(const Batch& b);
  void drawOpaque(const RenderCamera& cam, const float view_proj[16], FrameStats& stats);
  void drawTransparent(const RenderCamera& cam, const float view_proj[16]);
  void setMaterial(const Material& m, unsigned texture);
  void setCullFace(bool on);
  void drawAvatar(const AvatarMesh& avatar);
  /// The avatar's triangles into its vertex buffer, grouped by part; part p's vertices are
  /// [first[p], first[p + 1]).
  void uploadAvatar(const AvatarMesh& avatar, int first[kAvatarParts + 1]);
  /// The view and projection matrices and their product (view_proj) for `cam`.
  void cameraMatrices(const RenderCamera& cam, float view[16], float proj[16], float view_proj[16]) const;
  /// Indices of batches_ in view (culling_), opaque or transparent ones, nearest first, into order_.
  void batchesInView(const RenderCamera& cam, const float view_proj[16], bool transparent, FrameStats* stats);
  bool makeIdPass();
  /// The animation the renderer draws (nullptr: none, or not valid, with a warning).
  void setUpAnimation(Diagnostics& diag);
  /// Program slot `slot` (0..3 programs_, 4 the ID pass; in use) gets node `node`'s model
  /// and normal matrices (-1: the identity) unless it has them already.
  void useModel(int slot, int node);

  const Scene& scene_;
  int w_, h_, samples_;
  std::string error_;
  unsigned programs_[4] = {0, 0, 0, 0};  // by (textured, specular)
  int material_uniforms_[4][6] = {};     // per program: diffuse, specular, emissive, ambient, shininess, alpha
  unsigned program_ = 0, vao_ = 0, vbo_ = 0, avatar_vao_ = 0, avatar_vbo_ = 0, ibo_ = 0;
  unsigned fbo_ms_ = 0, rb_color_ms_ = 0, rb_depth_ms_ = 0, fbo_ = 0, rb_color_ = 0;
  unsigned query_[2] = {0, 0};
  unsigned id_program_ = 0, id_resolve_program_ = 0, id_resolve_vao_ = 0;
  unsigned fbo_ids_ = 0, tex_ids_ms_ = 0, rb_ids_depth_ = 0, fbo_ids_resolved_ = 0, rb_ids_ = 0;
  int id_samples_ = 1;
  int id_uniforms_[3] = {-1, -1, -1};  // u_view, u_proj, u_id
  std::vector<Batch> batches_;
  std::vector<std::pair<double, int>> order_;  // this frame's drawing order
  bool culling_ = true;
  bool cull_face_ = false;  // GL_CULL_FACE as last set
  std::vector<unsigned> textures_;
  std::vector<float> avatar_data_;
  float background_[3] = {0.75f, 0.78f, 0.82f};
  std::vector<uint8_t> readback_;
  // The animation (setWorldTime): the set, its pose at world_t_s_, the materials then, per
  // AnimNode its D(t) (16 floats, column-major) and normal matrix (9 floats), the batches
  // that change with it, and per program slot the node whose matrices it holds (-2: none).
  const AnimationSet* anim_ = nullptr;
  double world_t_s_ = 0;
  AnimPose pose_;
  std::vector<Material> materials_now_;
  std::vector<float> model_now_, normal_now_;
  std::vector<uint8_t> node_mirrors_;  // per AnimNode: D(t) has a negative determinant
  std::vector<int> animated_batches_;
  int loaded_node_[5] = {-2, -2, -2, -2, -2};
  int model_uniforms_[5][2] = {{-1, -1}, {-1, -1}, {-1, -1}, {-1, -1}, {-1, -1}};  // u_model, u_normal_matrix
  int program_slot_ = 3;  // the slot of program_
};

}  // namespace tourgen
