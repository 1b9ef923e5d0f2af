// What the collision sources share (src/collision/ only): the layouts behind SceneGeometry,
// CollisionModel and CollisionData, and the exact primitive distances the culling tests use.
#pragma once

#include "manikin/collision.hpp"

#include <fcl/fcl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace manikin {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

// Shapes further apart than this are not handed to FCL's narrow phase: the culling tests
// (exact capsule distances, exact bounding boxes) skip a pair only when it is at least this far
// from contact, far beyond the GJK solvers' tolerance (1e-6), so FCL would have answered "no
// contact" for it as well.
constexpr double kCullMargin = 1e-4;

inline fcl::Transform3d to_fcl(const Frame& f) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = f.R;
  T.translation() = f.p;
  return T;
}

// An axis-aligned box [lo, hi] in the world.
struct Bounds {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};

// Axis-aligned boxes stored by coordinate (lo x, y, z, hi x, y, z: one array each), so that one
// box is tested against all of them in a loop without branches, which the compiler vectorises:
// most of these tests fail, and a branch per test costs more than the test.
struct BoundsArray {
  std::array<std::vector<double>, 6> c;
  void resize(size_t n) {
    for (auto& v : c) v.resize(n);
  }
  void set(size_t i, const Bounds& b) {
    for (int k = 0; k < 3; ++k) {
      c[k][i] = b.lo[k];
      c[3 + k][i] = b.hi[k];
    }
  }
  // The largest gap between boxes i and j along an axis: positive when they do not overlap.
  // (For finite numbers, x - y > 0 exactly when x > y.) Written with max and no branch.
  double separation(size_t i, size_t j) const {
    const double gx = std::max(c[0][i] - c[3][j], c[0][j] - c[3][i]);
    const double gy = std::max(c[1][i] - c[4][j], c[1][j] - c[4][i]);
    const double gz = std::max(c[2][i] - c[5][j], c[2][j] - c[5][i]);
    return std::max(gx, std::max(gy, gz));
  }
};

// sep[o] = the separation of box i of `a` and box o of `b` (see BoundsArray::separation), for
// every o.
inline void separations(const BoundsArray& a, size_t i, const BoundsArray& b, double* sep) {
  const double lx = a.c[0][i], ly = a.c[1][i], lz = a.c[2][i], hx = a.c[3][i], hy = a.c[4][i], hz = a.c[5][i];
  const double *blx = b.c[0].data(), *bly = b.c[1].data(), *blz = b.c[2].data();
  const double *bhx = b.c[3].data(), *bhy = b.c[4].data(), *bhz = b.c[5].data();
  const size_t n = b.c[0].size();
  for (size_t o = 0; o < n; ++o) {
    const double gx = std::max(lx - bhx[o], blx[o] - hx);
    const double gy = std::max(ly - bhy[o], bly[o] - hy);
    const double gz = std::max(lz - bhz[o], blz[o] - hz);
    sep[o] = std::max(gx, std::max(gy, gz));
  }
}

// fcl::AABB::overlap, inline (FCL's is compiled into the library, a call per test).
inline bool aabb_overlap(const fcl::AABBd& a, const fcl::AABBd& b) {
  if (a.min_[0] > b.max_[0]) return false;
  if (a.min_[1] > b.max_[1]) return false;
  if (a.min_[2] > b.max_[2]) return false;
  if (a.max_[0] < b.min_[0]) return false;
  if (a.max_[1] < b.min_[1]) return false;
  if (a.max_[2] < b.min_[2]) return false;
  return true;
}

// The gap between two axis-aligned boxes (0 when they overlap): a lower bound on the distance
// of anything inside them.
inline double aabb_gap(const fcl::AABBd& a, const fcl::AABBd& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max({a.min_[i] - b.max_[i], b.min_[i] - a.max_[i], 0.0});
    s += g * g;
  }
  return std::sqrt(s);
}

