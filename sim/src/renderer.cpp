#include "vbc/sim/renderer.hpp"

#include "vbc/sim/frame_on_demand.hpp"
#include "vbc/sim/pixel_noise.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#define EGL_EGLEXT_PROTOTYPES
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace vbc::sim {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

[[noreturn]] void violated(const std::string& field, const std::string& value,
                           const std::string& rule) {
  throw std::invalid_argument("RenderConfig::" + field + " = " + value +
                              ". Violated constraint: " + rule);
}

using Mat4 = std::array<float, 16>;  // column-major, as GL wants

Mat4 to_gl(const vpHomogeneousMatrix& M) {
  Mat4 m{};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m[c * 4 + r] = static_cast<float>(M[r][c]);
  }
  return m;
}

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 m{};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      m[c * 4 + r] = s;
    }
  }
  return m;
}

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat4 mvp;
uniform mat4 model;
uniform mat3 normal_matrix;
out vec3 n_world;
out vec2 v_uv;
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  n_world = normal_matrix * normal;
  v_uv = uv;
}
)";

// Two builds of one fragment shader, with and without TEXTURED: llvmpipe runs both sides of
// a branch on a uniform for every pixel, so one shader with a `use_texture` switch paid a
// trilinear texture fetch for every untextured pixel (half the frame's cost).
const char* kFragmentShader = R"(
in vec3 n_world;
in vec2 v_uv;
uniform vec3 color;
uniform float opacity;
uniform sampler2D tex;
uniform vec3 light_dir;
uniform float ambient;
uniform float diffuse;
out vec4 frag;
void main() {
  vec3 n = normalize(n_world);
  float lambert = max(dot(n, -light_dir), 0.0);
#ifdef TEXTURED
  vec3 base = texture(tex, v_uv).rgb;
#else
  vec3 base = color;
#endif
  frag = vec4(base * (ambient + diffuse * lambert), opacity);
}
)";

struct MeshBuffers {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
};

// Interleaved pos(3) normal(3) uv(2).
struct MeshData {
  std::vector<float> v;
  std::vector<unsigned> i;
  void vertex(float x, float y, float z, float nx, float ny, float nz, float u, float t) {
    v.insert(v.end(), {x, y, z, nx, ny, nz, u, t});
  }
  unsigned size() const { return static_cast<unsigned>(v.size() / 8); }
};

MeshData unit_cube() {  // [-1, 1]^3
  MeshData m;
  const float n[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& f : n) {
    // Two tangents spanning the face.
    float t1[3] = {f[1] != 0 || f[2] != 0 ? 1.f : 0.f, f[0] != 0 ? 1.f : 0.f, 0};
    if (f[2] != 0) t1[0] = 1, t1[1] = 0;
    const float t2[3] = {f[1] * t1[2] - f[2] * t1[1], f[2] * t1[0] - f[0] * t1[2],
                         f[0] * t1[1] - f[1] * t1[0]};
    const unsigned b = m.size();
    const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& c : s) {
      m.vertex(f[0] + c[0] * t1[0] + c[1] * t2[0], f[1] + c[0] * t1[1] + c[1] * t2[1],
               f[2] + c[0] * t1[2] + c[1] * t2[2], f[0], f[1], f[2], (c[0] + 1) / 2,
               (1 - c[1]) / 2);
    }
    m.i.insert(m.i.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
  }
  return m;
}

