#include "manikin/collision.hpp"
#include "manikin/manikin.hpp"
#include "manikin/scenario_file.hpp"

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <thread>
#include <vector>

using namespace manikin;

namespace {
constexpr double cm = 0.01;
constexpr double deg = pi / 180;

Robot scara() { return make_scara3r(20 * cm, 10 * cm, 20 * cm, 2 * cm, 2 * cm); }

// Distance from point p to segment a-b.
double point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}
}  // namespace

TEST(Collision, BoxAgainstScaraLinks) {
  Scene s;
  s.obstacles.push_back(make_box("block", Vec3(30 * cm, 0, 0), Vec3(4 * cm, 4 * cm, 4 * cm)));
  CollisionModel world(scara(), s);
  CollisionData data(world);
  EXPECT_TRUE(in_collision(world, data, Vec3(0, 0, 0)));          // stretched along x: through the block
  EXPECT_FALSE(in_collision(world, data, Vec3(pi / 2, 0, 0)));    // pointing along y
  EXPECT_TRUE(in_collision(world, data, Vec3(0, 0, pi / 2)));     // link 3 turned up from x = 30 cm: inside
}

TEST(Collision, DistanceToSphereMatchesGeometry) {
  // 3-DOF arm with capsule links; a sphere obstacle; compare with point-segment distances.
  const double r_link = 2 * cm, r_sph = 5 * cm;
  const Robot arm = make_arm3dof(40 * cm, 30 * cm, r_link);
  Scene s;
  const Vec3 c(30 * cm, 40 * cm, 10 * cm);
  s.obstacles.push_back(make_sphere("ball", c, r_sph));
  CollisionModel world(arm, s);
  CollisionData data(world);
  KinematicData kin(arm.model);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  int compared = 0;
  for (int t = 0; t < 200; ++t) {
    const Vec3 q(u(rng), u(rng), u(rng));
    forward_kinematics(arm.model, kin, q);
    const double d_upper = point_segment(c, kin.frames[1].p, kin.frames[2].p);
    const double d_fore = point_segment(c, kin.frames[2].p, kin.frames[3].p);
    const double expect = std::min(d_upper, d_fore) - r_link - r_sph;
    const double got = min_distance(world, data, q);
    if (expect > 1e-3) {
      EXPECT_NEAR(got, expect, 1e-4) << "posture " << t;
      EXPECT_FALSE(in_collision(world, data, q));
      ++compared;
    } else if (expect < -1e-3) {
      EXPECT_EQ(got, 0.0);
      EXPECT_TRUE(in_collision(world, data, q));
    }
  }
  EXPECT_GT(compared, 50);
}

TEST(Collision, MotionThroughThinWallIsCaught) {
  // A 1 cm wall between two free postures: the straight motion sweeps the arm through it.
  Scene s;
  s.obstacles.push_back(make_box("wall", Vec3(35 * cm, 0, 0), Vec3(1 * cm, 20 * cm, 5 * cm),
                                 Eigen::AngleAxisd(0.0, Vec3::UnitZ()).toRotationMatrix()));
  CollisionOptions opt;
  opt.resolution = 0.5 * cm;
  CollisionModel world(scara(), s, opt);
  CollisionData data(world);
  const Vec3 q0(-60 * deg, 0, 0), q1(60 * deg, 0, 0);
  ASSERT_FALSE(in_collision(world, data, q0));
  ASSERT_FALSE(in_collision(world, data, q1));
  EXPECT_FALSE(motion_is_free(world, data, q0, q1));
  EXPECT_FALSE(path_is_free(world, data, {q0, q1}));
  // Far from the wall, one motion is free.
  EXPECT_TRUE(motion_is_free(world, data, Vec3(100 * deg, 0, 0), Vec3(160 * deg, 0, 0)));
}

TEST(Collision, ConservativeMotionAgreesWithDenseCheck) {
  // Random scenes and motions: whenever motion_is_free says free, the dense re-check at the
  // same resolution (on a collision world of its own) finds no contact either: every posture it
  // samples was checked or proven free by the clearances.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  int free_count = 0, blocked = 0;
  for (int scene = 0; scene < 20; ++scene) {
    Scene s;
    for (int k = 0; k < 3; ++k) {
      const Vec3 c((u(rng) * 80 - 40) * cm, (u(rng) * 80 - 40) * cm, 0);
      s.obstacles.push_back(make_box("b" + std::to_string(k), c, Vec3(2 + 6 * u(rng), 2 + 6 * u(rng), 4) * cm,
                                     Eigen::AngleAxisd(u(rng) * pi, Vec3::UnitZ()).toRotationMatrix()));
      const Vec3 t((u(rng) * 80 - 40) * cm, (u(rng) * 80 - 40) * cm, 0);
      s.obstacles.push_back(make_triangle_prism("t" + std::to_string(k), t, t + Vec3(6 * cm, 1 * cm, 0),
                                                t + Vec3(2 * cm, 5 * cm, 0), 4 * cm));
    }
    CollisionOptions coarse;
    coarse.resolution = 0.4 * cm;
    CollisionModel world(scara(), s, coarse), check(scara(), s, coarse);
    CollisionData data(world), cdata(check);
    for (int m = 0; m < 50; ++m) {
      const Vec3 q0((u(rng) * 2 - 1) * pi, (u(rng) * 2 - 1) * 2.5, (u(rng) * 2 - 1) * 2.5);
      const Vec3 q1 = q0 + Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
      if (in_collision(world, data, q0)) continue;
      if (motion_is_free(world, data, q0, q1)) {
        ++free_count;
        EXPECT_TRUE(path_is_free(check, cdata, {q0, q1})) << "scene " << scene << " motion " << m;
      } else {
        ++blocked;
      }
    }
  }
  EXPECT_GT(free_count, 100);
  EXPECT_GT(blocked, 20);
}

