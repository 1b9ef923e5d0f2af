// Pictures of a planned motion as SVG, like the design paper's figures: obstacles, target,
// the arm at regular waypoints, the end-effector trace and the stall points. A planar robot
// gets one top view; a spatial one three orthographic views (top, front, side).
#pragma once

#include "manikin/plan.hpp"

#include <string>

namespace manikin {

struct SvgOptions {
  int waypoints = 12;            // arm drawn at this many evenly spaced postures (plus ends)
  double view_size_px = 420.0;   // size of one view
  std::string title;
};

std::string render_svg(const CollisionModel& world, const PlanProblem& problem,
                       const PlanResult& result, const SvgOptions& options = {});

}  // namespace manikin
