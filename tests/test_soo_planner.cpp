// The resumable SOO planner driven by hand, as the studio and a motion-capture stream will
// drive it: step, stall, answer later (from another thread), resume, observe, cancel.
#include "manikin/advisor.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

using namespace manikin;

namespace {

using Clock = std::chrono::steady_clock;
constexpr double cm = 0.01;
constexpr double deg = pi / 180;

struct Maintenance {
  Scenario s;
  std::unique_ptr<CollisionModel> world;
  PlanProblem problem;
  SooOptions options;
};

Maintenance maintenance(const std::string& name) {
  Maintenance m{load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/maintenance/" + name + ".yaml"), nullptr, {}, {}};
  m.world = std::make_unique<CollisionModel>(m.s.robot, m.s.scene, m.s.collision);
  m.problem = make_problem(m.s, *m.world, 0);
  m.options = m.s.soo;
  m.options.active_dofs = m.s.tasks.front().active_dofs;
  return m;
}

Intervention guide_point(const Vec3& p) {
  Intervention i;
  i.kind = Intervention::Kind::follow_points;
  i.points = {p};
  i.source = "person";
  return i;
}

}  // namespace

// The scripted guide of the maintenance example given by a person instead: the planner stops
// at the first stall and waits; the person gives the first guide point, and several seconds
// later, from another thread, the second; the planner resumes and reaches, on exactly the
// path of the scripted run.
TEST(ThreadsSooPlanner, PersonAnswersTheMaintenanceStallLaterFromAnotherThread) {
  const Maintenance m = maintenance("housing-male-p50-guide");
  ASSERT_EQ(m.s.interventions.size(), 1u);
  const std::vector<Vec3> points = m.s.interventions.front().action.points;
  ASSERT_EQ(points.size(), 2u);
  const PlanResult scripted = plan_scenario(m.s, *m.world);
  ASSERT_EQ(scripted.status, PlanStatus::reached);

  SooPlanner planner(m.problem, m.options);
  const SooEvent first = planner.run();
  ASSERT_EQ(first.state, SooState::stalled);
  ASSERT_TRUE(first.stall.has_value());
  EXPECT_EQ(first.stall->stall_index, 1);
  EXPECT_EQ(first.stall->iteration, scripted.stalls.front().iteration);
  EXPECT_FALSE(planner.finished());
  // Waiting: running again does nothing until the stall is answered.
  EXPECT_EQ(planner.run().state, SooState::stalled);
  EXPECT_EQ(planner.snapshot().iteration, first.stall->iteration);

  const auto a1 = planner.apply(guide_point(points[0]));
  ASSERT_EQ(a1.size(), 1u);
  EXPECT_TRUE(a1[0].applied) << a1[0].effect;
  const auto t_first = Clock::now();
  std::vector<AppliedIntervention> a2;
  std::thread person([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    a2 = planner.apply(guide_point(points[1]));
  });
  person.join();
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - t_first).count(), 2.5);
  ASSERT_EQ(a2.size(), 1u);
  EXPECT_TRUE(a2[0].applied) << a2[0].effect;
  EXPECT_EQ(planner.snapshot().guide_points_left, 2);

  EXPECT_EQ(planner.run().state, SooState::reached);
  PlanResult r = planner.finish();
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_EQ(r.iterations, scripted.iterations);
  // plan_scenario then settles on the target (the comfort objective): the same settle here.
  ASSERT_EQ(m.options.objective, SooObjective::comfort);
  const std::vector<VecX> settle = settle_at_goal(m.problem, r.path, m.options.active_dofs);
  EXPECT_GT(settle.size(), 0u);
  EXPECT_EQ(static_cast<int>(settle.size()), scripted.tasks.front().settle_waypoints);
  r.path.insert(r.path.end(), settle.begin(), settle.end());
  finish_result(m.problem, r);
  EXPECT_EQ(r.final_distance, scripted.final_distance);
  EXPECT_EQ(r.stall_count, 1);  // one stall, answered in two parts
  ASSERT_EQ(r.stalls.size(), 2u);
  for (const StallRecord& rec : r.stalls) {
    EXPECT_EQ(rec.stall, 1);
    EXPECT_EQ(rec.intervention, Intervention::Kind::follow_points);
    EXPECT_EQ(rec.source, "person");
    EXPECT_EQ(rec.iteration, scripted.stalls.front().iteration);
  }
  ASSERT_EQ(r.path.size(), scripted.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) ASSERT_EQ(r.path[i], scripted.path[i]) << "waypoint " << i;
  EXPECT_TRUE(r.collision_free);
}

