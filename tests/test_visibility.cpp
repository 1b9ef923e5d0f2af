// Visibility (visibility.hpp): cones around the gaze, occlusion by the scene and by the
// manikin's own body, back faces, and the area-weighted surface samples.
//
// The P50 woman stands at the origin facing +x (at q = 0 the eyes frame is parallel to the
// world axes, so the gaze is +x); targets are placed relative to her eyes. A "plate" is a
// one-sided square mesh of two triangles whose outward normal faces the eyes.
#include "manikin/manikin.hpp"
#include "manikin/visibility.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <latch>
#include <memory>
#include <string>
#include <thread>

using namespace manikin;

namespace {

constexpr double deg = pi / 180.0;

Robot woman() {
  Robot r = make_manikin(member_from_description("female P50"));
  place_manikin(r, Vec3::Zero(), 0.0, false);
  return r;
}

VecX posture(const Robot& r, std::initializer_list<std::pair<const char*, double>> set) {
  VecX q = VecX::Zero(r.model.num_dof());
  for (const auto& [name, value] : set) q[r.model.dof_of_frame(r.model.frame_index(name))] = value;
  return q;
}

Frame frame_at(const Robot& r, const VecX& q, const std::string& name) {
  KinematicData k(r.model);
  forward_kinematics(r.model, k, q);
  return k.frames[static_cast<size_t>(r.model.frame_index(name))];
}

// A square of side 2 * half centred at c whose outward normal is n (unit).
Obstacle plate(const std::string& name, const Vec3& c, const Vec3& n, double half) {
  const Vec3 u = n.unitOrthogonal(), v = n.cross(u);  // u x v = n
  std::vector<Vec3> p = {c - half * u - half * v, c + half * u - half * v, c + half * u + half * v,
                         c - half * u + half * v};
  return make_mesh(name, p, {{0, 1, 2}, {0, 2, 3}});
}

struct Stand {
  Robot robot = woman();
  VecX q0 = VecX::Zero(robot.model.num_dof());
  Frame eyes = frame_at(robot, q0, "eyes");
  Vec3 eye = eyes.p;
  Vec3 gaze = eyes.R.col(0);
};

VisibilityOptions with_samples(int n) {
  VisibilityOptions o;
  o.samples = n;
  return o;
}

}  // namespace

TEST(Visibility, GazeIsForwardAtRest) {
  Stand s;
  EXPECT_NEAR((s.gaze - Vec3::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_GT(s.eye.z(), 1.3);
  EXPECT_NEAR(s.eye.y(), 0.0, 1e-12);
}

TEST(Visibility, PlateStraightAheadIsFullyVisible) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(plate("plate", s.eye + 1.0 * s.gaze, -s.gaze, 0.1));  // 8 deg to a corner
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  const VisibilityResult r = visibility(model, data, s.q0, "plate", with_samples(500));
  EXPECT_EQ(r.samples, 500);
  EXPECT_DOUBLE_EQ(r.optimal_percent, 100.0);
  EXPECT_DOUBLE_EQ(r.acceptable_percent, 100.0);
  EXPECT_DOUBLE_EQ(r.clear_percent, 100.0);
  EXPECT_DOUBLE_EQ(r.occluded_scene_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.occluded_body_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.back_face_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.outside_fov_percent, 0.0);
  EXPECT_NEAR(r.centroid_angle, 0.0, 1e-6 * deg);
  EXPECT_NEAR(r.centroid_distance, 1.0, 1e-9);
  EXPECT_EQ(model.triangle_count(), 2);
  EXPECT_EQ(data.rays, 500);
}

TEST(Visibility, PlateSeenFromBehindIsBackFacing) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(plate("plate", s.eye + 1.0 * s.gaze, s.gaze, 0.1));  // faces away
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  EXPECT_DOUBLE_EQ(visibility(model, data, s.q0, "plate").back_face_percent, 100.0);
  VisibilityOptions two_sided;
  two_sided.two_sided = true;  // an open sheet seen from either side
  EXPECT_DOUBLE_EQ(visibility(model, data, s.q0, "plate", two_sided).optimal_percent, 100.0);
}

TEST(Visibility, PlateBehindAWallIsOccludedByTheScene) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(make_box("wall", s.eye + 0.6 * s.gaze, Vec3(0.05, 1.0, 1.0)));
  scene.obstacles.push_back(plate("plate", s.eye + 1.2 * s.gaze, -s.gaze, 0.1));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  const VisibilityResult r = visibility(model, data, s.q0, "plate");
  EXPECT_DOUBLE_EQ(r.optimal_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.acceptable_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.occluded_scene_percent, 100.0);
  EXPECT_DOUBLE_EQ(r.occluded_body_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.outside_fov_percent, 0.0);  // in the cone, but hidden
}

