// Motion a person would make (issue 9): the discomfort function, SOO's comfort objective on
// the shipped examples against the paper's distance rule, comfortable goal postures, the
// escape's one budget per plan, a start fitted to each member, and what a colliding start
// collides with.
#include "manikin/advisor.hpp"
#include "manikin/comfort.hpp"
#include "manikin/manikin.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"
#include "manikin/text.hpp"

#include <gtest/gtest.h>

#include "sanitizer_skip.hpp"

#include <cmath>
#include <filesystem>

using namespace manikin;

namespace {

const std::string root = MANIKIN_SOURCE_DIR;
constexpr double deg = pi / 180.0;

bool have_shared_data() { return std::filesystem::exists(root + "/../shared/data/scenes"); }

struct ExampleRun {
  Scenario s;
  PlanResult r;
  ExampleRun(const std::string& file, SooObjective objective) : s(load_scenario(root + "/" + file)) {
    s.soo.objective = objective;
    const CollisionModel world(s.robot, s.scene, s.collision);
    r = plan_scenario(s, world);
  }
  double dof(const std::string& name) const { return r.path.back()[s.robot.model.dof_index(name)]; }
  // Joints the plan moved that end within 3 deg of a limit.
  std::vector<std::string> moved_near_limit() const {
    std::vector<std::string> out;
    for (int d : moved_joints_near_limit(s.robot.model, r.path.front(), r.path.back()))
      out.push_back(s.robot.model.dof_names()[static_cast<size_t>(d)]);
    return out;
  }
};

}  // namespace

TEST(Discomfort, ZeroAtNeutralAndAWallAtTheLimits) {
  const Robot m = make_manikin(member_from_description("female P50"));
  const KinematicModel& km = m.model;
  const ComfortModel c = manikin_comfort(km, false);
  EXPECT_NEAR(discomfort(km, c, c.neutral), 0.0, 1e-3);  // limit terms far from the limits: ~1e-4
  const int bend = km.dof_index("lumbar_lateral_bend");
  VecX q = c.neutral;
  // Marler et al.'s limit term: 1 (times G = 1e6) at the limit, under 0.002 G a tenth of the
  // range away, nothing a third of the range away; the quadratic term grows from neutral.
  q[bend] = km.upper_limits()[bend];
  EXPECT_NEAR(joint_discomfort(km, c, q, bend), 30.0 * 0.25 + 1e6, 2.0);
  q[bend] = km.upper_limits()[bend] - 0.1 * comfort_range(km, bend);
  EXPECT_LT(joint_discomfort(km, c, q, bend), 30.0 + 0.002 * 1e6);
  q[bend] = 10 * deg;
  const double ten = joint_discomfort(km, c, q, bend);
  q[bend] = 20 * deg;
  EXPECT_NEAR(joint_discomfort(km, c, q, bend), 4.0 * ten, 1e-6);
  // A straight knee is where a standing person rests: no limit term there.
  const int knee = km.dof_index("r_knee_flexion");
  EXPECT_EQ(c.neutral[knee], 0.0);
  EXPECT_NEAR(joint_discomfort(km, c, c.neutral, knee), 0.0, 1e-12);
  // Recruitment: the trunk costs more than the arm, the legs more than the trunk.
  EXPECT_GT(c.weight[km.dof_index("lumbar_flexion")], c.weight[km.dof_index("r_shoulder_flexion")]);
  EXPECT_GT(c.weight[km.dof_index("r_hip_flexion")], c.weight[km.dof_index("lumbar_lateral_bend")]);
  EXPECT_GT(manikin_comfort(km, true).weight[knee], c.weight[knee]);
}

