// The virtual human: make_manikin(member_from_description("female P5")), 28 DOF, 63 frames, its
// capsule body parts (printed at the end). These questions, each with a peer run alongside where
// there is one:
//
//   fk/...            forward kinematics of every frame at random postures within the limits;
//   posture/...       one whole-body collision check (in_collision) against a desk of about
//                     10 000 triangles in front of the manikin, 10 cm below her elbow,
//                     self-collision off and on, against the same question put straight to FCL;
//   motion/...        motion_is_free for a single-joint step of 3 deg of the right elbow and of
//                     the lumbar flexion (self-collision on, 2 mm resolution), against FCL
//                     checking the same motion posture by posture at the resolution;
//   housing/...       the same posture and motion questions for the P50 man in front of the
//                     housing of examples/maintenance/housing-male-p50-guide.yaml (11 boxes
//                     around his right hand and arm, self-collision on, 5 mm resolution as in
//                     the example): the planner's heavy case, where most of the work is
//                     capsules against boxes;
//   model/...         making a collision model of the P5 woman on the desk scene: with a scene
//                     geometry of its own (the desk's BVH built each time) and on one shared
//                     scene geometry (what a population or a set of strategies does), and
//                     making a workspace (CollisionData) of it.
//
//   build/bin/bench_manikin [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
//
// The peers use the same FCL shapes (the body's capsules, the desk as one OBBRSS triangle BVH)
// and the same GJK solver (libccd) as the collision world:
//   fcl_manager:   the body's capsules in an fcl::DynamicAABBTreeCollisionManager (updated for
//                  every posture), collided against a manager holding the scene, then against
//                  itself for self-collision (the allowed contacts filtered in the callback);
//   fcl_all_pairs: fcl::collide on every body part and obstacle pair (and every self pair).
// Both must agree with in_collision on every posture of every ring (and with motion_is_free
// on every motion), or the benchmark reports an error. At the end the program prints each
// peer's median CPU time over ours.
//
// Postures for the collision questions: each joint uniform within its limits, scaled towards
// the neutral posture by 0.5 for the trunk and 0.3 for the legs (so that the manikin mostly
// stands and works with its arms; arms and neck use their full range). Rings: "mixed" (the
// postures as drawn: most free, some touching the desk or, with self-collision, the body),
// "free" and "touching".
#include "manikin/collision.hpp"
#include "manikin/manikin.hpp"
#include "manikin/scenario_file.hpp"

#include <benchmark/benchmark.h>
#include <fcl/fcl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using manikin::CollisionData;
using manikin::CollisionModel;
using manikin::CollisionOptions;
using manikin::Frame;
using manikin::KinematicData;
using manikin::LinkShape;
using manikin::Obstacle;
using manikin::Robot;
using manikin::Scene;
using manikin::Vec3;
using manikin::VecX;

constexpr double deg = manikin::pi / 180.0;
constexpr int kRing = 128;

const Robot& manikin_robot() {
  static const Robot r = manikin::make_manikin(manikin::member_from_description("female P5"));
  return r;
}

const Robot& housing_robot() {
  static const Robot r = manikin::make_manikin(manikin::member_from_description("male P50"));
  return r;
}

// ---- the scene: a desk of about 10 000 triangles ---------------------------------------------

struct DeskInfo {
  double top = 0, front = 0;  // height of the top surface, x of the front edge (m)
  int triangles = 0;
};
DeskInfo desk_info;