TEST(Collision, SweepBoundCoversEveryPoint) {
  // No point of a link moves further than resolution * intervals along a motion's sub-interval.
  const Robot arm = make_arm3dof(40 * cm, 30 * cm, 2 * cm);
  CollisionOptions opt;
  opt.resolution = 1 * cm;
  CollisionModel world(arm, Scene{}, opt);
  KinematicData a(arm.model), b(arm.model);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 100; ++t) {
    const Vec3 q0(u(rng), u(rng), u(rng)), q1 = q0 + 0.5 * Vec3(u(rng), u(rng), u(rng));
    const int n = motion_intervals(world, q0, q1);
    for (int k = 0; k < n; ++k) {
      forward_kinematics(arm.model, a, q0 + (q1 - q0) * (double(k) / n));
      forward_kinematics(arm.model, b, q0 + (q1 - q0) * (double(k + 1) / n));
      // The hand tip (forearm end plus radius along the axis) is the farthest point.
      const Vec3 tip_a = a.frames[3].apply(Vec3(2 * cm, 0, 0)), tip_b = b.frames[3].apply(Vec3(2 * cm, 0, 0));
      EXPECT_LE((tip_a - tip_b).norm(), opt.resolution * 1.0001);
    }
  }
}

TEST(Collision, SelfCollisionOfNonAdjacentLinks) {
  // Folded SCARA: link 3 crosses link 1 (they do not share a joint).
  Robot r = scara();
  CollisionOptions opt;
  opt.self_collision = true;
  CollisionModel world(r, Scene{}, opt);
  CollisionData data(world);
  const Vec3 folded(0, 150 * deg, 150 * deg);
  EXPECT_TRUE(in_collision(world, data, folded));
  EXPECT_FALSE(in_collision(world, data, Vec3(0, 30 * deg, 30 * deg)));
  CollisionModel no_self(r, Scene{});
  CollisionData d2(no_self);
  EXPECT_FALSE(in_collision(no_self, d2, folded));
}

TEST(Collision, MeshObstacleUsesBvh) {
  // A non-convex mesh (two separate triangles far apart, as one mesh): the arm passes between.
  std::vector<Vec3> v = {{30 * cm, 10 * cm, -5 * cm}, {30 * cm, 30 * cm, -5 * cm}, {30 * cm, 20 * cm, 5 * cm},
                         {30 * cm, -10 * cm, -5 * cm}, {30 * cm, -30 * cm, -5 * cm}, {30 * cm, -20 * cm, 5 * cm}};
  Scene s;
  s.obstacles.push_back(make_mesh("two_plates", v, {{0, 1, 2}, {3, 4, 5}}));
  CollisionModel world(scara(), s);
  CollisionData data(world);
  EXPECT_FALSE(in_collision(world, data, Vec3(0, 0, 0)));            // through the gap at y = 0
  EXPECT_TRUE(in_collision(world, data, Vec3(30 * deg, 0, 0)));  // crosses x = 30 cm at y = 17 cm: a plate
}

namespace {
// Exact 2D distances for the planar check below.
using V2 = Eigen::Vector2d;
double seg_point(const V2& p, const V2& a, const V2& b) {
  const V2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}
double cross2(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }
bool segments_cross(const V2& a, const V2& b, const V2& c, const V2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a), d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}
bool inside(const V2& p, const std::vector<V2>& poly) {  // convex, either winding
  int sign = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const double c = cross2(poly[(i + 1) % poly.size()] - poly[i], p - poly[i]);
    const int s = c > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    else if (s != sign) return false;
  }
  return true;
}
// Distance between two convex polygons (0 when they overlap).
double polygon_distance(const std::vector<V2>& P, const std::vector<V2>& Q) {
  if (inside(P[0], Q) || inside(Q[0], P)) return 0.0;
  double best = 1e9;
  for (size_t i = 0; i < P.size(); ++i)
    for (size_t j = 0; j < Q.size(); ++j) {
      const V2 &a = P[i], &b = P[(i + 1) % P.size()], &c = Q[j], &d = Q[(j + 1) % Q.size()];
      if (segments_cross(a, b, c, d)) return 0.0;
      best = std::min({best, seg_point(a, c, d), seg_point(b, c, d), seg_point(c, a, b), seg_point(d, a, b)});
    }
  return best;
}
}  // namespace

