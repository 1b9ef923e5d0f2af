// Modified Denavit-Hartenberg kinematics (Khalil-Kleinfinger), as a tree of frames.
//
// Frame j is placed relative to its antecedent a(j) by
//     T_{a(j),j} = Rot(x, alpha_j) Trans(x, d_j) Rot(z, theta_j) Trans(z, r_j)
// A revolute joint adds q to theta_j, a prismatic joint adds q to r_j; a fixed frame (a tool,
// a hand frame, an eye) has no variable. The joint axis of frame j is its own z axis.
//
// Model/Data split: KinematicModel is immutable once built; KinematicData holds everything a
// computation writes, one per thread. forward_kinematics allocates nothing.
#pragma once

#include "manikin/core.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace manikin {

enum class JointType { revolute, prismatic, fixed };

// One row of an MDH table. Indices are 0-based here; -1 names the base frame (the
// convention's frame 0). Angles in rad, lengths in m.
struct MdhJoint {
  std::string name;
  int antecedent = -1;
  JointType type = JointType::revolute;
  double alpha = 0.0;
  double d = 0.0;
  double theta = 0.0;  // constant part of theta (offset) for revolute, the angle for others
  double r = 0.0;      // constant part of r (offset) for prismatic, the length for others
  double lower = -pi;  // joint limits on q (rad or m); ignored for fixed frames
  double upper = pi;
};

class KinematicModel {
 public:
  KinematicModel() = default;
  // Checks the table (antecedents precede their children, limits ordered, names unique)
  // and throws std::invalid_argument with the row at fault otherwise.
  KinematicModel(std::vector<MdhJoint> joints, Pose base = Pose::Identity(),
                 int end_effector = -1 /* -1: the last frame */);

  int num_frames() const { return static_cast<int>(joints_.size()); }
  int num_dof() const { return static_cast<int>(dof_frame_.size()); }
  const MdhJoint& joint(int frame) const { return joints_[frame]; }
  const std::vector<MdhJoint>& joints() const { return joints_; }
  const Pose& base() const { return base_; }
  const Frame& base_frame() const { return base_frame_; }
  int end_effector() const { return end_effector_; }
  // `frame`, or the end effector (the last frame when none is named) when frame is -1: the one
  // place that resolves "the default end effector".
  int frame_or_end_effector(int frame) const {
    if (frame >= 0) return frame;
    return end_effector_ >= 0 ? end_effector_ : num_frames() - 1;
  }
  int dof_of_frame(int frame) const { return frame_dof_[frame]; }   // -1 for fixed frames
  int frame_of_dof(int dof) const { return dof_frame_[dof]; }
  int frame_index(const std::string& name) const;                   // -1 when absent
  // The degree of freedom of the joint called `name` (0-based), -1 when there is none (no
  // such frame, or a fixed one); and every DOF's joint name, in DOF order.
  int dof_index(const std::string& name) const;
  std::vector<std::string> dof_names() const;
  const VecX& lower_limits() const { return lower_; }
  const VecX& upper_limits() const { return upper_; }
  bool within_limits(const VecX& q) const;
  // True when frame `ancestor` lies on the path from the base to `frame` (or equals it).
  bool is_ancestor(int ancestor, int frame) const;
  // Length of the constant offset of frame j from its antecedent: sqrt(d^2 + r^2) (the
  // variable part of a prismatic joint is not included).
  double offset_length(int frame) const;

  // Precomputed per frame, used by forward_kinematics.
  struct Row {
    double ca, sa, d, theta, r;
    int antecedent, dof;
    JointType type;
  };
  const std::vector<Row>& rows() const { return rows_; }
  // Unique per constructed table (copies share it: they are the same table); 0 for a default
  // model. What a KinematicData's kept frames belong to.
  std::uint64_t id() const { return id_; }

