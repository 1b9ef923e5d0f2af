// Inverse kinematics (solve_ik), OMPL RRT-Connect as a planner (plan_rrtconnect), goal-posture
// sampling, and the automatic escape advisor (EscapeAdvisor) on a trap that stalls plain SOO.
#include "manikin/advisor.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>

using namespace manikin;

namespace {

VecX random_posture(const KinematicModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX q(m.num_dof());
  for (int d = 0; d < m.num_dof(); ++d)
    q[d] = m.lower_limits()[d] + u(rng) * (m.upper_limits()[d] - m.lower_limits()[d]);
  return q;
}

Vec3 tip(const KinematicModel& m, const VecX& q) {
  KinematicData kin(m);
  forward_kinematics(m, kin, q);
  return kin.frames[m.end_effector()].p;
}

// solve_ik is a local method: from an unlucky seed it can end in a minimum of the error made
// by the joint limits. Callers restart from random seeds (sample_goal_postures does); so does
// this helper, and the tests check that few restarts are needed.
IkResult solve_with_restarts(const KinematicModel& m, const Vec3& target, const VecX& first_seed,
                             std::mt19937& rng, int& restarts, const IkOptions& opt = {}) {
  KinematicData kin(m);
  VecX seed = first_seed;
  IkResult r;
  for (restarts = 0; restarts < 10; ++restarts) {
    r = solve_ik(m, kin, -1, target, seed, opt);
    if (r.converged) break;
    seed = random_posture(m, rng);
  }
  return r;
}

void check_ik_on(const Robot& robot, unsigned seed) {
  const KinematicModel& m = robot.model;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  KinematicData kin(m);
  int near_ok = 0, max_restarts = 0;
  const int N = 300;
  for (int i = 0; i < N; ++i) {
    const VecX q_true = random_posture(m, rng);
    const Vec3 target = tip(m, q_true);

    // From the neutral posture, with random restarts when needed.
    int restarts = 0;
    const IkResult r = solve_with_restarts(m, target, robot.neutral, rng, restarts);
    max_restarts = std::max(max_restarts, restarts);
    ASSERT_TRUE(r.converged) << "target " << target.transpose();
    EXPECT_LE(r.error, IkOptions{}.tolerance);
    EXPECT_LE((tip(m, r.q) - target).norm(), IkOptions{}.tolerance + 1e-12);
    EXPECT_TRUE(m.within_limits(r.q)) << r.q.transpose();

    // From a seed near the answer (0.3 rad at most per joint) one solve is enough.
    VecX near = q_true;
    for (int d = 0; d < m.num_dof(); ++d)
      near[d] = std::clamp(near[d] + u(rng), m.lower_limits()[d], m.upper_limits()[d]);
    const IkResult rn = solve_ik(m, kin, -1, target, near);
    EXPECT_TRUE(m.within_limits(rn.q));
    near_ok += rn.converged;
  }
  EXPECT_GE(near_ok, N * 99 / 100);
  EXPECT_LE(max_restarts, 6);
}

// A box obstacle in the SCARA's plane (the links are 2 cm thick about z = 0).
Obstacle slab(const std::string& name, double cx, double cy, double sx, double sy) {
  return make_box(name, Vec3(cx, cy, 0.0), Vec3(sx, sy, 0.1));
}

Robot scara() { return make_scara3r(0.2, 0.2, 0.2, 0.02, 0.02); }

// A wall along x at y = 0 between a start above it and a target below it: the arm has to fold
// past the wall's inner end.
Scene wall_scene() {
  Scene s;
  s.obstacles.push_back(slab("wall", 0.45, 0.0, 0.30, 0.02));
  return s;
}
PlanProblem wall_problem(const CollisionModel& world) {
  PlanProblem p;
  p.world = &world;
  p.start = Vec3(0.5, 0.0, 0.0);  // end effector at about (0.53, 0.29)
  p.goal.target = Vec3(0.45, -0.15, 0.0);
  return p;
}

// A U-shaped pocket opening upwards (+y): bottom along y = 0 from x = 0.36 to 0.54, sides up
// to y = 0.12 at x = 0.37 and 0.53. The target sits just under the bottom. Coming from above,
// greedy SOO walks the end effector into the pocket against the bottom and cycles there; the
// way in is from below, past the pocket.
Scene pocket_scene() {
  Scene s;
  s.obstacles.push_back(slab("bottom", 0.45, 0.0, 0.18, 0.02));
  s.obstacles.push_back(slab("left", 0.37, 0.06, 0.02, 0.12));
  s.obstacles.push_back(slab("right", 0.53, 0.06, 0.02, 0.12));
  return s;
}
PlanProblem pocket_problem(const CollisionModel& world) {
  PlanProblem p;
  p.world = &world;
  p.start = Vec3(1.2, -0.5, -0.5);
  p.goal.target = Vec3(0.45, -0.05, 0.0);
  return p;
}

void expect_path_free(const CollisionModel& world, const std::vector<VecX>& path) {
  CollisionData data(world);
  for (size_t i = 0; i < path.size(); ++i) {
    EXPECT_TRUE(world.kinematics().within_limits(path[i])) << "waypoint " << i;
    EXPECT_FALSE(in_collision(world, data, path[i])) << "waypoint " << i;
    if (i > 0) {
      EXPECT_TRUE(motion_is_free(world, data, path[i - 1], path[i])) << "segment " << i;
    }
  }
  EXPECT_TRUE(path_is_free(world, data, path));
}

}  // namespace