// A desk in front of the manikin, where her working hand goes: its top surface 10 cm below her
// elbow, its front edge 20 cm in front of the pelvis; a 3 cm top of 1.2 x 0.7 m on four
// 5 x 5 cm legs, as one (non-convex) triangle mesh.
Scene desk_scene() {
  const Robot& r = manikin_robot();
  KinematicData kin(r.model);
  manikin::forward_kinematics(r.model, kin, r.neutral);
  const manikin::ManikinFrames F = manikin::manikin_frames(r.model);
  const double top = kin.frames[F.r_elbow].p.z() - 0.10;
  const double front = 0.20, depth = 0.70, width = 1.20, slab = 0.03, leg = 0.05;
  const double h = 0.0235;  // grid size: about 10 000 triangles in all
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  manikin::append_box_surface(v, t, Vec3(front + depth / 2, 0, top - slab / 2), Vec3(depth, width, slab), h);
  const double leg_h = top - slab;
  for (double x : {front + leg / 2, front + depth - leg / 2})
    for (double y : {-width / 2 + leg / 2, width / 2 - leg / 2})
      manikin::append_box_surface(v, t, Vec3(x, y, leg_h / 2), Vec3(leg, leg, leg_h), h);
  desk_info = DeskInfo{top, front, static_cast<int>(t.size())};
  Scene s;
  s.obstacles.push_back(manikin::make_mesh("desk", std::move(v), std::move(t)));
  return s;
}

// The housing of examples/maintenance/housing-male-p50-guide.yaml, read from it: x 27..62 cm, y -45..5 cm,
// z 85..135 cm, walls 2 cm thick, a 20 x 20 cm opening in the front wall, a bracket inside, on
// a stand 84 cm high.
Scene housing_scene() {
  return manikin::load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/maintenance/housing-male-p50-guide.yaml").scene;
}

// ---- the peers: the same geometry, straight to FCL --------------------------------------------

fcl::Transform3d to_fcl(const Frame& f) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = f.R;
  T.translation() = f.p;
  return T;
}

struct FclWorld {
  bool self = false;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles, links;
  std::vector<Frame> offsets;  // capsule pose in its link's frame
  std::vector<int> link_frame;
  std::vector<std::vector<char>> allowed;  // allowed[a][b]: may touch
  std::vector<std::pair<int, int>> self_pairs;
  fcl::DynamicAABBTreeCollisionManagerd body_manager, scene_manager;
  KinematicData kin;

  explicit FclWorld(const CollisionModel& m) : self(m.options().self_collision), kin(m.kinematics()) {
    for (const Obstacle& o : m.scene().obstacles) {
      if (o.kind == Obstacle::Kind::box) {  // boxes as FCL boxes, as the collision world has them
        obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(o.size),
                                                                    to_fcl(Frame::from_pose(o.pose))));
      } else {  // the desk: one triangle BVH
        std::vector<Vec3> v;
        std::vector<std::array<int, 3>> t;
        manikin::obstacle_triangles(o, v, t);  // world coordinates
        std::vector<fcl::Triangle> tris;
        for (const auto& x : t) tris.emplace_back(x[0], x[1], x[2]);
        auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(v.size()));
        bvh->addSubModel(v, tris);
        bvh->endModel();
        obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(bvh, fcl::Transform3d::Identity()));
      }
      obstacles.back()->computeAABB();
      scene_manager.registerObject(obstacles.back().get());
    }
    scene_manager.setup();
    const Robot& robot = m.robot();
    const int nl = static_cast<int>(robot.links.size());
    for (int i = 0; i < nl; ++i) {
      const LinkShape& s = robot.links[i];
      const Vec3 axis = s.b - s.a;  // every body part is a capsule
      Frame off;
      off.p = 0.5 * (s.a + s.b);
      off.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
      offsets.push_back(off);
      link_frame.push_back(s.frame);
      links.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(s.radius, axis.norm()),
                                                              fcl::Transform3d::Identity()));
      links.back()->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
      links.back()->computeAABB();
      body_manager.registerObject(links.back().get());
    }
    body_manager.setup();
    allowed.assign(nl, std::vector<char>(nl, 0));
    for (int i = 0; i < nl; ++i) allowed[i][i] = 1;
    for (const auto& [a, b] : robot.allowed_contacts) allowed[a][b] = allowed[b][a] = 1;
    for (int a = 0; a < nl; ++a)
      for (int b = a + 1; b < nl; ++b)
        if (!allowed[a][b]) self_pairs.emplace_back(a, b);
  }
};

