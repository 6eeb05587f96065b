#include "tests/render/render_support.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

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
  std::filesystem::path dir = env && *env ? std::filesystem::path(env)
                                          : std::filesystem::temp_directory_path() / "skein_render_test";
  std::filesystem::create_directories(dir);
  return dir;
}

int count_near(const Image& image, const Rgba& c, double tol) {
  int n = 0;
  for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    if (std::abs(image.rgb[i] / 255.0 - c.r) <= tol && std::abs(image.rgb[i + 1] / 255.0 - c.g) <= tol &&
        std::abs(image.rgb[i + 2] / 255.0 - c.b) <= tol) {
      ++n;
    }
  }
  return n;
}

}  // namespace skein::render::testing
