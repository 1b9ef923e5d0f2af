// The environment: obstacles and targets, plain data in SI units.
#pragma once

#include "manikin/core.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace manikin {

struct Obstacle {
  enum class Kind { box, sphere, mesh };
  std::string name;
  Kind kind = Kind::box;
  Pose pose = Pose::Identity();        // box: centre and axes; sphere: centre; mesh: placement
  Vec3 size = Vec3::Zero();            // box full sizes
  double radius = 0.0;                 // sphere
  std::vector<Vec3> vertices;          // mesh, in the obstacle's own frame
  std::vector<std::array<int, 3>> triangles;
  // A mesh known to bound a convex solid (triangle prisms): collides as one convex polytope,
  // which is much cheaper than a triangle BVH.
  bool convex = false;
  // The colour the file gives the solid (red, green, blue in [0, 1]; STEP and IGES parts,
  // cad_file.hpp), if any. Pictures may use it; collision ignores it.
  std::optional<std::array<double, 3>> color;
};

Obstacle make_box(std::string name, const Vec3& center, const Vec3& size,
                  const Mat3& rotation = Mat3::Identity());
Obstacle make_sphere(std::string name, const Vec3& center, double radius);

// Appends the surface of an axis-aligned box (centre c, full sizes s) to a triangle mesh, each
// face cut into squares of side about h, two triangles each, wound outwards: a non-convex
// mesh as far as FCL knows, of a chosen triangle count (test and benchmark scenes).
void append_box_surface(std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles, const Vec3& c,
                        const Vec3& s, double h);
// A triangle extruded into a solid prism of the given thickness along its normal, centred on
// the triangle's plane (a planar scene's triangle with z = 0 becomes a prism along z).
Obstacle make_triangle_prism(std::string name, const Vec3& a, const Vec3& b, const Vec3& c,
                             double thickness);
// A cylinder (radius, length between its flat ends, along `axis` through `center`) and a
// capsule (a cylinder of that length with hemispherical ends: the segment of that length
// swept by a sphere) as convex polyhedra of `segments` sides that CONTAIN the exact solid:
// their vertices lie at radius / cos(pi / segments) (the capsule's caps likewise in latitude),
// so a posture the planner finds free is free of the exact solid too; the solid is
// over-sized by at most 1 / cos(pi / segments) - 1 of its radius (0.48 % at 32 segments; the
// capsule's caps, with segments / 4 rings each, by up to 2.5 %).
// Convex: FCL collides each as one polytope. Throws std::invalid_argument for a non-positive
// radius or length, a zero axis or fewer than 8 segments.
Obstacle make_cylinder(std::string name, const Vec3& center, double radius, double length,
                       const Vec3& axis = Vec3::UnitZ(), int segments = 32);
Obstacle make_capsule(std::string name, const Vec3& center, double radius, double length,
                      const Vec3& axis = Vec3::UnitZ(), int segments = 32);

Obstacle make_mesh(std::string name, std::vector<Vec3> vertices,
                   std::vector<std::array<int, 3>> triangles, const Pose& pose = Pose::Identity());

// The obstacle's surface as triangles in world coordinates (for pictures and meshes' BVHs).
void obstacle_triangles(const Obstacle& o, std::vector<Vec3>& vertices,
                        std::vector<std::array<int, 3>>& triangles);

// Whether the point p (world) lies inside the obstacle's solid: a box or a sphere exactly; a
// mesh by the parity of its surface crossings along three rays (the majority of the three, so
// a ray grazing an edge does not decide alone). A mesh that does not close a volume (a single
// sheet) contains nothing.
bool obstacle_contains(const Obstacle& o, const Vec3& p);

struct Scene {
  std::vector<Obstacle> obstacles;
};

// The name of the obstacle nearest to p ("" when the scene is empty), by the distance to its
// surface's vertices and to its bounding box (a sphere exactly): good enough to name what a
// hand is next to, not a clearance.
std::string nearest_obstacle(const Scene& scene, const Vec3& p);

}  // namespace manikin
