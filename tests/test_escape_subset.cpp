// The OMPL pieces over a subset of joints: goal-posture sampling, RRT-Connect as a planner and
// the escape advisor with active_dofs, on the manikin in the office scene (examples/office/):
// the inactive joints keep their values bit for bit along every path.
#include "manikin/manikin.hpp"
#include "manikin/advisor.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

using namespace manikin;

namespace {

const std::string office_dir = std::string(MANIKIN_SOURCE_DIR) + "/examples/office/";

const std::vector<int> kRightArm = {6, 7, 8, 9, 10, 11, 12};

double deg(double d) { return d * pi / 180.0; }

// The office of examples/office/*.yaml: a desk and a screen in front of the standing P5 woman,
// self-collision on, resolution 5 mm.
Scene office_scene() {
  Scene s;
  s.obstacles.push_back(make_box("desk", Vec3(0.60, 0.0, 0.47), Vec3(0.40, 1.20, 0.94)));
  s.obstacles.push_back(make_box("screen", Vec3(0.75, 0.0, 1.35), Vec3(0.03, 0.60, 0.35)));
  return s;
}

CollisionOptions office_collision() {
  CollisionOptions o;
  o.self_collision = true;
  o.resolution = 0.005;
  return o;
}

// Standing, elbows bent 20 deg (the scenarios' start); `varied`: also the torso slightly bent
// and the left arm raised a little, so that more of the held joints are not zero.
VecX office_start(bool varied = true) {
  VecX q = VecX::Zero(kManikinDof);
  q[9] = deg(20.0);   // r_elbow_flexion
  q[16] = deg(20.0);  // l_elbow_flexion
  if (varied) {
    q[0] = deg(4.0);    // lumbar_flexion
    q[13] = deg(10.0);  // l_shoulder_flexion
  }
  return q;
}

PlanProblem mouse_problem(const CollisionModel& world, bool varied = true) {
  PlanProblem p;
  p.world = &world;
  p.start = office_start(varied);
  p.goal.target = Vec3(0.44, -0.22, 0.98);
  p.goal.tolerance = 0.01;
  return p;
}

bool is_active(const std::vector<int>& active, int d) {
  return std::find(active.begin(), active.end(), d) != active.end();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every posture of `path` has the inactive joints of `ref`, bit for bit.
void expect_inactive_held(const std::vector<VecX>& path, const VecX& ref, const std::vector<int>& active,
                          const std::string& what) {
  int moved = 0;
  for (size_t i = 0; i < path.size(); ++i) {
    ASSERT_EQ(path[i].size(), ref.size()) << what << " posture " << i;
    for (int d = 0; d < ref.size(); ++d)
      if (!is_active(active, d) && !same_bits(path[i][d], ref[d])) {
        ADD_FAILURE() << what << ": posture " << i << " moved inactive joint " << d << " from " << ref[d]
                      << " to " << path[i][d];
        if (++moved > 5) return;
      }
  }
}

// The active joints do move somewhere along the path (the test would be empty otherwise).
bool some_active_moved(const std::vector<VecX>& path, const VecX& ref, const std::vector<int>& active) {
  for (const VecX& q : path)
    for (int d : active)
      if (q[d] != ref[d]) return true;
  return false;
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

Vec3 hand(const KinematicModel& m, const VecX& q) {
  KinematicData kin(m);
  forward_kinematics(m, kin, q);
  return kin.frames[m.end_effector()].p;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// ---- goal postures -----------------------------------------------------------------------

TEST(EscapeSubset, GoalPosturesMoveOnlyTheActiveJoints) {
  const CollisionModel world(make_manikin(member_from_description("female P5")), office_scene(),
                             office_collision());
  const PlanProblem p = mouse_problem(world);
  const std::vector<VecX> goals = sample_goal_postures(p, 8, 5, 400, kRightArm);
  ASSERT_GE(goals.size(), 3u);
  CollisionData data(world);
  for (size_t i = 0; i < goals.size(); ++i) {
    EXPECT_FALSE(in_collision(world, data, goals[i])) << "goal " << i;
    EXPECT_TRUE(world.kinematics().within_limits(goals[i])) << "goal " << i;
    EXPECT_LE((hand(world.kinematics(), goals[i]) - p.goal.target).norm(), p.goal.tolerance) << "goal " << i;
  }
  expect_inactive_held(goals, p.start, kRightArm, "goal postures");
  EXPECT_TRUE(some_active_moved(goals, p.start, kRightArm));

  // Deterministic for a seed; the order of the given joints does not matter.
  const std::vector<VecX> again = sample_goal_postures(p, 8, 5, 400, {12, 11, 10, 9, 8, 7, 6, 6});
  ASSERT_EQ(again.size(), goals.size());
  for (size_t i = 0; i < goals.size(); ++i) EXPECT_EQ(again[i], goals[i]);

  EXPECT_THROW(sample_goal_postures(p, 8, 5, 400, {6, kManikinDof}), std::invalid_argument);
}

// ---- RRT-Connect as a planner ------------------------------------------------------------

TEST(EscapeSubset, RrtConnectWithTheRightArmTakesTheMouse) {
  const CollisionModel world(make_manikin(member_from_description("female P5")), office_scene(),
                             office_collision());
  RrtOptions opt;
  opt.active_dofs = kRightArm;
  opt.seed = 2;
  // From the scenarios' start, and from one whose held joints are further from zero.
  for (bool varied : {false, true}) {
    const PlanProblem p = mouse_problem(world, varied);
    const PlanResult r = plan_rrtconnect(p, opt);
    std::printf("[ rrtconnect ] P5 mouse, right arm%s: %s in %.1f ms, %zu waypoints, %d tree states\n",
                varied ? ", torso bent" : "", to_string(r.status).c_str(), r.elapsed_ms, r.path.size(),
                r.iterations);
    ASSERT_EQ(r.status, PlanStatus::reached) << (r.stalls.empty() ? "" : r.stalls.back().effect);
    EXPECT_TRUE(r.collision_free);
    EXPECT_LE(r.final_distance, p.goal.tolerance);
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_EQ(r.path.front(), p.start);
    expect_inactive_held(r.path, p.start, kRightArm, "RRT-Connect path");
    EXPECT_TRUE(some_active_moved(r.path, p.start, kRightArm));
    expect_path_free(world, r.path);
  }
  const PlanProblem p = mouse_problem(world);
  const PlanResult r = plan_rrtconnect(p, opt);

  // Same seed, same path (far from the time limit).
  const PlanResult again = plan_rrtconnect(p, opt);
  ASSERT_EQ(again.path.size(), r.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(again.path[i], r.path[i]);

  // Without the simplifier the raw tree path also keeps the inactive joints.
  opt.simplify = false;
  const PlanResult raw = plan_rrtconnect(p, opt);
  ASSERT_EQ(raw.status, PlanStatus::reached);
  EXPECT_TRUE(raw.collision_free);
  expect_inactive_held(raw.path, p.start, kRightArm, "unsimplified RRT-Connect path");

  opt.active_dofs = {6, -1};
  EXPECT_THROW(plan_rrtconnect(p, opt), std::invalid_argument);
}

// ---- the escape advisor -------------------------------------------------------------------

TEST(EscapeSubset, EscapeAdvisorKeepsTheInactiveJoints) {
  const CollisionModel world(make_manikin(member_from_description("female P5")), office_scene(),
                             office_collision());
  const PlanProblem p = mouse_problem(world);
  SooOptions soo;
  soo.step = deg(3.0);
  soo.active_dofs = kRightArm;

  // Plain SOO over the right arm stalls short of the mouse (3 deg steps are coarse next to a
  // 1 cm tolerance): a real stall to escape from.
  const PlanResult plain = plan_soo(p, soo, nullptr);
  ASSERT_EQ(plain.status, PlanStatus::stalled);
  ASSERT_EQ(plain.stalls.size(), 1u);

  StallContext stall;
  stall.problem = &p;
  stall.options = &soo;
  stall.stall_index = 1;
  stall.iteration = plain.stalls[0].iteration;
  stall.kind = plain.stalls[0].kind;
  stall.posture = plain.stalls[0].posture;
  stall.distance = plain.stalls[0].distance;
  stall.step = soo.step;
  expect_inactive_held({stall.posture}, p.start, kRightArm, "trapped posture");

  EscapeOptions eo;
  eo.time_limit = 2.0;
  EscapeAdvisor advisor(eo);
  const Intervention a = advisor.advise(stall);
  std::printf("[ escape     ] P5 mouse, right arm: %s\n", a.note.c_str());
  ASSERT_EQ(a.kind, Intervention::Kind::follow_postures) << a.note;
  ASSERT_FALSE(a.postures.empty());
  std::vector<VecX> guide = {stall.posture};
  guide.insert(guide.end(), a.postures.begin(), a.postures.end());
  expect_inactive_held(guide, stall.posture, kRightArm, "escape guide");
  EXPECT_TRUE(some_active_moved(guide, stall.posture, kRightArm));
  expect_path_free(world, guide);

  // SOO with the advisor: reaches, and its whole path keeps the inactive joints.
  EscapeAdvisor fresh(eo);
  const PlanResult r = plan_soo(p, soo, &fresh);
  ASSERT_FALSE(r.stalls.empty());
  EXPECT_EQ(r.status, PlanStatus::reached) << r.stalls.back().effect;
  EXPECT_TRUE(r.collision_free);
  EXPECT_EQ(r.stalls[0].source, "rrtconnect-escape");
  expect_inactive_held(r.path, p.start, kRightArm, "SOO + escape path");
}

// ---- through the scenario files ------------------------------------------------------------

TEST(EscapeSubset, SooAutoReachesTheFarScreenPointWithTheTorso) {
  Scenario s = load_scenario(office_dir + "screen-female-p5-torso.yaml");
  ASSERT_FALSE(s.soo.active_dofs.empty());
  const CollisionModel world(s.robot, s.scene, s.collision);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_scenario(s, world, "soo-auto");
  std::printf("[ soo-auto   ] P5 far screen point, arm + torso: %s in %.1f ms, %zu stalls\n",
              to_string(r.status).c_str(), ms_since(t0), r.stalls.size());
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
  expect_inactive_held(r.path, s.start, s.soo.active_dofs, "soo-auto path");

  // Without the scripted step refinements (as compare_planners runs soo-auto).
  s.interventions.clear();
  const PlanResult e = plan_scenario(s, world, "soo-auto");
  EXPECT_EQ(e.status, PlanStatus::reached);
  EXPECT_TRUE(e.collision_free);
  expect_inactive_held(e.path, s.start, s.soo.active_dofs, "soo-auto path, nothing scripted");
}

TEST(EscapeSubset, SooAutoGivesUpWhereTheArmAloneCannotReach) {
  // The far screen point lies beyond the P5 woman's arm (tests/test_office.cpp): over the
  // right arm alone the escape finds no IK posture at the target and no closer posture from
  // which SOO reaches, and says so within its time budget.
  Scenario s = load_scenario(office_dir + "screen-female-p5-arm.yaml");
  s.interventions.clear();
  s.escape.time_limit = 0.5;
  const CollisionModel world(s.robot, s.scene, s.collision);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_scenario(s, world, "soo-auto");
  const double ms = ms_since(t0);
  std::printf("[ soo-auto   ] P5 far screen point, arm alone: %s in %.1f ms; %s\n", to_string(r.status).c_str(),
              ms, r.stalls.empty() ? "" : r.stalls.back().effect.c_str());
  EXPECT_NE(r.status, PlanStatus::reached);
  ASSERT_FALSE(r.stalls.empty());
  EXPECT_EQ(r.stalls.back().intervention, Intervention::Kind::none);
  EXPECT_NE(r.stalls.back().effect.find("no escape"), std::string::npos) << r.stalls.back().effect;
  expect_inactive_held(r.path, s.start, s.soo.active_dofs, "soo-auto path, arm alone");
  EXPECT_LT(ms, 5000.0);
}

TEST(EscapeSubset, RrtConnectThroughTheScenarioUsesItsActiveJoints) {
  const Scenario s = load_scenario(office_dir + "mouse-female-p5.yaml");
  ASSERT_FALSE(s.soo.active_dofs.empty());
  const CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult r = plan_scenario(s, world, "rrtconnect");
  std::printf("[ rrtconnect ] P5 mouse scenario, arm + torso: %s in %.1f ms, %zu waypoints\n",
              to_string(r.status).c_str(), r.elapsed_ms, r.path.size());
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
  expect_inactive_held(r.path, s.start, s.soo.active_dofs, "rrtconnect scenario path");
}
