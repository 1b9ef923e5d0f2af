// CAD meshes through Assimp: formats, units, placement, errors.
#include "manikin/collision.hpp"
#include "manikin/mesh_file.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

using namespace manikin;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("manikin-mesh-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                  "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(d);
  return d;
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A 100 mm cube with one corner at the origin, as OBJ (quads: Assimp triangulates them).
const char* kCubeObj =
    "# cube, mm\n"
    "v 0 0 0\nv 100 0 0\nv 100 100 0\nv 0 100 0\nv 0 0 100\nv 100 0 100\nv 100 100 100\nv 0 100 100\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// One triangle as ASCII STL.
const char* kTriangleStl =
    "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
    "  endloop\n endfacet\nendsolid t\n";

Eigen::AlignedBox3d bounds(const Obstacle& o) {
  Eigen::AlignedBox3d b;
  for (const Vec3& v : o.vertices) b.extend(o.pose * v);
  return b;
}
}  // namespace

TEST(MeshFile, ObjWithUnitsAndPose) {
  const fs::path d = temp_dir();
  write(d / "cube.obj", kCubeObj);
  MeshFileOptions opt;
  opt.scale = 0.001;  // mm
  opt.pose.translation() = Vec3(0.5, 0, 0);
  const Obstacle o = load_mesh_file((d / "cube.obj").string(), "cube", opt);
  EXPECT_EQ(o.kind, Obstacle::Kind::mesh);
  EXPECT_EQ(o.triangles.size(), 12u);
  EXPECT_EQ(o.vertices.size(), 8u);  // duplicates merged
  const auto b = bounds(o);
  EXPECT_NEAR((b.min() - Vec3(0.5, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((b.max() - Vec3(0.6, 0.1, 0.1)).norm(), 0, 1e-12);
  // It collides where it is: a sphere-tipped arm reaching into the cube.
  Scene s;
  s.obstacles.push_back(o);
  CollisionModel world(make_arm3dof(0.3, 0.25, 0.01), s);
  CollisionData data(world);
  EXPECT_TRUE(in_collision(world, data, Vec3(0.1, 0.08, 0)));   // hand at about x = 0.55
  EXPECT_FALSE(in_collision(world, data, Vec3(2.0, 0, 0)));     // turned away
}

TEST(MeshFile, AsciiStl) {
  const fs::path d = temp_dir();
  write(d / "t.stl", kTriangleStl);
  const Obstacle o = load_mesh_file((d / "t.stl").string(), "t");
  EXPECT_EQ(o.triangles.size(), 1u);
}

TEST(MeshFile, ErrorsNameTheFile) {
  const fs::path d = temp_dir();
  try {
    load_mesh_file((d / "missing.obj").string(), "x");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.obj"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no such mesh file"), std::string::npos);
  }
  write(d / "junk.obj", "this is not\na mesh at all\n");
  EXPECT_THROW(load_mesh_file((d / "junk.obj").string(), "x"), InputError);
  write(d / "empty.stl", "");
  EXPECT_THROW(load_mesh_file((d / "empty.stl").string(), "x"), InputError);
  EXPECT_THROW(load_mesh_file(d.string(), "x"), InputError);  // a folder
}

TEST(MeshFile, ScenarioReferencesAFileRelativeToItself) {
  const fs::path d = temp_dir();
  write(d / "cube.obj", kCubeObj);
  const std::string yaml =
      "name: mesh-scene\n"
      "units: {length: cm, angle: deg}\n"
      "robot: {preset: arm3dof, links: [30, 25], radius: 1}\n"
      "start: [120, 0, 0]\n"
      "target: [0, 40, 0]\n"
      "obstacles:\n"
      "  - {type: mesh, name: cube, file: cube.obj, units: mm, position: [50, 0, 0], rotation: [0, 0, 90]}\n";
  write(d / "s.yaml", yaml);
  const Scenario s = load_scenario((d / "s.yaml").string());
  ASSERT_EQ(s.scene.obstacles.size(), 1u);
  const auto b = bounds(s.scene.obstacles[0]);
  // Turned 90 deg about z then moved to x = 0.5 m: x in [0.4, 0.5], y in [0, 0.1].
  EXPECT_NEAR(b.min().x(), 0.4, 1e-9);
  EXPECT_NEAR(b.max().x(), 0.5, 1e-9);
  EXPECT_NEAR(b.max().y(), 0.1, 1e-9);

  // A missing file: located at the 'file' key of the scenario.
  std::string bad = yaml;
  bad.replace(bad.find("cube.obj"), 8, "nope.obj");
  write(d / "bad.yaml", bad);
  try {
    load_scenario((d / "bad.yaml").string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 7);
    EXPECT_NE(e.message().find("nope.obj"), std::string::npos);
  }
}

TEST(MeshFile, SharedFurnitureMeshesLoad) {
  const fs::path dir = fs::path(MANIKIN_SOURCE_DIR) / ".." / "shared" / "data" / "scenes";
  if (!fs::exists(dir)) GTEST_SKIP() << "../shared/data/scenes is absent: skipping the real furniture meshes";
  int loaded = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const auto ext = entry.path().extension().string();
    if (ext != ".stl" && ext != ".obj") continue;
    const auto t0 = std::chrono::steady_clock::now();
    const Obstacle o = load_mesh_file(entry.path().string(), entry.path().stem().string());
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GT(o.triangles.size(), 10u) << entry.path();
    Scene s;
    s.obstacles.push_back(o);
    CollisionModel world(make_arm3dof(0.4, 0.3, 0.03), s);  // builds its BVH
    std::cout << "  " << entry.path().filename().string() << ": " << o.triangles.size() << " triangles, "
              << ms << " ms\n";
    ++loaded;
  }
  EXPECT_GT(loaded, 3);
}
