// Convex decomposition of one connected non-convex surface (geometry/decompose.h, issue 24):
// against references the test computes itself — analytic volumes, and point-in-solid by ray
// parity over the input's triangles (Möller–Trumbore, written here), independent of the cutter,
// the hulls and Qhull.
#include "geometry/decompose.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "tests/geometry/reference_support.h"
#include "tests/mesh_support.h"

namespace skein::geometry {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;

// Point in a closed surface by ray parity (tests/mesh_support.h).
bool inside_solid(const TriangleMesh& m, const Vec3& p, std::mt19937_64& rng) {
  return skein::test::inside_by_parity(m.vertices_m, m.triangles, p, rng);
}

bool in_some_piece(const ConvexDecomposition& d, const Vec3& p, double tol) {
  for (const auto& piece : d.pieces)
    if (((piece.hull->A() * p - piece.hull->b()).array() <= tol).all()) return true;
  return false;
}

// Random points in the bounding box (grown by 10 %): every point inside the solid lies in some
// piece, and (exact decompositions) every point in a piece lies in the solid. Points within
// `margin` of a piece's boundary are not asked the second question (the ray test is not exact
// there). Returns the number of points found inside the solid.
int check_containment(const TriangleMesh& solid, const ConvexDecomposition& d, int n, bool exact,
                      uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto [lo, hi] = mesh_bounds(solid);
  const Vec3 c = 0.5 * (lo + hi), h = 0.55 * (hi - lo);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double margin = 1e-9 * (hi - lo).norm();
  int inside = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = c + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(h);
    const bool in = inside_solid(solid, p, rng);
    inside += in;
    if (in) {
      EXPECT_TRUE(in_some_piece(d, p, margin))
          << "a point of the solid in no piece: " << p.transpose();
    } else if (exact) {
      EXPECT_FALSE(in_some_piece(d, p, -margin))
          << "a point of a piece outside the solid: " << p.transpose();
    }
  }
  return inside;
}

TriangleMesh transformed_mesh(const TriangleMesh& m, const Eigen::Matrix3d& R, const Vec3& t) {
  TriangleMesh out = m;
  for (auto& v : out.vertices_m) v = R * v + t;
  return out;
}

// A torus (major R, minor r) of m × k quads, outward, about the z axis (tests/mesh_support.h).
TriangleMesh torus(int m, int k, double R, double r) {
  TriangleMesh t;
  skein::test::torus(m, k, R, r, Vec3::Zero(), 2, t.vertices_m, t.triangles);
  return t;
}

// The mesh as an OBJ file (17 digits: the file holds the doubles, which assimp then rounds to
// float), its folder made; returns the path.
std::string write_obj(const TriangleMesh& t, const fs::path& file) {
  fs::create_directories(file.parent_path());
  std::ofstream f(file);
  f.precision(17);
  for (const auto& v : t.vertices_m) f << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& tr : t.triangles)
    f << "f " << tr[0] + 1 << " " << tr[1] + 1 << " " << tr[2] + 1 << "\n";
  return file.string();
}

// Each triangle split into four, `levels` times (the same solid, more triangles and vertices on
// every edge: collinear points on the cut lines).
TriangleMesh subdivided(TriangleMesh m, int levels) {
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto at = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices_m.push_back(0.5 * (m.vertices_m[a] + m.vertices_m[b]));
      return mid[key] = static_cast<int>(m.vertices_m.size()) - 1;
    };
    std::vector<std::array<int, 3>> out;
    for (const auto& t : m.triangles) {
      const int ab = at(t[0], t[1]), bc = at(t[1], t[2]), ca = at(t[2], t[0]);
      out.push_back({t[0], ab, ca});
      out.push_back({ab, t[1], bc});
      out.push_back({ca, bc, t[2]});
      out.push_back({ab, bc, ca});
    }
    m.triangles = std::move(out);
  }
  return m;
}

