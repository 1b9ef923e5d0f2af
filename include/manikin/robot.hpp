// A robot (or later a manikin): a kinematic model plus the collision geometry of its links.
#pragma once

#include "manikin/kinematics.hpp"

#include <string>
#include <vector>

namespace manikin {

// The solid of one link, fixed in one frame of the kinematic model.
struct LinkShape {
  enum class Kind { capsule, box, sphere };
  std::string name;
  int frame = 0;          // the frame this shape moves with
  Kind kind = Kind::capsule;
  // capsule: the segment a-b in the frame, radius; sphere: centre a, radius;
  // box: centre a, full sizes `size`, axes along the frame's axes.
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
  Vec3 size = Vec3::Zero();

  // Largest distance from the frame origin to any point of the shape.
  double extent() const;
};

struct Robot {
  std::string name;
  KinematicModel model;
  std::vector<LinkShape> links;
  VecX neutral;                  // a default start posture
  bool planar = false;           // all motion in the base x-y plane (pictures draw one view)
  // Pairs of links allowed to touch (adjacent links share a joint); filled by the presets.
  std::vector<std::pair<int, int>> allowed_contacts;
};

// The design paper's planar SCARA: three revolute joints about z, link lengths l1..l3 (m),
// each link a box of the given width (in the plane) and thickness (along z).
Robot make_scara3r(double l1, double l2, double l3, double width, double thickness);

// The design paper's 3-DOF arm (ergonomics-facts.md section 7): shoulder 2 DOF (theta1 about
// the vertical, theta2 after alpha = pi/2), elbow 1 DOF, then the hand frame. Upper arm and
// forearm lengths in m, links as capsules of the given radius.
Robot make_arm3dof(double upper_arm, double forearm, double radius);

// A robot from a user's MDH table: one capsule from each frame's antecedent origin to the
// frame's origin wherever the two are apart.
Robot make_from_mdh(std::vector<MdhJoint> joints, double link_radius, int end_effector = -1,
                    Pose base = Pose::Identity());

}  // namespace manikin
