// Paths in joint space and the traces they leave: the hand's true trace along a path, path
// lengths, distances between traces, and the shortcut of a staircase path.
#pragma once

#include "manikin/collision.hpp"

#include <vector>

namespace manikin {

// The end effector's positions along a path, each straight joint-space segment cut so that
// no point of the robot moves more than `spacing` (m; <= 0: the world's resolution) within a
// piece. The true hand trace of a path whose waypoints are far apart (RRT-Connect), for
// pictures and path lengths. `end_effector` -1: the model's end effector.
std::vector<Vec3> end_effector_trace(const CollisionModel& world, const std::vector<VecX>& path,
                                     int end_effector = -1, double spacing = 0.0);
double polyline_length(const std::vector<Vec3>& points);
// Largest distance from a point of `a` to the nearest point of `b` (m), and the symmetric
// Hausdorff distance max(directed(a, b), directed(b, a)); infinity when either is empty.
double directed_hausdorff(const std::vector<Vec3>& a, const std::vector<Vec3>& b);
double hausdorff_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

// The path with every waypoint dropped that a straight, collision-free joint-space motion
// can skip (motion_is_free, the planner's own check): from each kept waypoint, the farthest
// later one it reaches directly. First and last waypoints are kept; a path of fewer than 3
// is returned as it is. SOO's one-joint-at-a-time staircase becomes a few straight moves, for
// timing and replay (a motion that stops at 50 corners is not how a person moves).
std::vector<VecX> shortcut_path(const CollisionModel& world, const std::vector<VecX>& path);

}  // namespace manikin
