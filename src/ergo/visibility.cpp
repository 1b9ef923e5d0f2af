// Visibility by ray casting on Embree 3 (see visibility.hpp and docs/visibility.md).
//
// Embree layout:
//   VisibilityScene: one device; one scene of the obstacles (a triangle geometry per box or
//     mesh obstacle, one user geometry holding every sphere obstacle as an exact sphere),
//     flags ROBUST (robust traversal, against rays slipping through a shared edge), high
//     build quality, committed once; shared by every member's VisibilityModel.
//   VisibilityModel: the robot, and which of its links are capsules and which boxes.
//   VisibilityData: one scene per workspace, DYNAMIC, low build quality, on the shared
//     scene's device: an instance of the obstacles' scene (identity transform) plus the body:
//     a user geometry of capsules (the capsule and sphere links, exact, in double precision)
//     and a triangle geometry of the box links. A new posture rewrites the capsules' world
//     segments and the boxes' vertices and commits this small scene once; the obstacles' BVH
//     is never rebuilt.
// A hit inside the instance carries instID[0] = the instance; a hit on the body does not.
//
// Threads: the shared scene is only read after its commit (instancing it and tracing rays
// through it are reads; Embree's own reference counts are atomic), and an Embree error is
// kept per thread (Embree reports it in the thread whose call failed), so workspaces are
// built and used in any number of threads at once.
#include "manikin/visibility.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace manikin {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- geometry ----------------------------------------------------------------------------

// A solid capsule (a sphere when a == b) in world coordinates.
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
};

// The parameter interval [t0, t1] over which the line o + t d lies inside the capsule. The
// capsule is convex, so this is one interval: the hull of the intervals of its three convex
// parts (the two end balls and the finite cylinder between them).
bool capsule_interval(const Capsule& c, const Vec3& o, const Vec3& d, double& t0, double& t1) {
  double lo = kInf, hi = -kInf;
  const double dd = d.squaredNorm();
  const double r2 = c.radius * c.radius;
  auto ball = [&](const Vec3& centre) {
    const Vec3 w = o - centre;
    const double half_b = w.dot(d);
    const double disc = half_b * half_b - dd * (w.squaredNorm() - r2);
    if (disc < 0.0) return;
    const double s = std::sqrt(disc);
    lo = std::min(lo, (-half_b - s) / dd);
    hi = std::max(hi, (-half_b + s) / dd);
  };
  ball(c.a);
  const Vec3 axis = c.b - c.a;
  const double length = axis.norm();
  if (length > 0.0) {
    ball(c.b);
    const Vec3 u = axis / length;
    const Vec3 w = o - c.a;
    const double du = d.dot(u), wu = w.dot(u);
    const Vec3 dp = d - du * u, wp = w - wu * u;
    const double A = dp.squaredNorm(), B = wp.dot(dp), C = wp.squaredNorm() - r2;
    double c0 = -kInf, c1 = kInf;
    bool inside = true;
    if (A <= 1e-24 * dd) {
      inside = C <= 0.0;  // parallel to the axis: inside the infinite cylinder or never
    } else {
      const double disc = B * B - A * C;
      if (disc < 0.0) {
        inside = false;
      } else {
        const double s = std::sqrt(disc);
        c0 = (-B - s) / A;
        c1 = (-B + s) / A;
      }
    }
    if (inside) {  // clip to the slab 0 <= (x - a).u <= length
      if (std::abs(du) <= 1e-12 * std::sqrt(dd)) {
        inside = wu >= 0.0 && wu <= length;
      } else {
        double s0 = -wu / du, s1 = (length - wu) / du;
        if (s0 > s1) std::swap(s0, s1);
        c0 = std::max(c0, s0);
        c1 = std::min(c1, s1);
        inside = c0 <= c1;
      }
    }
    if (inside) {
      lo = std::min(lo, c0);
      hi = std::max(hi, c1);
    }
  }
  if (!(lo <= hi)) return false;
  t0 = lo;
  t1 = hi;
  return true;
}

// The capsules of one Embree user geometry; `enabled` (empty: all) switches primitives off.
struct CapsuleSet {
  std::vector<Capsule> capsules;
  std::vector<char> enabled;
  bool on(unsigned prim) const { return enabled.empty() || enabled[prim] != 0; }
};