// Every office, kitchen and maintenance example its planner reaches with both objectives: the
// comfort objective's final posture is no less comfortable than the paper's rule's, and no
// joint the plan moved ends within 3 deg of its limit.
TEST(ComfortObjective, ExamplesEndMoreComfortablyThanThePapersRule) {
  MANIKIN_SKIP_TIME_BUDGETED_UNDER_SANITIZERS();
  const std::vector<std::string> files = {
      "examples/office/mouse-female-p5.yaml",          "examples/office/mouse-female-p95.yaml",
      "examples/office/screen-female-p5-torso.yaml",   "examples/office/screen-female-p95-arm.yaml",
      "examples/office/sequence-female-p50-sitting.yaml", "examples/maintenance/housing-male-p50-guide.yaml",
      "examples/maintenance/housing-male-p50-auto.yaml", "examples/kitchen/mug-high-shelf-male-p95.yaml"};
  int lower = 0, checked = 0;
  for (const std::string& f : files) {
    if (f.find("kitchen") != std::string::npos && !have_shared_data()) continue;
    ++checked;
    const ExampleRun comfort(f, SooObjective::comfort), distance(f, SooObjective::distance);
    ASSERT_EQ(comfort.r.status, PlanStatus::reached) << f;
    ASSERT_EQ(distance.r.status, PlanStatus::reached) << f;
    EXPECT_TRUE(comfort.r.collision_free) << f;
    EXPECT_LE(comfort.r.final_discomfort, distance.r.final_discomfort + 1e-9) << f;
    lower += comfort.r.final_discomfort < distance.r.final_discomfort - 1e-6;
    EXPECT_TRUE(comfort.moved_near_limit().empty()) << f << ": " << join_words(comfort.moved_near_limit());
    // The trunk neither twists nor bends sideways by 10 deg or more (issue 9's target; the
    // settle on the target, settle_at_goal, brings the trunk up after the greedy walk).
    EXPECT_LT(std::abs(comfort.dof("lumbar_rotation")), 10 * deg) << f;
    EXPECT_LT(std::abs(comfort.dof("lumbar_lateral_bend")), 10 * deg) << f;
  }
  EXPECT_EQ(lower, checked);  // strictly lower on every one
}

TEST(ComfortObjective, TheP5WomanTakesTheMouseLeaningLessThanWithThePapersRule) {
  const ExampleRun comfort("examples/office/mouse-female-p5.yaml", SooObjective::comfort);
  const ExampleRun distance("examples/office/mouse-female-p5.yaml", SooObjective::distance);
  ASSERT_EQ(comfort.r.status, PlanStatus::reached);
  // The paper's rule leans her 16.5 deg sideways with the wrist 3 deg from its limit; the
  // comfort walk lifts the hand over the desk's edge with the trunk too (12 deg), and then
  // settles on the mouse, the hand kept there, the trunk upright.
  EXPECT_LT(std::abs(comfort.dof("lumbar_lateral_bend")), std::abs(distance.dof("lumbar_lateral_bend")));
  EXPECT_LT(std::abs(comfort.dof("lumbar_lateral_bend")), 3 * deg);
  ASSERT_EQ(comfort.r.tasks.size(), 1u);
  EXPECT_GE(comfort.r.tasks[0].settle_waypoints, 1);
  EXPECT_EQ(distance.r.tasks[0].settle_waypoints, 0);  // the paper's rule does not settle
  EXPECT_LT(comfort.r.final_discomfort, 0.01 * distance.r.final_discomfort);
  // Recruitment: the arm moves before the trunk.
  const KinematicModel& km = comfort.s.robot.model;
  const std::vector<std::string> names = km.dof_names();
  int first_arm = -1, first_trunk = -1;
  for (size_t i = 1; i < comfort.r.path.size(); ++i)
    for (int d = 0; d < km.num_dof(); ++d)
      if (comfort.r.path[i][d] != comfort.r.path[i - 1][d]) {
        const std::string& n = names[static_cast<size_t>(d)];
        if (n.rfind("lumbar", 0) == 0 && first_trunk < 0) first_trunk = static_cast<int>(i);
        if (n.rfind("r_shoulder", 0) == 0 && first_arm < 0) first_arm = static_cast<int>(i);
      }
  ASSERT_GT(first_arm, 0);
  EXPECT_GT(first_trunk, first_arm + 5);
}

