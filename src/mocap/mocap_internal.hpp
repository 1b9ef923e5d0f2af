// Helpers shared by the motion-capture readers (src/mocap/); not a public header.
#pragma once

#include <string>

namespace manikin::mocap_detail {

// The whole file, after checking that it is a regular file of at most kMaxMocapFileBytes
// (InputError naming the file otherwise). `what`: "C3D", "TRC", "BVH" for the messages.
std::string read_mocap_file(const std::string& path, const char* what);

// Metres per unit for "mm", "cm", "m" (case and blanks ignored); 0 for anything else.
double length_unit_factor(const std::string& unit);

}  // namespace manikin::mocap_detail