// The world box fcl::CollisionObject::computeAABB gives geometry g at pose t (FCL 0.7: the
// local box moved when t does not rotate, else a cube around the bounding sphere). The motion
// check's clearances are gaps between these boxes, so they must be FCL's bit for bit.
inline fcl::AABBd fcl_object_aabb(const fcl::CollisionGeometryd& g, const fcl::Transform3d& t) {
  fcl::AABBd aabb;
  if (t.linear().isIdentity()) {
    aabb = fcl::translate(g.aabb_local, t.translation());
  } else {
    const fcl::Vector3d center = t * g.aabb_center;
    const fcl::Vector3d delta = fcl::Vector3d::Constant(g.aabb_radius);
    aabb.min_ = center - delta;
    aabb.max_ = center + delta;
  }
  return aabb;
}

// A box in the world for the exact tests: x_box = Rt (x - c) in its own frame, where it is
// [-half, half].
struct OrientedBox {
  Mat3 Rt = Mat3::Identity();
  Vec3 c = Vec3::Zero();
  Vec3 half = Vec3::Zero();
};

inline OrientedBox oriented_box(const fcl::Transform3d& t, const Vec3& side) {
  return OrientedBox{t.linear().transpose(), t.translation(), 0.5 * side};
}

// The exact world bounding box of a box.
inline Bounds box_bounds(const Mat3& R, const Vec3& center, const Vec3& half) {
  const Vec3 e = R.cwiseAbs() * half;
  return Bounds{center - e, center + e};
}

// Distance between the segments p1-q1 and p2-q2 (closest points by clamped minimisation,
// Ericson, Real-Time Collision Detection, 5.1.9).
inline double segment_distance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double tiny = 1e-24;
  double s = 0.0, t = 0.0;
  if (a <= tiny && e <= tiny) return r.norm();
  if (a <= tiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p1 + s * d1 - (p2 + t * d2)).norm();
}

// Squared distance from the segment a-b (world) to a box. In the box's frame the squared
// distance of the point a + t (b - a) to [-h, h] is a sum over the axes of (|x_k(t)| - h_k)^2
// where |x_k| > h_k: a convex function of t, quadratic between the (at most six) values of t
// where a coordinate crosses a face plane. Its minimum is the least of the minima of those
// quadratics, each on its interval: exact, up to rounding.
inline double segment_box_distance_sq(const Vec3& wa, const Vec3& wb, const OrientedBox& box) {
  const Vec3 a = box.Rt * (wa - box.c);
  const Vec3 d = box.Rt * (wb - box.c) - a;
  const Vec3& h = box.half;
  auto excess_sq = [&](double t) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double x = a[k] + t * d[k];
      const double e = x > h[k] ? x - h[k] : (x < -h[k] ? -h[k] - x : 0.0);
      s += e * e;
    }
    return s;
  };
  double ts[8];
  int n = 0;
  ts[n++] = 0.0;
  ts[n++] = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) continue;
    for (const double face : {-h[k], h[k]}) {
      const double t = (face - a[k]) / d[k];
      if (t > 0.0 && t < 1.0) ts[n++] = t;
    }
  }
  for (int j = 1; j < n; ++j)  // insertion sort: at most eight values
    for (int m = j; m > 0 && ts[m] < ts[m - 1]; --m) std::swap(ts[m], ts[m - 1]);
  double best = excess_sq(0.0);
  for (int j = 0; j + 1 < n; ++j) {
    const double t0 = ts[j], t1 = ts[j + 1];
    if (!(t1 > t0)) continue;
    // The quadratic on (t0, t1): the axes outside their slab at the interval's middle.
    const double tm = 0.5 * (t0 + t1);
    double num = 0.0, den = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double x = a[k] + tm * d[k];
      if (x > h[k]) {
        num += d[k] * (a[k] - h[k]);
        den += d[k] * d[k];
      } else if (x < -h[k]) {
        num += d[k] * (a[k] + h[k]);
        den += d[k] * d[k];
      }
    }
    const double t = den > 0.0 ? std::clamp(-num / den, t0, t1) : t0;
    best = std::min({best, excess_sq(t), excess_sq(t1)});
  }
  return best;
}