TEST(Collision, PlanarDistancesAreExact) {
  // A SCARA (box links) against a triangle prism and a turned box, all centred on the arm's
  // plane: the 3D distance equals the 2D distance between the link rectangles and the
  // polygons. Conservative advancement needs it never to be too large.
  const Robot r = scara();
  Scene s;
  const Vec3 t0(30 * cm, 12 * cm, 0), t1(42 * cm, 10 * cm, 0), t2(35 * cm, 22 * cm, 0);
  s.obstacles.push_back(make_triangle_prism("tri", t0, t1, t2, 4 * cm));
  const Mat3 rot = Eigen::AngleAxisd(0.6, Vec3::UnitZ()).toRotationMatrix();
  s.obstacles.push_back(make_box("box", Vec3(-20 * cm, 25 * cm, 0), Vec3(8 * cm, 4 * cm, 4 * cm), rot));
  CollisionModel world(r, s);
  CollisionData data(world);
  KinematicData kin(r.model);
  std::vector<V2> tri = {t0.head<2>(), t1.head<2>(), t2.head<2>()}, box;
  for (const V2& c : {V2(-4, -2), V2(4, -2), V2(4, 2), V2(-4, 2)})
    box.push_back((rot * Vec3(c.x() * cm, c.y() * cm, 0)).head<2>() + V2(-20 * cm, 25 * cm));
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  int near = 0;
  for (int t = 0; t < 3000; ++t) {
    const Vec3 q(u(rng) * pi, u(rng) * 2.5, u(rng) * 2.5);
    forward_kinematics(r.model, kin, q);
    double expect = 1e9;
    for (const LinkShape& l : r.links) {
      std::vector<V2> rect;
      for (const V2& c : {V2(0, -1), V2(1, -1), V2(1, 1), V2(0, 1)})
        rect.push_back(kin.frames[l.frame].apply(Vec3(c.x() * l.size.x(), c.y() * 0.5 * l.size.y(), 0)).head<2>());
      expect = std::min({expect, polygon_distance(rect, tri), polygon_distance(rect, box)});
    }
    const double got = min_distance(world, data, q);
    if (expect > 0 && expect < 1 * cm) ++near;
    EXPECT_NEAR(got, expect, 2e-5) << "posture " << t;
  }
  EXPECT_GT(near, 30);  // plenty of postures close to contact, where solvers go wrong
}

// ---- The manikin against a triangle mesh: the shortcuts of the collision world against plain FCL

namespace {

// In front of the P5 woman: a meshed desk top (about 2 500 triangles) and a meshed leg at the
// height of her hands and thighs, a box and a triangle prism beside her (the other obstacle
// kinds keep their paths).
Scene manikin_scene() {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  append_box_surface(v, t, Vec3(0.50, 0.0, 0.80), Vec3(0.60, 1.0, 0.03), 0.03);
  append_box_surface(v, t, Vec3(0.25, -0.25, 0.40), Vec3(0.05, 0.05, 0.78), 0.03);
  Scene s;
  s.obstacles.push_back(make_mesh("desk", std::move(v), std::move(t)));
  s.obstacles.push_back(make_box("cabinet", Vec3(0.05, 0.45, 0.6), Vec3(0.3, 0.2, 0.4)));
  s.obstacles.push_back(make_triangle_prism("panel", Vec3(0.1, -0.45, 0.9), Vec3(0.4, -0.45, 0.9),
                                            Vec3(0.2, -0.45, 1.3), 0.02));
  return s;
}

// Every link against every obstacle (and every non-adjacent pair of links), fcl::collide with
// no culling of any kind: the plain check.
struct PlainFcl {
  // distance_obstacles: the same, but convex meshes as triangle BVHs (FCL's distance to an
  // fcl::Convex is not exact near contact: the collision world measures these on a BVH).
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles, distance_obstacles, links;
  std::vector<Frame> offsets;
  std::vector<int> frames;
  std::vector<std::pair<int, int>> self_pairs;
  bool self;
  KinematicData kin;

