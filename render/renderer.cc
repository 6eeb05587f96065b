// Step two: draw a SceneSnapshot with OpenGL 3.3 core into an offscreen, multisampled buffer
// of an OSMesa context, then read it back. Meshes are lit with flat face normals; everything
// else (grid, trails, markers, text) is screen-space geometry from overlay.cc.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "render/draw_internal.h"

namespace skein::render {
namespace {

using detail::HAlign;
using detail::Overlay;
using detail::Px;
using detail::PxRect;
using detail::VAlign;

constexpr double kPi = std::numbers::pi;

// --- shaders ---------------------------------------------------------------------------------
constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat3 u_normal;
uniform mat4 u_view_projection;
out vec3 v_normal;
void main() {
  v_normal = u_normal * a_normal;
  gl_Position = u_view_projection * (u_model * vec4(a_position, 1.0));
}
)";

// Key light from above and from the default 3D camera's side (-x, -y), so that top faces seen
// from above keep ~93% of their colour (obstacles stay recognisably their hue top-down) and the
// sides the 3D view shows are lit; a weak fill from the opposite side.
constexpr const char* kMeshFragment = R"(#version 330 core
in vec3 v_normal;
uniform vec4 u_color;
uniform vec3 u_light;
uniform int u_flat;
out vec4 o_color;
void main() {
  if (u_flat == 1) { o_color = u_color; return; }
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float key = max(dot(n, u_light), 0.0);
  float fill = max(dot(n, normalize(vec3(0.5, 0.3, 0.4))), 0.0);
  float k = min(0.38 + 0.55 * key + 0.12 * fill, 1.0);
  o_color = vec4(u_color.rgb * k, u_color.a);
}
)";

constexpr const char* kOverlayVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_color;
layout(location = 2) in vec2 a_uv;
out vec4 v_color;
out vec2 v_uv;
void main() {
  v_color = a_color;
  v_uv = a_uv;
  gl_Position = vec4(a_position, 1.0);
}
)";

constexpr const char* kOverlayFragment = R"(#version 330 core
in vec4 v_color;
in vec2 v_uv;
uniform sampler2D u_atlas;
out vec4 o_color;
void main() {
  float coverage = v_uv.x < 0.0 ? 1.0 : texture(u_atlas, v_uv).r;
  o_color = vec4(v_color.rgb, v_color.a * coverage);
}
)";

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string("Renderer: shader compilation failed: ") + log);
  }
  return s;
}

GLuint link(const char* vs, const char* fs) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("Renderer: shader link failed: ") + log);
  }
  return p;
}

// --- matrices (column vectors, OpenGL clip conventions) -----------------------------------------
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-9) s = f.cross(Eigen::Vector3d::UnitY());
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fov_y, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(0.5 * fov_y);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2.0 * far * near / (near - far);
  m(3, 2) = -1.0;
  return m;
}

Eigen::Matrix4d ortho(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0 / (r - l);
  m(1, 1) = 2.0 / (t - b);
  m(2, 2) = -2.0 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

// --- the built-in quadrotor: body, four arms in an X, four rotor discs; 0.5 m across ----------
void add_box(geometry::TriangleMesh* m, const Eigen::Vector3d& c, const Eigen::Vector3d& half, double yaw) {
  const int base = static_cast<int>(m->vertices_m.size());
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    m->vertices_m.push_back(c + R * s.cwiseProduct(half));
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) m->triangles.push_back({base + f[0], base + f[1], base + f[2]});
}

void add_disc(geometry::TriangleMesh* m, const Eigen::Vector3d& c, double r, double h, int n) {
  const int base = static_cast<int>(m->vertices_m.size());
  m->vertices_m.push_back(c + Eigen::Vector3d(0, 0, -0.5 * h));
  m->vertices_m.push_back(c + Eigen::Vector3d(0, 0, 0.5 * h));
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    m->vertices_m.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -0.5 * h));
    m->vertices_m.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.5 * h));
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const int b0 = base + 2 + 2 * i, t0 = b0 + 1, b1 = base + 2 + 2 * j, t1 = b1 + 1;
    m->triangles.push_back({base, b1, b0});
    m->triangles.push_back({base + 1, t0, t1});
    m->triangles.push_back({b0, b1, t1});
    m->triangles.push_back({b0, t1, t0});
  }
}

std::shared_ptr<const geometry::TriangleMesh> make_quadrotor() {
  auto m = std::make_shared<geometry::TriangleMesh>();
  add_box(m.get(), {0, 0, 0}, {0.09, 0.07, 0.04}, 0.0);
  add_box(m.get(), {0.03, 0, 0.035}, {0.05, 0.035, 0.012}, 0.0);  // a raised nose plate: heading
  for (int k = 0; k < 2; ++k) add_box(m.get(), {0, 0, 0.01}, {0.2, 0.014, 0.01}, kPi / 4 + k * kPi / 2);
  for (int k = 0; k < 4; ++k) {
    const double a = kPi / 4 + k * kPi / 2;
    add_disc(m.get(), {0.2 * std::cos(a), 0.2 * std::sin(a), 0.03}, 0.095, 0.012, 20);
  }
  return m;
}

// 1-2-5 steps: the largest gives at most ~max_lines gridlines over `extent`.
double nice_step(double extent, double max_lines) {
  if (!(extent > 0.0)) return 1.0;
  const double raw = extent / max_lines;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

std::string tick_text(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (std::abs(v) < 0.5 * step * 1e-6) v = 0.0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s == "-0") s = "0";
  return s;
}

Rgba with_alpha(Rgba c, float a) {
  c.a = a;
  return c;
}

// A readable dark variant of a colour for outlines.
Rgba darker(const Rgba& c, float k) { return {c.r * k, c.g * k, c.b * k, c.a}; }

struct Frame {
  Eigen::Matrix4d view, projection;
  Eigen::Vector3d eye;
  bool ortho = true;
  double left = 0, right = 0, bottom = 0, top = 0;  // top-down visible world rectangle
};

Box3 framed_box(const SceneSnapshot& s, const CameraSpec& cam) {
  Box3 box;
  if (cam.framing_m) {
    box = *cam.framing_m;
  } else if (s.framing_m) {
    box = *s.framing_m;
  } else if (auto b = scene_bounds(s)) {
    box = *b;
  } else {
    box = Box3{Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 1)};
  }
  if (!box.min_m.allFinite() || !box.max_m.allFinite()) box = Box3{Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 1)};
  box.min_m = box.min_m.cwiseMin(box.max_m);
  box.min_m.z() = std::min(box.min_m.z(), s.ground_z_m);
  box.max_m.z() = std::max(box.max_m.z(), s.ground_z_m);
  // a degenerate box (one vehicle, nothing else) still gets a few metres around it
  const Eigen::Vector3d size = box.max_m - box.min_m;
  const double span = std::max({size.x(), size.y(), 2.0});
  for (int i = 0; i < 2; ++i) {
    if (size[i] < 0.2 * span) {
      const double c = 0.5 * (box.min_m[i] + box.max_m[i]);
      box.min_m[i] = c - 0.1 * span;
      box.max_m[i] = c + 0.1 * span;
    }
  }
  const double m = std::max(cam.margin_fraction, 0.0) * std::max(size.x(), size.y());
  box.min_m.head<2>() -= Eigen::Vector2d::Constant(m);
  box.max_m.head<2>() += Eigen::Vector2d::Constant(m);
  return box;
}

}  // namespace

