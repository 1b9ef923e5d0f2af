#include "manikin/kinematics.hpp"

#include <atomic>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <stdexcept>

namespace manikin {

KinematicModel::KinematicModel(std::vector<MdhJoint> joints, Pose base, int end_effector)
    : joints_(std::move(joints)), base_(base), base_frame_(Frame::from_pose(base)) {
  static std::atomic<std::uint64_t> next_id{1};
  id_ = next_id++;
  const int n = static_cast<int>(joints_.size());
  if (n == 0) throw std::invalid_argument("an MDH table needs at least one row");
  std::set<std::string> names;
  frame_dof_.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    MdhJoint& J = joints_[j];
    const std::string row = "MDH row " + std::to_string(j + 1);
    if (J.name.empty()) J.name = "j" + std::to_string(j + 1);
    if (!names.insert(J.name).second)
      throw std::invalid_argument(row + ": joint name '" + J.name + "' is used twice");
    if (J.antecedent < -1 || J.antecedent >= j)
      throw std::invalid_argument(row + ": antecedent must be a row above it or the base (got " +
                                  std::to_string(J.antecedent + 1) + ")");
    for (double v : {J.alpha, J.d, J.theta, J.r})
      if (!std::isfinite(v)) throw std::invalid_argument(row + ": parameters must be finite");
    if (J.type != JointType::fixed) {
      if (!(J.lower <= J.upper))
        throw std::invalid_argument(row + ": lower limit must not exceed the upper limit");
      frame_dof_[j] = static_cast<int>(dof_frame_.size());
      dof_frame_.push_back(j);
    }
    rows_.push_back(Row{std::cos(J.alpha), std::sin(J.alpha), J.d, J.theta, J.r, J.antecedent,
                        frame_dof_[j], J.type});
  }
  // Exact zeros for the common right angles, so that tables give clean frames.
  for (Row& r : rows_) {
    if (std::abs(r.ca) < 1e-15) r.ca = 0.0;
    if (std::abs(r.sa) < 1e-15) r.sa = 0.0;
  }
  lower_.resize(num_dof());
  upper_.resize(num_dof());
  for (int k = 0; k < num_dof(); ++k) {
    lower_[k] = joints_[dof_frame_[k]].lower;
    upper_[k] = joints_[dof_frame_[k]].upper;
  }
  end_effector_ = end_effector < 0 ? n - 1 : end_effector;
  if (end_effector_ >= n) throw std::invalid_argument("end-effector frame out of range");
}

int KinematicModel::frame_index(const std::string& name) const {
  for (int j = 0; j < num_frames(); ++j)
    if (joints_[j].name == name) return j;
  return -1;
}

int KinematicModel::dof_index(const std::string& name) const {
  const int f = frame_index(name);
  return f < 0 ? -1 : frame_dof_[f];
}

std::vector<std::string> KinematicModel::dof_names() const {
  std::vector<std::string> out;
  out.reserve(dof_frame_.size());
  for (int f : dof_frame_) out.push_back(joints_[f].name);
  return out;
}

bool KinematicModel::within_limits(const VecX& q) const {
  if (q.size() != num_dof()) return false;
  for (int k = 0; k < num_dof(); ++k)
    if (!(q[k] >= lower_[k] && q[k] <= upper_[k])) return false;
  return true;
}

bool KinematicModel::is_ancestor(int ancestor, int frame) const {
  for (int f = frame; f >= 0; f = joints_[f].antecedent)
    if (f == ancestor) return true;
  return false;
}

double KinematicModel::offset_length(int frame) const {
  const MdhJoint& J = joints_[frame];
  return std::hypot(J.d, J.r);
}

KinematicData::KinematicData(const KinematicModel& model)
    : frames(model.num_frames()), cos_theta(model.num_frames()), sin_theta(model.num_frames()),
      dirty(static_cast<size_t>(model.num_frames()), 1), recompute(static_cast<size_t>(model.num_frames()), 0) {}

// ---- batched sine and cosine -------------------------------------------------------------
// Range reduction by pi/2 in three parts (Cody and Waite), then the minimax polynomials of
// fdlibm's __kernel_sin/__kernel_cos (Sun Microsystems, 1993) on [-pi/4, pi/4]. The loop is
// branch-free so that the compiler can vectorise it. The quadrant fits an int32 for |x| < 3e9.
namespace {
constexpr double kTwoOverPi = 6.36619772367581382433e-01;
constexpr double kPio2_1 = 1.57079632673412561417e+00;   // first 33 bits of pi/2
constexpr double kPio2_2 = 6.07710050630396597660e-11;   // next 33 bits
constexpr double kPio2_3 = 2.02226624879595063154e-21;   // pi/2 - kPio2_1 - kPio2_2
constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
constexpr double kRoundMagic = 6755399441055744.0;  // 1.5 * 2^52: x + magic rounds to integer
}  // namespace

