// Visibility of a component from the manikin's eyes: the share of sample points on the
// component's surface that lie inside a cone around the gaze and that the eyes can see, by ray
// casting against the scene and the manikin's own body (Embree). docs/visibility.md has the
// definitions and the measured cost. Angles in rad, lengths in m.
//
// Scene, Model and Data, as for collision: VisibilityScene is the obstacles' geometry in one
// Embree scene, committed once per design and shared, read-only, by every member's
// VisibilityModel and every thread; VisibilityModel is one robot looking into that scene
// (immutable: which body parts are capsules and which boxes); VisibilityData is a thread's
// workspace (its kinematic frames and the body parts at its last posture, as a second Embree
// scene that instances the shared one). Nothing a query does, and nothing building a
// VisibilityData does, writes to a VisibilityScene or a VisibilityModel. Embree stays behind
// this header (pimpl).
//
// Each sample point p (with its outward unit normal n, when known) of the component is put in
// one class of occlusion, and, independently, in one class of angle:
//   occlusion  clear       nothing lies on the segment eye -> p (ends epsilon short of p);
//              back_face   the point faces away from the eye ((eye - p) . n <= 0, unless the
//                          options say two-sided), or the first thing the segment meets is the
//                          component itself, more than epsilon before p (the front of a solid);
//              scene       the first thing the segment meets is another obstacle;
//              body        the first thing it meets is one of the robot's body parts (those
//                          not excluded; the head is excluded by default: the eyes are in it).
//   angle      the angle between the gaze (+x of the eyes frame) and p - eye: optimal when
//              <= optimal_cone, acceptable when <= acceptable_cone, else outside the field of
//              view.
// Every sample is cast, whatever its angle, so the occlusion shares sum to 100 % and the angle
// shares sum to 100 %. Visible (optimal / acceptable) = clear and within that cone.
#pragma once

#include "manikin/robot.hpp"
#include "manikin/scene.hpp"

#include <memory>
#include <string>
#include <vector>

namespace manikin {

// ---- sampling a component's surface ------------------------------------------------------

struct SurfaceSample {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  // outward unit normal (the triangle's, by its winding)
};

// `count` points uniformly distributed over the obstacle's surface in world coordinates,
// deterministic for a given seed (its own generator arithmetic on std::mt19937_64, so the same
// on every platform). Boxes and meshes: the triangles of obstacle_triangles(), each picked with
// a probability proportional to its area (stratified: the i-th sample picks along the area's
// cumulative sum at (i + u_i) / count, so triangle counts are within two of count x area
// share), then a uniform point inside it. Normals follow the winding ((b - a) x (c - a),
// outward for boxes, prisms and well-formed CAD meshes). Spheres: uniform on the exact sphere,
// radial normals. Zero-area triangles get no samples; throws std::invalid_argument when count
// < 1 or the surface has no area.
std::vector<SurfaceSample> sample_surface(const Obstacle& obstacle, int count, unsigned seed);
// The points of sample_surface.
std::vector<Vec3> surface_samples(const Obstacle& obstacle, int count, unsigned seed);

// What is looked at: points, optionally their normals, and the obstacle they lie on.
struct VisibilityTarget {
  std::string name;             // for reports
  std::vector<Vec3> points;
  std::vector<Vec3> normals;    // empty, or one outward unit normal per point
  int obstacle = -1;            // index in the scene of the component (self-occlusion), or -1
  Vec3 centroid = Vec3::Zero(); // the surface's area-weighted centroid (points' mean if none)
};

// Forward declaration: the model is below.
class VisibilityModel;

// The component named `name` in the model's scene, sampled as sample_surface does. Throws
// InputError when no obstacle has that name (the first one with it is used).
VisibilityTarget target_from_obstacle(const VisibilityModel& model, const std::string& name,
                                      int count = 500, unsigned seed = 1);
// A given point set (normals optional; `obstacle` the scene index they lie on, or -1: then a
// hit on any obstacle counts as the scene's). The centroid is the points' mean.
VisibilityTarget target_from_points(std::vector<Vec3> points, std::vector<Vec3> normals = {},
                                    int obstacle = -1, std::string name = "points");

// ---- the shared scene, the model and a thread's workspace --------------------------------

// The scene's obstacles in Embree, built once and shared, read-only, by every VisibilityModel
// made on it (every member of a population, every thread). Boxes and meshes become triangle
// geometries (one per obstacle), spheres exact spheres (one user geometry); committed once.
class VisibilityScene {
 public:
  explicit VisibilityScene(Scene scene);
  ~VisibilityScene();
  VisibilityScene(const VisibilityScene&) = delete;
  VisibilityScene& operator=(const VisibilityScene&) = delete;

