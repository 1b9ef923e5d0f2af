// Running a scenario: the problem of a task, the planner dispatch, the task sequence, the
// member's scenario, the shared scene geometry and the population loop.
#include "manikin/study.hpp"

#include "manikin/anthropometry.hpp"
#include "manikin/manikin.hpp"
#include "manikin/text.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <stdexcept>

namespace manikin {

const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = {"soo", "soo-auto", "rrtconnect"};
  return names;
}

std::string to_string(Task::Kind k) {
  switch (k) {
    case Task::Kind::reach: return "reach";
    case Task::Kind::look: return "look";
    case Task::Kind::hold: return "hold";
  }
  return "?";
}

Scenario scenario_for_member(const Scenario& scenario, const std::string& member) {
  if (!scenario.manikin) throw InputError(scenario.file, 0, 0, "the scenario's robot is not the manikin: no member to change");
  Scenario s = scenario;
  s.manikin->member = member;
  s.robot = make_manikin(member_from_description(member));
  place_manikin(s.robot, s.manikin->position, s.manikin->facing, s.stance == "sitting", s.manikin->seat_height);
  s.robot.neutral = manikin_posture(s.robot.model, s.stance);
  // The same joint values (and so the same start posture) for the new body; every frame index
  // of the tasks stays valid (the tree is the same).
  for (int k = 0; k < s.start.size(); ++k)
    s.start[k] = std::clamp(s.start[k], s.robot.model.lower_limits()[k], s.robot.model.upper_limits()[k]);
  return s;
}

size_t first_reach_task(const Scenario& scenario) {
  for (size_t i = 0; i < scenario.tasks.size(); ++i)
    if (scenario.tasks[i].kind == Task::Kind::reach) return i;
  return 0;
}

PlanProblem make_problem(const Scenario& scenario, const CollisionModel& world, size_t task, const VecX& start) {
  if (task >= scenario.tasks.size()) throw std::out_of_range("make_problem: no such task");
  const Task& t = scenario.tasks[task];
  PlanProblem problem;
  problem.world = &world;
  problem.start = start.size() ? start : scenario.start;
  problem.goal = t.goal;
  // The comfort objective plans with the robot's comfort (SOO's ranking, the goal postures of
  // the escape and of RRT-Connect); the paper's distance rule plans without it.
  if (scenario.soo.objective == SooObjective::comfort) problem.comfort = scenario_comfort(scenario);
  return problem;
}

ComfortModel scenario_comfort(const Scenario& scenario) {
  const KinematicModel& km = scenario.robot.model;
  if (scenario.manikin) return manikin_comfort(km, scenario.stance == "sitting");
  if (scenario.robot.neutral.size() == km.num_dof()) return uniform_comfort(km, scenario.robot.neutral);
  return uniform_comfort(km, VecX::Zero(km.num_dof()));
}

PlanResult plan_scenario(const Scenario& scenario, const CollisionModel& world, const std::string& planner) {
  RunOptions o;
  o.planner = planner;
  return plan_scenario(scenario, world, o);
}