  explicit PlainFcl(const CollisionModel& m) : self(m.options().self_collision), kin(m.kinematics()) {
    auto bvh_of = [](const Obstacle& o) {
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tris;
      for (const auto& x : o.triangles) tris.emplace_back(x[0], x[1], x[2]);
      bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(o.vertices.size()));
      bvh->addSubModel(o.vertices, tris);
      bvh->endModel();
      return bvh;
    };
    for (const Obstacle& o : m.scene().obstacles) {
      std::shared_ptr<fcl::CollisionGeometryd> g, gd;
      if (o.kind == Obstacle::Kind::box) {
        g = std::make_shared<fcl::Boxd>(o.size);
      } else if (o.kind == Obstacle::Kind::sphere) {
        g = std::make_shared<fcl::Sphered>(o.radius);
      } else if (o.convex) {
        auto verts = std::make_shared<std::vector<fcl::Vector3d>>(o.vertices.begin(), o.vertices.end());
        auto faces = std::make_shared<std::vector<int>>();
        for (const auto& x : o.triangles) faces->insert(faces->end(), {3, x[0], x[1], x[2]});
        g = std::make_shared<fcl::Convexd>(verts, static_cast<int>(o.triangles.size()), faces);
        gd = bvh_of(o);
      } else {
        g = bvh_of(o);
      }
      fcl::Transform3d T = fcl::Transform3d::Identity();
      T.linear() = o.pose.linear();
      T.translation() = o.pose.translation();
      obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(g, T));
      distance_obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(gd ? gd : g, T));
    }
    for (const LinkShape& s : m.robot().links) {
      const Vec3 axis = s.b - s.a;  // the manikin's parts are capsules
      Frame off;
      off.p = 0.5 * (s.a + s.b);
      off.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
      offsets.push_back(off);
      frames.push_back(s.frame);
      links.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(s.radius, axis.norm()),
                                                              fcl::Transform3d::Identity()));
    }
    const auto& allowed = m.robot().allowed_contacts;
    for (int a = 0; a < static_cast<int>(links.size()); ++a)
      for (int b = a + 1; b < static_cast<int>(links.size()); ++b)
        if (std::find(allowed.begin(), allowed.end(), std::make_pair(a, b)) == allowed.end() &&
            std::find(allowed.begin(), allowed.end(), std::make_pair(b, a)) == allowed.end())
          self_pairs.emplace_back(a, b);
  }

  void place(const CollisionModel& m, const VecX& q) {
    forward_kinematics(m.kinematics(), kin, q);
    for (size_t i = 0; i < links.size(); ++i) {
      const Frame F = kin.frames[frames[i]] * offsets[i];
      fcl::Transform3d T = fcl::Transform3d::Identity();
      T.linear() = F.R;
      T.translation() = F.p;
      links[i]->setTransform(T);
      links[i]->computeAABB();
    }
  }

  bool collides(const CollisionModel& m, const VecX& q) {
    place(m, q);
    auto hit = [](const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b) {
      fcl::CollisionRequestd request;
      request.gjk_solver_type = fcl::GST_LIBCCD;
      fcl::CollisionResultd result;
      return fcl::collide(a, b, request, result) > 0;
    };
    for (const auto& l : links)
      for (const auto& o : obstacles)
        if (hit(l.get(), o.get())) return true;
    if (self)
      for (const auto& [a, b] : self_pairs)
        if (hit(links[a].get(), links[b].get())) return true;
    return false;
  }

  // The smallest FCL distance (FCL's own GJK, as the collision world asks it) over every link
  // and obstacle pair and every self pair; 0 when in contact.
  double distance(const CollisionModel& m, const VecX& q) {
    place(m, q);
    auto dist = [](const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b) {
      fcl::DistanceRequestd request;
      request.gjk_solver_type = fcl::GST_INDEP;
      fcl::DistanceResultd result;
      const double d = fcl::distance(a, b, request, result);
      return d <= 1e-12 ? 0.0 : d;
    };
    double best = std::numeric_limits<double>::infinity();
    for (const auto& l : links)
      for (const auto& o : distance_obstacles) best = std::min(best, dist(l.get(), o.get()));
    if (self)
      for (const auto& [a, b] : self_pairs) best = std::min(best, dist(links[a].get(), links[b].get()));
    return best;
  }

  // Every posture of the resolution grid of q0 -> q1, q1 included.
  bool motion_free(const CollisionModel& m, const VecX& q0, const VecX& q1) {
    const int n = motion_intervals(m, q0, q1);
    for (int k = 1; k <= n; ++k)
      if (collides(m, q0 + (static_cast<double>(k) / n) * (q1 - q0))) return false;
    return true;
  }
};

// Arms through their whole range, the trunk through half of it, the legs through a third.
VecX work_posture(const KinematicModel& km, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX q(km.num_dof());
  for (int k = 0; k < km.num_dof(); ++k) {
    const double f = k < 3 ? 0.5 : (k >= 20 ? 0.3 : 1.0);
    q[k] = f * (km.lower_limits()[k] + u(rng) * (km.upper_limits()[k] - km.lower_limits()[k]));
  }
  return q;
}

const Robot& p5() {
  static const Robot r = make_manikin(member_from_description("female P5"));
  return r;
}

}  // namespace

TEST(Collision, ManikinChecksAgreeWithPlainFcl) {
  // Random postures, and random walks of steps in one to three joints from free postures (so
  // that the workspace's reference posture is used): in_collision, on one workspace kept
  // throughout and on a fresh one each time, gives exactly the plain check's answer.
  for (bool self : {false, true}) {
    CollisionOptions opt;
    opt.self_collision = self;
    const CollisionModel world(p5(), manikin_scene(), opt);
    CollisionData data(world);
    PlainFcl plain(world);
    const KinematicModel& km = world.kinematics();
    std::mt19937 rng(self ? 71 : 70);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_int_distribution<int> joint(0, km.num_dof() - 1);
    int hits = 0, checks = 0;
    VecX q = work_posture(km, rng);
    for (int t = 0; t < 4000; ++t) {
      VecX next = q;
      if (t % 4 == 0) {
        next = work_posture(km, rng);  // anywhere
      } else {
        const int moves = 1 + static_cast<int>(u(rng) * 3);
        for (int m = 0; m < moves; ++m) {
          const int k = joint(rng);
          const double span = km.upper_limits()[k] - km.lower_limits()[k];
          next[k] = std::clamp(next[k] + (u(rng) - 0.5) * span * (u(rng) < 0.5 ? 0.05 : 0.5), km.lower_limits()[k],
                               km.upper_limits()[k]);
        }
      }
      const bool expect = plain.collides(world, next);
      CollisionData fresh(world);
      ASSERT_EQ(in_collision(world, data, next), expect) << "self " << self << " posture " << t;
      ASSERT_EQ(in_collision(world, fresh, next), expect) << "self " << self << " posture " << t;
      ++checks;
      hits += expect;
      if (!expect) q = next;  // walk on from free postures
    }
    EXPECT_GT(hits, checks / 20) << "self " << self;  // contacts are common enough to matter
    EXPECT_LT(hits, checks - checks / 5) << "self " << self;
    EXPECT_GT(data.partial_checks, checks / 2) << "self " << self;  // the reference was used
  }
}

