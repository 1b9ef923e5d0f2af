// OMPL in manikin: the automatic escape advisor (EscapeAdvisor), the RRT-Connect baseline
// planner (plan_rrtconnect) and the goal-posture sampler both use (sample_goal_postures).
//
// OMPL sees exactly our collision world: a StateValidityChecker calling in_collision (and the
// joint limits), and a MotionValidator calling motion_is_free, so an OMPL edge is checked at
// the same continuous-motion resolution as a SOO step; OMPL's own discrete motion check (whose
// default resolution clips corners) is never used. Its longest-valid-segment fraction is set
// small anyway, for anything in OMPL that interpolates by it.
//
// Determinism. ompl::RNG::setSeed only affects RNGs created after it and warns when one
// already exists, so it is called once per process (the first seed given wins; later seeds
// cannot reseed it). Per-call determinism does not depend on it: every RNG whose numbers
// shape the result (the state sampler, RRT-Connect's own, the path simplifier's) is given a
// local seed derived from the call's seed. Only the nearest-neighbour structure's internal
// pivot choice draws from the global sequence, and it does not change query answers.
// A run that hits its time limit is of course not reproducible.
//
// Joint subsets (SooOptions::active_dofs, RrtOptions::active_dofs). OMPL's state space is a
// RealVectorStateSpace over the active joints only (size m); coordinate i is joint dofs[i].
// The other joints are held at the start posture of the run (the problem's start, or the
// trapped posture for an escape): a state becomes a full posture for our validity checker and
// motion validator by writing its m values into a copy of that posture, so the inactive joints
// of every returned waypoint are bit-equal to it. Goal postures come from IK over the same
// joints, seeded at that posture. With all joints active every random draw is the same as
// before subsets existed, so seeds give the same answers.
//
// OMPL's console output is turned down to warnings once per process.
#include "manikin/advisor.hpp"
#include "manikin/path.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>

namespace manikin {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// OMPL rejects a zero seed; mix the call's seed with a per-use salt.
std::uint_fast32_t derived_seed(unsigned seed, std::uint32_t salt) {
  std::uint32_t x = static_cast<std::uint32_t>(seed) * 2654435761u ^ salt;
  x ^= x >> 16;
  x *= 0x45d9f3bu;
  x ^= x >> 16;
  return x == 0 ? 0x9e3779b9u : x;
}

void init_ompl_once(unsigned seed) {
  static std::once_flag flag;
  std::call_once(flag, [seed] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(derived_seed(seed, 0x0badc0deu));
  });
}

// Joint limits usable for sampling: non-finite limits become +/- pi (revolute) or
// +/- 10 m (prismatic).
void sampling_limits(const KinematicModel& model, VecX& lo, VecX& hi) {
  const int n = model.num_dof();
  lo = model.lower_limits();
  hi = model.upper_limits();
  for (int d = 0; d < n; ++d) {
    const bool prismatic = model.joint(model.frame_of_dof(d)).type == JointType::prismatic;
    const double wide = prismatic ? 10.0 : pi;
    if (!std::isfinite(lo[d])) lo[d] = -wide;
    if (!std::isfinite(hi[d])) hi[d] = wide;
  }
}

bool near_any(const std::vector<VecX>& set, const VecX& q, double tol) {
  for (const VecX& s : set)
    if ((s - q).cwiseAbs().maxCoeff() < tol) return true;
  return false;
}

constexpr double kDuplicateTolerance = 0.02;  // rad (or m): two postures closer are one

