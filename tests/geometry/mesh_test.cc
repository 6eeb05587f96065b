// Mesh loading: every shipped asset loads; malformed files fail loudly naming the file; the
// non-convex asset is hulled with the right volume growth.
#include "geometry/mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "geometry/polytope.h"
#include "tests/geometry/reference_support.h"

namespace skein::geometry {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("skein_geometry_test_" + std::to_string(::getpid()));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string path_for_missing() const { return (path_ / "missing.obj").string(); }

 private:
  fs::path path_;
};

TEST(Mesh, EveryAssetLoads) {
  const auto files = test::asset_files();
  ASSERT_GE(files.size(), 8u);
  for (const auto& f : files) {
    MeshLoadOptions opt;
    const bool render_only = f.find("quadcopter") != std::string::npos;
    opt.make_convex = !render_only;
    MeshLoadResult r;
    ASSERT_NO_THROW(r = load_mesh(f, opt)) << f;
    EXPECT_GE(r.mesh.vertices_m.size(), 4u) << f;
    EXPECT_GT(r.hull_volume_m3, 0) << f;
    if (!render_only) {
      // convex result, closed, outward
      EXPECT_TRUE(mesh_is_closed_and_oriented(r.mesh)) << f;
      EXPECT_NEAR(mesh_volume(r.mesh), r.hull_volume_m3, 1e-9) << f;
      const bool l_shape = f.find("l_shape") != std::string::npos;
      EXPECT_EQ(r.hulled, l_shape) << f;
      EXPECT_EQ(r.source_was_convex, !l_shape) << f;
      EXPECT_EQ(r.warnings.empty(), !l_shape) << f;
    }
  }
}

TEST(Mesh, AssetDimensionsAreAsDocumented) {
  struct Expect {
    const char* name;
    Eigen::Vector3d size;
    double volume;
  };
  const double s3 = std::sqrt(3.0);
  const Expect ex[] = {
      {"triangle_prism.obj", {s3 / 2, 1.0, 1.0}, s3 / 4},
      {"hex_prism.obj", {1.0, s3 / 2, 1.0}, 3 * s3 / 8},
      {"box.stl", {1, 1, 1}, 1.0},
      {"pillar.obj", {1.13, 1.13, 1.0}, 1.13 * 1.13 / 2},
      {"thin_wall.stl", {0.05, 2.0, 1.0}, 0.1},
  };
  for (const auto& e : ex) {
    const auto r = load_mesh(test::asset(e.name));
    const auto [lo, hi] = mesh_bounds(r.mesh);
    EXPECT_LT(((hi - lo) - e.size).norm(), 1e-6) << e.name;
    EXPECT_LT(ConvexPolytope::from_mesh(r.mesh).centroid().norm(), 1e-6) << e.name << " is not centred";
    EXPECT_NEAR(r.source_volume_m3, e.volume, 1e-6) << e.name;
  }
  // the pillar's diagonal (Case 4)
  const auto P = ConvexPolytope::from_mesh(load_mesh(test::asset("pillar.obj")).mesh);
  EXPECT_NEAR(P.support(Eigen::Vector3d::UnitX()) + P.support(-Eigen::Vector3d::UnitX()), 1.13, 1e-6);
  // the quadcopter: 250 mm class, motor-to-motor diagonal 0.25 m, rotors overhang to ~0.38 m
  MeshLoadOptions opt;
  opt.make_convex = false;
  const auto q = load_mesh(test::asset("quadcopter.obj"), opt);
  const auto [lo, hi] = mesh_bounds(q.mesh);
  EXPECT_NEAR(hi.x() - lo.x(), 2 * (0.125 / std::sqrt(2.0) + 0.0635), 1e-3);
  EXPECT_LT(std::abs(hi.x() + lo.x()), 1e-6);
  EXPECT_FALSE(q.source_was_convex);
  EXPECT_FALSE(q.hulled);
}

TEST(Mesh, NonConvexLShapeIsHulledWithTheRightVolumeGrowth) {
  const auto r = load_mesh(test::asset("l_shape.obj"));
  EXPECT_TRUE(r.hulled);
  EXPECT_FALSE(r.source_was_convex);
  EXPECT_NEAR(r.source_volume_m3, 0.75, 1e-9);
  EXPECT_NEAR(r.hull_volume_m3, 0.875, 1e-9);
  EXPECT_NEAR(r.volume_growth_fraction, 0.875 / 0.75 - 1.0, 1e-9);
  ASSERT_EQ(r.warnings.size(), 1u);
  const std::string& w = r.warnings[0];
  EXPECT_NE(w.find("l_shape.obj"), std::string::npos) << w;
  EXPECT_NE(w.find("not convex"), std::string::npos) << w;
  EXPECT_NE(w.find("convex hull"), std::string::npos) << w;
  EXPECT_NE(w.find("16.6667%"), std::string::npos) << w;
  const auto P = ConvexPolytope::from_mesh(r.mesh);
  EXPECT_EQ(P.num_faces(), 7);  // pentagonal prism
  EXPECT_TRUE(P.contains(Eigen::Vector3d(0.2, 0.2, 0)));  // the filled-in notch
}

void expect_error(const std::string& path, const std::string& fragment) {
  try {
    load_mesh(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const MeshLoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << "expected '" << fragment << "' in: " << what;
    EXPECT_EQ(e.path(), path);
  }
}

TEST(Mesh, MalformedFilesGiveAClearErrorNamingTheFile) {
  TempDir dir;
  const std::string cube_v =
      "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n";
  const std::string cube_f =
      "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
  // sanity: the well-formed cube loads
  EXPECT_NO_THROW(load_mesh(dir.write("cube.obj", cube_v + cube_f)));

  expect_error(dir.write("empty.obj", ""), "empty");
  expect_error(dir.path_for_missing(), "no such file");
  expect_error(dir.write("comments.obj", "# nothing here\n"), "");
  expect_error(dir.write("nan.obj", "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv nan 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n" + cube_f),
               "non-finite");
  expect_error(dir.write("flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\nf 1 3 2\nf 1 4 3\n"),
               "coplanar");
  // truncated: the face list stops half-way (OBJ), and a binary STL whose header promises more
  expect_error(dir.write("truncated.obj", cube_v + cube_f.substr(0, cube_f.size() / 2)), "not a closed");
  std::string stl(80, ' ');
  const uint32_t n = 12;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(std::string(50 * 3, '\0'));
  expect_error(dir.write("truncated.stl", stl), "");
  // binary garbage
  expect_error(dir.write("garbage.ply", "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nend_header\n1 2\n"), "");
}

TEST(Mesh, LimitsAreEnforced) {
  MeshLoadOptions opt;
  opt.max_extent_m = 0.5;
  EXPECT_THROW(load_mesh(test::asset("box.stl"), opt), MeshLoadError);
  opt = {};
  opt.max_vertices = 10;
  EXPECT_THROW(load_mesh(test::asset("rock.ply"), opt), MeshLoadError);
}

TEST(Mesh, TransformedAndVolume) {
  const auto r = load_mesh(test::asset("box.stl"));
  const auto m = transformed(r.mesh, Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3), 2.0);
  EXPECT_NEAR(mesh_volume(m), 8.0, 1e-9);
  const auto [lo, hi] = mesh_bounds(m);
  EXPECT_LT((lo - Eigen::Vector3d(0, 1, 2)).norm(), 1e-6);
  EXPECT_LT((hi - Eigen::Vector3d(2, 3, 4)).norm(), 1e-6);
}

}  // namespace
}  // namespace skein::geometry