MeshData unit_cylinder(int seg = 32) {  // radius 1, z in [-1, 1]
  MeshData m;
  for (int k = 0; k <= seg; ++k) {
    const float a = 2 * float(M_PI) * k / seg, c = std::cos(a), s = std::sin(a);
    m.vertex(c, s, -1, c, s, 0, float(k) / seg, 1);
    m.vertex(c, s, 1, c, s, 0, float(k) / seg, 0);
  }
  for (int k = 0; k < seg; ++k) {
    const unsigned b = 2 * k;
    m.i.insert(m.i.end(), {b, b + 2, b + 1, b + 1, b + 2, b + 3});
  }
  for (int side = -1; side <= 1; side += 2) {
    const unsigned centre = m.size();
    m.vertex(0, 0, float(side), 0, 0, float(side), 0.5f, 0.5f);
    for (int k = 0; k <= seg; ++k) {
      const float a = 2 * float(M_PI) * k / seg, c = std::cos(a), s = std::sin(a);
      m.vertex(c, s, float(side), 0, 0, float(side), (c + 1) / 2, (1 - s) / 2);
    }
    for (int k = 0; k < seg; ++k) {
      if (side > 0) {
        m.i.insert(m.i.end(), {centre, centre + 1 + k, centre + 2 + k});
      } else {
        m.i.insert(m.i.end(), {centre, centre + 2 + k, centre + 1 + k});
      }
    }
  }
  return m;
}

MeshData unit_sphere(int slices = 32, int stacks = 16) {
  MeshData m;
  for (int j = 0; j <= stacks; ++j) {
    const float th = float(M_PI) * j / stacks;
    for (int k = 0; k <= slices; ++k) {
      const float ph = 2 * float(M_PI) * k / slices;
      const float x = std::sin(th) * std::cos(ph), y = std::sin(th) * std::sin(ph),
                  z = std::cos(th);
      m.vertex(x, y, z, x, y, z, float(k) / slices, float(j) / stacks);
    }
  }
  for (int j = 0; j < stacks; ++j) {
    for (int k = 0; k < slices; ++k) {
      const unsigned a = j * (slices + 1) + k, b = a + slices + 1;
      m.i.insert(m.i.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  }
  return m;
}

MeshData unit_quad() {  // [-1, 1]^2 at z = 0, normal +z; texture row 0 at +y
  MeshData m;
  m.vertex(-1, -1, 0, 0, 0, 1, 0, 1);
  m.vertex(1, -1, 0, 0, 0, 1, 1, 1);
  m.vertex(1, 1, 0, 0, 0, 1, 1, 0);
  m.vertex(-1, 1, 0, 0, 0, 1, 0, 0);
  m.i = {0, 1, 2, 0, 2, 3};
  return m;
}

MeshData from_triangles(const TriangleMesh& t) {
  // Flat shading: one vertex per face corner with the face normal.
  MeshData m;
  for (std::size_t f = 0; f + 2 < t.triangles.size(); f += 3) {
    float p[3][3];
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) p[k][d] = t.vertices[3 * t.triangles[f + k] + d];
    }
    const float e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const float e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                  e1[0] * e2[1] - e1[1] * e2[0]};
    const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (float& x : n) x = l > 0 ? x / l : 0;
    for (int k = 0; k < 3; ++k) {
      m.i.push_back(m.size());
      m.vertex(p[k][0], p[k][1], p[k][2], n[0], n[1], n[2], 0, 0);
    }
  }
  return m;
}

MeshBuffers upload(const MeshData& m) {
  MeshBuffers b;
  glGenVertexArrays(1, &b.vao);
  glBindVertexArray(b.vao);
  glGenBuffers(1, &b.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(m.v.size() * sizeof(float)), m.v.data(),
               GL_STATIC_DRAW);
  glGenBuffers(1, &b.ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.i.size() * sizeof(unsigned)), m.i.data(),
               GL_STATIC_DRAW);
  const GLsizei stride = 8 * sizeof(float);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(6 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glBindVertexArray(0);
  b.count = GLsizei(m.i.size());
  return b;
}

void release(MeshBuffers& b) {
  glDeleteBuffers(1, &b.vbo);
  glDeleteBuffers(1, &b.ebo);
  glDeleteVertexArrays(1, &b.vao);
}

GLuint compile(GLenum type, const std::string& source) {
  const GLuint s = glCreateShader(type);
  const char* src = source.c_str();
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("Renderer: shader compilation failed: ") + log);
  }
  return s;
}

// A linked program and the locations of its uniforms.
struct ShaderProgram {
  GLuint id = 0;
  GLint mvp = -1, model = -1, normal = -1, color = -1, opacity = -1, tex = -1, light = -1,
        ambient = -1, diffuse = -1;
};

