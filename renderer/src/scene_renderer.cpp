#include "tourgen/renderer/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <unordered_map>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#define STB_IMAGE_IMPLEMENTATION
#define STBI_FAILURE_USERMSG
#include <stb_image.h>

#include "tourgen/base/limits.h"
#include "tourgen/base/regular_file.h"

namespace tourgen {
namespace {

/// The bytes of the image file `path`, opened without waiting (O_NONBLOCK: a FIFO or a
/// device put where a texture was would block the render for ever) and read only when
/// it is a regular file within the memory budget. False with `why` otherwise ("it is a
/// FIFO, not a regular file").
bool readTextureBytes(const std::string& path, std::string& bytes, std::string& why) {
  const RegularFile file = openRegularFile(path);
  if (file.fd < 0) {
    why = whyNotOpened(file);
    return false;
  }
  const int fd = file.fd;
  if (!fitsMemoryBudget(static_cast<double>(file.size_bytes), why)) {
    why = "the file's " + describeBytes(static_cast<double>(file.size_bytes)) + " " + why;
    ::close(fd);
    return false;
  }
  bytes.resize(static_cast<std::size_t>(file.size_bytes));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  bytes.resize(got);  // a file that shrank while read: what it holds now
  return true;
}

/// Memory of a texture of w x h texels: RGBA8 with its mipmap chain (4/3 of the base) [bytes].
double textureBytes(double w, double h) { return w * h * 4 * 4 / 3; }

/// `px` (w x h RGBA8) halved in each dimension (a 2 x 2 box filter; an odd last row or
/// column is averaged with itself).
std::vector<unsigned char> halveRgba(const unsigned char* px, int w, int h, int& w_out, int& h_out) {
  w_out = std::max(1, w / 2), h_out = std::max(1, h / 2);
  std::vector<unsigned char> out(static_cast<std::size_t>(w_out) * h_out * 4);
  for (int y = 0; y < h_out; ++y)
    for (int x = 0; x < w_out; ++x) {
      const int x0 = std::min(2 * x, w - 1), x1 = std::min(2 * x + 1, w - 1);
      const int y0 = std::min(2 * y, h - 1), y1 = std::min(2 * y + 1, h - 1);
      for (int c = 0; c < 4; ++c) {
        const int sum = px[(static_cast<std::size_t>(y0) * w + x0) * 4 + c] + px[(static_cast<std::size_t>(y0) * w + x1) * 4 + c] +
                        px[(static_cast<std::size_t>(y1) * w + x0) * 4 + c] + px[(static_cast<std::size_t>(y1) * w + x1) * 4 + c];
        out[(static_cast<std::size_t>(y) * w_out + x) * 4 + c] = static_cast<unsigned char>((sum + 2) / 4);
      }
    }
  return out;
}

constexpr int kMaxLights = 8;
constexpr std::size_t kChunkTriangles = 256;  // the most triangles in one chunk (one draw)
constexpr int kFloatsPerVertex = 8;  // position, normal, uv

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_view, u_proj;
out vec3 v_pos, v_normal;
out vec2 v_uv;
void main() {
  v_pos = a_pos;
  v_normal = a_normal;
  v_uv = a_uv;
  gl_Position = u_proj * u_view * vec4(a_pos, 1.0);
}
)";

// The same for a scene with animation: each chunk's object moved by its model matrix
// (identity for static chunks), normals by the inverse transpose of its 3 x 3 part, so
// positions and lighting are in the world frame at the frame's time.
const char* kAnimatedVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_view, u_proj, u_model;
uniform mat3 u_normal_matrix;
out vec3 v_pos, v_normal;
out vec2 v_uv;
void main() {
  vec4 p = u_model * vec4(a_pos, 1.0);
  v_pos = p.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  gl_Position = u_proj * u_view * p;
}
)";

const float kIdentity4[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
const float kIdentity3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// The ID pass: the object's value, nothing else (the vertex shader above), into every
// sample it covers.
const char* kIdFragmentShader = R"(#version 330 core
uniform uint u_id;
layout(location = 0) out uint frag_id;
void main() { frag_id = u_id; }
)";

// The ID pass's resolve: per pixel, the value most of its samples hold (the lowest sample
// first on a tie) and another value some sample holds (0 when all agree).
const char* kIdResolveVertexShader = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID & 2) * 2 - 1));
  gl_Position = vec4(p, 0.0, 1.0);
}
)";
const char* kIdResolveFragmentShader = R"(#version 330 core
uniform usampler2DMS u_ids;
uniform int u_samples;
layout(location = 0) out uvec2 frag;
void main() {
  ivec2 at = ivec2(gl_FragCoord.xy);
  uint v[8];
  for (int s = 0; s < u_samples; ++s) v[s] = texelFetch(u_ids, at, s).r;
  uint best = v[0], other = 0u;
  int best_n = 0;
  for (int s = 0; s < u_samples; ++s) {
    int n = 0;
    for (int t = 0; t < u_samples; ++t) n += v[t] == v[s] ? 1 : 0;
    if (n > best_n) {
      best = v[s];
      best_n = n;
    }
  }
  for (int s = 0; s < u_samples; ++s)
    if (v[s] != best && other == 0u) other = v[s];
  frag = uvec2(best, other);
}
)";

// VRML97 lighting (its §4.14): emissive + sum over lights of attenuation x spot x
// colour x (intensity x (diffuse N.L + specular (N.H)^(128 shininess)) + ambient x
// diffuse). Faces are lit from the side the viewer sees (models rarely say solid). The
// model's lights do not move, so they are written into the shader as constants (one
// unrolled term each); llvmpipe runs that several times faster than a loop over
// uniform arrays. The headlight follows the camera (a uniform).
const char* kFragmentHead = R"(
in vec3 v_pos, v_normal;
in vec2 v_uv;
uniform vec3 u_eye, u_diffuse, u_specular, u_emissive, u_head_dir;
uniform float u_ambient, u_shininess, u_alpha, u_head_intensity, u_head_ambient;
uniform sampler2D u_texture;
out vec4 frag;
vec3 n, to_eye, diffuse;
float shin;
vec3 term(vec3 l, float att, vec3 colour, float intensity, float ambient) {
  float nl = max(dot(n, l), 0.0);
  float spec = 0.0;
#ifdef SPECULAR
  if (nl > 0.0) spec = pow(max(dot(n, normalize(l + to_eye)), 0.0), shin);
#endif
  return att * colour * (intensity * (diffuse * nl + u_specular * spec) + ambient * u_ambient * diffuse);
}
void main() {
  n = normalize(v_normal);
  to_eye = normalize(u_eye - v_pos);
  if (dot(n, to_eye) < 0.0) n = -n;
  diffuse = u_diffuse;
  shin = max(128.0 * u_shininess, 1.0);
  float alpha = u_alpha;
#ifdef TEXTURED
  vec4 t = texture(u_texture, v_uv);
  diffuse *= t.rgb;
  alpha *= t.a;
#endif
  vec3 c = u_emissive + term(-u_head_dir, 1.0, vec3(1.0), u_head_intensity, u_head_ambient);
)";

