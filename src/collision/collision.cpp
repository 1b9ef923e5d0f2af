#include "manikin/collision.hpp"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace manikin {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

struct CollisionModel::Impl {
  std::vector<Geometry> scene_geometry;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> scene_objects;  // static, AABBs computed
  // For distance queries: the same objects, except that convex meshes are triangle BVHs here.
  // FCL 0.7's GJK distance to an fcl::Convex can overstate the gap near contact (by
  // millimetres; tests/test_collision.cpp checks planar distances exactly), which conservative
  // advancement cannot tolerate; its yes/no collision test on fcl::Convex is exact and cheap.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> distance_bvh;  // null: use scene_objects
  // The motion check's cheap lower bound for those: the distance to the mesh's oriented
  // bounding box (one GJK on two boxes instead of one per triangle); the exact BVH distance
  // serves min_distance.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> bound_box;
  const fcl::CollisionObjectd& distance_object(size_t i) const {
    return distance_bvh[i] ? *distance_bvh[i] : *scene_objects[i];
  }
  std::vector<Geometry> link_geometry;
  std::vector<Frame> link_offset;   // pose of the FCL shape in its link's frame
  std::vector<std::pair<int, int>> self_pairs;
  // link_sweep(i, k): bound on how far any point of link i moves per unit motion of dof k.
  MatX link_sweep;
};

struct CollisionData::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> links;
  // Per-link (then per self pair) clearance lower bounds of the last clearance evaluation.
  VecX clearance;
  // The clearances at one posture, kept so that the several candidate motions that start
  // from the same posture (one SOO iteration) evaluate it once.
  VecX cached_q;
  VecX cached_clearance;
  bool cache_valid = false;
  VecX sweep, q;  // scratch
};

namespace {

fcl::Transform3d to_fcl(const Frame& f) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = f.R;
  T.translation() = f.p;
  return T;
}

Geometry mesh_bvh(const Obstacle& o) {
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

Geometry scene_geometry(const Obstacle& o) {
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

// FCL shape for a link and its pose in the link's frame.
std::pair<Geometry, Frame> link_geometry(const LinkShape& s) {
  Frame offset;
  switch (s.kind) {
    case LinkShape::Kind::box:
      offset.p = s.a;
      return {std::make_shared<fcl::Boxd>(s.size), offset};
    case LinkShape::Kind::sphere:
      offset.p = s.a;
      return {std::make_shared<fcl::Sphered>(s.radius), offset};
    case LinkShape::Kind::capsule: {
      const Vec3 axis = s.b - s.a;
      const double len = axis.norm();
      offset.p = 0.5 * (s.a + s.b);
      if (len < 1e-12) return {std::make_shared<fcl::Sphered>(s.radius), offset};
      offset.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis / len).toRotationMatrix();
      return {std::make_shared<fcl::Capsuled>(s.radius, len), offset};  // FCL takes the cylinder length
    }
  }
  return {nullptr, offset};
}

double aabb_gap(const fcl::AABBd& a, const fcl::AABBd& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max({a.min_[i] - b.max_[i], b.min_[i] - a.max_[i], 0.0});
    s += g * g;
  }
  return std::sqrt(s);
}

// Places every link object at the frames of data.kin.
void place_links(const CollisionModel& model, CollisionData& data) {
  const auto& M = model.impl();
  auto& links = data.impl().links;
  const auto& shapes = model.robot().links;
  for (size_t i = 0; i < links.size(); ++i) {
    const Frame F = data.kin.frames[shapes[i].frame] * M.link_offset[i];
    links[i]->setTransform(to_fcl(F));
    links[i]->computeAABB();
  }
}

bool pair_collides(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  if (!a.getAABB().overlap(b.getAABB())) return false;
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;  // exact here, and faster than GST_INDEP
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

bool frames_collide(const CollisionModel& model, CollisionData& data) {
  place_links(model, data);
  ++data.posture_checks;
  const auto& M = model.impl();
  const auto& links = data.impl().links;
  for (const auto& link : links)
    for (const auto& obj : M.scene_objects)
      if (pair_collides(*link, *obj)) return true;
  if (model.options().self_collision)
    for (const auto& [a, b] : M.self_pairs)
      if (pair_collides(*links[a], *links[b])) return true;
  return false;
}

// Exact distance of two objects; 0 when they touch.
double pair_distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::DistanceRequestd request;
  // FCL's own GJK for distances: libccd's overstates the distance between a box and a convex
  // polytope (by up to centimetres; bench_collision counts it), and conservative advancement
  // needs a distance that is never too large. libccd stays for the yes/no collision test,
  // where it is exact and about 4x faster.
  request.gjk_solver_type = fcl::GST_INDEP;
  fcl::DistanceResultd result;
  const double d = fcl::distance(&a, &b, request, result);
  if (d <= 1e-12) return 0.0;
  return d;
}