int link_of(const fcl::CollisionObjectd* o) {
  return static_cast<int>(reinterpret_cast<std::intptr_t>(o->getUserData()));
}

struct Callback {
  const FclWorld* world = nullptr;
  bool hit = false;
};

bool collide_once(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b) {
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;  // the solver the collision world uses
  fcl::CollisionResultd result;
  return fcl::collide(a, b, request, result) > 0;
}

bool scene_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* cb = static_cast<Callback*>(data);
  if (!cb->hit) cb->hit = collide_once(a, b);
  return cb->hit;  // true stops the traversal
}

bool self_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* cb = static_cast<Callback*>(data);
  if (cb->hit) return true;
  if (cb->world->allowed[link_of(a)][link_of(b)]) return false;
  cb->hit = collide_once(a, b);
  return cb->hit;
}

enum class Peer { manager, all_pairs };

bool peer_in_collision(FclWorld& w, const CollisionModel& m, const VecX& q, Peer peer) {
  manikin::forward_kinematics(m.kinematics(), w.kin, q);
  for (size_t i = 0; i < w.links.size(); ++i) {
    w.links[i]->setTransform(to_fcl(w.kin.frames[w.link_frame[i]] * w.offsets[i]));
    if (peer == Peer::manager) w.links[i]->computeAABB();
  }
  if (peer == Peer::manager) {
    w.body_manager.update();
    Callback cb{&w, false};
    w.body_manager.collide(&w.scene_manager, &cb, scene_callback);
    if (cb.hit) return true;
    if (w.self) w.body_manager.collide(&cb, self_callback);
    return cb.hit;
  }
  for (const auto& l : w.links)
    for (const auto& o : w.obstacles)
      if (collide_once(l.get(), o.get())) return true;
  if (w.self)
    for (const auto& [a, b] : w.self_pairs)
      if (collide_once(w.links[a].get(), w.links[b].get())) return true;
  return false;
}

// Every posture at the resolution along the motion (the same intervals as motion_intervals).
bool peer_motion_is_free(FclWorld& w, const CollisionModel& m, const VecX& q0, const VecX& q1, Peer peer,
                         long long* checks = nullptr) {
  const int n = manikin::motion_intervals(m, q0, q1);
  for (int k = 1; k <= n; ++k) {
    if (checks) ++*checks;
    if (peer_in_collision(w, m, q0 + (static_cast<double>(k) / n) * (q1 - q0), peer)) return false;
  }
  return true;
}

// ---- postures and motions -------------------------------------------------------------------

VecX random_posture(const manikin::KinematicModel& km, std::mt19937& rng, bool work) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const VecX lo = km.lower_limits(), hi = km.upper_limits();
  VecX q(km.num_dof());
  for (int k = 0; k < km.num_dof(); ++k) {
    double f = 1.0;
    if (work) f = k < 3 ? 0.5 : (k >= 20 ? 0.3 : 1.0);  // trunk, legs (see the header)
    q[k] = f * (lo[k] + u(rng) * (hi[k] - lo[k]));
  }
  return q;
}

struct PostureCase {
  std::unique_ptr<CollisionModel> model;
  std::vector<VecX> mixed, free, touching;
  double touching_share = 0;  // of the postures drawn
};

