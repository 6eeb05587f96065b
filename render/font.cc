// Text: FreeType rasterises glyphs at the exact pixel size asked for (crisp, hinted), packed on
// shelves into one single-channel atlas that the overlay shader samples as coverage.
#include <ft2build.h>
#include FT_FREETYPE_H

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
        atlas[static_cast<size_t>(g.atlas_y + r) * kAtlasSize + static_cast<size_t>(g.atlas_x + c)] =
            bm.buffer[r * bm.pitch + c];
      }
    }
    shelf_x += g.width + 1;
    shelf_h = std::max(shelf_h, g.height);
    dirty = true;
    return g;
  }
};

Font::Font(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->library) != 0) throw std::runtime_error("Font: FreeType could not be initialised");
  if (FT_New_Face(impl_->library, path.c_str(), 0, &impl_->face) != 0) {
    FT_Done_FreeType(impl_->library);
    impl_->library = nullptr;
    throw std::runtime_error("Font: cannot load TrueType font '" + path.string() +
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
  if (it == impl_->glyphs.end()) it = impl_->glyphs.emplace(key, impl_->rasterise(size_px, cp)).first;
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
