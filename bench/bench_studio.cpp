// The studio's cost to the planner: each example planned by plan_scenario alone and by a
// StudioSession (its observer building and publishing snapshots), to the first stall or the
// end, median of 5; and the snapshots per second the pages receive meanwhile.
// Target (issue 10): 30 snapshots a second or more, the planner slowed by at most 10 %.
//   build/bin/bench_studio [examples...]
#include "manikin/scenario_file.hpp"
#include "manikin/studio.hpp"
#include "manikin/study.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

using namespace manikin;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Stops at the first stall: what the studio does while it waits for the person.
class Decline : public Advisor {
 public:
  std::string name() const override { return "none"; }
  Intervention advise(const StallContext&) override { return {}; }
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) files.push_back(argv[i]);
  if (files.empty())
    for (const char* f : {"bench/studio/long-reach-male-p50.yaml", "examples/office/mouse-female-p5.yaml",
                          "examples/maintenance/housing-male-p50.yaml"})
      files.push_back(std::string(MANIKIN_SOURCE_DIR) + "/" + f);
  std::printf("| example | iterations | plan_scenario, ms | studio, ms | slower by | events/s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  for (const std::string& file : files) {
    const Scenario s = load_scenario(file);
    const auto world = make_world(s, nullptr);
    std::vector<double> plain, studio, rate;
    int iterations = 0;
    for (int rep = 0; rep < 5; ++rep) {
      Decline decline;
      RunOptions o;
      o.advisor = &decline;
      Scenario without = s;
      if (without.planner == "soo-auto") without.planner = "soo";  // the studio asks the person first
      const auto t0 = Clock::now();
      const PlanResult r = plan_scenario(without, *world, o);
      plain.push_back(ms_since(t0));
      iterations = r.iterations;

      StudioSession session(file);
      const long long first = session.last_event();
      const auto t1 = Clock::now();
      session.command({{"cmd", "run"}});
      session.wait_idle(600.0);  // until the run ends or waits at a stall
      const double ms = ms_since(t1);
      studio.push_back(ms);
      // Events published meanwhile (all but a stall event or two are snapshots).
      rate.push_back(static_cast<double>(session.last_event() - first) / (ms / 1000.0));
    }
    const double a = median(plain), b = median(studio);
    std::printf("| %s | %d | %.1f | %.1f | %+.1f %% | %.0f |\n", std::filesystem::path(file).filename().c_str(), iterations, a,
                b, 100.0 * (b - a) / a, median(rate));
  }
  return 0;
}
