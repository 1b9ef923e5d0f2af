// The design paper's office case with the virtual human (examples/office/): the P5 and P95
// women take the mouse and touch a far point of the screen.
#include "manikin/manikin.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include "support.hpp"

#include <gtest/gtest.h>

using namespace manikin;
using manikin::test_support::directed_hausdorff;

namespace {
const std::string dir = std::string(MANIKIN_SOURCE_DIR) + "/examples/office/";

struct OfficeRun {
  Scenario s;
  PlanResult r;
  explicit OfficeRun(const std::string& file) : s(load_scenario(dir + file)) {
    CollisionModel world(s.robot, s.scene, s.collision);
    r = plan_scenario(s, world);
  }
};


// How far the target lies beyond the arm's full length from the shoulder (negative: within).
double beyond_arm(const Scenario& s) {
  KinematicData kin(s.robot.model);
  forward_kinematics(s.robot.model, kin, s.start);
  const ManikinFrames f = manikin_frames(s.robot.model);
  const double arm = (kin.frames[f.r_elbow].p - kin.frames[f.r_shoulder].p).norm() +
                     (kin.frames[f.r_wrist].p - kin.frames[f.r_elbow].p).norm() +
                     (kin.frames[f.r_hand].p - kin.frames[f.r_wrist].p).norm();
  return (s.target - kin.frames[f.r_shoulder].p).norm() - arm;
}
}  // namespace

TEST(Office, BothWomenTakeTheMouseByDifferentPaths) {
  const OfficeRun p5("mouse-female-p5.yaml"), p95("mouse-female-p95.yaml");
  for (const OfficeRun* r : {&p5, &p95}) {
    EXPECT_EQ(r->r.status, PlanStatus::reached) << r->s.name;
    EXPECT_TRUE(r->r.collision_free) << r->s.name;
  }
  EXPECT_GT(directed_hausdorff(p5.r.end_effector, p95.r.end_effector), 0.02);
}

TEST(Office, TheP5WomanNeedsTheTorsoForTheFarScreenPoint) {
  const OfficeRun arm("screen-female-p5-arm.yaml"), torso("screen-female-p5-torso.yaml");
  // With the arm alone she fails, and the reason is reach: the point lies beyond her arm's
  // full length from the shoulder.
  EXPECT_EQ(arm.r.status, PlanStatus::stalled);
  EXPECT_GT(beyond_arm(arm.s), 0.03);
  EXPECT_EQ(torso.r.status, PlanStatus::reached);
  EXPECT_TRUE(torso.r.collision_free);
}

TEST(Office, TheP95WomanReachesTheScreenWithTheArmAlone) {
  const OfficeRun arm("screen-female-p95-arm.yaml");
  EXPECT_LT(beyond_arm(arm.s), 0.0);
  EXPECT_EQ(arm.r.status, PlanStatus::reached);
  EXPECT_TRUE(arm.r.collision_free);
}