// --- public small pieces ------------------------------------------------------------------------
CameraMode parse_camera_mode(std::string_view name) {
  if (name == "top_down") return CameraMode::top_down;
  if (name == "perspective") return CameraMode::perspective;
  if (name == "chase") return CameraMode::chase;
  throw std::invalid_argument("camera: '" + std::string(name) + "' is not one of top_down, perspective, chase");
}

std::string_view to_string(CameraMode mode) {
  switch (mode) {
    case CameraMode::top_down:
      return "top_down";
    case CameraMode::perspective:
      return "perspective";
    case CameraMode::chase:
      return "chase";
  }
  return "top_down";
}

std::optional<Eigen::Vector2d> CameraProjection::to_pixel(const Eigen::Vector3d& p) const {
  const Eigen::Vector4d c = view_projection * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (!(c.w() > 1e-12)) return std::nullopt;
  return Eigen::Vector2d((c.x() / c.w() + 1.0) * 0.5 * width_px, (1.0 - c.y() / c.w()) * 0.5 * height_px);
}

// --- Impl: GL objects ----------------------------------------------------------------------------
Renderer::Impl::Impl(const RendererOptions& o)
    : options(o), context(o.width_px, o.height_px), font(o.font_path), quadrotor(make_quadrotor()) {
  mesh_program = link(kMeshVertex, kMeshFragment);
  u_model = glGetUniformLocation(mesh_program, "u_model");
  u_normal = glGetUniformLocation(mesh_program, "u_normal");
  u_view_projection = glGetUniformLocation(mesh_program, "u_view_projection");
  u_color = glGetUniformLocation(mesh_program, "u_color");
  u_light = glGetUniformLocation(mesh_program, "u_light");
  u_flat = glGetUniformLocation(mesh_program, "u_flat");
  overlay_program = link(kOverlayVertex, kOverlayFragment);

  glGenVertexArrays(1, &overlay_vao);
  glGenBuffers(1, &overlay_vbo);
  glBindVertexArray(overlay_vao);
  glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo);
  const GLsizei stride = sizeof(detail::OverlayVertex);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(7 * sizeof(float)));
  glBindVertexArray(0);

  glGenTextures(1, &atlas_texture);
  glBindTexture(GL_TEXTURE_2D, atlas_texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, font.atlas_size(), font.atlas_size(), 0, GL_RED, GL_UNSIGNED_BYTE,
               font.atlas().data());
  font.take_dirty();
  if (glGetError() != GL_NO_ERROR) throw std::runtime_error("Renderer: OpenGL error while creating GL objects");
}

Renderer::Impl::~Impl() {
  try {
    context.make_current();
  } catch (const std::exception&) {
    return;  // the context is destroyed with its objects anyway
  }
  for (auto& [key, m] : meshes) {
    glDeleteBuffers(1, &m.vbo);
    glDeleteVertexArrays(1, &m.vao);
  }
  glDeleteBuffers(1, &overlay_vbo);
  glDeleteVertexArrays(1, &overlay_vao);
  glDeleteTextures(1, &atlas_texture);
  glDeleteProgram(mesh_program);
  glDeleteProgram(overlay_program);
  glDeleteFramebuffers(1, &fbo);
  glDeleteFramebuffers(1, &resolve_fbo);
  glDeleteRenderbuffers(1, &color_rb);
  glDeleteRenderbuffers(1, &depth_rb);
  glDeleteRenderbuffers(1, &resolve_rb);
}

void Renderer::Impl::begin(int w, int h, const Rgba& bg) {
  context.make_current();
  const int samples = options.msaa_samples;
  if (w != fbo_width || h != fbo_height || samples != fbo_samples || fbo == 0) {
    glDeleteFramebuffers(1, &fbo);
    glDeleteFramebuffers(1, &resolve_fbo);
    glDeleteRenderbuffers(1, &color_rb);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteRenderbuffers(1, &resolve_rb);
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &color_rb);
    glGenRenderbuffers(1, &depth_rb);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    resolve_fbo = 0;
    resolve_rb = 0;
    if (samples > 1) {
      glGenFramebuffers(1, &resolve_fbo);
      glGenRenderbuffers(1, &resolve_rb);
      glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
      glBindRenderbuffer(GL_RENDERBUFFER, resolve_rb);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_rb);
    }
    fbo_width = w;
    fbo_height = h;
    fbo_samples = samples;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  frame_width = w;
  frame_height = h;
  glViewport(0, 0, w, h);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(bg.r, bg.g, bg.b, bg.a);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDisable(GL_CULL_FACE);
}

void Renderer::Impl::set_camera(const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection, const PxRect& vp,
                                const Eigen::Vector3d& eye, bool ortho_camera) {
  view_projection = projection * view;
  viewport = vp;
  eye_W = eye;
  orthographic = ortho_camera;
  // the viewing direction is the camera's -z axis in world coordinates
  view_dir_W = -view.block<1, 3>(2, 0).transpose().normalized();
  glViewport(static_cast<GLint>(std::lround(vp.x0)), static_cast<GLint>(std::lround(frame_height - vp.y1)),
             static_cast<GLsizei>(std::lround(vp.x1 - vp.x0)), static_cast<GLsizei>(std::lround(vp.y1 - vp.y0)));
  last.view_projection = view_projection;
  last.width_px = static_cast<int>(std::lround(vp.x1 - vp.x0));
  last.height_px = static_cast<int>(std::lround(vp.y1 - vp.y0));
}

std::optional<Px> Renderer::Impl::project(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Vector4d c = view_projection * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (!(c.w() > 1e-9) || c.z() < -c.w()) return std::nullopt;
  const double w = viewport.x1 - viewport.x0, h = viewport.y1 - viewport.y0;
  return Px(viewport.x0 + (c.x() / c.w() + 1.0) * 0.5 * w, viewport.y0 + (1.0 - c.y() / c.w()) * 0.5 * h,
            c.z() / c.w());
}