 private:
  std::vector<MdhJoint> joints_;
  std::vector<Row> rows_;
  Pose base_ = Pose::Identity();
  Frame base_frame_;
  int end_effector_ = -1;
  std::vector<int> frame_dof_, dof_frame_;
  VecX lower_, upper_;
  std::uint64_t id_ = 0;
};

struct KinematicData {
  KinematicData() = default;
  explicit KinematicData(const KinematicModel& model);
  std::vector<Frame> frames;  // world pose of every frame after forward_kinematics
  VecX cos_theta, sin_theta;  // scratch, one per frame
  // The posture of the last forward_kinematics and the model it was for: the next call
  // recomputes only the frames at or below a joint whose value changed (bit for bit).
  VecX last_q;
  std::uint64_t last_model = 0;
  std::vector<char> dirty;    // scratch, one per frame
  std::vector<int> recompute; // scratch: the frames to recompute, in order
};

// World pose of every frame at posture q (size num_dof()). Frames whose joint and ancestors'
// joints have bit-for-bit the values of the previous call with the same data and model keep
// their poses (they are what a full computation would give: the same operations on the same
// numbers); the others are computed as usual. A planner that moves a few joints of 28 pays for
// those only.
void forward_kinematics(const KinematicModel& model, KinematicData& data, const VecX& q);

// The world pose of `frame` alone at posture q: only the frames on its path from the base are
// computed, by the very operations of forward_kinematics (the same bits). data's other frames
// are left stale, so its next forward_kinematics computes every frame. For a loop that needs
// one frame (the replay's hand), a third of the work on the manikin.
const Frame& frame_pose(const KinematicModel& model, KinematicData& data, const VecX& q, int frame);

// Geometric Jacobian (6 x num_dof: linear velocity rows 0-2, angular 3-5, world axes) of the
// point `point_in_frame` fixed in `frame`, from the frames of the last forward_kinematics.
void frame_jacobian(const KinematicModel& model, const KinematicData& data, int frame,
                    Eigen::Ref<MatX> J, const Vec3& point_in_frame = Vec3::Zero());

// The elementary MDH transform of one row at joint value q (q ignored for fixed frames).
Pose mdh_transform(const MdhJoint& joint, double q);

// The constant MDH parameters of a row (alpha, d, theta, r).
struct MdhParameters {
  double alpha = 0.0, d = 0.0, theta = 0.0, r = 0.0;
};
// A rigid transform T as MDH rows whose product is T: one row where T has the MDH form (the
// antecedent's x axis is a common normal of the two z axes), else two: Rot(z, theta1)
// Trans(z, r1), along the antecedent's z to the common normal of the two z axes, then a full
// row. Every rigid transform is such a product (the common-normal construction of Denavit and
// Hartenberg); URDF's joint origins become frames this way (io/urdf.cpp). The product equals T
// to rounding (about 1e-15).
std::vector<MdhParameters> mdh_decompose(const Pose& T);

// Sine and cosine of n angles at once. Hand-written because neither the C library nor Eigen
// offers a batched double sincos on plain SSE2; accurate to about 1 ulp for |x| < 1e5
// (tests/test_kinematics.cpp checks it against std::sin/std::cos).
void sincos_batch(const double* x, double* s, double* c, int n);

// Damped least-squares inverse kinematics for the position (and optionally orientation) of a
// frame, respecting joint limits by clamping. Returns true when within tolerance.
struct IkOptions {
  double tolerance = 1e-4;      // m
  int max_iterations = 200;
  double damping = 1e-2;
  bool orientation = false;
  double orientation_weight = 0.1;  // m per rad
};
struct IkResult {
  VecX q;
  bool converged = false;
  double error = 0.0;  // position error (m) at the end
  int iterations = 0;
};
IkResult solve_ik(const KinematicModel& model, KinematicData& data, int frame, const Vec3& target,
                  const VecX& seed, const IkOptions& options = {},
                  const Mat3* target_rotation = nullptr, const std::vector<int>* active_dofs = nullptr);

}  // namespace manikin