// The joints a planner moves: `active` (0-based) sorted and without repeats, or all n when it
// is empty. An index out of range is an error, as in plan_soo.
std::vector<int> active_joints(const std::vector<int>& active, int n) {
  std::vector<int> out;
  if (active.empty()) {
    for (int d = 0; d < n; ++d) out.push_back(d);
    return out;
  }
  for (int d : active) {
    if (d < 0 || d >= n) throw std::invalid_argument("active joint index out of range");
    out.push_back(d);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// True when q's joints outside `dofs` (sorted) equal those of `ref`.
bool inactive_unchanged(const VecX& q, const VecX& ref, const std::vector<int>& dofs) {
  size_t c = 0;
  for (Eigen::Index d = 0; d < q.size(); ++d) {
    if (c < dofs.size() && dofs[c] == d) {
      ++c;
      continue;
    }
    if (q[d] != ref[d]) return false;
  }
  return true;
}

// ---- OMPL glue ---------------------------------------------------------------------------

// What the validity checker and the motion validator share: the world, the active joints and
// one workspace. RRT-Connect and the path simplifier are single-threaded, so one
// CollisionData suffices.
struct CheckContext {
  CheckContext(const CollisionModel& w, std::vector<int> active, const VecX& hold)
      : world(w), data(w), dofs(std::move(active)), q(hold), q0(hold), q1(hold) {}
  const CollisionModel& world;
  CollisionData data;
  std::vector<int> dofs;  // OMPL coordinate i is joint dofs[i]
  VecX q, q0, q1;         // scratch; their inactive joints keep the held posture's values

  // The state's values into the active joints of `out` (its other joints are left alone).
  void copy(const ob::State* s, VecX& out) const {
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    for (size_t i = 0; i < dofs.size(); ++i) out[dofs[i]] = v[i];
  }
};

class ValidityChecker : public ob::StateValidityChecker {
 public:
  ValidityChecker(const ob::SpaceInformationPtr& si, std::shared_ptr<CheckContext> ctx)
      : ob::StateValidityChecker(si), ctx_(std::move(ctx)) {}
  bool isValid(const ob::State* state) const override {
    if (!si_->satisfiesBounds(state)) return false;
    ctx_->copy(state, ctx_->q);
    return !in_collision(ctx_->world, ctx_->data, ctx_->q);
  }

 private:
  std::shared_ptr<CheckContext> ctx_;
};

// Straight joint-space motions checked by our continuous rule (motion_is_free). s1 is
// assumed valid, as OMPL's contract says.
class ContinuousMotionValidator : public ob::MotionValidator {
 public:
  ContinuousMotionValidator(const ob::SpaceInformationPtr& si, std::shared_ptr<CheckContext> ctx)
      : ob::MotionValidator(si), ctx_(std::move(ctx)) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->satisfiesBounds(s2)) {
      ++invalid_;
      return false;
    }
    ctx_->copy(s1, ctx_->q0);
    ctx_->copy(s2, ctx_->q1);
    const bool ok = motion_is_free(ctx_->world, ctx_->data, ctx_->q0, ctx_->q1);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    CheckContext& c = *ctx_;
    c.copy(s1, c.q0);
    c.copy(s2, c.q1);
    const int n = std::max(1, motion_intervals(c.world, c.q0, c.q1));
    for (int i = 1; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      c.q = c.q0 + t * (c.q1 - c.q0);
      if (in_collision(c.world, c.data, c.q)) {
        const double t_ok = static_cast<double>(i - 1) / n;
        if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t_ok, last_valid.first);
        last_valid.second = t_ok;
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  std::shared_ptr<CheckContext> ctx_;
};

class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
  std::size_t tree_states() const {
    return (tStart_ ? tStart_->size() : 0) + (tGoal_ ? tGoal_->size() : 0);
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

struct RrtRun {
  ob::PlannerStatus status;
  bool exact = false;
  std::vector<VecX> path;        // start first; empty when nothing was found
  long long posture_checks = 0;
  std::size_t tree_states = 0;
  double solve_ms = 0.0, simplify_ms = 0.0;
};

// How a path RRT-Connect found is simplified. ompl: OMPL's own schedule (PathSimplifier::
// simplify: vertex reduction, shortcuts, collapsing close vertices, B-spline smoothing, until no
// improvement or time is up, then its repair pass), for the RRT-Connect baseline as it comes.
// escape: shortcut_path first (from each waypoint straight to the last one it sees), then the
// same OMPL steps once each in a fixed order with one B-spline pass and no repair pass (every
// step keeps only motions our validator passed, and finish_result re-checks the path densely):
// RRT-Connect's short edges leave dozens of waypoints on which OMPL's random vertex pairs,
// three B-spline passes and the repair spent most of their checks. On 200 office study units
// (one thread) the two changes took the run from 5.1 to 3.9 s, the mean hand path of the
// escaped reaches from 0.85 to 0.81 m (docs/performance.md, "The escape's step"). none: the
// tree's path as it is.
enum class Simplifier { none, ompl, escape };

// RRT-Connect from `start` to any of `goals` within `solve_s` seconds, then the path
// simplifier for at most `simplify_s` seconds on `schedule`. Over the joints `dofs`
// (sorted, from active_joints); the others stay at their values in `start`, which the goals
// share. `range`: the longest edge a tree grows in one step, as a fraction of the diagonal of
// the joint space over `dofs` (RrtOptions::range).
RrtRun run_rrtconnect(const CollisionModel& world, const VecX& start, const std::vector<VecX>& goals,
                      const std::vector<int>& dofs, double solve_s, Simplifier schedule, double simplify_s, unsigned seed, const StopCondition& stop, double range) {
  // OMPL adds the limit to a time point in microseconds: beyond a day or so it overflows and the
  // planner quits at once, which would read as "no path".
  for (double t : {solve_s, simplify_s})
    if (!(t >= 0.0 && t <= 1e6)) throw std::invalid_argument("RRT-Connect time limit " + std::to_string(t) + " s is outside [0, 1e6] s");
  init_ompl_once(seed);
  const KinematicModel& model = world.kinematics();
  const int m = static_cast<int>(dofs.size());

  auto space = std::make_shared<ob::RealVectorStateSpace>(m);
  VecX lo, hi;
  sampling_limits(model, lo, hi);
  ob::RealVectorBounds bounds(m);
  for (int i = 0; i < m; ++i) {
    bounds.setLow(i, lo[dofs[i]]);
    bounds.setHigh(i, hi[dofs[i]]);
  }
  space->setBounds(bounds);
  const std::uint_fast32_t sampler_seed = derived_seed(seed, 0x5a3c1e77u);
  space->setStateSamplerAllocator([sampler_seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, sampler_seed);
  });
  // Our motion validator does not use this fraction, but keep OMPL's own notion of a valid
  // segment at about the collision resolution, in joint space, for anything that reads it.
  {
    double sweep = world.sweep_radius().size() ? 0.0 : 1.0;
    for (int d : dofs)
      if (d < world.sweep_radius().size()) sweep = std::max(sweep, world.sweep_radius()[d]);
    sweep = std::max(1e-9, sweep);
    const double dq = world.options().resolution / sweep;
    const double frac = dq / std::max(1e-9, space->getMaximumExtent());
    space->setLongestValidSegmentFraction(std::clamp(frac, 1e-6, 0.01));
  }

  auto si = std::make_shared<ob::SpaceInformation>(space);
  auto ctx = std::make_shared<CheckContext>(world, dofs, start);
  si->setStateValidityChecker(std::make_shared<ValidityChecker>(si, ctx));
  si->setMotionValidator(std::make_shared<ContinuousMotionValidator>(si, ctx));
  si->setup();

  auto to_state = [&](const VecX& q) {
    ob::ScopedState<ob::RealVectorStateSpace> s(space);
    for (int i = 0; i < m; ++i) s[i] = q[dofs[i]];
    return s;
  };
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->addStartState(to_state(start));
  auto goal = std::make_shared<ob::GoalStates>(si);
  for (const VecX& g : goals) goal->addState(to_state(g));
  pdef->setGoal(goal);

  auto planner = std::make_shared<SeededRRTConnect>(si, derived_seed(seed, 0x27d4eb2fu));
  if (!(range > 0.0 && range <= 1.0)) throw std::invalid_argument("RRT-Connect range " + std::to_string(range) + " is outside (0, 1]");
  planner->setRange(range * space->getMaximumExtent());
  planner->setProblemDefinition(pdef);
  planner->setup();

  RrtRun run;
  const auto t0 = Clock::now();
  // OMPL's timed condition as before, or the caller's stop condition (a cancel, a deadline).
  const ob::PlannerTerminationCondition timed = ob::timedPlannerTerminationCondition(std::max(solve_s, 1e-3));
  const ob::PlannerTerminationCondition ptc =
      stop.never() ? timed
                   : ob::plannerOrTerminationCondition(timed, ob::PlannerTerminationCondition([&stop] { return stop(); }));
  run.status = planner->solve(ptc);
  run.solve_ms = ms_since(t0);
  run.tree_states = planner->tree_states();
  run.exact = run.status == ob::PlannerStatus::EXACT_SOLUTION;

  if (run.status == ob::PlannerStatus::EXACT_SOLUTION ||
      run.status == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
    // OMPL's states as postures: the inactive joints the start's, and the first posture the
    // start itself, bit for bit (OMPL's path starts at the start state it was given).
    auto postures = [&](og::PathGeometric& p) {  // (OMPL's getStates is not const)
      std::vector<VecX> out;
      out.reserve(p.getStateCount());
      VecX q = start;
      for (const ob::State* st : p.getStates()) {
        ctx->copy(st, q);
        out.push_back(q);
      }
      if (!out.empty()) out.front() = start;
      return out;
    };
    if (schedule != Simplifier::none && path.getStateCount() > 2) {
      const auto t1 = Clock::now();
      SeededSimplifier simplifier(si, derived_seed(seed, 0x165667b1u));
      const ob::PlannerTerminationCondition simplify_timed = ob::timedPlannerTerminationCondition(std::max(simplify_s, 1e-3));
      const ob::PlannerTerminationCondition ptc =
          stop.never() ? simplify_timed
                       : ob::plannerOrTerminationCondition(simplify_timed,
                                                           ob::PlannerTerminationCondition([&stop] { return stop(); }));
      if (schedule == Simplifier::escape) {
        og::PathGeometric cut(si);
        for (const VecX& c : shortcut_path(world, postures(path))) cut.append(to_state(c).get());
        path = cut;
        for (int round = 0; round < 20 && !ptc(); ++round)
          if (!simplifier.reduceVertices(path)) break;
        if (!ptc()) simplifier.collapseCloseVertices(path);
        for (int round = 0; round < 5 && !ptc(); ++round)
          if (!simplifier.shortcutPath(path)) break;
        if (!ptc()) simplifier.smoothBSpline(path, 1, path.length() / 100.0);
        for (int round = 0; round < 20 && !ptc(); ++round)
          if (!simplifier.reduceVertices(path)) break;
      } else {
        simplifier.simplify(path, ptc);
      }
      run.simplify_ms = ms_since(t1);
    }
    run.path = postures(path);
  }
  run.posture_checks = ctx->data.posture_checks;
  return run;
}

StallRecord note_record(int iteration, const VecX& posture, double distance, const std::string& source,
                        const std::string& note) {
  StallRecord r;
  r.iteration = iteration;
  r.kind = StallKind::no_valid_candidate;
  r.posture = posture;
  r.distance = distance;
  r.intervention = Intervention::Kind::none;
  r.source = source;
  r.effect = note;
  r.applied = false;
  return r;
}

std::string format_ms(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", ms);
  return buf;
}

std::string format_cm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f cm", 100.0 * m);
  return buf;
}

// Whether the goal is reached at posture q (orientation included).
bool reached_at(const PlanProblem& problem, KinematicData& kin, const VecX& q) {
  return goal_error(problem, end_effector_frame(problem, kin, q)).reached;
}

double distance_to_target(const PlanProblem& problem, KinematicData& kin, const VecX& q) {
  const KinematicModel& model = problem.world->kinematics();
  forward_kinematics(model, kin, q);
  return (kin.frames[goal_frame(model, problem.goal.frame)].p - problem.goal.target).norm();
}

}  // namespace