std::string glslVec(const Vec3f& v) {
  char b[128];
  std::snprintf(b, sizeof b, "vec3(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return b;
}
std::string glslFloat(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

/// The fragment shader for a scene: the head above, one term per light that is on (at
/// most `max_lights`), then the output.
std::string fragmentShader(const Scene& scene, int max_lights, bool textured, bool specular) {
  std::string src = std::string("#version 330 core\n") + (textured ? "#define TEXTURED\n" : "") +
                    (specular ? "#define SPECULAR\n" : "") + kFragmentHead;
  int n = 0;
  for (const Light& l : scene.lights) {
    if (!l.on || n >= max_lights) continue;
    ++n;
    const std::string col = glslVec(l.color), in = glslFloat(l.intensity), amb = glslFloat(l.ambient_intensity);
    if (l.type == Light::Type::Directional) {
      Vec3f d{-l.direction.x, -l.direction.y, -l.direction.z};
      const float len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      if (len > 0) d = {d.x / len, d.y / len, d.z / len};
      src += "  c += term(" + glslVec(d) + ", 1.0, " + col + ", " + in + ", " + amb + ");\n";
    } else {
      // What is constant for this light is folded here: no radius test when the radius
      // reaches every corner of the scene, no division for attenuation (1, 0, 0).
      const Vec3f& a = l.attenuation;
      const Bounds3f b = scene.bounds();
      double reach = 0;
      for (float x : {b.min.x, b.max.x})
        for (float y : {b.min.y, b.max.y})
          for (float z : {b.min.z, b.max.z})
            reach = std::max(reach, std::sqrt(double(x - l.position.x) * (x - l.position.x) + double(y - l.position.y) * (y - l.position.y) +
                                              double(z - l.position.z) * (z - l.position.z)));
      const bool everywhere = l.radius_m >= reach, constant = a.y == 0 && a.z == 0 && a.x <= 1;
      src += "  {\n    vec3 d = " + glslVec(l.position) + " - v_pos;\n    float inv = inversesqrt(max(dot(d, d), 1e-12));\n";
      std::string att = everywhere ? "1.0" : "(dot(d, d) <= " + glslFloat(double(l.radius_m) * l.radius_m) + " ? 1.0 : 0.0)";
      if (!constant)
        att += " / max(" + glslFloat(a.x) + " + " + glslFloat(a.y) + " / inv + " + glslFloat(a.z) + " * dot(d, d), 1.0)";
      src += "    float att = " + att + ";\n    vec3 l = d * inv;\n";
      if (l.type == Light::Type::Spot)
        src += "    if (dot(-l, " + glslVec(l.direction) + ") < " + glslFloat(std::cos(l.cutoff_rad)) + ") att = 0.0;\n";
      src += "    c += term(l, att, " + col + ", " + in + ", " + amb + ");\n  }\n";
    }
  }
  src += "  frag = vec4(min(c, vec3(1.0)), alpha);\n}\n";
  return src;
}

/// A compiled shader, or 0 with `why` (the GL's log); a shader that fails is deleted.
unsigned compile(GLenum type, const char* src, std::string& why) {
  const unsigned s = glCreateShader(type);
  if (!s) {
    why = "the GL gives no shader object";
    return 0;
  }
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    why = std::string(type == GL_VERTEX_SHADER ? "vertex" : "fragment") + " shader does not compile: " + log;
    glDeleteShader(s);
    return 0;
  }
  return s;
}

/// A linked program of the two sources, or 0 with `why`. Either way no shader object is
/// left (they are detached and deleted once linked) and a program that fails is deleted.
unsigned buildProgram(const char* vertex_src, const char* fragment_src, std::string& why) {
  const unsigned vs = compile(GL_VERTEX_SHADER, vertex_src, why);
  if (!vs) return 0;
  const unsigned fs = compile(GL_FRAGMENT_SHADER, fragment_src, why);
  if (!fs) {
    glDeleteShader(vs);
    return 0;
  }
  unsigned program = glCreateProgram();
  if (program) {
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDetachShader(program, vs);
    glDetachShader(program, fs);
  }
  glDeleteShader(vs);
  glDeleteShader(fs);
  if (!program) {
    why = "the GL gives no program object";
    return 0;
  }
  GLint linked = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &linked);
  if (!linked) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    why = std::string("shaders do not link: ") + log;
    glDeleteProgram(program);
    return 0;
  }
  return program;
}

/// The squared distance from a point to a box (0 inside).
double distance2(const Bounds3f& box, const double p[3]) {
  const float lo[3] = {box.min.x, box.min.y, box.min.z}, hi[3] = {box.max.x, box.max.y, box.max.z};
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({lo[a] - p[a], 0.0, p[a] - hi[a]});
    d2 += d * d;
  }
  return d2;
}
/// False when the box is certainly outside the view: all its corners beyond one clip plane.
bool inView(const Bounds3f& box, const float vp[16]) {
  int outside[6] = {0, 0, 0, 0, 0, 0};
  for (int c = 0; c < 8; ++c) {
    const float x = c & 1 ? box.max.x : box.min.x, y = c & 2 ? box.max.y : box.min.y, z = c & 4 ? box.max.z : box.min.z;
    float q[4];
    for (int r = 0; r < 4; ++r) q[r] = vp[r] * x + vp[4 + r] * y + vp[8 + r] * z + vp[12 + r];
    outside[0] += q[0] < -q[3], outside[1] += q[0] > q[3], outside[2] += q[1] < -q[3];
    outside[3] += q[1] > q[3], outside[4] += q[2] < -q[3], outside[5] += q[2] > q[3];
  }
  return std::none_of(outside, outside + 6, [](int k) { return k == 8; });
}

