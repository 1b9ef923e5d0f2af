// The studio's cost to the planner: each example planned by plan_scenario alone (on a thread
// of its own, as the studio's planner is), with an empty observer, and by a StudioSession (its
// observer building and publishing snapshots, its caller following the events), to the first
// stall or the end, median of 11 (interleaved); and the snapshots per second the pages receive meanwhile.
// Target (issue 10): 30 snapshots a second or more, the planner slowed by at most 10 %.
//   build/bin/bench_studio [examples...]
#include "manikin/scenario_file.hpp"
#include "manikin/studio.hpp"
#include "manikin/study.hpp"

#include <algorithm>
#include <cmath>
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
  std::printf("| example | iterations | plan_scenario, ms | with an empty observer, ms | studio: SOO's own time, ms | studio: run command to result, ms | slower by | events/s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& file : files) {
    const Scenario s = load_scenario(file);
    const auto world = make_world(s, nullptr);
    std::vector<double> plain, observed, studio, inside, rate;
    int iterations = 0;
    for (int rep = 0; rep < 11; ++rep) {
      Decline decline;
      RunOptions o;
      o.advisor = &decline;
      Scenario without = s;
      if (without.planner == "soo-auto") without.planner = "soo";  // the studio asks the person first
      // Each plan on a thread of its own, as the studio's is (the caller waits in join).
      PlanResult r;
      std::thread([&] {
        const auto t0 = Clock::now();
        r = plan_scenario(without, *world, o);
        plain.push_back(ms_since(t0));
      }).join();
      iterations = r.iterations;
      // The observer's own cost: a snapshot per iteration handed to an empty callback.
      long long seen = 0;
      o.observer = [&seen](size_t, const SooSnapshot& snap) { seen += snap.iteration; };
      std::thread([&] {
        const auto t2 = Clock::now();
        (void)plan_scenario(without, *world, o);
        observed.push_back(ms_since(t2));
      }).join();
      o.observer = nullptr;

      StudioSession session(file);
      const long long first = session.last_event();
      const auto t1 = Clock::now();
      session.command({{"cmd", "run"}});
      // Until the run ends or waits at a stall, following the events as the server's hub does
      // (woken by each one, about 60 a second), not by polling.
      for (long long last = first;;) {
        const std::vector<StudioEvent> events = session.events_after(last, 1.0);
        if (!events.empty()) last = events.back().seq;
        bool over = false;
        for (const StudioEvent& e : events) over = over || e.type == "result" || e.type == "stall";
        if (over) break;
      }
      const double ms = ms_since(t1);
      studio.push_back(ms);
      // The planner's own time in the studio (the run's elapsed_ms), without the thread's start
      // and the wait for it.
      for (const StudioEvent& e : session.events_after(first, 0.0))
        if (e.type == "result") inside.push_back(nlohmann::json::parse(e.data)["elapsed_ms"].get<double>());
      // Events published meanwhile (all but a stall event or two are snapshots).
      rate.push_back(static_cast<double>(session.last_event() - first) / (ms / 1000.0));
    }
    // Slower by: from the run command to the result (or the stall) against the whole
    // plan_scenario, the conservative comparison (the studio also builds the page's frames).
    const double a = median(plain), b = median(studio);
    char planning[32] = "- (stalls)";
    if (!inside.empty()) std::snprintf(planning, sizeof planning, "%.1f", median(inside));
    std::printf("| %s | %d | %.1f | %.1f | %s | %.1f | %+.1f %% | %.0f |\n", std::filesystem::path(file).filename().c_str(),
                iterations, a, median(observed), planning, b, 100.0 * (b - a) / a, median(rate));
  }
  return 0;
}
