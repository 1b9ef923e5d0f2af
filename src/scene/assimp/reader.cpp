// manikin-mesh-reader.so: mesh files through Assimp (mesh_reader.hpp says why a module). The
// checks that must come before Assimp's own post-processing are made here; the caller
// (load_mesh_file) checks the sizes, the vertices and the counts.
#define MANIKIN_MESH_READER_DEFINES_IT  // the definition, not mesh_reader.hpp's weak declaration
#include "../mesh_reader.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

extern "C" __attribute__((visibility("default"))) void manikin_read_mesh_v1(const manikin::mesh_reader::Request& request,
                                                                            manikin::mesh_reader::Result& result) {
  result = {};
  Assimp::Importer importer;
  // Points and lines are dropped: only surfaces collide.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Read first, post-process after checking the polygons: Assimp triangulates a polygon of n
  // corners in O(n^2), so one face of 200 000 indices would take a minute.
  const aiScene* scene = importer.ReadFile(request.path, 0);
  const auto failed = [&] {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "not a mesh format that Assimp reads";
    result.error = "cannot load the mesh: " + why;
  };
  if (!scene) return failed();
  // The faces as read, before any post-processing trusts them: Assimp's triangulation asserts
  // (and Debian's build aborts) when a mesh's primitive types disagree with its faces, which
  // its PLY reader lets through on a malformed header (a fuzzer found it); an index past the
  // vertices would be read out of bounds. The importer owns the scene and lets it be changed
  // (its post-processing steps do the same): the types are set from the faces themselves.
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    aiMesh* mesh = const_cast<aiMesh*>(scene->mMeshes[m]);
    const std::string where = "mesh '" + std::string(mesh->mName.C_Str()) + "'";
    unsigned types = 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices > request.max_corners) {
        result.error = "face " + std::to_string(f + 1) + " of " + where + " has " + std::to_string(face.mNumIndices) +
                       " corners, more than the limit of " + std::to_string(request.max_corners) +
                       " (set MANIKIN_LIMIT_POLYGON_VERTICES to allow more)";
        return;
      }
      if (face.mNumIndices == 0) {
        result.error = "face " + std::to_string(f + 1) + " of " + where + " has no corners";
        return;
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= mesh->mNumVertices) {
          result.error = "face " + std::to_string(f + 1) + " of " + where + " names vertex " +
                         std::to_string(face.mIndices[k]) + " of " + std::to_string(mesh->mNumVertices);
          return;
        }
      types |= face.mNumIndices == 1   ? aiPrimitiveType_POINT
               : face.mNumIndices == 2 ? aiPrimitiveType_LINE
               : face.mNumIndices == 3 ? aiPrimitiveType_TRIANGLE
                                       : aiPrimitiveType_POLYGON;
    }
    mesh->mPrimitiveTypes = types;
  }
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                       aiProcess_PreTransformVertices | aiProcess_SortByPType |
                                       aiProcess_FindDegenerates | aiProcess_DropNormals);
  if (!scene) return failed();
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    manikin::mesh_reader::Mesh out;
    out.name = mesh->mName.C_Str();
    out.vertices.reserve(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      out.vertices.push_back({p.x, p.y, p.z});
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines, if any survived
      out.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
    }
    result.meshes.push_back(std::move(out));
  }
}