void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1], out[1] = a[2] * b[0] - a[0] * b[2], out[2] = a[0] * b[1] - a[1] * b[0];
}
void normalise(double v[3]) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n > 0) v[0] /= n, v[1] /= n, v[2] /= n;
}

using TriangleRange = std::pair<std::size_t, std::size_t>;  // [first, end) of a triangle order

/// True when only the front of triangle `t` need be drawn (Scene::one_sided).
bool oneSided(const Scene& scene, uint32_t t) {
  return scene.one_sided.size() == scene.triangleCount() && scene.one_sided[t] != 0;
}

/// The scene's triangles grouped by object, material and sidedness (stable: the model's order).
std::vector<uint32_t> groupTriangles(const Scene& scene) {
  std::vector<uint32_t> order(scene.triangleCount());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (scene.object_ids[a] != scene.object_ids[b]) return scene.object_ids[a] < scene.object_ids[b];
    if (scene.material_ids[a] != scene.material_ids[b]) return scene.material_ids[a] < scene.material_ids[b];
    return oneSided(scene, a) < oneSided(scene, b);
  });
  return order;
}

/// The groups of `order` split into compact chunks of at most kChunkTriangles (reordering
/// triangles within each group); the chunks as ranges of `order`, in its order.
std::vector<TriangleRange> splitIntoChunks(const Scene& scene, std::vector<uint32_t>& order) {
  // Each group is split at the median of its triangles' centres along its longest side
  // until a chunk has at most kChunkTriangles: chunks are compact, so each frame can
  // skip those outside the view and draw the rest nearest first.
  const std::size_t n = order.size();
  auto centre = [&](uint32_t t, int axis) {
    const float* p = &scene.positions[9 * static_cast<std::size_t>(t)];
    return p[axis] + p[3 + axis] + p[6 + axis];
  };
  std::vector<TriangleRange> chunks;
  std::vector<TriangleRange> pending;  // ranges still to split
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k;
    while (e < n && scene.material_ids[order[e]] == scene.material_ids[order[k]] &&
           scene.object_ids[order[e]] == scene.object_ids[order[k]] && oneSided(scene, order[e]) == oneSided(scene, order[k]))
      ++e;
    pending.push_back({k, e});
    while (!pending.empty()) {
      const auto [b, f] = pending.back();
      pending.pop_back();
      if (f - b <= kChunkTriangles) {
        chunks.push_back({b, f});
        continue;
      }
      float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
      for (std::size_t q = b; q < f; ++q)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], centre(order[q], a)), hi[a] = std::max(hi[a], centre(order[q], a));
      int axis = 0;
      for (int a = 1; a < 3; ++a)
        if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
      const std::size_t mid = b + (f - b) / 2;
      std::nth_element(order.begin() + b, order.begin() + mid, order.begin() + f, [&](uint32_t x, uint32_t y) {
        const float cx = centre(x, axis), cy = centre(y, axis);
        return cx != cy ? cx < cy : x < y;
      });
      pending.push_back({mid, f});  // the lower half first, so chunks keep the model's layout
      pending.push_back({b, mid});
    }
    k = e;
  }
  return chunks;
}

/// Interleaved vertices (kFloatsPerVertex floats each, equal ones stored once) and three
/// indices per triangle of `order`, in that order.
void buildVertexBuffers(const Scene& scene, const std::vector<uint32_t>& order, std::vector<float>& vertices,
                        std::vector<uint32_t>& indices) {
  // Shared vertices (same position, normal and uv) are stored once and indexed, so the
  // vertex shader, which llvmpipe runs on one thread, runs about once per vertex of a
  // smooth mesh instead of six times.
  struct Key {
    float f[kFloatsPerVertex];
    bool operator==(const Key& o) const { return std::memcmp(f, o.f, sizeof f) == 0; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      uint64_t h = 1469598103934665603ull;
      const unsigned char* b = reinterpret_cast<const unsigned char*>(k.f);
      for (std::size_t i = 0; i < sizeof k.f; ++i) h = (h ^ b[i]) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  vertices.clear();
  indices.assign(order.size() * 3, 0);
  std::unordered_map<Key, uint32_t, Hash> seen;
  seen.reserve(order.size() * 2);
  std::size_t q = 0;
  for (uint32_t t : order)
    for (int v = 0; v < 3; ++v) {
      const float* p = &scene.positions[9 * t + 3 * v];
      const float* nn = &scene.normals[9 * t + 3 * v];
      Key key{{p[0], p[1], p[2], nn[0], nn[1], nn[2], scene.has_uvs ? scene.uvs[6 * t + 2 * v] : 0.0f,
               scene.has_uvs ? scene.uvs[6 * t + 2 * v + 1] : 0.0f}};
      auto [it, fresh] = seen.emplace(key, static_cast<uint32_t>(vertices.size() / kFloatsPerVertex));
      if (fresh) vertices.insert(vertices.end(), key.f, key.f + kFloatsPerVertex);
      indices[q++] = it->second;
    }
}

}  // namespace

void viewMatrix(const RenderCamera& cam, float m[16]) {
  double f[3] = {cam.target[0] - cam.eye[0], cam.target[1] - cam.eye[1], cam.target[2] - cam.eye[2]};
  normalise(f);
  double s[3], u[3];
  cross(f, cam.up, s);
  normalise(s);
  cross(s, f, u);
  const double e[3] = {cam.eye[0], cam.eye[1], cam.eye[2]};
  const double r[16] = {s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
                        -(s[0] * e[0] + s[1] * e[1] + s[2] * e[2]), -(u[0] * e[0] + u[1] * e[1] + u[2] * e[2]),
                        f[0] * e[0] + f[1] * e[1] + f[2] * e[2], 1};
  for (int k = 0; k < 16; ++k) m[k] = static_cast<float>(r[k]);
}

void projectionMatrix(const RenderCamera& cam, double aspect, float m[16]) {
  const double t = 1.0 / std::tan(cam.fov_y_rad / 2), n = cam.near_m, f = cam.far_m;
  std::fill(m, m + 16, 0.0f);
  m[0] = static_cast<float>(t / aspect);
  m[5] = static_cast<float>(t);
  m[10] = static_cast<float>((f + n) / (n - f));
  m[11] = -1;
  m[14] = static_cast<float>(2 * f * n / (n - f));
}

SceneRenderer::SceneRenderer(const Scene& scene, int width, int height, int samples, Diagnostics& diag)
    : scene_(scene), w_(width), h_(height), samples_(std::max(1, samples)) {
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::min(samples_, static_cast<int>(max_samples));
  // The framebuffers: multisampled colour and depth, resolved into a plain one.
  glGenFramebuffers(1, &fbo_ms_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms_);
  glGenRenderbuffers(1, &rb_color_ms_);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_color_ms_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color_ms_);
  glGenRenderbuffers(1, &rb_depth_ms_);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_depth_ms_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth_ms_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    error_ = "the GL gives no " + std::to_string(w_) + " x " + std::to_string(h_) + " framebuffer with " +
             std::to_string(samples_) + " samples";
    return;
  }
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &rb_color_);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    error_ = "the GL gives no " + std::to_string(w_) + " x " + std::to_string(h_) + " framebuffer";
    return;
  }
  setUpAnimation(diag);
  const bool animated = anim_ != nullptr;
  // The shaders: one program per (textured, specular) pair, so llvmpipe, which runs
  // both sides of a branch, never samples a texture or raises a power it does not need.
  // A failure leaves the programs built so far to the destructor.
  for (int v = 0; v < 4; ++v) {
    const std::string fragment = fragmentShader(scene, kMaxLights - 1, v & 1, v & 2);
    programs_[v] = buildProgram(animated ? kAnimatedVertexShader : kVertexShader, fragment.c_str(), error_);
    if (!programs_[v]) return;
    const char* names[6] = {"u_diffuse", "u_specular", "u_emissive", "u_ambient", "u_shininess", "u_alpha"};
    for (int k = 0; k < 6; ++k) material_uniforms_[v][k] = glGetUniformLocation(programs_[v], names[k]);
    model_uniforms_[v][0] = glGetUniformLocation(programs_[v], "u_model");
    model_uniforms_[v][1] = glGetUniformLocation(programs_[v], "u_normal_matrix");
  }
  glGenQueries(2, query_);
  if (scene.has_background)
    background_[0] = scene.background_color.x, background_[1] = scene.background_color.y,
    background_[2] = scene.background_color.z;
  uploadScene(scene, diag);
  setWorldTime(0);
}

