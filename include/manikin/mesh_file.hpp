// CAD meshes from files (OBJ, STL, 3DS, DAE, glTF/GLB, PLY, FBX, ... through Assimp) as
// scene obstacles.
#pragma once

#include "manikin/scene.hpp"

#include <string>

namespace manikin {

struct MeshFileOptions {
  double scale = 1.0;            // m per file unit (0.001 for a file in mm)
  Pose pose = Pose::Identity();  // placement of the file's origin in the scene (m)
};

// Loads every mesh of the file (node transforms applied, faces triangulated, duplicate
// vertices merged) into one mesh obstacle. Throws InputError naming the file and what is
// wrong (missing, unreadable, not a mesh format Assimp knows, no triangles).
Obstacle load_mesh_file(const std::string& path, const std::string& name, const MeshFileOptions& options = {});

}  // namespace manikin
