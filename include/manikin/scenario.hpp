// Scenario files (YAML): robot, units, start, target, obstacles, planner settings and
// interventions, converted once to SI. docs/scenario-format.md documents every key.
#pragma once

#include "manikin/plan.hpp"

#include <string>
#include <vector>

namespace manikin {

struct Scenario {
  std::string name;
  std::string description;
  std::string file;              // where it was read from ("<string>" for text)

  Robot robot;
  Scene scene;
  VecX start;                    // rad / m
  Vec3 target = Vec3::Zero();    // m
  double tolerance = 0.005;      // m

  std::string planner = "soo";   // soo | soo-auto | rrtconnect
  SooOptions soo;
  CollisionOptions collision;
  EscapeOptions escape;
  RrtOptions rrt;
  std::vector<ScriptedAction> interventions;

  // The file's units, to print values back in them where that helps the user.
  std::string length_unit = "m";  // mm | cm | m
  std::string angle_unit = "rad"; // deg | rad
};

// Throw InputError ("file:line:col: error: ...") on anything malformed or unknown.
Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const std::string& yaml_text, const std::string& file_name);

// Parses "0.08", "0.08 rad", "4.5 deg", "40 cm", ... (unit words: m cm mm rad deg).
// `default_factor` converts a bare number; throws std::invalid_argument if malformed.
double parse_quantity(const std::string& text, double default_factor, bool angle);

// Runs the scenario's planner (or `planner` when non-empty: soo | soo-auto | rrtconnect),
// with the scenario's interventions as scripted advice for soo and soo-auto.
PlanResult plan_scenario(const Scenario& scenario, const CollisionModel& world,
                         const std::string& planner = "");

}  // namespace manikin