void expect_exact(const ConvexDecomposition& d, double volume, std::size_t pieces) {
  EXPECT_TRUE(d.complete);
  EXPECT_EQ(d.pieces.size(), pieces);
  EXPECT_EQ(d.pieces_needed, pieces);
  double sum = 0.0;
  for (const auto& p : d.pieces) {
    EXPECT_TRUE(p.convex);
    EXPECT_TRUE(mesh_is_closed_and_oriented(p.part));
    // the hull is the part (it is convex), and the part's own volume agrees
    EXPECT_NEAR(p.hull_volume_m3, p.part_volume_m3, 1e-9 * volume);
    EXPECT_NEAR(mesh_volume(p.part), p.part_volume_m3, 1e-12 * volume);
    sum += p.hull_volume_m3;
  }
  EXPECT_NEAR(sum, volume, 1e-9 * volume);
  EXPECT_NEAR(d.pieces_volume_m3, volume, 1e-9 * volume);
  EXPECT_NEAR(d.solid_volume_m3, volume, 1e-9 * volume);
}

TEST(Decompose, LShapeIsTwoExactConvexPieces) {
  const auto r = load_mesh(test::asset("l_shape.obj"));
  const ConvexDecomposition d = decompose_convex(r.source_mesh);
  expect_exact(d, 0.75, 2);  // 1 x 1 x 1 minus a 0.5 x 0.5 quadrant
  EXPECT_EQ(d.cuts, 1);
  const int inside = check_containment(r.source_mesh, d, 3000, true, 1);
  EXPECT_GT(inside, 800);  // the solid is ~0.75 / 1.33 of the grown box: the test has teeth
}

TEST(Decompose, FusedGateIsThreeExactPiecesAndKeepsTheOpening) {
  const auto r = load_mesh(test::asset("gate_fused.obj"));
  ASSERT_FALSE(r.source_was_convex);
  EXPECT_TRUE(mesh_is_closed_and_oriented(r.source_mesh));
  const ConvexDecomposition d = decompose_convex(r.source_mesh);
  // two posts 0.5 x 0.5 x 4.5 and a beam 0.5 x 6 x 0.5: 2.25 + 1.5 = 3.75 m³, by one cut (the
  // beam's underside plane frees both posts at once)
  expect_exact(d, 3.75, 3);
  EXPECT_EQ(d.cuts, 1);
  check_containment(r.source_mesh, d, 3000, true, 2);
  // the opening: its centre and the points a vehicle flies through are in no piece
  for (const Vec3& p : {Vec3(0, 0, 2.25), Vec3(0, 2.3, 4.3), Vec3(0, -2.3, 0.2), Vec3(0.4, 0, 4.4)})
    EXPECT_FALSE(in_some_piece(d, p, 0.0)) << p.transpose();
}

TEST(Decompose, RotatedAndFinelyMeshedGateStaysThreeExactPieces) {
  // general cut planes (no axis-aligned projection) and collinear points along every cut line
  const auto r = load_mesh(test::asset("gate_fused.obj"));
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d R = test::random_rotation(rng);
    const TriangleMesh m =
        transformed_mesh(subdivided(r.source_mesh, trial), R, Vec3(1.0, -2.0, 0.5));
    const ConvexDecomposition d = decompose_convex(m);
    expect_exact(d, 3.75, 3);
    check_containment(m, d, 600, true, 10 + trial);
  }
}

