// Mesh loading: every shipped asset loads; malformed files fail loudly naming the file; the
// non-convex asset is hulled with the right volume growth.
#include "geometry/mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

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
    auto p = (path_ / name).string();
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
      // the non-convex single bodies: the L, the fused gate and the ring gate (hulled unless
      // decomposed)
      const bool l_shape = f.find("l_shape") != std::string::npos ||
                           f.find("gate_fused") != std::string::npos ||
                           f.find("ring_gate") != std::string::npos;
      // a file of several convex bodies (the gate): as one solid it is their hull, body by body
      // each is convex as authored
      const std::vector<MeshLoadResult> bodies = load_mesh_bodies(f, opt);
      const bool several = bodies.size() > 1;
      EXPECT_EQ(r.hulled, l_shape || several) << f;
      EXPECT_EQ(r.source_was_convex, !(l_shape || several)) << f;
      EXPECT_EQ(r.warnings.empty(), !(l_shape || several)) << f;
      for (const auto& b : bodies) {
        EXPECT_EQ(b.hulled, l_shape) << f;
        EXPECT_EQ(b.warnings.empty(), !l_shape) << f;
      }
      if (several) {
        double sum = 0.0;
        for (const auto& b : bodies) sum += b.source_volume_m3;
        EXPECT_NEAR(sum, mesh_volume(r.source_mesh), 1e-9) << f;
      }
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
    EXPECT_LT(ConvexPolytope::from_mesh(r.mesh).centroid().norm(), 1e-6)
        << e.name << " is not centred";
    EXPECT_NEAR(r.source_volume_m3, e.volume, 1e-6) << e.name;
  }
  // the pillar's diagonal (Case 4)
  const auto P = ConvexPolytope::from_mesh(load_mesh(test::asset("pillar.obj")).mesh);
  EXPECT_NEAR(P.support(Eigen::Vector3d::UnitX()) + P.support(-Eigen::Vector3d::UnitX()), 1.13,
              1e-6);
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
  EXPECT_EQ(P.num_faces(), 7);                            // pentagonal prism
  EXPECT_TRUE(P.contains(Eigen::Vector3d(0.2, 0.2, 0)));  // the filled-in notch
}

void expect_error(const std::string& path, const std::string& fragment) {
  try {
    load_mesh(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const MeshLoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos)
        << "expected '" << fragment << "' in: " << what;
    EXPECT_EQ(e.path(), path);
  }
}