std::vector<std::vector<Px>> Renderer::Impl::project_polyline(const std::vector<Eigen::Vector3d>& pts) const {
  std::vector<std::vector<Px>> runs(1);
  const double w = viewport.x1 - viewport.x0, h = viewport.y1 - viewport.y0;
  auto to_px = [&](const Eigen::Vector4d& c) {
    return Px(viewport.x0 + (c.x() / c.w() + 1.0) * 0.5 * w, viewport.y0 + (1.0 - c.y() / c.w()) * 0.5 * h,
              c.z() / c.w());
  };
  auto inside = [](const Eigen::Vector4d& c) { return c.z() + c.w() >= 0.0 && c.w() > 1e-9; };
  Eigen::Vector4d prev = Eigen::Vector4d::Zero();
  bool have_prev = false;
  for (const auto& p : pts) {
    if (!p.allFinite()) {
      if (!runs.back().empty()) runs.emplace_back();
      have_prev = false;
      continue;
    }
    const Eigen::Vector4d c = view_projection * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
    if (!have_prev) {
      if (inside(c)) runs.back().push_back(to_px(c));
    } else {
      const bool a_in = inside(prev), b_in = inside(c);
      if (a_in && b_in) {
        runs.back().push_back(to_px(c));
      } else if (a_in != b_in) {
        // clip against the near plane z = -w
        const double da = prev.z() + prev.w(), db = c.z() + c.w();
        const double t = da / (da - db);
        const Eigen::Vector4d m = prev + t * (c - prev);
        if (a_in) {
          if (m.w() > 1e-9) runs.back().push_back(to_px(m));
          runs.emplace_back();
        } else {
          if (m.w() > 1e-9) runs.back().push_back(to_px(m));
          runs.back().push_back(to_px(c));
        }
      }
    }
    prev = c;
    have_prev = true;
  }
  std::erase_if(runs, [](const std::vector<Px>& r) { return r.size() < 2; });
  return runs;
}

detail::MeshGpu* Renderer::Impl::mesh_gpu(const std::shared_ptr<const geometry::TriangleMesh>& mesh,
                                          std::string* problem) {
  if (!mesh) {
    *problem = "null mesh";
    return nullptr;
  }
  auto it = meshes.find(mesh.get());
  if (it != meshes.end()) {
    if (it->second.owner.lock() == mesh) return &it->second;
    // same address, different (new) mesh: the old one is gone, rebuild
    glDeleteBuffers(1, &it->second.vbo);
    glDeleteVertexArrays(1, &it->second.vao);
    meshes.erase(it);
  }
  const int n = static_cast<int>(mesh->vertices_m.size());
  for (const auto& v : mesh->vertices_m) {
    if (!v.allFinite()) {
      *problem = "mesh has a non-finite vertex";
      return nullptr;
    }
  }
  detail::MeshGpu g;
  g.owner = mesh;
  std::vector<float> data;
  data.reserve(mesh->triangles.size() * 18);
  std::unordered_map<std::uint64_t, int> edge_index;
  for (size_t t = 0; t < mesh->triangles.size(); ++t) {
    const auto& tri = mesh->triangles[t];
    for (int idx : tri) {
      if (idx < 0 || idx >= n) {
        *problem = "triangle " + std::to_string(t) + " index " + std::to_string(idx) + " out of range (" +
                   std::to_string(n) + " vertices)";
        return nullptr;
      }
    }
    const Eigen::Vector3d& a = mesh->vertices_m[tri[0]];
    const Eigen::Vector3d& b = mesh->vertices_m[tri[1]];
    const Eigen::Vector3d& c = mesh->vertices_m[tri[2]];
    Eigen::Vector3d nrm = (b - a).cross(c - a);
    nrm = nrm.norm() > 1e-15 ? nrm.normalized() : Eigen::Vector3d::UnitZ();
    const int face = static_cast<int>(g.face_normals_B.size());
    g.face_normals_B.push_back(nrm);
    for (const auto* v : {&a, &b, &c}) {
      data.insert(data.end(), {static_cast<float>(v->x()), static_cast<float>(v->y()), static_cast<float>(v->z()),
                               static_cast<float>(nrm.x()), static_cast<float>(nrm.y()), static_cast<float>(nrm.z())});
    }
    for (int k = 0; k < 3; ++k) {
      int i0 = tri[k], i1 = tri[(k + 1) % 3];
      if (i0 > i1) std::swap(i0, i1);
      const std::uint64_t key = (static_cast<std::uint64_t>(i0) << 32) | static_cast<std::uint32_t>(i1);
      auto [e, inserted] = edge_index.emplace(key, static_cast<int>(g.edges.size()));
      if (inserted) {
        g.edges.push_back({i0, i1});
        g.edge_faces.push_back({face, -1});
      } else if (g.edge_faces[e->second][1] < 0) {
        g.edge_faces[e->second][1] = face;
      }
    }
  }
  // edges are sorted so that outline drawing order (and thus the image) never depends on hashing
  std::vector<int> order(g.edges.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int x, int y) { return g.edges[x] < g.edges[y]; });
  std::vector<std::array<int, 2>> edges, faces;
  for (int i : order) {
    edges.push_back(g.edges[i]);
    faces.push_back(g.edge_faces[i]);
  }
  g.edges = std::move(edges);
  g.edge_faces = std::move(faces);

  glGenVertexArrays(1, &g.vao);
  glGenBuffers(1, &g.vbo);
  glBindVertexArray(g.vao);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glBindVertexArray(0);
  g.vertex_count = static_cast<GLsizei>(data.size() / 6);
  return &meshes.emplace(mesh.get(), std::move(g)).first->second;
}

namespace {
bool pose_ok(const Pose& p) {
  return p.R_WB.allFinite() && p.p_WB_m.allFinite() && p.scale.allFinite() && (p.scale.array() > 0.0).all();
}
}  // namespace

bool Renderer::Impl::draw_mesh(const std::shared_ptr<const geometry::TriangleMesh>& mesh, const Pose& pose,
                               const Rgba& color, std::string* problem) {
  if (!pose_ok(pose)) {
    *problem = "non-finite pose or non-positive scale";
    return false;
  }
  detail::MeshGpu* g = mesh_gpu(mesh, problem);
  if (!g) return false;
  const Eigen::Matrix3d RS = pose.R_WB * pose.scale.asDiagonal();
  Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
  model.block<3, 3>(0, 0) = RS;
  model.block<3, 1>(0, 3) = pose.p_WB_m;
  // normals transform with the inverse transpose: R * S^-1 for a rotation times a scale
  const Eigen::Matrix3f normal = (pose.R_WB * pose.scale.cwiseInverse().asDiagonal()).cast<float>();
  const Eigen::Matrix4f m = to_float(model), vp = to_float(view_projection);
  const Eigen::Vector3f light = Eigen::Vector3f(-0.35f, -0.55f, 1.0f).normalized();
  glUseProgram(mesh_program);
  glUniformMatrix4fv(u_model, 1, GL_FALSE, m.data());
  glUniformMatrix3fv(u_normal, 1, GL_FALSE, normal.data());
  glUniformMatrix4fv(u_view_projection, 1, GL_FALSE, vp.data());
  glUniform4f(u_color, color.r, color.g, color.b, color.a);
  glUniform3f(u_light, light.x(), light.y(), light.z());
  glUniform1i(u_flat, 0);
  glBindVertexArray(g->vao);
  glDrawArrays(GL_TRIANGLES, 0, g->vertex_count);
  glBindVertexArray(0);
  return true;
}

