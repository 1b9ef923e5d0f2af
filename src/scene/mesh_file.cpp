#include "manikin/mesh_file.hpp"
#include "manikin/input_file.hpp"

#include "manikin/helper_file.hpp"
#include "mesh_guard.hpp"
#include "mesh_reader.hpp"

#include <cmath>
#include <fstream>
#include <mutex>

#include <dlfcn.h>

namespace manikin {

namespace {
constexpr double kMaxMeshExtent = 1000.0;  // m from the file's origin, after scaling

// Assimp's reader: linked into this program (the mesh fuzzer), else the module, loaded once
// (mesh_reader.hpp). `path` is the mesh file that asked, for the error when there is no reader.
mesh_reader::ReadFunction mesh_reader_function(const std::string& path) {
  if (&manikin_read_mesh_v1 != nullptr) return &manikin_read_mesh_v1;
  static std::once_flag once;
  static mesh_reader::ReadFunction read = nullptr;
  static std::string why;
  std::call_once(once, [] {
    const std::string module = find_helper_file(mesh_reader::kModule, "MANIKIN_MESH_READER", false);
    if (module.empty()) {
      why = std::string("the mesh reader '") + mesh_reader::kModule +
            "' is not beside this program (set MANIKIN_MESH_READER to its path)";
      return;
    }
    void* handle = ::dlopen(module.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept for the process's life
    if (!handle) {
      why = "cannot load the mesh reader " + module + ": " + ::dlerror();
      return;
    }
    read = reinterpret_cast<mesh_reader::ReadFunction>(::dlsym(handle, mesh_reader::kFunction));
    if (!read) why = module + " has no " + mesh_reader::kFunction;
  });
  if (!read) throw InputError(path, 0, 0, "cannot read mesh files here: " + why);
  return read;
}
}  // namespace

Obstacle load_mesh_file(const std::string& path, const std::string& name, const MeshFileOptions& options) {
  const std::uintmax_t size = check_input_file(path, "mesh file", input_limit("MESH_BYTES", kMaxMeshBytes), "MESH_BYTES");
  if (!std::ifstream(path)) throw InputError(path, 0, 0, "cannot be read");
  if (!(options.scale > 0.0) || !std::isfinite(options.scale))
    throw InputError(path, 0, 0, "the mesh scale must be a positive number");
  // What Assimp would allocate or loop over without bound, checked first (mesh_guard.cpp).
  check_mesh_counts(path, size);

  mesh_reader::Request request;
  request.path = path;
  request.max_corners = input_limit("POLYGON_VERTICES", kMaxPolygonVertices);
  mesh_reader::Result read;
  mesh_reader_function(path)(request, read);
  if (!read.error.empty()) throw InputError(path, 0, 0, read.error);
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (const mesh_reader::Mesh& mesh : read.meshes) {
    const int base = static_cast<int>(vertices.size());
    for (const std::array<double, 3>& p : mesh.vertices) {
      const Vec3 x = options.scale * Vec3(p[0], p[1], p[2]);
      if (!x.allFinite()) throw InputError(path, 0, 0, "mesh '" + mesh.name + "' has a non-finite vertex");
      if (x.cwiseAbs().maxCoeff() > kMaxMeshExtent)
        throw InputError(path, 0, 0, "mesh '" + mesh.name + "' has a vertex " +
                                         std::to_string(x.cwiseAbs().maxCoeff()) + " m from its origin after scaling, beyond " +
                                         std::to_string(static_cast<int>(kMaxMeshExtent)) +
                                         " m (is the unit or the scale right?)");
      vertices.push_back(x);
    }
    for (const std::array<unsigned, 3>& t : mesh.triangles)
      triangles.push_back({base + static_cast<int>(t[0]), base + static_cast<int>(t[1]), base + static_cast<int>(t[2])});
  }
  if (triangles.empty()) throw InputError(path, 0, 0, "the file holds no triangles");
  const std::uintmax_t max_triangles = input_limit("MESH_TRIANGLES", kMaxMeshTriangles);
  if (triangles.size() > max_triangles)
    throw InputError(path, 0, 0, "the mesh has " + std::to_string(triangles.size()) + " triangles, more than the limit of " +
                                     std::to_string(max_triangles) + " (simplify it in the CAD tool, or set MANIKIN_LIMIT_MESH_TRIANGLES)");
  return make_mesh(name, std::move(vertices), std::move(triangles), options.pose);
}

}  // namespace manikin
