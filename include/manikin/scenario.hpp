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

  // Where the start posture was given (1-based; 0 when unknown), so that checks made after
  // parsing, against the collision world, can still point at the file.
  struct Location {
    int line = 0;
    int column = 0;
  };
  Location start_location;
};

// Throw InputError ("file:line:col: error: ...") on anything malformed or unknown.
Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const std::string& yaml_text, const std::string& file_name);

// Parses "0.08", "0.08 rad", "4.5 deg", "40 cm", ... (unit words: m cm mm rad deg).
// `default_factor` converts a bare number; throws std::invalid_argument if malformed.
double parse_quantity(const std::string& text, double default_factor, bool angle);

// One scripted intervention written as YAML, e.g. "{on_stall: 1, set_step: 0.06 rad}" (the
// CLI's --intervene), in the scenario's units and checked against its robot. Errors name
// `origin` as their file.
ScriptedAction parse_intervention(const Scenario& scenario, const std::string& yaml_text,
                                  const std::string& origin);

// Checks that need the collision world: the start posture must be free. Throws InputError
// located at the start posture.
void check_scenario_world(const Scenario& scenario, const CollisionModel& world);

// The planning question of a scenario in a collision world built from it.
PlanProblem make_problem(const Scenario& scenario, const CollisionModel& world);

// Runs the scenario's planner (or `planner` when non-empty: soo | soo-auto | rrtconnect),
// with the scenario's interventions as scripted advice for soo and soo-auto.
PlanResult plan_scenario(const Scenario& scenario, const CollisionModel& world,
                         const std::string& planner = "");

}  // namespace manikin
