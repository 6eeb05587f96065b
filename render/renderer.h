// Step two of rendering: draw a SceneSnapshot offscreen with OSMesa (no display, no GPU) into an
// RGB image. The renderer owns its GL context and caches GPU buffers per mesh object, so a run
// builds one Renderer and calls render() once per frame. render() never throws: problems in the
// snapshot (null mesh, NaN pose, ...) are skipped and counted in the returned RenderStats.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "render/scene.h"

namespace skein::render {

struct FigureSpec;  // render/figure.h

// --- images --------------------------------------------------------------------------------
// 8-bit RGB, rows top to bottom (row 0 is the top of the picture), no padding.
struct Image {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;  // size 3 * width_px * height_px

  // Pixel at column x (from the left) and row y (from the top). No bounds check.
  Rgba at(int x, int y) const;
};

// Writes an 8-bit RGB PNG with libpng. Throws std::runtime_error naming the path on failure.
void write_png(const Image& image, const std::filesystem::path& path);
// Reads an 8-bit RGB or RGBA PNG (alpha dropped). Throws std::runtime_error on failure.
Image read_png(const std::filesystem::path& path);

// --- the OSMesa context ----------------------------------------------------------------------
// An OpenGL 3.3 core-profile context rendering into host memory. RAII: destroyed with the object.
// Construction throws std::runtime_error with the reason (OSMesa missing the core profile, size
// beyond the implementation's limit...). Not copyable; one thread at a time.
class OsMesaContext {
 public:
  OsMesaContext(int width_px, int height_px);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  // Makes this context current on the calling thread (cheap if it already is).
  void make_current();
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  // GL_RENDERER / GL_VERSION strings, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile)
  // Mesa 22.3.6".
  std::string renderer_name() const;
  std::string version() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_px_ = 0;
  int height_px_ = 0;
};

// --- cameras ---------------------------------------------------------------------------------
// "top_down": orthographic, looking down -z, x right, y up, equal metres per pixel on both axes:
//             reads like the paper's Figs. 7-11.
// "perspective": 3D view from azimuth/elevation around the framed box (the paper's Fig. 12).
// "chase": perspective from behind and above one vehicle, looking along its heading.
enum class CameraMode : std::uint8_t { top_down, perspective, chase };

// Parses "top_down" | "perspective" | "chase". Throws std::invalid_argument listing the choices.
CameraMode parse_camera_mode(std::string_view name);
std::string_view to_string(CameraMode mode);

struct CameraSpec {
  CameraMode mode = CameraMode::top_down;
  // Framing: this box if set, else the snapshot's framing_m, else scene_bounds(snapshot).
  std::optional<Box3> framing_m;
  double margin_fraction = 0.08;  // grows the framed box by this fraction of its size, each side
  // perspective: the eye looks at the box centre from this direction (azimuth from +x towards +y,
  // elevation above the x-y plane), far enough that the whole box fits in the vertical field of
  // view.
  double azimuth_rad = -1.95;
  double elevation_rad = 0.62;
  double fov_y_rad = 0.75;
  // chase: which vehicle (index into snapshot.vehicles), how far behind and above it.
  int chase_vehicle = 0;
  double chase_distance_m = 9.0;
  double chase_height_m = 5.0;
};

// --- the renderer ------------------------------------------------------------------------------
struct RendererOptions {
  int width_px = 1280;  // even, 16..8192 (the video encoder's constraints; checked at construction)
  int height_px = 720;
  // 1, 2, 4 or 8. 1: no multisampling, lines and markers are antialiased by a 1 px alpha fringe
  // (about 5x faster on llvmpipe at 1280x720, the right choice for video). 4: multisampled
  // buffer, smoother mesh edges (write_figure_png uses 4).
  int msaa_samples = 1;
  Rgba background = {1.0f, 1.0f, 1.0f, 1.0f};
  bool grid = true;             // ground grid (metre gridlines, spacing chosen 1-2-5 to fit)
  double grid_spacing_m = 0.0;  // > 0 forces the spacing; 0 chooses it from the framed extent
  bool tick_labels = true;      // metre values on the gridlines
  bool legend = true;           // vehicle colours and names in the top-right corner
  double text_scale = 1.0;      // multiplies every text size (HUD, labels, ticks)
  // TrueType font used for all text (FreeType). Debian: fonts-dejavu-core.
  std::filesystem::path font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
};

struct RenderStats {
  int meshes_drawn = 0;       // obstacles + vehicles
  int items_skipped = 0;      // null meshes, bad indices, non-finite values (see validate_snapshot)
  std::string first_problem;  // description of the first skipped item, empty if none
};

// World → pixel mapping of the last render (for tests and overlays): column from the left,
// row from the top, both in pixels (may be fractional or off-screen); nullopt behind the camera.
struct CameraProjection {
  Eigen::Matrix4d view_projection = Eigen::Matrix4d::Identity();
  int width_px = 0;
  int height_px = 0;
  std::optional<Eigen::Vector2d> to_pixel(const Eigen::Vector3d& p_W_m) const;
};

class Renderer {
 public:
  // Creates the OSMesa context and loads the font. Throws std::invalid_argument for bad options
  // (naming the field and value) and std::runtime_error if the context or font cannot be created.
  explicit Renderer(const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the snapshot and reads it back into *image (resized as needed). Never throws.
  // The same snapshot and camera give a byte-identical image.
  RenderStats render(const SceneSnapshot& snapshot, const CameraSpec& camera, Image* image);

  // The projection used by the last render() (identity before the first).
  const CameraProjection& last_projection() const;
  const RendererOptions& options() const;
  OsMesaContext& context();

  struct Impl;

 private:
  friend Image render_figure(Renderer& renderer, const FigureSpec& spec);  // draws through impl_
  std::unique_ptr<Impl> impl_;
};

}  // namespace skein::render