TEST(Mesh, MalformedFilesGiveAClearErrorNamingTheFile) {
  TempDir dir;
  const std::string cube_v =
      "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n";
  const std::string cube_f =
      "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf "
      "2 4 8\nf 2 8 6\n";
  // sanity: the well-formed cube loads
  EXPECT_NO_THROW(load_mesh(dir.write("cube.obj", cube_v + cube_f)));

  expect_error(dir.write("empty.obj", ""), "empty");
  expect_error(dir.path_for_missing(), "no such file");
  expect_error(dir.write("comments.obj", "# nothing here\n"), "");
  expect_error(
      dir.write(
          "nan.obj",
          "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv nan 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n" +
              cube_f),
      "non-finite");
  expect_error(
      dir.write("flat.obj",
                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\nf 1 3 2\nf 1 4 3\n"),
      "coplanar");
  // truncated: the face list stops half-way (OBJ), and a binary STL whose header promises more
  expect_error(dir.write("truncated.obj", cube_v + cube_f.substr(0, cube_f.size() / 2)),
               "not a closed");
  std::string stl(80, ' ');
  const uint32_t n = 12;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(std::string(std::size_t{50} * 3, '\0'));
  expect_error(dir.write("truncated.stl", stl), "");
  // binary garbage
  expect_error(
      dir.write("garbage.ply",
                "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nend_header\n1 2\n"),
      "");
}

// The file from the independent check: an octahedron whose first vertex is NaN. Refused before
// assimp joins vertices, naming the file's vertex 0 (its line 1), whatever the face order.
const char* const kOctahedronVertices[] = {"0 0.1 0", "-1 0 0", "0 1 0",
                                           "0 -1 0",  "0 0 1",  "0 0 -1"};
const int kOctahedronFaces[8][3] = {{1, 3, 5}, {3, 2, 5}, {2, 4, 5}, {4, 1, 5},
                                    {3, 1, 6}, {2, 3, 6}, {4, 2, 6}, {1, 4, 6}};

std::string octahedron_obj(const std::string& first_vertex, std::mt19937_64* shuffle = nullptr) {
  std::string s = "v " + first_vertex + "\n";
  for (int i = 1; i < 6; ++i) s += std::string("v ") + kOctahedronVertices[i] + "\n";
  std::vector<int> order{0, 1, 2, 3, 4, 5, 6, 7};
  if (shuffle) std::shuffle(order.begin(), order.end(), *shuffle);
  for (int f : order) {
    const int r = shuffle ? static_cast<int>((*shuffle)() % 3) : 0;  // rotate the corners too
    s += "f " + std::to_string(kOctahedronFaces[f][r]) + " " +
         std::to_string(kOctahedronFaces[f][(r + 1) % 3]) + " " +
         std::to_string(kOctahedronFaces[f][(r + 2) % 3]) + "\n";
  }
  return s;
}

TEST(Mesh, NonFiniteVertexIsRefusedBeforeJoiningNamingTheFileVertex) {
  TempDir dir;
  EXPECT_NO_THROW(load_mesh(dir.write("octahedron.obj", octahedron_obj("1 0 0"))));
  expect_error(dir.write("octahedron_nan.obj", octahedron_obj("nan 0.1 0")),
               "vertex 0 (line 1: 'v nan 0.1 0') has a non-finite coordinate (nan, 0.1, 0)");
  expect_error(dir.write("octahedron_inf.obj", octahedron_obj("inf 0.1 0")),
               "vertex 0 (line 1: 'v inf 0.1 0') has a non-finite coordinate (inf, 0.1, 0)");
  expect_error(dir.write("octahedron_ninf.obj", octahedron_obj("0 -inf 0")),
               "vertex 0 (line 1: 'v 0 -inf 0') has a non-finite coordinate (0, -inf, 0)");
  expect_error(dir.write("octahedron_big.obj", octahedron_obj("1e999 0.1 0")), "vertex 0 (line 1");
  // the 4th vertex, after a comment line: line 5
  std::string mid = octahedron_obj("1 0 0");
  mid.insert(0, "# comment\n");
  mid.replace(mid.find("v 0 -1 0"), 8, "v 0 -1 NaN");
  expect_error(dir.write("octahedron_mid.obj", mid), "vertex 3 (line 5: 'v 0 -1 NaN')");
  // CRLF line ends: the quoted line has no trailing '\r'
  std::string crlf;
  for (char ch : octahedron_obj("1 0 0"))
    crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  crlf.replace(crlf.find("v 0 0 1"), 7, "v 0 0 inf");
  expect_error(dir.write("octahedron_crlf.obj", crlf),
               "vertex 4 (line 5: 'v 0 0 inf') has a non-finite coordinate (0, 0, inf)");
  // the message does not depend on the face order (it did when read after joining)
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    expect_error(dir.write("octahedron_nan_" + std::to_string(trial) + ".obj",
                           octahedron_obj("nan 0.1 0", &rng)),
                 "vertex 0 (line 1: 'v nan 0.1 0')");
  }
}

std::string octahedron_stl(int bad_vertex, const std::string& bad_text) {
  const char* V[] = {"1 0 0", "-1 0 0", "0 1 0", "0 -1 0", "0 0 1", "0 0 -1"};
  std::string s = "solid octahedron\n";
  for (const auto& f : kOctahedronFaces) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (const int corner : f)
      s += std::string("   vertex ") +
           (corner - 1 == bad_vertex ? bad_text.c_str() : V[corner - 1]) + "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid octahedron\n";
}