void Renderer::Impl::mesh_flat(const std::shared_ptr<const geometry::TriangleMesh>& mesh, const Pose& pose,
                               const Rgba& color) {
  std::string problem;
  if (!pose_ok(pose)) return;
  detail::MeshGpu* g = mesh_gpu(mesh, &problem);
  if (!g) return;
  Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
  model.block<3, 3>(0, 0) = pose.R_WB * pose.scale.asDiagonal();
  model.block<3, 1>(0, 3) = pose.p_WB_m;
  const Eigen::Matrix4f m = to_float(model), vp = to_float(view_projection);
  const Eigen::Matrix3f normal = Eigen::Matrix3f::Identity();
  glUseProgram(mesh_program);
  glUniformMatrix4fv(u_model, 1, GL_FALSE, m.data());
  glUniformMatrix3fv(u_normal, 1, GL_FALSE, normal.data());
  glUniformMatrix4fv(u_view_projection, 1, GL_FALSE, vp.data());
  glUniform4f(u_color, color.r, color.g, color.b, color.a);
  glUniform1i(u_flat, 1);
  glBindVertexArray(g->vao);
  glDrawArrays(GL_TRIANGLES, 0, g->vertex_count);
  glBindVertexArray(0);
}

void Renderer::Impl::mesh_outline(const std::shared_ptr<const geometry::TriangleMesh>& mesh, const Pose& pose,
                                  double width_px, const Rgba& color, LineStyle style, Overlay* overlay,
                                  double crease_cos, double depth_bias) {
  std::string problem;
  if (!pose_ok(pose)) return;
  detail::MeshGpu* g = mesh_gpu(mesh, &problem);
  if (!g) return;
  const Eigen::Matrix3d N = pose.R_WB * pose.scale.cwiseInverse().asDiagonal();
  auto world = [&](int v) -> Eigen::Vector3d {
    return pose.p_WB_m + pose.R_WB * pose.scale.cwiseProduct(mesh->vertices_m[static_cast<size_t>(v)]);
  };
  std::vector<Eigen::Vector3d> normal_W(g->face_normals_B.size());
  std::vector<int> facing(g->face_normals_B.size());
  for (size_t f = 0; f < facing.size(); ++f) {
    normal_W[f] = (N * g->face_normals_B[f]).normalized();
    // towards the eye: along the view direction for an orthographic camera, else from the face
    const Eigen::Vector3d to_eye = orthographic ? Eigen::Vector3d(-view_dir_W) : Eigen::Vector3d(eye_W - world(mesh->triangles[f][0]));
    facing[f] = normal_W[f].dot(to_eye) > 1e-6;
  }
  // a silhouette edge separates a face turned to the camera from one turned away (or is a
  // border); a crease is a sharp edge between two visible faces
  for (size_t e = 0; e < g->edges.size(); ++e) {
    const auto [f0, f1] = g->edge_faces[e];
    const bool sil = f1 < 0 ? facing[f0] : facing[f0] != facing[f1];
    const bool crease = f1 >= 0 && facing[f0] && facing[f1] && normal_W[f0].dot(normal_W[f1]) < crease_cos;
    if (!sil && !crease) continue;
    auto pa = project(world(g->edges[e][0])), pb = project(world(g->edges[e][1]));
    if (!pa || !pb) continue;
    // pulled slightly towards the camera so that the faces the edge lies on do not hide it
    pa->z() -= depth_bias;
    pb->z() -= depth_bias;
    overlay->polyline({*pa, *pb}, width_px, color, style);
    if (style == LineStyle::solid && width_px > 1.2) {
      overlay->disc(*pa, 0.5 * width_px, color);
      overlay->disc(*pb, 0.5 * width_px, color);
    }
  }
}

double Renderer::Impl::text_width(std::string_view utf8, double size_px) {
  return font.text_width_px(std::max(1, static_cast<int>(std::lround(size_px))), utf8);
}

void Renderer::Impl::text(Overlay* overlay, double x, double y, std::string_view utf8, double size_px,
                          const Rgba& color, HAlign halign, VAlign valign, bool vertical, double z) {
  const int size = std::max(1, static_cast<int>(std::lround(size_px)));
  const double width = font.text_width_px(size, utf8);
  double u0 = 0.0;
  if (halign == HAlign::center) u0 = -std::round(0.5 * width);
  if (halign == HAlign::right) u0 = -width;
  double v0 = 0.0;  // baseline offset (downwards, text space)
  switch (valign) {
    case VAlign::top:
      v0 = std::round(0.76 * size);
      break;
    case VAlign::middle:
      v0 = std::round(0.36 * size);
      break;
    case VAlign::baseline:
      break;
    case VAlign::bottom:
      v0 = -std::round(0.22 * size);
      break;
  }
  x = std::round(x);
  y = std::round(y);
  const double A = font.atlas_size();
  // text space (u along the baseline, v down) → screen; vertical text reads bottom to top
  auto to_screen = [&](double u, double v) {
    return vertical ? Px(x + v, y - u, z) : Px(x + u, y + v, z);
  };
  double pen = u0;
  for (char32_t cp : detail::decode_utf8(utf8)) {
    const auto& g = font.glyph(size, cp);
    if (g.width > 0 && g.height > 0) {
      const double gu = pen + g.bearing_x, gv = v0 - g.bearing_y;
      const std::array<Px, 4> corners{to_screen(gu, gv), to_screen(gu + g.width, gv),
                                      to_screen(gu + g.width, gv + g.height), to_screen(gu, gv + g.height)};
      const std::array<Eigen::Vector2d, 4> uv{
          Eigen::Vector2d(g.atlas_x / A, g.atlas_y / A), Eigen::Vector2d((g.atlas_x + g.width) / A, g.atlas_y / A),
          Eigen::Vector2d((g.atlas_x + g.width) / A, (g.atlas_y + g.height) / A),
          Eigen::Vector2d(g.atlas_x / A, (g.atlas_y + g.height) / A)};
      overlay->textured_quad(corners, uv, color);
    }
    pen += std::round(g.advance_px);
  }
}