// ---- inverse kinematics ------------------------------------------------------------------

TEST(InverseKinematics, Arm3DofReachesRandomTargets) { check_ik_on(make_arm3dof(0.4, 0.3, 0.03), 3); }

TEST(InverseKinematics, ScaraReachesRandomTargets) { check_ik_on(scara(), 5); }

TEST(InverseKinematics, RespectsTightLimits) {
  // Limits narrowed to +/-0.6 rad; targets outside what they allow end at the limit, never
  // beyond, and reachable ones converge.
  std::vector<MdhJoint> rows = scara().model.joints();
  for (MdhJoint& j : rows)
    if (j.type != JointType::fixed) {
      j.lower = -0.6;
      j.upper = 0.6;
    }
  const KinematicModel m(rows);
  KinematicData kin(m);
  std::mt19937 rng(9);
  for (int i = 0; i < 100; ++i) {
    const VecX q_true = random_posture(m, rng);
    const IkResult r = solve_ik(m, kin, -1, tip(m, q_true), VecX::Zero(3));
    EXPECT_TRUE(m.within_limits(r.q)) << r.q.transpose();
    EXPECT_TRUE(r.converged) << "reachable target from " << q_true.transpose();
  }
  // Straight behind the base: unreachable within these limits.
  const IkResult r = solve_ik(m, kin, -1, Vec3(-0.5, 0.0, 0.0), VecX::Zero(3));
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(m.within_limits(r.q)) << r.q.transpose();
  EXPECT_GT(r.error, 0.1);
}

TEST(InverseKinematics, ActiveDofsLeaveTheOthersAlone) {
  const Robot robot = scara();
  const KinematicModel& m = robot.model;
  KinematicData kin(m);
  std::mt19937 rng(13);
  const std::vector<int> active = {1, 2};
  int converged = 0;
  for (int i = 0; i < 100; ++i) {
    VecX q_true = random_posture(m, rng);
    VecX seed = random_posture(m, rng);
    seed[0] = q_true[0];  // the base joint is not to move: the target must stay reachable
    const IkResult r = solve_ik(m, kin, -1, tip(m, q_true), seed, {}, nullptr, &active);
    EXPECT_EQ(r.q[0], seed[0]);
    converged += r.converged;
  }
  EXPECT_GE(converged, 80);  // two joints, one seed each: an elbow flip can be out of reach
}

TEST(InverseKinematics, PositionAndOrientation) {
  // The planar 3R arm has exactly three degrees of freedom in its plane: x, y and the tool's
  // angle; all three can be met.
  const Robot robot = scara();
  const KinematicModel& m = robot.model;
  KinematicData kin(m);
  std::mt19937 rng(17);
  IkOptions opt;
  opt.orientation = true;
  int ok = 0;
  for (int i = 0; i < 100; ++i) {
    const VecX q_true = random_posture(m, rng);
    forward_kinematics(m, kin, q_true);
    const Frame goal = kin.frames[m.end_effector()];
    VecX seed = q_true;
    for (int d = 0; d < 3; ++d) seed[d] = std::clamp(seed[d] + 0.4, m.lower_limits()[d], m.upper_limits()[d]);
    const IkResult r = solve_ik(m, kin, -1, goal.p, seed, opt, &goal.R);
    if (!r.converged) continue;
    ++ok;
    forward_kinematics(m, kin, r.q);
    const Eigen::AngleAxisd diff(goal.R * kin.frames[m.end_effector()].R.transpose());
    EXPECT_LE(opt.orientation_weight * std::abs(diff.angle()), opt.tolerance + 1e-9);
    EXPECT_LE(r.error, opt.tolerance);
  }
  EXPECT_GE(ok, 95);
}

