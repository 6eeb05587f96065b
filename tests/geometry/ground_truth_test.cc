// The FCL ground truth against exact references, its symmetries, its swept certificate
// (tunnelling through a thin wall) and its bookkeeping.
#include "geometry/ground_truth.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "tests/geometry/ground_truth_support.h"

namespace skein::geometry {
namespace {

using test::compare_random_poses;
using test::load_obstacle;
using test::obstacle_assets;

// 10 000 random poses per asset and shape here; the slow binary runs 100 000.
constexpr int kFastPoses = 10000;

class RandomPoses : public ::testing::TestWithParam<std::string> {};

TEST_P(RandomPoses, SphereAgreesWithExactReference) {
  const auto st = compare_random_poses(GetParam(), false, kFastPoses, 1234);
  EXPECT_EQ(st.collision_mismatches, 0) << st.first_failure;
  EXPECT_EQ(st.fcl_failures, 0);
  EXPECT_LE(st.max_distance_error_m, 1e-6) << st.first_failure;
  EXPECT_LE(st.max_depth_error_m, 1e-6);
  EXPECT_GT(st.separated, kFastPoses / 10);
  EXPECT_GT(st.overlapping, kFastPoses / 20);
  RecordProperty("max_distance_error_m", std::to_string(st.max_distance_error_m));
  RecordProperty("max_depth_error_m", std::to_string(st.max_depth_error_m));
}

TEST_P(RandomPoses, BoxAgreesWithExactReference) {
  const auto st = compare_random_poses(GetParam(), true, kFastPoses, 4321);
  EXPECT_EQ(st.collision_mismatches, 0) << st.first_failure;
  EXPECT_EQ(st.fcl_failures, 0);
  EXPECT_LE(st.max_distance_error_m, 1e-6) << st.first_failure;
  EXPECT_GT(st.separated, kFastPoses / 10);
  EXPECT_GT(st.overlapping, kFastPoses / 20);
  RecordProperty("max_distance_error_m", std::to_string(st.max_distance_error_m));
  RecordProperty("max_depth_error_m", std::to_string(st.max_depth_error_m));
}

INSTANTIATE_TEST_SUITE_P(Assets, RandomPoses, ::testing::ValuesIn(obstacle_assets()),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (auto& c : s) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return s;
                         });

TEST(GroundTruth, AnswerUnchangedWhenObjectsAreSwapped) {
  std::mt19937_64 rng(77);
  const ConvexPolytope body =
      ConvexPolytope::box(Eigen::Vector3d(-0.15, -0.1, -0.05), Eigen::Vector3d(0.15, 0.1, 0.05));
  for (const auto& name : obstacle_assets()) {
    const ConvexPolytope obstacle = load_obstacle(name);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 300; ++i) {
      const auto B = body.transformed(test::random_rotation(rng),
                                      Eigen::Vector3d(u(rng), u(rng), u(rng) * 0.8));
      const double ab = fcl_signed_distance(B, obstacle);
      const double ba = fcl_signed_distance(obstacle, B);
      ASSERT_NEAR(ab, ba, 1e-8) << name;
      const Eigen::Vector3d c(u(rng), u(rng), u(rng) * 0.8);
      // two vehicles: (v, w) and (w, v)
      VehicleShape s1, s2;
      s1.body = body;
      s2.radius_m = 0.2;
      GroundTruth gt({}, {s1, s2});
      const Eigen::Matrix3d R = test::random_rotation(rng);
      const double vw = gt.vehicle_vehicle_clearance(0, c, R, 1, Eigen::Vector3d::Zero(),
                                                     Eigen::Matrix3d::Identity());
      const double wv = gt.vehicle_vehicle_clearance(1, Eigen::Vector3d::Zero(),
                                                     Eigen::Matrix3d::Identity(), 0, c, R);
      ASSERT_NEAR(vw, wv, 1e-8);
    }
  }
}

