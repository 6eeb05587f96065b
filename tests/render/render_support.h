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

}  // namespace skein::render::testing