TEST(ComfortObjective, SeatedLegsStayPut) {
  const ExampleRun r("examples/office/sequence-female-p50-sitting.yaml", SooObjective::comfort);
  ASSERT_EQ(r.r.status, PlanStatus::reached);
  for (const char* j : {"r_hip_flexion", "r_knee_flexion", "l_hip_flexion", "l_knee_flexion", "r_hip_abduction"})
    EXPECT_EQ(r.r.path.back()[r.s.robot.model.dof_index(j)], r.r.path.front()[r.s.robot.model.dof_index(j)]) << j;
  EXPECT_LT(std::abs(r.dof("lumbar_lateral_bend")), 10 * deg);
}

TEST(ComfortObjective, ThePapersCasesKeepTheDistanceRule) {
  const Scenario s = load_scenario(root + "/examples/paper/scara-local-minimum.yaml");
  EXPECT_EQ(s.soo.objective, SooObjective::distance);
  const Scenario office = load_scenario(root + "/examples/office/mouse-female-p5.yaml");
  EXPECT_EQ(office.soo.objective, SooObjective::comfort);
  // Without a comfort model the comfort objective is the distance rule, step for step.
  const CollisionModel world(s.robot, s.scene, s.collision);
  PlanProblem p = make_problem(s, world);
  SooOptions o = s.soo;
  const PlanResult a = plan_soo(p, o, nullptr, {});
  o.objective = SooObjective::comfort;
  const PlanResult b = plan_soo(p, o, nullptr, {});  // p.comfort is empty: nothing to rank by
  EXPECT_EQ(a.path, b.path);
}

TEST(Settle, TheHandStaysOnTheTargetWhileTheTrunkComesUp) {
  // The P5 woman touches the far screen point with the torso free: the greedy walk ends bent
  // 24 deg sideways; the settle brings side bend and twist under 10 deg, every settle move
  // keeping the goal reached (checked here at 200 samples a move, ten times the settle's own)
  // and free of collisions, each waypoint more comfortable than the one before.
  const ExampleRun run("examples/office/screen-female-p5-torso.yaml", SooObjective::comfort);
  ASSERT_EQ(run.r.status, PlanStatus::reached);
  ASSERT_EQ(run.r.tasks.size(), 1u);
  const TaskOutcome& t = run.r.tasks[0];
  ASSERT_GE(t.settle_waypoints, 1);
  const CollisionModel world(run.s.robot, run.s.scene, run.s.collision);
  const PlanProblem p = make_problem(run.s, world, 0);
  const KinematicModel& km = run.s.robot.model;
  KinematicData kin(km);
  const size_t end = static_cast<size_t>(t.last_waypoint), begin = end - static_cast<size_t>(t.settle_waypoints);
  const double bend_before = std::abs(run.r.path[begin][km.dof_index("lumbar_lateral_bend")]);
  EXPECT_GT(bend_before, 15 * deg);  // where the walk left her
  for (size_t i = begin; i < end; ++i) {
    const VecX& a = run.r.path[i];
    const VecX& b = run.r.path[i + 1];
    for (int k = 0; k <= 200; ++k)
      ASSERT_TRUE(goal_error(p, end_effector_frame(p, kin, a + (b - a) * (k / 200.0))).reached) << "move " << i << " sample " << k;
    EXPECT_LT(discomfort(km, p.comfort, b), discomfort(km, p.comfort, a));
  }
  CollisionData data(world);
  EXPECT_TRUE(path_is_free(world, data, {run.r.path.begin() + static_cast<long>(begin), run.r.path.end()}));
  EXPECT_TRUE(run.r.collision_free);
  EXPECT_LT(std::abs(run.dof("lumbar_lateral_bend")), 10 * deg);
  EXPECT_LT(std::abs(run.dof("lumbar_rotation")), 10 * deg);
  // Nothing to settle when the goal is not reached: the start is 60 cm from the point.
  EXPECT_TRUE(settle_at_goal(p, {run.s.start}, run.s.soo.active_dofs).empty());
}

