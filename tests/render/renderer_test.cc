// A known scene rendered offscreen has the expected pixels where an independent computation
// says they should be: background where nothing is, the obstacle's hue at its projected centre,
// the vehicle's colour at its projected position, in the top-down and the perspective view.
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>

#include "render/example_scene.h"
#include "render/primitives.h"
#include "render/scene.h"
#include "tests/render/render_support.h"

namespace skein::render {
namespace {

using testing::hue_distance;
using testing::to_hsv;

constexpr Rgba kRed{0.85f, 0.16f, 0.13f, 1.0f};
constexpr Rgba kBlue{0.10f, 0.30f, 0.85f, 1.0f};

// A 2 m red cube at the origin (standing on the ground), a blue vehicle at (5, 3, 1) drawn 3x
// larger so it covers several pixels, framing fixed to [-10, 10]^2 without margin.
SceneSnapshot known_scene() {
  SceneSnapshot s;
  MeshInstance cube;
  cube.name = "cube";
  cube.mesh = std::make_shared<const geometry::TriangleMesh>(box_mesh(Eigen::Vector3d(1, 1, 1)));
  cube.pose.p_WB_m = Eigen::Vector3d(0, 0, 1);
  cube.color = kRed;
  s.obstacles.push_back(cube);
  VehicleVisual v;
  v.name = "blue";
  v.color = kBlue;
  v.pose.p_WB_m = Eigen::Vector3d(5, 3, 1);
  v.pose.scale = Eigen::Vector3d::Constant(3.0);
  s.vehicles.push_back(v);
  s.heads_up.visible = false;
  s.label_vehicles = false;
  s.framing_m = Box3{Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 3)};
  return s;
}

RendererOptions plain_options() {
  RendererOptions o;
  o.width_px = 320;
  o.height_px = 240;
  o.grid = false;
  o.legend = false;
  o.background = Rgba{1, 1, 1, 1};
  return o;
}

void expect_hue(const Rgba& got, const Rgba& want, const char* what) {
  const auto g = to_hsv(got), w = to_hsv(want);
  EXPECT_LT(hue_distance(g.h, w.h), 8.0) << what << ": hue " << g.h << " vs " << w.h;
  EXPECT_GT(g.s, 0.6 * w.s) << what << ": saturation " << g.s;
  EXPECT_GT(g.v, 0.35 * w.v) << what << ": value " << g.v << " (too dark)";
  EXPECT_LE(g.v, w.v + 0.02) << what << ": value " << g.v << " (brighter than the colour itself)";
}

void expect_white(const Rgba& c, const char* what) {
  EXPECT_GT(c.r, 0.99f) << what;
  EXPECT_GT(c.g, 0.99f) << what;
  EXPECT_GT(c.b, 0.99f) << what;
}

TEST(Renderer, ContextIsCoreProfileOnLlvmpipe) {
  Renderer r(plain_options());
  EXPECT_NE(r.context().version().find("Core"), std::string::npos) << r.context().version();
  EXPECT_FALSE(r.context().renderer_name().empty());
}

TEST(OsMesaContext, BadSizesFailClearlyAndContextsCoexist) {
  try {
    OsMesaContext c(0, 10);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x10"), std::string::npos) << e.what();
  }
  EXPECT_THROW(OsMesaContext(20000, 10), std::invalid_argument);
  // two contexts in one thread: each is made current when used
  OsMesaContext a(64, 64), b(32, 32);
  a.make_current();
  EXPECT_NE(a.version().find("Core Profile"), std::string::npos) << a.version();
  b.make_current();
  EXPECT_FALSE(b.renderer_name().empty());
}

TEST(Renderer, TopDownPixelsMatchIndependentProjection) {
  Renderer r(plain_options());
  CameraSpec cam;
  cam.mode = CameraMode::top_down;
  cam.margin_fraction = 0.0;
  Image img;
  const RenderStats st = r.render(known_scene(), cam, &img);
  EXPECT_EQ(st.items_skipped, 0) << st.first_problem;
  EXPECT_EQ(st.meshes_drawn, 2);
  ASSERT_EQ(img.width_px, 320);
  ASSERT_EQ(img.height_px, 240);
  write_png(img, testing::output_dir() / "known_top_down.png");

  // independent reference: a 20 m square framed in 240 rows gives 12 px/m, centred, y up
  const double ppm = 240.0 / 20.0;
  auto px = [&](double x, double y) {
    return Eigen::Vector2i(std::lround(160 + x * ppm), std::lround(120 - y * ppm));
  };
  const Eigen::Vector2i cube = px(0, 0), vehicle = px(5, 3), empty = px(-6, -6);
  expect_hue(img.at(cube.x(), cube.y()), kRed, "cube centre");
  // the cube spans +-1 m = +-12 px: inside at 9 px, background at 15 px
  expect_hue(img.at(cube.x() + 9, cube.y() - 9), kRed, "cube corner inside");
  expect_white(img.at(cube.x() + 15, cube.y()), "just outside the cube");
  expect_hue(img.at(vehicle.x(), vehicle.y()), kBlue, "vehicle centre");
  expect_white(img.at(empty.x(), empty.y()), "empty ground");
  expect_white(img.at(2, 2), "corner");

  // the reported projection agrees with the reference
  const auto p = r.last_projection().to_pixel(Eigen::Vector3d(5, 3, 1));
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 160 + 5 * ppm, 0.01);
  EXPECT_NEAR(p->y(), 120 - 3 * ppm, 0.01);
}

