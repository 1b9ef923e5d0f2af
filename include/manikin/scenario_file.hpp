// Scenario files (YAML) -> Scenario in SI units, every mistake reported where it is: the
// input boundary of the io layer. docs/scenario-format.md documents every key.
#pragma once

#include "manikin/scenario.hpp"

#include <string>

namespace manikin {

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

}  // namespace manikin