TEST(GoalPostures, TheLeastUncomfortableComeFirst) {
  const Scenario s = load_scenario(root + "/examples/maintenance/housing-male-p50-auto.yaml");
  const CollisionModel world(s.robot, s.scene, s.collision);
  PlanProblem p = make_problem(s, world);
  ASSERT_FALSE(p.comfort.empty());
  const std::vector<int> arm = s.soo.active_dofs;
  const std::vector<VecX> comfy = sample_goal_postures(p, 8, 3, 400, arm);
  ASSERT_GE(comfy.size(), 2u);
  for (size_t i = 1; i < comfy.size(); ++i)
    EXPECT_LE(discomfort(s.robot.model, p.comfort, comfy[i - 1]), discomfort(s.robot.model, p.comfort, comfy[i]));
  PlanProblem plain = p;
  plain.comfort = ComfortModel{};
  const std::vector<VecX> first_found = sample_goal_postures(plain, 8, 3, 400, arm);
  ASSERT_FALSE(first_found.empty());
  double best_plain = std::numeric_limits<double>::infinity();
  for (const VecX& q : first_found) best_plain = std::min(best_plain, discomfort(s.robot.model, p.comfort, q));
  EXPECT_LT(discomfort(s.robot.model, p.comfort, comfy.front()), best_plain);
  EXPECT_TRUE(joints_near_limit(s.robot.model, comfy.front()).size() <= 2u);  // the straight knees only
}

TEST(Escape, OneBudgetForThePlan) {
  // The maintenance stall: the first escape draws on the budget; once it is spent, the next
  // stall is told so instead of getting a fresh second.
  const Scenario s = load_scenario(root + "/examples/maintenance/housing-male-p50.yaml");
  const CollisionModel world(s.robot, s.scene, s.collision);
  const PlanProblem p = make_problem(s, world);
  SooOptions o = s.soo;
  const PlanResult trapped = plan_soo(p, o, nullptr, {});
  ASSERT_EQ(trapped.status, PlanStatus::stalled);
  StallContext ctx;
  ctx.problem = &p;
  ctx.options = &o;
  ctx.posture = trapped.path.back();
  ctx.distance = trapped.final_distance;
  ctx.step = o.step;
  EscapeOptions eo;
  eo.time_limit = 0.002;  // too little for an escape
  EscapeAdvisor tiny(eo);
  const Intervention first = tiny.advise(ctx);
  EXPECT_EQ(first.kind, Intervention::Kind::none);
  EXPECT_GE(tiny.spent_s(), 0.0015);
  const Intervention second = tiny.advise(ctx);
  EXPECT_EQ(second.kind, Intervention::Kind::none);
  EXPECT_NE(second.note.find("budget"), std::string::npos) << second.note;
  eo.time_limit = 5.0;
  EscapeAdvisor enough(eo);
  const Intervention iv = enough.advise(ctx);
  EXPECT_EQ(iv.kind, Intervention::Kind::follow_postures) << iv.note;
  EXPECT_LT(enough.spent_s(), 5.0);
}