// Lower bounds on each link's clearance (and each self pair's) at the frames of data.kin, into
// data.impl().clearance: exact FCL distances where bounding boxes overlap, bounding-box gaps
// elsewhere (a gap never exceeds the true distance). With `exact`, true distances throughout.
// Returns the smallest; 0 means contact.
double frames_clearance(const CollisionModel& model, CollisionData& data, bool exact) {
  place_links(model, data);
  ++data.posture_checks;
  const auto& M = model.impl();
  auto& D = data.impl();
  const auto& links = D.links;
  const int nl = static_cast<int>(links.size());
  const bool self = model.options().self_collision;
  D.clearance.resize(nl + (self ? static_cast<int>(M.self_pairs.size()) : 0));
  auto visit = [&](const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, double& best) {
    const double gap = aabb_gap(a.getAABB(), b.getAABB());
    if (gap >= best) return;
    if (gap > 0.0 && !exact) {
      best = gap;
      return;
    }
    best = std::min(best, pair_distance(a, b));
  };
  double smallest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < nl; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t o = 0; o < M.scene_objects.size(); ++o) {
      if (!exact && M.bound_box[o]) {
        // A lower bound from the prism's bounding volumes.
        const double gap = aabb_gap(links[i]->getAABB(), M.bound_box[o]->getAABB());
        if (gap >= best) continue;
        if (gap > 0.0) {  // disjoint bounding boxes: their gap is bound enough
          best = gap;
          continue;
        }
        // Overlapping bounding boxes: the distance to the prism's oriented box, one GJK on two
        // boxes. Measured cheaper overall than refining it with the triangle BVH near contact
        // (the motion check then walks the grid with plain collision tests).
        best = std::min(best, pair_distance(*links[i], *M.bound_box[o]));
        continue;
      }
      visit(*links[i], M.distance_object(o), best);
      if (best <= 0.0) break;
    }
    D.clearance[i] = best;
    smallest = std::min(smallest, best);
  }
  if (self)
    for (size_t p = 0; p < M.self_pairs.size(); ++p) {
      double best = std::numeric_limits<double>::infinity();
      visit(*links[M.self_pairs[p].first], *links[M.self_pairs[p].second], best);
      D.clearance[nl + static_cast<long>(p)] = best;
      smallest = std::min(smallest, best);
    }
  return std::max(0.0, smallest);
}

}  // namespace

