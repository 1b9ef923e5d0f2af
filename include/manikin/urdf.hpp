// URDF robots (ROS's Unified Robot Description Format) read through Debian's urdfdom and turned
// into a manikin `Robot`: the kinematic tree as MDH frames, the links' collision geometry as
// link shapes, their inertials as mass properties. docs/urdf.md describes the mapping.
//
// Frames. Every URDF link becomes a frame with the link's own name and axes, so a target, an
// end effector or a shape given in a link's frame means what it means in the URDF. A moving
// joint becomes a frame named after the joint whose z axis is the joint's axis (MDH moves
// about or along z): its constant part is the joint's origin turned so that z lies along the
// axis, written as one MDH row where it has that form and otherwise as a fixed row
// "<joint>.origin" before it (mdh_decompose, kinematics.hpp); the child link's frame follows
// as a fixed frame that turns the axes back (plus "<link>.align" when one row cannot). A fixed
// joint places its child link's frame directly. A link and a joint of the same name: the link's
// frame is called "<link>.link".
//
// Geometry. Boxes, spheres and cylinders of <collision> elements (a link without any uses its
// <visual> ones); a box or cylinder turned within its link gets a fixed frame of its own
// ("<link>.collision<k>"). A cylinder collides as the smaller of the capsule and the box that
// contain it; a mesh (any format Assimp reads; package:// and file:// names resolved, see
// docs/urdf.md) as the capsule along its principal axis that contains every vertex. All are
// conservative: a collision-free answer holds for the real link.
#pragma once

#include "manikin/robot.hpp"
#include "manikin/scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace manikin {

struct UrdfOptions {
  std::string end_effector;          // a link's name; empty: the only leaf link (error if several)
  Pose base = Pose::Identity();      // where the URDF's root link stands in the world (m)
  // false: a URDF with several leaf links and no end effector named is read anyway (a robot
  // placed as an obstacle needs none); its model's end effector is then the last frame.
  bool require_end_effector = true;
};

struct UrdfRobot {
  Robot robot;
  std::string root_link;
  // Every link's frame in the kinematic model (-1 for the root link: the model's base).
  std::vector<std::pair<std::string, int>> link_frames;
  // The root link's solids (in the root link's frame): they do not move, so they are not link
  // shapes of the robot; robot_obstacles places them with the others.
  std::vector<Obstacle> base_obstacles;
  // How each link's geometry was taken (a mesh as a capsule of radius r, ...), for reports.
  std::vector<std::string> notes;
  int frame_of_link(const std::string& link) const;  // -2 when there is no such link
};

// Reads a URDF file (regular file, at most kMaxUrdfBytes or MANIKIN_LIMIT_URDF_BYTES). Errors
// are InputError with the URDF's file, line and column where the fault lies: XML that does not
// parse, what urdfdom rejects (its message), joint types that a manikin model cannot hold
// (floating, planar, mimic), a mesh that cannot be read, an unknown end-effector link.
UrdfRobot load_urdf(const std::string& path, const UrdfOptions& options = {});
// The same from text; `file` names it in messages and resolves relative mesh paths.
UrdfRobot parse_urdf(const std::string& text, const std::string& file, const UrdfOptions& options = {});

// The robot at posture q as scene obstacles (a cobot beside the manikin): every link shape
// placed by forward kinematics (boxes as boxes, spheres, capsules as convex capsules), and the
// root link's solids, each named "<prefix><shape>". Throws std::invalid_argument when q has
// the wrong size or lies outside the limits.
std::vector<Obstacle> robot_obstacles(const UrdfRobot& urdf, const VecX& q, const std::string& prefix);

inline constexpr std::uintmax_t kMaxUrdfBytes = 64u << 20;  // URDF_BYTES: a URDF's XML text

}  // namespace manikin