TEST(Collision, ManikinMotionChecksAgreeWithPlainFcl) {
  // Single-joint steps of 3 to 20 deg from free postures near the meshed desk (half of them
  // close to contact): motion_is_free on a kept workspace (clearance cache, reference posture,
  // unmoved links' clearances reused) answers as on a fresh workspace, and as the plain dense
  // check of every posture of the resolution grid. (With true lower bounds on the clearances,
  // every posture it skips is proven free, so its answer is the dense check's whatever the
  // bounds; a bound that overstated a clearance would show here as a motion accepted through
  // contact.)
  CollisionOptions opt;
  opt.self_collision = true;
  opt.resolution = 0.005;
  const CollisionModel world(p5(), manikin_scene(), opt);
  CollisionData data(world);
  PlainFcl plain(world);
  const KinematicModel& km = world.kinematics();
  std::mt19937 rng(72);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int dofs[] = {0, 6, 7, 9, 11, 13, 16, 20, 23};  // lumbar, shoulders, elbows, wrist, hip, knee
  int accepted = 0, refused = 0, motions = 0, starts = 0;
  while (motions < 1200) {
    VecX q0 = work_posture(km, rng);
    if (plain.collides(world, q0)) continue;
    if (starts++ % 2 == 0) {
      // Half of the start postures close to contact: bisect towards a posture in contact.
      VecX qc = work_posture(km, rng);
      if (!plain.collides(world, qc)) continue;
      for (int b = 0; b < 10; ++b) {
        const VecX mid = 0.5 * (q0 + qc);
        (plain.collides(world, mid) ? qc : q0) = mid;
      }
    }
    // Several candidate steps from the same posture, as one SOO iteration tries them.
    for (int c = 0; c < 4; ++c) {
      const int k = dofs[static_cast<int>(u(rng) * std::size(dofs)) % std::size(dofs)];
      VecX q1 = q0;
      q1[k] = std::clamp(q0[k] + (u(rng) < 0.5 ? -1 : 1) * (3 + 17 * u(rng)) * deg, km.lower_limits()[k],
                         km.upper_limits()[k]);
      CollisionData fresh(world);
      const bool free = motion_is_free(world, data, q0, q1);
      ASSERT_EQ(motion_is_free(world, fresh, q0, q1), free) << "motion " << motions;
      ASSERT_EQ(plain.motion_free(world, q0, q1), free) << "motion " << motions;
      ++(free ? accepted : refused);
      ++motions;
    }
  }
  EXPECT_GT(refused, motions / 20);
  EXPECT_GT(accepted, motions / 2);
}

// ---- The manikin among boxes (the maintenance example's housing): the exact capsule-box culling

namespace {

const Robot& p50() {
  static const Robot r = make_manikin(member_from_description("male P50"));
  return r;
}

// The housing of examples/maintenance/housing-male-p50-guide.yaml (walls 2 cm thick around a
// 20 x 20 cm opening, a bracket inside, the stand below), plus a turned box and a ball beside
// the manikin: boxes where the hands and arms work, most of them within FCL's loose bounding
// boxes of the arm's capsules.
Scene housing_scene() {
  Scene s = load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/maintenance/housing-male-p50-guide.yaml").scene;
  const Mat3 turn = (Eigen::AngleAxisd(0.5, Vec3::UnitZ()) * Eigen::AngleAxisd(0.3, Vec3::UnitX())).toRotationMatrix();
  s.obstacles.push_back(make_box("shelf", Vec3(0.10, 0.40, 1.05), Vec3(0.30, 0.12, 0.03), turn));
  s.obstacles.push_back(make_sphere("ball", Vec3(0.25, 0.30, 0.85), 0.08));
  return s;
}

// Random postures and random walks from free ones (as ManikinChecksAgreeWithPlainFcl).
std::vector<VecX> walk_postures(const KinematicModel& km, const CollisionModel& world, PlainFcl& plain, int count,
                                unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> joint(0, km.num_dof() - 1);
  std::vector<VecX> out;
  VecX q = work_posture(km, rng);
  for (int t = 0; t < count; ++t) {
    VecX next = q;
    if (t % 4 == 0) {
      next = work_posture(km, rng);
    } else {
      const int moves = 1 + static_cast<int>(u(rng) * 3);
      for (int m = 0; m < moves; ++m) {
        const int k = joint(rng);
        const double span = km.upper_limits()[k] - km.lower_limits()[k];
        next[k] = std::clamp(next[k] + (u(rng) - 0.5) * span * (u(rng) < 0.5 ? 0.05 : 0.5), km.lower_limits()[k],
                             km.upper_limits()[k]);
      }
    }
    out.push_back(next);
    if (!plain.collides(world, next)) q = next;
  }
  return out;
}

// Single-joint steps of 3 to 20 deg from free postures, half of them close to contact (as
// ManikinMotionChecksAgreeWithPlainFcl), four from each start posture.
std::vector<std::pair<VecX, VecX>> near_motions(const KinematicModel& km, const CollisionModel& world,
                                                PlainFcl& plain, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int dofs[] = {0, 1, 6, 7, 8, 9, 11, 13, 16, 20, 23};
  std::vector<std::pair<VecX, VecX>> out;
  int starts = 0;
  while (static_cast<int>(out.size()) < count) {
    VecX q0 = work_posture(km, rng);
    if (plain.collides(world, q0)) continue;
    if (starts++ % 2 == 0) {
      VecX qc = work_posture(km, rng);
      if (!plain.collides(world, qc)) continue;
      for (int b = 0; b < 10; ++b) {
        const VecX mid = 0.5 * (q0 + qc);
        (plain.collides(world, mid) ? qc : q0) = mid;
      }
    }
    for (int c = 0; c < 4; ++c) {
      const int k = dofs[static_cast<int>(u(rng) * std::size(dofs)) % std::size(dofs)];
      VecX q1 = q0;
      q1[k] = std::clamp(q0[k] + (u(rng) < 0.5 ? -1 : 1) * (3 + 17 * u(rng)) * deg, km.lower_limits()[k],
                         km.upper_limits()[k]);
      out.emplace_back(q0, q1);
    }
  }
  return out;
}

}  // namespace

