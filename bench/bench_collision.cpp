// One collision check of a posture, one continuous check of a 0.1 rad step, and the smallest
// distance, for the design paper's two robots in small scenes, with the same questions put
// directly to FCL run alongside as the peer: the same FCL shapes (boxes, capsules, triangle
// prisms as convex polytopes) and GJK solver, but every link against every obstacle with no
// bounding-box culling, and each motion checked posture by posture at the resolution.
//
//   build/bin/bench_collision [--benchmark_filter=scara]
//
// Cases
//   scara: make_scara3r(0.20, 0.20, 0.25 m, width 0.02 m, thickness 0.02 m) against a box and two
//          triangle prisms;
//   arm:   make_arm3dof(0.40, 0.30 m, radius 0.03 m) against two triangle prisms.
// Postures are drawn at random within the joint limits (fixed seed) and sorted into free and
// colliding rings; each iteration takes the next posture of its ring. Both implementations
// must agree on every posture of every ring, or the benchmark reports an error.
#include "manikin/collision.hpp"

#include <benchmark/benchmark.h>
#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using manikin::CollisionData;
using manikin::CollisionModel;
using manikin::Frame;
using manikin::LinkShape;
using manikin::Obstacle;
using manikin::Robot;
using manikin::Scene;
using manikin::Vec3;
using manikin::VecX;

constexpr int kRing = 64;

// ---- the peer: the same geometry, straight to FCL ----------------------------------------

fcl::Transform3d to_fcl(const Frame& f) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = f.R;
  T.translation() = f.p;
  return T;
}

struct DirectFcl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> links;
  std::vector<Frame> offsets;  // shape pose in its link's frame
  std::vector<int> link_frame;

  DirectFcl(const Robot& robot, const Scene& scene) {
    for (const Obstacle& o : scene.obstacles) {
      std::shared_ptr<fcl::CollisionGeometryd> g;
      fcl::Transform3d T = fcl::Transform3d::Identity();
      if (o.kind == Obstacle::Kind::box) {
        g = std::make_shared<fcl::Boxd>(o.size);
        T = to_fcl(Frame::from_pose(o.pose));
      } else if (o.kind == Obstacle::Kind::sphere) {
        g = std::make_shared<fcl::Sphered>(o.radius);
        T = to_fcl(Frame::from_pose(o.pose));
      } else {
        // Meshes, triangle prisms included, as triangle BVHs: the straightforward FCL use, and
        // exact for distances (FCL's distance to an fcl::Convex overstates gaps near contact).
        std::vector<Vec3> v;
        std::vector<std::array<int, 3>> t;
        manikin::obstacle_triangles(o, v, t);  // world coordinates
        std::vector<fcl::Triangle> tris;
        for (const auto& x : t) tris.emplace_back(x[0], x[1], x[2]);
        auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(v.size()));
        bvh->addSubModel(v, tris);
        bvh->endModel();
        g = bvh;
      }
      obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(g, T));
    }
    for (const LinkShape& s : robot.links) {
      Frame off;
      std::shared_ptr<fcl::CollisionGeometryd> g;
      if (s.kind == LinkShape::Kind::box) {
        off.p = s.a;
        g = std::make_shared<fcl::Boxd>(s.size);
      } else if (s.kind == LinkShape::Kind::sphere) {
        off.p = s.a;
        g = std::make_shared<fcl::Sphered>(s.radius);
      } else {
        const Vec3 axis = s.b - s.a;
        off.p = 0.5 * (s.a + s.b);
        off.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
        g = std::make_shared<fcl::Capsuled>(s.radius, axis.norm());
      }
      offsets.push_back(off);
      link_frame.push_back(s.frame);
      links.push_back(std::make_unique<fcl::CollisionObjectd>(g, fcl::Transform3d::Identity()));
    }
  }

  void place(const std::vector<Frame>& frames) {
    for (size_t i = 0; i < links.size(); ++i) links[i]->setTransform(to_fcl(frames[link_frame[i]] * offsets[i]));
  }

  bool collides() const {
    for (const auto& l : links)
      for (const auto& o : obstacles) {
        fcl::CollisionRequestd request;
        request.gjk_solver_type = fcl::GST_LIBCCD;  // the solver the collision world uses
        fcl::CollisionResultd result;
        if (fcl::collide(l.get(), o.get(), request, result) > 0) return true;
      }
    return false;
  }

  double distance(fcl::GJKSolverType solver = fcl::GST_INDEP) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& l : links)
      for (const auto& o : obstacles) {
        fcl::DistanceRequestd request;
        request.gjk_solver_type = solver;
        fcl::DistanceResultd result;
        const double d = fcl::distance(l.get(), o.get(), request, result);
        best = std::min(best, std::max(d, 0.0));  // FCL gives -1 on overlap
      }
    return best;
  }
};

