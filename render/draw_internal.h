// Internal to render/: the GL state behind Renderer, shared by renderer.cc and figure.cc.
// Not part of the public API (other folders must not include it): it pulls in OpenGL.
#pragma once

// libOSMesa exports the GL entry points itself; the prototypes must be declared before gl.h.
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "render/renderer.h"
#include "render/scene.h"

namespace skein::render::detail {

// UTF-8 → code points; malformed bytes become U+FFFD.
std::u32string decode_utf8(std::string_view text);

// A TrueType face rasterised on demand into one single-channel atlas (shelf packing).
class Font {
 public:
  struct Glyph {
    int atlas_x = 0, atlas_y = 0, width = 0, height = 0;  // in the atlas, pixels
    int bearing_x = 0, bearing_y = 0;                     // pen → bitmap top-left (y up)
    double advance_px = 0.0;
  };
  explicit Font(const std::filesystem::path& path);  // throws std::runtime_error
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  const Glyph& glyph(int size_px, char32_t code_point);
  double ascender_px(int size_px);
  double text_width_px(int size_px, std::string_view utf8);
  int atlas_size() const;
  const std::vector<std::uint8_t>& atlas() const;
  bool take_dirty();  // true once after the atlas changed (re-upload it)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One vertex of the screen-space batch: normalised device coordinates (with depth), colour,
// atlas coordinates (u < 0: untextured).
struct OverlayVertex {
  float x, y, z;
  float r, g, b, a;
  float u, v;
};

// A point on screen: pixel column, pixel row from the top, NDC depth.
using Px = Eigen::Vector3d;

// CPU batch of screen-space triangles: wide lines, dashes, discs, text quads.
class Overlay {
 public:
  void reset(int width_px, int height_px);
  bool empty() const { return vertices.empty(); }
  void triangle(const Px& a, const Px& b, const Px& c, const Rgba& color);
  void quad_px(double x0, double y0, double x1, double y1, double z, const Rgba& color);
  void segment(const Px& a, const Px& b, double width_px, const Rgba& color);
  // A polyline in pixels with a dash pattern; round joins for solid lines.
  void polyline(const std::vector<Px>& points, double width_px, const Rgba& color, LineStyle style);
  void disc(const Px& center, double radius_px, const Rgba& color);
  void ring(const Px& center, double radius_px, double width_px, const Rgba& color);
  void marker(const Px& center, double size_px, MarkerShape shape, const Rgba& fill,
              bool outlined, const Rgba& outline);
  void textured_quad(const std::array<Px, 4>& corners, const std::array<Eigen::Vector2d, 4>& uv,
                     const Rgba& color);

  std::vector<OverlayVertex> vertices;
  // antialias edges with a 1 px alpha fringe (for buffers without multisampling)
  bool feather = false;

 private:
  OverlayVertex vertex(const Px& p, const Rgba& c, double u = -1.0, double v = -1.0) const;
  int width_px_ = 1;
  int height_px_ = 1;
};

enum class HAlign : std::uint8_t { left, center, right };
enum class VAlign : std::uint8_t { top, middle, baseline, bottom };

// Pixel rectangle, origin top-left.
struct PxRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

struct MeshGpu {
  std::weak_ptr<const geometry::TriangleMesh> owner;
  GLuint vao = 0, vbo = 0;
  GLsizei vertex_count = 0;
  std::vector<std::array<int, 2>> edges;        // unique undirected edges
  std::vector<std::array<int, 2>> edge_faces;   // adjacent faces (-1: boundary)
  std::vector<Eigen::Vector3d> face_normals_B;  // unit normals, body frame
};

}  // namespace skein::render::detail

namespace skein::render {

struct Renderer::Impl {
  explicit Impl(const RendererOptions& options);
  ~Impl();

  // -- frame ------------------------------------------------------------------------------
  // Binds an offscreen buffer of this size (re-created when the size changes), clears it.
  void begin(int width_px, int height_px, const Rgba& background);
  // World → clip for the rectangle `viewport` of the frame (top-left origin, pixels).
  void set_camera(const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection,
                  const detail::PxRect& viewport, const Eigen::Vector3d& eye_W, bool orthographic);
  std::optional<detail::Px> project(const Eigen::Vector3d& p_W) const;
  // Projects a world polyline, clipping at the near plane and breaking at non-finite points.
  std::vector<std::vector<detail::Px>> project_polyline(const std::vector<Eigen::Vector3d>& points_W) const;
  // Resolves the multisampled buffer and reads it into *image (rows top to bottom).
  void finish(Image* image);

  // -- drawing ----------------------------------------------------------------------------
  // Lit, flat-shaded mesh. Returns false (and sets *problem) if the mesh is unusable.
  bool draw_mesh(const std::shared_ptr<const geometry::TriangleMesh>& mesh, const Pose& pose,
                 const Rgba& color, std::string* problem);
  // Silhouette edges of a mesh as seen by the current camera (and creases: edges between two
  // visible faces whose normals' cosine is below crease_cos), as pixel lines in *overlay, their
  // NDC depth reduced by depth_bias.
  void mesh_outline(const std::shared_ptr<const geometry::TriangleMesh>& mesh, const Pose& pose,
                    double width_px, const Rgba& color, LineStyle style, detail::Overlay* overlay,
                    double crease_cos = 2.0, double depth_bias = 0.0);
  // Flat top-down fill of the mesh's projection (every triangle, unlit).
  void mesh_flat(const std::shared_ptr<const geometry::TriangleMesh>& mesh, const Pose& pose,
                 const Rgba& color);
  void text(detail::Overlay* overlay, double x_px, double y_px, std::string_view utf8, double size_px,
            const Rgba& color, detail::HAlign halign, detail::VAlign valign, bool vertical = false,
            double z = -1.0);
  double text_width(std::string_view utf8, double size_px);
  // Draws the batch (one draw call) and empties it. clip: scissor to that rectangle.
  void flush(detail::Overlay* overlay, bool depth_test, const std::optional<detail::PxRect>& clip = {});

  detail::MeshGpu* mesh_gpu(const std::shared_ptr<const geometry::TriangleMesh>& mesh, std::string* problem);
  void draw_scene(const SceneSnapshot& snapshot, const CameraSpec& camera, RenderStats* stats);

  RendererOptions options;
  OsMesaContext context;
  detail::Font font;
  std::shared_ptr<const geometry::TriangleMesh> quadrotor;

  GLuint mesh_program = 0, overlay_program = 0;
  GLint u_model = -1, u_normal = -1, u_view_projection = -1, u_color = -1, u_light = -1, u_flat = -1;
  GLuint overlay_vao = 0, overlay_vbo = 0, atlas_texture = 0;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0, resolve_fbo = 0, resolve_rb = 0;
  int fbo_width = 0, fbo_height = 0, fbo_samples = 0;
  std::vector<std::uint8_t> readback;
  std::unordered_map<const geometry::TriangleMesh*, detail::MeshGpu> meshes;

  int frame_width = 0, frame_height = 0;
  detail::PxRect viewport;
  Eigen::Matrix4d view_projection = Eigen::Matrix4d::Identity();
  Eigen::Vector3d eye_W = Eigen::Vector3d::Zero();
  bool orthographic = true;
  Eigen::Vector3d view_dir_W = -Eigen::Vector3d::UnitZ();
  CameraProjection last;
};

}  // namespace skein::render