PlanResult plan_scenario(const Scenario& scenario, const CollisionModel& world, const RunOptions& options) {
  const std::string name = options.planner.empty() ? scenario.planner : options.planner;
  const std::vector<std::string>& planners = planner_names();
  if (std::find(planners.begin(), planners.end(), name) == planners.end())
    throw InputError("unknown planner '" + shorten(name) + "'" + suggestion(name, planners));
  for (const Task& t : scenario.tasks) {
    if (name == "rrtconnect" && (t.kind == Task::Kind::look || t.goal.orientation != OrientationKind::none))
      throw InputError(scenario.file, 0, 0,
                       "planner 'rrtconnect' plans to positions only: task '" + t.name +
                           "' is a look or has an orientation; use soo or soo-auto");
  }

  // One advisor for the whole sequence (the script's stall numbers run over all tasks; the
  // escape advisor keeps its own count of calls for its seeds).
  ChainAdvisor chain;
  if (!scenario.interventions.empty()) chain.add(std::make_unique<ScriptedAdvisor>(scenario.interventions));
  if (options.advisor) chain.add_ref(*options.advisor);
  if (name == "soo-auto") chain.add(std::make_unique<EscapeAdvisor>(scenario.escape));

  PlanResult joined;
  joined.planner = name;
  joined.status = PlanStatus::reached;
  joined.collision_free = true;
  joined.path.push_back(scenario.start);
  VecX q = scenario.start;
  bool failed = false;
  for (size_t i = 0; i < scenario.tasks.size(); ++i) {
    const Task& t = scenario.tasks[i];
    TaskOutcome out;
    out.name = t.name;
    out.kind = to_string(t.kind);
    out.duration = t.duration;
    out.load = t.load;
    out.planner = t.kind == Task::Kind::hold ? "none" : name;
    out.first_waypoint = out.last_waypoint = static_cast<int>(joined.path.size()) - 1;
    out.first_stall = static_cast<int>(joined.stalls.size());
    if (failed) {
      out.attempted = false;
      out.status = PlanStatus::stalled;
      joined.tasks.push_back(out);
      continue;
    }
    if (t.kind == Task::Kind::hold) {
      // Holding keeps the posture: nothing to plan; its load and duration are for evaluation.
      out.status = PlanStatus::reached;
      joined.tasks.push_back(out);
      continue;
    }
    const PlanProblem problem = make_problem(scenario, world, i, q);
    PlanResult r;
    if (name == "rrtconnect") {
      RrtOptions rrt = scenario.rrt;
      rrt.active_dofs = t.active_dofs;  // the task's joints, as for SOO (empty: all)
      r = plan_rrtconnect(problem, rrt, options.stop);
    } else {
      SooOptions opt = scenario.soo;
      opt.active_dofs = t.active_dofs;
      OffsetAdvisor advisor(chain, joined.stall_count);
      r = plan_soo(problem, opt, chain.empty() ? nullptr : &advisor, options.stop);
    }
    if (problem.comfort.empty() && !r.path.empty()) {
      // Planned without comfort: its discomfort is still reported, on the same scale.
      r.final_discomfort = discomfort(world.kinematics(), scenario_comfort(scenario), r.path.back());
    }
    out.status = r.status;
    out.iterations = r.iterations;
    out.final_distance = r.final_distance;
    out.final_angle = r.final_angle;
    out.final_discomfort = r.final_discomfort;
    out.elapsed_ms = r.elapsed_ms;
    out.stalls = static_cast<int>(r.stalls.size());
    joined.path.insert(joined.path.end(), r.path.begin() + (r.path.empty() ? 0 : 1), r.path.end());
    for (StallRecord rec : r.stalls) {
      if (rec.stall > 0) rec.stall += joined.stall_count;  // numbered over the sequence
      joined.stalls.push_back(std::move(rec));
    }
    joined.stall_count += r.stall_count;
    out.last_waypoint = static_cast<int>(joined.path.size()) - 1;
    joined.iterations += r.iterations;
    joined.elapsed_ms += r.elapsed_ms;
    joined.verify_ms += r.verify_ms;
    joined.posture_checks += r.posture_checks;
    joined.step = r.step;
    joined.final_distance = r.final_distance;
    joined.final_angle = r.final_angle;
    joined.final_discomfort = r.final_discomfort;
    joined.collision_free = joined.collision_free && r.collision_free;
    if (!r.path.empty()) q = r.path.back();
    if (r.status != PlanStatus::reached) {
      joined.status = r.status;
      failed = true;
    }
    joined.tasks.push_back(out);
  }
  // The joined trace, in the frame of the first reach (the pictures' end effector).
  KinematicData kin(world.kinematics());
  joined.end_effector.clear();
  const PlanProblem first = make_problem(scenario, world, first_reach_task(scenario));
  for (const VecX& p : joined.path) joined.end_effector.push_back(end_effector_frame(first, kin, p).p);
  if (scenario.tasks.size() == 1 && scenario.tasks.front().kind != Task::Kind::hold) {
    // one task: its own verification stands (identical path)
  } else {
    CollisionData data(world);
    joined.collision_free = path_is_free(world, data, joined.path);
  }
  return joined;
}

std::unique_ptr<CollisionModel> make_world(const Scenario& scenario, std::shared_ptr<const SceneGeometry> scene) {
  if (!scene) scene = make_scene_geometry(scenario.scene);
  return std::make_unique<CollisionModel>(scenario.robot, std::move(scene), scenario.collision);
}

void parallel_for(size_t n, const std::function<void(size_t)>& body, int threads) {
  if (n == 0) return;
  const int workers = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
  if (workers <= 1 || n == 1) {
    for (size_t i = 0; i < n; ++i) body(i);
    return;
  }
#ifdef MANIKIN_TSAN
  // Under ThreadSanitizer: plain threads taking indices from an atomic counter. Debian's
  // libtbb is not instrumented, so TSan cannot see the synchronisation inside TBB and would
  // report every result handed from a TBB worker to the caller; with std::thread (whose join
  // TSan understands) it sees exactly our own accesses.
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  const size_t count = std::min(n, static_cast<size_t>(workers));
  for (size_t w = 0; w < count; ++w)
    pool.emplace_back([&] {
      for (size_t i = next++; i < n; i = next++) body(i);
    });
  for (std::thread& t : pool) t.join();
  return;
#endif
  // Grain 1: the items are whole plans of very different lengths (ms to seconds).
  tbb::task_arena arena(workers);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  });
}

std::vector<MemberPlan> plan_population(const Scenario& scenario, const std::vector<std::string>& members,
                                        std::shared_ptr<const SceneGeometry> scene, int threads) {
  if (!scene) scene = make_scene_geometry(scenario.scene);
  std::vector<MemberPlan> out(members.size());
  parallel_for(
      members.size(),
      [&](size_t i) {
        MemberPlan& m = out[i];
        m.member = members[i];
        const Scenario s = scenario_for_member(scenario, members[i]);
        m.stature = member_from_description(members[i]).stature;
        const std::unique_ptr<CollisionModel> world = make_world(s, scene);
        CollisionData d(*world);
        if (in_collision(*world, d, s.start)) {
          m.start_collides = true;
          m.planner = "none (the start posture collides for this member)";
          return;
        }
        std::vector<std::string> planners = {s.planner};
        if (s.planner == "soo") planners.push_back("soo-auto");
        for (const std::string& p : planners) {
          m.plan = plan_scenario(s, *world, p);
          m.planner = p;
          if (m.reached()) break;
        }
      },
      threads);
  return out;
}

}  // namespace manikin