std::string octahedron_ply(int bad_vertex, const std::string& bad_text) {
  const char* V[] = {"1 0 0", "-1 0 0", "0 1 0", "0 -1 0", "0 0 1", "0 0 -1"};
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float "
      "z\n"
      "element face 8\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 6; ++i) s += (i == bad_vertex ? bad_text : std::string(V[i])) + "\n";
  for (const auto& f : kOctahedronFaces)
    s += "3 " + std::to_string(f[0] - 1) + " " + std::to_string(f[1] - 1) + " " +
         std::to_string(f[2] - 1) + "\n";
  return s;
}

TEST(Mesh, NonFiniteVertexInStlAndPlyIsRefusedNamingTheVertex) {
  TempDir dir;
  EXPECT_NO_THROW(load_mesh(dir.write("octahedron.stl", octahedron_stl(-1, ""))));
  EXPECT_NO_THROW(load_mesh(dir.write("octahedron.ply", octahedron_ply(-1, ""))));
  // STL: vertex 3 (0, −1, 0) first appears in facet 2 (faces 2 4 5), corner 1 (file order: the 8th
  // 'vertex')
  expect_error(dir.write("octahedron_nan.stl", octahedron_stl(3, "0 nan 0")),
               "vertex 7 (facet 2, corner 1) has a non-finite coordinate (0, nan, 0)");
  expect_error(dir.write("octahedron_inf.stl", octahedron_stl(0, "inf 0 0")),
               "vertex 0 (facet 0, corner 0) has a non-finite coordinate (inf, 0, 0)");
  expect_error(dir.write("octahedron_nan.ply", octahedron_ply(4, "0 0 nan")),
               "vertex 4 has a non-finite coordinate (0, 0, nan)");
  expect_error(dir.write("octahedron_nan0.ply", octahedron_ply(0, "nan 0.1 0")),
               "vertex 0 has a non-finite coordinate (nan, 0.1, 0)");
}

// Volumes as flown: per-axis scale and a rotation, against the transformed mesh itself.
TEST(Mesh, PlacedVolumesAgreeWithTheTransformedMesh) {
  std::mt19937_64 rng(8);
  for (const char* name : {"l_shape.obj", "rock.ply", "box.stl"}) {
    const auto r = load_mesh(test::asset(name));
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d scale(0.5 + trial, 3.0 - 0.4 * trial, 0.25 + 0.7 * trial);
      const Eigen::Matrix3d R = test::random_rotation(rng);
      TriangleMesh m = r.source_mesh;
      for (auto& v : m.vertices_m) v = Eigen::Vector3d(4, -2, 7) + R * scale.cwiseProduct(v);
      const double source = mesh_volume(m);
      const double hull = ConvexPolytope::from_mesh(m).volume();
      const PlacedVolumes pv = placed_volumes(r, scale);
      EXPECT_NEAR(pv.source_volume_m3, source, 1e-9 * source) << name;
      EXPECT_NEAR(pv.hull_volume_m3, hull, 1e-9 * hull) << name;
      EXPECT_NEAR(pv.volume_growth_fraction, (hull - source) / source, 1e-9) << name;
    }
  }
  const auto l = load_mesh(test::asset("l_shape.obj"));
  const PlacedVolumes pv = placed_volumes(l, Eigen::Vector3d(2, 3, 4));
  EXPECT_NEAR(pv.source_volume_m3, 0.75 * 24, 1e-9);
  EXPECT_NEAR(pv.hull_volume_m3, 0.875 * 24, 1e-9);
  EXPECT_NEAR(pv.volume_growth_fraction, 0.875 / 0.75 - 1, 1e-12);
  EXPECT_THROW(placed_volumes(l, Eigen::Vector3d(1, 0, 1)), std::invalid_argument);
  EXPECT_THROW(placed_volumes(l, Eigen::Vector3d(1, NAN, 1)), std::invalid_argument);
}