TEST(Visibility, SphereObstacleOccludesExactly) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(make_sphere("ball", s.eye + 0.6 * s.gaze, 0.1));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  // Points 1.2 m ahead: hidden when the eye-point line passes within the ball's radius of its
  // centre (0.1 m at 0.6 m: tan = 1/6), seen otherwise; a tessellated ball would be smaller.
  std::vector<Vec3> pts;
  for (double a : {0.0, 0.05, 0.16, 0.175, 0.25}) pts.push_back(s.eye + Vec3(1.2, 1.2 * a, 0));
  VisibilityOptions o;
  o.per_sample = true;
  const VisibilityResult r = visibility(model, data, s.q0, target_from_points(pts), o);
  ASSERT_EQ(r.sample_class.size(), 5u);
  // the line at offset ratio a misses the ball when its distance a*0.6/sqrt(1+a^2) > 0.1
  for (size_t i = 0; i < pts.size(); ++i) {
    const double a = (pts[i].y() - s.eye.y()) / 1.2;
    const bool hidden = a * 0.6 / std::sqrt(1 + a * a) < 0.1;
    EXPECT_EQ(r.sample_class[i], hidden ? SampleOcclusion::scene : SampleOcclusion::clear) << "a = " << a;
  }
  // the ball's own surface: the half facing the eye is seen
  const VisibilityResult self = visibility(model, data, s.q0, target_from_obstacle(model, "ball", 2000, 3));
  EXPECT_NEAR(self.clear_percent, 50.0 * (1 - 0.1 / 0.6), 4.0);  // the cap seen from 0.6 m
  EXPECT_NEAR(self.clear_percent + self.back_face_percent, 100.0, 1e-9);
}

TEST(Visibility, RaisedForearmOccludesTheTarget) {
  Stand s;
  // The right arm raised forward, the elbow bent: the forearm rises in front of the face.
  const VecX q = posture(s.robot, {{"r_shoulder_flexion", 70 * deg}, {"r_elbow_flexion", 80 * deg}});
  const Frame elbow = frame_at(s.robot, q, "r_elbow");
  const Frame wrist = frame_at(s.robot, q, "r_wrist");
  const Vec3 mid = 0.5 * (elbow.p + wrist.p);
  ASSERT_GT(mid.x() - s.eye.x(), 0.2);  // in front of the eyes
  const Vec3 dir = (mid - s.eye).normalized();
  Scene scene;
  scene.obstacles.push_back(plate("target", s.eye + 1.0 * dir, -dir, 0.01));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);

  const VisibilityResult raised = visibility(model, data, q, "target");
  EXPECT_DOUBLE_EQ(raised.occluded_body_percent, 100.0);
  EXPECT_DOUBLE_EQ(raised.occluded_scene_percent, 0.0);
  EXPECT_DOUBLE_EQ(raised.acceptable_percent, 0.0);
  // arm down: the same target is seen
  const VisibilityResult down = visibility(model, data, s.q0, "target");
  EXPECT_DOUBLE_EQ(down.clear_percent, 100.0);
  EXPECT_DOUBLE_EQ(down.occluded_body_percent, 0.0);
  // the body can be left out, or the forearm alone
  VisibilityOptions no_body;
  no_body.body_occludes = false;
  EXPECT_DOUBLE_EQ(visibility(model, data, q, "target", no_body).clear_percent, 100.0);
  VisibilityOptions no_forearm;
  no_forearm.exclude_links = {"head", "r_forearm"};
  EXPECT_DOUBLE_EQ(visibility(model, data, q, "target", no_forearm).clear_percent, 100.0);
  // the head is excluded by default because the eyes are inside it
  VisibilityOptions with_head;
  with_head.exclude_links = {};
  EXPECT_DOUBLE_EQ(visibility(model, data, s.q0, "target", with_head).occluded_body_percent, 100.0);
}

