// Meshes as users have them (issue 24): a large convex mesh goes through Qhull's adjacency (not
// the O(F·V) scan), is checked convex by its edges, placed by its affine image, and refused by
// name when it is too big; every claim is checked against an independent computation (the
// divergence theorem, the ellipsoid's volume, FCL's topology check, brute-force support values).
#include <fcl/geometry/shape/convex.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "tests/mesh_support.h"

namespace skein::geometry {
namespace {

namespace fs = std::filesystem;

std::vector<Eigen::Vector3d> ellipsoid_points(int n) {
  return test::ellipsoid_points(n, Eigen::Vector3d(0.5, 0.45, 0.4), Eigen::Vector3d::Zero());
}

std::string write_binary_stl(const fs::path& file, const TriangleMesh& m, bool alternate_winding) {
  test::write_binary_stl(file, m.vertices_m, m.triangles, alternate_winding);
  return file.string();
}

class LargeMesh : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("skein_large_mesh_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(LargeHull, AdjacencyPathIsAWatertightHullOfThePoints) {
  // 4 000 points: ~8 000 facets, far above the scan threshold
  const std::vector<Eigen::Vector3d> pts = ellipsoid_points(4000);
  const ConvexPolytope P = ConvexPolytope::from_points(pts);
  ASSERT_GT(static_cast<std::size_t>(P.num_faces()), ConvexPolytope::kScanFacets);
  // every input point is inside (to rounding), every face's vertices lie on its plane
  for (const auto& p : pts) EXPECT_LE((P.A() * p - P.b()).maxCoeff(), 1e-12);
  for (int f = 0; f < P.num_faces(); ++f)
    for (int i : P.face_vertices()[static_cast<std::size_t>(f)])
      EXPECT_NEAR(P.A().row(f).dot(P.vertices()[static_cast<std::size_t>(i)]), P.b()(f), 1e-12);
  // the volume by the divergence theorem over the faces' triangles, and the ellipsoid's bound
  EXPECT_NEAR(mesh_volume(P.mesh()), P.volume(), 1e-12);
  const double ellipsoid = 4.0 / 3.0 * M_PI * 0.5 * 0.45 * 0.4;
  EXPECT_LT(P.volume(), ellipsoid);
  EXPECT_GT(P.volume(), 0.995 * ellipsoid);
  EXPECT_TRUE(mesh_is_closed_and_oriented(P.mesh()));
  // FCL's own topology check (what the ground truth builds) accepts it
  auto verts =
      std::make_shared<std::vector<fcl::Vector3d>>(P.vertices().begin(), P.vertices().end());
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& f : P.face_vertices()) {
    faces->push_back(static_cast<int>(f.size()));
    faces->insert(faces->end(), f.begin(), f.end());
  }
  EXPECT_NO_THROW(fcl::Convexd(verts, P.num_faces(), faces, /*throw_if_invalid=*/true));
  // support values against brute force over the input points
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d c = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    double h = -1e300;
    for (const auto& p : pts) h = std::max(h, c.dot(p));
    EXPECT_NEAR(P.support(c), h, 1e-12);
  }
}