  const Scene& scene() const { return scene_; }
  int obstacle_index(const std::string& name) const;  // -1 when absent
  long long triangle_count() const;                   // scene triangles in Embree

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  Scene scene_;
  std::unique_ptr<Impl> impl_;
};

std::shared_ptr<const VisibilityScene> make_visibility_scene(Scene scene);

class VisibilityModel {
 public:
  // Builds the scene's Embree geometry for this model alone.
  VisibilityModel(Robot robot, Scene scene);
  // On a shared scene (not null): every answer is the one the constructor above gives for the
  // same scene. The robot's capsule and sphere links become exact capsules, its box links 12
  // triangles each, placed per posture in VisibilityData.
  VisibilityModel(Robot robot, std::shared_ptr<const VisibilityScene> scene);
  ~VisibilityModel();
  VisibilityModel(const VisibilityModel&) = delete;
  VisibilityModel& operator=(const VisibilityModel&) = delete;

  const Robot& robot() const { return robot_; }
  const Scene& scene() const { return scene_->scene(); }
  const std::shared_ptr<const VisibilityScene>& visibility_scene() const { return scene_; }
  int obstacle_index(const std::string& name) const { return scene_->obstacle_index(name); }
  long long triangle_count() const { return scene_->triangle_count(); }

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  Robot robot_;
  std::shared_ptr<const VisibilityScene> scene_;
  std::unique_ptr<Impl> impl_;
};

// A thread's workspace; it must not outlive its model (it instances the model's scene). Made
// in any thread at any time: it only reads the model and the shared scene.
class VisibilityData {
 public:
  explicit VisibilityData(const VisibilityModel& model);
  ~VisibilityData();
  VisibilityData(VisibilityData&&) noexcept;
  VisibilityData& operator=(VisibilityData&&) noexcept;

  KinematicData kin;      // frames of the last posture
  long long commits = 0;  // how many postures were committed to Embree (a repeat is not)
  long long rays = 0;     // rays cast so far

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// ---- the measure -------------------------------------------------------------------------

struct VisibilityOptions {
  double optimal_cone = 15.0 * pi / 180.0;     // rad, half-angle of the optimal cone around the gaze
  double acceptable_cone = 30.0 * pi / 180.0;  // rad, half-angle of the acceptable cone (the field of view)
  std::string eyes_frame = "eyes";  // its origin is the eye point, its +x axis the gaze
  // Body parts (Robot::links names) that do not occlude; names the robot lacks are ignored.
  std::vector<std::string> exclude_links = {"head"};
  bool body_occludes = true;     // false: the robot's body is ignored altogether
  bool two_sided = false;        // true: no normal test (open meshes seen from both sides)
  double epsilon = 1e-4;         // m: hits this close before a sample point do not count
  bool per_sample = false;       // fill VisibilityResult::sample_class / sample_angle
  // For the overload that names the component: how many points, and the seed.
  int samples = 500;
  unsigned seed = 1;
};

enum class SampleOcclusion : unsigned char { clear, back_face, scene, body };

struct VisibilityResult {
  std::string target;
  int samples = 0;
  // Shares of the samples, in percent (0..100).
  double optimal_percent = 0;     // clear and within optimal_cone of the gaze
  double acceptable_percent = 0;  // clear and within acceptable_cone (includes the optimal ones)
  double clear_percent = 0;       // clear, at any angle
  double occluded_scene_percent = 0;
  double occluded_body_percent = 0;
  double back_face_percent = 0;   // hidden by the component itself
  double outside_fov_percent = 0; // beyond acceptable_cone, occluded or not
  double centroid_angle = 0;      // rad, the target's centroid from the gaze
  double centroid_distance = 0;   // m, eye to centroid
  Vec3 eye = Vec3::Zero();
  Vec3 gaze = Vec3::UnitX();
  // With VisibilityOptions::per_sample: per point, its occlusion class and angle (rad).
  std::vector<SampleOcclusion> sample_class;
  std::vector<double> sample_angle;
};

// Visibility of `target` at posture q. Places the body parts at q (forward kinematics and one
// Embree commit, skipped when q is bitwise the posture of the last call with this data).
// Throws InputError when the robot has no frame named options.eyes_frame, std::invalid_argument
// when q has the wrong size, normals the wrong count, or the cones are not 0 <= optimal <=
// acceptable <= pi.
VisibilityResult visibility(const VisibilityModel& model, VisibilityData& data, const VecX& q,
                            const VisibilityTarget& target, const VisibilityOptions& options = {});
// The same for the obstacle named `component`, sampled with options.samples and options.seed.
VisibilityResult visibility(const VisibilityModel& model, VisibilityData& data, const VecX& q,
                            const std::string& component, const VisibilityOptions& options = {});

// Per frame of a trajectory (one result per posture, in order; the working posture is the
// last).
std::vector<VisibilityResult> visibility_profile(const VisibilityModel& model, VisibilityData& data,
                                                 const std::vector<VecX>& path,
                                                 const VisibilityTarget& target,
                                                 const VisibilityOptions& options = {});

}  // namespace manikin