SceneRenderer::~SceneRenderer() {
  glDeleteQueries(2, query_);
  if (id_program_) glDeleteProgram(id_program_);
  if (id_resolve_program_) glDeleteProgram(id_resolve_program_);
  glDeleteVertexArrays(1, &id_resolve_vao_);
  glDeleteTextures(1, &tex_ids_ms_);
  const unsigned id_rbs[] = {rb_ids_, rb_ids_depth_};
  glDeleteRenderbuffers(2, id_rbs);
  const unsigned id_fbos[] = {fbo_ids_, fbo_ids_resolved_};
  glDeleteFramebuffers(2, id_fbos);
  if (!textures_.empty()) glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
  const unsigned buffers[] = {vbo_, avatar_vbo_, ibo_};
  glDeleteBuffers(3, buffers);
  const unsigned vaos[] = {vao_, avatar_vao_};
  glDeleteVertexArrays(2, vaos);
  for (unsigned p : programs_)
    if (p) glDeleteProgram(p);
  const unsigned rbs[] = {rb_color_ms_, rb_depth_ms_, rb_color_};
  glDeleteRenderbuffers(3, rbs);
  const unsigned fbos[] = {fbo_ms_, fbo_};
  glDeleteFramebuffers(2, fbos);
}

void SceneRenderer::uploadScene(const Scene& scene, Diagnostics& diag) {
  const std::vector<unsigned> material_texture = uploadTextures(scene, diag);
  std::vector<uint32_t> order = groupTriangles(scene);
  const std::vector<TriangleRange> chunks = splitIntoChunks(scene, order);
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  buildVertexBuffers(scene, order, vertices, indices);
  makeBatches(scene, order, chunks, material_texture);
  uploadBuffers(vertices, indices);
  animated_batches_.clear();
  if (anim_)
    for (std::size_t k = 0; k < batches_.size(); ++k) {
      const Batch& b = batches_[k];
      const bool switched = !anim_->switches.empty();  // any object may be a switch's member
      if (b.node >= 0 || b.material_animated || switched) animated_batches_.push_back(static_cast<int>(k));
    }
}

std::vector<unsigned> SceneRenderer::uploadTextures(const Scene& scene, Diagnostics& diag) {
  // Textures: one GL texture per distinct image file, mipmapped, repeating.
  textures_.clear();
  std::vector<unsigned> material_texture(scene.materials.size(), 0);
  std::vector<std::pair<std::string, unsigned>> loaded;
  double resident_bytes = 0;  // of the textures uploaded so far, with their mipmaps
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const std::string& file = scene.materials[m].texture_file;
    if (file.empty()) continue;
    auto it = std::find_if(loaded.begin(), loaded.end(), [&](const auto& p) { return p.first == file; });
    if (it != loaded.end()) {
      material_texture[m] = it->second;
      continue;
    }
    unsigned tex = 0;
    if (!scene.has_uvs) {
      // The loaders give a mesh without coordinates the material without its texture
      // (and warn); a Scene made otherwise may still ask for one. Unused: nothing to say.
      const auto t = std::find(scene.material_ids.begin(), scene.material_ids.end(), static_cast<uint32_t>(m));
      if (t != scene.material_ids.end())
        diag.warning(scene.source_path, 0,
                     "texture " + quoteUserText(file, 240) + " of object " +
                         quoteUserText(scene.objects.at(scene.object_ids[t - scene.material_ids.begin()]).name) +
                         " is not drawn: the scene has no texture coordinates");
    } else if (file[0] == '*') {
      diag.warning(scene.source_path, 0, "embedded texture " + file + " is not rendered yet; the material renders untextured");
    } else {
      tex = uploadTexture(file, scene.source_path, resident_bytes, diag);
    }
    loaded.push_back({file, tex});
    material_texture[m] = tex;
  }
  return material_texture;
}

