// The SOO planner: the paper's rule, the local-minimum detection and the interventions.
#include "manikin/advisor.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace manikin;

namespace {
constexpr double cm = 0.01;
constexpr double deg = pi / 180;

Robot scara() { return make_scara3r(20 * cm, 20 * cm, 25 * cm, 2 * cm, 2 * cm); }

PlanProblem problem(const CollisionModel& w, const VecX& start, const Vec3& target, double tol = 1 * cm) {
  PlanProblem p;
  p.world = &w;
  p.start = start;
  p.goal.target = target;
  p.goal.tolerance = tol;
  return p;
}

// A wall between the arm and a target behind it: the greedy walk swings the arm clockwise,
// under the wall, and is trapped there with its links against the wall (15 cm short).
Scene wall_scene() {
  Scene s;
  s.obstacles.push_back(make_box("wall", Vec3(-25 * cm, -8 * cm, 0), Vec3(2 * cm, 16 * cm, 10 * cm)));
  return s;
}
}  // namespace

TEST(Soo, ReachesInFreeSpace) {
  CollisionModel w(scara(), Scene{});
  SooOptions o;
  o.step = 0.05;
  const auto r = plan_soo(problem(w, Vec3(-120 * deg, 60 * deg, 60 * deg), Vec3(30 * cm, 25 * cm, 0)), o, nullptr);
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_LE(r.final_distance, 1 * cm);
  EXPECT_TRUE(r.collision_free);
  EXPECT_TRUE(r.stalls.empty());
  EXPECT_EQ(static_cast<int>(r.path.size()), r.iterations + 1);
  EXPECT_EQ(r.path.size(), r.end_effector.size());
}

TEST(Soo, EachStepIsTheClosestFreeCandidate) {
  // Re-derive every step of a run in a cluttered scene: the posture chosen is on the lattice
  // (one joint moved by one step), and no other in-limit, collision-free candidate is closer.
  Scene s;
  s.obstacles.push_back(make_box("block", Vec3(40 * cm, 10 * cm, 0), Vec3(6 * cm, 4 * cm, 4 * cm)));
  s.obstacles.push_back(make_triangle_prism("tri", Vec3(20 * cm, 30 * cm, 0), Vec3(30 * cm, 28 * cm, 0),
                                            Vec3(25 * cm, 36 * cm, 0), 4 * cm));
  CollisionModel w(scara(), s);
  CollisionData data(w);
  SooOptions o;
  o.step = 0.1;
  const PlanProblem p = problem(w, Vec3(-60 * deg, 30 * deg, 30 * deg), Vec3(15 * cm, 45 * cm, 0), 2 * cm);
  const auto r = plan_soo(p, o, nullptr);
  ASSERT_GT(r.iterations, 5);
  KinematicData kin(w.kinematics());
  auto ee_dist = [&](const VecX& q) {
    forward_kinematics(w.kinematics(), kin, q);
    return (kin.frames[3].p - p.goal.target).norm();
  };
  for (int i = 0; i + 1 < static_cast<int>(r.path.size()); ++i) {
    const VecX& q = r.path[i];
    const VecX dq = r.path[i + 1] - q;
    ASSERT_NEAR(dq.cwiseAbs().sum(), o.step, 1e-12) << "step " << i;
    const double chosen = ee_dist(r.path[i + 1]);
    for (int j = 0; j < 3; ++j)
      for (double sgn : {1.0, -1.0}) {
        VecX c = q;
        c[j] += sgn * o.step;
        if (!w.kinematics().within_limits(c) || !motion_is_free(w, data, q, c)) continue;
        EXPECT_GE(ee_dist(c), chosen - 1e-12) << "step " << i << " joint " << j;
      }
  }
}

TEST(Soo, LocalMinimumIsARepeatedPosture) {
  CollisionModel w(make_scara3r(20 * cm, 10 * cm, 20 * cm, 2 * cm, 2 * cm), wall_scene());
  SooOptions o;
  o.step = 0.1;
  const auto r = plan_soo(problem(w, Vec3(0, 0, 0), Vec3(-32 * cm, -3 * cm, 0)), o, nullptr);
  ASSERT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.stalls.size(), 1u);
  const StallRecord& s = r.stalls[0];
  EXPECT_EQ(s.kind, StallKind::repeated_posture);
  EXPECT_EQ(s.iteration, r.iterations);
  ASSERT_GE(s.repeat_of, 0);
  ASSERT_LT(s.repeat_of, s.iteration);
  // The same posture, to rounding (postures are built by adding steps), at both iterations.
  EXPECT_LT((r.path[s.repeat_of] - r.path[s.iteration]).norm(), 1e-12);
  EXPECT_GT(s.distance, 5 * cm);
  EXPECT_TRUE(r.collision_free);
}

