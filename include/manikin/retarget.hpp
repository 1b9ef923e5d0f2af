// Retargeting motion capture onto a member of the population: markers (or BVH joints) tied to
// points on the manikin's body parts by a mapping, weighted least-squares inverse kinematics
// per frame (as OpenSim's inverse kinematics: minimise sum_i w_i |p_i(q) - m_i|^2 over the
// chosen joints, limits respected), warm-started from the previous frame; a static frame
// scales the member's segment lengths to the subject; the joint angles carry over to another
// member. The mapping file's reader is in io (mocap_mapping.hpp); this layer takes it as data.
#pragma once

#include "manikin/anthropometry.hpp"
#include "manikin/mocap.hpp"
#include "manikin/robot.hpp"

#include <string>
#include <vector>

namespace manikin {

// One marker (or BVH joint) tied to a point fixed in a manikin frame.
struct MarkerPoint {
  std::string marker;          // label as the file names it; a subject prefix "Name:" in the
                               // file is ignored when matching
  std::string frame;           // a named manikin frame (manikin.hpp): r_shoulder, r_elbow, ...
  Vec3 offset = Vec3::Zero();  // m, in the frame's axes (at q = 0 the world's: x forward,
                               // y to the left, z up), for the mapping's reference stature
  double weight = 1.0;
  int line = 0;                // where the mapping file states it (0: built in)
};

// How the body's placement in the lab is found: kept (markers already in the manikin's world),
// a translation only, or a rigid motion (translation and rotation), per frame.
enum class RootFit { fixed, translation, free };
const char* to_string(RootFit r);

struct MarkerMapping {
  std::string name;
  std::string file;            // where it was read ("builtin:NAME" for a shipped one)
  // Lab axes to the manikin's (x forward, y left, z up): manikin axes = lab_to_world * lab.
  Mat3 lab_to_world = Mat3::Identity();
  double scale = 1.0;          // m per BVH unit (BVH files state none: the CMU skeleton's is
                               // 0.056444 m); bvh_as_markers(motion, scale) applies it. C3D
                               // and TRC files state their unit and ignore this.
  double reference_stature = 0.0;  // offsets are for this stature (m) and scale with the
                                   // member's; 0: offsets as written
  RootFit root = RootFit::free;
  std::string posture = "standing";  // the first frame's start and the joints not moved
                                     // (manikin_posture: standing, sitting)
  std::vector<std::string> joints;  // joints or groups the IK moves (manikin_joint_group names)
  std::vector<MarkerPoint> points;
  bool bvh = false;            // the markers are BVH joint names (bvh_as_markers)
};

// The recording's markers matched to the mapping's points.
struct MarkerBinding {
  std::vector<int> marker_of_point;   // per point: the trajectory's marker index, -1 missing
  std::vector<std::string> missing;   // mapped markers the file lacks
  std::vector<std::string> unused;    // the file's markers the mapping does not name
  int bound() const;                  // points with a marker
};
MarkerBinding bind_markers(const MarkerTrajectory& markers, const MarkerMapping& mapping);

// A BVH motion's joint and end-site positions as a marker trajectory (labels = joint names,
// end sites "<parent>_end"), in the file's unit times `scale` read as metres.
MarkerTrajectory bvh_as_markers(const BvhMotion& motion, double scale);
// The BVH unit (m per file unit) to read `motion` with: the mapping's scale when the skeleton
// is then a person's height (0.9 to 2.3 m at the first frame), else the usual unit (m, cm,
// mm, inch, CMU's 0.056444 m) that makes it one; `note` (may be null) says why it changed.
double bvh_scale(const BvhMotion& motion, const MarkerMapping& mapping, std::string* note = nullptr);

struct RetargetOptions {
  std::vector<int> dofs;       // the joints the IK moves (empty: the mapping's joints)
  int max_iterations = 40;     // Gauss-Newton iterations per frame
  double tolerance = 1e-6;     // stop when the largest update is below this (rad or m)
  double damping = 1e-4;       // Levenberg-Marquardt damping (m^2), also the step limit's guard
  // Gaps of at most this long (s) are bridged by linear interpolation between the samples
  // either side; longer ones are reported and the marker is left out of those frames.
  double max_gap = 0.25;
  int first_frame = 0;         // 0-based index of the first frame to retarget
  int frame_count = -1;        // -1: to the end
  VecX seed;                   // the first frame's starting posture (empty: the mapping's posture)
};

// A motion on a member: joint angles per frame, and how well the markers were met.
struct MocapMotion {
  std::string source;          // the recording
  std::string mapping;         // the mapping's name
  std::vector<int> dofs;       // the joints the IK moved
  std::vector<std::string> points;   // the mapping's markers, in mapping order
  std::vector<int> frames;           // the file's frame numbers
  std::vector<double> times;         // s from the first retargeted frame
  std::vector<VecX> postures;        // full posture (robot DOF count) per frame
  std::vector<Pose> roots;           // per frame: measured markers (manikin axes) -> robot world
  // [frame][point]: the measured marker in the robot's world (root applied; NaN when
  // missing), and its residual |p_i(q) - m_i| (m, NaN when missing).
  std::vector<std::vector<Vec3>> markers;
  std::vector<std::vector<double>> residuals;
  std::vector<double> rms;           // per frame, over the markers present (m)
  std::vector<int> iterations;       // per frame
  std::vector<std::string> warnings; // unused and missing markers, long gaps, frames left out
  int bridged_samples = 0;           // marker samples filled by interpolation
};

// The per-frame solver, reused from frame to frame (warm start). Not thread-safe: one per
// thread.
class MarkerIk {
 public:
  // `dofs` empty: the mapping's joints. Throws InputError for a frame the manikin lacks (at the
  // mapping point's line) or a joint name it does not know.
  MarkerIk(const Robot& robot, const MarkerMapping& mapping, const Member& member,
           const RetargetOptions& options = {});
  struct Solution {
    VecX q;                         // full posture
    Pose root = Pose::Identity();   // measured (manikin axes) -> robot world
    std::vector<double> residuals;  // per point, m; NaN when missing
    double rms = 0.0;               // m, over the points present; NaN when none
    int iterations = 0;
    int present = 0;                // points with a measurement
  };
  // One frame: `measured` per mapping point in manikin axes (lab_to_world applied),
  // NaN for a missing marker. Starts from the previous solution.
  const Solution& solve(const std::vector<Vec3>& measured);
  // Restart from this posture and placement (the next solve starts there).
  void reset(const VecX& q, const Pose& root);
  // Where each point sits on the body at posture q (robot world).
  std::vector<Vec3> model_points(const VecX& q) const;
  const std::vector<int>& dofs() const { return dofs_; }
  const Solution& last() const { return solution_; }