TEST(Renderer, TopDownObstacleShowsItsOutlineNotItsTriangulation) {
  // a box (top face: two triangles sharing a diagonal) and a prism whose ear-clipped cap has
  // four triangles, both turned so that no internal edge runs along a pixel row
  SceneSnapshot s;
  MeshInstance box;
  box.mesh = std::make_shared<const geometry::TriangleMesh>(box_mesh(Eigen::Vector3d(2, 1.2, 1)));
  box.pose.R_WB = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.pose.p_WB_m = Eigen::Vector3d(-4, 0, 1);
  box.color = kBlue;
  s.obstacles.push_back(box);
  s.heads_up.visible = false;
  s.framing_m = Box3{Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 3)};
  RendererOptions o = plain_options();
  o.grid = true;  // gridlines are under the obstacle, so they must not show through either
  Renderer r(o);
  CameraSpec cam;
  cam.margin_fraction = 0.0;
  Image img;
  r.render(s, cam, &img);
  write_png(img, testing::output_dir() / "top_down_outline.png");
  const testing::InteriorCheck c = testing::check_interior(img, kBlue, 3);
  // 4 m x 2.4 m at 12 px/m: ~1400 px
  EXPECT_GT(c.obstacle_px, 1100);
  EXPECT_GT(c.interior_px, 600);
  EXPECT_LT(c.max_deviation, 0.02);

  SceneSnapshot p = s;
  p.obstacles[0].mesh = std::make_shared<const geometry::TriangleMesh>(
      prism_mesh({{0, 0}, {4, 0}, {5, 3}, {2, 5}, {-1, 3}, {-1, 1}}, 0.0, 2.0));
  p.obstacles[0].pose = Pose{};
  r.render(p, cam, &img);
  const testing::InteriorCheck q = testing::check_interior(img, kBlue, 3);
  EXPECT_GT(q.interior_px, 1000);
  EXPECT_LT(q.max_deviation, 0.02);
}

TEST(Renderer, TopDownDrawsVehiclesAboveAnExplicitFramingBox) {
  Renderer r(plain_options());
  SceneSnapshot s = known_scene();
  s.vehicles[0].pose.p_WB_m.z() = 40.0;  // the framing box stops at z = 3
  CameraSpec cam;
  cam.margin_fraction = 0.0;
  Image img;
  r.render(s, cam, &img);
  expect_hue(img.at(160 + 60, 120 - 36), kBlue, "vehicle at 40 m");
}