TEST(Visibility, TwentyDegreesOffGazeIsAcceptableNotOptimal) {
  Stand s;
  const Vec3 dir = Eigen::AngleAxisd(20 * deg, Vec3::UnitZ()) * s.gaze;  // 20 deg to her left
  Scene scene;
  scene.obstacles.push_back(plate("plate", s.eye + 1.0 * dir, -dir, 0.01));  // +-0.6 deg wide
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  const VisibilityResult r = visibility(model, data, s.q0, "plate");
  EXPECT_DOUBLE_EQ(r.optimal_percent, 0.0);
  EXPECT_DOUBLE_EQ(r.acceptable_percent, 100.0);
  EXPECT_DOUBLE_EQ(r.outside_fov_percent, 0.0);
  EXPECT_NEAR(r.centroid_angle, 20 * deg, 1e-6 * deg);
  // the cones are configurable
  VisibilityOptions wide;
  wide.optimal_cone = 25 * deg;
  EXPECT_DOUBLE_EQ(visibility(model, data, s.q0, "plate", wide).optimal_percent, 100.0);
  VisibilityOptions narrow;
  narrow.optimal_cone = 5 * deg;
  narrow.acceptable_cone = 10 * deg;
  const VisibilityResult n = visibility(model, data, s.q0, "plate", narrow);
  EXPECT_DOUBLE_EQ(n.acceptable_percent, 0.0);
  EXPECT_DOUBLE_EQ(n.outside_fov_percent, 100.0);
  EXPECT_DOUBLE_EQ(n.clear_percent, 100.0);  // in sight, but outside the field of view
}

TEST(Visibility, PlateHalfCoveredByABoxIsAboutHalfVisible) {
  Stand s;
  const Vec3 c = s.eye + 1.0 * s.gaze;
  Scene scene;
  scene.obstacles.push_back(plate("plate", c, -s.gaze, 0.1));
  // A box in front of the plate's left half (y > eye's y), its right face in the vertical plane
  // through the eyes, so that its shadow ends exactly on the plate's centre line.
  scene.obstacles.push_back(make_box("cover", Vec3(c.x() - 0.0255, s.eye.y() + 0.15, c.z()), Vec3(0.05, 0.3, 0.4)));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  // 1000 samples: a binomial share of 50 % has a standard deviation of 1.6 points; the tolerance
  // is 5 points (3 sigma). (With this seed the count is fixed; the tolerance is what any seed
  // meets with 99.7 % probability.)
  for (unsigned seed : {1u, 2u, 3u}) {
    VisibilityOptions o = with_samples(1000);
    o.seed = seed;
    const VisibilityResult r = visibility(model, data, s.q0, "plate", o);
    EXPECT_NEAR(r.optimal_percent, 50.0, 5.0) << "seed " << seed;
    EXPECT_NEAR(r.occluded_scene_percent, 50.0, 5.0) << "seed " << seed;
    EXPECT_NEAR(r.optimal_percent + r.occluded_scene_percent, 100.0, 1e-9);
  }
  // every hidden sample is on the covered half, every seen one on the other
  VisibilityOptions o = with_samples(1000);
  o.per_sample = true;
  const VisibilityTarget t = target_from_obstacle(model, "plate", 1000, 1);
  const VisibilityResult r = visibility(model, data, s.q0, t, o);
  for (size_t i = 0; i < t.points.size(); ++i) {
    const double y = t.points[i].y() - s.eye.y();
    if (std::abs(y) < 1e-3) continue;
    EXPECT_EQ(r.sample_class[i], y > 0 ? SampleOcclusion::scene : SampleOcclusion::clear) << "y = " << y;
  }
}

TEST(Visibility, ACubeShowsOneFaceAndHidesTheRestItself) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(make_box("cube", s.eye + 1.0 * s.gaze, Vec3(0.2, 0.2, 0.2)));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  // Seen from straight ahead at its centre's height only the front face is visible: 1/6 of the
  // area. The stratified samples put 100 +- 2 of 600 on each face.
  const VisibilityResult r = visibility(model, data, s.q0, "cube", with_samples(600));
  EXPECT_NEAR(r.clear_percent, 100.0 / 6.0, 0.5);
  EXPECT_NEAR(r.back_face_percent, 500.0 / 6.0, 0.5);
  EXPECT_DOUBLE_EQ(r.occluded_scene_percent, 0.0);
  // Without the normal test the rays find the same: the far faces lie behind the front face.
  VisibilityOptions two = with_samples(600);
  two.two_sided = true;
  const VisibilityResult r2 = visibility(model, data, s.q0, "cube", two);
  EXPECT_NEAR(r2.clear_percent, r.clear_percent, 0.5);
  EXPECT_NEAR(r2.back_face_percent, r.back_face_percent, 0.5);
}