// The goal posture toward comfort (plan.hpp).
VecX comfort_refined(const PlanProblem& problem, KinematicData& kin, int frame, const VecX& q_in,
                     const std::vector<int>& dofs, const IkOptions& ik, const Mat3* rotation, int max_steps,
                     std::vector<VecX>* trail) {
  const KinematicModel& model = problem.world->kinematics();
  const ComfortModel& comfort = problem.comfort;
  const int k = static_cast<int>(dofs.size());
  // A goal with one axis along a direction (a palm facing down): the null space keeps that axis
  // too (the angular rates across it), and a step counts only while the goal stays reached.
  const bool axis = !(ik.orientation && rotation) && problem.goal.orientation == OrientationKind::axis;
  const int rows = ik.orientation && rotation ? 6 : axis ? 5 : 3;
  VecX q = q_in;
  double d_here = discomfort(model, comfort, q);
  MatX J(6, model.num_dof());
  MatX Ja(rows, k);
  VecX g(k);
  double alpha = 0.15;  // rad: the largest joint change of one null-space step
  for (int it = 0; it < max_steps && alpha > 1e-3; ++it) {
    // Gradient of D over the active joints (central differences of each joint's own term).
    for (int c = 0; c < k; ++c) {
      const int d = dofs[c];
      const double h = 1e-4;
      g[c] = (joint_discomfort(model, comfort, d, q[d] + h) - joint_discomfort(model, comfort, d, q[d] - h)) / (2 * h);
    }
    if (g.cwiseAbs().maxCoeff() <= 0.0) break;
    forward_kinematics(model, kin, q);
    frame_jacobian(model, kin, frame, J);
    Vec3 across1 = Vec3::Zero(), across2 = Vec3::Zero();  // unit, across the frame's axis
    if (axis) {
      const Vec3 a = (kin.frames[static_cast<size_t>(frame)].R * problem.goal.axis).normalized();
      across1 = a.unitOrthogonal();
      across2 = a.cross(across1);
    }
    for (int c = 0; c < k; ++c) {
      if (axis) {
        Ja.col(c).head<3>() = J.col(dofs[c]).head<3>();
        Ja(3, c) = ik.orientation_weight * across1.dot(J.col(dofs[c]).tail<3>());
        Ja(4, c) = ik.orientation_weight * across2.dot(J.col(dofs[c]).tail<3>());
        continue;
      }
      Ja.col(c) = J.col(dofs[c]).head(rows);
      if (rows == 6) Ja.col(c).tail<3>() *= ik.orientation_weight;
    }
    MatX A = Ja * Ja.transpose();
    A.diagonal().array() += 1e-4;
    const VecX z = -g;
    const VecX nz = z - Ja.transpose() * A.ldlt().solve(Ja * z);
    const double big = nz.cwiseAbs().maxCoeff();
    if (!(big > 1e-12)) break;
    VecX trial = q;
    for (int c = 0; c < k; ++c)
      trial[dofs[c]] = std::clamp(q[dofs[c]] + alpha * nz[c] / big, model.lower_limits()[dofs[c]], model.upper_limits()[dofs[c]]);
    const IkResult r = solve_ik(model, kin, frame, problem.goal.target, trial, ik, rotation, &dofs);
    const double d_new = r.converged ? discomfort(model, comfort, r.q) : std::numeric_limits<double>::infinity();
    if (r.converged && model.within_limits(r.q) && d_new < d_here &&
        (!axis || reached_at(problem, kin, r.q))) {
      q = r.q;
      d_here = d_new;
      if (trail) trail->push_back(q);
      alpha = std::min(0.3, alpha * 1.5);
    } else {
      alpha *= 0.5;
    }
  }
  return q;
}