ShaderProgram link_program(bool textured) {
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, std::string("#version 330 core\n") +
                                                    (textured ? "#define TEXTURED\n" : "") +
                                                    kFragmentShader);
  ShaderProgram p;
  p.id = glCreateProgram();
  glAttachShader(p.id, vs);
  glAttachShader(p.id, fs);
  glLinkProgram(p.id);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("Renderer: shader program link failed");
  p.mvp = glGetUniformLocation(p.id, "mvp");
  p.model = glGetUniformLocation(p.id, "model");
  p.normal = glGetUniformLocation(p.id, "normal_matrix");
  p.color = glGetUniformLocation(p.id, "color");
  p.opacity = glGetUniformLocation(p.id, "opacity");
  p.tex = glGetUniformLocation(p.id, "tex");
  p.light = glGetUniformLocation(p.id, "light_dir");
  p.ambient = glGetUniformLocation(p.id, "ambient");
  p.diffuse = glGetUniformLocation(p.id, "diffuse");
  return p;
}

}  // namespace

void RenderConfig::validate() const {
  const double l = std::hypot(light_direction[0], light_direction[1], light_direction[2]);
  if (!(l > 1e-9)) violated("light_direction", "(0, 0, 0)", "a non-zero direction");
  if (!(ambient >= 0 && ambient <= 1)) violated("ambient", num(ambient), "0 <= ambient <= 1");
  if (!(diffuse >= 0 && diffuse <= 1)) violated("diffuse", num(diffuse), "0 <= diffuse <= 1");
  for (double c : background) {
    if (!(c >= 0 && c <= 1)) violated("background", num(c), "each channel in [0, 1]");
  }
  if (!(noise_sigma >= 0)) violated("noise_sigma", num(noise_sigma), "noise_sigma >= 0");
  if (samples < 1 || samples > 16) violated("samples", std::to_string(samples), "1 <= samples <= 16");
  if (!(near_clip > 0)) violated("near_clip", num(near_clip), "near_clip > 0");
  if (!(far_clip > near_clip)) violated("far_clip", num(far_clip), "far_clip > near_clip");
}

struct Renderer::Impl {
  RenderConfig config;
  PixelNoise noise;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  ShaderProgram plain, textured;
  MeshBuffers cube, cylinder, sphere, quad;
  std::map<std::string, GLuint> textures;
  std::map<std::string, MeshBuffers> meshes;
  // Framebuffers: multisampled draw target and single-sample resolve target.
  // The framebuffers of the image size being drawn (fbo: single-sampled, read back; ms_fbo:
  // the multisampled draw target), and those of every size drawn so far: the cameras of a
  // scenario alternate, and re-allocating at each switch cost more than the memory.
  struct Framebuffers {
    GLuint ms_fbo = 0, ms_color = 0, ms_depth = 0, fbo = 0, color = 0, depth_rb = 0;
  };
  std::map<std::tuple<unsigned, unsigned, int>, Framebuffers> framebuffers;  // (w, h, samples)
  GLuint ms_fbo = 0, fbo = 0;

  void open_display();
  void make_current() const {
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      throw std::runtime_error("Renderer: eglMakeCurrent failed");
    }
  }
  void ensure_framebuffer(unsigned w, unsigned h);
  /// @throws std::invalid_argument for a zero or huge image size or invalid intrinsics.
  static void check_view(const CameraView& view);
  /// Clears and draws `scene` inside `region` of the framebuffer (resolved when multisampled).
  void draw(const std::vector<Visual>& scene, const CameraView& view, const cv::Rect& region);
  /// Reads `region` back into the same pixels of `bgr` and adds the frame's noise there.
  void read_region(const cv::Rect& region, std::uint64_t noise_frame, cv::Mat& bgr);
  void free_framebuffer();
  GLuint texture(const Visual& v);
  const MeshBuffers& mesh(const Visual& v, MeshBuffers& scratch);
};

