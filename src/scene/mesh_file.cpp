#include "manikin/mesh_file.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace manikin {

Obstacle load_mesh_file(const std::string& path, const std::string& name, const MeshFileOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, 0, 0, "no such mesh file");
  if (fs::is_directory(path, ec)) throw InputError(path, 0, 0, "is a folder, not a mesh file");
  if (!std::ifstream(path)) throw InputError(path, 0, 0, "cannot be read");
  if (!(options.scale > 0.0) || !std::isfinite(options.scale))
    throw InputError(path, 0, 0, "the mesh scale must be a positive number");

  Assimp::Importer importer;
  // Points and lines are dropped: only surfaces collide.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                aiProcess_SortByPType | aiProcess_FindDegenerates | aiProcess_DropNormals);
  if (!scene) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "not a mesh format that Assimp reads";
    throw InputError(path, 0, 0, "cannot load the mesh: " + why);
  }
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const int base = static_cast<int>(vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const Vec3 x(p.x, p.y, p.z);
      if (!x.allFinite()) throw InputError(path, 0, 0, "mesh '" + std::string(mesh->mName.C_Str()) + "' has a non-finite vertex");
      vertices.push_back(options.scale * x);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines, if any survived
      triangles.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                           base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (triangles.empty()) throw InputError(path, 0, 0, "the file holds no triangles");
  return make_mesh(name, std::move(vertices), std::move(triangles), options.pose);
}

}  // namespace manikin