// ---- goal postures -----------------------------------------------------------------------

namespace {
// IK toward the problem's goal: a quarter of its tolerance, and its rotation when it asks for
// a whole one (`rotation` then points at it, else null).
IkOptions goal_ik_options(const PlanProblem& problem, int max_iterations, const Mat3*& rotation) {
  IkOptions ik;
  ik.tolerance = std::max(1e-7, 0.25 * problem.goal.tolerance);
  ik.max_iterations = max_iterations;
  rotation = nullptr;
  if (problem.goal.orientation == OrientationKind::rotation) {
    ik.orientation = true;
    ik.orientation_weight = problem.goal.orientation_weight;
    rotation = &problem.goal.rotation;
  }
  return ik;
}
}  // namespace

namespace {
// The joints of q within half a degree of their comfortable angle put exactly there (the trunk
// upright, not 0.4 deg bent: RULA's published reading counts any side bend or twist), the other
// joints of `dofs` taking up the difference by IK; nothing when none is that near, when the goal
// is then not reached, or when the posture would be more than 1 % less comfortable (the
// refinement's own optimum is a hair off those angles).
std::optional<VecX> snapped_to_neutral(const PlanProblem& problem, KinematicData& kin, int frame, const VecX& q,
                                       const std::vector<int>& dofs, const IkOptions& ik, const Mat3* rotation) {
  constexpr double kSnap = 0.5 * pi / 180.0;
  const KinematicModel& model = problem.world->kinematics();
  const ComfortModel& c = problem.comfort;
  VecX snapped = q;
  std::vector<int> free_dofs;
  bool any = false;
  for (int d : dofs) {
    if (snapped[d] == c.neutral[d]) continue;
    if (std::abs(snapped[d] - c.neutral[d]) < kSnap) {
      snapped[d] = c.neutral[d];
      any = true;
    } else {
      free_dofs.push_back(d);
    }
  }
  if (!any || free_dofs.empty()) return std::nullopt;
  const IkResult r = solve_ik(model, kin, frame, problem.goal.target, snapped, ik, rotation, &free_dofs);
  if (!r.converged || !model.within_limits(r.q) || !reached_at(problem, kin, r.q) ||
      discomfort(model, c, r.q) > 1.01 * discomfort(model, c, q))
    return std::nullopt;
  return r.q;
}
}  // namespace

