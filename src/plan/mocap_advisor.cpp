// The motion-capture advisor (advisor.hpp): a recorded demonstration as a guide out of a stall.
#include "manikin/advisor.hpp"
#include "manikin/collision.hpp"
#include "manikin/text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace manikin {

Intervention MocapAdvisor::advise(const StallContext& stall) {
  Intervention none;
  if (on_stall_ > 0 && stall.stall_index != on_stall_) return none;
  if (!stall.problem || !stall.problem->world || motion_.postures.empty()) return none;
  const PlanProblem& problem = *stall.problem;
  const CollisionModel& world = *problem.world;
  const KinematicModel& model = world.robot().model;
  const VecX& q = stall.posture;
  if (q.size() != model.num_dof() || motion_.postures.front().size() != model.num_dof()) return none;
  const int n = static_cast<int>(motion_.postures.size());
  if (used_until_ >= n - 1) return none;

  // The joints the recording moves that the task may move (a task on the right arm alone
  // keeps the rest where they are), and the trapped posture with those from frame f.
  std::vector<int> dofs;
  const std::vector<int>* active = stall.options && !stall.options->active_dofs.empty() ? &stall.options->active_dofs : nullptr;
  for (int d : motion_.dofs)
    if (!active || std::find(active->begin(), active->end(), d) != active->end()) dofs.push_back(d);
  if (dofs.empty()) return none;
  auto guided = [&](int f) {
    VecX p = q;
    for (int d : dofs) p[d] = motion_.postures[static_cast<std::size_t>(f)][d];
    for (int d = 0; d < p.size(); ++d) p[d] = std::clamp(p[d], model.lower_limits()[d], model.upper_limits()[d]);
    return p;
  };
  const int near = nearest_frame(motion_, q, used_until_, n, dofs);
  KinematicData kin(model);
  int best = -1;
  double best_cost = stall.distance;
  for (int f = near + 1; f < n; ++f) {
    const double c = goal_error(problem, end_effector_frame(problem, kin, guided(f))).cost;
    if (c < best_cost) {
      best_cost = c;
      best = f;
    }
  }
  if (best < 0) return none;  // the recording's hand comes no nearer the goal from here

  // Guide postures: the frames from the nearest to the best, thinned so that consecutive ones
  // differ by at least a degree at some joint (the planner checks every segment's motion).
  std::vector<VecX> postures;
  VecX last = q;
  for (int f = near + 1; f <= best; ++f) {
    const VecX p = guided(f);
    if (f == best || (p - last).cwiseAbs().maxCoeff() >= pi / 180.0) {
      postures.push_back(p);
      last = p;
    }
  }
  used_until_ = best;
  CollisionData data(world);
  const bool first_free = motion_is_free(world, data, q, postures.front());
  Intervention iv;
  iv.source = kName;
  std::ostringstream note;
  note << "recording " << (label_.empty() ? motion_.source : label_) << ": frames "
       << motion_.frames[static_cast<std::size_t>(near)] << "-" << motion_.frames[static_cast<std::size_t>(best)]
       << " (from the recorded posture nearest the trapped one, to where the recorded hand comes nearest the goal, "
       << shortest_number(std::round(best_cost * 1000.0) / 10.0) << " cm)";
  if (first_free) {
    iv.kind = Intervention::Kind::follow_postures;
    iv.postures = std::move(postures);
  } else {
    // The recorded posture is not reachable straight from here on this body in this scene:
    // the hand's recorded path instead, which SOO follows around the obstacles.
    iv.kind = Intervention::Kind::follow_points;
    for (const VecX& p : postures) iv.points.push_back(end_effector_frame(problem, kin, p).p);
    note << "; as hand points (the recorded posture collides from here)";
  }
  iv.note = note.str();
  return iv;
}

}  // namespace manikin