TEST(Decompose, StairsAndAUAreExactWithFewPieces) {
  // a staircase of three steps (x-z profile, extruded in y) and a U (a box with a slot)
  auto extrude = [](const std::vector<Eigen::Vector2d>& xz,
                    const std::vector<std::array<int, 3>>& cap) {
    TriangleMesh m;
    const int n = static_cast<int>(xz.size());
    for (double y : {-0.5, 0.5})
      for (const auto& p : xz) m.vertices_m.emplace_back(p.x(), y, p.y());
    // the profile runs counter-clockwise seen from -y (x right, z up): the y = -0.5 face as is
    for (const auto& t : cap) {
      m.triangles.push_back({t[0], t[1], t[2]});
      m.triangles.push_back({t[0] + n, t[2] + n, t[1] + n});
    }
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      m.triangles.push_back({i, j + n, j});
      m.triangles.push_back({i, i + n, j + n});
    }
    if (mesh_volume(m) < 0)
      for (auto& t : m.triangles) std::swap(t[1], t[2]);
    return m;
  };
  // stairs: (0,0) (3,0) (3,1) (2,1) (2,2) (1,2) (1,3) (0,3): volume 6 (y depth 1)
  const TriangleMesh stairs =
      extrude({{0, 0}, {3, 0}, {3, 1}, {2, 1}, {2, 2}, {1, 2}, {1, 3}, {0, 3}},
              {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 7}});
  ASSERT_TRUE(mesh_is_closed_and_oriented(stairs));
  const ConvexDecomposition ds = decompose_convex(stairs);
  expect_exact(ds, 6.0, 3);
  check_containment(stairs, ds, 1500, true, 3);
  // U: (0,0) (3,0) (3,2) (2,2) (2,1) (1,1) (1,2) (0,2): volume 6 - 1 = 5
  const TriangleMesh u =
      extrude({{0, 0}, {3, 0}, {3, 2}, {2, 2}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
              {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {0, 4, 5}, {0, 5, 7}, {5, 6, 7}});
  ASSERT_TRUE(mesh_is_closed_and_oriented(u));
  const ConvexDecomposition du = decompose_convex(u);
  expect_exact(du, 5.0, 3);
  check_containment(u, du, 1500, true, 4);
}

TEST(Decompose, ConvexMeshIsOnePiece) {
  const auto r = load_mesh(test::asset("box.stl"));
  const ConvexDecomposition d = decompose_convex(r.source_mesh);
  expect_exact(d, 1.0, 1);
  EXPECT_EQ(d.cuts, 0);
  // and the loader leaves a convex body alone: no pieces, exactly load_mesh's result
  const auto bodies = load_mesh_pieces(test::asset("box.stl"), {}, true);
  ASSERT_EQ(bodies.size(), 1u);
  EXPECT_EQ(bodies[0].pieces, 0);
  EXPECT_FALSE(bodies[0].load.hulled);
}