unsigned SceneRenderer::uploadTexture(const std::string& file, const std::string& source, double& resident_bytes,
                                      Diagnostics& diag) {
  std::string bytes, why;
  if (!readTextureBytes(file, bytes, why)) {
    diag.warning(source, 0, "texture " + quoteUserText(file) + " cannot be read (" + why + "); the material renders untextured");
    return 0;
  }
  // Bounded work: the image's size from its header, before a byte of it is decoded.
  int w = 0, h = 0, n = 0;
  if (!stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()), &w, &h, &n) ||
      w <= 0 || h <= 0) {
    diag.warning(source, 0, "texture " + quoteUserText(file) + " cannot be read (" + stbi_failure_reason() +
                                "); the material renders untextured");
    return 0;
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  const std::string dims = std::to_string(w) + " x " + std::to_string(h);
  const double decoded_bytes = static_cast<double>(w) * h * 4;  // stb's RGBA8 copy while it is uploaded
  // Halved until it fits the budget with its mipmaps (and the GL's largest texture); the
  // image is decoded at full size first, so that must fit too.
  int tw = w, th = h, halvings = 0;
  auto needed = [&](int a, int b) {
    const double scaled_copy = halvings > 0 ? static_cast<double>(a) * b * 4 : 0;  // the halved pixels
    return resident_bytes + decoded_bytes + scaled_copy + textureBytes(a, b);
  };
  auto fits = [&](int a, int b) {
    std::string unused;
    return (max_size <= 0 || (a <= max_size && b <= max_size)) && fitsMemoryBudget(needed(a, b), unused);
  };
  while (!fits(tw, th) && (tw > 1 || th > 1)) tw = std::max(1, tw / 2), th = std::max(1, th / 2), ++halvings;
  std::string budget;
  if (!fitsMemoryBudget(needed(tw, th), budget)) {
    const double budget_bytes = static_cast<double>(memoryBudgetBytes());
    const std::string before = resident_bytes > 0 ? " beside " + describeBytes(resident_bytes) + " of textures before it" : "";
    diag.warning(source, 0, "texture " + quoteUserText(file) + " (" + dims + " texels) is not drawn: " +
                                (resident_bytes + decoded_bytes >= budget_bytes
                                     ? "decoding it alone takes " + describeBytes(decoded_bytes) + " (" + dims +
                                           " x 4 bytes)" + before + ", which leaves no room in the memory budget of " +
                                           describeBytes(budget_bytes) + " (--max-memory)"
                                     : "decoding it takes " + describeBytes(decoded_bytes) + before + ", and drawn even at " +
                                           std::to_string(tw) + " x " + std::to_string(th) + " it " + budget) +
                                "; the material renders untextured (make the image smaller)");
    return 0;
  }
  stbi_set_flip_vertically_on_load_thread(1);  // GL's t = 0 is the image's bottom row (this thread's flag)
  unsigned char* px = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()),
                                            &w, &h, &n, 4);
  bytes = std::string();  // the file's bytes are not needed beside the pixels
  if (!px) {
    diag.warning(source, 0, "texture " + quoteUserText(file) + " cannot be read (" + stbi_failure_reason() +
                                "); the material renders untextured");
    return 0;
  }
  std::vector<unsigned char> scaled;
  const unsigned char* upload = px;
  int uw = w, uh = h;
  for (int k = 0; k < halvings; ++k) {
    int nw = 0, nh = 0;
    std::vector<unsigned char> next = halveRgba(upload, uw, uh, nw, nh);
    if (k == 0) {
      stbi_image_free(px);
      px = nullptr;
    }
    scaled.swap(next);
    upload = scaled.data(), uw = nw, uh = nh;
  }
  if (halvings > 0) {
    std::string why_full;
    fitsMemoryBudget(resident_bytes + decoded_bytes + textureBytes(w, h), why_full);
    const bool gl_limit = max_size > 0 && (w > max_size || h > max_size);
    diag.warning(source, 0, "texture " + quoteUserText(file) + " (" + dims + " texels) is drawn at " + std::to_string(uw) +
                                " x " + std::to_string(uh) + ": at full size " +
                                (gl_limit ? "it is larger than the renderer's largest texture (" + std::to_string(max_size) + ")"
                                          : "with its mipmaps (" + describeBytes(textureBytes(w, h)) + ") it " + why_full));
  }
  unsigned tex = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, uw, uh, 0, GL_RGBA, GL_UNSIGNED_BYTE, upload);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  if (px) stbi_image_free(px);
  textures_.push_back(tex);
  resident_bytes += textureBytes(uw, uh);
  return tex;
}

void SceneRenderer::makeBatches(const Scene& scene, const std::vector<uint32_t>& order,
                                const std::vector<TriangleRange>& chunks, const std::vector<unsigned>& material_texture) {
  std::vector<uint8_t> material_animated;  // per material: a route sets one of its fields
  if (anim_) {
    material_animated.assign(scene.materials.size(), 0);
    for (const AnimRoute& r : anim_->routes)
      if (r.field >= AnimField::DiffuseColor && r.field <= AnimField::AmbientIntensity && r.target >= 0 &&
          static_cast<std::size_t>(r.target) < material_animated.size())
        material_animated[static_cast<std::size_t>(r.target)] = 1;
  }
  for (const auto& [k, e] : chunks) {
    const uint32_t m = scene.material_ids[order[k]];
    Batch b;
    for (std::size_t q = k; q < e; ++q)
      for (int v = 0; v < 3; ++v) b.box.extend({scene.positions[9 * order[q] + 3 * v], scene.positions[9 * order[q] + 3 * v + 1],
                                                scene.positions[9 * order[q] + 3 * v + 2]});
    b.first = static_cast<int>(3 * k), b.count = static_cast<int>(3 * (e - k)), b.material = static_cast<int>(m);
    b.texture = m < material_texture.size() ? material_texture[m] : 0;
    b.transparent = m < scene.materials.size() && scene.materials[m].transparency > 0.001f;
    b.one_sided = oneSided(scene, order[k]);
    b.id = objectIdValue(scene.object_ids[order[k]]);
    b.opacity = m < scene.materials.size() ? 1.0f - scene.materials[m].transparency : 1.0f;
    b.object = scene.object_ids[order[k]];
    b.rest_box = b.box;
    if (anim_) {
      const std::vector<int>& nodes = anim_->object_node;
      b.node = b.object < nodes.size() ? nodes[b.object] : -1;
      b.material_animated = m < material_animated.size() && material_animated[m];
    }
    // A wholly transparent material is left out, unless the animation may make it less so.
    if (m >= scene.materials.size() || scene.materials[m].transparency < 0.999f || b.material_animated) batches_.push_back(b);
  }
}