TEST(Collision, ManikinAmongBoxesAgreesWithPlainFcl) {
  // The P50 man among the housing's boxes, self-collision on: in_collision (kept and fresh
  // workspaces) gives the plain check's answer, min_distance the plain smallest FCL distance
  // bit for bit (the culled pairs and the obstacles left out by their exact lower bounds
  // change neither), and motion_is_free the plain dense check's answer.
  CollisionOptions opt;
  opt.self_collision = true;
  opt.resolution = 0.005;
  const CollisionModel world(p50(), housing_scene(), opt);
  CollisionData data(world);
  PlainFcl plain(world);
  const KinematicModel& km = world.kinematics();
  int hits = 0, near = 0;
  const std::vector<VecX> postures = walk_postures(km, world, plain, 2400, 80);
  for (size_t t = 0; t < postures.size(); ++t) {
    const VecX& q = postures[t];
    const bool expect = plain.collides(world, q);
    CollisionData fresh(world);
    ASSERT_EQ(in_collision(world, data, q), expect) << "posture " << t;
    ASSERT_EQ(in_collision(world, fresh, q), expect) << "posture " << t;
    hits += expect;
    if (t % 3 == 0) {
      const double d = plain.distance(world, q);
      ASSERT_EQ(min_distance(world, data, q), d) << "posture " << t;
      near += d > 0 && d < 0.01;
    }
  }
  EXPECT_GT(hits, 120);
  EXPECT_LT(hits, 2200);
  EXPECT_GT(near, 50);  // many postures within 1 cm, where the bounds are tight
  int accepted = 0, refused = 0;
  const auto motions = near_motions(km, world, plain, 1200, 81);
  for (size_t m = 0; m < motions.size(); ++m) {
    const auto& [q0, q1] = motions[m];
    CollisionData fresh(world);
    const bool free = motion_is_free(world, data, q0, q1);
    ASSERT_EQ(motion_is_free(world, fresh, q0, q1), free) << "motion " << m;
    ASSERT_EQ(plain.motion_free(world, q0, q1), free) << "motion " << m;
    ++(free ? accepted : refused);
  }
  EXPECT_GT(refused, 60);
  EXPECT_GT(accepted, 600);
}

TEST(Collision, CapsuleAgainstBoxCullingAgreesWithFcl) {
  // One capsule against two turned boxes side by side at random poses, half of them moved to
  // within about 0.5 mm of the first box (either side): in_collision gives libccd's answer
  // (so wherever the exact segment-box distance lets the collision world skip FCL, FCL finds
  // no contact either), and min_distance FCL's smaller distance, bit for bit (so the box left
  // out by its exact lower bound was never the nearer).
  std::mt19937 rng(83);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mat3 turn = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Mat3 turn2 = Eigen::AngleAxisd(-0.4, Vec3(2, -1, 1).normalized()).toRotationMatrix();
  const Vec3 size(0.30, 0.10, 0.04), size2(0.12, 0.12, 0.06), centre2(0.05, 0.12, 0.04);
  Scene s;
  s.obstacles.push_back(make_box("box", Vec3::Zero(), size, turn));
  s.obstacles.push_back(make_box("box2", centre2, size2, turn2));
  fcl::Transform3d Tb = fcl::Transform3d::Identity(), Tb2 = fcl::Transform3d::Identity();
  Tb.linear() = turn;
  Tb2.linear() = turn2;
  Tb2.translation() = centre2;
  fcl::CollisionObjectd box(std::make_shared<fcl::Boxd>(size), Tb), box2(std::make_shared<fcl::Boxd>(size2), Tb2);
  // The FCL capsule of segment a-b, placed as the collision world places a link's.
  auto capsule = [](const Vec3& a, const Vec3& b, double radius) {
    const Vec3 ab = b - a;
    fcl::Transform3d T = fcl::Transform3d::Identity();
    T.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), ab / ab.norm()).toRotationMatrix();
    T.translation() = 0.5 * (a + b);
    return std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(radius, ab.norm()), T);
  };
  auto fcl_distance = [&](const fcl::CollisionObjectd& cap, const fcl::CollisionObjectd& to,
                          fcl::DistanceResultd& result) {
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;
    request.enable_nearest_points = true;
    const double d = fcl::distance(&cap, &to, request, result);
    return d <= 1e-12 ? 0.0 : d;
  };
  int touching = 0, close = 0, at_margin = 0;
  for (int t = 0; t < 20000; ++t) {
    const double radius = 0.01 + 0.05 * (u(rng) + 1.0), len = 0.02 + 0.1 * (u(rng) + 1.0);
    const Vec3 centre(0.25 * u(rng), 0.12 * u(rng), 0.12 * u(rng));
    const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
    Vec3 a = centre - 0.5 * len * axis, b = centre + 0.5 * len * axis;
    if (t % 2 == 1) {
      // Towards (or away from) the box, to a distance of about eps from it.
      fcl::DistanceResultd near;
      const double d = fcl_distance(*capsule(a, b, radius), box, near);
      if (d > 1e-3) {
        const double eps = 5e-4 * u(rng);
        const Vec3 shift = (near.nearest_points[1] - near.nearest_points[0]) * (1.0 - eps / d);
        a += shift;
        b += shift;
      }
    }
    Robot r;  // the capsule on a prismatic joint held at 0: its frame is the world's
    r.model = KinematicModel({MdhJoint{"j", -1, JointType::prismatic, 0, 0, 0, 0, -1, 1}});
    LinkShape c;
    c.kind = LinkShape::Kind::capsule;
    c.a = a;
    c.b = b;
    c.radius = radius;
    r.links.push_back(c);
    const CollisionModel world(r, s);
    CollisionData data(world);
    const VecX q = VecX::Zero(1);
    const auto cap = capsule(a, b, radius);
    auto hit = [&](const fcl::CollisionObjectd& to) {
      fcl::CollisionRequestd request;
      request.gjk_solver_type = fcl::GST_LIBCCD;
      fcl::CollisionResultd result;
      return fcl::collide(cap.get(), &to, request, result) > 0;
    };
    const bool expect = hit(box) || hit(box2);
    ASSERT_EQ(in_collision(world, data, q), expect) << "pose " << t;
    fcl::DistanceResultd dres, dres2;
    const double d = std::min(fcl_distance(*cap, box, dres), fcl_distance(*cap, box2, dres2));
    ASSERT_EQ(min_distance(world, data, q), d) << "pose " << t;
    touching += expect;
    close += !expect && d < 1e-3;
    at_margin += d > 0.5e-4 && d < 2e-4;  // where the culling's 0.1 mm margin decides
  }
  EXPECT_GT(touching, 3000);
  EXPECT_GT(close, 2000);
  EXPECT_GT(at_margin, 300);
}