void Renderer::Impl::open_display() {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) {
    throw std::runtime_error("Renderer: EGL has no eglGetPlatformDisplayEXT");
  }
  // Surfaceless Mesa first (llvmpipe or a Mesa GPU driver), then the EGL devices (NVIDIA).
  std::vector<EGLDisplay> candidates;
  EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d != EGL_NO_DISPLAY) candidates.push_back(d);
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  if (query_devices) {
    EGLDeviceEXT devices[8];
    EGLint n = 0;
    if (query_devices(8, devices, &n)) {
      for (EGLint i = 0; i < n; ++i) {
        EGLDisplay dd = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (dd != EGL_NO_DISPLAY) candidates.push_back(dd);
      }
    }
  }
  std::string why = "no EGL display (surfaceless or device platform)";
  for (EGLDisplay cand : candidates) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(cand, &major, &minor)) {
      why = "eglInitialize failed";
      continue;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      why = "eglBindAPI(EGL_OPENGL_API) failed";
      continue;
    }
    const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig cfg = nullptr;
    EGLint count = 0;
    const bool have_config = eglChooseConfig(cand, attribs, &cfg, 1, &count) && count > 0;
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                  3,
                                  EGL_CONTEXT_MINOR_VERSION,
                                  3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
    // EGL_KHR_no_config_context allows a context without a config when none is offered.
    EGLContext ctx = eglCreateContext(cand, have_config ? cfg : EGL_NO_CONFIG_KHR,
                                      EGL_NO_CONTEXT, ctx_attribs);
    if (ctx == EGL_NO_CONTEXT) {
      why = "eglCreateContext (OpenGL 3.3 core) failed";
      continue;
    }
    if (!eglMakeCurrent(cand, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
      eglDestroyContext(cand, ctx);
      why = "eglMakeCurrent without a surface failed";
      continue;
    }
    display = cand;
    context = ctx;
    return;
  }
  throw std::runtime_error("Renderer: cannot open an offscreen OpenGL 3.3 context: " + why);
}

void Renderer::Impl::free_framebuffer() {
  for (auto& [key, f] : framebuffers) {
    glDeleteFramebuffers(1, &f.fbo);
    glDeleteRenderbuffers(1, &f.color);
    glDeleteRenderbuffers(1, &f.depth_rb);
    if (f.ms_fbo) {
      glDeleteFramebuffers(1, &f.ms_fbo);
      glDeleteRenderbuffers(1, &f.ms_color);
      glDeleteRenderbuffers(1, &f.ms_depth);
    }
  }
  framebuffers.clear();
  fbo = ms_fbo = 0;
}

void Renderer::Impl::ensure_framebuffer(unsigned w, unsigned h) {
  const auto key = std::make_tuple(w, h, config.samples);
  auto it = framebuffers.find(key);
  if (it == framebuffers.end()) {
    const auto make = [&](GLuint& fb, GLuint& c, GLuint& d, int samples) {
      glGenFramebuffers(1, &fb);
      glBindFramebuffer(GL_FRAMEBUFFER, fb);
      glGenRenderbuffers(1, &c);
      glBindRenderbuffer(GL_RENDERBUFFER, c);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, GLsizei(w), GLsizei(h));
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c);
      glGenRenderbuffers(1, &d);
      glBindRenderbuffer(GL_RENDERBUFFER, d);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, GLsizei(w),
                                       GLsizei(h));
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, d);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("Renderer: framebuffer incomplete (" + std::to_string(w) + "x" +
                                 std::to_string(h) + ", " + std::to_string(samples) + " samples)");
      }
    };
    Framebuffers f;
    make(f.fbo, f.color, f.depth_rb, 0);
    if (config.samples > 1) make(f.ms_fbo, f.ms_color, f.ms_depth, config.samples);
    it = framebuffers.emplace(key, f).first;
  }
  fbo = it->second.fbo;
  ms_fbo = it->second.ms_fbo;
}

