// The scene's FCL geometry, built once (SceneGeometry) and shared read-only by the collision
// models made on it.
#include "collision_internal.hpp"

namespace manikin {

namespace {

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> mesh_bvh(const Obstacle& o) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(o.triangles.size());
  for (const auto& t : o.triangles) tris.emplace_back(t[0], t[1], t[2]);
  bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(o.vertices.size()));
  bvh->addSubModel(o.vertices, tris);
  bvh->endModel();
  return bvh;
}

// Oriented bounding box of a mesh obstacle (axes from its first triangle's normal and
// longest edge), as an FCL box placed in the world.
std::unique_ptr<fcl::CollisionObjectd> mesh_bounding_box(const Obstacle& o) {
  const auto& t = o.triangles.front();
  const Vec3 a = o.vertices[t[0]], b = o.vertices[t[1]], c = o.vertices[t[2]];
  Vec3 z = (b - a).cross(c - a).normalized();
  Vec3 e = b - a;
  if ((c - b).norm() > e.norm()) e = c - b;
  if ((a - c).norm() > e.norm()) e = a - c;
  const Vec3 x = (e - e.dot(z) * z).normalized();
  Mat3 R;
  R << x, z.cross(x), z;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& v : o.vertices) {
    const Vec3 l = R.transpose() * v;
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  Frame f;
  f.R = R;
  f.p = R * (0.5 * (lo + hi));
  const Frame placed = Frame::from_pose(o.pose) * f;
  auto box = std::make_unique<fcl::CollisionObjectd>(
      std::make_shared<fcl::Boxd>((hi - lo).cwiseMax(Vec3::Constant(1e-9))), to_fcl(placed));
  box->computeAABB();
  return box;
}

Geometry obstacle_geometry(const Obstacle& o) {
  switch (o.kind) {
    case Obstacle::Kind::box: return std::make_shared<fcl::Boxd>(o.size);
    case Obstacle::Kind::sphere: return std::make_shared<fcl::Sphered>(o.radius);
    case Obstacle::Kind::mesh: {
      if (o.convex) {
        auto verts = std::make_shared<std::vector<fcl::Vector3d>>(o.vertices.begin(), o.vertices.end());
        auto faces = std::make_shared<std::vector<int>>();
        for (const auto& t : o.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
        return std::make_shared<fcl::Convexd>(verts, static_cast<int>(o.triangles.size()), faces);
      }
      return mesh_bvh(o);
    }
  }
  return nullptr;
}

// The exact world bounding box of an obstacle.
Bounds obstacle_bounds(const Obstacle& o) {
  const Frame F = Frame::from_pose(o.pose);
  switch (o.kind) {
    case Obstacle::Kind::box: return box_bounds(F.R, F.p, 0.5 * o.size);
    case Obstacle::Kind::sphere: return Bounds{F.p - Vec3::Constant(o.radius), F.p + Vec3::Constant(o.radius)};
    case Obstacle::Kind::mesh: break;
  }
  Bounds b{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
  for (const Vec3& v : o.vertices) {
    const Vec3 w = F.apply(v);
    b.lo = b.lo.cwiseMin(w);
    b.hi = b.hi.cwiseMax(w);
  }
  return b;
}

}  // namespace

SceneGeometry::SceneGeometry(Scene scene) : scene_(std::move(scene)), impl_(std::make_unique<Impl>()) {
  Impl& S = *impl_;
  for (const Obstacle& o : scene_.obstacles) {
    Geometry g = obstacle_geometry(o);
    // (The CollisionObject constructor computes g's local bounding volumes: here, once, before
    // anyone shares the geometry.)
    auto obj = std::make_unique<fcl::CollisionObjectd>(g, to_fcl(Frame::from_pose(o.pose)));
    obj->computeAABB();
    S.mesh.push_back(o.kind == Obstacle::Kind::mesh && !o.convex
                         ? static_cast<const fcl::BVHModel<fcl::OBBRSSd>*>(g.get())
                         : nullptr);
    S.is_box.push_back(o.kind == Obstacle::Kind::box);
    S.box.push_back(o.kind == Obstacle::Kind::box ? oriented_box(obj->getTransform(), o.size) : OrientedBox{});
    S.bounds.resize(S.objects.size() + 1);
    S.bounds.set(S.objects.size(), obstacle_bounds(o));
    S.geometry.push_back(g);
    S.objects.push_back(std::move(obj));
    std::unique_ptr<fcl::CollisionObjectd> exact, bound;
    OrientedBox bound_shape;
    if (o.kind == Obstacle::Kind::mesh && o.convex) {
      exact = std::make_unique<fcl::CollisionObjectd>(mesh_bvh(o), to_fcl(Frame::from_pose(o.pose)));
      exact->computeAABB();
      bound = mesh_bounding_box(o);
      bound_shape = oriented_box(bound->getTransform(), static_cast<const fcl::Boxd&>(*bound->collisionGeometry()).side);
    }
    S.distance_bvh.push_back(std::move(exact));
    S.bound_box.push_back(std::move(bound));
    S.bound_box_shape.push_back(bound_shape);
  }
  Bounds all{Vec3::Constant(1e300), Vec3::Constant(-1e300)};  // (no obstacle: overlaps nothing)
  for (const Obstacle& o : scene_.obstacles) {
    const Bounds b = obstacle_bounds(o);
    all.lo = all.lo.cwiseMin(b.lo);
    all.hi = all.hi.cwiseMax(b.hi);
  }
  S.all.resize(1);
  S.all.set(0, all);
}

SceneGeometry::~SceneGeometry() = default;

std::shared_ptr<const SceneGeometry> make_scene_geometry(Scene scene) {
  return std::make_shared<const SceneGeometry>(std::move(scene));
}

}  // namespace manikin