void SceneRenderer::setUpAnimation(Diagnostics& diag) {
  const AnimationSet& a = scene_.animation;
  if (a.empty()) return;
  // Objects past object_node (the crates world edits append to a copy) are static.
  const std::size_t objects = a.object_node.empty() ? scene_.objects.size() : std::min(scene_.objects.size(), a.object_node.size());
  const std::vector<std::string> problems = animationProblems(a, objects, scene_.materials.size());
  if (!problems.empty()) {
    diag.warning(scene_.source_path, 0, "the model's animation is not drawn (the frames show it at rest): " + problems.front() +
                                            (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more)" : ""));
    return;
  }
  anim_ = &a;
}

void SceneRenderer::setWorldTime(double t_s) {
  world_t_s_ = t_s;
  if (!anim_) return;
  evaluateAt(*anim_, t_s, pose_);
  materialsAt(*anim_, pose_, scene_.materials, materials_now_);
  // Per node, D(t) and the inverse transpose of its 3 x 3 part, as the shaders take them.
  const std::size_t nodes = pose_.node_delta.size();
  model_now_.resize(16 * nodes), normal_now_.resize(9 * nodes), node_mirrors_.resize(nodes);
  for (std::size_t n = 0; n < nodes; ++n) {
    const Mat4d& d = pose_.node_delta[n];
    const double* m = d.m;
    const double det = m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
    node_mirrors_[n] = det < 0;
    const Mat4d inv = affineInverse(d);
    for (int k = 0; k < 16; ++k) model_now_[16 * n + k] = static_cast<float>(d.m[k]);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) normal_now_[9 * n + 3 * c + r] = static_cast<float>(inv.m[4 * r + c]);  // transposed
  }
  for (int& loaded : loaded_node_) loaded = -2;
  for (int k : animated_batches_) {
    Batch& b = batches_[static_cast<std::size_t>(k)];
    if (b.node >= 0 && static_cast<std::size_t>(b.node) < nodes) {
      // The rest box's corners moved by D(t), bounded again.
      const double* m = pose_.node_delta[static_cast<std::size_t>(b.node)].m;
      b.box = Bounds3f{};
      for (int c = 0; c < 8; ++c) {
        const double x = c & 1 ? b.rest_box.max.x : b.rest_box.min.x, y = c & 2 ? b.rest_box.max.y : b.rest_box.min.y;
        const double z = c & 4 ? b.rest_box.max.z : b.rest_box.min.z;
        b.box.extend({static_cast<float>(m[0] * x + m[4] * y + m[8] * z + m[12]),
                      static_cast<float>(m[1] * x + m[5] * y + m[9] * z + m[13]),
                      static_cast<float>(m[2] * x + m[6] * y + m[10] * z + m[14])});
      }
    }
    // A mirroring pose (a negative scale) turns fronts to backs: both sides are drawn then.
    b.mirrored = b.node >= 0 && static_cast<std::size_t>(b.node) < nodes && node_mirrors_[static_cast<std::size_t>(b.node)];
    bool gone = false;
    if (b.material_animated && static_cast<std::size_t>(b.material) < materials_now_.size()) {
      const float transparency = materials_now_[static_cast<std::size_t>(b.material)].transparency;
      b.transparent = transparency > 0.001f, b.opacity = 1.0f - transparency, gone = transparency >= 0.999f;
    }
    b.hidden = gone || !objectVisible(pose_, b.object);
  }
}

void SceneRenderer::useModel(int slot, int node) {
  if (!anim_ || loaded_node_[slot] == node) return;
  loaded_node_[slot] = node;
  const bool moved = node >= 0 && static_cast<std::size_t>(node) < pose_.node_delta.size();
  glUniformMatrix4fv(model_uniforms_[slot][0], 1, GL_FALSE, moved ? &model_now_[16 * static_cast<std::size_t>(node)] : kIdentity4);
  glUniformMatrix3fv(model_uniforms_[slot][1], 1, GL_FALSE, moved ? &normal_now_[9 * static_cast<std::size_t>(node)] : kIdentity3);
}

void SceneRenderer::uploadBuffers(const std::vector<float>& vertices, const std::vector<uint32_t>& indices) {
  auto setupVao = [](unsigned& vao, unsigned& vbo) {
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    for (int a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
  };
  auto pointers = [] {
    const GLsizei stride = kFloatsPerVertex * sizeof(float);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
  };
  setupVao(vao_, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)), vertices.data(), GL_STATIC_DRAW);
  pointers();
  glGenBuffers(1, &ibo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);  // part of the VAO's state
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)), indices.data(),
               GL_STATIC_DRAW);
  setupVao(avatar_vao_, avatar_vbo_);
  pointers();
  glBindVertexArray(0);
}

void SceneRenderer::setMaterial(const Material& m, unsigned texture) {
  const int variant = (texture != 0 ? 1 : 0) | (m.specular.x + m.specular.y + m.specular.z > 0 ? 2 : 0);
  if (programs_[variant] != program_) {
    program_ = programs_[variant];
    glUseProgram(program_);
  }
  program_slot_ = variant;
  const int* u = material_uniforms_[variant];  // looked up once per program
  glUniform3f(u[0], m.diffuse.x, m.diffuse.y, m.diffuse.z);
  glUniform3f(u[1], m.specular.x, m.specular.y, m.specular.z);
  glUniform3f(u[2], m.emissive.x, m.emissive.y, m.emissive.z);
  glUniform1f(u[3], m.ambient_intensity);
  glUniform1f(u[4], m.shininess);
  glUniform1f(u[5], 1.0f - m.transparency);
  if (texture) glBindTexture(GL_TEXTURE_2D, texture);
}

void SceneRenderer::setCullFace(bool on) {
  if (on == cull_face_) return;
  cull_face_ = on;
  on ? glEnable(GL_CULL_FACE) : glDisable(GL_CULL_FACE);
}

void SceneRenderer::drawBatch(const Batch& b) {
  static const Material kDefault;
  const std::vector<Material>& now = anim_ ? materials_now_ : scene_.materials;
  const Material& m = b.material < static_cast<int>(now.size()) ? now[b.material] : kDefault;
  setMaterial(m, b.texture);
  useModel(program_slot_, b.node);
  setCullFace(culling_ && b.one_sided && !b.mirrored);
  glDrawElements(GL_TRIANGLES, b.count, GL_UNSIGNED_INT, reinterpret_cast<void*>(sizeof(uint32_t) * b.first));
}