TEST(LargeHull, AffineImageIsTheHullOfTheMappedPoints) {
  for (const int n : {60, 2000}) {  // below and above the scan threshold
    const std::vector<Eigen::Vector3d> pts = ellipsoid_points(n);
    const ConvexPolytope P = ConvexPolytope::from_points(pts);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Matrix3d M = R * Eigen::Vector3d(2.0, 0.5, 3.0).asDiagonal();
    const Eigen::Vector3d t(7, -1, 2);
    const ConvexPolytope Q = P.affine_image(M, t);
    std::vector<Eigen::Vector3d> mapped;
    mapped.reserve(pts.size());
    for (const auto& p : pts) mapped.push_back(M * p + t);
    const ConvexPolytope ref = ConvexPolytope::from_points(mapped);
    EXPECT_NEAR(Q.volume(), ref.volume(), 1e-9 * ref.volume()) << n;
    EXPECT_NEAR(Q.volume(), P.volume() * M.determinant(), 1e-9 * ref.volume()) << n;
    EXPECT_LT((Q.centroid() - ref.centroid()).norm(), 1e-9) << n;
    std::mt19937 rng(3);
    std::normal_distribution<double> g;
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d c = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      EXPECT_NEAR(Q.support(c), ref.support(c), 1e-9) << n;
    }
    // rows are unit and supporting
    for (int f = 0; f < Q.num_faces(); ++f) {
      EXPECT_NEAR(Q.A().row(f).norm(), 1.0, 1e-12);
      EXPECT_NEAR(Q.support(Q.A().row(f).transpose()), Q.b()(f), 1e-9);
    }
  }
  const ConvexPolytope P = ConvexPolytope::from_points(ellipsoid_points(60));
  EXPECT_THROW(P.affine_image(Eigen::Vector3d(1, -1, 1).asDiagonal(), Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

TEST_F(LargeMesh, AHundredThousandTriangleSphereLoadsConvexAndIsNotHulled) {
  const ConvexPolytope hull = ConvexPolytope::from_points(ellipsoid_points(50000));
  const TriangleMesh m = hull.mesh();
  ASSERT_GT(m.triangles.size(), 90000u);
  const std::string file = write_binary_stl(dir_ / "sphere.stl", m, false);
  const MeshLoadResult r = load_mesh(file);
  EXPECT_TRUE(r.source_was_convex);
  EXPECT_FALSE(r.hulled);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.mesh.triangles.size(), m.triangles.size());
  ASSERT_TRUE(r.hull);
  EXPECT_NEAR(r.hull_volume_m3, hull.volume(), 1e-6 * hull.volume());
  EXPECT_NEAR(r.source_volume_m3, r.hull_volume_m3, 1e-6 * hull.volume());
}

TEST_F(LargeMesh, TrianglesWoundBothWaysAreReorientedNotRefused) {
  const ConvexPolytope hull = ConvexPolytope::from_points(ellipsoid_points(3000));
  const TriangleMesh m = hull.mesh();
  const MeshLoadResult r = load_mesh(write_binary_stl(dir_ / "mixed.stl", m, true));
  EXPECT_TRUE(r.source_was_convex);
  EXPECT_FALSE(r.hulled);
  EXPECT_TRUE(mesh_is_closed_and_oriented(r.source_mesh));
  EXPECT_NEAR(r.source_volume_m3, hull.volume(), 1e-6 * hull.volume());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("re-oriented"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find(std::to_string(m.triangles.size() / 2)), std::string::npos)
      << r.warnings[0];
}

// Small cracks are closed (issue 24): a missing triangle in a surface also wound both ways, and
// two missing neighbours (a 4-edge hole, filled about its centroid); the repaired surface is the
// solid again (the one-triangle hole gets its triangle back: convex, the hull's volume). An
// opening that is no crack (a band round a sphere: new surface more than 1 % of the old) is
// refused, naming it.
TEST_F(LargeMesh, SmallCracksAreClosedAndAnOpeningIsRefusedNamingIt) {
  const ConvexPolytope hull = ConvexPolytope::from_points(ellipsoid_points(3000));
  const TriangleMesh m = hull.mesh();
  {
    TriangleMesh open = m;
    open.triangles.erase(open.triangles.begin() + 100);
    const MeshLoadResult r = load_mesh(write_binary_stl(dir_ / "crack.stl", open, true));
    EXPECT_TRUE(mesh_is_closed_and_oriented(r.source_mesh));
    EXPECT_TRUE(r.source_was_convex);
    EXPECT_NEAR(r.source_volume_m3, hull.volume(), 1e-6 * hull.volume());
    ASSERT_EQ(r.warnings.size(), 2u);
    EXPECT_NE(r.warnings[0].find("1 crack (open edge loops"), std::string::npos) << r.warnings[0];
    EXPECT_NE(r.warnings[1].find("re-oriented"), std::string::npos) << r.warnings[1];
  }
  {
    // two triangles that share an edge: a 4-edge hole
    TriangleMesh open = m;
    const auto t0 = open.triangles[0];
    std::size_t other = 0;
    for (std::size_t k = 1; k < open.triangles.size() && other == 0; ++k) {
      int shared = 0;
      for (int a : open.triangles[k])
        for (int b : t0) shared += a == b;
      if (shared == 2) other = k;
    }
    ASSERT_GT(other, 0u);
    open.triangles.erase(open.triangles.begin() + static_cast<long>(other));
    open.triangles.erase(open.triangles.begin());
    const MeshLoadResult r = load_mesh(write_binary_stl(dir_ / "crack4.stl", open, false));
    EXPECT_TRUE(mesh_is_closed_and_oriented(r.source_mesh));
    EXPECT_EQ(r.source_mesh.vertices_m.size(), m.vertices_m.size() + 1);  // the fan's centre
    EXPECT_NEAR(r.source_volume_m3, hull.volume(), 1e-3 * hull.volume());
    EXPECT_LE(r.source_volume_m3, hull.volume() * (1 + 1e-9));
  }
  {
    // a UV sphere without its band of quads at the equator: two loops of 48 edges, 3.1 m round
    std::vector<Eigen::Vector3d> v;
    std::vector<std::array<int, 3>> t;
    test::uv_sphere(24, 48, v, t);
    std::vector<std::array<int, 3>> kept;
    for (const auto& tr : t) {
      bool equator = true;
      for (int i : tr) equator = equator && std::abs(v[static_cast<std::size_t>(i)].z()) < 0.07;
      if (!equator) kept.push_back(tr);
    }
    ASSERT_LT(kept.size(), t.size());
    test::write_binary_stl(dir_ / "band.stl", v, kept);
    try {
      load_mesh((dir_ / "band.stl").string());
      ADD_FAILURE() << "a sphere open round its equator was accepted";
    } catch (const MeshLoadError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("band.stl"), std::string::npos) << w;
      EXPECT_NE(w.find("not repaired: 2 openings"), std::string::npos) << w;
      EXPECT_NE(w.find("% of its"), std::string::npos) << w;
    }
  }
}

