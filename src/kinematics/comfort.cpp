// Joint discomfort (comfort.hpp): the form of Marler et al. (2005), SAE 2005-01-2680.
#include "manikin/comfort.hpp"

#include <cassert>
#include <cmath>
#include <limits>

namespace manikin {

namespace {

bool has_limits(const KinematicModel& model, int d) {
  const double lo = model.lower_limits()[d], hi = model.upper_limits()[d];
  if (!std::isfinite(lo) || !std::isfinite(hi)) return false;
  const bool revolute = model.joint(model.frame_of_dof(d)).type == JointType::revolute;
  return !(revolute && hi - lo >= 2.0 * pi - 1e-9);
}

// Marler's limit term at a normalised distance s (0 at the limit) from one limit.
double limit_term(double s) {
  const double b = 0.5 * std::sin(5.0 * s + 1.571) + 0.5;
  return s >= pi / 5.0 ? 0.0 : std::pow(b, 100.0);  // beyond pi/5 the sine rises again: cut it
}

}  // namespace

ComfortModel uniform_comfort(const KinematicModel& model, const VecX& neutral) {
  ComfortModel c;
  c.neutral = neutral;
  c.weight = VecX::Ones(model.num_dof());
  c.lower_gain = VecX::Ones(model.num_dof());
  c.upper_gain = VecX::Ones(model.num_dof());
  return c;
}

double comfort_range(const KinematicModel& model, int d) {
  return has_limits(model, d) ? model.upper_limits()[d] - model.lower_limits()[d] : 2.0 * pi;
}

double joint_discomfort(const KinematicModel& model, const ComfortModel& comfort, const VecX& q, int d) {
  assert(q.size() == model.num_dof());
  return joint_discomfort(model, comfort, d, q[d]);
}

double joint_discomfort(const KinematicModel& model, const ComfortModel& comfort, int d, double x) {
  const Eigen::Index n = model.num_dof();
  assert(comfort.neutral.size() == n && comfort.weight.size() == n);
  const double range = comfort_range(model, d);
  const double dn = (x - comfort.neutral[d]) / range;
  double v = comfort.weight[d] * dn * dn;
  if (has_limits(model, d)) {
    const double up = (model.upper_limits()[d] - x) / range;
    const double low = (x - model.lower_limits()[d]) / range;
    const double gu = comfort.upper_gain.size() == n ? comfort.upper_gain[d] : 1.0;
    const double gl = comfort.lower_gain.size() == n ? comfort.lower_gain[d] : 1.0;
    v += kDiscomfortLimitGain * (gu * limit_term(std::max(0.0, up)) + gl * limit_term(std::max(0.0, low)));
  }
  return v;
}

double discomfort(const KinematicModel& model, const ComfortModel& comfort, const VecX& q) {
  double sum = 0.0;
  for (int d = 0; d < model.num_dof(); ++d) sum += joint_discomfort(model, comfort, q, d);
  return sum;
}

double distance_to_limit(const KinematicModel& model, const VecX& q, int d) {
  if (!has_limits(model, d)) return std::numeric_limits<double>::infinity();
  return std::min(model.upper_limits()[d] - q[d], q[d] - model.lower_limits()[d]);
}

std::vector<int> joints_near_limit(const KinematicModel& model, const VecX& q, double margin, double margin_m) {
  std::vector<int> out;
  for (int d = 0; d < model.num_dof(); ++d) {
    const bool prismatic = model.joint(model.frame_of_dof(d)).type == JointType::prismatic;
    if (distance_to_limit(model, q, d) < (prismatic ? margin_m : margin)) out.push_back(d);
  }
  return out;
}

std::vector<int> moved_joints_near_limit(const KinematicModel& model, const VecX& start, const VecX& q) {
  std::vector<int> out;
  for (int d : joints_near_limit(model, q))
    if (start.size() != q.size() || start[d] != q[d]) out.push_back(d);
  return out;
}

}  // namespace manikin