CollisionModel::CollisionModel(Robot robot, Scene scene, CollisionOptions options)
    : robot_(std::move(robot)), scene_(std::move(scene)), options_(options),
      impl_(std::make_unique<Impl>()) {
  if (!(options_.resolution > 0.0)) throw std::invalid_argument("collision resolution must be positive");
  for (const Obstacle& o : scene_.obstacles) {
    Geometry g = scene_geometry(o);
    auto obj = std::make_unique<fcl::CollisionObjectd>(g, to_fcl(Frame::from_pose(o.pose)));
    obj->computeAABB();
    impl_->scene_geometry.push_back(g);
    impl_->scene_objects.push_back(std::move(obj));
    std::unique_ptr<fcl::CollisionObjectd> exact, bound;
    if (o.kind == Obstacle::Kind::mesh && o.convex) {
      exact = std::make_unique<fcl::CollisionObjectd>(mesh_bvh(o), to_fcl(Frame::from_pose(o.pose)));
      exact->computeAABB();
      bound = mesh_bounding_box(o);
    }
    impl_->distance_bvh.push_back(std::move(exact));
    impl_->bound_box.push_back(std::move(bound));
  }
  for (const LinkShape& s : robot_.links) {
    auto [g, offset] = link_geometry(s);
    impl_->link_geometry.push_back(g);
    impl_->link_offset.push_back(offset);
  }
  const int nl = static_cast<int>(robot_.links.size());
  for (int a = 0; a < nl; ++a)
    for (int b = a + 1; b < nl; ++b) {
      const bool allowed = std::find(robot_.allowed_contacts.begin(), robot_.allowed_contacts.end(),
                                     std::make_pair(a, b)) != robot_.allowed_contacts.end() ||
                           std::find(robot_.allowed_contacts.begin(), robot_.allowed_contacts.end(),
                                     std::make_pair(b, a)) != robot_.allowed_contacts.end();
      if (!allowed) impl_->self_pairs.emplace_back(a, b);
    }

  // Sweep radius of each degree of freedom: the farthest any link point can be from that
  // joint's origin, bounded by the chain of constant offsets (and prismatic travel) down to the
  // link plus the link's own extent.
  const KinematicModel& m = robot_.model;
  sweep_radius_ = VecX::Zero(m.num_dof());
  for (int k = 0; k < m.num_dof(); ++k) {
    const int f = m.frame_of_dof(k);
    if (m.joint(f).type == JointType::prismatic) {
      sweep_radius_[k] = 1.0;
      continue;
    }
    double r = 0.0;
    for (const LinkShape& s : robot_.links) {
      if (!m.is_ancestor(f, s.frame)) continue;
      double chain = 0.0;
      for (int g = s.frame; g != f; g = m.joint(g).antecedent) {
        chain += m.offset_length(g);
        if (m.joint(g).type == JointType::prismatic)
          chain += std::max(std::abs(m.joint(g).lower), std::abs(m.joint(g).upper));
      }
      r = std::max(r, chain + s.extent());
    }
    sweep_radius_[k] = r;
  }
  impl_->link_sweep = MatX::Zero(static_cast<long>(robot_.links.size()), m.num_dof());
  for (size_t i = 0; i < robot_.links.size(); ++i) {
    const LinkShape& s = robot_.links[i];
    for (int k = 0; k < m.num_dof(); ++k) {
      const int f = m.frame_of_dof(k);
      if (!m.is_ancestor(f, s.frame)) continue;
      if (m.joint(f).type == JointType::prismatic) {
        impl_->link_sweep(static_cast<long>(i), k) = 1.0;
        continue;
      }
      double chain = 0.0;
      for (int g = s.frame; g != f; g = m.joint(g).antecedent) {
        chain += m.offset_length(g);
        if (m.joint(g).type == JointType::prismatic)
          chain += std::max(std::abs(m.joint(g).lower), std::abs(m.joint(g).upper));
      }
      impl_->link_sweep(static_cast<long>(i), k) = chain + s.extent();
    }
  }
}

CollisionModel::~CollisionModel() = default;

CollisionData::CollisionData(const CollisionModel& model)
    : kin(model.kinematics()), impl_(std::make_unique<Impl>()) {
  impl_->sweep.resize(static_cast<long>(model.robot().links.size()));
  for (const auto& g : model.impl().link_geometry)
    impl_->links.push_back(std::make_unique<fcl::CollisionObjectd>(g, fcl::Transform3d::Identity()));
}
CollisionData::~CollisionData() = default;
CollisionData::CollisionData(CollisionData&&) noexcept = default;
CollisionData& CollisionData::operator=(CollisionData&&) noexcept = default;

bool in_collision(const CollisionModel& model, CollisionData& data, const VecX& q) {
  forward_kinematics(model.kinematics(), data.kin, q);
  return frames_collide(model, data);
}

double min_distance(const CollisionModel& model, CollisionData& data, const VecX& q) {
  forward_kinematics(model.kinematics(), data.kin, q);
  return frames_clearance(model, data, true);
}

namespace {
// Bound on how far any point of the robot moves along the straight motion q0 -> q1.
double sweep_bound(const CollisionModel& model, const VecX& q0, const VecX& q1) {
  const MatX& L = model.impl().link_sweep;
  if (L.rows() == 0) return 0.0;
  return (L * (q1 - q0).cwiseAbs()).maxCoeff();
}
}  // namespace

int motion_intervals(const CollisionModel& model, const VecX& q0, const VecX& q1) {
  const double total = sweep_bound(model, q0, q1);
  return std::max(1, static_cast<int>(std::ceil(total / model.options().resolution)));
}