void capsule_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* set = static_cast<const CapsuleSet*>(args->geometryUserPtr);
  const Capsule& c = set->capsules[args->primID];
  // padded so that rounding to float never makes the box smaller than the capsule
  const double pad = c.radius + 1e-5;
  const Vec3 lo = c.a.cwiseMin(c.b).array() - pad;
  const Vec3 hi = c.a.cwiseMax(c.b).array() + pad;
  RTCBounds* out = args->bounds_o;
  out->lower_x = static_cast<float>(lo.x());
  out->lower_y = static_cast<float>(lo.y());
  out->lower_z = static_cast<float>(lo.z());
  out->upper_x = static_cast<float>(hi.x());
  out->upper_y = static_cast<float>(hi.y());
  out->upper_z = static_cast<float>(hi.z());
}

// The nearest parameter in [tnear, tfar] at which the ray is inside the capsule (tnear itself
// when the ray starts inside: a solid occluder blocks from the start).
bool capsule_hit(const Capsule& c, const Vec3& o, const Vec3& d, double tnear, double tfar, double& t) {
  double t0 = 0.0, t1 = 0.0;
  if (!capsule_interval(c, o, d, t0, t1)) return false;
  if (t1 < tnear || t0 > tfar) return false;
  t = std::max(t0, tnear);
  return true;
}

void capsule_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* set = static_cast<const CapsuleSet*>(args->geometryUserPtr);
  if (!set->on(args->primID)) return;
  const Capsule& c = set->capsules[args->primID];
  const unsigned N = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, N);
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    const Vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    double t = 0.0;
    if (!capsule_hit(c, o, d, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t)) continue;
    // geometric normal: from the nearest point of the axis to the hit point
    const Vec3 x = o + t * d;
    const Vec3 axis = c.b - c.a;
    const double len2 = axis.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((x - c.a).dot(axis) / len2, 0.0, 1.0) : 0.0;
    Vec3 n = x - (c.a + s * axis);
    if (n.squaredNorm() == 0.0) n = -d;
    RTCRayN_tfar(ray, N, i) = static_cast<float>(t);
    RTCHitN_Ng_x(hit, N, i) = static_cast<float>(n.x());
    RTCHitN_Ng_y(hit, N, i) = static_cast<float>(n.y());
    RTCHitN_Ng_z(hit, N, i) = static_cast<float>(n.z());
    RTCHitN_u(hit, N, i) = 0.0f;
    RTCHitN_v(hit, N, i) = 0.0f;
    RTCHitN_primID(hit, N, i) = args->primID;
    RTCHitN_geomID(hit, N, i) = args->geomID;
    RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
  }
}

void capsule_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* set = static_cast<const CapsuleSet*>(args->geometryUserPtr);
  if (!set->on(args->primID)) return;
  const Capsule& c = set->capsules[args->primID];
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3 o(RTCRayN_org_x(args->ray, N, i), RTCRayN_org_y(args->ray, N, i), RTCRayN_org_z(args->ray, N, i));
    const Vec3 d(RTCRayN_dir_x(args->ray, N, i), RTCRayN_dir_y(args->ray, N, i), RTCRayN_dir_z(args->ray, N, i));
    double t = 0.0;
    if (capsule_hit(c, o, d, RTCRayN_tnear(args->ray, N, i), RTCRayN_tfar(args->ray, N, i), t))
      RTCRayN_tfar(args->ray, N, i) = -std::numeric_limits<float>::infinity();
  }
}

RTCGeometry new_capsule_geometry(RTCDevice device, CapsuleSet* set) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(set->capsules.size()));
  rtcSetGeometryUserData(g, set);
  rtcSetGeometryBoundsFunction(g, capsule_bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, capsule_intersect);
  rtcSetGeometryOccludedFunction(g, capsule_occluded);
  return g;
}

