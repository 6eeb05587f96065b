// Helpers shared by the render tests: colour comparisons and where example images go.
#pragma once

#include <filesystem>

#include "render/renderer.h"

namespace skein::render::testing {

// Hue in degrees [0, 360), saturation and value in [0, 1] (HSV), from an 8-bit pixel.
struct Hsv {
  double h = 0, s = 0, v = 0;
};
Hsv to_hsv(const Rgba& c);
// Hue distance on the circle, degrees.
double hue_distance(double a, double b);

// Folder for images the tests write (for a person to look at): $SKEIN_RENDER_TEST_OUT if set,
// else <tmp>/skein_render_test. Created if missing.
std::filesystem::path output_dir();

// Number of pixels within `tolerance` (per channel, 0..1) of colour c.
int count_near(const Image& image, const Rgba& c, double tolerance);

// The pixels of one obstacle drawn in (a shade of) colour c — saturated, hue within 20 degrees
// of c's — and its interior: those whose whole (2r+1)^2 neighbourhood is obstacle pixels too.
// max_deviation: the largest per-channel difference (0..1) between an interior pixel and the
// interior's most common colour. A line drawn across the inside of the obstacle (a
// triangulation edge) makes it large; a flat fill with only its outline keeps it near 0.
struct InteriorCheck {
  int obstacle_px = 0;
  int interior_px = 0;
  double max_deviation = 0.0;
};
InteriorCheck check_interior(const Image& image, const Rgba& c, int r);

}  // namespace skein::render::testing