TEST(GroundTruth, AnswerUnchangedUnderSymmetricRotations) {
  // rotating the obstacle by one of its symmetries (and the query with it) changes nothing
  struct Sym {
    const char* name;
    double angle;
  };
  std::mt19937_64 rng(91);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Sym s : {Sym{"box.stl", M_PI / 2}, Sym{"hex_prism.obj", M_PI / 3},
                      Sym{"triangle_prism.obj", 2 * M_PI / 3}, Sym{"pillar.obj", M_PI / 2},
                      Sym{"thin_wall.stl", M_PI}}) {
    const ConvexPolytope P = load_obstacle(s.name);
    const Eigen::Matrix3d Rs =
        Eigen::AngleAxisd(s.angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const ConvexPolytope Q = P.transformed(Rs, Eigen::Vector3d::Zero());
    VehicleShape sphere;
    sphere.radius_m = 0.15;
    GroundTruth gt({P, Q}, {sphere});
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.8);
      const double a = gt.vehicle_obstacle_clearance(0, p, Eigen::Matrix3d::Identity(), 0);
      const double b = gt.vehicle_obstacle_clearance(0, p, Eigen::Matrix3d::Identity(), 1);
      ASSERT_NEAR(a, b, 1e-8) << s.name << " at " << p.transpose();
      // and the rotated query against the rotated obstacle
      const double c = fcl_signed_distance(Q, Rs * p, 0.15);
      ASSERT_NEAR(a, c, 1e-8) << s.name;
    }
  }
}

TEST(GroundTruth, TouchingOneMillimetreApartAndPenetratingHaveTheRightSign) {
  std::mt19937_64 rng(5);
  for (const auto& name : obstacle_assets()) {
    const ConvexPolytope P = load_obstacle(name);
    VehicleShape sphere;
    sphere.radius_m = 0.1;
    VehicleShape box;
    box.body =
        ConvexPolytope::box(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(0.1, 0.1, 0.1));
    GroundTruth gt({P}, {sphere, box});
    for (int f = 0; f < P.num_faces(); ++f) {
      // a point in the middle of face f, then the shape placed along its normal
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int i : P.face_vertices()[f]) c += P.vertices()[i];
      c /= static_cast<double>(P.face_vertices()[f].size());
      const Eigen::Vector3d n = P.A().row(f).transpose();
      // the box aligned with the face: rotate its +z onto n, so a whole face touches
      const Eigen::Matrix3d R =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
      for (int shape = 0; shape < 2; ++shape) {
        for (const double gap : {0.0, 1e-3, -1e-3}) {
          const Eigen::Vector3d p = c + n * (0.1 + gap);
          const double d = gt.vehicle_obstacle_clearance(shape, p, R, 0);
          if (gap == 0.0) {
            EXPECT_NEAR(d, 0.0, 1e-6) << name << " face " << f << " shape " << shape;
          } else {
            EXPECT_NEAR(d, gap, 1e-6)
                << name << " face " << f << " shape " << shape << " gap " << gap;
          }
        }
      }
    }
    (void)rng;
  }
}

// a fast small body crosses the 5 cm wall within one physics step: both end poses are clear
TEST(GroundTruth, ThinWallTunnellingIsCaughtBetweenSteps) {
  const ConvexPolytope wall = load_obstacle("thin_wall.stl");
  VehicleShape s;
  s.radius_m = 0.02;
  GroundTruth gt({wall}, {s});
  const double dt = 1.0 / 400.0;
  VehiclePoses poses;
  poses.positions_W_m = {Eigen::Vector3d(-0.3, 0.1, 0.0)};
  auto r0 = gt.step(0, 0.0, poses, dt);
  EXPECT_EQ(r0.status, StepStatus::ok);
  EXPECT_TRUE(r0.new_events.empty());
  // 0.6 m in 2.5 ms = 240 m/s
  poses.positions_W_m = {Eigen::Vector3d(0.3, 0.1, 0.0)};
  auto r1 = gt.step(1, dt, poses, dt);
  EXPECT_EQ(r1.status, StepStatus::ok);
  EXPECT_GT(gt.clearance({PairKind::vehicle_obstacle, 0, 0}), 0.2);  // the end pose is clear
  ASSERT_EQ(r1.new_events.size(), 1u);
  const CollisionEvent& e = r1.new_events[0];
  EXPECT_TRUE(e.between_steps);
  EXPECT_EQ(e.physics_step, 1);
  EXPECT_EQ(e.pair, (PairId{PairKind::vehicle_obstacle, 0, 0}));
  EXPECT_GT(e.time_s, 0.0);
  EXPECT_LT(e.time_s, dt);
  EXPECT_GT(e.penetration_depth_m, 0.0);
  EXPECT_LE(e.penetration_depth_m, 0.02 + 0.025 + 1e-9);
  EXPECT_GT(r1.num_subdivided_pairs, 0);
  ASSERT_EQ(gt.events().size(), 1u);
  const auto mins = gt.min_clearances();
  ASSERT_EQ(mins.size(), 1u);
  EXPECT_TRUE(mins[0].exact);
  EXPECT_LT(mins[0].min_clearance_m, 0.0);
  EXPECT_LT(mins[0].min_swept_bound_m, 0.0);
}