// The 8 corners (obstacle_triangles' order) and 12 outward triangles of a box.
const std::array<std::array<int, 3>, 12> kBoxTriangles = {{{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                                                           {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                                           {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}}};

// The message of this thread's last Embree error: Embree calls the error function in the
// thread whose API call failed, so a failing thread writes nothing another thread reads.
thread_local std::string t_embree_error;

void error_handler(void*, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  t_embree_error = message ? message : "unknown Embree error";
}

// Throws when the last Embree call of this thread on `device` failed (rtcGetDeviceError keeps
// one code per thread and device, and clears it).
void check_embree(RTCDevice device, const char* what) {
  const RTCError code = rtcGetDeviceError(device);
  if (code == RTC_ERROR_NONE && t_embree_error.empty()) return;
  std::string message;
  message.swap(t_embree_error);
  throw std::runtime_error(std::string("Embree: ") + what + ": " + message);
}

// ---- sampling ----------------------------------------------------------------------------

// A double in [0, 1) from the top 53 bits: the same sequence on every platform (the standard
// distributions are implementation-defined).
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

struct Surface {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<double> cumulative;  // running sum of the triangles' areas
  Vec3 centroid = Vec3::Zero();
  double area = 0.0;
};

Surface triangulated_surface(const Obstacle& o) {
  Surface s;
  obstacle_triangles(o, s.vertices, s.triangles);
  s.cumulative.reserve(s.triangles.size());
  Vec3 moment = Vec3::Zero();
  for (const auto& t : s.triangles) {
    const Vec3 &a = s.vertices[t[0]], &b = s.vertices[t[1]], &c = s.vertices[t[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    s.area += area;
    moment += area * (a + b + c) / 3.0;
    s.cumulative.push_back(s.area);
  }
  if (s.area > 0.0) s.centroid = moment / s.area;
  return s;
}

void check_count(const Obstacle& o, int count) {
  if (count < 1) throw std::invalid_argument("sample_surface '" + o.name + "': count must be at least 1");
}

}  // namespace

std::vector<SurfaceSample> sample_surface(const Obstacle& o, int count, unsigned seed) {
  check_count(o, count);
  std::mt19937_64 gen(seed);
  std::vector<SurfaceSample> out;
  out.reserve(static_cast<size_t>(count));
  if (o.kind == Obstacle::Kind::sphere) {
    if (!(o.radius > 0.0)) throw std::invalid_argument("sample_surface '" + o.name + "': the sphere has no area");
    const Vec3 centre = o.pose.translation();
    for (int i = 0; i < count; ++i) {
      // z uniform in [-1, 1] is uniform in area (Archimedes); stratified in z
      const double z = 1.0 - 2.0 * (i + unit(gen)) / count;
      const double phi = 2.0 * pi * unit(gen);
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      const Vec3 n(rho * std::cos(phi), rho * std::sin(phi), z);
      out.push_back({centre + o.radius * n, n});
    }
    return out;
  }
  const Surface s = triangulated_surface(o);
  if (!(s.area > 0.0)) throw std::invalid_argument("sample_surface '" + o.name + "': the surface has no area");
  int last = static_cast<int>(s.triangles.size()) - 1;  // the last triangle with an area
  while (last > 0 && s.cumulative[last] == s.cumulative[last - 1]) --last;
  for (int i = 0; i < count; ++i) {
    const double x = s.area * (i + unit(gen)) / count;
    int k = static_cast<int>(std::upper_bound(s.cumulative.begin(), s.cumulative.end(), x) - s.cumulative.begin());
    k = std::min(k, last);
    const auto& t = s.triangles[static_cast<size_t>(k)];
    const Vec3 &a = s.vertices[t[0]], &b = s.vertices[t[1]], &c = s.vertices[t[2]];
    const double r = std::sqrt(unit(gen)), v = unit(gen);
    const Vec3 p = (1.0 - r) * a + r * (1.0 - v) * b + r * v * c;
    out.push_back({p, (b - a).cross(c - a).normalized()});
  }
  return out;
}

std::vector<Vec3> surface_samples(const Obstacle& o, int count, unsigned seed) {
  std::vector<Vec3> points;
  for (const SurfaceSample& s : sample_surface(o, count, seed)) points.push_back(s.point);
  return points;
}

// ---- the shared scene --------------------------------------------------------------------

struct VisibilityScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;          // the obstacles
  std::vector<int> geometry_obstacle;  // geometry ID in `scene` -> obstacle index (-1: spheres)
  unsigned sphere_geometry = RTC_INVALID_GEOMETRY_ID;
  CapsuleSet spheres;                // sphere obstacles as zero-length capsules
  std::vector<int> sphere_obstacle;  // primitive -> obstacle index
  long long triangles = 0;

  void check(const char* what) const { check_embree(device, what); }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

VisibilityScene::VisibilityScene(Scene scene) : scene_(std::move(scene)), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw std::runtime_error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(m.device, error_handler, nullptr);
  m.scene = rtcNewScene(m.device);
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);

  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (size_t i = 0; i < scene_.obstacles.size(); ++i) {
    const Obstacle& o = scene_.obstacles[i];
    if (o.kind == Obstacle::Kind::sphere) {
      m.spheres.capsules.push_back({o.pose.translation(), o.pose.translation(), o.radius});
      m.sphere_obstacle.push_back(static_cast<int>(i));
      continue;
    }
    obstacle_triangles(o, vertices, triangles);
    if (triangles.empty()) continue;
    RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), vertices.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), triangles.size()));
    if (!v || !t) {
      rtcReleaseGeometry(g);
      m.check("triangle buffers");
      throw std::runtime_error("Embree: cannot allocate the triangle buffers");
    }
    for (size_t k = 0; k < vertices.size(); ++k)
      for (int j = 0; j < 3; ++j) v[3 * k + j] = static_cast<float>(vertices[k][j]);
    for (size_t k = 0; k < triangles.size(); ++k)
      for (int j = 0; j < 3; ++j) t[3 * k + j] = static_cast<unsigned>(triangles[k][j]);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(m.scene, g);
    rtcReleaseGeometry(g);
    if (m.geometry_obstacle.size() <= id) m.geometry_obstacle.resize(id + 1, -1);
    m.geometry_obstacle[id] = static_cast<int>(i);
    m.triangles += static_cast<long long>(triangles.size());
  }
  if (!m.spheres.capsules.empty()) {
    RTCGeometry g = new_capsule_geometry(m.device, &m.spheres);
    rtcCommitGeometry(g);
    m.sphere_geometry = rtcAttachGeometry(m.scene, g);
    rtcReleaseGeometry(g);
    if (m.geometry_obstacle.size() <= m.sphere_geometry) m.geometry_obstacle.resize(m.sphere_geometry + 1, -1);
  }
  rtcCommitScene(m.scene);
  m.check("building the obstacles' scene");
}

