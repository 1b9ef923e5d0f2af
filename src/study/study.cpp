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
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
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
  fit_start(s);
  return s;
}

void fit_start(Scenario& s, std::shared_ptr<const SceneGeometry> scene) {
  if (!s.start_intent || s.start_intent->hands.empty()) return;
  const KinematicModel& km = s.robot.model;
  if (!s.manikin) throw InputError(s.file, s.start_location.line, s.start_location.column, "'start.hands' is for the manikin");
  const std::string who = s.manikin->member;
  const std::unique_ptr<CollisionModel> world = make_world(s, std::move(scene));
  CollisionData cd(*world);
  KinematicData kin(km);
  const ComfortModel comfort = scenario_comfort(s);
  VecX q = s.start;
  auto fail = [&](const std::string& what) {
    throw InputError(s.file, s.start_location.line, s.start_location.column, what);
  };
  for (const HandRest& h : s.start_intent->hands) {
    const std::string p = h.side == "left" ? "l_" : "r_";
    const int frame = km.frame_index(p + "hand");
    const std::vector<int> arm = manikin_joint_group(km, h.side + "_arm");
    IkOptions ik;
    ik.tolerance = 0.002;
    ik.max_iterations = 300;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double best = std::numeric_limits<double>::infinity(), closest = std::numeric_limits<double>::infinity();
    VecX chosen;
    std::vector<CollidingPair> last_collision;
    // Seeds: the start's own arm, then 40 random arms; each solution checked with the hands
    // placed so far (a later hand may still meet an earlier one: checked at the end).
    for (int a = 0; a < 41; ++a) {
      VecX seed = q;
      if (a > 0)
        for (int d : arm) seed[d] = km.lower_limits()[d] + unit(rng) * (km.upper_limits()[d] - km.lower_limits()[d]);
      const IkResult r = solve_ik(km, kin, frame, h.point, seed, ik, nullptr, &arm);
      closest = std::min(closest, r.error);
      if (!r.converged) continue;
      if (in_collision(*world, cd, r.q)) {
        last_collision = colliding_parts(*world, cd, r.q);
        continue;
      }
      const double d = discomfort(km, comfort, r.q);
      if (d < best) {
        best = d;
        chosen = r.q;
      }
    }
    // The point in the file's length unit, as the user wrote it.
    const double f = s.length_unit == "mm" ? 1000.0 : s.length_unit == "cm" ? 100.0 : 1.0;
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%g, %g, %g] %s", h.point.x() * f, h.point.y() * f, h.point.z() * f,
                  s.length_unit.c_str());
    const std::string point = buf;
    if (chosen.size() == 0 && !(closest <= ik.tolerance))
      fail("the " + h.side + " hand of " + who + " cannot rest at " + point + " (it comes within " +
           std::to_string(static_cast<int>(std::lround(1000.0 * closest))) + " mm)");
    if (chosen.size() == 0)
      fail("the " + h.side + " hand of " + who + " reaches " + point + " only in postures that collide: " +
           describe_collisions(last_collision));
    q = chosen;
  }
  if (in_collision(*world, cd, q)) fail("the start of " + who + " collides: " + describe_collisions(colliding_parts(*world, cd, q)));
  s.start = q;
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