// Stepping one iteration at a time walks exactly the path of one uninterrupted run.
TEST(SooPlanner, StepByStepEqualsOneRun) {
  const Maintenance m = maintenance("housing-male-p50");
  SooPlanner whole(m.problem, m.options);
  whole.run();
  SooPlanner stepped(m.problem, m.options);
  int calls = 0;
  while (stepped.state() == SooState::iterating) {
    const SooEvent e = stepped.step(1);
    ++calls;
    if (e.state == SooState::iterating) {
      EXPECT_EQ(stepped.snapshot().iteration, calls);
    }
  }
  EXPECT_EQ(stepped.state(), SooState::stalled);
  EXPECT_EQ(stepped.result().path, whole.result().path);
  EXPECT_EQ(stepped.snapshot().posture, whole.snapshot().posture);
  // No help: the stall ends the plan, as plan_soo without an advisor.
  stepped.decline();
  EXPECT_TRUE(stepped.finished());
  const PlanResult r = stepped.finish();
  const PlanResult closed = plan_soo(m.problem, m.options, nullptr);
  EXPECT_EQ(r.status, PlanStatus::stalled);
  EXPECT_EQ(r.path, closed.path);
  ASSERT_EQ(r.stalls.size(), closed.stalls.size());
  EXPECT_EQ(r.stalls[0].effect, closed.stalls[0].effect);
}

// Several interventions as one answer: a new step and a guide point together, each recorded;
// a rejected one says why and does not stop the others.
TEST(SooPlanner, OneAnswerWithSeveralInterventions) {
  const Maintenance m = maintenance("housing-male-p50");
  SooPlanner planner(m.problem, m.options);
  ASSERT_EQ(planner.run().state, SooState::stalled);
  Intervention bad;
  bad.kind = Intervention::Kind::set_posture;
  bad.posture = VecX::Zero(3);  // the wrong size
  Intervention step;
  step.kind = Intervention::Kind::set_step;
  step.step = 2 * deg;
  const std::vector<Vec3> points = maintenance("housing-male-p50-guide").s.interventions.front().action.points;
  Intervention guide;
  guide.kind = Intervention::Kind::follow_points;
  guide.points = points;
  const auto out = planner.apply({bad, step, guide});
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FALSE(out[0].applied);
  EXPECT_NE(out[0].effect.find("rejected"), std::string::npos);
  EXPECT_TRUE(out[1].applied);
  EXPECT_TRUE(out[2].applied);
  EXPECT_EQ(planner.state(), SooState::iterating);
  EXPECT_DOUBLE_EQ(planner.snapshot().step, 2 * deg);
  planner.run();
  const PlanResult r = planner.finish();
  EXPECT_EQ(r.status, PlanStatus::reached);
  ASSERT_GE(r.stalls.size(), 3u);
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::set_posture);
  EXPECT_FALSE(r.stalls[0].applied);
  EXPECT_EQ(r.stalls[1].intervention, Intervention::Kind::set_step);
  EXPECT_EQ(r.stalls[2].intervention, Intervention::Kind::follow_points);
  EXPECT_TRUE(r.collision_free);
}

// An answer in which nothing applies ends the plan stalled; a finished planner takes nothing.
TEST(SooPlanner, AnAnswerThatHelpsNothingEndsThePlan) {
  const Maintenance m = maintenance("housing-male-p50");
  SooPlanner planner(m.problem, m.options);
  ASSERT_EQ(planner.run().state, SooState::stalled);
  Intervention none;
  none.source = "person";
  none.note = "I cannot see a way in";
  planner.apply(none);
  EXPECT_TRUE(planner.finished());
  EXPECT_EQ(planner.state(), SooState::stalled);
  const auto late = planner.apply(guide_point(Vec3(0.14, -0.2, 1.0)));
  ASSERT_EQ(late.size(), 1u);
  EXPECT_FALSE(late[0].applied);
  const PlanResult r = planner.finish();
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].effect, "I cannot see a way in");
  EXPECT_EQ(r.stalls[0].source, "person");
}

