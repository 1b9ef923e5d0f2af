// Why a task was not reached (verdict.hpp): diagnose_task and diagnose_plan.
//
// The questions, in order, each answered only when the ones before did not settle it:
//  1. does the start posture collide (start_verdict)?
//  2. is the reach target inside an obstacle (obstacle_contains)?
//  3. can the end effector get there at all with the task's joints, nothing in the way?
//     free_space_reach (plan.hpp): damped least-squares IK from the task's start, the
//     comfortable posture and 24 seeds spread over the joint ranges (fixed seed: the same
//     verdict every run); the closest it gets is the reach. Beyond the tolerance: out of
//     reach, by how much.
//  4. is any posture at the target free of the scene? The free-space solutions of 3 that meet
//     the goal, then sample_goal_postures (the escape's own sampler). None: blocked, by the
//     obstacles those postures meet (counted over the postures).
//  5. otherwise the planner gave up: free postures at the target exist, no path to them was
//     found; the reason says how the run ended and what the hand is next to.
#include "manikin/study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <sstream>

namespace manikin {

namespace {

constexpr unsigned kSeed = 20261217u;

std::string cm(double m) {
  std::ostringstream o;
  o.precision(m < 0.1 ? 2 : 3);
  o << m * 100.0 << " cm";
  return o.str();
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) s += i + 1 == names.size() ? " and " : ", ";
    s += "'" + names[i] + "'";
  }
  return s;
}

std::string plain_list(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

// Names ordered by how often they occur (then by name): the obstacles most in the way first.
std::vector<std::string> by_count(const std::map<std::string, int>& counts) {
  std::vector<std::pair<int, std::string>> v;
  for (const auto& [name, n] : counts) v.emplace_back(-n, name);
  std::sort(v.begin(), v.end());
  std::vector<std::string> out;
  for (const auto& [n, name] : v) out.push_back(name);
  return out;
}

std::vector<int> task_dofs(const Task& t, int n) {
  if (!t.active_dofs.empty()) return t.active_dofs;
  std::vector<int> all(static_cast<size_t>(n));
  for (int d = 0; d < n; ++d) all[static_cast<size_t>(d)] = d;
  return all;
}

}  // namespace

Verdict start_verdict(const CollisionModel& world, const VecX& start) {
  CollisionData data(world);
  Verdict v;
  if (!in_collision(world, data, start)) return v;
  const std::vector<CollidingPair> pairs = colliding_parts(world, data, start);
  std::map<std::string, int> parts, obstacles;
  for (const CollidingPair& p : pairs) {
    ++parts[p.part];
    ++obstacles[p.self ? p.other + " (the body itself)" : p.other];
  }
  v.kind = VerdictKind::start_collides;
  v.parts = by_count(parts);
  v.obstacles = by_count(obstacles);
  v.reason = describe_collisions(pairs) + " at the start posture; nothing was planned";
  v.advice = "give this member a start posture that is free (a start written as where the hands rest is fitted "
             "per member), or move the obstacle";
  return v;
}

