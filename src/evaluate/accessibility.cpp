// Accessibility: distinct solutions of a task (N) and the share of a population that reaches.
#include "manikin/accessibility.hpp"

#include "manikin/anthropometry.hpp"
#include "manikin/study.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace manikin {
namespace {

std::string joint_set_label(const KinematicModel& model, const std::vector<int>& dofs) {
  if (dofs.empty()) return "all joints";
  std::ostringstream s;
  s << dofs.size() << " joints: " << model.joint(model.frame_of_dof(dofs.front())).name;
  if (dofs.size() > 1) s << " .. " << model.joint(model.frame_of_dof(dofs.back())).name;
  return s.str();
}

// The motion a solution is compared by: the hand's trace, or for a look the point 1 m along
// the line of sight.
std::vector<Vec3> solution_trace(const CollisionModel& world, const PlanResult& r, const Task& t) {
  if (t.kind != Task::Kind::look) return end_effector_trace(world, r.path, t.goal.frame, 0.01);
  std::vector<Vec3> out;
  KinematicData kin(world.kinematics());
  for (const VecX& q : r.path) {
    forward_kinematics(world.kinematics(), kin, q);
    const Frame& e = kin.frames[static_cast<size_t>(t.goal.frame)];
    out.push_back(e.p + e.R.col(0));
  }
  return out;
}

}  // namespace

std::vector<std::string> default_population() {
  return {"female P5", "female P50", "female P95", "male P5", "male P50", "male P95"};
}