TEST(Soo, NoValidCandidateStalls) {
  // Joint limits of +/- 0.05 rad around the start with a 0.1 rad step: every candidate leaves them.
  std::vector<MdhJoint> rows(3);
  for (int j = 0; j < 3; ++j) {
    rows[j].antecedent = j - 1;
    rows[j].d = j == 0 ? 0 : 0.2;
    rows[j].lower = -0.05;
    rows[j].upper = 0.05;
  }
  MdhJoint tool;
  tool.antecedent = 2;
  tool.type = JointType::fixed;
  tool.d = 0.2;
  rows.push_back(tool);
  CollisionModel w(make_from_mdh(rows, 0.01), Scene{});
  SooOptions o;
  o.step = 0.1;
  const auto r = plan_soo(problem(w, Vec3(0, 0, 0), Vec3(0, 0.5, 0)), o, nullptr);
  EXPECT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].kind, StallKind::no_valid_candidate);
  EXPECT_EQ(r.iterations, 0);
}

TEST(Soo, IterationLimit) {
  CollisionModel w(scara(), Scene{});
  SooOptions o;
  o.step = 0.01;
  o.max_iterations = 5;
  const auto r = plan_soo(problem(w, Vec3(-120 * deg, 60 * deg, 60 * deg), Vec3(30 * cm, 25 * cm, 0)), o, nullptr);
  EXPECT_EQ(r.status, PlanStatus::limit);
  EXPECT_EQ(r.iterations, 5);
}

TEST(Soo, StartInCollisionIsReported) {
  CollisionModel w(scara(), wall_scene());
  const auto r = plan_soo(problem(w, Vec3(pi, 0, 0), Vec3(0.3, 0.2, 0)), SooOptions{}, nullptr);
  EXPECT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_NE(r.stalls[0].effect.find("start posture"), std::string::npos);
}

TEST(Soo, FullNeighbourhoodReaches) {
  CollisionModel w(scara(), Scene{});
  SooOptions o;
  o.step = 0.05;
  o.full_neighbourhood = true;
  const auto r = plan_soo(problem(w, Vec3(-120 * deg, 60 * deg, 60 * deg), Vec3(30 * cm, 25 * cm, 0)), o, nullptr);
  EXPECT_EQ(r.status, PlanStatus::reached);
  // Some step moved more than one joint.
  bool diagonal = false;
  for (size_t i = 1; i < r.path.size(); ++i)
    if ((r.path[i] - r.path[i - 1]).cwiseAbs().sum() > 1.5 * o.step) diagonal = true;
  EXPECT_TRUE(diagonal);
}

// ---- interventions -----------------------------------------------------------------------

namespace {
struct Fixture {
  CollisionModel w{make_scara3r(20 * cm, 10 * cm, 20 * cm, 2 * cm, 2 * cm), wall_scene()};
  PlanProblem p = problem(w, Vec3(0, 0, 0), Vec3(-32 * cm, -3 * cm, 0));
  SooOptions o;
  Fixture() { o.step = 0.1; }
};
}  // namespace

namespace {
// A joint-space guide that swings the arm back and over the top of the wall.
Intervention over_the_wall() {
  Intervention a;
  a.kind = Intervention::Kind::follow_postures;
  a.postures = {Vec3(90 * deg, 0, 0), Vec3(150 * deg, 0, 0)};
  return a;
}
}  // namespace

TEST(Interventions, FollowPosturesThenContinue) {
  Fixture f;
  ScriptedAdvisor adv({ScriptedAction{1, over_the_wall()}});
  const auto r = plan_soo(f.p, f.o, &adv);
  ASSERT_GE(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::follow_postures);
  EXPECT_EQ(r.stalls[0].source, "script");
  EXPECT_TRUE(r.stalls[0].applied);
  EXPECT_NE(r.stalls[0].effect.find("followed 2 of 2"), std::string::npos);
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
}

