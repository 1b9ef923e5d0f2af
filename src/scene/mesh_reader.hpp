// Between load_mesh_file (mesh_file.cpp) and Assimp, which reads the mesh formats: Assimp is in
// a module of its own, manikin-mesh-reader.so (assimp/reader.cpp), which load_mesh_file loads
// on the first mesh file. Why: Assimp and its libraries took about 7 ms of dynamic loading at
// every start of every program, and most runs read no mesh file (docs/performance.md). A program
// that links assimp/reader.cpp itself (the mesh fuzzer) calls it directly.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace manikin::mesh_reader {

struct Request {
  std::string path;
  std::uint64_t max_corners = 0;  // a face with more corners is an error (before triangulating)
};

struct Mesh {
  std::string name;
  std::vector<std::array<double, 3>> vertices;         // as in the file (no scale)
  std::vector<std::array<unsigned, 3>> triangles;      // into `vertices`
};

struct Result {
  std::vector<Mesh> meshes;  // triangulated, identical vertices joined, node transforms applied
  std::string error;         // what is wrong with the file ("" when it was read)
};

using ReadFunction = void (*)(const Request&, Result&);
inline constexpr const char* kFunction = "manikin_read_mesh_v1";
inline constexpr const char* kModule = "manikin-mesh-reader.so";

}  // namespace manikin::mesh_reader

// The module's one exported function: weak for load_mesh_file, which calls it directly where
// assimp/reader.cpp is linked into the program (the mesh fuzzer) and loads the module elsewhere.
#ifndef MANIKIN_MESH_READER_DEFINES_IT
extern "C" void manikin_read_mesh_v1(const manikin::mesh_reader::Request& request,
                                     manikin::mesh_reader::Result& result) __attribute__((weak));
#endif
