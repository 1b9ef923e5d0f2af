// Pictures of a planned motion as SVG, like the design paper's figures: obstacles, target,
// the arm at regular waypoints, the end-effector trace and the stall points. A planar robot
// gets one top view; a spatial one three orthographic views (top, front, side). A retargeted
// motion-capture recording gets its own picture (render_mocap_svg).
#pragma once

#include "manikin/plan.hpp"
#include "manikin/retarget.hpp"

#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace manikin {

// A target to draw: a reach target (cross and tolerance circle), or a look target (cross
// and the line of sight from the eyes at the end of the look).
struct SvgTarget {
  Vec3 point = Vec3::Zero();
  double tolerance = 0.0;        // m
  std::string label;             // drawn beside the cross (empty: none)
  bool gaze = false;
  Vec3 eyes = Vec3::Zero();      // gaze: where the line of sight starts
};

struct SvgOptions {
  int waypoints = 12;            // arm drawn at this many evenly spaced postures (plus ends)
  double view_size_px = 420.0;   // size of one view
  std::string title;
  // The targets of a task sequence; empty: the problem's own target.
  std::vector<SvgTarget> targets;
};

std::string render_svg(const CollisionModel& world, const PlanProblem& problem,
                       const PlanResult& result, const SvgOptions& options = {});

// A retargeted motion (retarget.hpp) as SVG: three orthographic views of the manikin at
// evenly spaced frames (the earlier ones faded), the measured markers as dots and, when
// `model_points` is given, the points of the body they were fitted to (small x) with a
// thin line between each pair; below them, the per-frame marker RMS (mm) over time and each
// marker's RMS over the trial. Views for a body that faces +x with y to its left and z up: top
// (from above, x-y), front (from +x, looking at the face: y-z) and side (from its right, -y:
// x-z).
struct MocapSvgOptions {
  int frames = 6;                // postures drawn, evenly spaced, first and last included
  double view_size_px = 340.0;   // size of one view
  std::string title;             // empty: the recording's name
  std::string subtitle;          // a line under the title (empty: frames, rate, RMS)
  // Where the mapping's points sit on the body at a posture (MarkerIk::model_points); empty:
  // the model's points are not drawn.
  std::function<std::vector<Vec3>(const VecX&)> model_points;
};
std::string render_mocap_svg(const Robot& robot, const MocapMotion& motion, const MocapSvgOptions& options = {});

// A line (or step) chart as a standalone <svg> element: axes with ticks, a legend, optional
// vertical marks (e.g. where each task starts).
struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  std::string colour;            // empty: from a palette
  bool step = false;             // a step chart (scores)
  bool dashed = false;
};
struct ChartOptions {
  std::string title, xlabel, ylabel;
  double ymin = std::numeric_limits<double>::quiet_NaN();  // NaN: from the data
  double ymax = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<double, std::string>> marks;       // x, label
};
std::string svg_line_chart(std::vector<ChartSeries> series, const ChartOptions& options);

// A number with `precision` significant digits for HTML (infinity as its sign, NaN as a
// dash); text goes through xml_escape (core.hpp).
std::string html_number(double v, int precision = 3);

}  // namespace manikin
