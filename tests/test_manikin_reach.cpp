// SOO on the virtual human: the right arm (7 DOF) reaches while the rest keeps its posture.
#include "manikin/anthropometry.hpp"
#include "manikin/manikin.hpp"
#include "manikin/advisor.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

using namespace manikin;

namespace {
constexpr double deg = pi / 180;
std::vector<int> right_arm(const KinematicModel& m) {
  std::vector<int> dofs;
  for (const char* name : {"r_shoulder_flexion", "r_shoulder_abduction", "r_shoulder_rotation", "r_elbow_flexion",
                           "r_forearm_pronation", "r_wrist_flexion", "r_wrist_deviation"}) {
    const int f = m.frame_index(name);
    EXPECT_GE(f, 0) << name;
    dofs.push_back(m.dof_of_frame(f));
  }
  return dofs;
}
}  // namespace

TEST(ManikinReach, RightArmReachesAndTheRestStays) {
  const Robot body = make_manikin(member_from_description("female P50"));
  CollisionOptions opt;
  opt.self_collision = true;
  opt.resolution = 0.005;
  CollisionModel world(body, Scene{}, opt);
  const KinematicModel& km = world.kinematics();
  const std::vector<int> arm = right_arm(km);
  // A reachable target: the hand at shoulder flexion 60 deg, elbow 45 deg.
  VecX goal = body.neutral;
  goal[arm[0]] = 60 * deg;
  goal[arm[3]] = 45 * deg;
  KinematicData kin(km);
  forward_kinematics(km, kin, goal);
  PlanProblem p;
  p.world = &world;
  // Standing, the elbow a little bent: a straight arm is a singular posture, where every
  // single-joint step moves the hand away to first order and the greedy walk stalls at once.
  p.start = body.neutral;
  p.start[arm[3]] = 20 * deg;
  p.goal.target = kin.frames[km.end_effector()].p;
  p.goal.tolerance = 0.01;
  SooOptions o;
  o.step = 0.05;
  o.active_dofs = arm;
  // With a fixed 0.05 rad step the hand moves about 3 cm a step and the greedy walk stalls
  // a few cm short (lattice granularity; plain SOO, measured: 3.6 cm). The automatic step
  // schedule refines the step on each stall and gets there: the foundation's advisors work
  // unchanged on the manikin.
  EXPECT_EQ(plan_soo(p, o, nullptr).status, PlanStatus::stalled);
  StepScheduleAdvisor refine({0.5, 0.25, 0.125});
  const PlanResult r = plan_soo(p, o, &refine);
  EXPECT_EQ(r.status, PlanStatus::reached) << "final distance " << r.final_distance;
  EXPECT_GE(r.stalls.size(), 1u);
  EXPECT_TRUE(r.collision_free);
  std::vector<bool> active(km.num_dof(), false);
  for (int a : arm) active[a] = true;
  for (const VecX& q : r.path) {
    for (int k = 0; k < km.num_dof(); ++k) {
      if (!active[k]) {
        ASSERT_EQ(q[k], p.start[k]) << "joint " << k << " moved";
      }
    }
  }
}

TEST(ManikinReach, RejectsActiveJointsOutOfRange) {
  const Robot body = make_manikin(member_from_description("male P50"));
  CollisionModel world(body, Scene{});
  PlanProblem p;
  p.world = &world;
  p.start = body.neutral;
  SooOptions o;
  o.active_dofs = {28};
  EXPECT_THROW(plan_soo(p, o, nullptr), std::invalid_argument);
}

TEST(ManikinReach, ScenarioPresetAndActiveJoints) {
  const std::string yaml =
      "name: manikin-reach\n"
      "units: {length: cm, angle: deg}\n"
      "robot: {preset: manikin, member: female P50}\n"
      "target: [40, -20, 110]\n"
      "planner: {algorithm: soo, step: 3, active: [right_arm, lumbar_flexion]}\n"
      "interventions:\n"
      "  - {on_stall: 1, set_step: 1.5}\n"
      "  - {on_stall: 2, set_step: 0.75}\n";
  const Scenario s = parse_scenario(yaml, "m.yaml");
  EXPECT_EQ(s.robot.name, "manikin");
  EXPECT_EQ(s.robot.model.num_dof(), 28);
  ASSERT_EQ(s.soo.active_dofs.size(), 8u);
  CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult r = plan_scenario(s, world);
  std::vector<bool> active(28, false);
  for (int a : s.soo.active_dofs) active[a] = true;
  for (const VecX& q : r.path) {
    for (int k = 0; k < 28; ++k) {
      if (!active[k]) {
        ASSERT_EQ(q[k], s.start[k]);
      }
    }
  }
  EXPECT_TRUE(r.collision_free);
  // The escape and RRT-Connect plan over the same joints (tests/test_escape_subset.cpp).
  for (const std::string planner : {"soo-auto", "rrtconnect"}) {
    const PlanResult o = plan_scenario(s, world, planner);
    EXPECT_TRUE(o.collision_free) << planner;
    for (const VecX& q : o.path) {
      for (int k = 0; k < 28; ++k) {
        if (!active[k]) {
          ASSERT_EQ(q[k], s.start[k]) << planner;
        }
      }
    }
  }

  std::string bad = yaml;
  bad.replace(bad.find("right_arm"), 9, "rigth_arm");
  try {
    parse_scenario(bad, "m.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(e.message().find("did you mean 'right_arm'"), std::string::npos) << e.message();
  }
  std::string bad_member = yaml;
  bad_member.replace(bad_member.find("female P50"), 10, "female P500");
  EXPECT_THROW(parse_scenario(bad_member, "m.yaml"), InputError);
}