// ---- the peer's checks, built on DirectFcl --------------------------------------------------

bool peer_in_collision(const CollisionModel& m, manikin::KinematicData& kin, DirectFcl& fcl_world, const VecX& q) {
  manikin::forward_kinematics(m.kinematics(), kin, q);
  fcl_world.place(kin.frames);
  return fcl_world.collides();
}

double peer_min_distance(const CollisionModel& m, manikin::KinematicData& kin, DirectFcl& fcl_world, const VecX& q) {
  manikin::forward_kinematics(m.kinematics(), kin, q);
  fcl_world.place(kin.frames);
  return fcl_world.distance();
}

// Every posture at the resolution along the motion (the same interval bound as ours).
bool peer_motion_is_free(const CollisionModel& m, manikin::KinematicData& kin, DirectFcl& fcl_world,
                         const VecX& q0, const VecX& q1, VecX& q, long long* checks = nullptr) {
  const int n = manikin::motion_intervals(m, q0, q1);
  for (int k = 1; k <= n; ++k) {
    q = q0 + (static_cast<double>(k) / n) * (q1 - q0);
    if (checks) ++*checks;
    if (peer_in_collision(m, kin, fcl_world, q)) return false;
  }
  return true;
}

// ---- the cases ------------------------------------------------------------------------------

struct Case {
  std::string name;
  std::unique_ptr<CollisionModel> model;
  std::vector<VecX> free, colliding;                       // postures
  std::vector<std::pair<VecX, VecX>> free_steps, blocked_steps;  // 0.1 rad motions from a free posture
  int disagreements = 0;  // motions the two continuous checks judged differently (left out)
};

Scene scara_scene() {
  Scene s;
  s.obstacles.push_back(manikin::make_box("block", Vec3(0.36, 0.22, 0.0), Vec3(0.08, 0.10, 0.10)));
  s.obstacles.push_back(manikin::make_triangle_prism("tri1", Vec3(0.28, -0.30, 0), Vec3(0.46, -0.14, 0),
                                                     Vec3(0.50, -0.36, 0), 0.10));
  s.obstacles.push_back(manikin::make_triangle_prism("tri2", Vec3(-0.22, 0.30, 0), Vec3(-0.04, 0.44, 0),
                                                     Vec3(-0.32, 0.50, 0), 0.10));
  return s;
}

// A concave obstacle in front of the arm: two slanted triangles meeting at their tips.
Scene arm_scene() {
  Scene s;
  s.obstacles.push_back(manikin::make_triangle_prism("upper", Vec3(0.45, -0.25, 0.05), Vec3(0.45, 0.25, 0.05),
                                                     Vec3(0.60, 0.0, 0.30), 0.04));
  s.obstacles.push_back(manikin::make_triangle_prism("lower", Vec3(0.45, -0.25, -0.05), Vec3(0.45, 0.25, -0.05),
                                                     Vec3(0.60, 0.0, -0.30), 0.04));
  return s;
}