TEST(Renderer, MeshesMadeAfreshEveryFrameAreNeverMistakenForOldOnes) {
  // freed meshes' addresses get reused by new ones: the cache must not draw the old shape
  Renderer r(plain_options());
  CameraSpec cam;
  cam.margin_fraction = 0.0;
  Image img;
  for (int k = 0; k < 30; ++k) {
    SceneSnapshot s = known_scene();
    const double half = k % 2 == 0 ? 1.0 : 4.0;  // 12 px or 48 px half-size
    s.obstacles[0].mesh =
        std::make_shared<const geometry::TriangleMesh>(box_mesh(Eigen::Vector3d(half, half, 1)));
    r.render(s, cam, &img);
    const Rgba at30 = img.at(160 + 30, 120);  // inside the big box only
    if (half > 2.0) {
      expect_hue(at30, kRed, "big box");
    } else {
      expect_white(at30, "small box");
    }
  }
}

TEST(Renderer, PerspectivePixelsMatchProjection) {
  Renderer r(plain_options());
  CameraSpec cam;
  cam.mode = CameraMode::perspective;
  Image img;
  const RenderStats st = r.render(known_scene(), cam, &img);
  EXPECT_EQ(st.items_skipped, 0) << st.first_problem;
  write_png(img, testing::output_dir() / "known_perspective.png");
  const CameraProjection& proj = r.last_projection();

  // framing: every corner of the framed box is in the picture, and the box fills it on one axis
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? 10 : -10, (i & 2) ? 10 : -10, (i & 4) ? 3 : 0);
    const auto p = proj.to_pixel(corner);
    ASSERT_TRUE(p.has_value());
    EXPECT_GE(p->x(), 0.0);
    EXPECT_LE(p->x(), 320.0);
    EXPECT_GE(p->y(), 0.0);
    EXPECT_LE(p->y(), 240.0);
    lo = lo.cwiseMin(*p);
    hi = hi.cwiseMax(*p);
  }
  EXPECT_TRUE(hi.x() - lo.x() > 0.8 * 320 || hi.y() - lo.y() > 0.8 * 240)
      << lo.transpose() << " / " << hi.transpose();
  // a pinhole camera keeps straight lines straight: the midpoint of a segment projects onto
  // the segment between the projected ends
  const auto a = proj.to_pixel(Eigen::Vector3d(-8, -8, 0)),
             b = proj.to_pixel(Eigen::Vector3d(8, 8, 3)),
             m = proj.to_pixel(Eigen::Vector3d(0, 0, 1.5));
  ASSERT_TRUE(a && b && m);
  const Eigen::Vector2d ab = *b - *a, am = *m - *a;
  EXPECT_NEAR(ab.x() * am.y() - ab.y() * am.x(), 0.0, 1e-6 * ab.squaredNorm());
  // the top face centre of the cube (0, 0, 2) is visible from above
  const auto top = proj.to_pixel(Eigen::Vector3d(0, 0, 2));
  ASSERT_TRUE(top.has_value());
  expect_hue(img.at(std::lround(top->x()), std::lround(top->y())), kRed, "cube top (perspective)");
  const auto v = proj.to_pixel(Eigen::Vector3d(5, 3, 1.1));
  ASSERT_TRUE(v.has_value());
  expect_hue(img.at(std::lround(v->x()), std::lround(v->y())), kBlue, "vehicle (perspective)");
  // a ground point far from everything stays background (grid off)
  const auto g = proj.to_pixel(Eigen::Vector3d(-8, 8, 0));
  ASSERT_TRUE(g.has_value());
  expect_white(img.at(std::lround(g->x()), std::lround(g->y())), "empty ground (perspective)");
}