// ---- goal postures -----------------------------------------------------------------------

TEST(GoalPostures, FreeDistinctAtTheTargetAndDeterministic) {
  const CollisionModel world(scara(), pocket_scene());
  const PlanProblem p = pocket_problem(world);
  const std::vector<VecX> goals = sample_goal_postures(p, 12, 7);
  ASSERT_GE(goals.size(), 4u);
  CollisionData data(world);
  for (size_t i = 0; i < goals.size(); ++i) {
    EXPECT_FALSE(in_collision(world, data, goals[i]));
    EXPECT_TRUE(world.kinematics().within_limits(goals[i]));
    EXPECT_LE((tip(world.kinematics(), goals[i]) - p.goal.target).norm(), p.goal.tolerance);
    for (size_t j = 0; j < i; ++j) EXPECT_GT((goals[i] - goals[j]).cwiseAbs().maxCoeff(), 1e-3);
  }
  const std::vector<VecX> again = sample_goal_postures(p, 12, 7);
  ASSERT_EQ(again.size(), goals.size());
  for (size_t i = 0; i < goals.size(); ++i) EXPECT_EQ(again[i], goals[i]);
}

// ---- RRT-Connect -------------------------------------------------------------------------

TEST(RrtConnect, AroundAWall) {
  const CollisionModel world(scara(), wall_scene());
  const PlanProblem p = wall_problem(world);
  {
    CollisionData data(world);
    ASSERT_FALSE(in_collision(world, data, p.start));
    // The straight joint-space motion to any goal posture would be too easy a test: check
    // that the wall is really in the way of the end effector's straight line.
    const Vec3 a = tip(world.kinematics(), p.start);
    EXPECT_GT(a.y(), 0.0);
    EXPECT_LT(p.goal.target.y(), 0.0);
  }
  RrtOptions opt;
  opt.seed = 3;
  const PlanResult r = plan_rrtconnect(p, opt);
  std::printf("[ rrtconnect ] wall scene: %s in %.2f ms, %zu waypoints, %d tree states, %lld posture checks\n",
              to_string(r.status).c_str(), r.elapsed_ms, r.path.size(), r.iterations, r.posture_checks);
  EXPECT_EQ(r.planner, "rrtconnect");
  ASSERT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
  EXPECT_LE(r.final_distance, p.goal.tolerance);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), p.start);
  EXPECT_EQ(r.end_effector.size(), r.path.size());
  EXPECT_GT(r.elapsed_ms, 0.0);
  expect_path_free(world, r.path);

  // Same seed, same answer (the run is far from its time limit).
  const PlanResult again = plan_rrtconnect(p, opt);
  ASSERT_EQ(again.path.size(), r.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(again.path[i], r.path[i]);

  // Without simplification the path is still valid (and usually longer).
  opt.simplify = false;
  const PlanResult raw = plan_rrtconnect(p, opt);
  ASSERT_EQ(raw.status, PlanStatus::reached);
  expect_path_free(world, raw.path);
}

TEST(RrtConnect, UnreachableTargetStallsWithANote) {
  Scene s;
  s.obstacles.push_back(make_sphere("shell", Vec3(0.45, -0.05, 0.0), 0.05));  // target inside
  const CollisionModel world(scara(), s);
  PlanProblem p = pocket_problem(world);
  const PlanResult r = plan_rrtconnect(p, {});
  EXPECT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.path.size(), 1u);
  ASSERT_FALSE(r.stalls.empty());
  EXPECT_NE(r.stalls.back().effect.find("inverse-kinematics"), std::string::npos) << r.stalls.back().effect;
}

// ---- the escape advisor -------------------------------------------------------------------

TEST(EscapeAdvisor, GetsSooOutOfAPocket) {
  const CollisionModel world(scara(), pocket_scene());
  const PlanProblem p = pocket_problem(world);
  SooOptions soo;
  soo.step = 0.1;

  // The trap is real: plain SOO stalls in the pocket, on a repeated posture.
  const PlanResult plain = plan_soo(p, soo, nullptr);
  ASSERT_EQ(plain.status, PlanStatus::stalled);
  ASSERT_EQ(plain.stalls.size(), 1u);
  EXPECT_EQ(plain.stalls[0].kind, StallKind::repeated_posture);
  EXPECT_GT(plain.final_distance, 0.05);

  EscapeAdvisor advisor;
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_soo(p, soo, &advisor);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(r.stalls.empty());
  std::printf("[ escape     ] pocket scene: %s in %.2f ms; %s\n", to_string(r.status).c_str(), ms,
              r.stalls[0].effect.c_str());
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
  EXPECT_LE(r.final_distance, p.goal.tolerance);
  EXPECT_EQ(r.stalls[0].source, "rrtconnect-escape");
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::follow_postures);
  EXPECT_TRUE(r.stalls[0].applied);
  expect_path_free(world, r.path);
}