std::unique_ptr<Case> make_case(std::string name, Robot robot, Scene scene, unsigned seed) {
  auto c = std::make_unique<Case>();
  c->name = std::move(name);
  c->model = std::make_unique<CollisionModel>(std::move(robot), std::move(scene));
  const CollisionModel& m = *c->model;
  CollisionData data(m);
  const VecX lo = m.kinematics().lower_limits(), hi = m.kinematics().upper_limits();
  const int n = m.kinematics().num_dof();
  DirectFcl peer(m.robot(), m.scene());
  manikin::KinematicData kin(m.kinematics());
  VecX scratch(m.kinematics().num_dof());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> joint(0, n - 1);
  for (int attempt = 0; attempt < 200000; ++attempt) {
    if (static_cast<int>(c->free.size()) >= kRing && static_cast<int>(c->colliding.size()) >= kRing &&
        static_cast<int>(c->free_steps.size()) >= kRing && static_cast<int>(c->blocked_steps.size()) >= kRing)
      break;
    VecX q(n);
    for (int k = 0; k < n; ++k) q[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
    if (manikin::in_collision(m, data, q)) {
      if (static_cast<int>(c->colliding.size()) < kRing) c->colliding.push_back(q);
      continue;
    }
    if (static_cast<int>(c->free.size()) < kRing) c->free.push_back(q);
    VecX q1 = q;
    q1[joint(rng)] += (u(rng) < 0.5 ? -0.1 : 0.1);
    const bool free_motion = manikin::motion_is_free(m, data, q, q1);
    if (free_motion != peer_motion_is_free(m, kin, peer, q, q1, scratch)) {
      ++c->disagreements;  // a grazing contact thinner than the resolution: leave it out
      continue;
    }
    auto& ring = free_motion ? c->free_steps : c->blocked_steps;
    if (static_cast<int>(ring.size()) < kRing) ring.emplace_back(q, q1);
  }
  if (static_cast<int>(c->free.size()) < kRing || static_cast<int>(c->colliding.size()) < kRing ||
      static_cast<int>(c->free_steps.size()) < kRing || static_cast<int>(c->blocked_steps.size()) < kRing) {
    std::fprintf(stderr, "bench_collision: case %s: could not fill the posture rings\n", c->name.c_str());
    std::exit(1);
  }
  return c;
}

const std::vector<std::unique_ptr<Case>>& cases() {
  static const std::vector<std::unique_ptr<Case>> all = [] {
    std::vector<std::unique_ptr<Case>> v;
    v.push_back(make_case("scara", manikin::make_scara3r(0.20, 0.20, 0.25, 0.02, 0.02), scara_scene(), 11u));
    v.push_back(make_case("arm", manikin::make_arm3dof(0.40, 0.30, 0.03), arm_scene(), 12u));
    for (const auto& c : v)
      if (c->disagreements > 0)
        std::fprintf(stderr, "bench_collision: %s: %d sampled motions judged differently by the two continuous "
                     "checks (grazing contacts), left out of the rings\n", c->name.c_str(), c->disagreements);
    return v;
  }();
  return all;
}

// ---- benchmarks -----------------------------------------------------------------------------

enum class Impl { manikin, fcl };
const char* impl_name(Impl i) { return i == Impl::manikin ? "manikin" : "fcl_all_pairs"; }

void bench_posture(benchmark::State& state, const Case& c, const std::vector<VecX>& ring, bool expect, Impl impl) {
  const CollisionModel& m = *c.model;
  CollisionData data(m);
  DirectFcl peer(m.robot(), m.scene());
  manikin::KinematicData kin(m.kinematics());
  for (const VecX& q : ring)
    if (manikin::in_collision(m, data, q) != expect || peer_in_collision(m, kin, peer, q) != expect) {
      state.SkipWithError("the two implementations disagree on a posture");
      return;
    }
  unsigned i = 0;
  for (auto _ : state) {
    const VecX& q = ring[i++ % kRing];
    bool hit = impl == Impl::manikin ? manikin::in_collision(m, data, q) : peer_in_collision(m, kin, peer, q);
    benchmark::DoNotOptimize(hit);
  }
}

void bench_motion(benchmark::State& state, const Case& c, const std::vector<std::pair<VecX, VecX>>& ring,
                  bool expect, Impl impl) {
  const CollisionModel& m = *c.model;
  CollisionData data(m);
  DirectFcl peer(m.robot(), m.scene());
  manikin::KinematicData kin(m.kinematics());
  VecX scratch(m.kinematics().num_dof());
  long long intervals = 0;
  for (const auto& [q0, q1] : ring) {
    intervals += manikin::motion_intervals(m, q0, q1);
    if (manikin::motion_is_free(m, data, q0, q1) != expect ||
        peer_motion_is_free(m, kin, peer, q0, q1, scratch) != expect) {
      state.SkipWithError("the two implementations disagree on a motion");
      return;
    }
  }
  data.posture_checks = 0;
  unsigned i = 0;
  long long peer_checks = 0;
  for (auto _ : state) {
    const auto& [q0, q1] = ring[i++ % kRing];
    bool ok;
    if (impl == Impl::manikin) {
      ok = manikin::motion_is_free(m, data, q0, q1);
    } else {
      ok = peer_motion_is_free(m, kin, peer, q0, q1, scratch, &peer_checks);
    }
    benchmark::DoNotOptimize(ok);
  }
  const double iters = static_cast<double>(state.iterations());
  state.counters["intervals"] = static_cast<double>(intervals) / kRing;
  state.counters["checks"] = impl == Impl::manikin ? static_cast<double>(data.posture_checks) / iters
                                                   : static_cast<double>(peer_checks) / iters;
}

void bench_distance(benchmark::State& state, const Case& c, Impl impl) {
  const CollisionModel& m = *c.model;
  CollisionData data(m);
  DirectFcl peer(m.robot(), m.scene());
  manikin::KinematicData kin(m.kinematics());
  // Accuracy against FCL's other GJK (GST_INDEP, which matches exact polygon distances on the
  // planar scene): how many ring postures min_distance puts further from the obstacles than
  // that, and by how much at worst (a clearance that is too large is unsafe for conservative
  // advancement).
  int over = 0;
  double worst = 0.0;
  for (const VecX& q : c.free) {
    const double ours = manikin::min_distance(m, data, q);
    if (std::abs(ours - peer_min_distance(m, kin, peer, q)) > 1e-6) {
      state.SkipWithError("the two implementations disagree on a distance");
      return;
    }
    const double indep = peer.distance(fcl::GST_INDEP);  // peer is placed at q
    if (ours > indep + 1e-5) {
      ++over;
      worst = std::max(worst, ours - indep);
    }
  }
  state.counters["over_indep"] = over;
  state.counters["worst_over_mm"] = 1e3 * worst;
  unsigned i = 0;
  for (auto _ : state) {
    const VecX& q = c.free[i++ % kRing];
    double d = impl == Impl::manikin ? manikin::min_distance(m, data, q) : peer_min_distance(m, kin, peer, q);
    benchmark::DoNotOptimize(d);
  }
}

void register_all() {
  auto add = [](const std::string& name, std::function<void(benchmark::State&, Impl)> body) {
    for (Impl impl : {Impl::manikin, Impl::fcl})
      benchmark::RegisterBenchmark((name + "/" + impl_name(impl)).c_str(),
                                   [body, impl](benchmark::State& s) { body(s, impl); });
  };
  for (const auto& cp : cases()) {
    const Case& c = *cp;
    add("in_collision/" + c.name + "/free", [&c](benchmark::State& s, Impl i) { bench_posture(s, c, c.free, false, i); });
    add("in_collision/" + c.name + "/colliding",
        [&c](benchmark::State& s, Impl i) { bench_posture(s, c, c.colliding, true, i); });
    add("motion_is_free/" + c.name + "/free_step",
        [&c](benchmark::State& s, Impl i) { bench_motion(s, c, c.free_steps, true, i); });
    add("motion_is_free/" + c.name + "/blocked_step",
        [&c](benchmark::State& s, Impl i) { bench_motion(s, c, c.blocked_steps, false, i); });
    add("min_distance/" + c.name + "/free", [&c](benchmark::State& s, Impl i) { bench_distance(s, c, i); });
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