std::vector<VecX> settle_at_goal(const PlanProblem& problem, const std::vector<VecX>& path,
                                 const std::vector<int>& dofs_in, int max_steps) {
  const KinematicModel& model = problem.world->kinematics();
  std::vector<VecX> out;
  if (path.empty() || problem.comfort.empty() || problem.goal.kind != GoalKind::reach) return out;
  KinematicData kin(model);
  const VecX& from = path.back();
  if (!reached_at(problem, kin, from)) return out;
  const std::vector<int> dofs = active_joints(dofs_in, model.num_dof());
  const Mat3* rotation = nullptr;
  const IkOptions ik = goal_ik_options(problem, 100, rotation);
  std::vector<VecX> trail;
  const int frame = goal_frame(problem);
  comfort_refined(problem, kin, frame, from, dofs, ik, rotation, max_steps, &trail);
  if (trail.empty()) return out;
  if (const std::optional<VecX> snapped = snapped_to_neutral(problem, kin, frame, trail.back(), dofs, ik, rotation))
    trail.push_back(*snapped);
  CollisionData data(*problem.world);
  // A move is kept when it is free and the goal stays reached along it (20 samples: the end
  // effector drifts from the target by a smooth curve between two postures on it).
  const auto holds = [&](const VecX& a, const VecX& b) {
    for (int k = 1; k <= 20; ++k)
      if (!reached_at(problem, kin, a + (b - a) * (k / 20.0))) return false;
    return motion_is_free(*problem.world, data, a, b);
  };
  // Few moves: from where the settle is, the farthest refinement step that one move reaches
  // (the last, else halfway there, ...), until the last step or none.
  VecX at = from;
  for (size_t i = 0; i < trail.size();) {
    size_t j = trail.size() - 1;
    while (!holds(at, trail[j])) {
      if (j == i) return out;
      j = i + (j - i) / 2;
    }
    out.push_back(trail[j]);
    at = trail[j];
    i = j + 1;
  }
  return out;
}

FreeReach free_space_reach(const PlanProblem& problem, const VecX& from, const std::vector<int>& dofs,
                           const VecX& comfortable) {
  constexpr int kFreeSeeds = 24;
  constexpr unsigned kSeed = 20261217u;
  const KinematicModel& model = problem.world->kinematics();
  const int n = model.num_dof();
  const int frame = goal_frame(model, problem.goal.frame);
  // The joint ranges to seed IK from (an unlimited joint: one turn).
  VecX lo(n), hi(n);
  for (int d = 0; d < n; ++d) {
    const MdhJoint& j = model.joint(model.frame_of_dof(d));
    lo[d] = std::isfinite(j.lower) ? j.lower : -pi;
    hi[d] = std::isfinite(j.upper) ? j.upper : pi;
  }
  const Mat3* rotation = nullptr;
  const IkOptions ik = goal_ik_options(problem, 300, rotation);
  KinematicData kin(model);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FreeReach out;
  out.distance = std::numeric_limits<double>::infinity();
  for (int a = 0; a < kFreeSeeds + 2; ++a) {
    VecX seed = from;
    if (a == 1 && comfortable.size() == n)
      for (int d : dofs) seed[d] = std::clamp(comfortable[d], lo[d], hi[d]);
    if (a >= 2)
      for (int d : dofs) seed[d] = lo[d] + unit(rng) * (hi[d] - lo[d]);
    const IkResult r = solve_ik(model, kin, frame, problem.goal.target, seed, ik, rotation, &dofs);
    const Frame f = end_effector_frame(problem, kin, r.q);
    out.distance = std::min(out.distance, (f.p - problem.goal.target).norm());
    if (model.within_limits(r.q) && goal_error(problem, f).reached) out.at_target.push_back(r.q);
  }
  return out;
}