VisibilityScene::~VisibilityScene() = default;

int VisibilityScene::obstacle_index(const std::string& name) const {
  for (size_t i = 0; i < scene_.obstacles.size(); ++i)
    if (scene_.obstacles[i].name == name) return static_cast<int>(i);
  return -1;
}

long long VisibilityScene::triangle_count() const { return impl_->triangles; }

std::shared_ptr<const VisibilityScene> make_visibility_scene(Scene scene) {
  return std::make_shared<const VisibilityScene>(std::move(scene));
}

// ---- model -------------------------------------------------------------------------------

struct VisibilityModel::Impl {
  std::vector<int> capsule_links;    // body capsule primitive -> link index
  std::vector<int> box_links;        // body box -> link index
};

VisibilityModel::VisibilityModel(Robot robot, Scene scene)
    : VisibilityModel(std::move(robot), make_visibility_scene(std::move(scene))) {}

VisibilityModel::VisibilityModel(Robot robot, std::shared_ptr<const VisibilityScene> scene)
    : robot_(std::move(robot)), scene_(std::move(scene)), impl_(std::make_unique<Impl>()) {
  if (!scene_) throw std::invalid_argument("VisibilityModel: no scene");
  Impl& m = *impl_;
  for (size_t l = 0; l < robot_.links.size(); ++l) {
    const LinkShape::Kind k = robot_.links[l].kind;
    if (k == LinkShape::Kind::box) m.box_links.push_back(static_cast<int>(l));
    else m.capsule_links.push_back(static_cast<int>(l));  // capsules and spheres
  }
}

VisibilityModel::~VisibilityModel() = default;

// ---- data --------------------------------------------------------------------------------

struct VisibilityData::Impl {
  RTCScene scene = nullptr;
  RTCGeometry capsule_geometry = nullptr;  // the body's capsules (user geometry)
  RTCGeometry box_geometry = nullptr;      // the body's boxes (triangles)
  float* box_vertices = nullptr;
  CapsuleSet body;
  VecX placed_q;                       // the posture committed (empty: none yet)
  std::vector<char> placed_capsules, placed_boxes;

  ~Impl() {
    if (capsule_geometry) rtcReleaseGeometry(capsule_geometry);
    if (box_geometry) rtcReleaseGeometry(box_geometry);
    if (scene) rtcReleaseScene(scene);
  }
};