TEST(GroundTruth, GrazingPassIsCertifiedWithoutFalseAlarm) {
  // the same fast crossing but 3 mm beside the wall's end: no collision, certified by bisection
  const ConvexPolytope wall = load_obstacle("thin_wall.stl");  // y in [-1, 1]
  VehicleShape s;
  s.radius_m = 0.02;
  GroundTruth gt({wall}, {s});
  const double dt = 1.0 / 400.0;
  VehiclePoses poses;
  poses.positions_W_m = {Eigen::Vector3d(-0.3, 1.023, 0.0)};
  gt.step(0, 0.0, poses, dt);
  poses.positions_W_m = {Eigen::Vector3d(0.3, 1.023, 0.0)};
  const auto r = gt.step(1, dt, poses, dt);
  EXPECT_EQ(r.status, StepStatus::ok);
  EXPECT_TRUE(r.new_events.empty());
  EXPECT_TRUE(gt.events().empty());
  const auto mins = gt.min_clearances();
  EXPECT_GE(mins[0].min_swept_bound_m, 0.0);
  EXPECT_NEAR(mins[0].min_clearance_m, 0.003, 1e-3);  // the bisection sampled near the wall
}

TEST(GroundTruth, CollisionEpisodesAndMinimumClearances) {
  // vehicle 0 flies through the box obstacle at 5 m/s; vehicles 1 and 2 meet head on.
  const ConvexPolytope box = load_obstacle("box.stl");
  VehicleShape s;
  s.radius_m = 0.1;
  GroundTruth gt({box}, {s, s, s});
  const double dt = 1.0 / 400.0, v = 5.0;
  int64_t k = 0;
  for (; k <= 400; ++k) {
    const double t = k * dt;
    VehiclePoses poses;
    // (start 1 mm off the round numbers so no sample lands exactly on a touching pose)
    poses.positions_W_m = {Eigen::Vector3d(-1.001 + v * t, 0, 0),
                           Eigen::Vector3d(-1.001 + v * t, 3, 0),
                           Eigen::Vector3d(1.001 - v * t, 3.0, 0)};
    const auto r = gt.step(k, t, poses, dt);
    ASSERT_EQ(r.status, StepStatus::ok);
  }
  const auto& ev = gt.events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].pair, (PairId{PairKind::vehicle_obstacle, 0, 0}));
  EXPECT_EQ(ev[1].pair, (PairId{PairKind::vehicle_vehicle, 1, 2}));
  // vehicle 0 touches the box face x = -0.5 when its centre is at -0.6: t = 0.0802 s (step 32.08)
  EXPECT_EQ(ev[0].physics_step, 33);  // first step end with negative clearance
  EXPECT_FALSE(ev[0].between_steps);
  EXPECT_NEAR(ev[0].max_penetration_depth_m, 0.599, 1e-6);  // step 80: centre at x = -0.001
  // it leaves at x = 0.6, t = 0.3202 s: steps 33..128 are in contact
  EXPECT_EQ(ev[0].last_physics_step, 128);
  // 1 and 2 touch when 0.2 apart (t = 0.1802 s) and pass through each other
  EXPECT_EQ(ev[1].physics_step, 73);
  EXPECT_NEAR(ev[1].max_penetration_depth_m, 0.198, 1e-6);
  const auto mins = gt.min_clearances();
  ASSERT_EQ(mins.size(), 3u * 1 + 3u);
  EXPECT_NEAR(mins[0].min_clearance_m, -0.599, 1e-6);  // v0 - box
  EXPECT_NEAR(mins[0].time_s, 0.2, 1e-9);
  EXPECT_FALSE(mins[1].exact);  // v1 - box: 3 m away, never narrowphased
  EXPECT_EQ(mins[1].physics_step, -1);
  EXPECT_NEAR(mins[1].min_clearance_m, 0.5, 1e-12);  // the cutoff, as a lower bound
  // the vehicle-vehicle pairs follow, in order (0,1), (0,2), (1,2)
  EXPECT_EQ(mins[3].pair, (PairId{PairKind::vehicle_vehicle, 0, 1}));
  EXPECT_EQ(mins[5].pair, (PairId{PairKind::vehicle_vehicle, 1, 2}));
  EXPECT_NEAR(mins[5].min_clearance_m, -0.198, 1e-6);
}