void sincos_batch(const double* x, double* s, double* c, int n) {
  for (int i = 0; i < n; ++i) {
    const double xi = x[i];
    const double kd = (xi * kTwoOverPi + kRoundMagic) - kRoundMagic;
    const double r = ((xi - kd * kPio2_1) - kd * kPio2_2) - kd * kPio2_3;
    const double z = r * r;
    const double sr = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    const double cr = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    const auto k = static_cast<std::int32_t>(kd);  // int32: keeps the loop vectorisable
    const bool swap = (k & 1) != 0;
    const double sin_abs = swap ? cr : sr;
    const double cos_abs = swap ? sr : cr;
    s[i] = (k & 2) ? -sin_abs : sin_abs;
    c[i] = ((k + 1) & 2) ? -cos_abs : cos_abs;
  }
}

namespace {

// One frame's pose from its antecedent's, at cos/sin of its theta.
inline void compose_frame(const KinematicModel::Row& row, const Frame& P, double ct, double st, const VecX& q, Frame& F) {
  const double r = row.r + (row.type == JointType::prismatic ? q[row.dof] : 0.0);
  // T = Rot(x, alpha) Trans(x, d) Rot(z, theta) Trans(z, r), composed column by column.
  const Vec3 u = P.R.col(1) * row.ca + P.R.col(2) * row.sa;
  const Vec3 v = P.R.col(2) * row.ca - P.R.col(1) * row.sa;
  F.R.col(0) = ct * P.R.col(0) + st * u;
  F.R.col(1) = ct * u - st * P.R.col(0);
  F.R.col(2) = v;
  F.p = P.p + row.d * P.R.col(0) + r * v;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

void forward_kinematics(const KinematicModel& model, KinematicData& data, const VecX& q) {
  const auto& rows = model.rows();
  const int n = static_cast<int>(rows.size());
  const Frame& base = model.base_frame();
  double* th = data.cos_theta.data();  // holds theta first, then cos(theta) (in place)
  const bool kept = model.id() != 0 && data.last_model == model.id() && data.last_q.size() == q.size() &&
                    static_cast<int>(data.dirty.size()) == n && static_cast<int>(data.recompute.size()) == n;
  if (kept) {
    // Only the frames at or below a changed joint; sincos_batch works element by element, so
    // the angles of those frames alone give the bits the whole batch would.
    int m = 0;
    for (int j = 0; j < n; ++j) {
      const auto& row = rows[j];
      const bool moved = row.type != JointType::fixed && row.dof >= 0 && !same_bits(q[row.dof], data.last_q[row.dof]);
      const bool d = moved || (row.antecedent >= 0 && data.dirty[static_cast<size_t>(row.antecedent)]);
      data.dirty[static_cast<size_t>(j)] = d;
      if (!d) continue;
      data.recompute[static_cast<size_t>(m)] = j;
      th[m] = row.theta + (row.type == JointType::revolute ? q[row.dof] : 0.0);
      ++m;
    }
    if (m == 0) return;
    sincos_batch(th, data.sin_theta.data(), th, m);
    for (int t = 0; t < m; ++t) {
      const int j = data.recompute[static_cast<size_t>(t)];
      const auto& row = rows[j];
      compose_frame(row, row.antecedent < 0 ? base : data.frames[row.antecedent], th[t], data.sin_theta[t], q, data.frames[j]);
    }
    for (int k = 0; k < q.size(); ++k) data.last_q[k] = q[k];
    return;
  }
  for (int j = 0; j < n; ++j) {
    const auto& row = rows[j];
    th[j] = row.theta + (row.type == JointType::revolute ? q[row.dof] : 0.0);
  }
  sincos_batch(th, data.sin_theta.data(), th, n);
  for (int j = 0; j < n; ++j) {
    const auto& row = rows[j];
    compose_frame(row, row.antecedent < 0 ? base : data.frames[row.antecedent], th[j], data.sin_theta[j], q, data.frames[j]);
  }
  data.last_q = q;
  data.last_model = model.id();
  if (static_cast<int>(data.dirty.size()) != n) data.dirty.assign(static_cast<size_t>(n), 1);
  if (static_cast<int>(data.recompute.size()) != n) data.recompute.assign(static_cast<size_t>(n), 0);
}

const Frame& frame_pose(const KinematicModel& model, KinematicData& data, const VecX& q, int frame) {
  const auto& rows = model.rows();
  const int n = static_cast<int>(rows.size());
  assert(frame >= 0 && frame < n && q.size() == model.num_dof());
  if (static_cast<int>(data.recompute.size()) != n) data.recompute.assign(static_cast<size_t>(n), 0);
  if (static_cast<int>(data.frames.size()) != n) data.frames.resize(static_cast<size_t>(n));
  if (data.cos_theta.size() != n) data.cos_theta.resize(n);
  if (data.sin_theta.size() != n) data.sin_theta.resize(n);
  // The path, base first (an antecedent comes before its frame).
  int m = 0;
  for (int f = frame; f >= 0; f = rows[f].antecedent) data.recompute[static_cast<size_t>(m++)] = f;
  std::reverse(data.recompute.begin(), data.recompute.begin() + m);
  double* th = data.cos_theta.data();
  for (int t = 0; t < m; ++t) {
    const auto& row = rows[data.recompute[static_cast<size_t>(t)]];
    th[t] = row.theta + (row.type == JointType::revolute ? q[row.dof] : 0.0);
  }
  sincos_batch(th, data.sin_theta.data(), th, m);  // element by element: the bits of the whole batch
  const Frame& base = model.base_frame();
  for (int t = 0; t < m; ++t) {
    const int j = data.recompute[static_cast<size_t>(t)];
    const auto& row = rows[j];
    compose_frame(row, row.antecedent < 0 ? base : data.frames[row.antecedent], th[t], data.sin_theta[t], q, data.frames[j]);
  }
  data.last_model = 0;  // the other frames are stale
  return data.frames[frame];
}

void frame_jacobian(const KinematicModel& model, const KinematicData& data, int frame,
                    Eigen::Ref<MatX> J, const Vec3& point_in_frame) {
  J.setZero();
  const Vec3 point = data.frames[frame].apply(point_in_frame);
  for (int f = frame; f >= 0; f = model.joint(f).antecedent) {
    const int dof = model.dof_of_frame(f);
    if (dof < 0) continue;
    const Vec3 z = data.frames[f].R.col(2);
    if (model.joint(f).type == JointType::revolute) {
      J.block<3, 1>(0, dof) = z.cross(point - data.frames[f].p);
      J.block<3, 1>(3, dof) = z;
    } else {
      J.block<3, 1>(0, dof) = z;
    }
  }
}

Pose mdh_transform(const MdhJoint& joint, double q) {
  const double theta = joint.theta + (joint.type == JointType::revolute ? q : 0.0);
  const double r = joint.r + (joint.type == JointType::prismatic ? q : 0.0);
  Pose T = Pose::Identity();
  T.rotate(Eigen::AngleAxisd(joint.alpha, Vec3::UnitX()));
  T.translate(Vec3(joint.d, 0, 0));
  T.rotate(Eigen::AngleAxisd(theta, Vec3::UnitZ()));
  T.translate(Vec3(0, 0, r));
  return T;
}

std::vector<MdhParameters> mdh_decompose(const Pose& T) {
  // T = Sz(theta1, r1) Sx(alpha, d) Sz(theta, r): the antecedent's z axis A (through the
  // origin along e_z), the new z axis B (through p along z). Their common normal has its foot
  // c on A at height r1 and direction x_i; alpha turns e_z into z about x_i, d runs along x_i
  // from A to B, theta turns x_i into the new x about z, r runs along z to p.
  constexpr double eps = 1e-12;
  const Vec3 p = T.translation();
  const Mat3 R = T.linear();
  const Vec3 x = R.col(0), z = R.col(2), ez = Vec3::UnitZ();
  const Vec3 n = ez.cross(z);
  Vec3 xi;
  double r1 = 0.0;
  if (n.norm() > 1e-9) {
    // Skew or crossing axes: the normal is unique up to its sign; take the one nearest +x so
    // that a transform of the MDH form keeps theta1 = 0.
    xi = n.normalized();
    if (xi.x() < 0.0 || (std::abs(xi.x()) < eps && xi.y() < 0.0)) xi = -xi;
    // Closest points of the lines t e_z and p + s z: with w = -p, b = e_z . z,
    // t = (e_z.p - b z.p) / (1 - b^2).
    const double b = ez.dot(z);
    r1 = (p.z() - b * z.dot(p)) / (1.0 - b * b);
  } else {
    // Parallel axes: any height; the normal runs from A to B in the x-y plane (e_x when they
    // are the same line, or when B lies along x).
    const Vec3 perp(p.x(), p.y(), 0.0);
    if (perp.norm() < eps || std::abs(perp.y()) < eps) {
      xi = Vec3::UnitX();
    } else {
      xi = perp.normalized();
    }
  }
  MdhParameters first;
  first.theta = std::atan2(xi.y(), xi.x());
  first.r = r1;
  MdhParameters second;
  second.alpha = std::atan2(ez.cross(z).dot(xi), ez.dot(z));
  const Vec3 c = r1 * ez;
  second.d = (p - c).dot(xi);
  second.theta = std::atan2(xi.cross(x).dot(z), xi.dot(x));
  second.r = (p - c - second.d * xi).dot(z);
  if (std::abs(first.theta) < eps && std::abs(first.r) < eps) return {second};
  return {first, second};
}

}  // namespace manikin
