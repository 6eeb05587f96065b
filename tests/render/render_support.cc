#include "tests/render/render_support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <vector>

namespace skein::render::testing {

Hsv to_hsv(const Rgba& c) {
  const double r = c.r, g = c.g, b = c.b;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
  Hsv out;
  out.v = mx;
  out.s = mx > 0 ? d / mx : 0.0;
  if (d <= 1e-12) return out;
  if (mx == r) {
    out.h = 60.0 * std::fmod((g - b) / d + 6.0, 6.0);
  } else if (mx == g) {
    out.h = 60.0 * ((b - r) / d + 2.0);
  } else {
    out.h = 60.0 * ((r - g) / d + 4.0);
  }
  return out;
}

double hue_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

std::filesystem::path output_dir() {
  const char* env = std::getenv("SKEIN_RENDER_TEST_OUT");
  std::filesystem::path dir = env && *env
                                  ? std::filesystem::path(env)
                                  : std::filesystem::temp_directory_path() / "skein_render_test";
  std::filesystem::create_directories(dir);
  return dir;
}

int count_near(const Image& image, const Rgba& c, double tol) {
  int n = 0;
  for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    if (std::abs(image.rgb[i] / 255.0 - c.r) <= tol &&
        std::abs(image.rgb[i + 1] / 255.0 - c.g) <= tol &&
        std::abs(image.rgb[i + 2] / 255.0 - c.b) <= tol) {
      ++n;
    }
  }
  return n;
}

InteriorCheck check_interior(const Image& image, const Rgba& c, int r) {
  const int W = image.width_px, H = image.height_px;
  const double hue = to_hsv(c).h;
  std::vector<std::uint8_t> mask(static_cast<size_t>(W) * H, 0);
  InteriorCheck out;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const Hsv p = to_hsv(image.at(x, y));
      if (p.s > 0.35 && hue_distance(p.h, hue) < 20.0) {
        mask[static_cast<size_t>(y) * W + x] = 1;
        ++out.obstacle_px;
      }
    }
  }
  auto rgb_at = [&](int x, int y) {
    const size_t i = 3 * (static_cast<size_t>(y) * W + x);
    return std::array<int, 3>{image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]};
  };
  std::vector<std::pair<int, int>> interior;
  for (int y = r; y + r < H; ++y) {
    for (int x = r; x + r < W; ++x) {
      bool all = true;
      for (int dy = -r; dy <= r && all; ++dy) {
        for (int dx = -r; dx <= r && all; ++dx)
          all = mask[static_cast<size_t>(y + dy) * W + x + dx] != 0;
      }
      if (all) interior.emplace_back(x, y);
    }
  }
  out.interior_px = static_cast<int>(interior.size());
  if (interior.empty()) return out;
  std::map<std::array<int, 3>, int> histogram;
  for (const auto& [x, y] : interior) ++histogram[rgb_at(x, y)];
  const auto mode =
      std::max_element(histogram.begin(), histogram.end(), [](const auto& a, const auto& b) {
        return a.second < b.second;
      })->first;
  for (const auto& [x, y] : interior) {
    const auto p = rgb_at(x, y);
    for (int k = 0; k < 3; ++k)
      out.max_deviation = std::max(out.max_deviation, std::abs(p[k] - mode[k]) / 255.0);
  }
  return out;
}

}  // namespace skein::render::testing