TEST(Decompose, TorusHitsThePieceLimitAndIsRefusedNamingFileCountAndLimit) {
  // a tessellated torus is a polyhedron: plane cuts do make it exactly convex, but in more pieces
  // than the default limit (the count grows with the tessellation: 16 x 8 quads fit in 31)
  const TriangleMesh t = torus(24, 12, 0.35, 0.15);
  ASSERT_TRUE(mesh_is_closed_and_oriented(t));
  ConvexDecompositionOptions o;
  o.max_pieces = 32;
  const ConvexDecomposition d = decompose_convex(t, o);
  EXPECT_FALSE(d.complete);
  EXPECT_LE(d.pieces.size(), 32u);
  EXPECT_GE(d.pieces_needed, 31u);  // cutting stops only when a cut would pass 32
  EXPECT_TRUE(d.stopped_because.empty()) << d.stopped_because;
  // incomplete, still conservative: every point of the torus is in some piece (part hulls)
  const int inside = check_containment(t, d, 2000, false, 5);
  EXPECT_GT(inside, 50);
  EXPECT_GE(d.pieces_volume_m3, d.solid_volume_m3 * (1 - 1e-9));
  // with room enough it completes, exactly: the pieces' union is the torus
  o.max_pieces = 512;
  const ConvexDecomposition full = decompose_convex(t, o);
  ASSERT_TRUE(full.complete);
  EXPECT_GT(full.pieces.size(), 32u);
  expect_exact(full, mesh_volume(t), full.pieces.size());
  check_containment(t, full, 2000, true, 6);

  // through the loader: refused, naming the file, the count and the limit
  const fs::path dir =
      fs::temp_directory_path() / ("skein_decompose_test_" + std::to_string(::getpid()));
  const std::string file = write_obj(t, dir / "torus.obj");
  // (a limit far below the need: the file's float-rounded coordinates cut differently from the
  // doubles above, so the exact count is the file's own)
  try {
    load_mesh_pieces(file, {}, true, 4);
    ADD_FAILURE() << "a torus was decomposed within 4 pieces";
  } catch (const MeshLoadError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("torus.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("not convex, and its exact convex decomposition"), std::string::npos) << m;
    EXPECT_NE(m.find("the limit is 4 (max_pieces)"), std::string::npos) << m;
  }
  // without decomposition: its hull, as before
  const auto hulled = load_mesh_pieces(file, {}, false, 32);
  ASSERT_EQ(hulled.size(), 1u);
  EXPECT_TRUE(hulled[0].load.hulled);
  EXPECT_EQ(hulled[0].pieces, 0);
  fs::remove_all(dir);
}

TEST(Decompose, LoaderGivesPiecesAndRefusesBeyondTheLimit) {
  const auto pieces = load_mesh_pieces(test::asset("gate_fused.obj"), {}, true);
  ASSERT_EQ(pieces.size(), 3u);
  double sum = 0.0;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const MeshLoadResult& p = pieces[k].load;
    EXPECT_EQ(pieces[k].piece, static_cast<int>(k) + 1);
    EXPECT_EQ(pieces[k].pieces, 3);
    EXPECT_EQ(pieces[k].body_cuts, 1);
    EXPECT_FALSE(p.hulled);
    EXPECT_TRUE(p.source_was_convex);
    EXPECT_TRUE(p.warnings.empty());
    EXPECT_TRUE(mesh_is_closed_and_oriented(p.mesh));
    EXPECT_NEAR(mesh_volume(p.mesh), p.hull_volume_m3, 1e-9);
    EXPECT_TRUE(faces_close(*p.hull));  // what FCL's Convex will require of it
    sum += p.hull_volume_m3;
  }
  EXPECT_NEAR(sum, 3.75, 1e-9);
  EXPECT_NEAR(pieces[0].body_volume_m3, 3.75, 1e-9);
  EXPECT_NEAR(pieces[0].body_pieces_volume_m3, 3.75, 1e-9);
  // the separate-bodies gate is untouched: three convex bodies, no decomposition
  const auto bodies = load_mesh_pieces(test::asset("gate.obj"), {}, true);
  ASSERT_EQ(bodies.size(), 3u);
  for (const auto& b : bodies) EXPECT_EQ(b.pieces, 0);
  try {
    load_mesh_pieces(test::asset("gate_fused.obj"), {}, true, 2);
    ADD_FAILURE() << "3 pieces accepted with max_pieces 2";
  } catch (const MeshLoadError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("gate_fused.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("needs 3 convex pieces"), std::string::npos) << m;
    EXPECT_NE(m.find("the limit is 2"), std::string::npos) << m;
  }
}

TEST(Decompose, BadInputIsRefused) {
  // open: a box with a missing face
  TriangleMesh open = load_mesh(test::asset("box.stl")).source_mesh;
  open.triangles.pop_back();
  EXPECT_THROW(decompose_convex(open), std::invalid_argument);
  // inside out: encloses negative volume
  TriangleMesh inv = load_mesh(test::asset("l_shape.obj")).source_mesh;
  for (auto& t : inv.triangles) std::swap(t[1], t[2]);
  EXPECT_THROW(decompose_convex(inv), std::invalid_argument);
}

TEST(Decompose, TenThousandFacesTakeSecondsNotMinutes) {
  // the fused gate at 4 levels (7 168 triangles) and 5 (28 672) brackets 10 k faces; the
  // figures go to docs/benchmarks.md "Large meshes" (this only guards against minutes)
  const auto r = load_mesh(test::asset("gate_fused.obj"));
  const TriangleMesh m = subdivided(r.source_mesh, 4);
  const auto t0 = std::chrono::steady_clock::now();
  const ConvexDecomposition d = decompose_convex(m);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_exact(d, 3.75, 3);
  std::printf("decomposition of %zu triangles: %.3f s\n", m.triangles.size(), s);
  EXPECT_LT(s, 60.0);
}

// A ring gate (a torus of 48 x 12 quads, R 1.6 m, r 0.25 m) cannot be cut exactly within 32
// pieces; the approximate decomposition (most concave part first) stays within the limit,
// contains the ring, gives away far less than the hull, and keeps the opening open.
TEST(Decompose, ApproximateRingStaysWithinTheLimitContainsItAndKeepsTheOpening) {
  const TriangleMesh t = torus(48, 12, 1.6, 0.25);
  ASSERT_TRUE(mesh_is_closed_and_oriented(t));
  ConvexDecompositionOptions o;
  o.max_pieces = 32;
  o.most_concave_first = true;
  const ConvexDecomposition d = decompose_convex(t, o);
  EXPECT_FALSE(d.complete);
  EXPECT_LE(d.pieces.size(), 32u);
  EXPECT_GE(d.pieces.size(), 16u);
  const double hull = ConvexPolytope::from_points(t.vertices_m).volume();
  std::printf("  ring: %zu pieces, %d cuts, solid %.4f m3, pieces %.4f m3, hull %.4f m3\n",
              d.pieces.size(), d.cuts, d.solid_volume_m3, d.pieces_volume_m3, hull);
  for (const auto& p : d.pieces) EXPECT_TRUE(faces_close(*p.hull));
  // measured 1.97 m³ against the solid's 1.88 (+4.9 %) and the hull's 5.01 (+167 %)
  EXPECT_LT(d.pieces_volume_m3, 1.15 * d.solid_volume_m3);
  EXPECT_LT(d.pieces_volume_m3, 0.5 * hull);
  // conservative: every point of the ring is in some piece
  const int inside = check_containment(t, d, 4000, false, 7);
  EXPECT_GT(inside, 20);
  // the opening: a disc of radius 1.0 m about the axis is in no piece
  for (int k = 0; k < 36; ++k)
    for (double rho : {0.0, 0.5, 1.0}) {
      const Vec3 p(rho * std::cos(k * M_PI / 18), rho * std::sin(k * M_PI / 18), 0.0);
      EXPECT_FALSE(in_some_piece(d, p, 0.0)) << p.transpose();
    }
  // the order of cutting is deterministic
  const ConvexDecomposition again = decompose_convex(t, o);
  ASSERT_EQ(again.pieces.size(), d.pieces.size());
  for (std::size_t k = 0; k < d.pieces.size(); ++k)
    EXPECT_EQ(again.pieces[k].hull_volume_m3, d.pieces[k].hull_volume_m3);

  // through the loader (the default, hull_if_not_exact): the approximate pieces, marked, with why
  const fs::path dir =
      fs::temp_directory_path() / ("skein_decompose_ring_" + std::to_string(::getpid()));
  const std::string file = write_obj(t, dir / "ring.obj");
  const auto pieces = load_mesh_pieces(file, {}, true, 32, true);
  fs::remove_all(dir);
  ASSERT_GE(pieces.size(), 16u);
  ASSERT_LE(pieces.size(), 32u);
  int approximate = 0;
  for (const auto& q : pieces) {
    EXPECT_FALSE(q.load.hulled);
    EXPECT_EQ(q.pieces, static_cast<int>(pieces.size()));
    EXPECT_NE(q.not_decomposed_because.find("the limit is 32"), std::string::npos)
        << q.not_decomposed_because;
    EXPECT_NEAR(q.body_hull_volume_m3, hull, 1e-6 * hull);
    EXPECT_TRUE(mesh_is_closed_and_oriented(q.load.source_mesh));
    approximate += q.approximate;
  }
  EXPECT_GT(approximate, 0);
}

}  // namespace
}  // namespace skein::geometry