// The observer sees every iteration (or a throttled subset) and every change of state.
TEST(SooPlanner, ObserverStreamsSnapshots) {
  const Maintenance m = maintenance("housing-male-p50");
  SooPlanner planner(m.problem, m.options);
  std::vector<SooSnapshot> seen;
  planner.set_observer([&](const SooSnapshot& s) { seen.push_back(s); });
  planner.run();
  const int iterations = planner.result().iterations;
  ASSERT_GE(static_cast<int>(seen.size()), iterations);
  EXPECT_EQ(seen.back().state, SooState::stalled);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].iteration, seen[i - 1].iteration);
  // The snapshot's hand is the forward kinematics of its posture, and its error the goal's.
  const SooSnapshot& last = seen.back();
  KinematicData kin(m.world->kinematics());
  const Frame& f = end_effector_frame(m.problem, kin, last.posture);
  EXPECT_TRUE(f.p.isApprox(last.end_effector.p));
  EXPECT_DOUBLE_EQ(last.error.distance, goal_error(m.problem, f).distance);

  SooPlanner throttled(m.problem, m.options);
  int calls = 0;
  throttled.set_observer([&](const SooSnapshot&) { ++calls; }, 10.0);
  throttled.run();
  EXPECT_LE(calls, 3);  // the first iteration, maybe one more, and the stall
  EXPECT_GE(calls, 1);
}

// A person's intervention while the planner runs (no stall): recorded as a requested stall.
TEST(SooPlanner, InterveneWithoutAStall) {
  const Maintenance m = maintenance("housing-male-p50");
  SooPlanner planner(m.problem, m.options);
  planner.step(5);
  ASSERT_EQ(planner.state(), SooState::iterating);
  Intervention step;
  step.kind = Intervention::Kind::set_step;
  step.step = 1 * deg;
  step.source = "person";
  const auto out = planner.apply(step);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].applied);
  EXPECT_EQ(planner.state(), SooState::iterating);
  ASSERT_EQ(planner.result().stalls.size(), 1u);
  EXPECT_EQ(planner.result().stalls[0].kind, StallKind::requested);
  EXPECT_EQ(planner.result().stalls[0].iteration, 5);
  EXPECT_EQ(planner.snapshot().stalls, 1);
}

// A cancel flag set by another thread stops a long run within 10 ms.
TEST(ThreadsSooPlanner, CancelFromAnotherThreadWithin10ms) {
  // The SCARA in free space with a tiny step: tens of thousands of iterations to go.
  CollisionModel w(make_scara3r(20 * cm, 20 * cm, 25 * cm, 2 * cm, 2 * cm), Scene{});
  PlanProblem p;
  p.world = &w;
  p.start = Vec3(-120 * deg, 60 * deg, 60 * deg);
  p.goal.target = Vec3(30 * cm, 25 * cm, 0);
  p.goal.tolerance = 0.1 * cm;
  SooOptions o;
  o.step = 1e-5;
  o.max_iterations = 100000000;
  std::atomic<bool> cancel{false};
  Clock::time_point set_at, returned_at;
  SooPlanner planner(p, o);
  std::thread other([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    set_at = Clock::now();
    cancel = true;
  });
  const SooEvent e = planner.run(StopCondition::on_flag(cancel));
  returned_at = Clock::now();
  other.join();
  EXPECT_EQ(e.state, SooState::cancelled);
  const double ms = std::chrono::duration<double, std::milli>(returned_at - set_at).count();
  EXPECT_LT(ms, 10.0) << "the run stopped " << ms << " ms after the flag was set";
  EXPECT_GT(planner.result().iterations, 0);
  const PlanResult r = planner.finish();
  EXPECT_EQ(r.status, PlanStatus::cancelled);
  EXPECT_TRUE(r.collision_free);
}

// plan_soo, RRT-Connect and the escape honour a deadline and a cancel flag too.
TEST(SooPlanner, PlannersHonourTheStopCondition) {
  const Maintenance m = maintenance("housing-male-p50");
  RrtOptions ro;
  ro.time_limit = 30.0;
  ro.active_dofs = m.options.active_dofs;
  // An unreachable target (inside the stand): RRT-Connect would search for 30 s.
  PlanProblem p = m.problem;
  p.goal.target = Vec3(0.445, -0.2, 0.42);
  std::atomic<bool> cancel{false};
  std::thread other([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    cancel = true;
  });
  const auto t0 = Clock::now();
  const PlanResult r = plan_rrtconnect(p, ro, StopCondition::on_flag(cancel));
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  other.join();
  EXPECT_NE(r.status, PlanStatus::reached);
  EXPECT_LT(s, 5.0);

  // soo-auto through plan_scenario with a deadline: stops well before its escapes' budgets.
  Scenario sc = m.s;
  sc.planner = "soo-auto";
  sc.escape.time_limit = 20.0;
  sc.tasks.front().goal.target = p.goal.target;
  RunOptions run;
  run.stop = StopCondition::after(0.3);
  const auto t1 = Clock::now();
  const PlanResult a = plan_scenario(sc, *m.world, run);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t1).count(), 5.0);
  EXPECT_NE(a.status, PlanStatus::reached);
}