GLuint Renderer::Impl::texture(const Visual& v) {
  const auto it = textures.find(v.texture_key);
  if (it != textures.end() && !v.texture_key.empty()) return it->second;
  cv::Mat rgb;
  if (v.texture.type() == CV_8UC3) {
    rgb = v.texture.isContinuous() ? v.texture : v.texture.clone();
  } else {
    v.texture.convertTo(rgb, CV_8UC3);
  }
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, rgb.cols, rgb.rows, 0, GL_RGB, GL_UNSIGNED_BYTE,
               rgb.data);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  if (!v.texture_key.empty()) textures[v.texture_key] = t;
  return t;
}

const MeshBuffers& Renderer::Impl::mesh(const Visual& v, MeshBuffers& scratch) {
  switch (v.kind) {
    case Visual::Kind::kBox: return cube;
    case Visual::Kind::kCylinder: return cylinder;
    case Visual::Kind::kSphere: return sphere;
    case Visual::Kind::kQuad: return quad;
    case Visual::Kind::kMesh: break;
  }
  if (!v.mesh_key.empty()) {
    const auto it = meshes.find(v.mesh_key);
    if (it != meshes.end()) return it->second;
    return meshes[v.mesh_key] = upload(from_triangles(*v.mesh));
  }
  scratch = upload(from_triangles(*v.mesh));
  return scratch;
}

Renderer::Renderer(RenderConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  Impl& r = *impl_;
  r.config = config;
  r.noise = PixelNoise(config.noise_sigma, config.noise_seed);
  r.open_display();
  r.plain = link_program(false);
  r.textured = link_program(true);
  r.cube = upload(unit_cube());
  r.cylinder = upload(unit_cylinder());
  r.sphere = upload(unit_sphere());
  r.quad = upload(unit_quad());
}