TEST(Visibility, TurningTheNeckBringsTheTargetIntoView) {
  Stand s;
  const VecX q1 = posture(s.robot, {{"neck_rotation", 50 * deg}});
  const Frame turned = frame_at(s.robot, q1, "eyes");
  const Vec3 g1 = turned.R.col(0);
  Scene scene;
  scene.obstacles.push_back(plate("target", turned.p + 1.2 * g1, -g1, 0.02));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  const VisibilityResult before = visibility(model, data, s.q0, "target");
  EXPECT_GT(before.centroid_angle, 30 * deg);
  EXPECT_DOUBLE_EQ(before.acceptable_percent, 0.0);
  EXPECT_DOUBLE_EQ(before.outside_fov_percent, 100.0);
  const VisibilityResult after = visibility(model, data, q1, "target");
  EXPECT_DOUBLE_EQ(after.optimal_percent, 100.0);
  EXPECT_NEAR(after.centroid_angle, 0.0, 1e-6 * deg);

  // Per frame along the turn: the share never falls, from 0 to 100 %.
  std::vector<VecX> path;
  for (int k = 0; k <= 10; ++k) path.push_back(s.q0 + (q1 - s.q0) * (k / 10.0));
  const VisibilityTarget t = target_from_obstacle(model, "target", 200, 1);
  const long long commits = data.commits;
  const std::vector<VisibilityResult> profile = visibility_profile(model, data, path, t);
  ASSERT_EQ(profile.size(), path.size());
  EXPECT_DOUBLE_EQ(profile.front().acceptable_percent, 0.0);
  EXPECT_DOUBLE_EQ(profile.back().optimal_percent, 100.0);
  for (size_t k = 1; k < profile.size(); ++k) {
    EXPECT_GE(profile[k].acceptable_percent, profile[k - 1].acceptable_percent) << k;
    EXPECT_LT(profile[k].centroid_angle, profile[k - 1].centroid_angle) << k;
  }
  // the path starts where the last call was (q1 != path[0]): 11 postures, 11 commits; asking
  // again at the last posture commits nothing
  EXPECT_EQ(data.commits - commits, 11);
  visibility(model, data, path.back(), t);
  EXPECT_EQ(data.commits - commits, 11);
}

TEST(Visibility, BoxLinksOccludeAndMoveWithTheirJoint) {
  // A robot of one revolute joint about z carrying a box 0.5 m ahead, and fixed eyes at the base.
  MdhJoint j;
  j.name = "j1";
  MdhJoint e;
  e.name = "eyes";
  e.type = JointType::fixed;
  Robot r;
  r.name = "turntable";
  r.model = KinematicModel({j, e});
  LinkShape box;
  box.name = "blade";
  box.frame = 0;
  box.kind = LinkShape::Kind::box;
  box.a = Vec3(0.5, 0, 0);
  box.size = Vec3(0.05, 0.3, 0.3);
  r.links.push_back(box);
  r.neutral = VecX::Zero(1);
  Scene scene;
  scene.obstacles.push_back(plate("plate", Vec3(1, 0, 0), -Vec3::UnitX(), 0.05));
  VisibilityModel model(r, scene);
  VisibilityData data(model);
  EXPECT_DOUBLE_EQ(visibility(model, data, VecX::Constant(1, 0.0), "plate").occluded_body_percent, 100.0);
  EXPECT_DOUBLE_EQ(visibility(model, data, VecX::Constant(1, pi / 2), "plate").optimal_percent, 100.0);
  VisibilityOptions o;
  o.exclude_links = {"blade"};
  EXPECT_DOUBLE_EQ(visibility(model, data, VecX::Constant(1, 0.0), "plate", o).optimal_percent, 100.0);
}

TEST(Visibility, EmptySceneStillHasTheBody) {
  Stand s;
  VisibilityModel model(s.robot, Scene{});
  VisibilityData data(model);
  EXPECT_EQ(model.triangle_count(), 0);
  // a point 1 m ahead of the eyes, and one 1 m straight below them (the line runs down
  // through the neck and the torso)
  const VisibilityTarget t = target_from_points({s.eye + Vec3(1, 0, 0), s.eye - Vec3(0, 0, 1.0)});
  VisibilityOptions o;
  o.per_sample = true;
  const VisibilityResult r = visibility(model, data, s.q0, t, o);
  EXPECT_EQ(r.sample_class[0], SampleOcclusion::clear);
  EXPECT_EQ(r.sample_class[1], SampleOcclusion::body);
  EXPECT_NEAR(r.sample_angle[1], pi / 2, 1e-9 * deg);
}

