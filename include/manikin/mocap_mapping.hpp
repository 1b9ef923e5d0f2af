// The marker mapping file (YAML): which marker (or BVH joint) sits where on the manikin, with
// what weight, and how the lab's axes turn into the manikin's. docs/mocap.md describes the
// format; the shipped mappings are built in (builtin_marker_mapping) and printed by
// `manikin mapping NAME` as a start for one's own.
#pragma once

#include "manikin/mocap.hpp"
#include "manikin/retarget.hpp"

#include <string>
#include <vector>

namespace manikin {

// Reads a mapping file; located errors (file:line:col) for an unknown key (with a
// suggestion), a missing field, a bad axis, a non-positive weight, a duplicated marker.
MarkerMapping load_marker_mapping(const std::string& path);
MarkerMapping parse_marker_mapping(const std::string& text, const std::string& file_name);

// The shipped mappings: "vicon_upper_limb" (the upper-limb marker set of the shared Vicon
// recording), "arm26" (OpenSim's arm26 model markers), "cmu_bvh" (the CMU BVH skeleton),
// "upper_body_13" (13 markers on the trunk, head and arms, like the design paper's),
// "cluster_triads" (three markers per segment, as the C3D sample gait trial's).
const std::vector<std::string>& builtin_marker_mappings();
// The YAML text of a shipped mapping; throws InputError naming the known ones otherwise.
const std::string& builtin_marker_mapping_yaml(const std::string& name);
MarkerMapping builtin_marker_mapping(const std::string& name);

// A name of a shipped mapping or a path to a mapping file.
MarkerMapping marker_mapping(const std::string& name_or_path);

// The shipped mapping that binds most of the recording's markers (BVH: of its joints), or
// throws InputError when none binds at least three.
MarkerMapping guess_marker_mapping(const MarkerTrajectory& recording, bool bvh);

}  // namespace manikin
