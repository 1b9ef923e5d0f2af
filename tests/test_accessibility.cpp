// Accessibility: distinct solutions (N) and the share of a population that reaches.
#include "manikin/scenario_file.hpp"
#include "manikin/accessibility.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

using namespace manikin;

namespace {
Scenario example(const std::string& rel) { return load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/" + rel); }
}  // namespace

TEST(Accessibility, RepeatedStrategiesAreOneSolution) {
  // The same deterministic strategy twice gives two reaching solutions, one distinct.
  const Scenario s = example("paper/scara-three-arms-a.yaml");
  AccessibilityOptions o;
  o.step_factors = {1.0, 1.0};
  o.escape_seeds = 0;
  o.rrt_seeds = 0;
  const AccessibilityResult a = evaluate_accessibility(s, 0, VecX(), o);
  ASSERT_EQ(a.solutions.size(), 2u);
  EXPECT_EQ(a.reached, 2);
  EXPECT_EQ(a.distinct, 1);
  EXPECT_EQ(a.solutions[0].cluster, 0);
  EXPECT_EQ(a.solutions[1].cluster, 0);
  EXPECT_GT(a.solutions[0].path_length, 0.1);
}

// Where plain SOO at the scenario's step never stalls (the P5 woman's mouse), each soo-auto
// seed takes that run's result rather than repeating it: the outcomes are those of a soo-auto
// run of the task itself, computed here, and of the plain run.
TEST(Accessibility, SooAutoWithoutAStallIsThePlainRunsResult) {
  const Scenario s = example("office/mouse-female-p5.yaml");
  AccessibilityOptions o;
  o.step_factors = {1.0, 0.5};
  o.escape_seeds = 2;
  o.rrt_seeds = 0;
  o.add_torso = false;
  const AccessibilityResult a = evaluate_accessibility(s, 0, VecX(), o);
  ASSERT_EQ(a.solutions.size(), 4u);
  Scenario one = s;
  one.tasks = {s.tasks.front()};
  const CollisionModel world(one.robot, one.scene, one.collision);
  RunOptions ro;
  ro.planner = "soo";
  ro.diagnose = false;
  const PlanResult plain = plan_scenario(one, world, ro);
  ASSERT_TRUE(plain.stalls.empty()) << "the example's plain SOO now stalls: pick another";
  ro.planner = "soo-auto";
  const PlanResult autorun = plan_scenario(one, world, ro);
  ASSERT_EQ(autorun.status, PlanStatus::reached);
  for (const size_t k : {2u, 3u}) {
    const AccessSolution& sol = a.solutions[k];
    SCOPED_TRACE(sol.strategy);
    EXPECT_EQ(sol.strategy.rfind("soo-auto seed", 0), 0u);
    EXPECT_EQ(sol.status, autorun.status);
    EXPECT_EQ(sol.collision_free, autorun.collision_free);
    EXPECT_EQ(sol.final_distance, autorun.final_distance);  // the same bits
    EXPECT_EQ(sol.final_distance, a.solutions[0].final_distance);
    EXPECT_EQ(sol.path_length, a.solutions[0].path_length);
    EXPECT_EQ(sol.cluster, a.solutions[0].cluster);
  }
}

TEST(Accessibility, TheHousingIsReachedOnlyWithHelp) {
  // The maintenance housing: plain SOO stalls at every step; the escape and RRT-Connect get
  // through (and the torso adds solutions).
  const Scenario s = example("maintenance/housing-male-p50.yaml");
  AccessibilityOptions o;
  o.step_factors = {1.0, 0.5};
  o.escape_seeds = 2;
  o.rrt_seeds = 2;
  const AccessibilityResult a = evaluate_accessibility(s, 0, VecX(), o);
  int plain_reached = 0, helped = 0, clusters = 0;
  for (const AccessSolution& sol : a.solutions) {
    const bool reached = sol.status == PlanStatus::reached && sol.collision_free;
    if (sol.strategy.rfind("soo step", 0) == 0 && sol.strategy.find("[7 joints") != std::string::npos) plain_reached += reached;
    if (sol.strategy.rfind("soo step", 0) != 0) helped += reached;
    if (reached) {
      EXPECT_GE(sol.cluster, 0);
      clusters = std::max(clusters, sol.cluster + 1);
    } else {
      EXPECT_EQ(sol.cluster, -1);
    }
  }
  EXPECT_EQ(plain_reached, 0);  // the arm alone, greedy: trapped under the opening
  EXPECT_GE(helped, 2);
  EXPECT_GE(a.distinct, 1);
  EXPECT_EQ(a.distinct, clusters);
  EXPECT_LE(a.distinct, a.reached);
}

TEST(Accessibility, ShareOfThePopulationThatReaches) {
  // The far screen point with the arm alone: out of reach for the small woman, in reach for
  // the tall one.
  const Scenario s = example("office/screen-female-p5-arm.yaml");
  AccessibilityOptions o;
  o.step_factors = {1.0};
  o.escape_seeds = 0;
  o.rrt_seeds = 0;
  o.add_torso = false;
  o.members = {"female P5", "female P95", "male P95"};
  const AccessibilityResult a = evaluate_accessibility(s, 0, VecX(), o);
  ASSERT_EQ(a.members.size(), 3u);
  EXPECT_FALSE(a.members[0].reached);
  EXPECT_TRUE(a.members[1].reached);
  EXPECT_TRUE(a.members[2].reached);
  EXPECT_NEAR(a.population_share, 2.0 / 3.0, 1e-12);
  EXPECT_GT(a.members[2].stature, a.members[0].stature);
  EXPECT_THROW(evaluate_accessibility(example("paper/scara-three-arms-a.yaml"), 0, VecX(), o), InputError);
}