TEST(Interventions, GuidePointsAreVisitedInOrder) {
  // Obstacles between the hand and the target (the scene of the paper's Fig 11): SOO at step
  // 0.08 rad stalls in front of them; an end-effector guide of two points on the inner side
  // leads it past, through each point within tolerance, in order, and on to the target.
  Scene s;
  s.obstacles.push_back(make_box("block", Vec3(55 * cm, 25 * cm, 0), Vec3(5 * cm, 4 * cm, 4 * cm),
                                 Eigen::AngleAxisd(-140 * deg, Vec3::UnitZ()).toRotationMatrix()));
  s.obstacles.push_back(make_triangle_prism("triangle", Vec3(43 * cm, 27 * cm, 0), Vec3(54 * cm, 25 * cm, 0),
                                            Vec3(50 * cm, 32 * cm, 0), 4 * cm));
  CollisionModel w(scara(), s);
  const PlanProblem p = problem(w, Vec3(-20 * deg, 30 * deg, 30 * deg), Vec3(40 * cm, 41 * cm, 0), 2 * cm);
  SooOptions o;
  o.step = 0.08;
  ASSERT_EQ(plan_soo(p, o, nullptr).status, PlanStatus::stalled);
  Intervention guide;
  guide.kind = Intervention::Kind::follow_points;
  guide.points = {Vec3(40 * cm, 22 * cm, 0), Vec3(38 * cm, 35 * cm, 0)};
  ScriptedAdvisor adv({ScriptedAction{1, guide}});
  const auto r = plan_soo(p, o, &adv);
  ASSERT_GE(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::follow_points);
  EXPECT_TRUE(r.stalls[0].applied);
  size_t next = 0;
  for (const Vec3& e : r.end_effector)
    if (next < guide.points.size() && (e - guide.points[next]).norm() <= p.goal.tolerance) ++next;
  EXPECT_EQ(next, guide.points.size());
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
}

TEST(Interventions, SetStepIsRecorded) {
  Fixture f;
  Intervention a;
  a.kind = Intervention::Kind::set_step;
  a.step = 0.05;
  ScriptedAdvisor adv({ScriptedAction{1, a}});
  const auto r = plan_soo(f.p, f.o, &adv);
  ASSERT_GE(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::set_step);
  EXPECT_TRUE(r.stalls[0].applied);
  EXPECT_NE(r.stalls[0].effect.find("0.1 -> 0.05"), std::string::npos);
  // Whatever happens next, the run goes on with the new step.
  EXPECT_DOUBLE_EQ(r.step, 0.05);
  EXPECT_GT(r.iterations, r.stalls[0].iteration);
}

TEST(Interventions, RejectedPostureStopsTheRun) {
  Fixture f;
  Intervention a;
  a.kind = Intervention::Kind::set_posture;
  a.posture = Vec3(pi, 0, 0);  // through the wall
  ScriptedAdvisor adv({ScriptedAction{1, a}});
  const auto r = plan_soo(f.p, f.o, &adv);
  EXPECT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_FALSE(r.stalls[0].applied);
  EXPECT_NE(r.stalls[0].effect.find("rejected"), std::string::npos);
}

TEST(Interventions, StepScheduleAndChain) {
  StepScheduleAdvisor sched({0.5, 2.0});
  StallContext ctx;
  ctx.step = 0.1;
  ctx.stall_index = 1;
  auto a = sched.advise(ctx);
  EXPECT_EQ(a.kind, Intervention::Kind::set_step);
  EXPECT_DOUBLE_EQ(a.step, 0.05);
  ctx.step = 0.05;
  EXPECT_DOUBLE_EQ(sched.advise(ctx).step, 0.2);  // factors apply to the first step seen
  EXPECT_EQ(sched.advise(ctx).kind, Intervention::Kind::none);

  ChainAdvisor chain;
  chain.add(std::make_unique<ScriptedAdvisor>(std::vector<ScriptedAction>{}));
  chain.add(std::make_unique<StepScheduleAdvisor>(std::vector<double>{0.5}));
  EXPECT_EQ(chain.name(), "script+step-schedule");
  ctx.step = 0.1;
  const auto c = chain.advise(ctx);
  EXPECT_EQ(c.kind, Intervention::Kind::set_step);
  EXPECT_EQ(c.source, "step-schedule");
}

TEST(Interventions, MaxStallsBoundsTheRun) {
  Fixture f;
  f.o.max_stalls = 3;
  StepScheduleAdvisor sched({1.0, 1.0, 1.0, 1.0, 1.0, 1.0});  // never helps
  const auto r = plan_soo(f.p, f.o, &sched);
  EXPECT_EQ(r.status, PlanStatus::stalled);
  EXPECT_LE(r.stalls.size(), 4u);
}