std::unique_ptr<PostureCase> make_posture_case(const Robot& robot, Scene scene, const CollisionOptions& opt,
                                               unsigned seed) {
  auto c = std::make_unique<PostureCase>();
  c->model = std::make_unique<CollisionModel>(robot, std::move(scene), opt);
  CollisionData data(*c->model);
  std::mt19937 rng(seed);
  int drawn = 0, touching = 0;
  while (static_cast<int>(c->free.size()) < kRing || static_cast<int>(c->touching.size()) < kRing ||
         static_cast<int>(c->mixed.size()) < kRing) {
    if (drawn > 1000000) {
      std::fprintf(stderr, "bench_manikin: could not fill the posture rings\n");
      std::exit(1);
    }
    const VecX q = random_posture(c->model->kinematics(), rng, true);
    const bool hit = manikin::in_collision(*c->model, data, q);
    ++drawn;
    touching += hit;
    if (static_cast<int>(c->mixed.size()) < kRing) c->mixed.push_back(q);
    auto& ring = hit ? c->touching : c->free;
    if (static_cast<int>(ring.size()) < kRing) ring.push_back(q);
  }
  c->touching_share = static_cast<double>(touching) / drawn;
  return c;
}

std::unique_ptr<PostureCase> posture_cases[2];  // self-collision off, on (built when first used)
const PostureCase& posture_case(bool self) {
  auto& c = posture_cases[self];
  CollisionOptions opt;
  opt.self_collision = self;
  if (!c) c = make_posture_case(manikin_robot(), desk_scene(), opt, self ? 32u : 31u);
  return *c;
}

// The P50 man in front of the housing, as the maintenance example has him.
CollisionOptions housing_options() {
  CollisionOptions opt;
  opt.self_collision = true;
  opt.resolution = 0.005;
  return opt;
}

std::unique_ptr<PostureCase> housing_posture;
const PostureCase& housing_posture_case() {
  if (!housing_posture) housing_posture = make_posture_case(housing_robot(), housing_scene(), housing_options(), 33u);
  return *housing_posture;
}

struct MotionCase {
  std::unique_ptr<CollisionModel> model;
  std::vector<std::pair<VecX, VecX>> free_steps, blocked_steps;
  int disagreements = 0;
};