TEST(Renderer, SameSnapshotGivesByteIdenticalImages) {
  Renderer r;  // default 1280x720, everything on
  const ExampleScene scene = example_formation_split(200);
  const SceneSnapshot snap = example_snapshot(scene, 120);
  for (CameraMode mode : {CameraMode::top_down, CameraMode::perspective, CameraMode::chase}) {
    CameraSpec cam;
    cam.mode = mode;
    Image a, b;
    r.render(snap, cam, &a);
    r.render(example_snapshot(scene, 40), cam, &b);  // something else in between
    r.render(snap, cam, &b);
    EXPECT_EQ(a.rgb, b.rgb) << to_string(mode);
    write_png(a, testing::output_dir() / ("example_" + std::string(to_string(mode)) + ".png"));
  }
  // and a second renderer agrees with the first
  Renderer r2;
  Image a, c;
  r.render(snap, CameraSpec{}, &a);
  r2.render(snap, CameraSpec{}, &c);
  EXPECT_EQ(a.rgb, c.rgb);
}

TEST(Renderer, BadItemsAreSkippedAndCountedNotThrown) {
  Renderer r(plain_options());
  SceneSnapshot s = known_scene();
  MeshInstance broken;
  broken.mesh = std::make_shared<const geometry::TriangleMesh>(
      geometry::TriangleMesh{{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}, {{0, 1, 7}}});
  s.obstacles.push_back(broken);
  MeshInstance null_mesh;
  s.obstacles.push_back(null_mesh);
  VehicleVisual nan_vehicle;
  nan_vehicle.pose.p_WB_m = Eigen::Vector3d(std::nan(""), 0, 0);
  s.vehicles.push_back(nan_vehicle);
  s.trails.push_back(Polyline{
      {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d(3, 3, 1)}});
  Image img;
  RenderStats st;
  EXPECT_NO_THROW(st = r.render(s, CameraSpec{}, &img));
  EXPECT_EQ(st.items_skipped, 3);
  EXPECT_NE(st.first_problem.find("obstacles[1]"), std::string::npos) << st.first_problem;
  EXPECT_EQ(st.meshes_drawn, 2);
  const auto problems = validate_snapshot(s);
  ASSERT_GE(problems.size(), 3u);
  EXPECT_NE(problems[0].find("index 7 out of range (2 vertices)"), std::string::npos)
      << problems[0];
}

TEST(Renderer, ChaseOfMissingVehicleFallsBackAndSaysSo) {
  Renderer r(plain_options());
  CameraSpec cam;
  cam.mode = CameraMode::chase;
  cam.chase_vehicle = 4;
  Image img;
  const RenderStats st = r.render(known_scene(), cam, &img);
  EXPECT_NE(st.first_problem.find("chase_vehicle 4"), std::string::npos) << st.first_problem;
  EXPECT_EQ(img.width_px, 320);
}

TEST(Renderer, ChaseViewShowsTheChasedVehicleInItsColour) {
  Renderer r(plain_options());
  SceneSnapshot s = known_scene();
  s.vehicles[0].pose.scale = Eigen::Vector3d::Ones();
  s.vehicles[0].pose.R_WB = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CameraSpec cam;
  cam.mode = CameraMode::chase;
  cam.chase_vehicle = 0;
  Image img;
  const RenderStats st = r.render(s, cam, &img);
  EXPECT_EQ(st.items_skipped, 0) << st.first_problem;
  write_png(img, testing::output_dir() / "known_chase.png");
  const auto p = r.last_projection().to_pixel(s.vehicles[0].pose.p_WB_m);
  ASSERT_TRUE(p.has_value());
  // behind and above, looking along the heading: the vehicle is centred left-right, below the
  // middle
  EXPECT_NEAR(p->x(), 160.0, 1.0);
  EXPECT_GT(p->y(), 120.0);
  EXPECT_LT(p->y(), 240.0);
  expect_hue(img.at(std::lround(p->x()), std::lround(p->y())), kBlue, "chased vehicle");
}