TEST_F(LargeMesh, BodiesThatTouchComeApart) {
  // a beam resting on two posts, sharing their top corners and edges (edges used by 4 triangles),
  // and a box touching the beam in one corner: four bodies, each a convex box
  auto box = [](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    std::vector<Eigen::Vector3d> c;
    c.reserve(8);
    for (int i = 0; i < 8; ++i)
      c.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    return ConvexPolytope::from_points(c).mesh();
  };
  const std::vector<TriangleMesh> parts = {box({0, 0, 0}, {1, 1, 3}), box({0, 4, 0}, {1, 5, 3}),
                                           box({0, 0, 3}, {1, 5, 4}), box({1, 5, 4}, {2, 6, 5})};
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  for (const auto& p : parts) {
    const int base = static_cast<int>(v.size());
    v.insert(v.end(), p.vertices_m.begin(), p.vertices_m.end());
    for (const auto& tr : p.triangles) t.push_back({base + tr[0], base + tr[1], base + tr[2]});
  }
  const fs::path file = dir_ / "frame.stl";
  test::write_binary_stl(file, v, t);  // STL: the shared corners are welded into one vertex
  const std::vector<MeshLoadResult> bodies = load_mesh_bodies(file.string());
  ASSERT_EQ(bodies.size(), 4u);
  const double volumes[] = {3, 3, 5, 1};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_TRUE(bodies[k].source_was_convex) << k;
    EXPECT_FALSE(bodies[k].hulled) << k;
    EXPECT_NEAR(bodies[k].source_volume_m3, volumes[k], 1e-9) << k;
  }
}