void Renderer::Impl::flush(Overlay* overlay, bool depth_test, const std::optional<PxRect>& clip) {
  if (overlay->empty()) return;
  if (font.take_dirty()) {
    glBindTexture(GL_TEXTURE_2D, atlas_texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, font.atlas_size(), font.atlas_size(), GL_RED, GL_UNSIGNED_BYTE,
                    font.atlas().data());
  }
  glViewport(0, 0, frame_width, frame_height);
  if (clip) {
    glEnable(GL_SCISSOR_TEST);
    const int x0 = static_cast<int>(std::floor(clip->x0)), x1 = static_cast<int>(std::ceil(clip->x1));
    const int y0 = static_cast<int>(std::floor(clip->y0)), y1 = static_cast<int>(std::ceil(clip->y1));
    glScissor(x0, frame_height - y1, x1 - x0, y1 - y0);
  }
  if (depth_test) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);  // overlays never hide each other by depth, only meshes hide them
  } else {
    glDisable(GL_DEPTH_TEST);
  }
  glUseProgram(overlay_program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_texture);
  glUniform1i(glGetUniformLocation(overlay_program, "u_atlas"), 0);
  glBindVertexArray(overlay_vao);
  glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(overlay->vertices.size() * sizeof(detail::OverlayVertex)),
               overlay->vertices.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(overlay->vertices.size()));
  glBindVertexArray(0);
  glDepthMask(GL_TRUE);
  glDisable(GL_SCISSOR_TEST);
  overlay->vertices.clear();
  // the mesh pass draws into the camera's viewport again
  const int vx = static_cast<int>(std::lround(viewport.x0)), vy = static_cast<int>(std::lround(viewport.y0));
  const int vw = static_cast<int>(std::lround(viewport.x1 - viewport.x0));
  const int vh = static_cast<int>(std::lround(viewport.y1 - viewport.y0));
  glViewport(vx, frame_height - vy - vh, vw, vh);
}