Verdict diagnose_task(const Scenario& s, const CollisionModel& world, size_t task, const VecX& from, const VecX& to,
                      const TaskOutcome& outcome) {
  Verdict v;
  v.final_distance = outcome.final_distance;
  if (!outcome.attempted) {
    v.kind = VerdictKind::not_attempted;
    v.reason = "an earlier task of the sequence was not reached";
    return v;
  }
  if (outcome.status == PlanStatus::reached) return v;
  const Task& t = s.tasks.at(task);
  const PlanProblem problem = make_problem(s, world, task, from);
  const KinematicModel& model = world.kinematics();
  const int n = model.num_dof();
  const double tol = t.goal.tolerance;

  const auto gave_up = [&](int free_goals) {
    v.kind = VerdictKind::planner_gave_up;
    v.free_goal_postures = free_goals;
    std::string how;
    switch (outcome.status) {
      case PlanStatus::limit: how = "the run hit its iteration limit"; break;
      case PlanStatus::cancelled: how = "the run was cancelled"; break;
      default:
        how = "the search stalled" + std::string(outcome.stalls > 0 ? " (" + std::to_string(outcome.stalls) +
                                                                          (outcome.stalls == 1 ? " stall" : " stalls") + ")"
                                                                    : std::string()) +
              " and no advisor found a way out";
    }
    KinematicData kin(model);
    const std::string near = nearest_obstacle(s.scene, end_effector_frame(problem, kin, to).p);
    if (!near.empty()) v.obstacles = {near};
    if (t.kind == Task::Kind::look)
      v.reason = "the gaze stayed " + std::to_string(std::lround(outcome.final_angle * 180.0 / pi)) +
                 " deg off the target: " + how;
    else
      v.reason = "stopped " + cm(outcome.final_distance) + " from the target" +
                 (near.empty() ? std::string() : ", the hand next to '" + near + "'") + ": " + how;
    if (free_goals > 0)
      v.reason += "; " + std::to_string(free_goals) + " collision-free " +
                  (free_goals == 1 ? "posture" : "postures") + " at the target exist";
    v.advice = outcome.planner == "soo"
                   ? "plan with soo-auto (the automatic escape), or answer the stall in the studio"
                   : "answer the stall in the studio or with a motion-capture guide, or give the escape more time";
  };

  if (t.kind != Task::Kind::reach || outcome.status == PlanStatus::cancelled) {
    // A look: whether the eyes can turn to it is the planner's question alone here. A
    // cancelled run: whoever cancelled it is not kept waiting for a diagnosis.
    gave_up(-1);
    return v;
  }

  // 2. The target inside an obstacle.
  for (const Obstacle& o : s.scene.obstacles)
    if (obstacle_contains(o, t.goal.target)) v.obstacles.push_back(o.name);
  if (!v.obstacles.empty()) {
    v.kind = VerdictKind::target_in_obstacle;
    v.reason = "the target lies inside " + quoted_list(v.obstacles) + ": no posture can reach it without collision";
    v.advice = "move the target to the obstacle's surface (or the obstacle away from it)";
    return v;
  }

  // 3. The reach in free space with the task's joints.
  const std::vector<int> dofs = task_dofs(t, n);
  const FreeReach reach = free_space_reach(problem, from, dofs, scenario_comfort(s).neutral);
  const double best = reach.distance;
  const std::vector<VecX>& at_target = reach.at_target;  // free-space postures that meet the goal
  v.free_distance = best;
  if (at_target.empty()) {
    v.kind = VerdictKind::out_of_reach;
    v.short_by = std::max(0.0, best - tol);
    if (best > tol) {
      v.reason = "with the joints this task allows (" + std::to_string(dofs.size()) +
                 "), the hand gets no closer than " + cm(best) + " to the target, even with nothing in the way: " +
                 cm(v.short_by) + " beyond the tolerance of " + cm(tol);
      v.advice = "move the target " + cm(v.short_by) + " closer to the member, or let the task use more joints";
    } else {
      v.reason = "the hand gets to the point but not turned as the task asks, even with nothing in the way";
      v.advice = "loosen the orientation (a larger angle tolerance, or an axis instead of a full rotation)";
    }
    return v;
  }

  // 4. Postures at the target free of the scene.
  CollisionData cd(world);
  int free_goals = 0;
  // What is in the way: the obstacles of the postures that meet the fewest of them (a random
  // IK posture may meet everything around; the best ones meet only what truly blocks).
  std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> met;  // obstacles, parts
  for (const VecX& q : at_target) {
    if (!in_collision(world, cd, q)) {
      ++free_goals;
      continue;
    }
    std::vector<std::string> obs, prt;
    for (const CollidingPair& p : colliding_parts(world, cd, q)) {
      const std::string other = p.self ? "the body itself" : p.other;
      if (std::find(obs.begin(), obs.end(), other) == obs.end()) obs.push_back(other);
      if (std::find(prt.begin(), prt.end(), p.part) == prt.end()) prt.push_back(p.part);
    }
    met.emplace_back(std::move(obs), std::move(prt));
  }
  std::map<std::string, int> obstacles, parts;
  size_t fewest = std::numeric_limits<size_t>::max();
  for (const auto& m : met) fewest = std::min(fewest, m.first.size());
  for (const auto& [obs, prt] : met) {
    if (obs.size() != fewest) continue;
    for (const std::string& o : obs) ++obstacles[o];
    for (const std::string& p : prt) ++parts[p];
  }
  if (free_goals == 0) free_goals = static_cast<int>(sample_goal_postures(problem, 3, kSeed, 200, dofs).size());
  if (free_goals == 0) {
    v.kind = VerdictKind::blocked;
    v.free_goal_postures = 0;
    v.obstacles = by_count(obstacles);
    v.parts = by_count(parts);
    v.reason = "the target is within reach with nothing in the way, but every posture found at it (" +
               std::to_string(at_target.size()) + ") meets " + quoted_list(v.obstacles) + " (the fewest met by any: " +
               plain_list(v.parts) + " there)";
    v.advice = "make room around the target: move, open or cut " + quoted_list(v.obstacles);
    return v;
  }
  gave_up(free_goals);
  return v;
}

void diagnose_plan(const Scenario& s, const CollisionModel& world, PlanResult& plan) {
  plan.verdict = Verdict{};
  bool found = false;
  for (size_t i = 0; i < plan.tasks.size() && i < s.tasks.size(); ++i) {
    TaskOutcome& o = plan.tasks[i];
    const auto at = [&](int k) -> const VecX& {
      return plan.path.empty() ? s.start : plan.path[static_cast<size_t>(std::clamp(k, 0, static_cast<int>(plan.path.size()) - 1))];
    };
    if (o.verdict.kind != VerdictKind::start_collides)  // (set by plan_scenario: nothing to diagnose)
      o.verdict = diagnose_task(s, world, i, at(o.first_waypoint), at(o.last_waypoint), o);
    if (!found && !o.verdict.reached()) {
      plan.verdict = o.verdict;
      found = true;
    }
  }
  if (!found && !plan.collision_free) plan.verdict.reason = "reached, but the dense re-check found a collision on the way";
}

}  // namespace manikin