VisibilityData::VisibilityData(const VisibilityModel& model)
    : kin(model.robot().model), impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  const VisibilityModel::Impl& m = model.impl();
  const VisibilityScene::Impl& shared = model.visibility_scene()->impl();
  const Robot& robot = model.robot();
  d.scene = rtcNewScene(shared.device);
  rtcSetSceneFlags(d.scene, RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(d.scene, RTC_BUILD_QUALITY_LOW);

  RTCGeometry instance = rtcNewGeometry(shared.device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(instance, shared.scene);
  const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};  // 3x4, column major
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
  rtcCommitGeometry(instance);
  rtcAttachGeometry(d.scene, instance);
  rtcReleaseGeometry(instance);

  // Until the first posture is placed, every body part is a point at the base (valid geometry
  // that no ray hits).
  const Vec3 base = robot.model.base().translation();
  d.body.capsules.assign(m.capsule_links.size(), Capsule{base, base, 0.0});
  d.body.enabled.assign(m.capsule_links.size(), 1);
  if (!d.body.capsules.empty()) {
    d.capsule_geometry = new_capsule_geometry(shared.device, &d.body);
    rtcSetGeometryBuildQuality(d.capsule_geometry, RTC_BUILD_QUALITY_LOW);
    rtcCommitGeometry(d.capsule_geometry);
    rtcAttachGeometry(d.scene, d.capsule_geometry);
  }
  if (!m.box_links.empty()) {
    const size_t n = m.box_links.size();
    d.box_geometry = rtcNewGeometry(shared.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(d.box_geometry, RTC_BUILD_QUALITY_LOW);
    d.box_vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        d.box_geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 8 * n));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(d.box_geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 12 * n));
    if (!d.box_vertices || !t) {
      shared.check("body box buffers");
      throw std::runtime_error("Embree: cannot allocate the body box buffers");
    }
    for (size_t k = 0; k < 8 * n; ++k)
      for (int j = 0; j < 3; ++j) d.box_vertices[3 * k + j] = static_cast<float>(base[j]);
    for (size_t b = 0; b < n; ++b)
      for (size_t k = 0; k < 12; ++k)
        for (int j = 0; j < 3; ++j) t[3 * (12 * b + k) + j] = static_cast<unsigned>(8 * b + kBoxTriangles[k][j]);
    rtcCommitGeometry(d.box_geometry);
    rtcAttachGeometry(d.scene, d.box_geometry);
  }
  rtcCommitScene(d.scene);
  shared.check("building a workspace's scene");
}

VisibilityData::~VisibilityData() = default;
VisibilityData::VisibilityData(VisibilityData&&) noexcept = default;
VisibilityData& VisibilityData::operator=(VisibilityData&&) noexcept = default;

// ---- targets -----------------------------------------------------------------------------

VisibilityTarget target_from_obstacle(const VisibilityModel& model, const std::string& name, int count,
                                      unsigned seed) {
  const int index = model.obstacle_index(name);
  if (index < 0) throw InputError("visibility: no obstacle named '" + name + "' in the scene");
  const Obstacle& o = model.scene().obstacles[static_cast<size_t>(index)];
  VisibilityTarget t;
  t.name = name;
  t.obstacle = index;
  for (const SurfaceSample& s : sample_surface(o, count, seed)) {
    t.points.push_back(s.point);
    t.normals.push_back(s.normal);
  }
  t.centroid = o.kind == Obstacle::Kind::sphere ? Vec3(o.pose.translation()) : triangulated_surface(o).centroid;
  return t;
}

VisibilityTarget target_from_points(std::vector<Vec3> points, std::vector<Vec3> normals, int obstacle,
                                    std::string name) {
  if (!normals.empty() && normals.size() != points.size())
    throw std::invalid_argument("target_from_points: " + std::to_string(normals.size()) + " normals for " +
                                std::to_string(points.size()) + " points");
  VisibilityTarget t;
  t.name = std::move(name);
  t.obstacle = obstacle;
  Vec3 sum = Vec3::Zero();
  for (const Vec3& p : points) sum += p;
  if (!points.empty()) t.centroid = sum / static_cast<double>(points.size());
  t.points = std::move(points);
  t.normals = std::move(normals);
  return t;
}

// ---- the measure -------------------------------------------------------------------------

