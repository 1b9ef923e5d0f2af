// One visibility evaluation (visibility.hpp): 500 sample points on a component, each ray cast
// from the eyes through Embree against a kitchen-size scene (about 10k triangles) and the
// manikin's 15 body capsules.
//
//   build/bin/bench_visibility [--benchmark_filter=Cached]
//
// The scene is the kitchen of examples/kitchen/mug-lower-shelf-female-p50.yaml (real CAD meshes
// from ../shared/data beside the clone, docs/kitchen.md: 5016 triangles) with a second mug on
// the counter (4740 more): 9756 triangles. Without the shared data a generated scene of the
// same size stands in (boxes for the counter and the cupboard, 38 tessellated balls on the
// counter); the program says which it used. The P50 woman stands at the counter in the
// scenario's start posture (right forearm raised over the counter) with her head bent 40 deg
// to look down at it; the component is the counter (its whole surface, 500 samples).
//
// Cases
//   Cached:      the same posture every time: the rays only (the body is not re-committed);
//                /500/0 with the normal test (back-facing samples cast no ray), /500/1
//                two-sided (all 500 cast), /2000/0 with 2000 samples.
//   NewPosture:  alternating between two postures (neck 40 / 41 deg): forward kinematics, the
//                body's Embree commit and the rays: one frame of a trajectory.
//   Commit:      alternating postures with no samples: the per-posture cost alone.
//   Sample:      drawing the 500 area-weighted samples of the counter.
//   Threads:     Cached/500/0 from 1 and 2 threads at once on the one shared model, each with
//                its own VisibilityData (per thread time; Embree's traversal is read-only).
//   BuildScene:  the VisibilityScene (the obstacles' BVH): once per design.
//   BuildMember: a member's VisibilityModel on the shared scene and one VisibilityData.
//   Build:       a VisibilityModel with a scene of its own (the BVH) and one VisibilityData.
#include "manikin/manikin.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"
#include "manikin/visibility.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

using namespace manikin;

