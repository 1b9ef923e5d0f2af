// Writes examples/maintenance/housing-demo.trc, the demonstration of the mocap-guided
// maintenance example (housing-male-p50-mocap.yaml):
//   build/bin/gen_mocap_demo [REPO]
// It is not a person's recording: it is made from a known collision-free motion, the plan of
// housing-male-p50-guide.yaml (SOO with the operator's two guide points, which reaches the
// part), timed at 25 Hz (the design paper's capture rate) with half a second of stillness at
// either end, and the 13 markers of the upper_body_13 mapping computed on that body with 1 mm
// of Gaussian noise (seeded, so the file is reproducible). What it tests is the advisor: a
// demonstration, retargeted onto the member, gets the manikin out of the stall.
#include "manikin/collision.hpp"
#include "manikin/mocap.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/retarget.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <cstdio>
#include <fstream>
#include <random>

using namespace manikin;

int main(int argc, char** argv) {
  const std::string repo = argc > 1 ? argv[1] : MANIKIN_SOURCE_DIR;
  const Scenario s = load_scenario(repo + "/examples/maintenance/housing-male-p50-guide.yaml");
  CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult plan = plan_scenario(s, world, "soo");
  if (plan.status != PlanStatus::reached || !plan.collision_free) {
    std::fprintf(stderr, "gen_mocap_demo: the guided plan did not reach collision-free\n");
    return 1;
  }
  // Time the path: equal joint-space arc length per frame, 25 Hz, at most 1.5 deg per frame.
  const double rate = 25.0;
  std::vector<double> arc = {0.0};
  for (std::size_t i = 1; i < plan.path.size(); ++i) arc.push_back(arc.back() + (plan.path[i] - plan.path[i - 1]).norm());
  const int moving = std::max(50, static_cast<int>(std::ceil(arc.back() / (1.5 * pi / 180.0))));
  std::vector<VecX> qs;
  const int still = static_cast<int>(rate / 2);
  for (int k = 0; k < still; ++k) qs.push_back(plan.path.front());
  std::size_t seg = 1;
  for (int k = 0; k <= moving; ++k) {
    const double u = 0.5 - 0.5 * std::cos(pi * k / moving);  // slow in, slow out
    const double a = u * arc.back();
    while (seg + 1 < arc.size() && arc[seg] < a) ++seg;
    const double len = arc[seg] - arc[seg - 1];
    const double t = len > 0 ? std::clamp((a - arc[seg - 1]) / len, 0.0, 1.0) : 1.0;
    qs.push_back(plan.path[seg - 1] + t * (plan.path[seg] - plan.path[seg - 1]));
  }
  for (int k = 0; k < still; ++k) qs.push_back(plan.path.back());

  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  const Member member = member_from_description(s.manikin->member);
  MarkerIk ik(s.robot, mapping, member);
  MarkerTrajectory t;
  t.file = "housing-demo.trc";
  t.rate = rate;
  for (const MarkerPoint& p : mapping.points) t.labels.push_back(p.marker);
  std::mt19937 rng(2026);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (const VecX& q : qs)
    for (const Vec3& p : ik.model_points(q)) t.positions.push_back(p + Vec3(noise(rng), noise(rng), noise(rng)));
  const std::string out = repo + "/examples/maintenance/housing-demo.trc";
  std::ofstream(out) << trc_text(t, "mm");
  std::printf("%s: %zu frames at %g Hz, %zu markers (from a %zu-posture collision-free plan)\n", out.c_str(),
              t.frame_count(), rate, t.labels.size(), plan.path.size());
  return 0;
}