namespace {

bool excluded(const VisibilityOptions& options, const std::string& link) {
  return std::find(options.exclude_links.begin(), options.exclude_links.end(), link) != options.exclude_links.end();
}

// Places the body parts at q (forward kinematics into data.kin) and commits the workspace's
// scene, unless q and the set of occluding parts are those of the last commit.
void place_body(const VisibilityModel& model, VisibilityData& data, const VecX& q, const VisibilityOptions& options) {
  VisibilityData::Impl& d = data.impl();
  const VisibilityModel::Impl& m = model.impl();
  const Robot& robot = model.robot();
  std::vector<char> caps(m.capsule_links.size()), boxes(m.box_links.size());
  for (size_t i = 0; i < caps.size(); ++i)
    caps[i] = options.body_occludes && !excluded(options, robot.links[static_cast<size_t>(m.capsule_links[i])].name);
  for (size_t i = 0; i < boxes.size(); ++i)
    boxes[i] = options.body_occludes && !excluded(options, robot.links[static_cast<size_t>(m.box_links[i])].name);

  const bool same_q = d.placed_q.size() == q.size() &&
                      std::equal(q.data(), q.data() + q.size(), d.placed_q.data(),
                                 [](double x, double y) { return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y); });
  if (same_q && caps == d.placed_capsules && boxes == d.placed_boxes) return;