 private:
  const Robot* robot_;
  std::vector<int> dofs_;
  std::vector<int> point_frame_;
  std::vector<Vec3> point_offset_;
  std::vector<double> point_weight_;
  RootFit root_fit_;
  RetargetOptions options_;
  Solution solution_;
  bool has_root_ = false;
};

// The joints a mapping moves on this robot, as sorted dof indices (its `joints`, or the
// joints whose frames carry or lie above its points when it names none).
std::vector<int> mapping_dofs(const Robot& robot, const MarkerMapping& mapping);

// The recording on the member's manikin (make_manikin(member) placed as `robot` is): gaps
// bridged or reported, each frame solved from the last.
MocapMotion retarget(const MarkerTrajectory& recording, const MarkerMapping& mapping,
                     const Robot& robot, const Member& member, const RetargetOptions& options = {});

// Fitting the member to the subject, as OpenSim's scale tool does: the segment lengths that
// the mapping's points constrain (stature, upper arm, forearm, hand, shoulder breadth) scaled
// by least squares over the markers of one static frame, the rest predicted from the stature;
// then, with place_markers, each marker moved to where that frame puts it on the fitted body
// (the mapping's offsets are a first guess; the skin is the subject's).
struct MemberFit {
  Member member;
  MarkerMapping mapping;             // the mapping with the markers placed (or as given)
  std::vector<std::string> fitted;   // the measures fitted ("stature", "acromion_radiale", ...)
  double rms_before = 0.0;           // m, the static frame on the starting member
  double rms_after = 0.0;            // m, on the fitted member, before the markers are placed
  int static_frame = 0;
};
MemberFit fit_member(const MarkerTrajectory& recording, const MarkerMapping& mapping,
                     const Member& start, int static_frame = 0,
                     const RetargetOptions& options = {}, bool place_markers = true);

// The motion's joint angles on another robot of the same joint layout (another member):
// postures copied per frame, the roots kept, markers and residuals cleared (they belong to
// the subject's body).
MocapMotion carry_over(const MocapMotion& motion);

// The frame nearest to posture q over `dofs` (empty: the motion's dofs; Euclidean joint-space
// distance), searching frames [from, to).
int nearest_frame(const MocapMotion& motion, const VecX& q, int from = 0, int to = -1,
                  const std::vector<int>& dofs = {});

}  // namespace manikin