// assimp stores coordinates as float, and its own decimal parser (fast_atof) is not correctly
// rounded: a loaded coordinate is the file's decimal value within ~1 float ulp, not always the
// nearest float. Measured over the text assets (binary STL stores floats, nothing is lost).
std::vector<Eigen::Vector3d> text_coordinates(const std::string& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> out;
  std::string line;
  const std::string ext = std::filesystem::path(path).extension().string();
  long ply_vertices = -1;
  bool in_body = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tok;
    ls >> tok;
    if (ext == ".ply") {
      if (tok == "element") {
        std::string what;
        long n = 0;
        ls >> what >> n;
        if (what == "vertex") ply_vertices = n;
        continue;
      }
      if (tok == "end_header") {
        in_body = true;
        continue;
      }
      if (!in_body || ply_vertices-- <= 0) continue;
      ls.clear();
      ls.str(line);
    } else if (!((ext == ".obj" && tok == "v") || (ext == ".stl" && tok == "vertex"))) {
      continue;
    }
    std::string c[3];
    ls >> c[0] >> c[1] >> c[2];
    out.emplace_back(std::strtod(c[0].c_str(), nullptr), std::strtod(c[1].c_str(), nullptr),
                     std::strtod(c[2].c_str(), nullptr));
  }
  return out;
}

TEST(Mesh, CoordinatesAreTheFilesRoundedToFloat) {
  double worst_rel = 0.0, worst_rel_extent = 0.0;
  std::string worst_file;
  int files = 0, coordinates = 0, not_nearest = 0;
  for (const auto& f : test::asset_files()) {
    std::ifstream probe(f, std::ios::binary);
    std::string head(5, '\0');
    probe.read(head.data(), 5);
    if (f.size() > 4 && f.substr(f.size() - 4) == ".stl" && head != "solid")
      continue;  // binary STL: floats already
    const auto ref = text_coordinates(f);
    ASSERT_FALSE(ref.empty()) << f;
    MeshLoadOptions opt;
    opt.make_convex = f.find("quadcopter") == std::string::npos;
    const auto r = load_mesh(f, opt);
    const auto [lo, hi] = mesh_bounds(r.source_mesh);
    const double extent = (hi - lo).norm();
    ++files;
    for (const auto& v : r.source_mesh.vertices_m) {
      // the file's vertex this came from: the nearest one
      const Eigen::Vector3d* best = &ref.front();
      for (const auto& d : ref)
        if ((d - v).norm() < (*best - v).norm()) best = &d;
      for (int a = 0; a < 3; ++a) {
        const double d = (*best)(a);
        ++coordinates;
        not_nearest += v(a) != static_cast<double>(static_cast<float>(d));
        EXPECT_EQ(v(a), static_cast<double>(static_cast<float>(v(a)))) << f << ": not a float";
        if (d != 0.0) {
          const double rel = std::abs(v(a) - d) / std::abs(d);
          if (rel > worst_rel) {
            worst_rel = rel;
            worst_file = f;
          }
        }
        worst_rel_extent = std::max(worst_rel_extent, std::abs(v(a) - d) / extent);
      }
    }
  }
  EXPECT_GE(files, 10);
  // two float ulps (2^-23 = 1.2e-7 relative); measured 6.5e-8 (hex_prism.obj, the value 6.1e-17)
  EXPECT_LE(worst_rel, std::ldexp(1.0, -23));
  EXPECT_LE(worst_rel_extent, std::ldexp(1.0, -24));
  std::printf(
      "float rounding over %d text assets (%d coordinates, %d not the nearest float): max relative "
      "%.3g (%s), "
      "max / bounding-box diagonal %.3g\n",
      files, coordinates, not_nearest, worst_rel, worst_file.c_str(), worst_rel_extent);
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
