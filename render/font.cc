// Text: FreeType rasterises glyphs at the exact pixel size asked for (crisp, hinted), packed on
// shelves into one single-channel atlas that the overlay shader samples as coverage; strings are
// laid out (alignment, vertical text) as textured quads of that atlas in an overlay batch.
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "render/draw_internal.h"

namespace skein::render::detail {

std::u32string decode_utf8(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    char32_t cp = 0;
    if (c < 0x80) {
      cp = c;
    } else if ((c & 0xE0) == 0xC0) {
      cp = c & 0x1F;
      extra = 1;
    } else if ((c & 0xF0) == 0xE0) {
      cp = c & 0x0F;
      extra = 2;
    } else if ((c & 0xF8) == 0xF0) {
      cp = c & 0x07;
      extra = 3;
    } else {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    bool ok = true;
    for (int k = 1; k <= extra; ++k) {
      if (i + k >= s.size() || (static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) {
        ok = false;
        break;
      }
      cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(cp);
    i += 1 + extra;
  }
  return out;
}

namespace {
constexpr int kAtlasSize = 1024;
}

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  std::map<std::pair<int, char32_t>, Glyph> glyphs;
  std::map<int, double> ascenders;
  std::vector<std::uint8_t> atlas = std::vector<std::uint8_t>(kAtlasSize * kAtlasSize, 0);
  int shelf_x = 1, shelf_y = 1, shelf_h = 0;
  bool dirty = true;
  int current_size = -1;

  void set_size(int size_px) {
    if (size_px == current_size) return;
    FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(size_px));
    current_size = size_px;
  }

  Glyph rasterise(int size_px, char32_t cp) {
    set_size(size_px);
    FT_UInt index = FT_Get_Char_Index(face, cp);
    if (index == 0) index = FT_Get_Char_Index(face, U'?');
    Glyph g;
    if (FT_Load_Glyph(face, index, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) != 0) return g;
    const FT_GlyphSlot slot = face->glyph;
    const FT_Bitmap& bm = slot->bitmap;
    g.width = static_cast<int>(bm.width);
    g.height = static_cast<int>(bm.rows);
    g.bearing_x = slot->bitmap_left;
    g.bearing_y = slot->bitmap_top;
    g.advance_px = static_cast<double>(slot->advance.x) / 64.0;
    if (g.width == 0 || g.height == 0) return g;
    if (shelf_x + g.width + 1 > kAtlasSize) {
      shelf_x = 1;
      shelf_y += shelf_h + 1;
      shelf_h = 0;
    }
    if (shelf_y + g.height + 1 > kAtlasSize) {
      // Atlas full (hundreds of sizes): draw nothing rather than corrupt other glyphs.
      g.width = g.height = 0;
      return g;
    }
    g.atlas_x = shelf_x;
    g.atlas_y = shelf_y;
    for (int r = 0; r < g.height; ++r) {
      for (int c = 0; c < g.width; ++c) {
        atlas[static_cast<size_t>(g.atlas_y + r) * kAtlasSize +
              static_cast<size_t>(g.atlas_x + c)] = bm.buffer[r * bm.pitch + c];
      }
    }
    shelf_x += g.width + 1;
    shelf_h = std::max(shelf_h, g.height);
    dirty = true;
    return g;
  }
};

Font::Font(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->library) != 0)
    throw std::runtime_error("Font: FreeType could not be initialised");
  if (FT_New_Face(impl_->library, path.c_str(), 0, &impl_->face) != 0) {
    FT_Done_FreeType(impl_->library);
    impl_->library = nullptr;
    throw std::runtime_error(
        "Font: cannot load TrueType font '" + path.string() +
        "' (Debian: apt-get install fonts-dejavu-core, or set RendererOptions::font_path)");
  }
}

Font::~Font() {
  if (impl_->face) FT_Done_Face(impl_->face);
  if (impl_->library) FT_Done_FreeType(impl_->library);
}

const Font::Glyph& Font::glyph(int size_px, char32_t cp) {
  const auto key = std::make_pair(size_px, cp);
  auto it = impl_->glyphs.find(key);
  if (it == impl_->glyphs.end())
    it = impl_->glyphs.emplace(key, impl_->rasterise(size_px, cp)).first;
  return it->second;
}

double Font::ascender_px(int size_px) {
  auto it = impl_->ascenders.find(size_px);
  if (it != impl_->ascenders.end()) return it->second;
  impl_->set_size(size_px);
  const double a = static_cast<double>(impl_->face->size->metrics.ascender) / 64.0;
  impl_->ascenders[size_px] = a;
  return a;
}

double Font::text_width_px(int size_px, std::string_view utf8) {
  double w = 0.0;
  for (char32_t cp : decode_utf8(utf8)) w += std::round(glyph(size_px, cp).advance_px);
  return w;
}

int Font::atlas_size() const { return kAtlasSize; }
const std::vector<std::uint8_t>& Font::atlas() const { return impl_->atlas; }
bool Font::take_dirty() {
  const bool d = impl_->dirty;
  impl_->dirty = false;
  return d;
}

}  // namespace skein::render::detail

namespace skein::render {

using detail::HAlign;
using detail::Px;
using detail::VAlign;

// --- text laid out as glyph quads of the atlas, at whole pixels so that glyphs stay crisp ----
double Renderer::Impl::text_width(std::string_view utf8, double size_px) {
  return font.text_width_px(std::max(1, static_cast<int>(std::lround(size_px))), utf8);
}

void Renderer::Impl::text(detail::Overlay* overlay, double x, double y, std::string_view utf8,
                          double size_px, const Rgba& color, detail::HAlign halign,
                          detail::VAlign valign, bool vertical, double z) {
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
                                      to_screen(gu + g.width, gv + g.height),
                                      to_screen(gu, gv + g.height)};
      const std::array<Eigen::Vector2d, 4> uv{
          Eigen::Vector2d(g.atlas_x / A, g.atlas_y / A),
          Eigen::Vector2d((g.atlas_x + g.width) / A, g.atlas_y / A),
          Eigen::Vector2d((g.atlas_x + g.width) / A, (g.atlas_y + g.height) / A),
          Eigen::Vector2d(g.atlas_x / A, (g.atlas_y + g.height) / A)};
      overlay->textured_quad(corners, uv, color);
    }
    pen += std::round(g.advance_px);
  }
}

}  // namespace skein::render