void SceneRenderer::batchesInView(const RenderCamera& cam, const float view_proj[16], bool transparent, FrameStats* stats) {
  // Opaque chunks nearest first (the distance from the eye to each chunk's box), so that
  // early depth tests spare some of the shading of what is hidden; transparent ones
  // farthest first, to be blended over what is drawn.
  order_.clear();
  for (std::size_t k = 0; k < batches_.size(); ++k) {
    const Batch& b = batches_[k];
    if (b.transparent != transparent || b.hidden) continue;
    if (!transparent && culling_ && !inView(b.box, view_proj)) {
      if (stats) ++stats->chunks_culled;
      continue;
    }
    const double d2 = distance2(b.box, cam.eye);
    order_.push_back({transparent ? -d2 : d2, static_cast<int>(k)});
  }
  std::sort(order_.begin(), order_.end());
}

void SceneRenderer::drawOpaque(const RenderCamera& cam, const float view_proj[16], FrameStats& stats) {
  batchesInView(cam, view_proj, false, &stats);
  glBindVertexArray(vao_);
  for (const auto& [d2, k] : order_) drawBatch(batches_[k]);
  stats.chunks_drawn = static_cast<int>(order_.size());
}

void SceneRenderer::drawTransparent(const RenderCamera& cam, const float view_proj[16]) {
  batchesInView(cam, view_proj, true, nullptr);
  glBindVertexArray(vao_);
  for (const auto& [d2, k] : order_) drawBatch(batches_[k]);
}

void SceneRenderer::uploadAvatar(const AvatarMesh& avatar, int first[kAvatarParts + 1]) {
  avatar_data_.clear();
  for (int part = 0; part < kAvatarParts; ++part) {
    first[part] = static_cast<int>(avatar_data_.size() / kFloatsPerVertex);
    for (std::size_t t = 0; t < avatar.triangleCount(); ++t) {
      if (static_cast<int>(avatar.parts[t]) != part) continue;
      for (int v = 0; v < 3; ++v) {
        const float* p = &avatar.positions[9 * t + 3 * v];
        const float* q = &avatar.normals[9 * t + 3 * v];
        avatar_data_.insert(avatar_data_.end(), {p[0], p[1], p[2], q[0], q[1], q[2], 0.0f, 0.0f});
      }
    }
  }
  first[kAvatarParts] = static_cast<int>(avatar_data_.size() / kFloatsPerVertex);
  glBindVertexArray(avatar_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, avatar_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(avatar_data_.size() * sizeof(float)), avatar_data_.data(),
               GL_STREAM_DRAW);
}

void SceneRenderer::drawAvatar(const AvatarMesh& avatar) {
  // Grouped by part, one draw per part with the part's colour as a matte material.
  int first[kAvatarParts + 1] = {0};
  setCullFace(false);
  uploadAvatar(avatar, first);
  for (int part = 0; part < kAvatarParts; ++part) {
    if (first[part + 1] == first[part]) continue;
    Material m;
    float rgb[3];
    avatarColour(static_cast<AvatarPart>(part), rgb);
    m.diffuse = {rgb[0], rgb[1], rgb[2]};
    m.specular = {0.05f, 0.05f, 0.05f};
    m.ambient_intensity = 0.4f;
    setMaterial(m, 0);
    useModel(program_slot_, -1);  // the avatar's vertices are in the world frame
    glDrawArrays(GL_TRIANGLES, first[part], first[part + 1] - first[part]);
  }
}

void SceneRenderer::cameraMatrices(const RenderCamera& cam, float view[16], float proj[16], float view_proj[16]) const {
  viewMatrix(cam, view);
  projectionMatrix(cam, static_cast<double>(w_) / h_, proj);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      float v = 0;
      for (int k = 0; k < 4; ++k) v += proj[4 * k + r] * view[4 * c + k];
      view_proj[4 * c + r] = v;
    }
}

bool SceneRenderer::makeIdPass() {
  if (fbo_ids_) return true;
  // The samples: an integer multisampled texture and depth, as many samples as the colour
  // pass (at most what the GL allows for integers and 8, the resolve's array).
  GLint max_integer = 1;
  glGetIntegerv(GL_MAX_INTEGER_SAMPLES, &max_integer);
  id_samples_ = std::max(1, std::min({samples_, static_cast<int>(max_integer), 8}));
  glGenFramebuffers(1, &fbo_ids_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ids_);
  glGenTextures(1, &tex_ids_ms_);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, tex_ids_ms_);
  glTexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, id_samples_, GL_R16UI, w_, h_, GL_TRUE);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE, tex_ids_ms_, 0);
  glGenRenderbuffers(1, &rb_ids_depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_ids_depth_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, id_samples_, GL_DEPTH_COMPONENT24, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_ids_depth_);
  const bool samples_ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  // The resolved pair of values per pixel.
  glGenFramebuffers(1, &fbo_ids_resolved_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ids_resolved_);
  glGenRenderbuffers(1, &rb_ids_);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_ids_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RG16UI, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_ids_);
  if (!samples_ok || glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    error_ = "the GL gives no " + std::to_string(w_) + " x " + std::to_string(h_) + " 16-bit ID framebuffer with " +
             std::to_string(id_samples_) + " samples";
    return false;
  }
  id_program_ = buildProgram(anim_ ? kAnimatedVertexShader : kVertexShader, kIdFragmentShader, error_);
  if (!id_program_) return false;
  id_resolve_program_ = buildProgram(kIdResolveVertexShader, kIdResolveFragmentShader, error_);
  if (!id_resolve_program_) return false;
  const char* names[3] = {"u_view", "u_proj", "u_id"};
  for (int k = 0; k < 3; ++k) id_uniforms_[k] = glGetUniformLocation(id_program_, names[k]);
  model_uniforms_[4][0] = glGetUniformLocation(id_program_, "u_model");
  model_uniforms_[4][1] = glGetUniformLocation(id_program_, "u_normal_matrix");
  loaded_node_[4] = -2;
  glGenVertexArrays(1, &id_resolve_vao_);
  return true;
}

