// Writing results: result.json, trajectory.csv, all files written atomically.
#pragma once

#include "manikin/scenario.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace manikin {

nlohmann::json result_to_json(const Scenario& scenario, const PlanResult& result);
// result.json's `stalls`: per stall and answer, what happened (the studio sends these alone).
nlohmann::json stalls_to_json(const PlanResult& result);
// JSON text for a person and a program: one key per line, short lists of numbers (postures,
// points) on one line, longer lists one item per line.
std::string format_json(const nlohmann::json& j);
// index, q1..qn, x, y, z (the end effector), task (1-based index of the task the waypoint
// belongs to).
std::string trajectory_csv(const Scenario& scenario, const PlanResult& result);

// Writes `content` to `path` through a temporary file in the same folder and a rename, so a
// reader never sees half a file. Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& content);

// Exit status of `manikin plan` for a result: 0 reached, 3 stalled, 4 iteration limit
// (2 is reserved for bad input, 1 for internal errors).
int exit_status(PlanStatus status);

}  // namespace manikin