void Renderer::Impl::finish(Image* image) {
  GLuint read = fbo;
  if (fbo_samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
    glBlitFramebuffer(0, 0, frame_width, frame_height, 0, 0, frame_width, frame_height, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    read = resolve_fbo;
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, read);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  // RGBA is the buffer's own layout, so llvmpipe reads it back with a plain copy; dropping
  // alpha and flipping rows here is cheaper than asking GL for RGB
  const size_t w = static_cast<size_t>(frame_width), h = static_cast<size_t>(frame_height);
  readback.resize(4 * w * h);
  glReadPixels(0, 0, frame_width, frame_height, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
  image->width_px = frame_width;
  image->height_px = frame_height;
  image->rgb.resize(3 * w * h);
  // GL rows run bottom to top; Image rows top to bottom
  for (size_t y = 0; y < h; ++y) {
    const std::uint8_t* src = readback.data() + 4 * w * (h - 1 - y);
    std::uint8_t* dst = image->rgb.data() + 3 * w * y;
    for (size_t x = 0; x < w; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
}

// --- the frame ----------------------------------------------------------------------------------
void Renderer::Impl::draw_scene(const SceneSnapshot& s, const CameraSpec& cam, RenderStats* stats) {
  const int W = options.width_px, H = options.height_px;
  const double text_px = std::max(11.0, H / 45.0) * options.text_scale;
  const double hud_band = s.heads_up.visible ? std::round(text_px * 2.0) : 0.0;
  auto skip = [stats](const std::string& what) {
    ++stats->items_skipped;
    if (stats->first_problem.empty()) stats->first_problem = what;
  };

  CameraMode mode = cam.mode;
  if (mode == CameraMode::chase &&
      (cam.chase_vehicle < 0 || cam.chase_vehicle >= static_cast<int>(s.vehicles.size()) ||
       !pose_ok(s.vehicles[static_cast<size_t>(cam.chase_vehicle)].pose))) {
    skip("camera.chase_vehicle " + std::to_string(cam.chase_vehicle) + " is not a vehicle of the snapshot (" +
         std::to_string(s.vehicles.size()) + " vehicles): drawn from the perspective camera");
    mode = CameraMode::perspective;
  }

  begin(W, H, options.background);  // makes the context current
  // meshes whose last owner is gone free their GPU buffers (a caller that builds new mesh
  // objects every frame must not grow the cache without bound)
  for (auto it = meshes.begin(); it != meshes.end();) {
    if (it->second.owner.expired()) {
      glDeleteBuffers(1, &it->second.vbo);
      glDeleteVertexArrays(1, &it->second.vao);
      it = meshes.erase(it);
    } else {
      ++it;
    }
  }
  const Box3 box = framed_box(s, cam);
  const Eigen::Vector3d centre = 0.5 * (box.min_m + box.max_m);
  const double aspect = static_cast<double>(W) / H;
  Frame f;
  if (mode == CameraMode::top_down) {
    // equal metres per pixel on x and y; the box is fitted below the heads-up band
    const double ex = box.max_m.x() - box.min_m.x(), ey = box.max_m.y() - box.min_m.y();
    const double avail_h = std::max(1.0, H - hud_band);
    const double mpp = std::max(ex / W, ey / avail_h);
    const double row_c = hud_band + 0.5 * avail_h;  // pixel row of the box centre
    f.left = centre.x() - mpp * 0.5 * W;
    f.right = centre.x() + mpp * 0.5 * W;
    f.top = centre.y() + mpp * row_c;
    f.bottom = f.top - mpp * H;
    // the eye sits far above: a vehicle higher than an explicit framing box is still drawn
    // (24-bit depth over ~2 km still resolves 0.1 mm)
    const double ztop = box.max_m.z() + 1000.0;
    f.eye = Eigen::Vector3d(centre.x(), centre.y(), ztop);
    f.view = Eigen::Matrix4d::Identity();
    f.view(2, 3) = -ztop;
    f.projection = ortho(f.left, f.right, f.bottom, f.top, 0.5, ztop - box.min_m.z() + 1000.0);
    f.ortho = true;
  } else if (mode == CameraMode::perspective) {
    const Eigen::Vector3d dir(std::cos(cam.elevation_rad) * std::cos(cam.azimuth_rad),
                              std::cos(cam.elevation_rad) * std::sin(cam.azimuth_rad), std::sin(cam.elevation_rad));
    const Eigen::Matrix4d rot = look_at(dir, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d right = rot.block<1, 3>(0, 0).transpose(), up = rot.block<1, 3>(1, 0).transpose();
    const double ty = std::tan(0.5 * cam.fov_y_rad), tx = ty * aspect;
    // the nearest eye distance along `dir` at which every corner of the box is inside the view
    double d = 1.0, dmin = 1e300, dmax = 0.0;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? box.max_m.x() : box.min_m.x(), (i & 2) ? box.max_m.y() : box.min_m.y(),
                                   (i & 4) ? box.max_m.z() : box.min_m.z());
      const Eigen::Vector3d q = corner - centre;
      d = std::max({d, q.dot(dir) + std::abs(q.dot(right)) / tx, q.dot(dir) + std::abs(q.dot(up)) / ty});
    }
    f.eye = centre + d * dir;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? box.max_m.x() : box.min_m.x(), (i & 2) ? box.max_m.y() : box.min_m.y(),
                                   (i & 4) ? box.max_m.z() : box.min_m.z());
      const double depth = (f.eye - corner).dot(dir);
      dmin = std::min(dmin, depth);
      dmax = std::max(dmax, depth);
    }
    f.view = look_at(f.eye, centre, Eigen::Vector3d::UnitZ());
    f.projection = perspective(cam.fov_y_rad, aspect, std::max(0.05, 0.5 * dmin), 1.5 * dmax + 1.0);
    f.ortho = false;
    // the box's far side shrinks in perspective: re-centre and zoom its projected outline into
    // the picture below the heads-up band (a 2D affine map applied after the projection)
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector4d corner((i & 1) ? box.max_m.x() : box.min_m.x(), (i & 2) ? box.max_m.y() : box.min_m.y(),
                                   (i & 4) ? box.max_m.z() : box.min_m.z(), 1.0);
      const Eigen::Vector4d c = f.projection * f.view * corner;
      const Eigen::Vector2d ndc = c.head<2>() / c.w();
      lo = lo.cwiseMin(ndc);
      hi = hi.cwiseMax(ndc);
    }
    const double m = 0.03, top_ndc = 1.0 - 2.0 * hud_band / H;
    const Eigen::Vector2d tlo(-1.0 + m, -1.0 + m), thi(1.0 - m, top_ndc - m);
    const double k = std::min((thi.x() - tlo.x()) / std::max(hi.x() - lo.x(), 1e-9),
                              (thi.y() - tlo.y()) / std::max(hi.y() - lo.y(), 1e-9));
    const Eigen::Vector2d shift = 0.5 * (tlo + thi) - k * 0.5 * (lo + hi);
    Eigen::Matrix4d fit = Eigen::Matrix4d::Identity();
    fit(0, 0) = k;
    fit(1, 1) = k;
    fit(0, 3) = shift.x();
    fit(1, 3) = shift.y();
    f.projection = fit * f.projection;
  } else {
    const VehicleVisual& v = s.vehicles[static_cast<size_t>(cam.chase_vehicle)];
    Eigen::Vector3d heading = v.pose.R_WB.col(0);
    heading.z() = 0.0;
    heading = heading.norm() > 1e-6 ? heading.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d p = v.pose.p_WB_m;
    f.eye = p - cam.chase_distance_m * heading + cam.chase_height_m * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d target = p + 0.5 * cam.chase_distance_m * heading;
    f.view = look_at(f.eye, target, Eigen::Vector3d::UnitZ());
    const double far = (box.max_m - box.min_m).norm() + (f.eye - centre).norm() + 10.0;
    f.projection = perspective(cam.fov_y_rad, aspect, 0.05, far);
    f.ortho = false;
  }
  set_camera(f.view, f.projection, PxRect{0, 0, static_cast<double>(W), static_cast<double>(H)}, f.eye, f.ortho);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);

  Overlay ov;
  ov.reset(W, H);
  ov.feather = fbo_samples <= 1;
  const Rgba grid_color{0.86f, 0.86f, 0.86f, 1.0f}, axis_color{0.62f, 0.62f, 0.62f, 1.0f};
  const Rgba tick_color{0.25f, 0.25f, 0.25f, 1.0f};
  const double tick_px = 0.82 * text_px;
  const bool top_down = mode == CameraMode::top_down;

  // grid: metre gridlines on the ground, 1-2-5 spacing, labels in metres
  if (options.grid) {
    if (top_down) {
      const double step = options.grid_spacing_m > 0.0
                              ? options.grid_spacing_m
                              : nice_step(std::max(f.right - f.left, f.top - f.bottom), 14.0);
      const double z = s.ground_z_m;
      std::vector<std::pair<double, std::string>> xt, yt;
      for (double k = std::ceil(f.left / step); k * step <= f.right; k += 1.0) {
        const double x = k * step;
        const auto a = project({x, f.bottom, z}), b = project({x, f.top, z});
        if (a && b) ov.segment(*a, *b, 1.0, std::abs(x) < 1e-9 ? axis_color : grid_color);
        xt.emplace_back(x, tick_text(x, step));
      }
      for (double k = std::ceil(f.bottom / step); k * step <= f.top; k += 1.0) {
        const double y = k * step;
        const auto a = project({f.left, y, z}), b = project({f.right, y, z});
        if (a && b) ov.segment(*a, *b, 1.0, std::abs(y) < 1e-9 ? axis_color : grid_color);
        yt.emplace_back(y, tick_text(y, step));
      }
      if (options.tick_labels) {
        for (const auto& [x, t] : xt) {
          const auto p = project({x, f.bottom, z});
          if (p && p->x() > 40 && p->x() < W - 60) {
            text(&ov, p->x(), H - 6.0, t, tick_px, tick_color, HAlign::center, VAlign::bottom);
          }
        }
        for (const auto& [y, t] : yt) {
          const auto p = project({f.left, y, z});
          if (p && p->y() > hud_band + 2.6 * tick_px && p->y() < H - 2.5 * tick_px) {
            text(&ov, 6.0, p->y(), t, tick_px, tick_color, HAlign::left, VAlign::middle);
          }
        }
        text(&ov, W - 8.0, H - 6.0, "x (m)", tick_px, tick_color, HAlign::right, VAlign::bottom);
        text(&ov, 6.0, hud_band + 6.0, "y (m)", tick_px, tick_color, HAlign::left, VAlign::top);
      }
      flush(&ov, false);
    } else {
      const double ext = std::max(box.max_m.x() - box.min_m.x(), box.max_m.y() - box.min_m.y());
      const double step = options.grid_spacing_m > 0.0 ? options.grid_spacing_m : nice_step(ext, 14.0);
      const double x0 = std::floor(box.min_m.x() / step) * step, x1 = std::ceil(box.max_m.x() / step) * step;
      const double y0 = std::floor(box.min_m.y() / step) * step, y1 = std::ceil(box.max_m.y() / step) * step;
      const double z = s.ground_z_m;
      for (double x = x0; x <= x1 + 1e-9; x += step) {
        for (const auto& run : project_polyline({{x, y0, z}, {x, y1, z}})) {
          ov.polyline(run, 1.0, std::abs(x) < 1e-9 ? axis_color : grid_color, LineStyle::solid);
        }
      }
      for (double y = y0; y <= y1 + 1e-9; y += step) {
        for (const auto& run : project_polyline({{x0, y, z}, {x1, y, z}})) {
          ov.polyline(run, 1.0, std::abs(y) < 1e-9 ? axis_color : grid_color, LineStyle::solid);
        }
      }
      flush(&ov, true);
      if (options.tick_labels) {
        for (double x = x0; x <= x1 + 1e-9; x += step) {
          if (auto p = project({x, y0, z})) {
            text(&ov, p->x(), p->y() + 4.0, tick_text(x, step), tick_px, tick_color, HAlign::center, VAlign::top);
          }
        }
        for (double y = y0; y <= y1 + 1e-9; y += step) {
          if (auto p = project({x1, y, z})) {
            text(&ov, p->x() + 6.0, p->y(), tick_text(y, step), tick_px, tick_color, HAlign::left, VAlign::middle);
          }
        }
        // axis names just past the last tick of each row
        if (auto p = project({0.5 * (x0 + x1), y0, z})) {
          text(&ov, p->x(), p->y() + 8.0 + 1.2 * tick_px, "x (m)", tick_px, tick_color, HAlign::center, VAlign::top);
        }
        if (auto p = project({x1, y1 + 0.6 * step, z})) {
          text(&ov, p->x() + 6.0, p->y(), "y (m)", tick_px, tick_color, HAlign::left, VAlign::middle);
        }
        flush(&ov, false);
      }
    }
  }

  // obstacles: lit meshes; top-down also gets a dark outline so that touching ones stay apart
  glEnable(GL_DEPTH_TEST);
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const MeshInstance& o = s.obstacles[i];
    std::string problem;
    if (draw_mesh(o.mesh, o.pose, o.color, &problem)) {
      ++stats->meshes_drawn;
      if (top_down) {
        mesh_outline(o.mesh, o.pose, 1.6, darker(o.color, 0.55f), o.popup ? LineStyle::dashed : LineStyle::solid,
                     &ov);
      }
    } else {
      skip("obstacles[" + std::to_string(i) + "]: " + problem);
    }
  }
  if (top_down) {
    flush(&ov, false);
  } else {
    // the 3D views: thin dark edges on the obstacles' silhouettes and creases
    for (const auto& o : s.obstacles) {
      if (o.mesh) {
        mesh_outline(o.mesh, o.pose, 1.0, Rgba{0.15f, 0.05f, 0.05f, 0.75f},
                     o.popup ? LineStyle::dashed : LineStyle::solid, &ov, 0.9, 2e-4);
      }
    }
    flush(&ov, true);
  }

  // trails and other lines, circles: under the vehicles in the top-down view
  auto add_lines = [&](const std::vector<Polyline>& lines) {
    for (const auto& l : lines) {
      const double w = std::isfinite(l.width_px) && l.width_px > 0 ? l.width_px : 1.0;
      for (const auto& run : project_polyline(l.points_m)) ov.polyline(run, w, l.color, l.style);
    }
  };
  add_lines(s.trails);
  add_lines(s.lines);
  for (size_t i = 0; i < s.circles.size(); ++i) {
    const Circle& c = s.circles[i];
    if (!(c.radius_m > 0.0) || !std::isfinite(c.radius_m) || !c.center_m.allFinite()) {
      skip("circles[" + std::to_string(i) + "]: bad centre or radius");
      continue;
    }
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k <= 96; ++k) {
      const double a = 2.0 * kPi * k / 96;
      pts.push_back(c.center_m + c.radius_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
    }
    if (c.filled) {
      if (auto pc = project(c.center_m)) {
        for (int k = 0; k < 96; ++k) {
          const auto a = project(pts[k]), b = project(pts[k + 1]);
          if (a && b) ov.triangle(*pc, *a, *b, c.color);
        }
      }
    }
    for (const auto& run : project_polyline(pts)) {
      ov.polyline(run, c.width_px, with_alpha(c.color, std::max(c.color.a, 0.85f)), c.style);
    }
  }
  if (top_down) flush(&ov, false);

  // vehicles: their mesh (or the built-in quadrotor) in their colour
  glEnable(GL_DEPTH_TEST);
  for (size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleVisual& v = s.vehicles[i];
    std::string problem;
    const auto& mesh = v.mesh ? v.mesh : quadrotor;
    if (draw_mesh(mesh, v.pose, v.color, &problem)) {
      ++stats->meshes_drawn;
      if (!top_down && pose_ok(v.pose)) {
        // a dotted drop line to the ground gives the 3D view its depth cue
        const Eigen::Vector3d p = v.pose.p_WB_m;
        for (const auto& run : project_polyline({p, Eigen::Vector3d(p.x(), p.y(), s.ground_z_m)})) {
          ov.polyline(run, 1.2, Rgba{0.35f, 0.35f, 0.35f, 0.8f}, LineStyle::dotted);
        }
        if (auto g = project(Eigen::Vector3d(p.x(), p.y(), s.ground_z_m))) ov.disc(*g, 3.0, Rgba{0.3f, 0.3f, 0.3f, 0.6f});
      }
    } else {
      skip("vehicles[" + std::to_string(i) + "]: " + problem);
    }
  }

  // targets and point markers
  for (const auto& t : s.targets) {
    if (auto p = project(t.position_m)) {
      ov.ring(*p, t.radius_px, 2.5, t.color);
      ov.segment(*p + Px(-0.45 * t.radius_px, 0, 0), *p + Px(0.45 * t.radius_px, 0, 0), 1.5, t.color);
      ov.segment(*p + Px(0, -0.45 * t.radius_px, 0), *p + Px(0, 0.45 * t.radius_px, 0), 1.5, t.color);
    }
  }
  for (const auto& m : s.points) {
    if (auto p = project(m.position_m)) {
      ov.marker(*p, m.size_px, m.shape, m.color, m.outlined, Rgba{0.1f, 0.1f, 0.1f, 1.0f});
    }
  }
  flush(&ov, !top_down);

  // text: labels, vehicle names, target labels (always on top)
  const Rgba halo{1.0f, 1.0f, 1.0f, 0.7f};
  auto label_at = [&](const Px& p, const std::string& t, double size, const Rgba& col) {
    const double w = text_width(t, size);
    ov.quad_px(p.x() - 2, p.y() - 0.85 * size, p.x() + w + 2, p.y() + 0.3 * size, -1.0, halo);
    text(&ov, p.x(), p.y(), t, size, col, HAlign::left, VAlign::baseline);
  };
  for (const auto& t : s.targets) {
    if (t.label.empty()) continue;
    if (auto p = project(t.position_m)) label_at(*p + Px(t.radius_px + 4, -t.radius_px, 0), t.label, tick_px, t.color);
  }
  if (s.label_vehicles) {
    for (const auto& v : s.vehicles) {
      if (v.name.empty() || !pose_ok(v.pose)) continue;
      if (auto p = project(v.pose.p_WB_m)) label_at(*p + Px(10, -10, 0), v.name, tick_px, v.color);
    }
  }
  for (const auto& l : s.labels) {
    if (auto p = project(l.anchor_m)) {
      label_at(*p + Px(l.offset_px.x(), -l.offset_px.y(), 0), l.text, l.size_px * options.text_scale, l.color);
    }
  }

  // legend: one row per vehicle, top right
  if (options.legend && !s.vehicles.empty()) {
    // a large fleet lists its first vehicles and how many more there are
    const size_t max_rows = 12;
    const size_t shown = s.vehicles.size() > max_rows ? max_rows - 1 : s.vehicles.size();
    const std::string more = "+ " + std::to_string(s.vehicles.size() - shown) + " more";
    double wmax = s.vehicles.size() > shown ? text_width(more, tick_px) : 0.0;
    for (size_t i = 0; i < shown; ++i) {
      wmax = std::max(wmax, text_width(s.vehicles[i].name.empty() ? "vehicle" : s.vehicles[i].name, tick_px));
    }
    const double row = std::round(1.45 * tick_px), pad = 8.0, swatch = 22.0;
    const size_t rows = shown + (s.vehicles.size() > shown ? 1 : 0);
    const double bw = pad * 3 + swatch + wmax, bh = pad * 2 + row * rows;
    const double x0 = W - bw - 10.0, y0 = hud_band + 8.0;
    ov.quad_px(x0 - 1, y0 - 1, x0 + bw + 1, y0 + bh + 1, -1.0, Rgba{0.6f, 0.6f, 0.6f, 1.0f});
    ov.quad_px(x0, y0, x0 + bw, y0 + bh, -1.0, Rgba{1.0f, 1.0f, 1.0f, 0.92f});
    if (s.vehicles.size() > shown) {
      text(&ov, x0 + 2 * pad + swatch, y0 + pad + row * (shown + 0.5), more, tick_px, Rgba{0.3f, 0.3f, 0.3f, 1.0f},
           HAlign::left, VAlign::middle);
    }
    for (size_t i = 0; i < shown; ++i) {
      const double yc = y0 + pad + row * (i + 0.5);
      ov.segment(Px(x0 + pad, yc, -1), Px(x0 + pad + swatch, yc, -1), 3.0, s.vehicles[i].color);
      ov.disc(Px(x0 + pad + 0.5 * swatch, yc, -1), 4.0, s.vehicles[i].color);
      text(&ov, x0 + 2 * pad + swatch, yc, s.vehicles[i].name.empty() ? "vehicle" : s.vehicles[i].name, tick_px,
           Rgba{0.1f, 0.1f, 0.1f, 1.0f}, HAlign::left, VAlign::middle);
    }
  }

  // heads-up line: time, scenario, scheme, collisions so far
  if (s.heads_up.visible) {
    const HeadsUp& h = s.heads_up;
    char tbuf[64];
    std::snprintf(tbuf, sizeof tbuf, "t = %.2f s", std::isfinite(h.time_s) ? h.time_s : 0.0);
    std::vector<std::pair<std::string, Rgba>> parts;
    const Rgba ink{0.08f, 0.08f, 0.08f, 1.0f};
    parts.emplace_back(tbuf, ink);
    if (!h.scenario.empty()) parts.emplace_back(h.scenario, ink);
    if (!h.scheme.empty()) parts.emplace_back(h.scheme, ink);
    parts.emplace_back("collisions: " + std::to_string(h.collisions),
                       h.collisions > 0 ? Rgba{0.8f, 0.05f, 0.05f, 1.0f} : ink);
    if (!h.extra.empty()) parts.emplace_back(h.extra, ink);
    ov.quad_px(0, 0, W, hud_band, -1.0, Rgba{0.95f, 0.95f, 0.95f, 0.94f});
    ov.quad_px(0, hud_band - 1, W, hud_band, -1.0, Rgba{0.7f, 0.7f, 0.7f, 1.0f});
    double x = 12.0;
    for (size_t i = 0; i < parts.size(); ++i) {
      if (i > 0) {
        ov.quad_px(x + 10, 0.28 * hud_band, x + 11, 0.72 * hud_band, -1.0, Rgba{0.6f, 0.6f, 0.6f, 1.0f});
        x += 22.0;
      }
      text(&ov, x, 0.5 * hud_band, parts[i].first, text_px, parts[i].second, HAlign::left, VAlign::middle);
      x += text_width(parts[i].first, text_px);
    }
  }
  flush(&ov, false);
}