TEST(Visibility, ThreadsShareTheModel) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(make_box("wall", s.eye + Vec3(0.6, 0.2, 0), Vec3(0.05, 0.4, 1.0)));
  scene.obstacles.push_back(plate("plate", s.eye + 1.2 * s.gaze, -s.gaze, 0.2));
  VisibilityModel model(s.robot, scene);
  const VisibilityTarget t = target_from_obstacle(model, "plate", 300, 4);
  std::vector<VecX> path;
  for (int k = 0; k <= 20; ++k) path.push_back(posture(s.robot, {{"neck_rotation", (k - 10) * 3 * deg}}));
  VisibilityData single(model);
  const std::vector<VisibilityResult> expected = visibility_profile(model, single, path, t);
  std::vector<std::vector<VisibilityResult>> got(2);
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i)
    threads.emplace_back([&, i] {
      VisibilityData data(model);  // one workspace per thread
      for (int rep = 0; rep < 5; ++rep) got[static_cast<size_t>(i)] = visibility_profile(model, data, path, t);
    });
  for (std::thread& th : threads) th.join();
  for (const auto& g : got) {
    ASSERT_EQ(g.size(), expected.size());
    for (size_t k = 0; k < g.size(); ++k) {
      EXPECT_EQ(g[k].optimal_percent, expected[k].optimal_percent) << k;
      EXPECT_EQ(g[k].occluded_scene_percent, expected[k].occluded_scene_percent) << k;
    }
  }
  // the wall hides part of the plate somewhere along the turn
  double most_hidden = 0;
  for (const VisibilityResult& r : expected) most_hidden = std::max(most_hidden, r.occluded_scene_percent);
  EXPECT_GT(most_hidden, 10.0);
}

namespace {

Robot member_at_origin(const std::string& description) {
  Robot r = make_manikin(member_from_description(description));
  place_manikin(r, Vec3::Zero(), 0.0, false);
  return r;
}

// A scene with every kind of occluder: a wall (a box), a ball (an exact sphere), a plate (a
// mesh) to look at, in front of a standing P50 woman's eyes.
Scene occluding_scene() {
  const Stand s;
  Scene scene;
  scene.obstacles.push_back(make_box("wall", s.eye + Vec3(0.6, 0.2, 0), Vec3(0.05, 0.4, 1.0)));
  scene.obstacles.push_back(make_sphere("ball", s.eye + Vec3(0.7, -0.25, -0.05), 0.08));
  scene.obstacles.push_back(plate("plate", s.eye + 1.2 * s.gaze, -s.gaze, 0.2));
  return scene;
}

// A turn of the head with the right forearm raised in front of the face at mid-turn: the
// scene, the ball and the body each hide part of the plate somewhere along it.
std::vector<VecX> turn_and_raise(const Robot& r) {
  std::vector<VecX> path;
  for (int k = 0; k <= 20; ++k)
    path.push_back(posture(r, {{"neck_rotation", (k - 10) * 3 * deg},
                               {"r_shoulder_flexion", (k >= 8 && k <= 12 ? 70 : 0) * deg},
                               {"r_elbow_flexion", (k >= 8 && k <= 12 ? 80 : 0) * deg}}));
  return path;
}

// 25 points 1 m from the eyes, within about 1 deg of the middle of the right forearm raised as
// in turn_and_raise (no obstacle of the scene: a hit on any obstacle is the scene's).
VisibilityTarget behind_the_forearm(const Robot& r) {
  const VecX q = posture(r, {{"r_shoulder_flexion", 70 * deg}, {"r_elbow_flexion", 80 * deg}});
  const Vec3 eye = frame_at(r, q, "eyes").p;
  const Vec3 mid = 0.5 * (frame_at(r, q, "r_elbow").p + frame_at(r, q, "r_wrist").p);
  const Vec3 dir = (mid - eye).normalized(), u = dir.unitOrthogonal(), v = dir.cross(u);
  std::vector<Vec3> points;
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b) points.push_back(eye + (dir + 0.01 * (a * u + b * v)).normalized());
  return target_from_points(points, {}, -1, "behind the forearm");
}