TEST(StartFit, EachMemberRestsTheHandsWhereTheIntentSays) {
  const std::string yaml = R"(
name: hands-on-desk
units: {length: cm, angle: deg}
robot: {preset: manikin, member: female P5, stance: sitting, seat_height: 45}
start: {posture: sitting, hands: {right: [35, -20, 75], left: [35, 20, 75]}}
target: [42, -22, 76]
obstacles:
  - {type: box, name: desk, center: [60, 0, 70], size: [40, 120, 4]}
  - {type: box, name: seat, center: [0, 0, 43], size: [45, 45, 4]}
planner: {self_collision: true}
)";
  const Scenario base = parse_scenario(yaml, "hands.yaml");
  for (const std::string member : {"female P5", "female P95", "male P5", "male P95"}) {
    const Scenario s = scenario_for_member(base, member);
    const CollisionModel world(s.robot, s.scene, s.collision);
    CollisionData cd(world);
    EXPECT_FALSE(in_collision(world, cd, s.start)) << member;
    KinematicData kin(s.robot.model);
    forward_kinematics(s.robot.model, kin, s.start);
    const ManikinFrames f = manikin_frames(s.robot.model);
    EXPECT_LT((kin.frames[f.r_hand].p - Vec3(0.35, -0.20, 0.75)).norm(), 0.003) << member;
    EXPECT_LT((kin.frames[f.l_hand].p - Vec3(0.35, 0.20, 0.75)).norm(), 0.003) << member;
    // Seated: the legs and the trunk keep the posture; only the arms were fitted.
    EXPECT_NEAR(s.start[s.robot.model.dof_index("r_knee_flexion")], 90 * deg, 1e-12) << member;
    EXPECT_EQ(s.start[s.robot.model.dof_index("lumbar_flexion")], 0.0) << member;
  }
}

TEST(StartFit, SaysWhatCollidesOrWhatCannotBeReached) {
  const std::string far = R"(
units: {length: cm}
robot: {preset: manikin, member: female P5}
start: {posture: standing, hands: {right: [150, -20, 100]}}
target: [40, -20, 100]
)";
  try {
    parse_scenario(far, "far.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("far.yaml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("right hand of female P5 cannot rest at [150, -20, 100] cm"), std::string::npos)
        << e.what();
  }
  // Joint values that put the forearm into the desk: the error names the parts and the desk.
  const std::string into_desk = R"(
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P95}
start: {posture: standing, r_shoulder_flexion: 60, r_elbow_flexion: 60}
target: [44, -22, 98]
obstacles:
  - {type: box, name: desk, center: [40, 0, 47], size: [60, 120, 94]}
)";
  const Scenario s = parse_scenario(into_desk, "desk.yaml");
  const CollisionModel world(s.robot, s.scene, s.collision);
  try {
    check_scenario_world(s, world);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("desk.yaml:4"), std::string::npos) << m;
    EXPECT_NE(m.find("collides for male P95"), std::string::npos) << m;
    EXPECT_NE(m.find("with obstacle 'desk'"), std::string::npos) << m;
  }
}

TEST(Balance, AStandingMemberKeepsTheCentreOfMassOverTheFeet) {
  Robot m = make_manikin(member_from_description("male P50"));
  place_manikin(m, Vec3::Zero(), 0.0, false);
  const KinematicModel& km = m.model;
  const VecX standing = manikin_posture(km, "standing");
  const Balance upright = manikin_balance(m, standing);
  EXPECT_TRUE(upright.over_feet());
  EXPECT_GT(upright.margin, 0.02);
  // de Leva's centre of mass of a standing man: about 55-57 % of stature above the floor.
  const double stature = member_from_description("male P50").stature;
  EXPECT_NEAR(upright.com.z() / stature, 0.56, 0.03);
  // Bent far forward with the arms out: the centre of mass leaves the feet.
  VecX bent = standing;
  bent[km.dof_index("lumbar_flexion")] = 80 * deg;
  bent[km.dof_index("r_shoulder_flexion")] = 90 * deg;
  bent[km.dof_index("l_shoulder_flexion")] = 90 * deg;
  const Balance leaning = manikin_balance(m, bent);
  EXPECT_GT(leaning.com.x(), upright.com.x() + 0.08);
  EXPECT_LT(leaning.margin, upright.margin);
  // The shipped mouse task: she ends with her weight over her feet.
  const ExampleRun r("examples/office/mouse-female-p5.yaml", SooObjective::comfort);
  EXPECT_TRUE(manikin_balance(r.s.robot, r.r.path.back()).over_feet());
}