// --- Renderer --------------------------------------------------------------------------------------
namespace {
RendererOptions checked(const RendererOptions& o) {
  auto bad = [](const std::string& field, const std::string& value, const std::string& why) {
    throw std::invalid_argument("RendererOptions." + field + ": " + value + " " + why);
  };
  if (o.width_px < 16 || o.width_px > 8192 || o.width_px % 2 != 0) {
    bad("width_px", std::to_string(o.width_px), "must be even and within 16..8192");
  }
  if (o.height_px < 16 || o.height_px > 8192 || o.height_px % 2 != 0) {
    bad("height_px", std::to_string(o.height_px), "must be even and within 16..8192");
  }
  if (o.msaa_samples != 1 && o.msaa_samples != 2 && o.msaa_samples != 4 && o.msaa_samples != 8) {
    bad("msaa_samples", std::to_string(o.msaa_samples), "must be 1, 2, 4 or 8");
  }
  if (!(o.grid_spacing_m >= 0.0) || !std::isfinite(o.grid_spacing_m)) {
    bad("grid_spacing_m", std::to_string(o.grid_spacing_m), "must be >= 0 (0: automatic)");
  }
  if (!(o.text_scale > 0.0) || o.text_scale > 10.0) bad("text_scale", std::to_string(o.text_scale), "must be in (0, 10]");
  return o;
}
}  // namespace

Renderer::Renderer(const RendererOptions& options) : impl_(std::make_unique<Impl>(checked(options))) {
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (impl_->options.msaa_samples > max_samples) impl_->options.msaa_samples = std::max(1, max_samples);
}

Renderer::~Renderer() = default;

RenderStats Renderer::render(const SceneSnapshot& snapshot, const CameraSpec& camera, Image* image) {
  RenderStats stats;
  try {
    impl_->draw_scene(snapshot, camera, &stats);
    impl_->finish(image);
  } catch (const std::exception& e) {
    // make_current failing mid-run, or allocation failure: report, do not throw in the loop
    ++stats.items_skipped;
    stats.first_problem = std::string("render failed: ") + e.what();
  }
  return stats;
}

const CameraProjection& Renderer::last_projection() const { return impl_->last; }
const RendererOptions& Renderer::options() const { return impl_->options; }
OsMesaContext& Renderer::context() { return impl_->context; }

}  // namespace skein::render