// Every number and every sample's class and angle, bit for bit.
void expect_same(const VisibilityResult& a, const VisibilityResult& b, const std::string& where) {
  EXPECT_EQ(a.samples, b.samples) << where;
  EXPECT_EQ(a.optimal_percent, b.optimal_percent) << where;
  EXPECT_EQ(a.acceptable_percent, b.acceptable_percent) << where;
  EXPECT_EQ(a.clear_percent, b.clear_percent) << where;
  EXPECT_EQ(a.occluded_scene_percent, b.occluded_scene_percent) << where;
  EXPECT_EQ(a.occluded_body_percent, b.occluded_body_percent) << where;
  EXPECT_EQ(a.back_face_percent, b.back_face_percent) << where;
  EXPECT_EQ(a.outside_fov_percent, b.outside_fov_percent) << where;
  EXPECT_EQ(a.centroid_angle, b.centroid_angle) << where;
  EXPECT_EQ(a.centroid_distance, b.centroid_distance) << where;
  EXPECT_EQ(a.eye, b.eye) << where;
  EXPECT_EQ(a.gaze, b.gaze) << where;
  EXPECT_EQ(a.sample_class, b.sample_class) << where;
  EXPECT_EQ(a.sample_angle, b.sample_angle) << where;
}

VisibilityOptions per_sample_options() {
  VisibilityOptions o;
  o.per_sample = true;
  return o;
}

}  // namespace

TEST(Visibility, MembersOnASharedSceneSeeWhatTheySeeAlone) {
  const Scene scene = occluding_scene();
  const std::shared_ptr<const VisibilityScene> shared = make_visibility_scene(scene);
  EXPECT_EQ(shared->triangle_count(), 12 + 2);  // the wall and the plate; the ball is exact
  const VisibilityOptions o = per_sample_options();
  double hidden_by_scene = 0, hidden_by_body = 0;
  for (const char* who : {"female P5", "male P95"}) {
    const Robot robot = member_at_origin(who);
    const VisibilityModel on_shared(robot, shared);
    const VisibilityModel alone(robot, scene);
    EXPECT_EQ(on_shared.visibility_scene(), shared);
    EXPECT_NE(alone.visibility_scene(), shared);
    EXPECT_EQ(on_shared.triangle_count(), alone.triangle_count());
    EXPECT_EQ(on_shared.obstacle_index("ball"), 1);
    const VisibilityTarget plate_shared = target_from_obstacle(on_shared, "plate", 400, 2);
    const VisibilityTarget plate_alone = target_from_obstacle(alone, "plate", 400, 2);
    ASSERT_EQ(plate_shared.points, plate_alone.points);
    const VisibilityTarget forearm = behind_the_forearm(robot);
    VisibilityData d_shared(on_shared), d_alone(alone);
    const std::vector<VecX> path = turn_and_raise(robot);
    for (size_t k = 0; k < path.size(); ++k) {
      const std::string where = std::string(who) + ", frame " + std::to_string(k);
      const VisibilityResult a = visibility(on_shared, d_shared, path[k], plate_shared, o);
      expect_same(a, visibility(alone, d_alone, path[k], plate_alone, o), where + ", plate");
      const VisibilityResult b = visibility(on_shared, d_shared, path[k], forearm, o);
      expect_same(b, visibility(alone, d_alone, path[k], forearm, o), where + ", behind the forearm");
      hidden_by_scene = std::max(hidden_by_scene, a.occluded_scene_percent);
      hidden_by_body = std::max(hidden_by_body, b.occluded_body_percent);
    }
  }
  // the comparison covers occlusion by the scene and by the body
  EXPECT_GT(hidden_by_scene, 10.0);
  EXPECT_DOUBLE_EQ(hidden_by_body, 100.0);
}

