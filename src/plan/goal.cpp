// How far an end-effector frame is from a goal: the one measure that SOO ranks by, that says
// when a task is reached, and that the results, the escape and the evaluation report.
#include "manikin/goal.hpp"

#include <cmath>

namespace manikin {

double angle_between(const Vec3& a, const Vec3& b) {
  // atan2 of |a x b| and a.b: accurate at small angles, where acos of a dot product is not.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

int goal_frame(const KinematicModel& model, int frame) { return model.frame_or_end_effector(frame); }

GoalError goal_error(const Goal& goal, const Frame& f) {
  GoalError e;
  if (goal.kind == GoalKind::look) {
    const Vec3 gaze = f.R.col(0);
    const Vec3 to = goal.target - f.p;
    e.angle = angle_between(gaze, to);
    // The target's distance from the gaze ray (from the eyes when it is behind them).
    const double along = to.dot(gaze);
    e.distance = along > 0.0 ? (to - along * gaze).norm() : to.norm();
    e.cost = e.angle;
    e.reached = e.angle <= goal.angle_tolerance;
    return e;
  }
  e.distance = (f.p - goal.target).norm();
  switch (goal.orientation) {
    case OrientationKind::none: break;
    case OrientationKind::rotation: {
      // The angle of the rotation taking the frame to the target rotation.
      const Eigen::AngleAxisd d(goal.rotation.transpose() * f.R);
      e.angle = std::abs(d.angle());
      break;
    }
    case OrientationKind::axis: e.angle = angle_between(f.R * goal.axis, goal.direction); break;
  }
  e.cost = e.distance + goal.orientation_weight * e.angle;
  e.reached = e.distance <= goal.tolerance &&
              (goal.orientation == OrientationKind::none || e.angle <= goal.angle_tolerance);
  return e;
}

}  // namespace manikin
