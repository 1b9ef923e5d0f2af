// Where manikin finds the files it runs or loads beside the code that calls it: the CAD reader's
// executable (cad_file.cpp), the mesh reader's module (mesh_file.cpp) and the CLI's MPI module
// (apps/manikin/study_mpi.cpp).
#pragma once

#include <string>

namespace manikin {

// The path of `name` (executable when `executable`, else readable), looked for in this order:
// the environment variable `env` (a path to the file itself; taken as it is), the folder of the
// binary image that holds this code (a program, or the Python package's module), the running
// program's folder, and the build's bin folder (MANIKIN_BIN_DIR). "" when none has it.
std::string find_helper_file(const std::string& name, const char* env, bool executable);

}  // namespace manikin