// ---- One scene geometry shared by several models, and by several threads

TEST(SceneGeometry, SharedByTwoManikinsAnswersAsOwnScene) {
  // Two members (the P5 woman, the P95 man) on one shared scene geometry answer every question
  // exactly as models built each with a scene of their own.
  Scene scene = housing_scene();
  for (const Obstacle& o : manikin_scene().obstacles) scene.obstacles.push_back(o);  // mesh, prism
  const auto shared = make_scene_geometry(scene);
  CollisionOptions opt;
  opt.self_collision = true;
  opt.resolution = 0.005;
  EXPECT_THROW(CollisionModel(p5(), std::shared_ptr<const SceneGeometry>(), opt), std::invalid_argument);
  const Robot p95 = make_manikin(member_from_description("male P95"));
  for (const Robot* robot : {&p5(), &p95}) {
    const CollisionModel on_shared(*robot, shared, opt), own(*robot, scene, opt);
    EXPECT_EQ(on_shared.scene_geometry(), shared);
    EXPECT_EQ(&on_shared.scene(), &shared->scene());
    EXPECT_EQ(on_shared.scene().obstacles.size(), scene.obstacles.size());
    CollisionData ds(on_shared), dn(own);
    PlainFcl plain(own);
    const KinematicModel& km = own.kinematics();
    int hits = 0;
    for (const VecX& q : walk_postures(km, own, plain, 800, 90)) {
      const bool hit = in_collision(own, dn, q);
      ASSERT_EQ(in_collision(on_shared, ds, q), hit);
      ASSERT_EQ(min_distance(on_shared, ds, q), min_distance(own, dn, q));
      hits += hit;
    }
    EXPECT_GT(hits, 40);
    for (const auto& [q0, q1] : near_motions(km, own, plain, 300, 91))
      ASSERT_EQ(motion_is_free(on_shared, ds, q0, q1), motion_is_free(own, dn, q0, q1));
  }
}