std::vector<VecX> sample_goal_postures(const PlanProblem& problem, int count, unsigned seed,
                                       int max_attempts, const std::vector<int>& active_dofs) {
  std::vector<VecX> out;
  if (!problem.world || count <= 0) return out;
  const CollisionModel& world = *problem.world;
  const KinematicModel& model = world.kinematics();
  const int n = model.num_dof();
  const int frame = goal_frame(model, problem.goal.frame);
  const std::vector<int> dofs = active_joints(active_dofs, n);
  const bool subset = static_cast<int>(dofs.size()) < n;
  if (subset && problem.start.size() != n)
    throw std::invalid_argument("sample_goal_postures: a joint subset needs the problem's start posture");

  VecX lo, hi;
  sampling_limits(model, lo, hi);
  KinematicData kin(model);
  CollisionData cd(world);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // A reach with a whole rotation asks IK for it; one with an axis keeps the IK solutions
  // whose axis happens to lie within the tolerance (goal_error below decides for both).
  const Mat3* rotation = nullptr;
  const IkOptions ik = goal_ik_options(problem, 200, rotation);
  // The inactive joints stay at the start posture; IK seeds and moves only the active ones.
  VecX q0 = subset ? problem.start : VecX(n);
  // Seeds: uniformly over the joint ranges; then, if that found fewer than `count` goals, near
  // the reference posture (the start, or the trapped posture of an escape), from itself
  // outwards with a growing spread: in clutter, or for an orientation the planner nearly
  // meets, a goal like the posture it already has is the one most likely to be free.
  const bool have_reference = problem.start.size() == n;
  const int local = have_reference ? max_attempts / 2 : 0;
  std::normal_distribution<double> gauss(0.0, 1.0);
  // With a comfort model: the first seeds are the comfortable posture itself and near it, each
  // solution is moved toward comfort in the null space of the goal, and the goals come back
  // least uncomfortable first (a goal posture is where the motion ends: the one a person
  // would take, not the first IK happened to find).
  const bool comfort = !problem.comfort.empty() && problem.comfort.neutral.size() == n;
  const int comfortable_seeds = comfort ? std::min(8, max_attempts / 4) : 0;
  for (int a = 0; a < max_attempts + local && static_cast<int>(out.size()) < count; ++a) {
    if (a < comfortable_seeds) {
      const double spread = 0.1 * a;  // rad
      for (int d : dofs)
        q0[d] = std::clamp(problem.comfort.neutral[d] + (a == 0 ? 0.0 : spread * gauss(rng)), lo[d], hi[d]);
    } else if (a >= max_attempts) {
      const double spread = 0.6 * static_cast<double>(a - max_attempts) / std::max(1, local);  // rad
      for (int d : dofs) q0[d] = std::clamp(problem.start[d] + spread * gauss(rng), lo[d], hi[d]);
    } else {
      for (int d : dofs) q0[d] = lo[d] + unit(rng) * (hi[d] - lo[d]);
    }
    IkResult r = solve_ik(model, kin, frame, problem.goal.target, q0, ik, rotation, &dofs);
    if (!r.converged || !model.within_limits(r.q)) continue;
    if (comfort) {
      // The solution moved toward comfort; when that lands on a goal already found (refining
      // draws solutions together), the solution as IK found it, so that the goals stay as
      // varied as without comfort (RRT-Connect needs goals in different places).
      const VecX refined = comfort_refined(problem, kin, frame, r.q, dofs, ik, rotation, 24);
      if (!near_any(out, refined, kDuplicateTolerance) && !in_collision(world, cd, refined)) r.q = refined;
    }
    if (problem.goal.orientation != OrientationKind::none && !reached_at(problem, kin, r.q))
      continue;
    // solve_ik clamps every joint into its limits first: a start outside them would move one.
    if (subset && !inactive_unchanged(r.q, problem.start, dofs)) continue;
    if (near_any(out, r.q, kDuplicateTolerance)) continue;
    if (in_collision(world, cd, r.q)) continue;
    out.push_back(r.q);
  }
  if (comfort) {
    std::vector<std::pair<double, VecX>> ranked;
    for (VecX& q : out) ranked.emplace_back(discomfort(model, problem.comfort, q), std::move(q));
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    out.clear();
    for (auto& [d, q] : ranked) out.push_back(std::move(q));
  }
  return out;
}

// ---- RRT-Connect as a planner ------------------------------------------------------------

PlanResult plan_rrtconnect(const PlanProblem& problem, const RrtOptions& options, const StopCondition& stop) {
  const auto t0 = Clock::now();
  PlanResult result;
  result.planner = "rrtconnect";
  result.status = PlanStatus::stalled;
  if (!problem.world) throw std::invalid_argument("plan_rrtconnect: problem has no collision world");
  const CollisionModel& world = *problem.world;
  const KinematicModel& model = world.kinematics();
  result.path.push_back(problem.start);

  CollisionData cd(world);
  KinematicData kin(model);
  const double d0 = distance_to_target(problem, kin, problem.start);
  auto give_up = [&](PlanStatus status, const std::string& note, long long checks) {
    result.status = status;
    result.stalls.push_back(note_record(result.iterations, problem.start, d0, "rrtconnect", note));
    result.posture_checks = cd.posture_checks + checks;
    result.elapsed_ms = ms_since(t0);
    finish_result(problem, result);
    return result;
  };

  if (!model.within_limits(problem.start) || in_collision(world, cd, problem.start))
    return give_up(PlanStatus::stalled, "start posture collides or is outside the joint limits", 0);
  if (problem.goal.kind == GoalKind::look)
    return give_up(PlanStatus::stalled, "RRT-Connect plans towards a position; a look has none", 0);

  const std::vector<int> dofs = active_joints(options.active_dofs, model.num_dof());
  const std::vector<VecX> goals =
      sample_goal_postures(problem, options.goal_samples, options.seed, 400, options.active_dofs);
  if (goals.empty())
    return give_up(PlanStatus::stalled,
                   "no collision-free inverse-kinematics solution at the target", 0);

  const RrtRun run = run_rrtconnect(world, problem.start, goals, dofs, options.time_limit,
                                    options.simplify ? Simplifier::ompl : Simplifier::none, options.time_limit,
                                    options.seed, stop, options.range);
  result.iterations = static_cast<int>(run.tree_states);
  if (!run.exact) {
    if (!run.path.empty()) result.path = run.path;  // approximate: as far as the start tree got
    return give_up(stop.cancelled() ? PlanStatus::cancelled : PlanStatus::limit,
                   "RRT-Connect found no path in " + format_ms(run.solve_ms) + " (" +
                       run.status.asString() + ")",
                   run.posture_checks);
  }
  result.path = run.path;
  result.posture_checks = cd.posture_checks + run.posture_checks;
  // As plan_soo: planning time (goal sampling, solving, simplifying), not the dense re-check.
  result.elapsed_ms = ms_since(t0);
  finish_result(problem, result);
  result.status = result.final_distance <= problem.goal.tolerance ? PlanStatus::reached : PlanStatus::stalled;
  return result;
}