TEST(ThreadsVisibility, FourThreadsOnOneSharedModelMatchSerial) {
  const Stand s;
  const VisibilityModel model(s.robot, make_visibility_scene(occluding_scene()));
  const std::vector<VisibilityTarget> targets = {target_from_obstacle(model, "plate", 300, 4), behind_the_forearm(s.robot)};
  const std::vector<VecX> path = turn_and_raise(s.robot);
  const VisibilityOptions o = per_sample_options();
  // serial: per frame, the plate then the points behind the forearm
  std::vector<VisibilityResult> expected;
  VisibilityData serial_data(model);
  for (const VecX& q : path)
    for (const VisibilityTarget& t : targets) expected.push_back(visibility(model, serial_data, q, t, o));

  constexpr int kThreads = 4;
  std::vector<std::vector<VisibilityResult>> got(kThreads);
  std::vector<long long> commits(kThreads);
  std::latch start(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i)
    threads.emplace_back([&, i] {
      start.arrive_and_wait();      // the workspaces are built at the same time...
      VisibilityData data(model);   // ...one per thread, on the one model
      // each thread walks the path from another frame on, so the threads are at different
      // postures at any time
      std::vector<VisibilityResult> out(expected.size());
      for (int rep = 0; rep < 3; ++rep)
        for (size_t j = 0; j < path.size(); ++j) {
          const size_t k = (j + static_cast<size_t>(5 * i)) % path.size();
          for (size_t m = 0; m < targets.size(); ++m) out[2 * k + m] = visibility(model, data, path[k], targets[m], o);
        }
      got[static_cast<size_t>(i)] = std::move(out);
      commits[static_cast<size_t>(i)] = data.commits;
    });
  for (std::thread& th : threads) th.join();
  for (int i = 0; i < kThreads; ++i) {
    for (size_t k = 0; k < expected.size(); ++k)
      expect_same(got[static_cast<size_t>(i)][k], expected[k], "thread " + std::to_string(i) + ", result " + std::to_string(k));
    // one commit per posture: the second target at a posture reuses it
    EXPECT_EQ(commits[static_cast<size_t>(i)], static_cast<long long>(3 * path.size())) << i;
  }
  // the threads saw the scene and the body occlude
  double scene_hidden = 0, body_hidden = 0;
  for (const VisibilityResult& r : expected) {
    scene_hidden = std::max(scene_hidden, r.occluded_scene_percent);
    body_hidden = std::max(body_hidden, r.occluded_body_percent);
  }
  EXPECT_GT(scene_hidden, 10.0);
  EXPECT_DOUBLE_EQ(body_hidden, 100.0);
}

TEST(ThreadsVisibility, FourThreadsBuildMembersOnOneSharedScene) {
  // Every thread makes its own member's model and workspace on the one shared scene, at the
  // same time; each answer is the one that member gets alone.
  const Scene scene = occluding_scene();
  const std::shared_ptr<const VisibilityScene> shared = make_visibility_scene(scene);
  const std::vector<std::string> members = {"female P5", "female P50", "male P50", "male P95"};
  const VisibilityOptions o = per_sample_options();
  std::vector<std::vector<VisibilityResult>> expected, got(members.size());
  for (const std::string& who : members) {
    const Robot robot = member_at_origin(who);
    const VisibilityModel alone(robot, scene);
    VisibilityData d(alone);
    expected.push_back(visibility_profile(alone, d, turn_and_raise(robot), target_from_obstacle(alone, "plate", 300, 4), o));
  }
  std::latch start(static_cast<std::ptrdiff_t>(members.size()));
  std::vector<std::thread> threads;
  for (size_t i = 0; i < members.size(); ++i)
    threads.emplace_back([&, i] {
      const Robot robot = member_at_origin(members[i]);
      start.arrive_and_wait();
      const VisibilityModel model(robot, shared);
      VisibilityData data(model);
      got[i] = visibility_profile(model, data, turn_and_raise(robot), target_from_obstacle(model, "plate", 300, 4), o);
    });
  for (std::thread& th : threads) th.join();
  for (size_t i = 0; i < members.size(); ++i) {
    ASSERT_EQ(got[i].size(), expected[i].size());
    for (size_t k = 0; k < got[i].size(); ++k) expect_same(got[i][k], expected[i][k], members[i] + ", frame " + std::to_string(k));
  }
  EXPECT_EQ(shared.use_count(), 1);  // the models are gone; nothing else kept the scene
}