namespace {

struct Kitchen {
  Robot robot;
  Scene scene;
  VecX q;  // looking down at the counter
  VecX q_other;
  std::string source;
};

Kitchen generated_kitchen() {
  Kitchen k;
  k.source = "generated (no ../shared/data)";
  k.robot = make_manikin(member_from_description("female P50"));
  place_manikin(k.robot, Vec3(0.10, 0, 0), 0.0, false);
  k.scene.obstacles.push_back(make_box("counter", Vec3(0.76, 0.09, 0.44), Vec3(0.82, 2.46, 0.88)));
  k.scene.obstacles.push_back(make_box("cupboard", Vec3(0.81, -0.30, 1.68), Vec3(0.72, 1.69, 0.05)));
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  for (int i = 0; i < 38; ++i) {  // 256 triangles each
    obstacle_triangles(make_sphere("ball", Vec3(0.5 + 0.1 * (i % 6), -0.9 + 0.28 * (i / 6), 0.93), 0.04), v, t);
    k.scene.obstacles.push_back(make_mesh("ball" + std::to_string(i), v, t));
  }
  k.q = manikin_posture(k.robot.model, "standing");
  k.q[k.robot.model.dof_of_frame(k.robot.model.frame_index("r_elbow_flexion"))] = 90 * pi / 180;
  return k;
}

Kitchen make_kitchen() {
  Kitchen k;
  try {
    const Scenario s = load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/kitchen/mug-lower-shelf-female-p50.yaml");
    k.robot = s.robot;
    k.scene = s.scene;
    k.q = s.start;
    k.source = "examples/kitchen (shared CAD meshes) + a second mug";
    for (const Obstacle& o : s.scene.obstacles)
      if (o.name == "mug") {
        Obstacle second = o;
        second.name = "mug_on_counter";
        second.pose.translation() = Vec3(0.55, 0.75, 0.88 + 0.05);  // left of the sink
        k.scene.obstacles.push_back(second);
      }
  } catch (const InputError&) {
    k = generated_kitchen();
  }
  const int neck = k.robot.model.dof_of_frame(k.robot.model.frame_index("neck_flexion"));
  k.q[neck] = 40 * pi / 180;
  k.q_other = k.q;
  k.q_other[neck] = 41 * pi / 180;
  return k;
}

const Kitchen& kitchen() {
  static const Kitchen k = make_kitchen();
  return k;
}

struct World {
  VisibilityModel model;
  VisibilityData data;
  World() : model(kitchen().robot, make_visibility_scene(kitchen().scene)), data(model) {}
};

World& world() {
  static World w;
  static bool said = false;
  if (!said) {
    std::printf("scene: %s, %zu obstacles, %lld triangles; body: %zu capsules\n", kitchen().source.c_str(),
                kitchen().scene.obstacles.size(), w.model.triangle_count(), kitchen().robot.links.size());
    said = true;
  }
  return w;
}

// Benchmark 1.7's DoNotOptimize(T&) lets GCC round-trip a double through a general register
// ("+m,r") and corrupts it; the const overload only reads.
void keep(const double& value) { benchmark::DoNotOptimize(value); }

void report(benchmark::State& state, const VisibilityResult& r) {
  state.counters["optimal_pct"] = r.optimal_percent;
  state.counters["acceptable_pct"] = r.acceptable_percent;
  state.counters["scene_pct"] = r.occluded_scene_percent;
  state.counters["body_pct"] = r.occluded_body_percent;
  state.counters["back_pct"] = r.back_face_percent;
}

// Rays actually cast per evaluation (back-facing samples need none).
void count_rays(benchmark::State& state, const VisibilityData& data, long long rays_before) {
  state.counters["rays_per_eval"] =
      static_cast<double>(data.rays - rays_before) / static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
}

// range(0): samples; range(1): 1 = two-sided (no normal test: every sample is cast)
void BM_VisibilityCached(benchmark::State& state) {
  World& w = world();
  const VisibilityTarget t = target_from_obstacle(w.model, "counter", static_cast<int>(state.range(0)), 1);
  VisibilityOptions o;
  o.two_sided = state.range(1) != 0;
  VisibilityResult r = visibility(w.model, w.data, kitchen().q, t, o);
  const long long rays = w.data.rays;
  for (auto _ : state) {
    r = visibility(w.model, w.data, kitchen().q, t, o);
    keep(r.optimal_percent);
  }
  report(state, r);
  count_rays(state, w.data, rays);
}
BENCHMARK(BM_VisibilityCached)->Args({500, 0})->Args({500, 1})->Args({2000, 0})->Unit(benchmark::kMicrosecond);

void BM_VisibilityNewPosture(benchmark::State& state) {
  World& w = world();
  const VisibilityTarget t = target_from_obstacle(w.model, "counter", static_cast<int>(state.range(0)), 1);
  VisibilityResult r;
  bool flip = false;
  const long long commits = w.data.commits, rays = w.data.rays;
  for (auto _ : state) {
    r = visibility(w.model, w.data, flip ? kitchen().q_other : kitchen().q, t);
    flip = !flip;
    keep(r.optimal_percent);
  }
  // every iteration but perhaps the first (the posture the previous run ended in) commits
  if (w.data.commits - commits < static_cast<long long>(state.iterations()) - 1) state.SkipWithError("a posture was not committed");
  report(state, r);
  count_rays(state, w.data, rays);
}
BENCHMARK(BM_VisibilityNewPosture)->Arg(500)->Unit(benchmark::kMicrosecond);

void BM_PostureCommit(benchmark::State& state) {
  World& w = world();
  const VisibilityTarget none = target_from_points({});
  bool flip = false;
  for (auto _ : state) {
    const VisibilityResult r = visibility(w.model, w.data, flip ? kitchen().q_other : kitchen().q, none);
    flip = !flip;
    benchmark::DoNotOptimize(r.samples);
  }
}
BENCHMARK(BM_PostureCommit)->Unit(benchmark::kMicrosecond);

void BM_Sample(benchmark::State& state) {
  World& w = world();
  for (auto _ : state) {
    const VisibilityTarget t = target_from_obstacle(w.model, "counter", 500, 1);
    benchmark::DoNotOptimize(t.points.data());
  }
}
BENCHMARK(BM_Sample)->Unit(benchmark::kMicrosecond);

// Every thread evaluates with a workspace of its own on the one model.
void BM_VisibilityThreads(benchmark::State& state) {
  World& w = world();
  const VisibilityTarget t = target_from_obstacle(w.model, "counter", 500, 1);
  VisibilityData data(w.model);
  VisibilityResult r = visibility(w.model, data, kitchen().q, t);
  for (auto _ : state) {
    r = visibility(w.model, data, kitchen().q, t);
    keep(r.optimal_percent);
  }
  if (state.thread_index() == 0) report(state, r);
}
BENCHMARK(BM_VisibilityThreads)->Threads(1)->Threads(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_BuildScene(benchmark::State& state) {
  for (auto _ : state) {
    const std::shared_ptr<const VisibilityScene> scene = make_visibility_scene(kitchen().scene);
    benchmark::DoNotOptimize(scene.get());
  }
}
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond);

void BM_BuildMember(benchmark::State& state) {
  const std::shared_ptr<const VisibilityScene> scene = world().model.visibility_scene();
  for (auto _ : state) {
    VisibilityModel model(kitchen().robot, scene);
    VisibilityData data(model);
    benchmark::DoNotOptimize(&data);
  }
}
BENCHMARK(BM_BuildMember)->Unit(benchmark::kMicrosecond);

void BM_Build(benchmark::State& state) {
  for (auto _ : state) {
    VisibilityModel model(kitchen().robot, kitchen().scene);
    VisibilityData data(model);
    benchmark::DoNotOptimize(&data);
  }
}
BENCHMARK(BM_Build)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