TEST_F(LargeMesh, GltfAndColladaFilesLoadAsAssimpReadsThem) {
  // a unit cube (8 vertices, 12 outward triangles) as glTF 2.0 with an embedded buffer, and as
  // COLLADA: the formats users export from Blender or CAD tools besides OBJ/STL/PLY
  const std::string gltf =
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}], "buffers": [{"byteLength": 168, "uri": "data:application/octet-stream;base64,AAAAvwAAAL8AAAC/AAAAPwAAAL8AAAC/AAAAvwAAAD8AAAC/AAAAPwAAAD8AAAC/AAAAvwAAAL8AAAA/AAAAPwAAAL8AAAA/AAAAvwAAAD8AAAA/AAAAPwAAAD8AAAA/AAACAAMAAAADAAEABAAFAAcABAAHAAYAAAABAAUAAAAFAAQAAgAGAAcAAgAHAAMAAAAEAAYAAAAGAAIAAQADAAcAAQAHAAUA"}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 96}, {"buffer": 0, "byteOffset": 96, "byteLength": 72}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}, {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}]})";
  const std::string dae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>
<library_geometries><geometry id="cube"><mesh>
<source id="p"><float_array id="pa" count="24">-0.5 -0.5 -0.5 0.5 -0.5 -0.5 -0.5 0.5 -0.5 0.5 0.5 -0.5 -0.5 -0.5 0.5 0.5 -0.5 0.5 -0.5 0.5 0.5 0.5 0.5 0.5</float_array>
<technique_common><accessor source="#pa" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 3 0 3 1 4 5 7 4 7 6 0 1 5 0 5 4 2 6 7 2 7 3 0 4 6 0 6 2 1 3 7 1 7 5</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene></COLLADA>
)";
  for (const auto& [name, text] :
       {std::pair<std::string, std::string>{"cube.gltf", gltf}, {"cube.dae", dae}}) {
    const fs::path file = dir_ / name;
    std::ofstream(file, std::ios::binary) << text;
    const MeshLoadResult r = load_mesh(file.string());
    EXPECT_TRUE(r.source_was_convex) << name;
    EXPECT_FALSE(r.hulled) << name;
    EXPECT_TRUE(r.warnings.empty()) << name;
    EXPECT_NEAR(r.source_volume_m3, 1.0, 1e-9) << name;
    EXPECT_EQ(r.hull->num_faces(), 6) << name;
  }
}

TEST_F(LargeMesh, ADentedSphereIsNotConvex) {
  // one vertex pushed 1 % of the radius inwards: its edges turn reflex
  const ConvexPolytope hull = ConvexPolytope::from_points(ellipsoid_points(3000));
  TriangleMesh m = hull.mesh();
  m.vertices_m[17] *= 0.99;
  const MeshLoadResult r = load_mesh(write_binary_stl(dir_ / "dent.stl", m, false));
  EXPECT_FALSE(r.source_was_convex);
  EXPECT_TRUE(r.hulled);
  EXPECT_GT(r.volume_growth_fraction, 0.0);
}

TEST_F(LargeMesh, LimitsAreRefusedByName) {
  const ConvexPolytope hull = ConvexPolytope::from_points(ellipsoid_points(2000));
  const std::string file = write_binary_stl(dir_ / "s.stl", hull.mesh(), false);
  MeshLoadOptions small_file;
  small_file.max_file_bytes = 1000;
  try {
    load_mesh(file, small_file);
    ADD_FAILURE() << "a file above max_file_bytes loaded";
  } catch (const MeshLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("max_file_bytes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("s.stl"), std::string::npos) << e.what();
  }
  MeshLoadOptions few;
  few.max_vertices = 500;
  try {
    load_mesh(file, few);
    ADD_FAILURE() << "a mesh above max_vertices loaded";
  } catch (const MeshLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("max_vertices"), std::string::npos) << e.what();
  }
}

TEST_F(LargeMesh, AStopRequestEndsTheLoadNamingTheFile) {
  const ConvexPolytope hull = ConvexPolytope::from_points(ellipsoid_points(2000));
  const std::string file = write_binary_stl(dir_ / "s.stl", hull.mesh(), false);
  std::atomic<bool> stop{true};
  MeshLoadOptions o;
  o.stop = StopToken{&stop};
  try {
    load_mesh(file, o);
    ADD_FAILURE() << "a stopped load finished";
  } catch (const Interrupted& e) {
    EXPECT_NE(e.stage().find("s.stl"), std::string::npos) << e.stage();
  }
}

}  // namespace
}  // namespace skein::geometry
