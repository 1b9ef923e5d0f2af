// The design paper's cases (examples/paper/), with the outcomes the paper reports.
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include "support.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace manikin;
using manikin::test_support::directed_hausdorff;

namespace {
const std::string dir = std::string(MANIKIN_SOURCE_DIR) + "/examples/paper/";

struct Case {
  Scenario scenario;
  std::unique_ptr<CollisionModel> world;
  explicit Case(const std::string& file, double step = 0.0) : scenario(load_scenario(dir + file)) {
    if (step > 0) scenario.soo.step = step;
    world = std::make_unique<CollisionModel>(scenario.robot, scenario.scene, scenario.collision);
  }
  PlanResult plan(const std::string& planner = "") { return plan_scenario(scenario, *world, planner); }
  // Independent dense re-check at the scenario's resolution, on a collision world of its own:
  // every posture at the resolution, no distance shortcut.
  bool dense_free(const PlanResult& r) const {
    CollisionModel fresh(scenario.robot, scenario.scene, scenario.collision);
    CollisionData d(fresh);
    return path_is_free(fresh, d, r.path);
  }
};


void expect_reached(Case& c, const PlanResult& r) {
  EXPECT_EQ(r.status, PlanStatus::reached) << c.scenario.name << " with " << r.planner;
  EXPECT_LE(r.final_distance, c.scenario.tolerance);
  EXPECT_TRUE(r.collision_free);
  EXPECT_TRUE(c.dense_free(r));
}
}  // namespace

TEST(PaperCases, ThreeScarasReachByDifferentPaths) {
  std::vector<std::vector<Vec3>> traces;
  for (const char* f : {"scara-three-arms-a.yaml", "scara-three-arms-b.yaml", "scara-three-arms-c.yaml"}) {
    Case c(f);
    ASSERT_EQ(c.scenario.scene.obstacles.size(), 3u);  // two triangles and a block
    const PlanResult r = c.plan();
    expect_reached(c, r);
    EXPECT_TRUE(r.stalls.empty());
    traces.push_back(r.end_effector);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        EXPECT_GT(directed_hausdorff(traces[i], traces[j]), 0.03) << i << " vs " << j;
      }
    }
  }
}

TEST(PaperCases, ObstaclesObstructTheDirectPath) {
  // Without the obstacles each SCARA takes another path: the scene matters.
  for (const char* f : {"scara-three-arms-a.yaml", "scara-three-arms-b.yaml", "scara-three-arms-c.yaml"}) {
    Case c(f);
    const PlanResult with = c.plan();
    CollisionModel empty(c.scenario.robot, Scene{}, c.scenario.collision);
    const PlanResult without = plan_scenario(c.scenario, empty, "soo");
    EXPECT_GT(directed_hausdorff(with.end_effector, without.end_effector), 0.005) << f;
  }
}

TEST(PaperCases, Fig11StepTooSmallStallsInLocalMinimum) {
  Case c("scara-local-minimum.yaml");
  ASSERT_NEAR(c.scenario.soo.step, 0.08, 1e-12);
  const PlanResult r = c.plan();
  EXPECT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].kind, StallKind::repeated_posture);
  EXPECT_GT(r.final_distance, 0.10);  // trapped in front of the obstacles, not near the target
  EXPECT_TRUE(r.collision_free);
}

TEST(PaperCases, Fig12LargerStepPasses) {
  Case c("scara-local-minimum.yaml", 0.1);
  const PlanResult r = c.plan();
  expect_reached(c, r);
  EXPECT_TRUE(r.stalls.empty());
  // It passes the obstacles with room to spare: no corner grazed even at a quarter of the
  // resolution.
  CollisionOptions fine = c.scenario.collision;
  fine.resolution *= 0.25;
  CollisionModel world(c.scenario.robot, c.scenario.scene, fine);
  CollisionData data(world);
  EXPECT_TRUE(path_is_free(world, data, r.path));
}

TEST(PaperCases, Fig11ScriptedGuideReaches) {
  Case c("scara-local-minimum-scripted.yaml");
  const PlanResult r = c.plan();
  expect_reached(c, r);
  ASSERT_GE(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].source, "script");
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::follow_points);
}

TEST(PaperCases, Fig14DefaultStepIsLockedInTheConcavity) {
  Case c("arm3dof-concave.yaml");
  ASSERT_NEAR(c.scenario.soo.step, 0.1, 1e-12);
  const PlanResult r = c.plan();
  EXPECT_EQ(r.status, PlanStatus::stalled);
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].kind, StallKind::repeated_posture);
  EXPECT_TRUE(r.collision_free);
  // The hand is wedged in the V: close to both of its triangles at once (within the
  // forearm's radius plus 1.5 cm of each plate's mid-surface).
  ASSERT_EQ(c.scenario.scene.obstacles.size(), 2u);
  const Vec3 hand = r.end_effector.back();
  for (const Obstacle& o : c.scenario.scene.obstacles) {
    // Mid-surface of the prism: the mean of its two faces' vertices.
    const Vec3 a = 0.5 * (o.vertices[0] + o.vertices[3]), b = 0.5 * (o.vertices[1] + o.vertices[4]),
               cc = 0.5 * (o.vertices[2] + o.vertices[5]);
    double best = 1e9;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; i + j <= 200; ++j)
        best = std::min(best, (a + (b - a) * (i / 200.0) + (cc - a) * (j / 200.0) - hand).norm());
    EXPECT_LT(best, 0.025 + 0.015) << o.name << " is " << best << " m from the hand";
  }
  EXPECT_GT(r.final_distance, 0.10);
}

TEST(PaperCases, Fig15SmallerStepEscapes) {
  Case c("arm3dof-concave.yaml", 0.06);
  const PlanResult r = c.plan();
  expect_reached(c, r);
  EXPECT_TRUE(r.stalls.empty());
}

TEST(PaperCases, Fig15ScriptedStepChangeReaches) {
  Case c("arm3dof-concave-scripted.yaml");
  const PlanResult r = c.plan();
  expect_reached(c, r);
  ASSERT_EQ(r.stalls.size(), 1u);
  EXPECT_EQ(r.stalls[0].intervention, Intervention::Kind::set_step);
  EXPECT_NEAR(r.step, 0.06, 1e-12);
}

TEST(PaperCases, AutomaticEscapeSolvesEveryCaseWithoutScripts) {
  for (const char* f : {"scara-three-arms-a.yaml", "scara-three-arms-b.yaml", "scara-three-arms-c.yaml",
                        "scara-local-minimum.yaml", "arm3dof-concave.yaml"}) {
    Case c(f);
    ASSERT_TRUE(c.scenario.interventions.empty()) << f;
    const PlanResult r = c.plan("soo-auto");
    expect_reached(c, r);
    for (const StallRecord& s : r.stalls) EXPECT_NE(s.source, "script");
  }
}

TEST(PaperCases, RrtConnectBaselineReaches) {
  for (const char* f : {"scara-local-minimum.yaml", "arm3dof-concave.yaml"}) {
    Case c(f);
    const PlanResult r = c.plan("rrtconnect");
    expect_reached(c, r);
  }
}
