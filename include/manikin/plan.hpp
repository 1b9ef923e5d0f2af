// Planning the end effector's motion to a target: the design paper's single objective
// optimisation (SOO), its local-minimum detection, and interventions on a stall.
//
// The planner is separated from the question it answers: the problem (robot, collision
// world, start, target), the planner, the advisor asked on a stall, and the stop condition
// (tolerance, iteration limit) are each replaceable.
#pragma once

#include "manikin/collision.hpp"
#include "manikin/comfort.hpp"
#include "manikin/goal.hpp"
#include "manikin/path.hpp"
#include "manikin/stop.hpp"
#include "manikin/verdict.hpp"

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace manikin {

// The planning question: a collision world, a start posture and a goal.
struct PlanProblem {
  const CollisionModel* world = nullptr;  // robot + scene + continuous-motion resolution
  VecX start;
  Goal goal;
  // The robot's joint comfort (comfort.hpp): SOO's comfort objective and the choice among goal
  // postures use it; empty: no comfort (every planner then ranks by the goal alone).
  ComfortModel comfort;
};
GoalError goal_error(const PlanProblem& problem, const Frame& end_effector);
// The frame the problem's goal moves (goal_frame of the world's model).
int goal_frame(const PlanProblem& problem);
// The end-effector frame of a posture (forward kinematics into `kin`).
const Frame& end_effector_frame(const PlanProblem& problem, KinematicData& kin, const VecX& q);

// What SOO ranks its candidates by. distance: the design paper's rule, the goal error alone.
// comfort: the goal error plus the posture's discomfort (comfort.hpp) and the recruitment cost
// of the joint a candidate moves, weighted by comfort_weight (m per unit of discomfort) and
// faded out linearly inside comfort_radius of the goal, so that the last approach is the
// paper's rule and discomfort cannot hold the hand off the target:
//   cost(c) = e(c) + comfort_weight * min(1, e(c) / comfort_radius) *
//             (D(c) + sum_j weight_j |c_j - q_j| / range_j)
// With an empty ComfortModel, comfort ranks as distance does.
enum class SooObjective { distance, comfort };
std::string to_string(SooObjective o);  // "distance", "comfort"

struct SooOptions {
  double step = 0.1;              // rad (or m for prismatic joints)
  SooObjective objective = SooObjective::distance;
  double comfort_weight = 0.03;   // m per unit of discomfort
  double comfort_radius = 0.2;   // m
  int max_iterations = 20000;
  bool full_neighbourhood = false;  // all 3^n - 1 neighbours (n <= 4) instead of q +/- dq per joint
  int max_stalls = 50;            // give up after this many stalls
  // The joints SOO moves (degrees of freedom, 0-based); the others keep their start posture.
  // Empty: all of them.
  std::vector<int> active_dofs;
  // SooPlanner::finish runs finish_result on the path (the end-effector trace, the final
  // errors and discomfort, the dense re-check: collision_free, verify_ms). false: it leaves
  // all of that to the caller, which may change the path first (plan_scenario shortcuts an
  // escaped path, then finishes the one it keeps), so the path is re-checked once.
  bool verify = true;
};

// What an advisor (or a person) does about a stall.
struct Intervention {
  enum class Kind { none, set_step, set_posture, follow_postures, follow_points, abandon_guide };
  Kind kind = Kind::none;
  double step = 0.0;                  // set_step
  VecX posture;                       // set_posture
  std::vector<VecX> postures;         // follow_postures: joint-space guide, in order
  std::vector<Vec3> points;           // follow_points: end-effector guide, in order
  std::string source;                 // who advised ("script", "step-schedule", "rrtconnect", ...)
  std::string note;                   // free text for the result
};
std::string to_string(Intervention::Kind k);  // "none", "set_step", ... as in result.json

// Why the planner stopped to ask: the paper's local minimum (a posture came back), no
// candidate whose motion is free, or (requested) someone intervened while it was running.
enum class StallKind { repeated_posture, no_valid_candidate, requested };

// What the advisor is told about a stall.
struct StallContext {
  const PlanProblem* problem = nullptr;
  const SooOptions* options = nullptr;
  const StopCondition* stop = nullptr;  // the run's stop condition (an advisor that plans honours it)
  int stall_index = 0;         // 1 for the first stall of the run
  int iteration = 0;
  StallKind kind = StallKind::repeated_posture;
  VecX posture;                // where it is trapped
  double distance = 0.0;       // end effector to target, m
  double step = 0.0;           // the step in force
  int repeat_of = -1;          // iteration at which the repeated posture first appeared
  // The path so far, start first, `posture` last (the planner's own; valid during advise()).
  const std::vector<VecX>* path = nullptr;
};

// Anything that can help on a stall: a script, an automatic rule, an escape planner, a person
// in the studio, a motion-capture stream. A blocking advisor answers inside advise(); one that
// answers later (a person) drives a SooPlanner instead (see SooPlanner::apply).
class Advisor {
 public:
  virtual ~Advisor() = default;
  virtual std::string name() const = 0;
  // Kind::none means "no help": the planner stops and reports the stall.
  virtual Intervention advise(const StallContext& stall) = 0;
  // The whole answer to a stall: one or several interventions applied together (a person who
  // changes the step and gives a guide at once). By default the one of advise().
  virtual std::vector<Intervention> advise_all(const StallContext& stall) { return {advise(stall)}; }
};

// One stall and what was done about it: the stall's context and one intervention (a stall
// answered with several interventions at once has one record per intervention, in order).
struct StallRecord {
  int iteration = 0;
  StallKind kind = StallKind::repeated_posture;
  VecX posture;
  double distance = 0.0;
  int repeat_of = -1;
  double step = 0.0;             // step in force when it stalled
  Intervention::Kind intervention = Intervention::Kind::none;
  std::string source;            // which advisor ("planner" for an abandoned guide)
  std::string effect;            // what it changed, in words ("rejected: ..." says why not)
  bool applied = false;          // false when the advice was rejected (collides, out of limits)
  int stall = 0;                 // which stall of the run it answers (1-based)
};
// The record of a stall from its context, before anything is done about it.
StallRecord stall_record(const StallContext& stall);

enum class PlanStatus { reached, stalled, limit, cancelled };
std::string to_string(PlanStatus s);
std::string to_string(StallKind k);

// What one task of a sequence did, inside the joined PlanResult.
struct TaskOutcome {
  std::string name;
  std::string kind;              // reach | look | hold
  PlanStatus status = PlanStatus::stalled;
  bool attempted = true;         // false when an earlier task failed
  int first_waypoint = 0;        // the task's part of PlanResult::path: [first, last]
  int last_waypoint = 0;
  // That part is already shortcut_path's answer in the plan's world (soo-auto's path through an
  // escape): shortcutting it again gives it back unchanged, so the timeline need not.
  bool shortcut = false;
  // The postures that end the task's part after its target was reached: the settle toward
  // comfort with the hand kept on the target (settle_at_goal; the comfort objective only).
  int settle_waypoints = 0;
  int first_stall = 0;           // its stalls: PlanResult::stalls[first_stall, first_stall + stalls)
  int stalls = 0;
  int iterations = 0;
  double final_distance = 0.0;   // m
  double final_angle = 0.0;      // rad
  double final_discomfort = std::numeric_limits<double>::quiet_NaN();  // D at the task's end
  double elapsed_ms = 0.0;
  double duration = 0.0;         // s as the task set it (0: not given)
  double load = 0.0;             // N at the hand
  std::string planner;
  Verdict verdict;               // why it was (not) reached (plan_scenario: diagnose_task)
};

struct PlanResult {
  PlanStatus status = PlanStatus::stalled;
  std::string planner;
  double step = 0.0;             // final step
  int iterations = 0;
  double final_distance = 0.0;   // m (GoalError::distance at the end)
  double final_angle = 0.0;      // rad (GoalError::angle at the end; 0 for a plain reach)
  double final_discomfort = std::numeric_limits<double>::quiet_NaN();  // D of the last posture (NaN: no comfort model)
  std::vector<StallRecord> stalls;
  int stall_count = 0;           // stalls of the run (records can be more: several answers to one)
  std::vector<VecX> path;        // postures, first = start
  std::vector<Vec3> end_effector;
  bool collision_free = false;   // dense re-check of the whole path
  double elapsed_ms = 0.0;       // planning time (the dense re-check is not included)
  double verify_ms = 0.0;        // time of the dense re-check in finish_result
  long long posture_checks = 0;
  std::vector<TaskOutcome> tasks;  // filled by plan_scenario (one per task of the scenario)
  // plan_scenario: the first task's verdict that is not "reached" (else reached); a plain
  // plan_soo / plan_rrtconnect leaves it at reached (they do not diagnose).
  Verdict verdict;
};

// ---- the resumable SOO planner ---------------------------------------------------------------

// The planner's state between calls:
//   iterating  it can go on (step / run advance it)
//   stalled    trapped (or asked to stop for a person): waits for apply() or decline()
//   reached, limit (iteration or stall limit), cancelled: finished
enum class SooState { iterating, stalled, reached, limit, cancelled };
std::string to_string(SooState s);

// What the planner looks like now; cheap enough to take every iteration.
struct SooSnapshot {
  SooState state = SooState::iterating;
  VecX posture;
  Frame end_effector;
  GoalError error;               // to the task's goal
  int iteration = 0;
  double step = 0.0;
  int stalls = 0;                // stalls so far
  int guide_points_left = 0;     // follow_points sub-goals still to reach
  double elapsed_ms = 0.0;       // time spent inside step/run so far
};

// What one call to step/run ended with; `stall` is set when the state is stalled.
struct SooEvent {
  SooState state = SooState::iterating;
  std::optional<StallContext> stall;
};

// What apply() did with each intervention of an answer, in order.
struct AppliedIntervention {
  Intervention::Kind kind = Intervention::Kind::none;
  bool applied = false;
  std::string effect;            // "step 0.1 -> 0.06", "rejected: the motion to the posture collides", ...
};

// The design paper's SOO as an object that can be stepped, paused, answered later, observed
// and cancelled. The problem and options are copied; the collision world they point at must
// outlive the planner. Not thread-safe by itself: one thread drives it (the cancel flag of a
// StopCondition may be set from any thread).
class SooPlanner {
 public:
  SooPlanner(const PlanProblem& problem, const SooOptions& options);
  ~SooPlanner();
  SooPlanner(const SooPlanner&) = delete;
  SooPlanner& operator=(const SooPlanner&) = delete;

  // Up to n iterations (fewer if it reaches, stalls, hits the limit or `stop` fires).
  SooEvent step(int n = 1, const StopCondition& stop = {});
  // Until it reaches, stalls, hits the limit, or `stop` fires (then: cancelled).
  SooEvent run(const StopCondition& stop = {});

  // The answer to the pending stall: one or several interventions, applied in order, each
  // recorded. The planner goes on iterating when at least one was applied; when none was (all
  // rejected, or only Kind::none) it ends stalled, as the paper's SOO does without help.
  // When no stall is pending but the planner has not moved since it answered one, the
  // interventions add to that answer (a person who gives a guide point now and another a few
  // seconds later: guide points queue up after those in force). Otherwise, while iterating,
  // they are applied as a requested stall (StallKind::requested): a person steps in unasked.
  // On a finished planner nothing is applied (each says so).
  std::vector<AppliedIntervention> apply(const std::vector<Intervention>& answer);
  std::vector<AppliedIntervention> apply(const Intervention& one) { return apply(std::vector<Intervention>{one}); }
  // No help for the pending stall: the planner ends stalled (the record names no advisor).
  void decline();
  // Stops the run for good (status cancelled); what was planned so far stays in the result.
  void cancel();

  SooState state() const;
  bool finished() const;
  const std::optional<StallContext>& pending_stall() const;
  SooSnapshot snapshot() const;
  // The partial result so far (path, stalls, iterations); finish() completes it.
  const PlanResult& result() const;
  // The result with its end-effector trace and the dense collision re-check (finish_result).
  // The planner must be finished.
  PlanResult finish();

  // Called after every iteration and on every change of state, at most once per
  // `min_interval_s` of wall time for iterations (0: every one); a server streams from it.
  void set_observer(std::function<void(const SooSnapshot&)> observer, double min_interval_s = 0.0);

  const PlanProblem& problem() const;
  const SooOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Watches a run: called on the planner's thread after every iteration and on every change of
// state (SooPlanner::set_observer); it may block (a studio holds a paused run there).
using SooObserver = std::function<void(const SooSnapshot&)>;

// SOO with the paper's local-minimum rule, the loop over SooPlanner with a blocking advisor:
// on a stall asks `advisor` (may be null: then a stall ends the run) for its whole answer
// (Advisor::advise_all). `stop` cancels it; `observer` (may be empty) watches every iteration.
PlanResult plan_soo(const PlanProblem& problem, const SooOptions& options, Advisor* advisor,
                    const StopCondition& stop = {}, const SooObserver& observer = {});

// OMPL RRT-Connect from start to the target as a planner in its own right (the baseline),
// with the same collision world and the same continuous-motion resolution. Defined in
// src/plan/escape.cpp.
// The smallest RrtOptions::range a scenario may ask for: 1e-4 of the diagonal (a tree of
// millions of edges to cross the space).
inline constexpr double kMinRrtRange = 1e-4;
struct RrtOptions {
  double time_limit = 5.0;      // s
  int goal_samples = 12;
  bool simplify = true;         // OMPL's path simplifier after solving (time included)
  unsigned seed = 1;
  // The longest edge a tree grows in one step, as a fraction of the diagonal of the joint space
  // of the joints it moves: OMPL's own default (0.2), so that this is OMPL's RRT-Connect as it
  // comes. In (0, 1].
  double range = 0.2;
  // The joints RRT-Connect moves (0-based, as SooOptions::active_dofs): OMPL plans in their
  // space only, the others keep the start posture bit for bit. Empty: all of them.
  std::vector<int> active_dofs;
};
PlanResult plan_rrtconnect(const PlanProblem& problem, const RrtOptions& options, const StopCondition& stop = {});

// Collision-free postures whose end effector is within tolerance of the goal's target, by
// damped least-squares IK from random seeds (deterministic for a given seed). With
// `active_dofs` (0-based; empty: all joints) IK seeds and moves only those joints; the others
// keep their values in problem.start exactly. A reach with an orientation gets postures that
// meet it too (IK with the target rotation; for one axis, the IK solutions that happen to meet it).
std::vector<VecX> sample_goal_postures(const PlanProblem& problem, int count, unsigned seed,
                                       int max_attempts = 400, const std::vector<int>& active_dofs = {});

// How close the end effector can get to the goal's target with the joints `dofs`, nothing in
// the way: damped least-squares IK (within the joint limits' seed ranges) from `from`, from
// `comfortable` (when it has one value per joint) and from 24 seeds spread uniformly over the
// joint ranges with a fixed random seed, so that the answer is the same every run. `distance`
// is the closest any solution gets; `at_target` the solutions within the joint limits that meet
// the goal. The verdict's "out of reach" and the escape's test of whether more attempts can
// ever help are this one answer.
struct FreeReach {
  double distance = 0.0;        // m
  std::vector<VecX> at_target;  // in seed order
  bool reachable() const { return !at_target.empty(); }
};
FreeReach free_space_reach(const PlanProblem& problem, const VecX& from, const std::vector<int>& dofs,
                           const VecX& comfortable);

// A posture that meets the goal's target, moved toward comfort without leaving it: up to
// `max_steps` steps down the gradient of the discomfort (problem.comfort) projected into the
// null space of `frame`'s Jacobian (damped), each followed by IK to remove the drift, kept only
// while the discomfort falls and IK holds the target. A goal with one axis along a direction
// (OrientationKind::axis) keeps that axis in the null space too, and a step counts only while
// the goal stays reached. Over the joints `dofs`; `q` must be on
// the target. The escape's goal postures (24 steps) and the studio's hand drag (a few steps a
// pointer move) use it.
VecX comfort_refined(const PlanProblem& problem, KinematicData& kin, int frame, const VecX& q,
                     const std::vector<int>& dofs, const IkOptions& ik, const Mat3* rotation, int max_steps,
                     std::vector<VecX>* trail = nullptr);  // each posture it moved to, in order

// Settling after a reach: a person who has reached a point keeps the hand there and lets the
// body come to a comfortable posture (the trunk upright, the wrist away from its limit), where
// SOO's greedy walk ends wherever its last downhill step left it (a trunk bent over a desk's
// edge). From the path's last posture, which must reach the problem's goal, comfort_refined
// (max_steps) over the joints `dofs` (empty: all) moves toward comfort; the path gets its
// steps in as few straight joint-space moves as keep the goal reached (goal_error, the
// orientation included, at 20 samples a move) and are collision-free: from the settle's
// posture the farthest step one such move reaches (the last, else halfway there, ...), as far
// as any. The joints the refinement left within half a degree of their comfortable angle end
// exactly on it when IK over the others keeps the goal reached and the posture at most 1 % less
// comfortable. The postures appended, in order (none: nothing to gain, or no such move). For
// SooObjective::comfort runs (plan_scenario settles each reach).
std::vector<VecX> settle_at_goal(const PlanProblem& problem, const std::vector<VecX>& path,
                                 const std::vector<int>& dofs, int max_steps = 60);

// Fills end_effector, final_distance, collision_free for a result whose path is set.
void finish_result(const PlanProblem& problem, PlanResult& result);

}  // namespace manikin
