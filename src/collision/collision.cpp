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
  std::vector<Geometry> link_geometry;
  std::vector<Frame> link_offset;   // pose of the FCL shape in its link's frame
  std::vector<std::pair<int, int>> self_pairs;
};

struct CollisionData::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> links;
};

namespace {

fcl::Transform3d to_fcl(const Frame& f) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = f.R;
  T.translation() = f.p;
  return T;
}

Geometry scene_geometry(const Obstacle& o) {
  switch (o.kind) {
    case Obstacle::Kind::box: return std::make_shared<fcl::Boxd>(o.size);
    case Obstacle::Kind::sphere: return std::make_shared<fcl::Sphered>(o.radius);
    case Obstacle::Kind::mesh: {
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tris;
      tris.reserve(o.triangles.size());
      for (const auto& t : o.triangles) tris.emplace_back(t[0], t[1], t[2]);
      bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(o.vertices.size()));
      bvh->addSubModel(o.vertices, tris);
      bvh->endModel();
      return bvh;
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
  fcl::DistanceResultd result;
  const double d = fcl::distance(&a, &b, request, result);
  if (d <= 1e-12) return 0.0;
  return d;
}

// A lower bound on the robot's clearance at the frames of data.kin: exact distances where
// bounding boxes overlap, bounding-box gaps elsewhere; 0 on contact. With `exact`, the true
// smallest distance.
double frames_clearance(const CollisionModel& model, CollisionData& data, bool exact) {
  place_links(model, data);
  ++data.posture_checks;
  const auto& M = model.impl();
  const auto& links = data.impl().links;
  double best = std::numeric_limits<double>::infinity();
  auto visit = [&](const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
    const double gap = aabb_gap(a.getAABB(), b.getAABB());
    if (gap >= best) return;
    if (gap > 0.0 && !exact) {
      best = gap;
      return;
    }
    best = std::min(best, pair_distance(a, b));
  };
  for (const auto& link : links)
    for (const auto& obj : M.scene_objects) {
      visit(*link, *obj);
      if (best <= 0.0) return 0.0;
    }
  if (model.options().self_collision)
    for (const auto& [a, b] : M.self_pairs) {
      visit(*links[a], *links[b]);
      if (best <= 0.0) return 0.0;
    }
  return best;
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
}

CollisionModel::~CollisionModel() = default;

CollisionData::CollisionData(const CollisionModel& model)
    : kin(model.kinematics()), impl_(std::make_unique<Impl>()) {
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
double sweep_bound(const CollisionModel& model, const VecX& q0, const VecX& q1) {
  return (q1 - q0).cwiseAbs().dot(model.sweep_radius());
}
}  // namespace

int motion_intervals(const CollisionModel& model, const VecX& q0, const VecX& q1) {
  const double total = sweep_bound(model, q0, q1);
  return std::max(1, static_cast<int>(std::ceil(total / model.options().resolution)));
}

// Conservative advancement: at each checked posture the clearance c (a lower bound) says no
// contact can happen while no point moves more than c, so the next check is max(c, resolution)
// further on. Between two checks no point moves more than the resolution or the last
// clearance, whichever is larger; far from obstacles one check covers the whole step.
bool motion_is_free(const CollisionModel& model, CollisionData& data, const VecX& q0,
                    const VecX& q1) {
  constexpr double kSafety = 0.9;  // margin on the clearance for the distance solver's tolerance
  const double total = sweep_bound(model, q0, q1);
  const KinematicModel& km = model.kinematics();
  if (total <= 0.0) return !in_collision(model, data, q1);
  const double res = model.options().resolution;
  double s = 0.0;
  // Scratch posture without allocating in the common case (q sizes are small).
  thread_local VecX q;
  q.resize(q0.size());
  for (;;) {
    q = q0 + s * (q1 - q0);
    forward_kinematics(km, data.kin, q);
    const double c = frames_clearance(model, data, false);
    if (c <= 0.0) {
      // The bound says contact; confirm with the exact test (bounds of overlapping boxes are
      // exact distances, so this only differs by the solver's tolerance).
      if (frames_collide(model, data)) return false;
    }
    if (s >= 1.0) return true;
    const double remaining = (1.0 - s) * total;
    const double advance = std::max(kSafety * c, res);
    if (kSafety * c >= remaining) return true;
    s = std::min(1.0, s + advance / total);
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