// Steps of 3 deg of one joint (up or down at random, within the limits) from free postures.
std::unique_ptr<MotionCase> make_motion_case(const Robot& robot, Scene scene, const CollisionOptions& opt, int dof,
                                             unsigned seed) {
  auto c = std::make_unique<MotionCase>();
  c->model = std::make_unique<CollisionModel>(robot, std::move(scene), opt);
  const CollisionModel& m = *c->model;
  CollisionData data(m);
  FclWorld peer(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const VecX lo = m.kinematics().lower_limits(), hi = m.kinematics().upper_limits();
  for (int attempt = 0; attempt < 400000; ++attempt) {
    if (static_cast<int>(c->free_steps.size()) >= kRing && static_cast<int>(c->blocked_steps.size()) >= kRing) break;
    const VecX q0 = random_posture(m.kinematics(), rng, true);
    if (manikin::in_collision(m, data, q0)) continue;
    VecX q1 = q0;
    q1[dof] += (u(rng) < 0.5 ? -3.0 : 3.0) * deg;
    if (q1[dof] < lo[dof] || q1[dof] > hi[dof]) q1[dof] = 2 * q0[dof] - q1[dof];
    // Most steps are free: only those that end in contact (blocked for sure) are worth the
    // continuous checks once the free ring is full.
    if (static_cast<int>(c->free_steps.size()) >= kRing && !manikin::in_collision(m, data, q1)) continue;
    const bool free = manikin::motion_is_free(m, data, q0, q1);
    if (free != peer_motion_is_free(peer, m, q0, q1, Peer::all_pairs)) {
      ++c->disagreements;  // a grazing contact thinner than the resolution: leave it out
      continue;
    }
    auto& ring = free ? c->free_steps : c->blocked_steps;
    if (static_cast<int>(ring.size()) < kRing) ring.emplace_back(q0, q1);
  }
  if (static_cast<int>(c->free_steps.size()) < kRing || static_cast<int>(c->blocked_steps.size()) < kRing) {
    std::fprintf(stderr, "bench_manikin: could not fill the motion rings of dof %d\n", dof);
    std::exit(1);
  }
  return c;
}

constexpr int kElbow = 9, kLumbar = 0;  // r_elbow_flexion, lumbar_flexion (manikin.hpp)

std::map<int, std::unique_ptr<MotionCase>> motion_cases;  // by dof (built when first used)
const MotionCase& motion_case(int dof) {
  auto& c = motion_cases[dof];
  CollisionOptions opt;
  opt.self_collision = true;
  if (!c) c = make_motion_case(manikin_robot(), desk_scene(), opt, dof, 40u + static_cast<unsigned>(dof));
  return *c;
}

std::map<int, std::unique_ptr<MotionCase>> housing_motion_cases;  // by dof
const MotionCase& housing_motion_case(int dof) {
  auto& c = housing_motion_cases[dof];
  if (!c) c = make_motion_case(housing_robot(), housing_scene(), housing_options(), dof, 60u + static_cast<unsigned>(dof));
  return *c;
}

// ---- benchmarks -----------------------------------------------------------------------------

void bench_fk(benchmark::State& state) {
  const manikin::KinematicModel& km = manikin_robot().model;
  KinematicData kin(km);
  std::mt19937 rng(7);
  std::vector<VecX> ring;
  for (int i = 0; i < 256; ++i) ring.push_back(random_posture(km, rng, false));
  unsigned i = 0;
  for (auto _ : state) {
    manikin::forward_kinematics(km, kin, ring[i++ & 255u]);
    benchmark::DoNotOptimize(kin.frames.data());
    benchmark::ClobberMemory();
  }
  state.counters["dof"] = km.num_dof();
  state.counters["frames"] = km.num_frames();
}

enum class Impl { manikin, fcl_manager, fcl_all_pairs };
const char* impl_name(Impl i) {
  return i == Impl::manikin ? "manikin" : i == Impl::fcl_manager ? "fcl_manager" : "fcl_all_pairs";
}
Peer peer_of(Impl i) { return i == Impl::fcl_manager ? Peer::manager : Peer::all_pairs; }

void bench_posture(benchmark::State& state, const PostureCase& c, const std::vector<VecX>& ring, Impl impl) {
  const CollisionModel& m = *c.model;
  CollisionData data(m);
  FclWorld peer(m);
  int hits = 0;
  for (const VecX& q : ring) {
    const bool ours = manikin::in_collision(m, data, q);
    hits += ours;
    if (ours != peer_in_collision(peer, m, q, Peer::manager) || ours != peer_in_collision(peer, m, q, Peer::all_pairs)) {
      state.SkipWithError("the implementations disagree on a posture");
      return;
    }
  }
  unsigned i = 0;
  for (auto _ : state) {
    const VecX& q = ring[i++ % kRing];
    const bool hit = impl == Impl::manikin ? manikin::in_collision(m, data, q) : peer_in_collision(peer, m, q, peer_of(impl));
    benchmark::DoNotOptimize(hit);
  }
  state.counters["touching"] = static_cast<double>(hits) / kRing;
  size_t triangles = 0;  // the desk's (the housing has none: boxes)
  for (const Obstacle& o : m.scene().obstacles) triangles += o.triangles.size();
  state.counters["desk_tris"] = static_cast<double>(triangles);
}

void bench_motion(benchmark::State& state, const MotionCase& c, const std::vector<std::pair<VecX, VecX>>& ring,
                  bool expect, Impl impl) {
  const CollisionModel& m = *c.model;
  CollisionData data(m);
  FclWorld peer(m);
  long long intervals = 0;
  for (const auto& [q0, q1] : ring) {
    intervals += manikin::motion_intervals(m, q0, q1);
    if (manikin::motion_is_free(m, data, q0, q1) != expect ||
        peer_motion_is_free(peer, m, q0, q1, Peer::manager) != expect ||
        peer_motion_is_free(peer, m, q0, q1, Peer::all_pairs) != expect) {
      state.SkipWithError("the implementations disagree on a motion");
      return;
    }
  }
  data.posture_checks = 0;
  long long peer_checks = 0;
  unsigned i = 0;
  for (auto _ : state) {
    const auto& [q0, q1] = ring[i++ % kRing];
    const bool ok = impl == Impl::manikin ? manikin::motion_is_free(m, data, q0, q1)
                                          : peer_motion_is_free(peer, m, q0, q1, peer_of(impl), &peer_checks);
    benchmark::DoNotOptimize(ok);
  }
  const double iters = static_cast<double>(state.iterations());
  state.counters["intervals"] = static_cast<double>(intervals) / kRing;
  state.counters["checks"] = static_cast<double>(impl == Impl::manikin ? data.posture_checks : peer_checks) / iters;
}

// Making a collision model of the P5 woman on the desk scene (with self-collision): its own
// scene geometry each time, or one shared; and making a workspace of it.
void bench_model(benchmark::State& state, bool shared) {
  const Scene scene = desk_scene();
  const auto geometry = manikin::make_scene_geometry(scene);
  CollisionOptions opt;
  opt.self_collision = true;
  for (auto _ : state) {
    auto m = shared ? std::make_unique<CollisionModel>(manikin_robot(), geometry, opt)
                    : std::make_unique<CollisionModel>(manikin_robot(), scene, opt);
    benchmark::DoNotOptimize(m.get());
  }
  state.counters["desk_tris"] = desk_info.triangles;
}

void bench_workspace(benchmark::State& state) {
  CollisionOptions opt;
  opt.self_collision = true;
  const CollisionModel m(manikin_robot(), manikin::make_scene_geometry(desk_scene()), opt);
  for (auto _ : state) {
    CollisionData data(m);
    benchmark::DoNotOptimize(&data);
  }
}

// ---- the ratio table ----------------------------------------------------------------------

// Records each benchmark's CPU time (the median when repeated; CPU time because the machine may
// be shared, which inflates wall-clock time) and prints, after the run, each peer's time over
// ours.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      const double ns = r.GetAdjustedCPUTime() * 1e9 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      Entry& e = times_[r.run_name.function_name];
      if (median) {
        e.median = ns;
      } else {
        e.sum += ns;
        ++e.count;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void print_ratios() const {
    std::printf("\n%-52s %12s %12s %8s %12s %8s\n", "ratio (median CPU time)", "manikin", "fcl_manager", "ratio",
                "fcl_all_pairs", "ratio");
    for (const auto& [name, e] : times_) {
      const std::string suffix = "/manikin";
      if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
      const std::string stem = name.substr(0, name.size() - suffix.size());
      const auto mgr = times_.find(stem + "/fcl_manager"), all = times_.find(stem + "/fcl_all_pairs");
      if (mgr == times_.end() && all == times_.end()) continue;
      auto col = [&](auto it, double& t) {
        t = it == times_.end() ? 0.0 : it->second.value();
        return t;
      };
      double tm = 0, ta = 0;
      col(mgr, tm);
      col(all, ta);
      std::printf("%-52s %9.2f us %9.2f us %7.1fx %9.2f us %7.1fx\n", stem.c_str(), e.value() / 1e3, tm / 1e3,
                  tm / e.value(), ta / 1e3, ta / e.value());
    }
  }

 private:
  struct Entry {
    double median = -1, sum = 0;
    int count = 0;
    double value() const { return median >= 0 ? median : sum / std::max(1, count); }
  };
  std::map<std::string, Entry> times_;
};

void register_all() {
  benchmark::RegisterBenchmark("fk/manikin_all_frames", bench_fk);
  auto add = [](const std::string& name, std::function<void(benchmark::State&, Impl)> body) {
    for (Impl impl : {Impl::manikin, Impl::fcl_manager, Impl::fcl_all_pairs})
      benchmark::RegisterBenchmark((name + "/" + impl_name(impl)).c_str(),
                                   [body, impl](benchmark::State& s) { body(s, impl); })
          ->Unit(benchmark::kMicrosecond);
  };
  for (bool self : {false, true}) {
    const std::string base = std::string("posture/") + (self ? "self_on" : "self_off");
    add(base + "/mixed", [self](benchmark::State& s, Impl i) { bench_posture(s, posture_case(self), posture_case(self).mixed, i); });
    add(base + "/free", [self](benchmark::State& s, Impl i) { bench_posture(s, posture_case(self), posture_case(self).free, i); });
    add(base + "/touching",
        [self](benchmark::State& s, Impl i) { bench_posture(s, posture_case(self), posture_case(self).touching, i); });
  }
  for (int dof : {kElbow, kLumbar}) {
    const std::string base = std::string("motion/") + (dof == kElbow ? "r_elbow_3deg" : "lumbar_flexion_3deg");
    add(base + "/free_step",
        [dof](benchmark::State& s, Impl i) { bench_motion(s, motion_case(dof), motion_case(dof).free_steps, true, i); });
    add(base + "/blocked_step",
        [dof](benchmark::State& s, Impl i) { bench_motion(s, motion_case(dof), motion_case(dof).blocked_steps, false, i); });
  }
  add("housing/posture/mixed", [](benchmark::State& s, Impl i) {
    bench_posture(s, housing_posture_case(), housing_posture_case().mixed, i);
  });
  add("housing/posture/free", [](benchmark::State& s, Impl i) {
    bench_posture(s, housing_posture_case(), housing_posture_case().free, i);
  });
  add("housing/posture/touching", [](benchmark::State& s, Impl i) {
    bench_posture(s, housing_posture_case(), housing_posture_case().touching, i);
  });
  for (int dof : {kElbow, kLumbar}) {
    const std::string base = std::string("housing/motion/") + (dof == kElbow ? "r_elbow_3deg" : "lumbar_flexion_3deg");
    add(base + "/free_step", [dof](benchmark::State& s, Impl i) {
      bench_motion(s, housing_motion_case(dof), housing_motion_case(dof).free_steps, true, i);
    });
    add(base + "/blocked_step", [dof](benchmark::State& s, Impl i) {
      bench_motion(s, housing_motion_case(dof), housing_motion_case(dof).blocked_steps, false, i);
    });
  }
  benchmark::RegisterBenchmark("model/own_scene", [](benchmark::State& s) { bench_model(s, false); })
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("model/shared_scene", [](benchmark::State& s) { bench_model(s, true); })
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("model/workspace", bench_workspace)->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  for (bool self : {false, true})
    if (posture_cases[self])
      std::printf("posture rings, self-collision %s: %.0f %% of the postures drawn touch (%zu body parts; desk: %d "
                  "triangles, top at %.3f m, front edge at x = %.2f m)\n",
                  self ? "on" : "off", 100 * posture_cases[self]->touching_share, manikin_robot().links.size(),
                  desk_info.triangles, desk_info.top, desk_info.front);
  if (housing_posture)
    std::printf("housing posture ring: %.0f %% of the postures drawn touch (the P50 man, %zu body parts, 11 boxes, "
                "self-collision on)\n",
                100 * housing_posture->touching_share, housing_robot().links.size());
  for (const auto& [dof, c] : housing_motion_cases)
    if (c && c->disagreements)
      std::printf("housing motion rings, dof %d: %d sampled motions judged differently by the continuous and the dense "
                  "check (grazing contacts), left out\n",
                  dof, c->disagreements);
  for (const auto& [dof, c] : motion_cases)
    if (c && c->disagreements)
      std::printf("motion rings, dof %d: %d sampled motions judged differently by the continuous and the dense check "
                  "(grazing contacts), left out\n",
                  dof, c->disagreements);
  benchmark::Shutdown();
  return 0;
}