AccessibilityResult evaluate_accessibility(const Scenario& scenario, size_t task, const VecX& start,
                                           const AccessibilityOptions& options,
                                           std::shared_ptr<const SceneGeometry> scene) {
  if (task >= scenario.tasks.size()) throw std::out_of_range("evaluate_accessibility: no such task");
  if (!scene) scene = make_scene_geometry(scenario.scene);
  AccessibilityResult out;
  const Task& t = scenario.tasks[task];
  // One task, from the given posture, with the scenario's robot and scene.
  Scenario one = scenario;
  one.tasks = {t};
  if (start.size()) one.start = start;
  if (t.kind == Task::Kind::hold) {
    AccessSolution h;
    h.strategy = "hold (no motion)";
    h.status = PlanStatus::reached;
    h.collision_free = true;
    h.cluster = 0;
    out.solutions.push_back(h);
    out.reached = out.distinct = 1;
  } else {
    const KinematicModel& model = one.robot.model;
    std::vector<std::vector<int>> sets = {t.active_dofs};
    if (options.add_torso && scenario.manikin && !t.active_dofs.empty()) {
      std::vector<int> with = t.active_dofs;
      for (int k = 0; k < model.num_dof(); ++k)
        if (model.joint(model.frame_of_dof(k)).name.rfind("lumbar_", 0) == 0 &&
            std::find(with.begin(), with.end(), k) == with.end())
          with.push_back(k);
      std::sort(with.begin(), with.end());
      if (with != t.active_dofs) sets.push_back(with);
    }
    // The strategies, in their documented order; every one plans in the same collision world
    // (the member's robot on the shared scene: strategies differ only in planner settings).
    struct Job {
      std::string label;
      Scenario scenario;
      std::string planner;
      int plain = -1;  // soo-auto: the job of plain SOO at the scenario's step on the same joints
      bool ran = false;
      PlanResult result;
    };
    std::vector<Job> jobs;
    for (const std::vector<int>& set : sets) {
      const std::string joints = " [" + joint_set_label(model, set) + "]";
      Scenario base = one;
      base.tasks.front().active_dofs = set;
      int plain = -1;
      for (double f : options.step_factors) {
        Scenario s = base;
        s.soo.step = scenario.soo.step * f;
        if (f == 1.0) plain = static_cast<int>(jobs.size());
        std::ostringstream l;
        l << "soo step x" << f << joints;
        jobs.push_back({l.str(), s, "soo", -1, false, {}});
      }
      for (int seed = 1; seed <= options.escape_seeds; ++seed) {
        Scenario s = base;
        s.escape.seed = static_cast<unsigned>(seed);
        jobs.push_back({"soo-auto seed " + std::to_string(seed) + joints, s, "soo-auto", plain, false, {}});
      }
      if (t.kind == Task::Kind::reach && t.goal.orientation == OrientationKind::none)
        for (int seed = 1; seed <= options.rrt_seeds; ++seed) {
          Scenario s = base;
          s.interventions.clear();
          s.rrt.seed = static_cast<unsigned>(seed);
          jobs.push_back({"rrtconnect seed " + std::to_string(seed) + joints, s, "rrtconnect", -1, false, {}});
        }
    }
    const std::unique_ptr<CollisionModel> world = make_world(one, scene);
    const auto run = [&](Job& job) {
      try {
        RunOptions ro;
        ro.planner = job.planner;
        ro.diagnose = false;  // a strategy's failure is counted, not explained
        job.result = plan_scenario(job.scenario, *world, ro);
        job.ran = true;
      } catch (const InputError&) {
        // a planner that does not take this task (rrtconnect on a look)
      }
    };
    // soo-auto is SOO until its first stall, where the escape takes over. Where plain SOO at
    // the same step on the same joints never stalls, each seed's run would repeat that very
    // computation (the advisor is asked nothing, the seed is never read), so it takes that
    // run's result instead of computing it again: the same numbers. So the plain runs go
    // first (SOO's, quick), then every other strategy.
    std::vector<char> is_plain(jobs.size(), 0);
    for (const Job& job : jobs)
      if (job.plain >= 0) is_plain[static_cast<size_t>(job.plain)] = 1;
    std::vector<size_t> first, to_run;
    for (size_t j = 0; j < jobs.size(); ++j)
      if (is_plain[j]) first.push_back(j);
    parallel_for(first.size(), [&](size_t k) { run(jobs[first[k]]); }, options.threads);
    for (size_t j = 0; j < jobs.size(); ++j) {
      Job& job = jobs[j];
      if (is_plain[j]) continue;
      const Job* plain = job.plain >= 0 ? &jobs[static_cast<size_t>(job.plain)] : nullptr;
      if (plain && plain->ran && plain->result.stalls.empty()) {
        job.result = plain->result;
        job.result.planner = job.planner;
        for (TaskOutcome& o : job.result.tasks)
          if (o.planner == plain->planner) o.planner = job.planner;
        job.ran = true;
      } else {
        to_run.push_back(j);
      }
    }
    parallel_for(to_run.size(), [&](size_t k) { run(jobs[to_run[k]]); }, options.threads);
    // Clustering in strategy order, as a serial run would: the same N whatever the threads.
    std::vector<std::vector<Vec3>> representatives;
    for (const Job& job : jobs) {
      if (!job.ran) continue;
      const PlanResult& r = job.result;
      AccessSolution sol;
      sol.strategy = job.label;
      sol.status = r.status;
      sol.collision_free = r.collision_free;
      sol.final_distance = r.final_distance;
      sol.elapsed_ms = r.elapsed_ms;
      const std::vector<Vec3> trace = solution_trace(*world, r, t);
      sol.path_length = polyline_length(trace);
      if (r.status == PlanStatus::reached && r.collision_free) {
        ++out.reached;
        for (size_t c = 0; c < representatives.size() && sol.cluster < 0; ++c)
          if (hausdorff_distance(trace, representatives[c]) <= options.distinct_distance) sol.cluster = static_cast<int>(c);
        if (sol.cluster < 0) {
          sol.cluster = static_cast<int>(representatives.size());
          representatives.push_back(trace);
        }
      }
      out.solutions.push_back(sol);
    }
    out.distinct = static_cast<int>(representatives.size());
  }

  // Who reaches at all: each member with the scenario's planner, then with soo-auto.
  int reaching = 0;
  for (const MemberPlan& p : plan_population(one, options.members, scene, options.threads)) {
    MemberAccess m;
    m.member = p.member;
    m.stature = p.stature;
    m.planner = p.planner;
    if (!p.start_collides) {
      m.final_distance = p.plan.final_distance;
      m.reached = p.reached();
    }
    reaching += m.reached;
    out.members.push_back(m);
  }
  out.population_share = options.members.empty() ? 0.0 : static_cast<double>(reaching) / options.members.size();
  return out;
}

}  // namespace manikin
