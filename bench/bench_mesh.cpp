// Loading a large CAD mesh (Assimp) and building its collision BVH (FCL): the time a user
// waits for a 100k-triangle scene. The mesh is generated (a finely tessellated sphere written
// as OBJ and as binary STL) so the benchmark needs no data files.
#include "manikin/collision.hpp"
#include "manikin/mesh_file.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>

using namespace manikin;
namespace fs = std::filesystem;

namespace {

// A UV sphere of radius 0.5 m with about 2 * nlat * nlon triangles.
void sphere(int nlat, int nlon, std::vector<Vec3>& v, std::vector<std::array<int, 3>>& t) {
  v.clear();
  t.clear();
  for (int i = 0; i <= nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      const double th = pi * i / nlat, ph = 2 * pi * j / nlon;
      v.emplace_back(0.5 * std::sin(th) * std::cos(ph), 0.5 * std::sin(th) * std::sin(ph), 0.5 * std::cos(th));
    }
  auto id = [&](int i, int j) { return i * nlon + (j % nlon); };
  for (int i = 0; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

fs::path write_obj(int triangles) {
  const int n = static_cast<int>(std::sqrt(triangles / 2.0));
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  sphere(n, n, v, t);
  const fs::path p = fs::temp_directory_path() / ("manikin_bench_" + std::to_string(t.size()) + ".obj");
  std::ofstream f(p);
  for (const Vec3& x : v) f << "v " << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  for (const auto& x : t) f << "f " << x[0] + 1 << ' ' << x[1] + 1 << ' ' << x[2] + 1 << '\n';
  return p;
}

fs::path write_stl(int triangles) {
  const int n = static_cast<int>(std::sqrt(triangles / 2.0));
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  sphere(n, n, v, t);
  const fs::path p = fs::temp_directory_path() / ("manikin_bench_" + std::to_string(t.size()) + ".stl");
  std::ofstream f(p, std::ios::binary);
  char header[80] = {};
  f.write(header, 80);
  const auto count = static_cast<std::uint32_t>(t.size());
  f.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& x : t) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) rec[3 + 3 * k + c] = static_cast<float>(v[x[k]][c]);
    f.write(reinterpret_cast<const char*>(rec), sizeof(rec));
    const std::uint16_t attr = 0;
    f.write(reinterpret_cast<const char*>(&attr), 2);
  }
  return p;
}

void load_and_build(benchmark::State& state, const fs::path& file) {
  size_t tris = 0;
  for (auto _ : state) {
    Obstacle o = load_mesh_file(file.string(), "mesh");
    tris = o.triangles.size();
    Scene s;
    s.obstacles.push_back(std::move(o));
    CollisionModel world(make_arm3dof(0.4, 0.3, 0.03), std::move(s));
    benchmark::DoNotOptimize(&world);
  }
  state.counters["triangles"] = static_cast<double>(tris);
}

void BM_LoadObjAndBuildBvh(benchmark::State& state) {
  static const fs::path p = write_obj(static_cast<int>(state.range(0)));
  load_and_build(state, p);
}
void BM_LoadBinaryStlAndBuildBvh(benchmark::State& state) {
  static const fs::path p = write_stl(static_cast<int>(state.range(0)));
  load_and_build(state, p);
}

}  // namespace

BENCHMARK(BM_LoadObjAndBuildBvh)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_LoadBinaryStlAndBuildBvh)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