TEST(Renderer, LargeFleetRendersWithABoundedLegend) {
  RendererOptions o = plain_options();
  o.legend = true;
  Renderer r(o);
  SceneSnapshot s;
  for (int i = 0; i < 120; ++i) {
    VehicleVisual v;
    v.name = "uav" + std::to_string(i);
    v.color = vehicle_color(i);
    v.pose.p_WB_m = Eigen::Vector3d(i % 12, i / 12, 1.0);
    s.vehicles.push_back(v);
    s.trails.push_back(Polyline{{Eigen::Vector3d(i % 12, -2, 1), v.pose.p_WB_m}, v.color});
  }
  Image img;
  const RenderStats st = r.render(s, CameraSpec{}, &img);
  EXPECT_EQ(st.items_skipped, 0);
  EXPECT_EQ(st.meshes_drawn, 120);
}

TEST(Camera, ModesParseByNameAndRejectOthers) {
  EXPECT_EQ(parse_camera_mode("top_down"), CameraMode::top_down);
  EXPECT_EQ(parse_camera_mode("perspective"), CameraMode::perspective);
  EXPECT_EQ(parse_camera_mode("chase"), CameraMode::chase);
  for (CameraMode m : {CameraMode::top_down, CameraMode::perspective, CameraMode::chase}) {
    EXPECT_EQ(parse_camera_mode(to_string(m)), m);
  }
  try {
    parse_camera_mode("topdown");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'topdown'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("top_down, perspective, chase"), std::string::npos);
  }
}

TEST(RendererOptions, BadSizesAreRejectedByName) {
  RendererOptions o;
  o.width_px = 641;
  try {
    Renderer r(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("width_px: 641"), std::string::npos) << e.what();
  }
  o.width_px = 640;
  o.msaa_samples = 3;
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
  o.msaa_samples = 4;
  o.font_path = "/nonexistent/font.ttf";
  try {
    Renderer r(o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/font.ttf"), std::string::npos) << e.what();
  }
}

TEST(Scene, BoundsCoverEverythingAndColoursParse) {
  const SceneSnapshot s = known_scene();
  const auto b = scene_bounds(s);
  ASSERT_TRUE(b.has_value());
  EXPECT_NEAR(b->min_m.x(), -1.0, 1e-12);
  EXPECT_NEAR(b->min_m.z(), 0.0, 1e-12);
  EXPECT_NEAR(b->max_m.x(), 5.0 + 0.3 * 3.0, 1e-12);
  EXPECT_FALSE(scene_bounds(SceneSnapshot{}).has_value());
  EXPECT_EQ(parse_color("#ff0000"), (Rgba{1, 0, 0, 1}));
  EXPECT_NEAR(parse_color("#00000080").a, 128.0 / 255.0, 1e-6);
  EXPECT_EQ(parse_color("Blue"), vehicle_color(1));
  EXPECT_THROW(parse_color("#12345"), std::invalid_argument);
  EXPECT_THROW(parse_color("chartreuse"), std::invalid_argument);
  EXPECT_EQ(vehicle_color(0), (Rgba{0, 0, 0, 1}));  // the paper's leader is black
}

TEST(Primitives, PrismOfNonConvexOutlineIsClosedAndOutward) {
  // an L shape: the cap must be ear-clipped, not fanned
  const auto m = prism_mesh({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.0, 1.0);
  EXPECT_EQ(m.vertices_m.size(), 12u);
  EXPECT_EQ(m.triangles.size(), 2u * 4u + 12u);
  // divergence theorem: the signed volume equals the area (3 m^2) times the height
  double vol = 0.0;
  for (const auto& t : m.triangles) {
    vol += m.vertices_m[t[0]].dot(m.vertices_m[t[1]].cross(m.vertices_m[t[2]])) / 6.0;
  }
  EXPECT_NEAR(vol, 3.0, 1e-12);
  EXPECT_THROW(prism_mesh({{0, 0}, {1, 0}}, 0, 1), std::invalid_argument);
  EXPECT_THROW(prism_mesh({{0, 0}, {1, 0}, {0, 1}}, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace skein::render