Renderer::~Renderer() {
  Impl& r = *impl_;
  if (r.context == EGL_NO_CONTEXT) return;
  eglMakeCurrent(r.display, EGL_NO_SURFACE, EGL_NO_SURFACE, r.context);
  r.free_framebuffer();
  for (MeshBuffers* b : {&r.cube, &r.cylinder, &r.sphere, &r.quad}) release(*b);
  for (auto& m : r.meshes) release(m.second);
  for (auto& t : r.textures) glDeleteTextures(1, &t.second);
  glDeleteProgram(r.plain.id);
  glDeleteProgram(r.textured.id);
  eglMakeCurrent(r.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(r.display, r.context);
  // The display is shared per process (EGL returns the same handle): not terminated here, so
  // another Renderer may keep using it.
}

const RenderConfig& Renderer::config() const { return impl_->config; }

void Renderer::set_config(const RenderConfig& config) {
  config.validate();
  impl_->config = config;
  impl_->noise = PixelNoise(config.noise_sigma, config.noise_seed);
  // A new episode brings its own textures (the table's is drawn per seed): drop the cached
  // ones, so memory stays flat over many episodes.
  impl_->make_current();
  for (auto& t : impl_->textures) glDeleteTextures(1, &t.second);
  impl_->textures.clear();
}

std::string Renderer::gl_renderer() const {
  impl_->make_current();
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(name ? name : "?") + " (" + (version ? version : "?") + ")";
}

void Renderer::Impl::check_view(const CameraView& view) {
  if (view.width == 0 || view.height == 0 || view.width > 8192 || view.height > 8192) {
    throw std::invalid_argument("Renderer::render: image size " + std::to_string(view.width) +
                                "x" + std::to_string(view.height) +
                                ". Violated constraint: 1 to 8192 pixels each");
  }
  const double fx = view.cam.get_px(), fy = view.cam.get_py();
  if (!(fx > 0) || !(fy > 0)) {
    throw std::invalid_argument("Renderer::render: intrinsics px = " + num(fx) + ", py = " +
                                num(fy) + ". Violated constraint: px > 0, py > 0");
  }
}

void Renderer::Impl::draw(const std::vector<Visual>& scene, const CameraView& view, const cv::Rect& region) {
  make_current();
  ensure_framebuffer(view.width, view.height);
  const double fx = view.cam.get_px(), fy = view.cam.get_py();
  const double w = view.width, h = view.height, n = config.near_clip, f = config.far_clip;
  // ViSP puts pixel centres at integers, GL at +0.5: shift the principal point by half a pixel.
  const double cx = view.cam.get_u0() + 0.5, cy = view.cam.get_v0() + 0.5;
  Mat4 P{};
  // Clip-space y is flipped (P[5], P[9] negated), so GL's bottom-up rows come out in image
  // order: read back straight into the BGR image, without a flip pass.
  P[0] = float(2 * fx / w);
  P[5] = float(-2 * fy / h);
  P[8] = float(1 - 2 * cx / w);
  P[9] = float(1 - 2 * cy / h);
  P[10] = float(-(f + n) / (f - n));
  P[11] = -1;
  P[14] = float(-2 * f * n / (f - n));
  // GL eye: y up, looking down -z = the ViSP camera turned by pi about x.
  const vpHomogeneousMatrix w_M_eye = view.w_M_c * vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0);
  const Mat4 PV = mul(P, to_gl(w_M_eye.inverse()));

  glBindFramebuffer(GL_FRAMEBUFFER, config.samples > 1 ? ms_fbo : fbo);
  glViewport(0, 0, GLsizei(w), GLsizei(h));
  // Only the region is cleared and shaded: llvmpipe rasterises the same pixels with the same
  // arithmetic whatever the scissor, so a region equals that part of a whole frame.
  glEnable(GL_SCISSOR_TEST);
  glScissor(region.x, region.y, region.width, region.height);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  const Rgb& bg = config.background;
  glClearColor(float(bg[0]), float(bg[1]), float(bg[2]), 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const auto& L = config.light_direction;
  const double ln = std::hypot(L[0], L[1], L[2]);
  for (const ShaderProgram* p : {&plain, &textured}) {
    glUseProgram(p->id);
    glUniform3f(p->light, float(L[0] / ln), float(L[1] / ln), float(L[2] / ln));
    glUniform1f(p->ambient, float(config.ambient));
    glUniform1f(p->diffuse, float(config.diffuse));
    glUniform1i(p->tex, 0);
  }
  glActiveTexture(GL_TEXTURE0);

  // Opaque first, then translucent (no sorting among those: the scene has few).
  std::vector<const Visual*> order;
  for (const Visual& v : scene) order.push_back(&v);
  std::stable_sort(order.begin(), order.end(),
                   [](const Visual* a, const Visual* b) { return a->opacity > b->opacity; });
  for (const Visual* vp : order) {
    const Visual& v = *vp;
    if (v.kind == Visual::Kind::kMesh && !v.mesh) continue;
    double sx = v.a, sy = v.b, sz = v.c;
    switch (v.kind) {
      case Visual::Kind::kCylinder: sx = sy = v.a; sz = v.b; break;
      case Visual::Kind::kSphere: sx = sy = sz = v.a; break;
      case Visual::Kind::kQuad: sz = 1; break;
      default: break;
    }
    if (v.kind == Visual::Kind::kMesh) {
      sx = v.a > 0 ? v.a : 1;
      sy = v.b > 0 ? v.b : 1;
      sz = v.c > 0 ? v.c : 1;
    }
    vpHomogeneousMatrix S;
    S[0][0] = sx;
    S[1][1] = sy;
    S[2][2] = sz;
    const vpHomogeneousMatrix& M = v.w_M_v;
    const Mat4 model = mul(to_gl(M), to_gl(S));
    const Mat4 mvp = mul(PV, model);
    // Normal matrix: R * S^-1 (inverse transpose of R S).
    float nm[9];
    for (int c = 0; c < 3; ++c) {
      const double s = c == 0 ? sx : c == 1 ? sy : sz;
      for (int rr = 0; rr < 3; ++rr) nm[c * 3 + rr] = float(M[rr][c] / (s != 0 ? s : 1));
    }
    const bool has_texture = v.kind == Visual::Kind::kQuad && !v.texture.empty();
    const ShaderProgram& p = has_texture ? textured : plain;
    glUseProgram(p.id);
    glUniformMatrix4fv(p.mvp, 1, GL_FALSE, mvp.data());
    glUniformMatrix4fv(p.model, 1, GL_FALSE, model.data());
    glUniformMatrix3fv(p.normal, 1, GL_FALSE, nm);
    glUniform3f(p.color, float(v.color[0]), float(v.color[1]), float(v.color[2]));
    glUniform1f(p.opacity, float(v.opacity));
    if (has_texture) glBindTexture(GL_TEXTURE_2D, texture(v));
    if (v.opacity < 1) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    } else {
      glDisable(GL_BLEND);
    }
    MeshBuffers scratch;
    const MeshBuffers& mb = mesh(v, scratch);
    glBindVertexArray(mb.vao);
    glDrawElements(GL_TRIANGLES, mb.count, GL_UNSIGNED_INT, nullptr);
    if (scratch.vao) release(scratch);
  }
  glBindVertexArray(0);
  glDisable(GL_BLEND);

  if (config.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    const GLint x0 = region.x, y0 = region.y, x1 = region.br().x, y1 = region.br().y;
    glBlitFramebuffer(x0, y0, x1, y1, x0, y0, x1, y1, GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT,
                      GL_NEAREST);
  }
  glDisable(GL_SCISSOR_TEST);
}