TEST(VisibilitySamples, AreaWeightedOverTriangles) {
  // Two separate triangles of areas 1 and 3 in the plane z = 0.
  const double a1 = std::sqrt(2.0), a3 = std::sqrt(6.0);  // right isosceles legs
  const Obstacle m = make_mesh("two", {{0, 0, 0}, {a1, 0, 0}, {0, a1, 0}, {5, 0, 0}, {5 + a3, 0, 0}, {5, a3, 0}},
                               {{0, 1, 2}, {3, 4, 5}});
  const int n = 4000;
  const std::vector<SurfaceSample> s = sample_surface(m, n, 7);
  ASSERT_EQ(s.size(), static_cast<size_t>(n));
  int first = 0;
  for (const SurfaceSample& p : s) {
    EXPECT_NEAR(p.point.z(), 0.0, 1e-12);
    EXPECT_NEAR((p.normal - Vec3::UnitZ()).norm(), 0.0, 1e-12);
    const bool in_first = p.point.x() < 2.5;
    const Vec3 o = in_first ? Vec3(0, 0, 0) : Vec3(5, 0, 0);
    const double leg = in_first ? a1 : a3;
    // inside its triangle
    EXPECT_GE(p.point.x() - o.x(), -1e-12);
    EXPECT_GE(p.point.y(), -1e-12);
    EXPECT_LE(p.point.x() - o.x() + p.point.y(), leg + 1e-12);
    first += in_first;
  }
  // 1:3 within statistical tolerance: an i.i.d. sampler has a standard deviation of
  // sqrt(n * 1/4 * 3/4) = 27 samples; 3 sigma = 82. (The stratified sampler is within 2.)
  EXPECT_NEAR(first, n / 4, 82);
  EXPECT_NEAR(first, n / 4, 2);
  // uniform inside a triangle: the quarter of the first triangle nearest its right-angle
  // corner (x + y < leg / 2) holds a quarter of its samples
  int corner = 0;
  for (const SurfaceSample& p : s)
    if (p.point.x() < 2.5 && p.point.x() + p.point.y() < a1 / 2) ++corner;
  EXPECT_NEAR(corner, first / 4.0, 3 * std::sqrt(first * 0.25 * 0.75));
}

TEST(VisibilitySamples, DeterministicAndSeeded) {
  const Obstacle b = make_box("b", Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3));
  const std::vector<Vec3> x = surface_samples(b, 50, 11), y = surface_samples(b, 50, 11), z = surface_samples(b, 50, 12);
  ASSERT_EQ(x.size(), 50u);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_EQ(x[i], y[i]);
  bool differs = false;
  for (size_t i = 0; i < x.size(); ++i) differs |= x[i] != z[i];
  EXPECT_TRUE(differs);
  // on the box's surface: one coordinate at a face, all within the box
  for (const Vec3& p : x) {
    const Vec3 d = (p - Vec3(1, 2, 3)).cwiseAbs().cwiseQuotient(Vec3(0.05, 0.1, 0.15));
    EXPECT_LE(d.maxCoeff(), 1 + 1e-9);
    EXPECT_NEAR(d.maxCoeff(), 1.0, 1e-9);
  }
}

TEST(VisibilitySamples, SphereSamplesAreOnTheSphere) {
  const Obstacle ball = make_sphere("ball", Vec3(0.5, -0.2, 1.0), 0.3);
  const std::vector<SurfaceSample> s = sample_surface(ball, 3000, 5);
  Vec3 mean = Vec3::Zero();
  for (const SurfaceSample& p : s) {
    EXPECT_NEAR((p.point - Vec3(0.5, -0.2, 1.0)).norm(), 0.3, 1e-12);
    EXPECT_NEAR((p.point - Vec3(0.5, -0.2, 1.0)).normalized().dot(p.normal), 1.0, 1e-12);
    mean += p.point / 3000.0;
  }
  EXPECT_NEAR((mean - Vec3(0.5, -0.2, 1.0)).norm(), 0.0, 0.02);
}

TEST(VisibilityErrors, BadInputsAreReported) {
  Stand s;
  Scene scene;
  scene.obstacles.push_back(plate("plate", s.eye + s.gaze, -s.gaze, 0.1));
  VisibilityModel model(s.robot, scene);
  VisibilityData data(model);
  EXPECT_THROW(visibility(model, data, s.q0, "no such thing"), InputError);
  VisibilityOptions no_eyes;
  no_eyes.eyes_frame = "third_eye";
  EXPECT_THROW(visibility(model, data, s.q0, "plate", no_eyes), InputError);
  VisibilityOptions cones;
  cones.optimal_cone = 40 * deg;  // wider than the acceptable cone (30 deg)
  EXPECT_THROW(visibility(model, data, s.q0, "plate", cones), std::invalid_argument);
  VisibilityOptions beyond;
  beyond.acceptable_cone = 181 * deg;
  EXPECT_THROW(visibility(model, data, s.q0, "plate", beyond), std::invalid_argument);
  EXPECT_THROW(visibility(model, data, VecX::Zero(3), "plate"), std::invalid_argument);
  EXPECT_THROW(sample_surface(scene.obstacles[0], 0, 1), std::invalid_argument);
  EXPECT_THROW(target_from_points({Vec3::Zero()}, {Vec3::UnitX(), Vec3::UnitY()}), std::invalid_argument);
}