bool SceneRenderer::drawIds(const RenderCamera& cam, const AvatarMesh* avatar, std::vector<uint16_t>& ids,
                            std::vector<uint16_t>* others) {
  ids.assign(static_cast<std::size_t>(w_) * h_, kIdBackground);
  if (others) others->assign(ids.size(), kIdBackground);
  if (!ok() || !makeIdPass()) return false;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ids_);
  glViewport(0, 0, w_, h_);
  const GLuint zero[4] = {kIdBackground, 0, 0, 0};
  glClearBufferuiv(GL_COLOR, 0, zero);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  cull_face_ = false;
  float view[16], proj[16], view_proj[16];
  cameraMatrices(cam, view, proj, view_proj);
  glUseProgram(id_program_);
  program_ = id_program_;
  glUniformMatrix4fv(id_uniforms_[0], 1, GL_FALSE, view);
  glUniformMatrix4fv(id_uniforms_[1], 1, GL_FALSE, proj);
  // The colour pass's order: opaque chunks nearest first, the avatar, then the transparent
  // chunks that hide what is behind them more than they show it.
  auto drawChunks = [&] {
    glBindVertexArray(vao_);
    for (const auto& [d2, k] : order_) {
      const Batch& b = batches_[k];
      if (b.opacity < 0.5f) continue;
      glUniform1ui(id_uniforms_[2], b.id);
      useModel(4, b.node);
      setCullFace(culling_ && b.one_sided && !b.mirrored);
      glDrawElements(GL_TRIANGLES, b.count, GL_UNSIGNED_INT, reinterpret_cast<void*>(sizeof(uint32_t) * b.first));
    }
  };
  batchesInView(cam, view_proj, false, nullptr);
  drawChunks();
  if (avatar && avatar->triangleCount() > 0) {
    int first[kAvatarParts + 1] = {0};
    setCullFace(false);
    uploadAvatar(*avatar, first);
    glUniform1ui(id_uniforms_[2], kIdGuide);
    useModel(4, -1);
    glDrawArrays(GL_TRIANGLES, 0, first[kAvatarParts]);
  }
  batchesInView(cam, view_proj, true, nullptr);
  drawChunks();
  // Resolve: one full-screen triangle reading every sample.
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ids_resolved_);
  glDisable(GL_DEPTH_TEST);
  setCullFace(false);
  glUseProgram(id_resolve_program_);
  program_ = id_resolve_program_;
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, tex_ids_ms_);
  glUniform1i(glGetUniformLocation(id_resolve_program_, "u_ids"), 0);
  glUniform1i(glGetUniformLocation(id_resolve_program_, "u_samples"), id_samples_);
  glBindVertexArray(id_resolve_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
  glEnable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_ids_resolved_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<uint16_t> pairs(2 * ids.size());
  glReadPixels(0, 0, w_, h_, GL_RG_INTEGER, GL_UNSIGNED_SHORT, pairs.data());
  const std::size_t row = static_cast<std::size_t>(w_);
  for (int y = 0; y < h_; ++y)
    for (std::size_t x = 0; x < row; ++x) {
      const std::size_t from = 2 * ((h_ - 1 - y) * row + x), to = y * row + x;
      ids[to] = pairs[from];
      if (others) (*others)[to] = pairs[from + 1];
    }
  if (glGetError() != GL_NO_ERROR) {
    error_ = "the GL failed in the ID pass";
    return false;
  }
  return true;
}

FrameStats SceneRenderer::draw(const RenderCamera& cam, const AvatarMesh* avatar, std::vector<uint8_t>& rgb) {
  FrameStats stats;
  rgb.assign(static_cast<std::size_t>(w_) * h_ * 3, 0);
  if (!ok()) return stats;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms_);
  glViewport(0, 0, w_, h_);
  glClearColor(background_[0], background_[1], background_[2], 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  cull_face_ = false;
  float view[16], proj[16], view_proj[16];
  cameraMatrices(cam, view, proj, view_proj);
  double f[3] = {cam.target[0] - cam.eye[0], cam.target[1] - cam.eye[1], cam.target[2] - cam.eye[2]};
  normalise(f);
  // The headlight: along the view, dimmer when the model brings its own lights.
  const bool own = std::any_of(scene_.lights.begin(), scene_.lights.end(), [](const Light& l) { return l.on; });
  for (unsigned p : programs_) {
    glUseProgram(p);
    glUniformMatrix4fv(glGetUniformLocation(p, "u_view"), 1, GL_FALSE, view);
    glUniformMatrix4fv(glGetUniformLocation(p, "u_proj"), 1, GL_FALSE, proj);
    glUniform3f(glGetUniformLocation(p, "u_eye"), static_cast<float>(cam.eye[0]), static_cast<float>(cam.eye[1]),
                static_cast<float>(cam.eye[2]));
    glUniform1i(glGetUniformLocation(p, "u_texture"), 0);
    glUniform3f(glGetUniformLocation(p, "u_head_dir"), static_cast<float>(f[0]), static_cast<float>(f[1]), static_cast<float>(f[2]));
    glUniform1f(glGetUniformLocation(p, "u_head_intensity"), own ? 0.5f : 1.0f);
    glUniform1f(glGetUniformLocation(p, "u_head_ambient"), own ? 0.0f : 0.3f);
  }
  program_ = programs_[3], program_slot_ = 3;
  glActiveTexture(GL_TEXTURE0);
  glDisable(GL_BLEND);
  drawOpaque(cam, view_proj, stats);
  if (avatar && avatar->triangleCount() > 0) {
    glBeginQuery(GL_SAMPLES_PASSED, query_[0]);
    drawAvatar(*avatar);
    glEndQuery(GL_SAMPLES_PASSED);
  }
  // Transparent parts last, blended, not writing depth.
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  drawTransparent(cam, view_proj);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  // Resolve the samples and read the pixels back.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_ms_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
  glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  readback_.resize(static_cast<std::size_t>(w_) * h_ * 3);
  glReadPixels(0, 0, w_, h_, GL_RGB, GL_UNSIGNED_BYTE, readback_.data());
  const std::size_t row = static_cast<std::size_t>(w_) * 3;
  for (int y = 0; y < h_; ++y) std::memcpy(&rgb[y * row], &readback_[(h_ - 1 - y) * row], row);
  // The avatar alone (depth cleared, colour untouched): how many samples it covers.
  if (avatar && avatar->triangleCount() > 0) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms_);
    glClear(GL_DEPTH_BUFFER_BIT);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glBeginQuery(GL_SAMPLES_PASSED, query_[1]);
    drawAvatar(*avatar);
    glEndQuery(GL_SAMPLES_PASSED);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    GLuint visible = 0, all = 0;
    glGetQueryObjectuiv(query_[0], GL_QUERY_RESULT, &visible);
    glGetQueryObjectuiv(query_[1], GL_QUERY_RESULT, &all);
    stats.guide_visible_samples = visible, stats.guide_samples = all;
  }
  return stats;
}

}  // namespace tourgen