void Renderer::Impl::read_region(const cv::Rect& region, std::uint64_t noise_frame, cv::Mat& bgr) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, bgr.cols);
  glReadPixels(region.x, region.y, region.width, region.height, GL_BGR, GL_UNSIGNED_BYTE,
               bgr.ptr<std::uint8_t>(region.y) + 3 * region.x);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  noise.add_to(bgr, region, noise_frame);
}

void Renderer::render_region(const std::vector<Visual>& scene, const CameraView& view,
                             const cv::Rect& region, std::uint64_t noise_frame, cv::Mat& bgr) {
  Impl& r = *impl_;
  r.draw(scene, view, region);
  r.read_region(region, noise_frame, bgr);
}

cv::Mat Renderer::render(const std::vector<Visual>& scene, const CameraView& view,
                         cv::Mat* depth, std::optional<std::uint64_t> noise_key) {
  Impl& r = *impl_;
  Impl::check_view(view);
  const cv::Rect all(0, 0, int(view.width), int(view.height));
  cv::Mat bgr(all.height, all.width, CV_8UC3);
  const std::uint64_t noise_frame = noise_key ? r.noise.keyed_frame(*noise_key) : r.noise.take_frame(bgr);
  r.draw(scene, view, all);
  if (depth) {
    const double n = r.config.near_clip, f = r.config.far_clip;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r.fbo);
    depth->create(all.height, all.width, CV_32FC1);
    glReadPixels(0, 0, all.width, all.height, GL_DEPTH_COMPONENT, GL_FLOAT, depth->data);
    for (int y = 0; y < depth->rows; ++y) {
      auto* row = depth->ptr<float>(y);
      for (int x = 0; x < depth->cols; ++x) {
        const double zb = row[x];
        row[x] = zb >= 1.0 ? 0.0f
                           : float(2 * f * n / (f + n - (2 * zb - 1) * (f - n)));
      }
    }
  }
  r.read_region(all, noise_frame, bgr);
  return bgr;
}

FrameOnDemand Renderer::begin_frame(std::shared_ptr<const std::vector<Visual>> scene,
                                    const CameraView& view, std::optional<std::uint64_t> noise_key) {
  Impl::check_view(view);
  cv::Mat bgr(int(view.height), int(view.width), CV_8UC3, cv::Scalar::all(0));
  const std::uint64_t noise_frame = noise_key ? impl_->noise.keyed_frame(*noise_key) : impl_->noise.take_frame(bgr);
  return FrameOnDemand(*this, std::move(scene), view, noise_frame, std::move(bgr));
}

}  // namespace vbc::sim