MocapMotion scenario_mocap_motion(const Scenario& scenario, const MocapGuide& guide) {
  if (!scenario.manikin) throw InputError(scenario.file, guide.line, 0, "a motion-capture guide needs the manikin");
  const Member member = member_from_description(scenario.manikin->member);
  if (guide.subject.empty()) return retarget(guide.recording, guide.mapping, scenario.robot, member);
  // The demonstrator's body where the scenario puts the member, then its joint angles on the
  // member: the posture carries over, the hand goes where the member's arm takes it.
  const Member subject = member_from_description(guide.subject);
  Robot body = make_manikin(subject);
  place_manikin(body, scenario.manikin->position, scenario.manikin->facing, scenario.stance == "sitting",
                scenario.manikin->seat_height);
  return carry_over(retarget(guide.recording, guide.mapping, body, subject));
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
      throw InputError(scenario.file, t.line, t.column,
                       "planner 'rrtconnect' plans to positions only: task '" + t.name +
                           "' is a look or has an orientation; use soo or soo-auto");
  }

  // One advisor for the whole sequence (the script's stall numbers run over all tasks; the
  // escape advisor keeps its own count of calls for its seeds).
  ChainAdvisor chain;
  if (!scenario.interventions.empty()) chain.add(std::make_unique<ScriptedAdvisor>(scenario.interventions));
  for (const MocapGuide& g : scenario.mocap)
    chain.add(std::make_unique<MocapAdvisor>(scenario_mocap_motion(scenario, g), g.on_stall, g.file));
  if (options.advisor) chain.add_ref(*options.advisor);
  if (name == "soo-auto") chain.add(std::make_unique<EscapeAdvisor>(scenario.escape));

  PlanResult joined;
  joined.planner = name;
  joined.status = PlanStatus::reached;
  joined.collision_free = true;
  joined.path.push_back(scenario.start);
  VecX q = scenario.start;
  // A start that collides: nothing is planned, every task says why.
  const Verdict start = start_verdict(world, scenario.start);
  bool failed = !start.reached();
  if (failed) {
    joined.status = PlanStatus::stalled;
    joined.collision_free = false;
    joined.verdict = start;
  }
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
      if (!start.reached()) out.verdict = start;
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
      opt.verify = false;  // checked below, once, on the path as it is kept
      OffsetAdvisor advisor(chain, joined.stall_count);
      SooObserver observer;
      if (options.observer) observer = [&options, i](const SooSnapshot& snap) { options.observer(i, snap); };
      r = plan_soo(problem, opt, chain.empty() ? nullptr : &advisor, options.stop, observer);
      // soo-auto: a path through an escape is shortcut as RRT-Connect's is simplified (the
      // walk into the trap and back out is not a motion anyone makes); the stall records keep
      // their iterations, the path its first and last postures.
      const bool escaped = std::any_of(r.stalls.begin(), r.stalls.end(), [](const StallRecord& rec) {
        return rec.applied && rec.source == EscapeAdvisor::kName;
      });
      if (escaped && r.path.size() > 2) {
        const auto t0 = std::chrono::steady_clock::now();
        r.path = shortcut_path(world, r.path);
        out.shortcut = true;
        r.elapsed_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      }
      // Under the comfort objective a reached target is settled on (the hand stays, the body
      // comes to comfort): the walk ends wherever its last downhill step left the trunk.
      if (r.status == PlanStatus::reached && opt.objective == SooObjective::comfort) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::vector<VecX> settle = settle_at_goal(problem, r.path, opt.active_dofs);
        r.path.insert(r.path.end(), settle.begin(), settle.end());
        out.settle_waypoints = static_cast<int>(settle.size());
        if (!settle.empty()) out.shortcut = false;  // the settle is not shortcut_path's answer
        r.elapsed_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      }
      finish_result(problem, r);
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
    // The task's part of the joined path is r.path itself only when it starts where r.path does.
    if (out.shortcut && (r.path.empty() || joined.path[static_cast<size_t>(out.first_waypoint)] != r.path.front()))
      out.shortcut = false;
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
    joined.collision_free = start.reached() && path_is_free(world, data, joined.path);
  }
  if (options.diagnose && start.reached()) diagnose_plan(scenario, world, joined);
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
  // Grain 1: the items are whole plans of very different lengths (ms to seconds). Each item
  // counts as "inside a parallel_for" on its thread while it runs.
  static thread_local int depth = 0;
  const auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        struct Inside {
          Inside() { ++depth; }
          ~Inside() { --depth; }
        } inside;
        body(i);
      }
    });
  };
  // Nested (an item of an outer parallel_for that runs one of its own, as a member's
  // accessibility strategies beside its dynamics): in the outer arena, whose threads take the
  // inner items as they finish their own. An arena of its own would keep them out: a thread
  // waiting for the outer loop cannot enter another arena, so the inner items would run on
  // the one thread that started them.
  if (depth > 0 && tbb::this_task_arena::max_concurrency() <= workers) {
    run();
    return;
  }
  tbb::task_arena arena(workers);
  arena.execute(run);
}

MemberPlan plan_member(const Scenario& s, const CollisionModel& world, const std::string& member) {
  MemberPlan m;
  m.member = member;
  if (s.manikin) m.stature = member_from_description(s.manikin->member).stature;
  const Verdict start = start_verdict(world, s.start);
  if (!start.reached()) {
    m.start_collides = true;
    m.planner = "none (the start posture collides for this member)";
    m.plan = plan_scenario(s, world, s.planner);  // nothing planned: the tasks and the verdict
    return m;
  }
  std::vector<std::string> planners = {s.planner};
  if (s.planner == "soo") planners.push_back("soo-auto");
  // RRT-Connect last, where it can take every task (positions only): the automatic escape
  // still misses some that it solves (docs/performance.md, "Hard scenes").
  const bool positions_only = std::all_of(s.tasks.begin(), s.tasks.end(), [](const Task& t) {
    return t.kind != Task::Kind::look && t.goal.orientation == OrientationKind::none;
  });
  if (s.planner != "rrtconnect" && positions_only) planners.push_back("rrtconnect");
  // When none reaches, the attempt that got furthest is the member's: the most tasks reached,
  // then the hand closest to the target (a failed RRT-Connect leaves the hand at the start,
  // where SOO's stall had it a few centimetres short), the earlier planner on a tie.
  const auto tasks_reached = [](const PlanResult& p) {
    return std::count_if(p.tasks.begin(), p.tasks.end(),
                         [](const TaskOutcome& t) { return t.attempted && t.status == PlanStatus::reached; });
  };
  MemberPlan best = m;
  bool have_best = false;
  for (size_t k = 0; k < planners.size(); ++k) {
    RunOptions o;
    o.planner = planners[k];
    o.diagnose = false;
    MemberPlan attempt = m;
    attempt.plan = plan_scenario(s, world, o);
    attempt.planner = planners[k];
    if (attempt.reached()) {
      best = std::move(attempt);
      break;
    }
    const bool further = !have_best || tasks_reached(attempt.plan) > tasks_reached(best.plan) ||
                         (tasks_reached(attempt.plan) == tasks_reached(best.plan) &&
                          attempt.plan.final_distance < best.plan.final_distance - 1e-9);
    if (further) {
      best = std::move(attempt);
      have_best = true;
    }
  }
  m = std::move(best);
  diagnose_plan(s, world, m.plan);
  return m;
}

std::vector<MemberPlan> plan_population(const Scenario& scenario, const std::vector<std::string>& members,
                                        std::shared_ptr<const SceneGeometry> scene, int threads) {
  if (!scene) scene = make_scene_geometry(scenario.scene);
  std::vector<MemberPlan> out(members.size());
  parallel_for(
      members.size(),
      [&](size_t i) {
        const Scenario s = scenario_for_member(scenario, members[i]);
        const std::unique_ptr<CollisionModel> world = make_world(s, scene);
        out[i] = plan_member(s, *world, members[i]);
      },
      threads);
  return out;
}

}  // namespace manikin