TEST(GroundTruth, CullingNeverHidesAPairWithinTheCutoff) {
  // many vehicles in a random walk among obstacles: every pair with clearance <= cutoff at a step
  // must have been narrowphased (its min clearance is exact), checked by brute force.
  std::mt19937_64 rng(2024);
  std::vector<ConvexPolytope> obstacles;
  std::uniform_real_distribution<double> u(-4, 4);
  const auto names = obstacle_assets();
  for (int o = 0; o < 12; ++o) {
    obstacles.push_back(load_obstacle(names[o % names.size()])
                            .transformed(test::random_rotation(rng),
                                         Eigen::Vector3d(u(rng), u(rng), u(rng) * 0.3)));
  }
  const int nv = 20;
  std::vector<VehicleShape> vs(nv);
  for (auto& v : vs) v.radius_m = 0.15;
  GroundTruthOptions opt;
  opt.clearance_cutoff_m = 0.3;
  GroundTruth gt(obstacles, vs, opt);
  std::vector<Eigen::Vector3d> p(nv);
  for (auto& x : p) x = Eigen::Vector3d(u(rng), u(rng), u(rng) * 0.3);
  std::normal_distribution<double> step(0.0, 0.02);
  std::vector<double> brute_min(nv * obstacles.size(), 1e9);
  for (int k = 0; k < 200; ++k) {
    for (auto& x : p) x += Eigen::Vector3d(step(rng), step(rng), step(rng));
    VehiclePoses poses;
    poses.positions_W_m = p;
    gt.step(k, k * 0.0025, poses, 0.0025);
    for (int v = 0; v < nv; ++v) {
      for (std::size_t o = 0; o < obstacles.size(); ++o) {
        brute_min[v * obstacles.size() + o] = std::min(brute_min[v * obstacles.size() + o],
                                                       obstacles[o].signed_distance(p[v]) - 0.15);
      }
    }
  }
  const auto mins = gt.min_clearances();
  for (int v = 0; v < nv; ++v) {
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      const auto& m = mins[v * obstacles.size() + o];
      const double b = brute_min[v * obstacles.size() + o];
      if (b <= opt.clearance_cutoff_m) {
        EXPECT_TRUE(m.exact) << v << " " << o;
        EXPECT_LE(m.min_clearance_m, b + 1e-6)
            << v << " " << o;  // sub-step samples can only lower it
      } else {
        EXPECT_LE(m.min_clearance_m, b + 1e-6);
      }
      EXPECT_LE(m.min_swept_bound_m, m.min_clearance_m + 1e-9);
    }
  }
}

TEST(GroundTruth, DeterministicAndRejectsBadInput) {
  auto run = [] {
    std::vector<VehicleShape> vs(5);
    GroundTruth gt({load_obstacle("hex_prism.obj")}, vs);
    std::vector<CollisionEvent> all;
    for (int k = 0; k < 100; ++k) {
      VehiclePoses poses;
      for (int v = 0; v < 5; ++v)
        poses.positions_W_m.emplace_back(-1.0 + 0.02 * k, 0.3 * v - 0.6, 0.0);
      const auto r = gt.step(k, k * 0.01, poses, 0.01);
      all.insert(all.end(), r.new_events.begin(), r.new_events.end());
    }
    return all;
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pair, b[i].pair);
    EXPECT_EQ(a[i].physics_step, b[i].physics_step);
    EXPECT_EQ(a[i].penetration_depth_m, b[i].penetration_depth_m);
    if (i > 0) {
      EXPECT_TRUE(a[i - 1].physics_step < a[i].physics_step ||
                  (a[i - 1].physics_step == a[i].physics_step && a[i - 1].pair < a[i].pair));
    }
  }
  std::vector<VehicleShape> vs(2);
  GroundTruth gt({}, vs);
  VehiclePoses bad;
  bad.positions_W_m = {Eigen::Vector3d::Zero()};
  EXPECT_EQ(gt.step(0, 0, bad, 0.01).status, StepStatus::bad_input);
  bad.positions_W_m = {Eigen::Vector3d::Zero(), Eigen::Vector3d(NAN, 0, 0)};
  EXPECT_EQ(gt.step(0, 0, bad, 0.01).status, StepStatus::bad_input);
  vs[0].radius_m = 0;
  EXPECT_THROW(GroundTruth({}, vs), std::invalid_argument);
  EXPECT_THROW(GroundTruth({}, {}), std::invalid_argument);
}

