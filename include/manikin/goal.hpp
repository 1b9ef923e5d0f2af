// What a task asks of the end-effector frame, and how far a frame is from it. One type, shared
// by the scenario's task (study layer) and the planning problem (plan layer): a task carries
// its Goal and the problem is made with that very Goal, no field-by-field copy.
#pragma once

#include "manikin/kinematics.hpp"

namespace manikin {

// What the end-effector frame must achieve.
//   reach: its origin within `tolerance` of `target`; optionally also an orientation within
//          `angle_tolerance` (a whole rotation, or one axis of the frame along a direction).
//   look:  its +x axis (the gaze of the manikin's "eyes" frame) within `angle_tolerance` of
//          the direction to `target`; the frame's position is free.
enum class GoalKind { reach, look };
enum class OrientationKind { none, rotation, axis };

struct Goal {
  GoalKind kind = GoalKind::reach;
  Vec3 target = Vec3::Zero();              // m
  double tolerance = 0.005;                // m, end effector to target (reach)
  int frame = -1;                          // the moving frame; -1: the model's end effector
  OrientationKind orientation = OrientationKind::none;  // reach only
  Mat3 rotation = Mat3::Identity();        // orientation == rotation: the frame's rotation
  Vec3 axis = Vec3::UnitZ();               // orientation == axis: this axis of the frame...
  Vec3 direction = Vec3::UnitZ();          // ...along this world direction (unit)
  double angle_tolerance = 0.1745;         // rad (10 deg): orientation (reach), gaze (look)
  // SOO's objective for a reach with orientation: distance + weight * angle (m per rad).
  double orientation_weight = 0.1;
};

// How far the end-effector frame is from the goal.
struct GoalError {
  double distance = 0.0;  // m: reach, origin to target; look, the target's distance from the gaze ray
  double angle = 0.0;     // rad: orientation (0 when the reach has none), or gaze to target
  double cost = 0.0;      // SOO's objective: reach distance (+ weight * angle), look angle
  bool reached = false;
};
GoalError goal_error(const Goal& goal, const Frame& end_effector);

// The frame a goal moves: goal.frame, or the model's end effector (the last frame when the
// model names none). The one place that resolves the default.
int goal_frame(const KinematicModel& model, int frame);

// The angle between two vectors (rad), accurate at small angles.
double angle_between(const Vec3& a, const Vec3& b);

}  // namespace manikin