  if (!same_q) forward_kinematics(robot.model, data.kin, q);
  for (size_t i = 0; i < m.capsule_links.size(); ++i) {
    const LinkShape& l = robot.links[static_cast<size_t>(m.capsule_links[i])];
    const Frame& f = data.kin.frames[static_cast<size_t>(l.frame)];
    const Vec3 a = f.apply(l.a);
    d.body.capsules[i] = Capsule{a, l.kind == LinkShape::Kind::sphere ? a : f.apply(l.b), l.radius};
  }
  d.body.enabled = caps;
  if (d.capsule_geometry) rtcCommitGeometry(d.capsule_geometry);
  if (d.box_geometry) {
    for (size_t i = 0; i < m.box_links.size(); ++i) {
      const LinkShape& l = robot.links[static_cast<size_t>(m.box_links[i])];
      const Frame& f = data.kin.frames[static_cast<size_t>(l.frame)];
      const Vec3 h = 0.5 * l.size;
      for (int k = 0; k < 8; ++k) {
        // an occluding box at its place; one that does not, collapsed to a point (no area)
        const Vec3 corner = boxes[i] ? f.apply(l.a + Vec3((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(),
                                                          (k & 4) ? h.z() : -h.z()))
                                     : f.apply(l.a);
        for (int j = 0; j < 3; ++j) d.box_vertices[3 * (8 * i + static_cast<size_t>(k)) + static_cast<size_t>(j)] = static_cast<float>(corner[j]);
      }
    }
    rtcUpdateGeometryBuffer(d.box_geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(d.box_geometry);
  }
  rtcCommitScene(d.scene);
  model.visibility_scene()->impl().check("committing a posture");
  d.placed_q = q;
  d.placed_capsules = std::move(caps);
  d.placed_boxes = std::move(boxes);
  ++data.commits;
}

// The angle between two directions (rad), accurate near 0 and pi (unlike acos of the dot).
double angle_rad(const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

double percent(long long n, long long total) { return total > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(total) : 0.0; }

}  // namespace

VisibilityResult visibility(const VisibilityModel& model, VisibilityData& data, const VecX& q,
                            const VisibilityTarget& target, const VisibilityOptions& options) {
  const KinematicModel& km = model.robot().model;
  if (q.size() != km.num_dof())
    throw std::invalid_argument("visibility: posture has " + std::to_string(q.size()) + " values, the robot " +
                                std::to_string(km.num_dof()) + " degrees of freedom");
  if (!(options.optimal_cone >= 0.0 && options.optimal_cone <= options.acceptable_cone && options.acceptable_cone <= pi))
    throw std::invalid_argument("visibility: cones must satisfy 0 <= optimal_cone <= acceptable_cone <= pi");
  if (!target.normals.empty() && target.normals.size() != target.points.size())
    throw std::invalid_argument("visibility: target '" + target.name + "' has " + std::to_string(target.normals.size()) +
                                " normals for " + std::to_string(target.points.size()) + " points");
  const int eyes = km.frame_index(options.eyes_frame);
  if (eyes < 0) throw InputError("visibility: the robot has no frame named '" + options.eyes_frame + "'");

  place_body(model, data, q, options);
  const VisibilityData::Impl& d = data.impl();
  const VisibilityScene::Impl& m = model.visibility_scene()->impl();
  const Frame& eye_frame = data.kin.frames[static_cast<size_t>(eyes)];
  const Vec3 eye = eye_frame.p;
  const Vec3 gaze = eye_frame.R.col(0).normalized();

  VisibilityResult r;
  r.target = target.name;
  r.samples = static_cast<int>(target.points.size());
  r.eye = eye;
  r.gaze = gaze;
  if (options.per_sample) {
    r.sample_class.reserve(target.points.size());
    r.sample_angle.reserve(target.points.size());
  }
  long long n_optimal = 0, n_acceptable = 0, n_clear = 0, n_scene = 0, n_body = 0, n_back = 0, n_outside = 0;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (size_t i = 0; i < target.points.size(); ++i) {
    const Vec3 v = target.points[i] - eye;
    const double dist = v.norm();
    const Vec3 dir = dist > 0.0 ? Vec3(v / dist) : gaze;
    const double angle = angle_rad(dir, gaze);
    SampleOcclusion cls = SampleOcclusion::clear;
    if (!options.two_sided && !target.normals.empty() && target.normals[i].dot(dir) >= 0.0) {
      cls = SampleOcclusion::back_face;  // its outward normal does not face the eye
    } else if (dist > options.epsilon) {
      RTCRayHit rh;
      rh.ray.org_x = static_cast<float>(eye.x());
      rh.ray.org_y = static_cast<float>(eye.y());
      rh.ray.org_z = static_cast<float>(eye.z());
      rh.ray.dir_x = static_cast<float>(dir.x());
      rh.ray.dir_y = static_cast<float>(dir.y());
      rh.ray.dir_z = static_cast<float>(dir.z());
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = static_cast<float>(dist - options.epsilon);
      rh.ray.time = 0.0f;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = static_cast<unsigned>(i);
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(d.scene, &context, &rh);
      ++data.rays;
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        if (rh.hit.instID[0] == RTC_INVALID_GEOMETRY_ID) {
          cls = SampleOcclusion::body;
        } else {
          const int obstacle = rh.hit.geomID == m.sphere_geometry
                                   ? m.sphere_obstacle[rh.hit.primID]
                                   : m.geometry_obstacle[rh.hit.geomID];
          cls = obstacle == target.obstacle ? SampleOcclusion::back_face : SampleOcclusion::scene;
        }
      }
    }
    const bool in_optimal = angle <= options.optimal_cone, in_acceptable = angle <= options.acceptable_cone;
    switch (cls) {
      case SampleOcclusion::clear:
        ++n_clear;
        n_optimal += in_optimal;
        n_acceptable += in_acceptable;
        break;
      case SampleOcclusion::back_face: ++n_back; break;
      case SampleOcclusion::scene: ++n_scene; break;
      case SampleOcclusion::body: ++n_body; break;
    }
    n_outside += !in_acceptable;
    if (options.per_sample) {
      r.sample_class.push_back(cls);
      r.sample_angle.push_back(angle);
    }
  }
  const long long n = r.samples;
  r.optimal_percent = percent(n_optimal, n);
  r.acceptable_percent = percent(n_acceptable, n);
  r.clear_percent = percent(n_clear, n);
  r.occluded_scene_percent = percent(n_scene, n);
  r.occluded_body_percent = percent(n_body, n);
  r.back_face_percent = percent(n_back, n);
  r.outside_fov_percent = percent(n_outside, n);
  const Vec3 to_centroid = target.centroid - eye;
  r.centroid_distance = to_centroid.norm();
  r.centroid_angle = r.centroid_distance > 0.0 ? angle_rad(to_centroid, gaze) : 0.0;
  return r;
}

VisibilityResult visibility(const VisibilityModel& model, VisibilityData& data, const VecX& q,
                            const std::string& component, const VisibilityOptions& options) {
  return visibility(model, data, q, target_from_obstacle(model, component, options.samples, options.seed), options);
}

std::vector<VisibilityResult> visibility_profile(const VisibilityModel& model, VisibilityData& data,
                                                 const std::vector<VecX>& path, const VisibilityTarget& target,
                                                 const VisibilityOptions& options) {
  std::vector<VisibilityResult> out;
  out.reserve(path.size());
  for (const VecX& q : path) out.push_back(visibility(model, data, q, target, options));
  return out;
}

}  // namespace manikin