TEST(GroundTruth, RotatingBodyIsCertifiedWithItsAngularMotion) {
  // a long thin body spinning fast next to a wall: its tip sweeps into the wall between steps
  // while both end poses (tip away from the wall) are clear.
  const ConvexPolytope wall =
      ConvexPolytope::box(Eigen::Vector3d(0.3, -1, -1), Eigen::Vector3d(0.35, 1, 1));
  VehicleShape rod;
  rod.body =
      ConvexPolytope::box(Eigen::Vector3d(-0.5, -0.01, -0.01), Eigen::Vector3d(0.5, 0.01, 0.01));
  GroundTruth gt({wall}, {rod});
  VehiclePoses poses;
  poses.positions_W_m = {Eigen::Vector3d::Zero()};
  poses.orientations_W = {
      Eigen::AngleAxisd(M_PI / 2 - 0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix()};
  gt.step(0, 0.0, poses, 0.01);
  poses.orientations_W = {
      Eigen::AngleAxisd(-M_PI / 2 + 0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix()};
  const auto r = gt.step(1, 0.01, poses, 0.01);
  EXPECT_GT(gt.clearance({PairKind::vehicle_obstacle, 0, 0}), 0.0);
  ASSERT_EQ(r.new_events.size(), 1u);
  EXPECT_TRUE(r.new_events[0].between_steps);
}

}  // namespace
}  // namespace skein::geometry

namespace skein::geometry {
namespace {

TEST(GroundTruth, SpeedBoundWidensTheCertificate) {
  // a vehicle hovering 5 cm from a wall, but declared able to fly at 100 m/s: the straight-line
  // path (zero length) would certify trivially; the speed bound (0.25 m per 2.5 ms step) makes
  // the first-level bound (0.05 + 0.05 - 0.25) / 2 negative, so the step is bisected. Two levels
  // certify it ((0.1 - 0.0625) / 2 > 0); with only one allowed it stays honestly uncertified.
  const ConvexPolytope wall =
      ConvexPolytope::box(Eigen::Vector3d(0, -1, -1), Eigen::Vector3d(0.05, 1, 1));
  VehicleShape s;
  s.radius_m = 0.1;
  for (const int depth : {1, 4}) {
    GroundTruthOptions opt;
    opt.max_speed_mps = {100.0};
    opt.max_subdivision_depth = depth;
    GroundTruth gt({wall}, {s}, opt);
    VehiclePoses poses;
    poses.positions_W_m = {Eigen::Vector3d(-0.15, 0, 0)};
    gt.step(0, 0.0, poses, 0.0025);
    const auto r = gt.step(1, 0.0025, poses, 0.0025);
    EXPECT_TRUE(r.new_events.empty());
    EXPECT_EQ(r.num_subdivided_pairs, 1);
    EXPECT_EQ(r.status, depth == 1 ? StepStatus::uncertified : StepStatus::ok) << depth;
    EXPECT_EQ(r.num_uncertified_pairs, depth == 1 ? 1 : 0);
  }
  GroundTruthOptions bad;
  bad.max_speed_mps = {1.0, 2.0};
  EXPECT_THROW(GroundTruth({wall}, {s}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace skein::geometry

namespace skein::geometry {
namespace {

TEST(GroundTruth, BoxBodyTunnellingThroughTheWallIsCaught) {
  // a 4 cm box body, tumbling, crosses the 5 cm wall in one step; both end poses clear
  const ConvexPolytope wall = test::load_obstacle("thin_wall.stl");
  VehicleShape s;
  s.body =
      ConvexPolytope::box(Eigen::Vector3d(-0.02, -0.02, -0.02), Eigen::Vector3d(0.02, 0.02, 0.02));
  GroundTruth gt({wall}, {s});
  VehiclePoses poses;
  poses.positions_W_m = {Eigen::Vector3d(-0.2, 0.5, 0.1)};
  poses.orientations_W = {Eigen::Matrix3d::Identity()};
  EXPECT_TRUE(gt.step(10, 0.025, poses, 0.0025).new_events.empty());
  poses.positions_W_m = {Eigen::Vector3d(0.2, 0.4, 0.1)};
  poses.orientations_W = {
      Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix()};
  const auto r = gt.step(11, 0.0275, poses, 0.0025);
  ASSERT_EQ(r.new_events.size(), 1u);
  EXPECT_TRUE(r.new_events[0].between_steps);
  EXPECT_EQ(r.new_events[0].physics_step, 11);
  EXPECT_GT(r.new_events[0].time_s, 0.025);
  EXPECT_LT(r.new_events[0].time_s, 0.0275);
}

}  // namespace
}  // namespace skein::geometry
