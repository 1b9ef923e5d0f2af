// Writing a scenario's MuJoCo model to files (io layer; the MJCF text is physics.hpp's make_mjcf).
#pragma once

#include "manikin/physics.hpp"
#include "manikin/scenario.hpp"

#include <string>

namespace manikin {

// The options `manikin export-mjcf` uses: servos, damping 2 N m s/rad, the implicit
// integrator, mesh files (for the meshes written whole), and the scenario's start posture as
// the keyframe.
MjcfOptions mjcf_export_options(const Scenario& scenario);

// Writes the scenario's model for MuJoCo's viewer: out_dir/model.xml and out_dir/meshes/*.stl
// (atomically, creating the folders). Returns the XML's path. Throws std::runtime_error when a
// file cannot be written.
std::string write_mjcf_files(const Scenario& scenario, const std::string& out_dir);
std::string write_mjcf_files(const Scenario& scenario, const std::string& out_dir,
                             const MjcfOptions& options);

}  // namespace manikin
