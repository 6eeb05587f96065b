// The GL backend behind Renderer: OpenGL 3.3 core programs (lit meshes, screen-space overlay),
// the offscreen (optionally multisampled) framebuffer of an OSMesa context, one vertex buffer per
// mesh object, the draw calls, and the read-back into an Image. It knows nothing of what a
// scene contains (scene_layout.cc decides that) nor of text layout (font.cc).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/draw_internal.h"

namespace skein::render {
namespace {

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

Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

}  // namespace

using detail::pose_ok;
using detail::Px;
using detail::PxRect;

// --- Impl: GL objects ----------------------------------------------------------------------------
Renderer::Impl::Impl(const RendererOptions& o)
    : options(o),
      context(o.width_px, o.height_px),
      font(o.font_path),
      quadrotor(detail::quadrotor_mesh()) {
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
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(7 * sizeof(float)));
  glBindVertexArray(0);

  glGenTextures(1, &atlas_texture);
  glBindTexture(GL_TEXTURE_2D, atlas_texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, font.atlas_size(), font.atlas_size(), 0, GL_RED,
               GL_UNSIGNED_BYTE, font.atlas().data());
  font.take_dirty();
  if (glGetError() != GL_NO_ERROR)
    throw std::runtime_error("Renderer: OpenGL error while creating GL objects");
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
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0,
                                     GL_DEPTH_COMPONENT24, w, h);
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

void Renderer::Impl::set_camera(const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection,
                                const PxRect& vp, const Eigen::Vector3d& eye, bool ortho_camera) {
  view_projection = projection * view;
  viewport = vp;
  eye_W = eye;
  orthographic = ortho_camera;
  // the viewing direction is the camera's -z axis in world coordinates
  view_dir_W = -view.block<1, 3>(2, 0).transpose().normalized();
  glViewport(static_cast<GLint>(std::lround(vp.x0)),
             static_cast<GLint>(std::lround(frame_height - vp.y1)),
             static_cast<GLsizei>(std::lround(vp.x1 - vp.x0)),
             static_cast<GLsizei>(std::lround(vp.y1 - vp.y0)));
  last.view_projection = view_projection;
  last.width_px = static_cast<int>(std::lround(vp.x1 - vp.x0));
  last.height_px = static_cast<int>(std::lround(vp.y1 - vp.y0));
}

std::optional<Px> Renderer::Impl::project(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Vector4d c = view_projection * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (!(c.w() > 1e-9) || c.z() < -c.w()) return std::nullopt;
  const double w = viewport.x1 - viewport.x0, h = viewport.y1 - viewport.y0;
  return Px(viewport.x0 + (c.x() / c.w() + 1.0) * 0.5 * w,
            viewport.y0 + (1.0 - c.y() / c.w()) * 0.5 * h, c.z() / c.w());
}

std::vector<std::vector<Px>> Renderer::Impl::project_polyline(
    const std::vector<Eigen::Vector3d>& pts) const {
  std::vector<std::vector<Px>> runs(1);
  const double w = viewport.x1 - viewport.x0, h = viewport.y1 - viewport.y0;
  auto to_px = [&](const Eigen::Vector4d& c) {
    return Px(viewport.x0 + (c.x() / c.w() + 1.0) * 0.5 * w,
              viewport.y0 + (1.0 - c.y() / c.w()) * 0.5 * h, c.z() / c.w());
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
        *problem = "triangle " + std::to_string(t) + " index " + std::to_string(idx) +
                   " out of range (" + std::to_string(n) + " vertices)";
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
      data.insert(data.end(), {static_cast<float>(v->x()), static_cast<float>(v->y()),
                               static_cast<float>(v->z()), static_cast<float>(nrm.x()),
                               static_cast<float>(nrm.y()), static_cast<float>(nrm.z())});
    }
    for (int k = 0; k < 3; ++k) {
      int i0 = tri[k], i1 = tri[(k + 1) % 3];
      if (i0 > i1) std::swap(i0, i1);
      const std::uint64_t key =
          (static_cast<std::uint64_t>(i0) << 32) | static_cast<std::uint32_t>(i1);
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
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glBindVertexArray(0);
  g.vertex_count = static_cast<GLsizei>(data.size() / 6);
  return &meshes.emplace(mesh.get(), std::move(g)).first->second;
}

bool Renderer::Impl::draw_mesh(const std::shared_ptr<const geometry::TriangleMesh>& mesh,
                               const Pose& pose, const Rgba& color, std::string* problem) {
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

void Renderer::Impl::mesh_flat(const std::shared_ptr<const geometry::TriangleMesh>& mesh,
                               const Pose& pose, const Rgba& color) {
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

void Renderer::Impl::flush(detail::Overlay* overlay, bool depth_test,
                           const std::optional<PxRect>& clip) {
  if (overlay->empty()) return;
  if (font.take_dirty()) {
    glBindTexture(GL_TEXTURE_2D, atlas_texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, font.atlas_size(), font.atlas_size(), GL_RED,
                    GL_UNSIGNED_BYTE, font.atlas().data());
  }
  glViewport(0, 0, frame_width, frame_height);
  if (clip) {
    glEnable(GL_SCISSOR_TEST);
    const int x0 = static_cast<int>(std::floor(clip->x0)),
              x1 = static_cast<int>(std::ceil(clip->x1));
    const int y0 = static_cast<int>(std::floor(clip->y0)),
              y1 = static_cast<int>(std::ceil(clip->y1));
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
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(overlay->vertices.size() * sizeof(detail::OverlayVertex)),
               overlay->vertices.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(overlay->vertices.size()));
  glBindVertexArray(0);
  glDepthMask(GL_TRUE);
  glDisable(GL_SCISSOR_TEST);
  overlay->vertices.clear();
  // the mesh pass draws into the camera's viewport again
  const int vx = static_cast<int>(std::lround(viewport.x0)),
            vy = static_cast<int>(std::lround(viewport.y0));
  const int vw = static_cast<int>(std::lround(viewport.x1 - viewport.x0));
  const int vh = static_cast<int>(std::lround(viewport.y1 - viewport.y0));
  glViewport(vx, frame_height - vy - vh, vw, vh);
}

void Renderer::Impl::finish(Image* image) {
  GLuint read = fbo;
  if (fbo_samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
    glBlitFramebuffer(0, 0, frame_width, frame_height, 0, 0, frame_width, frame_height,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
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

}  // namespace skein::render
