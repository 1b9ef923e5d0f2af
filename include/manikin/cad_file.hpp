// STEP (.step, .stp) and IGES (.iges, .igs) files as scene obstacles, through Open CASCADE's
// XDE (docs/cad.md): the file's own length unit, its assembly tree (names, placements), its
// colours; each part tessellated (BRepMesh_IncrementalMesh) into one mesh obstacle in metres.
// Open CASCADE stays behind src/scene/cad_file.cpp.
#pragma once

#include "manikin/scene.hpp"

#include <optional>
#include <string>
#include <vector>

namespace manikin {

struct CadFileOptions {
  // The tessellation's tolerances (BRepMesh_IncrementalMesh): no point of a triangle is farther
  // than `linear_deflection` (m) from the exact surface, and neighbouring triangles of a curved
  // face turn by at most `angular_deflection` (rad). Planar faces are exact whatever these are;
  // a cylinder of radius r gets about pi / acos(1 - d / r) sides (at least 2 pi / angle).
  double linear_deflection = 0.5e-3;
  double angular_deflection = 0.5;
  // The file's length unit in m, replacing the one the file declares (for a file whose header
  // is wrong); unset: the file's own unit, which Open CASCADE reads (STEP's unit context, IGES's
  // global section).
  std::optional<double> unit;
  double scale = 1.0;            // a further factor on every coordinate
  Pose pose = Pose::Identity();  // placement of the file's origin in the scene (m)
  // The parts to keep, by name (a part's unique name, or the name its copies share: "bracket"
  // keeps "bracket-1" and "bracket-2"); empty: every part. A name no part has is an error.
  std::vector<std::string> parts;
};

struct CadPart {
  Obstacle obstacle;             // Kind::mesh, the part's name, vertices in m in the scene
  std::string path;              // where it is in the assembly tree: "housing-assembly/bracket"
  size_t triangles = 0;          // its tessellation's triangle count
  double exact_volume = 0.0;     // m^3, of the exact solids (GProp), after unit and scale
};

struct CadFile {
  std::vector<CadPart> parts;    // in the order of the assembly tree, depth first
  std::string format;            // "STEP" or "IGES"
  double file_unit = 1.0;        // m per length unit the file declares (0 when it declares none)
  std::string file_unit_name;    // e.g. "mm", "m", "in" (empty when unknown)
  std::vector<std::string> all_parts;  // every part's name, also those `parts` left out
};

// A name of CadFileOptions::parts that the file has no part of: an InputError that says which
// (its index in `parts`), so that a scenario can point at it.
class CadPartMissing : public InputError {
 public:
  CadPartMissing(const std::string& file, const std::string& message, size_t index)
      : InputError(file, 0, 0, message), index_(index) {}
  size_t index() const { return index_; }

 private:
  size_t index_;
};

// Whether the path names a file this reader takes (by its extension, any case).
bool is_cad_file(const std::string& path);

// Reads the file (through check_input_file: a regular file within MANIKIN_LIMIT_CAD_BYTES),
// tessellates every part, and returns them. Part names are the assembly tree's: an instance's
// own name when the file gives one, else its product's (a shape's) name, else "part<k>"; names
// that repeat become "<name>-1", "<name>-2", ... in the tree's order. Throws InputError naming
// the file and what is wrong: not a STEP or IGES file, a syntax error, no solid or surface in
// it, a part named in `parts` that it does not have (with the closest name), more triangles
// than MANIKIN_LIMIT_MESH_TRIANGLES in total, non-positive deflections, a part beyond 1 km.
// Open CASCADE's own exceptions become InputError too. The reading runs in a child process
// (fork; the parts come back through a pipe), because Open CASCADE 7.6 crashes on some damaged
// files: a child killed by a signal is an InputError as well. Safe to call from several
// threads at once.
CadFile load_cad_file(const std::string& path, const CadFileOptions& options = {});

}  // namespace manikin