// Conservative advancement, link by link: at a checked posture link i has clearance c_i (a
// lower bound), and along the motion no point of link i moves more than D_i per unit of the
// motion's parameter s (D = link sweep bounds times |q1 - q0|). No contact can happen before s
// has advanced by min_i 0.9 c_i / D_i (self pairs: c / (D_a + D_b)): that span is proven free
// and the next check is at its end. Where the clearances prove less than one resolution step,
// the next check is the next point of the resolution grid s = k / n, n = motion_intervals: the
// very postures that path_is_free checks. So every grid posture is either checked or proven
// free, a motion accepted here always passes the dense re-check, and between two checks no
// point moves more than the resolution unless the clearances prove the span free.
bool motion_is_free(const CollisionModel& model, CollisionData& data, const VecX& q0,
                    const VecX& q1) {
  constexpr double kSafety = 0.9;  // margin on the clearance for the distance solver's tolerance
  const auto& M = model.impl();
  auto& D = data.impl();
  const KinematicModel& km = model.kinematics();
  D.sweep.noalias() = M.link_sweep * (q1 - q0).cwiseAbs();
  const int nl = static_cast<int>(D.sweep.size());
  const double fastest = nl ? D.sweep.maxCoeff() : 0.0;
  if (fastest <= 0.0) return !in_collision(model, data, q1);
  const int n = motion_intervals(model, q0, q1);
  const bool self = model.options().self_collision;
  double s = 0.0;
  int k = 0;           // the last grid point at or before s
  bool near = false;   // clearance proved less than a grid step: plain tests from here on
  D.q.resize(q0.size());
  for (;;) {
    if (near) {
      // Close to an obstacle a distance query rarely proves more than the next grid point, and
      // costs several collision tests: walk the grid with the exact test alone.
      ++k;
      D.q = q0 + (static_cast<double>(k) / n) * (q1 - q0);
      forward_kinematics(km, data.kin, D.q);
      if (frames_collide(model, data)) return false;
      if (k >= n) return true;
      continue;
    }
    const VecX* clear = nullptr;
    if (s == 0.0 && D.cache_valid && D.cached_q.size() == q0.size() && D.cached_q == q0) {
      clear = &D.cached_clearance;
    } else {
      D.q = q0 + s * (q1 - q0);
      forward_kinematics(km, data.kin, D.q);
      const double c = frames_clearance(model, data, false);
      // The bound says contact: confirm with the exact test (bounds of overlapping boxes are
      // exact distances, so this only differs by the solver's tolerance).
      if (c <= 0.0 && frames_collide(model, data)) return false;
      if (s == 0.0) {
        D.cached_q = q0;
        D.cached_clearance = D.clearance;
        D.cache_valid = true;
      }
      clear = &D.clearance;
    }
    if (k >= n) return true;
    double safe = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nl; ++i)
      if (D.sweep[i] > 0.0) safe = std::min(safe, kSafety * (*clear)[i] / D.sweep[i]);
    if (self)
      for (size_t p = 0; p < M.self_pairs.size(); ++p) {
        const double v = D.sweep[M.self_pairs[p].first] + D.sweep[M.self_pairs[p].second];
        if (v > 0.0) safe = std::min(safe, kSafety * (*clear)[nl + static_cast<long>(p)] / v);
      }
    if (s + safe >= 1.0) return true;
    if (s + safe > static_cast<double>(k + 1) / n) {
      s += safe;  // proven free up to here; grid points passed on the way need no check
      while (k < n && static_cast<double>(k + 1) / n <= s) ++k;
    } else {
      near = true;  // the next check is the next grid point, bit-identical to path_is_free's
    }
  }
}

bool path_is_free(const CollisionModel& model, CollisionData& data, const std::vector<VecX>& path) {
  if (path.empty()) return true;
  if (in_collision(model, data, path.front())) return false;
  for (size_t i = 1; i < path.size(); ++i) {
    const int n = motion_intervals(model, path[i - 1], path[i]);
    for (int k = 1; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      if (in_collision(model, data, path[i - 1] + s * (path[i] - path[i - 1]))) return false;
    }
  }
  return true;
}

}  // namespace manikin