TEST(ThreadsCollision, WorkspacesOfOneSharedModelAnswerAsSerial) {
  // Four threads, each making its own workspace of one shared model (on one shared scene
  // geometry) and asking in_collision, motion_is_free and min_distance in an order of its own:
  // every answer equals the one computed serially before. Making a workspace and asking writes
  // nothing to the model or the scene geometry (run under ThreadSanitizer: --gtest_filter=Threads*).
  Scene scene = housing_scene();
  for (const Obstacle& o : manikin_scene().obstacles) scene.obstacles.push_back(o);
  const auto geometry = make_scene_geometry(scene);
  CollisionOptions opt;
  opt.self_collision = true;
  opt.resolution = 0.005;
  const CollisionModel world(p50(), geometry, opt);
  PlainFcl plain(world);
  const KinematicModel& km = world.kinematics();
  const std::vector<VecX> postures = walk_postures(km, world, plain, 2000, 95);
  const auto motions = near_motions(km, world, plain, 400, 96);
  std::vector<char> hit(postures.size()), free(motions.size());
  std::vector<double> distance(postures.size() / 4);
  {
    CollisionData data(world);
    for (size_t i = 0; i < postures.size(); ++i) hit[i] = in_collision(world, data, postures[i]);
    for (size_t i = 0; i < motions.size(); ++i) free[i] = motion_is_free(world, data, motions[i].first, motions[i].second);
    for (size_t i = 0; i < distance.size(); ++i) distance[i] = min_distance(world, data, postures[4 * i]);
  }
  constexpr int kThreads = 4;
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      CollisionData data(world);
      // Each thread starts at another place and mixes the three questions differently.
      const size_t np = postures.size(), nm = motions.size(), nd = distance.size();
      for (size_t j = 0; j < np; ++j) {
        const size_t i = (j + static_cast<size_t>(t) * np / kThreads) % np;
        if (in_collision(world, data, postures[i]) != static_cast<bool>(hit[i])) ++wrong;
        if (j % 5 == static_cast<size_t>(t)) {
          const size_t m = (j / 5 + static_cast<size_t>(t) * 37) % nm;
          if (motion_is_free(world, data, motions[m].first, motions[m].second) != static_cast<bool>(free[m])) ++wrong;
        }
        if (j % 8 == static_cast<size_t>(t)) {
          const size_t k = (j / 8 + static_cast<size_t>(t) * 11) % nd;
          if (min_distance(world, data, postures[4 * k]) != distance[k]) ++wrong;
        }
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
  const int hits = static_cast<int>(std::count(hit.begin(), hit.end(), 1));
  EXPECT_GT(hits, 100);
  EXPECT_LT(hits, static_cast<int>(postures.size()) - 100);
}

// Round obstacles are convex polyhedra that contain the exact solid (scene.hpp): every face's
// plane leaves the exact cylinder or capsule on its inner side (the solid's support in the
// face's normal direction is within the plane), and the polyhedron is at most a few per cent
// larger. A posture found free is then free of the exact solid.
TEST(RoundObstacles, CylinderAndCapsuleContainTheExactSolid) {
  const Vec3 axis = Vec3(1, 2, 3).normalized();
  const Vec3 centre(0.3, -0.2, 1.0);
  const double r = 0.05, L = 0.4;
  for (const bool capsule : {false, true}) {
    const Obstacle o = capsule ? make_capsule("c", centre, r, L, axis) : make_cylinder("c", centre, r, L, axis);
    EXPECT_TRUE(o.convex);
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> t;
    obstacle_triangles(o, v, t);
    double worst_gap = 1e9, largest = 0.0;
    for (const auto& tri : t) {
      const Vec3 n = (v[tri[1]] - v[tri[0]]).cross(v[tri[2]] - v[tri[0]]).normalized();
      const double offset = n.dot(v[tri[0]] - centre);  // the plane, from the centre
      const double along = std::abs(n.dot(axis));
      const double across = std::sqrt(std::max(0.0, 1.0 - along * along));
      const double support = capsule ? r + 0.5 * L * along : r * across + 0.5 * L * along;
      worst_gap = std::min(worst_gap, offset - support);  // >= 0: the solid is inside
      EXPECT_GT(offset, 0.0) << "a face wound inwards";
    }
    for (const Vec3& p : v) {
      const Vec3 d = p - centre;
      const double h = d.dot(axis);
      const double radial = (d - h * axis).norm();
      const double beyond = capsule ? (Vec3(d - std::clamp(h, -L / 2, L / 2) * axis).norm() - r) : std::max(radial - r, std::abs(h) - L / 2);
      largest = std::max(largest, beyond);
    }
    // (the side faces touch the exact cylinder: zero up to rounding, 10 nm)
    EXPECT_GE(worst_gap, -1e-8) << (capsule ? "capsule" : "cylinder");
    EXPECT_LE(largest, (capsule ? 0.026 : 0.005) * r) << (capsule ? "capsule" : "cylinder");
  }
  EXPECT_THROW(make_cylinder("bad", centre, 0.0, L), std::invalid_argument);
  EXPECT_THROW(make_capsule("bad", centre, r, L, Vec3::Zero()), std::invalid_argument);
}

TEST(RoundObstacles, ReadFromAScenario) {
  // A pipe and a rail read from a scenario, in the file's units; the reader locates a bad axis.
  const std::string yaml = R"(
name: pipe
units: {length: cm, angle: deg}
robot: {preset: arm3dof, links: [40, 30], radius: 2.5}
target: [40, 0, 30]
obstacles:
  - {type: cylinder, name: pipe, center: [25, 0, 20], radius: 4, length: 60, axis: [0, 1, 0]}
  - {type: capsule, name: rail, center: [0, 40, 60], radius: 2, length: 30}
)";
  const Scenario s = parse_scenario(yaml, "pipe.yaml");
  ASSERT_EQ(s.scene.obstacles.size(), 2u);
  EXPECT_EQ(s.scene.obstacles[0].name, "pipe");
  EXPECT_TRUE(s.scene.obstacles[0].convex);
  // the pipe's axis along y: 60 cm long that way, 8 cm across (plus the polygon's 0.5 %)
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  obstacle_triangles(s.scene.obstacles[0], v, t);
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const Vec3& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_NEAR(hi.y() - lo.y(), 0.60, 1e-9);
  EXPECT_NEAR(hi.z() - lo.z(), 0.08, 0.08 * 0.006);
  try {
    parse_scenario(std::string(yaml).replace(yaml.find("axis: [0, 1, 0]"), 15, "axis: [0, 0, 0]"), "pipe.yaml");
    FAIL() << "a zero axis was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pipe.yaml:7:"), std::string::npos) << e.what();
  }
}
