// The physics layer: a MuJoCo model (MJCF) of a robot or manikin in its scene, timed
// trajectories along planned paths, joint torques by inverse dynamics, and a physical replay.
// docs/physics.md describes the mapping and the definitions.
//
// MuJoCo stays behind src/physics/physics.cpp (pimpl): this header includes none of its
// headers. make_mjcf and time_path need no MuJoCo at all.
//
// Frames: every frame j of the robot's KinematicModel is one MuJoCo body named after it, whose
// frame equals ours at every posture (pos/quat hold the constant part
// Rot(x,alpha) Trans(x,d) Rot(z,theta) Trans(z,r), a revolute frame has a hinge along its own
// z axis through its origin, a prismatic frame a slide along z, a fixed frame no joint); the
// base pose is a body "base" (renamed if a frame takes that name) in the world body.
// Joint torques are in the robot's DOF order (KinematicModel::frame_of_dof), N m (N for
// prismatic joints), positive in the joint's positive direction: what the actuators (the
// muscles) must apply.
#pragma once

#include "manikin/robot.hpp"
#include "manikin/scene.hpp"

#include <memory>
#include <string>
#include <vector>

namespace manikin {


// ---- MJCF -------------------------------------------------------------------------------

struct MjcfOptions {
  std::string model_name;          // <mujoco model=...>; empty: the robot's name
  double timestep = 0.001;         // s, <option timestep>
  Vec3 gravity = Vec3(0, 0, -9.81);
  std::string integrator = "Euler";  // Euler | RK4 | implicit (MuJoCo 2.2)
  // Collisions. Robot geoms collide with the scene (contype 1 / conaffinity 2 against the
  // scene's 2 / 1). With self_collision they also collide with each other, except the pairs
  // of Robot::allowed_contacts (<contact><exclude>) and parts in one body.
  bool self_collision = false;
  // MuJoCo rejects a body with a joint whose mass or inertia is below mjMINVAL (1e-15); such
  // bodies (the intermediate frames of a 3-DOF joint, a frame without a link) get this mass
  // at their origin and this isotropic inertia, and every body with mass gets principal
  // moments of at least min_inertia. With the defaults a torque moves by at most
  // 1e-8 kg g per metre of lever per such body: under 3e-6 N m for the manikin's 28.
  double min_mass = 1e-8;          // kg
  double min_inertia = 1e-12;      // kg m^2
  // For opening the model in MuJoCo's viewer (write_mjcf_files sets them): a position servo
  // per joint (gain servo_kp, N m/rad or N/m, control range = the joint's range), joint
  // damping, and a keyframe "start" (qpos, and ctrl when there are servos).
  bool actuators = false;
  double servo_kp = 200.0;
  double joint_damping = 0.0;      // N m s/rad (N s/m)
  VecX keyframe;                   // empty: none
  // Scene meshes. MuJoCo 2.2 collides a mesh geom as its convex hull, where the planner (FCL)
  // collides with the triangles themselves. mesh_collision says what a mesh that is not
  // known to be convex (Obstacle::convex) becomes:
  //   triangles (the default): one static geom per triangle, a prism mesh_thickness thick
  //     centred on it, so that MuJoCo meets the same surface as the planner (a concave part,
  //     a shelf, keeps its opening); the geoms are named OBSTACLE/k (k the triangle's index)
  //     and contacts report the obstacle's name. A mesh of more than max_triangle_pieces
  //     triangles stays whole (its hull): MuJoCo 2.2 tests every geom of the world body
  //     against every robot part near it, so thousands of pieces slow the replay down
  //     (the kitchen's 4740-triangle mug as pieces: 1.7 ms per step instead of 0.07);
  //   convex_hull: one mesh geom, which MuJoCo fills to its convex hull (fewer geoms, a
  //     fuller solid than the planner's).
  // Meshes written whole (convex ones, or all with convex_hull) are inline
  // <mesh vertex=... face=...> assets, or with mesh_files <mesh file="meshes/NAME.stl">
  // (mjcf_mesh_files gives the files' contents). MuJoCo 2.2 rejects a mesh whose vertices
  // lie in a plane (its hull is flat): such a mesh is written as two copies of itself
  // mesh_thickness apart, a thin slab.
  enum class MeshCollision { triangles, convex_hull };
  MeshCollision mesh_collision = MeshCollision::triangles;
  int max_triangle_pieces = 1000;
  bool mesh_files = false;
  double mesh_thickness = 1e-3;    // m
  // Triangle pieces near a motion only: a piece whose prism's bounding box meets none of these
  // boxes (world frame) is left out; the pieces kept keep their names and their order. Empty:
  // every piece. The evaluation's replay writes only the pieces near the robot's swept links
  // (MuJoCo 2.2 tests every geom of the world body against every robot body at every step)
  // and checks that the replayed motion stayed near them (ReplayResult::link_bounds).
  std::vector<Eigen::AlignedBox3d> pieces_near;
};

// The model as MJCF text (MuJoCo 2.2). The robot's mass properties are Robot::inertia (or, when
// it is empty, solid_link_inertia of its links); every link becomes a collision geom (capsule,
// box or sphere) named after it, every obstacle static geoms of the world body (box, sphere,
// mesh: see MjcfOptions::mesh_collision, MuJoCo colliding meshes as their convex hulls).
// Sites: one at the end-effector frame (named after the frame), and at the frames "r_hand",
// "l_hand" and "eyes" when the robot has them.
std::string make_mjcf(const Robot& robot, const Scene& scene, const MjcfOptions& options = {});

// The files that go with make_mjcf(..., mesh_files = true): (path relative to the XML, bytes),
// one binary STL per scene mesh written whole.
std::vector<std::pair<std::string, std::string>> mjcf_mesh_files(const Scene& scene,
                                                                 const MjcfOptions& options);

// ---- timed trajectories -----------------------------------------------------------------

// How a path's waypoints are timed (docs/physics.md). Both are exactly
// q0 + (q1 - q0) s(t / T), s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, on a straight path.
//   rest_at_waypoints (the default): a minimum-jerk move from rest to rest along every segment
//     (straight in joint space, so the motion stays on the planned path, which the planner's
//     dense check has cleared), each segment taking a time proportional to the square root
//     of its joint-space length (every segment then has the same peak acceleration); runs of
//     collinear segments are merged into one first. A path that turns a corner must stop
//     there to stay on it; SOO's staircases turn at most waypoints.
//   through_waypoints: the minimum-jerk trajectory through the waypoints (the quintic spline
//     with continuous velocity, acceleration, jerk and snap that minimises the integral of
//     squared jerk), at rest at both ends only; the waypoints' times come from the
//     minimum-jerk time-scaling of the joint-space arc length. Smoother, but between the
//     waypoints it leaves the planned path (it rounds the staircase's corners; in the office
//     example the hand then dips up to 1.6 mm into the desk), so check it before trusting it.
enum class TimingMode { rest_at_waypoints, through_waypoints };

struct TimingOptions {
  TimingMode mode = TimingMode::rest_at_waypoints;
  double dt = 0.01;                // s between samples
  // Waypoints within this joint-space distance (rad; Euclidean, prismatic joints in m) of
  // the polyline through the others are dropped first (Douglas-Peucker); exactly collinear
  // and repeated waypoints always are. 0 keeps every corner of the path.
  double simplify_tolerance = 0.0;
};

struct TimedTrajectory {
  TimingMode mode = TimingMode::rest_at_waypoints;
  double duration = 0.0;                 // s
  // The waypoints kept (first = start, last = goal), their times and the velocity and
  // acceleration there; between them each joint follows the quintic they define.
  std::vector<double> knot_time;
  std::vector<VecX> knot_q, knot_qd, knot_qdd;
  // Samples every dt from 0, the last exactly at `duration`.
  std::vector<double> time;
  std::vector<VecX> q, qd, qdd;