TEST(EscapeAdvisor, AdviceIsAFreeGuideFromTheTrappedPosture) {
  const CollisionModel world(scara(), pocket_scene());
  const PlanProblem p = pocket_problem(world);
  SooOptions soo;
  soo.step = 0.1;
  const PlanResult plain = plan_soo(p, soo, nullptr);
  ASSERT_EQ(plain.status, PlanStatus::stalled);

  StallContext stall;
  stall.problem = &p;
  stall.options = &soo;
  stall.stall_index = 1;
  stall.iteration = plain.stalls[0].iteration;
  stall.kind = plain.stalls[0].kind;
  stall.posture = plain.stalls[0].posture;
  stall.distance = plain.stalls[0].distance;
  stall.step = soo.step;

  EscapeAdvisor advisor;
  const Intervention a = advisor.advise(stall);
  ASSERT_EQ(a.kind, Intervention::Kind::follow_postures) << a.note;
  EXPECT_EQ(a.source, "rrtconnect-escape");
  EXPECT_NE(a.note.find("waypoints"), std::string::npos) << a.note;
  ASSERT_FALSE(a.postures.empty());
  std::vector<VecX> path = {stall.posture};
  path.insert(path.end(), a.postures.begin(), a.postures.end());
  expect_path_free(world, path);
  EXPECT_LE((tip(world.kinematics(), path.back()) - p.goal.target).norm(), p.goal.tolerance);

  // A second call uses the next seed: still a valid escape.
  const Intervention b = advisor.advise(stall);
  ASSERT_EQ(b.kind, Intervention::Kind::follow_postures) << b.note;
}

TEST(EscapeAdvisor, StopsAtOnceWhenTheTargetIsOutOfReach) {
  // A target beyond the arm's reach even with nothing in the way: no attempt can ever reach it,
  // so the escape says so after its first look for goal postures instead of spending its
  // budget on closer postures and new seeds; the free-space reach is the verdict's.
  const CollisionModel world(scara(), pocket_scene());
  PlanProblem p = pocket_problem(world);
  p.goal.target = Vec3(2.5, 0.4, 0.0);
  const FreeReach reach = free_space_reach(p, p.start, {0, 1, 2}, VecX());
  ASSERT_FALSE(reach.reachable());
  EXPECT_GT(reach.distance, 1.0);
  SooOptions soo;
  soo.step = 0.1;
  EscapeOptions eo;
  eo.time_limit = 30.0;  // more than enough for every attempt the escape could make
  EscapeAdvisor advisor(eo);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_soo(p, soo, &advisor);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.status, PlanStatus::reached);
  ASSERT_FALSE(r.stalls.empty());
  const StallRecord& last = r.stalls.back();
  EXPECT_EQ(last.source, "rrtconnect-escape");
  EXPECT_FALSE(last.applied);
  EXPECT_NE(last.effect.find("out of reach"), std::string::npos) << last.effect;
  EXPECT_EQ(last.effect.find("attempts)"), std::string::npos) << last.effect;  // one attempt only
  std::printf("[ escape     ] out of reach: %s in %.2f ms; %s\n", to_string(r.status).c_str(), ms, last.effect.c_str());
}

TEST(EscapeAdvisor, NoHelpWhenTheTargetCannotBeReached) {
  Scene s = pocket_scene();
  s.obstacles.push_back(make_sphere("shell", Vec3(0.45, -0.05, 0.0), 0.04));  // target inside
  const CollisionModel world(scara(), s);
  const PlanProblem p = pocket_problem(world);
  SooOptions soo;
  soo.step = 0.1;
  EscapeOptions eo;
  eo.time_limit = 0.3;
  EscapeAdvisor advisor(eo);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_soo(p, soo, &advisor);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.status, PlanStatus::reached);
  ASSERT_FALSE(r.stalls.empty());
  EXPECT_EQ(r.stalls.back().intervention, Intervention::Kind::none);
  EXPECT_NE(r.stalls.back().effect.find("no escape"), std::string::npos) << r.stalls.back().effect;
  std::printf("[ escape     ] no way in: %s in %.2f ms; %s\n", to_string(r.status).c_str(), ms,
              r.stalls.back().effect.c_str());
  EXPECT_LT(ms, 5000.0);
}
