// Members, strategies and plans in parallel on one shared scene: the same answers as serial,
// and (under ThreadSanitizer, `make tsan`) no data race. The suites named Threads* are the
// ones the ThreadSanitizer build runs.
#include "manikin/accessibility.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace manikin;

namespace {

// An example with budgets so large that no outcome depends on the machine's speed (the
// ThreadSanitizer build runs these tests 5 to 20 times slower).
Scenario example(const std::string& path) {
  Scenario s = load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/" + path);
  s.escape.time_limit = 120.0;
  s.rrt.time_limit = 120.0;
  return s;
}

void expect_same_plan(const PlanResult& a, const PlanResult& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.final_distance, b.final_distance) << what;
  EXPECT_EQ(a.path, b.path) << what;
  EXPECT_EQ(a.collision_free, b.collision_free) << what;
  ASSERT_EQ(a.stalls.size(), b.stalls.size()) << what;
}

}  // namespace

// SOO from four threads at once on one collision world (one CollisionModel, one shared
// scene geometry), each with its own planner: the serial answers.
TEST(ThreadsPlanning, SooOnOneWorldFromFourThreads) {
  const Scenario s = example("maintenance/housing-male-p50-guide.yaml");
  const auto scene = make_scene_geometry(s.scene);
  const auto world = make_world(s, scene);
  const PlanResult serial = plan_scenario(s, *world);
  std::vector<PlanResult> got(4);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i) threads.emplace_back([&, i] { got[i] = plan_scenario(s, *world); });
  for (std::thread& t : threads) t.join();
  for (size_t i = 0; i < got.size(); ++i) expect_same_plan(got[i], serial, "thread " + std::to_string(i));
}

// The population in parallel gives the rows of a serial run, in order.
TEST(ThreadsPlanning, PopulationParallelEqualsSerial) {
  const Scenario s = example("office/mouse-female-p5.yaml");
  const std::vector<std::string> members = {"female P5", "female P95", "male P5", "male P95"};
  const auto scene = make_scene_geometry(s.scene);
  const std::vector<MemberPlan> serial = plan_population(s, members, scene, 1);
  const std::vector<MemberPlan> parallel = plan_population(s, members, scene, 4);
  ASSERT_EQ(serial.size(), members.size());
  ASSERT_EQ(parallel.size(), members.size());
  for (size_t i = 0; i < members.size(); ++i) {
    EXPECT_EQ(parallel[i].member, members[i]);
    EXPECT_EQ(parallel[i].planner, serial[i].planner);
    EXPECT_EQ(parallel[i].reached(), serial[i].reached());
    expect_same_plan(parallel[i].plan, serial[i].plan, members[i]);
  }
}

// The accessibility count's strategies in parallel: the same solutions, clusters and N.
TEST(ThreadsPlanning, AccessibilityParallelEqualsSerial) {
  const Scenario s = example("office/mouse-female-p5.yaml");
  AccessibilityOptions o;
  o.step_factors = {1.0, 0.5};
  o.escape_seeds = 2;
  o.rrt_seeds = 2;
  o.members = {"female P5", "male P95"};
  o.threads = 1;
  const AccessibilityResult serial = evaluate_accessibility(s, 0, VecX(), o);
  o.threads = 4;
  const AccessibilityResult parallel = evaluate_accessibility(s, 0, VecX(), o);
  ASSERT_EQ(parallel.solutions.size(), serial.solutions.size());
  for (size_t i = 0; i < serial.solutions.size(); ++i) {
    EXPECT_EQ(parallel.solutions[i].strategy, serial.solutions[i].strategy);
    EXPECT_EQ(parallel.solutions[i].status, serial.solutions[i].status) << serial.solutions[i].strategy;
    EXPECT_EQ(parallel.solutions[i].final_distance, serial.solutions[i].final_distance) << serial.solutions[i].strategy;
    EXPECT_EQ(parallel.solutions[i].path_length, serial.solutions[i].path_length) << serial.solutions[i].strategy;
    EXPECT_EQ(parallel.solutions[i].cluster, serial.solutions[i].cluster) << serial.solutions[i].strategy;
  }
  EXPECT_EQ(parallel.distinct, serial.distinct);
  EXPECT_EQ(parallel.reached, serial.reached);
  ASSERT_EQ(parallel.members.size(), 2u);
  EXPECT_EQ(parallel.population_share, serial.population_share);
}

// Members of a population share the scene geometry: a member's world built on it answers as
// one built with its own copy of the scene.
TEST(ThreadsPlanning, SharedSceneGivesTheSameWorld) {
  const Scenario base = example("office/mouse-female-p5.yaml");
  const auto scene = make_scene_geometry(base.scene);
  for (const std::string who : {"female P5", "male P95"}) {
    const Scenario s = scenario_for_member(base, who);
    const auto shared = make_world(s, scene);
    CollisionModel own(s.robot, s.scene, s.collision);
    EXPECT_EQ(&shared->scene_geometry()->scene(), &scene->scene());
    expect_same_plan(plan_scenario(s, *shared), plan_scenario(s, own), who);
  }
}