  int num_dof() const { return knot_q.empty() ? 0 : static_cast<int>(knot_q.front().size()); }
  // Position, velocity and acceleration at time t (clamped to [0, duration]).
  void evaluate(double t, VecX& q, VecX& qd, VecX& qdd) const;
};

// Times a joint-space path (at least one posture) over `duration` s (> 0). Throws
// std::invalid_argument on an empty path, a non-positive duration or dt, or postures of
// different sizes.
TimedTrajectory time_path(const std::vector<VecX>& path, double duration, const TimingOptions& options = {});

// ---- MuJoCo model and data --------------------------------------------------------------

// A load at the hand (or at any frame): a force in world axes and/or a carried mass, a point
// mass at `point`: its weight and its inertial force m (g - a), a the point's acceleration,
// act on the frame.
struct HandLoad {
  int frame = -1;                  // -1: the end effector
  Vec3 point = Vec3::Zero();       // in the frame
  Vec3 force = Vec3::Zero();       // N, world axes, applied to the robot
  double mass = 0.0;               // kg
};

// Built once from a robot and a scene through its MJCF (make_mjcf, loaded from memory);
// immutable afterwards. Every computation writes into a PhysicsData that one thread owns.
class PhysicsModel {
 public:
  // Throws std::invalid_argument with MuJoCo's message when MuJoCo rejects the model.
  PhysicsModel(const Robot& robot, const Scene& scene = {}, const MjcfOptions& options = {});
  ~PhysicsModel();
  PhysicsModel(PhysicsModel&&) noexcept;
  PhysicsModel& operator=(PhysicsModel&&) noexcept;

