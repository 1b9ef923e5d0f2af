// Damped least-squares inverse kinematics (solve_ik in kinematics.hpp).
//
// Each iteration: e = [target - p ; w * log(R_target R^T)] (orientation rows only when asked),
// dq = J^T (J J^T + lambda^2 I)^-1 e over the active joints, the largest joint step limited to
// max_step, then q clamped into the joint limits. Two refinements of the plain method keep it
// from stalling where the plain one does:
//   - a joint sitting at a limit whose step pushes it further out is dropped from that
//     iteration's Jacobian (otherwise the clamp eats the step and the others never learn), and
//   - lambda adapts (Levenberg-Marquardt style): a step that makes the error worse is undone
//     and retried with four times the damping; an improving step halves it again down to
//     options.damping. Near singularities this turns DLS into small gradient steps.
// Everything is allocated before the loop; the loop itself allocates nothing.
#include "manikin/kinematics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace manikin {

namespace {

constexpr double max_step = 0.2;  // rad (or m) per joint and iteration

// Rotation vector (axis * angle, world axes) taking R to R_target: log(R_target R^T).
Vec3 rotation_error(const Mat3& R_target, const Mat3& R) {
  const Mat3 Re = R_target * R.transpose();
  const Eigen::AngleAxisd aa(Re);
  return aa.axis() * aa.angle();
}

}  // namespace

IkResult solve_ik(const KinematicModel& model, KinematicData& data, int frame, const Vec3& target,
                  const VecX& seed, const IkOptions& options, const Mat3* target_rotation,
                  const std::vector<int>* active_dofs) {
  const int n = model.num_dof();
  assert(seed.size() == n);
  frame = model.frame_or_end_effector(frame);
  assert(frame < model.num_frames());
  if (static_cast<int>(data.frames.size()) != model.num_frames()) data = KinematicData(model);

  const bool orient = options.orientation && target_rotation != nullptr;
  const int m = orient ? 6 : 3;
  const double w = options.orientation_weight;
  const VecX& lo = model.lower_limits();
  const VecX& hi = model.upper_limits();
  // A revolute joint whose range spans a full turn has no real stop: its value wraps around
  // within the range instead of being clamped (else IK gets stuck at +/- pi).
  std::vector<char> wraps(n, 0);
  for (int d = 0; d < n; ++d)
    wraps[d] = model.joint(model.frame_of_dof(d)).type == JointType::revolute &&
               hi[d] - lo[d] >= 2.0 * pi - 1e-9;
  auto limit = [&](int d, double v) {
    if (wraps[d] && (v < lo[d] || v > hi[d])) {
      v = lo[d] + std::fmod(v - lo[d], 2.0 * pi);
      if (v < lo[d]) v += 2.0 * pi;
    }
    return std::clamp(v, lo[d], hi[d]);
  };

  // The joints IK may move, in order.
  std::vector<int> active;
  if (active_dofs) {
    for (int d : *active_dofs) {
      assert(d >= 0 && d < n);
      active.push_back(d);
    }
  } else {
    for (int d = 0; d < n; ++d) active.push_back(d);
  }
  const int k = static_cast<int>(active.size());

  // Workspace, sized once.
  using MatM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  MatX J(6, n);
  MatX Ja(m, k);
  MatM A(m, m);
  VecM e(m), y(m);
  VecX dq(k);
  std::vector<char> use(k, 1);
  Eigen::LDLT<MatM> ldlt(m);

  IkResult result;
  result.q = seed;
  for (int d = 0; d < n; ++d) result.q[d] = limit(d, result.q[d]);
  VecX q_prev = result.q;

  // Error at the current posture: fills e, returns its weighted norm; pos_err gets the
  // position part.
  double pos_err = 0.0, rot_err = 0.0;
  auto evaluate = [&](const VecX& q) {
    forward_kinematics(model, data, q);
    const Frame& F = data.frames[frame];
    e.head<3>() = target - F.p;
    pos_err = e.head<3>().norm();
    if (orient) {
      const Vec3 r = rotation_error(*target_rotation, F.R);
      rot_err = r.norm();
      e.tail<3>() = w * r;
    }
    return e.norm();
  };
  auto converged = [&] {
    return pos_err <= options.tolerance && (!orient || w * rot_err <= options.tolerance);
  };

  double err = evaluate(result.q);
  double lambda = std::max(options.damping, 1e-12);
  const double lambda_max = 1e3 * std::max(lambda, 1e-3);
  int it = 0;
  while (!converged() && it < options.max_iterations && k > 0) {
    ++it;
    frame_jacobian(model, data, frame, J);
    // Drop joints at a limit that the unconstrained step would push further out; recompute
    // with the remaining ones (at most twice, that settles it in practice).
    std::fill(use.begin(), use.end(), 1);
    for (int pass = 0; pass < 2; ++pass) {
      for (int c = 0; c < k; ++c) {
        const int d = active[c];
        if (use[c]) {
          Ja.col(c) = J.col(d).head(m);
          if (orient) Ja.col(c).tail<3>() *= w;
        } else {
          Ja.col(c).setZero();
        }
      }
      A.noalias() = Ja * Ja.transpose();
      A.diagonal().array() += lambda * lambda;
      ldlt.compute(A);
      y = ldlt.solve(e);
      dq.noalias() = Ja.transpose() * y;
      bool changed = false;
      for (int c = 0; c < k; ++c) {
        const int d = active[c];
        if (!use[c]) continue;
        if (wraps[d]) continue;
        const bool at_lo = result.q[d] <= lo[d] && dq[c] < 0.0;
        const bool at_hi = result.q[d] >= hi[d] && dq[c] > 0.0;
        if (at_lo || at_hi) {
          use[c] = 0;
          dq[c] = 0.0;
          changed = true;
        }
      }
      if (!changed) break;
    }
    const double biggest = dq.cwiseAbs().maxCoeff();
    if (biggest > max_step) dq *= max_step / biggest;

    q_prev = result.q;
    for (int c = 0; c < k; ++c) {
      const int d = active[c];
      result.q[d] = limit(d, result.q[d] + dq[c]);
    }
    const double new_err = evaluate(result.q);
    if (new_err < err || converged()) {
      err = new_err;
      lambda = std::max(options.damping, 0.5 * lambda);
    } else {
      // Worse: undo, damp harder. When the damping is already huge the step is tiny and
      // there is nowhere downhill: a local minimum of the error (or the limits) - stop.
      result.q = q_prev;
      err = evaluate(result.q);
      if (lambda >= lambda_max) break;
      lambda = std::min(lambda_max, 4.0 * lambda);
    }
  }

  result.converged = converged();
  result.error = pos_err;
  result.iterations = it;
  return result;
}

}  // namespace manikin