namespace {

// A path the tree ended at whichever of `goals` it met first. The goals come least
// uncomfortable first (sample_goal_postures with a comfort model): the path ends instead at the
// first goal before that one which a waypoint of it reaches by a straight free motion (the
// latest such waypoint; the path is cut there). The hand ends where it would; the posture is
// one a person would rather take. Returns what it did for the escape's note ("" if nothing).
std::string end_at_comfier_goal(const CollisionModel& world, CollisionData& cd, const std::vector<VecX>& goals,
                                std::vector<VecX>& path) {
  const auto met = std::find(goals.begin(), goals.end(), path.back());
  if (met == goals.end()) return "";
  for (auto g = goals.begin(); g != met; ++g)
    for (size_t k = path.size() - 1; k-- > 0;) {
      if (!motion_is_free(world, cd, path[k], *g)) continue;
      path.resize(k + 1);
      path.push_back(*g);
      return "; ends at goal " + std::to_string(g - goals.begin() + 1) + " of " + std::to_string(goals.size()) +
             " (the tree met goal " + std::to_string(met - goals.begin() + 1) + ")";
    }
  return "";
}

}  // namespace

// ---- the escape advisor ------------------------------------------------------------------

Intervention EscapeAdvisor::advise(const StallContext& stall) {
  const auto t0 = Clock::now();
  // What is left of the plan's budget; the time spent here is charged to it on every return.
  const double budget_s = std::max(options_.time_limit - spent_s_, 0.0);
  struct Charge {
    EscapeAdvisor* self;
    Clock::time_point t0;
    ~Charge() { self->spent_s_ += ms_since(t0) / 1000.0; }
  } charge{this, t0};

  Intervention none;
  none.kind = Intervention::Kind::none;
  none.source = name();
  if (!stall.problem || !stall.problem->world) {
    none.note = "no problem given";
    return none;
  }
  const PlanProblem& problem = *stall.problem;
  if (problem.goal.kind == GoalKind::look) {
    none.note = "the escape plans towards a position; a look has none";
    return none;
  }
  const CollisionModel& world = *problem.world;
  const KinematicModel& model = world.kinematics();
  const int n = model.num_dof();
  auto remaining_s = [&] { return budget_s - ms_since(t0) / 1000.0; };
  if (budget_s < 1e-3) {
    none.note = "the escape's time budget (" + format_ms(1000.0 * options_.time_limit) + " for the plan) is spent";
    return none;
  }

  CollisionData cd(world);
  if (stall.posture.size() != n || !model.within_limits(stall.posture) ||
      in_collision(world, cd, stall.posture)) {
    none.note = "trapped posture collides or is outside the joint limits";
    return none;
  }

  SooOptions soo = stall.options ? *stall.options : SooOptions{};
  if (stall.step > 0.0) soo.step = stall.step;
  // The joints SOO moves are the ones the escape moves; the others stay at the trapped
  // posture's values (the goals below are sampled from it).
  const std::vector<int> dofs = active_joints(soo.active_dofs, n);
  PlanProblem from_trap = problem;
  from_trap.start = stall.posture;

  // (b) Postures nearer the target (end effector within half the stalled distance), free, and
  // from which plain SOO with the step in force reaches the target. Half of the samples are
  // uniform in the joint limits (of the active joints), half IK towards random points of that
  // ball.
  auto closer_goals = [&](double deadline_s, unsigned seed) {
    std::vector<VecX> out;
    const double radius = 0.5 * stall.distance;
    if (radius <= 0.0) return out;
    VecX lo, hi;
    sampling_limits(model, lo, hi);
    const int frame = goal_frame(model, problem.goal.frame);
    KinematicData kin(model);
    std::mt19937 rng(static_cast<std::uint32_t>(derived_seed(seed, 0x3c6ef372u)));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    IkOptions ik;
    ik.tolerance = 0.05 * radius;
    ik.max_iterations = 60;
    VecX q = stall.posture;  // the inactive joints keep these values
    const int max_attempts = 600;
    for (int a = 0; a < max_attempts && static_cast<int>(out.size()) < options_.goal_samples; ++a) {
      if (ms_since(t0) / 1000.0 > deadline_s || (stall.stop && (*stall.stop)())) break;
      for (int d : dofs) q[d] = lo[d] + unit(rng) * (hi[d] - lo[d]);
      if (a % 2 == 1) {
        Vec3 dir(gauss(rng), gauss(rng), gauss(rng));
        if (dir.norm() > 0.0) dir.normalize();
        const Vec3 point = problem.goal.target + dir * radius * std::cbrt(unit(rng));
        q = solve_ik(model, kin, frame, point, q, ik, nullptr, &dofs).q;
      }
      if (distance_to_target(problem, kin, q) >= radius) continue;
      if (!model.within_limits(q) || near_any(out, q, kDuplicateTolerance)) continue;
      if (in_collision(world, cd, q)) continue;
      PlanProblem from_here = problem;
      from_here.start = q;
      if (plan_soo(from_here, soo, nullptr).status != PlanStatus::reached) continue;
      out.push_back(q);
    }
    return out;
  };

  // Attempts until one escapes or the budget is spent: each with its own seed (from a stream
  // of the escape's own), IK goals at the target first, then closer postures from which SOO
  // reaches; an attempt gets half of what is left (all of it when little is left).
  std::string tried;
  int attempt = 0;
  while (remaining_s() > 0.02 * options_.time_limit && !(stall.stop && (*stall.stop)())) {
    const unsigned seed = static_cast<unsigned>(derived_seed(options_.seed, 0xe5cafe01u)) + attempts_;
    ++attempts_;
    ++attempt;
    // The first attempt (from the trap, usually the shorter way) gets a third of what is left;
    // the second (from the start, RRT-Connect's own problem) all the rest; later ones (a
    // later stall's) half of what is left, or all of it when little is left.
    const double attempt_s = attempt == 1   ? remaining_s() / 3.0
                             : attempt == 2 ? remaining_s()
                             : remaining_s() > 0.4 * budget_s ? 0.5 * remaining_s() : remaining_s();
    const auto ta = Clock::now();
    auto attempt_left = [&] { return attempt_s - ms_since(ta) / 1000.0; };
    std::string failures;
    // RRT-Connect from `from` to `goals` within what is left of the attempt; the escape it
    // finds is `lead` (the way to `from`) then its path. Notes a failure in `failures`.
    auto try_rrt = [&](const VecX& from, const std::vector<VecX>& goals, const std::string& kind,
                       std::vector<VecX> lead, double range, bool at_target) -> std::optional<Intervention> {
      if (goals.empty()) {
        failures += (failures.empty() ? "" : "; ") + std::string("no ") + kind;
        return std::nullopt;
      }
      const double left = std::max(attempt_left(), 0.05 * attempt_s);
      RrtRun run = run_rrtconnect(world, from, goals, dofs, 0.8 * left, Simplifier::escape, 0.2 * left, seed,
                                  stall.stop ? *stall.stop : StopCondition{}, range);
      if (!run.exact || run.path.size() < 2) {
        failures += (failures.empty() ? "" : "; ") + std::string("RRT-Connect to ") + std::to_string(goals.size()) +
                    " " + kind + " failed (" + run.status.asString() + ")";
        return std::nullopt;
      }
      std::vector<VecX>& path = run.path;
      const std::string comfier =
          at_target && !problem.comfort.empty() ? end_at_comfier_goal(world, cd, goals, path) : std::string();
      Intervention iv;
      iv.kind = Intervention::Kind::follow_postures;
      iv.postures = std::move(lead);
      iv.postures.insert(iv.postures.end(), path.begin() + 1, path.end());
      iv.source = name();
      iv.note = "RRT-Connect escape, " + std::to_string(iv.postures.size()) + " waypoints, " +
                format_ms(ms_since(t0)) + ", attempt " + std::to_string(attempt) + " (goals: " +
                std::to_string(goals.size()) + " " + kind + "; solve " + format_ms(run.solve_ms) + ", simplify " +
                format_ms(run.simplify_ms) + comfier + ")";
      return iv;
    };
    // Every second attempt starts where RRT-Connect on its own would, at the plan's start:
    // the walk back there is the planner's own path (each step of it known free), so soo-auto
    // can solve whatever RRT-Connect solves from the start, with the budget it has left; the
    // walk there and back is shortcut at the end.
    const bool from_start = attempt % 2 == 0 && stall.path && stall.path->size() > 1 &&
                            stall.path->front().size() == n && stall.path->back() == stall.posture;
    if (from_start) {
      if (auto iv = try_rrt(stall.path->front(), sample_goal_postures(problem, options_.goal_samples, seed, 400, soo.active_dofs),
                            "IK postures at the target, from the start",
                            std::vector<VecX>(stall.path->rbegin() + 1, stall.path->rend()), options_.range_from_start, true))
        return *iv;
    } else {
      const std::vector<VecX> goals = sample_goal_postures(from_trap, options_.goal_samples, seed, 400, soo.active_dofs);
      if (auto iv = try_rrt(stall.posture, goals, "IK postures at the target", {}, options_.range, true)) return *iv;
      // No goal posture free of the scene: when none exists even with nothing in the way, no
      // attempt can ever reach (a closer posture counts only if SOO reaches from it), so the
      // escape stops here instead of spending its budget on closer postures and new seeds.
      if (goals.empty()) {
        const FreeReach reach = free_space_reach(problem, stall.posture, dofs, problem.comfort.neutral);
        if (!reach.reachable()) {
          tried = failures + "; the target is out of reach with these joints even with nothing in the way (" +
                  format_cm(reach.distance) + " at best)";
          break;
        }
      }
      if (attempt_left() >= 0.25 * attempt_s)
        if (auto iv = try_rrt(stall.posture, closer_goals(ms_since(t0) / 1000.0 + 0.5 * attempt_left(), seed),
                              "closer postures from which SOO reaches", {}, options_.range, false))
          return *iv;
    }
    if (tried.empty()) tried = failures;
    // No goal postures at all does not change with more time: say so and stop.
    if (!from_start && failures.find("RRT-Connect") == std::string::npos && attempt >= 2) break;
  }
  if (attempt > 1) tried += " (" + std::to_string(attempt) + " attempts)";
  none.note = "no escape found in " + format_ms(ms_since(t0)) + " (" +
              format_ms(1000.0 * (options_.time_limit - spent_s_ - ms_since(t0) / 1000.0)) + " of the plan's budget left): " +
              (tried.empty() ? std::string("no time for an attempt") : tried);
  return none;
}

}  // namespace manikin