  const Robot& robot() const;
  const std::string& mjcf() const;       // the text it was built from
  int num_dof() const;
  double timestep() const;               // s
  Vec3 gravity() const;
  double total_mass() const;             // kg, MuJoCo's sum over the bodies
  // What the MuJoCo geom with this id stands for: its link's or obstacle's name (a triangle
  // piece OBSTACLE/k answers OBSTACLE).
  std::string geom_name(int geom) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class PhysicsData {
 public:
  explicit PhysicsData(const PhysicsModel& model);
  ~PhysicsData();
  PhysicsData(PhysicsData&&) noexcept;
  PhysicsData& operator=(PhysicsData&&) noexcept;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// MuJoCo's world pose of every frame of the robot at posture q (mj_kinematics: body xpos,
// xmat), indexed as the KinematicModel's frames.
std::vector<Frame> physics_frames(const PhysicsModel& model, PhysicsData& data, const VecX& q);

// Joint torques by inverse dynamics (mj_inverse: M(q) qdd + bias(q, qd), gravity included;
// no contact or limit forces), minus what the load applies: tau = mj_inverse - J^T F with J
// the load point's translational Jacobian and F the load's force (mj_inverse ignores
// xfrc_applied and qfrc_applied, so the load is added here).
VecX inverse_dynamics(const PhysicsModel& model, PhysicsData& data, const VecX& q, const VecX& qd,
                      const VecX& qdd, const HandLoad& load = {});
// The static case: the torques that hold posture q against gravity and the load.
VecX gravity_torques(const PhysicsModel& model, PhysicsData& data, const VecX& q, const HandLoad& load = {});

// Joint torques over a timed trajectory, at its samples.
struct TorqueProfile {
  std::vector<std::string> joints;  // the DOFs' names
  std::vector<double> time;         // s
  std::vector<VecX> torque;         // one per sample, num_dof each
  VecX peak() const;                // largest |torque| per DOF
};
TorqueProfile inverse_dynamics(const PhysicsModel& model, PhysicsData& data, const TimedTrajectory& trajectory,
                               const HandLoad& load = {});

// ---- physical replay --------------------------------------------------------------------

// Replays a timed trajectory in MuJoCo's forward simulation (mj_step at the model's timestep,
// contacts and joint limits active), from its first posture at rest, the load applied as an
// external force on the hand (xfrc_applied).
//   computed_torque: tau = ID(q, qd, qdd_ref + kp e + kd e') (the load compensated), with
//     kp = w^2, kd = 2 zeta w, w = 2 pi frequency: the error obeys e'' + kd e' + kp e = 0
//     while nothing touches;
//   pd: tau = ID(q_ref, qd_ref, qdd_ref) + diag(M(q_ref)) (kp e + kd e') (feed-forward plus
//     a PD whose gains scale with each joint's own inertia).
// e = q_ref - q. The torques go into qfrc_applied; the model has no actuators.
struct ReplayOptions {
  enum class Control { computed_torque, pd };
  Control control = Control::computed_torque;
  double frequency = 10.0;         // Hz, closed-loop natural frequency
  double damping_ratio = 1.0;
  HandLoad load;
  double hold = 0.0;               // s simulated after the end, holding the last posture
  bool record = true;              // keep q and the torques at every step
  bool link_bounds = true;         // the box each link swept (ReplayResult::link_bounds); without,
                                   // only the hand's frames are computed at each step
};

// A contact between two geoms during the replay, one record per pair.
struct ReplayContact {
  std::string robot_geom;          // the robot's part (a link name)
  std::string other_geom;          // the obstacle's name or, with self-collision, a part
  bool with_scene = true;
  double first_time = 0.0, last_time = 0.0;  // s
  double max_penetration = 0.0;    // m (0 for a touch)
  int steps = 0;                   // simulation steps in contact
};

struct ReplayResult {
  int steps = 0;
  double max_joint_error = 0.0;    // rad (m): max over time and DOFs of |q_ref - q|
  double rms_joint_error = 0.0;    // RMS over time and DOFs
  double max_hand_error = 0.0;     // m: the hand (end effector, or the load's frame) against
  double rms_hand_error = 0.0;     //    our forward kinematics at q_ref
  std::vector<ReplayContact> contacts;
  bool in_contact() const { return !contacts.empty(); }
  // MuJoCo's warnings (e.g. "bad qacc: simulation reset") by name, empty when none.
  std::vector<std::string> warnings;
  // The box each link's shape (Robot::links, in order) swept over the replayed motion: the
  // states the controller read, by our forward kinematics (empty boxes without
  // ReplayOptions::link_bounds).
  std::vector<Eigen::AlignedBox3d> link_bounds;
  std::vector<double> time;        // with `record`: every step, the state (q, qd) the
  std::vector<VecX> q, qd, torque; // controller read and the torques it applied
};

ReplayResult replay(const PhysicsModel& model, PhysicsData& data, const TimedTrajectory& trajectory,
                    const ReplayOptions& options = {});

// Whether the MJCF writes this obstacle as triangle pieces (MjcfOptions::mesh_collision).
bool written_as_triangles(const Obstacle& o, const MjcfOptions& options = {});

// The world-frame bounding box of each of the robot's link shapes (Robot::links, in order)
// over the postures, grown by `margin` (m) on every side.
std::vector<Eigen::AlignedBox3d> swept_link_bounds(const Robot& robot, const std::vector<VecX>& postures,
                                                   double margin = 0.0);
// Grows `boxes` (one per link, as swept_link_bounds) by the link shapes at the frames of `kin`.
void grow_link_bounds(const Robot& robot, const KinematicData& kin, std::vector<Eigen::AlignedBox3d>& boxes);

}  // namespace manikin