struct SceneGeometry::Impl {
  std::vector<Geometry> geometry;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;  // static, AABBs computed
  // For distance queries: the same objects, except that convex meshes are triangle BVHs here.
  // FCL 0.7's GJK distance to an fcl::Convex can overstate the gap near contact (by
  // millimetres; tests/test_collision.cpp checks planar distances exactly), which conservative
  // advancement cannot tolerate; its yes/no collision test on fcl::Convex is exact and cheap.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> distance_bvh;  // null: use objects
  // The motion check's cheap lower bound for those: the distance to the mesh's oriented
  // bounding box (one GJK on two boxes instead of one per triangle); the exact BVH distance
  // serves min_distance.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> bound_box;
  const fcl::CollisionObjectd& distance_object(size_t i) const {
    return distance_bvh[i] ? *distance_bvh[i] : *objects[i];
  }
  // The triangle BVH of each non-convex mesh obstacle (null for the others), for the
  // collision and clearance shortcuts.
  std::vector<const fcl::BVHModel<fcl::OBBRSSd>*> mesh;
  // The exact world bounding box of each obstacle (FCL's, objects[i]->getAABB(), is loose for
  // a turned box), for culling collision tests; and the box around them all (a link outside it
  // needs no look at the obstacles one by one).
  BoundsArray bounds;
  BoundsArray all;  // one box
  // Box obstacles (is_box), and the bounding boxes of convex meshes (bound_box non-null), as
  // oriented boxes for the exact capsule tests.
  std::vector<char> is_box;
  std::vector<OrientedBox> box, bound_box_shape;
};

struct CollisionModel::Impl {
  // The links' FCL shapes, their local bounding volumes computed once here: nothing writes to
  // them after the constructor (a CollisionData places them by transforms of its own).
  std::vector<Geometry> link_geometry;
  std::vector<Frame> link_offset;  // pose of the FCL shape in its link's frame
  // Capsules and spheres: the segment (in the FCL shape's frame) that, swept by the radius,
  // is the shape (a sphere's is a point). Boxes: rounded = false.
  std::vector<char> rounded;
  std::vector<Vec3> seg_a, seg_b;
  std::vector<double> seg_radius;
  std::vector<Vec3> box_half;  // box links: half sizes
  std::vector<std::pair<int, int>> self_pairs;  // (a, b), a < b
  std::vector<char> self_pair;  // self_pair[a * links + b]: (a, b) or (b, a) is a self pair
  // dof_links[k * link_words + w]: bit b of word w set when dof k moves link 64 w + b (the
  // link's frame is distal to dof k's frame).
  std::vector<std::uint64_t> dof_links;
  int link_words = 0;
  // link_sweep(i, k): bound on how far any point of link i moves per unit motion of dof k.
  MatX link_sweep;
  std::uint64_t id = 0;  // unique per model: what a CollisionData's postures belong to
};

struct CollisionData::Impl {
  // One link placed at the frames of `kin`: the world pose of its FCL shape, the box FCL's
  // CollisionObject would give it (clearance gaps are measured between these), and for
  // capsules and spheres the world segment.
  struct Placed {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    fcl::AABBd aabb;
    Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  };
  std::vector<Placed> links;
  // Their exact bounding boxes grown by kCullMargin: collision tests are culled by these.
  BoundsArray bounds;
  // The link frame each link was placed at (with the model placed_model): a link whose frame
  // is bitwise the same is not placed again.
  std::vector<Frame> placed_frame;
  std::uint64_t placed_model = 0;  // 0: nothing placed
  // Per-link (then per self pair) clearance lower bounds of the last clearance evaluation.
  VecX clearance;
  // The clearances at one posture, kept so that the several candidate motions that start
  // from the same posture (one SOO iteration) evaluate it once.
  VecX cached_q;
  VecX cached_clearance;
  bool cache_valid = false;
  // The last posture this workspace found collision-free (with the model `ref_model`). A later
  // posture check only tests the links that moved relative to it (see frames_collide).
  VecX ref_q;
  std::uint64_t ref_model = 0;  // 0: none
  std::vector<char> moved;         // per link: moved relative to the reference (scratch)
  std::vector<char> motion_moved;  // per link: moved by the motion being checked (scratch)
  std::vector<std::uint64_t> moved_words;  // scratch for those (see CollisionModel::Impl::dof_links)
  std::vector<double> sep;         // per obstacle: bounding-box separation (scratch)
  std::vector<double> link_sep;    // per link: the same (scratch)
  struct Candidate {  // an obstacle whose clearance needs a distance query (scratch)
    double bound;
    int obstacle;
  };
  std::vector<Candidate> candidates;
  VecX sweep, q;  // scratch
};

}  // namespace manikin
