// Joint discomfort of a posture: how far each joint is from its comfortable (neutral) angle,
// and how close to its limits.
//
// The function has the form of Marler, Rahmatalla, Shanahan and Abdel-Malek, "A new
// discomfort function for optimization-based posture prediction", SAE Technical Paper
// 2005-01-2680 (the Santos virtual human): per joint i, with range R_i = U_i - L_i,
//   dn_i = (q_i - N_i) / R_i                                  (displacement from neutral)
//   QU_i = (0.5 sin(5 (U_i - q_i) / R_i + 1.571) + 0.5)^100    (1 at the upper limit,
//   QL_i = (0.5 sin(5 (q_i - L_i) / R_i + 1.571) + 0.5)^100     under 0.002 a tenth of the
//                                                                range away, 0 beyond a third)
//   D = sum_i gamma_i dn_i^2 + G (QU_i + QL_i),  G = 1e6.
// Marler et al. divide the whole by G; here D is kept in the units of the quadratic term (0 at
// the neutral posture, gamma_i when joint i is a whole range away from neutral), so that the
// planner's weight on it reads as a length per unit of discomfort. Joints whose range is not
// finite (or spans a full turn) have no limit term and take R = 2 pi.
//
// The weights gamma_i (and the neutral angles) are the robot's: the manikin's are in
// manikin.hpp (manikin_comfort); other robots default to the mid-range (or robot.neutral) and
// weight 1.
#pragma once

#include "manikin/kinematics.hpp"

#include <string>
#include <vector>

namespace manikin {

inline constexpr double kDiscomfortLimitGain = 1e6;  // G of Marler et al. (2005)

struct ComfortModel {
  VecX neutral;  // comfortable angle per DOF (rad, or m for prismatic joints)
  VecX weight;   // gamma_i >= 0 per DOF; also the recruitment cost of moving the joint
  // Multipliers of the limit terms per DOF (default 1). 0 at a limit that is a resting
  // position rather than a strain: a straight knee or elbow (full extension) of the manikin.
  VecX lower_gain, upper_gain;
  bool empty() const { return neutral.size() == 0; }
};

// Neutral `neutral` (the robot's), weight 1 on every joint.
ComfortModel uniform_comfort(const KinematicModel& model, const VecX& neutral);

// The range used to normalise joint d: U - L, or 2 pi when it is not finite or a full turn.
double comfort_range(const KinematicModel& model, int dof);

// D(q) as above. q and the model's sizes must agree.
double discomfort(const KinematicModel& model, const ComfortModel& comfort, const VecX& q);
// One joint's share of D(q) (quadratic term + limit term); it depends on q[dof] alone, so the
// second form takes that value.
double joint_discomfort(const KinematicModel& model, const ComfortModel& comfort, const VecX& q, int dof);
double joint_discomfort(const KinematicModel& model, const ComfortModel& comfort, int dof, double value);

// Distance of joint d from its nearer limit (rad or m; +inf for an unlimited joint).
double distance_to_limit(const KinematicModel& model, const VecX& q, int dof);
// The joints within `margin` of a limit (revolute: default 3 deg; prismatic: `margin_m`,
// default 3 mm), by index.
std::vector<int> joints_near_limit(const KinematicModel& model, const VecX& q, double margin = 3.0 * pi / 180.0,
                                   double margin_m = 0.003);
// The same among the joints whose value in q differs from `start` (the ones a motion from
// start moved): a straight knee the plan never touched is not a posture it chose.
std::vector<int> moved_joints_near_limit(const KinematicModel& model, const VecX& start, const VecX& q);

}  // namespace manikin
