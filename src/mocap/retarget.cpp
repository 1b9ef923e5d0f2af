// Retargeting: markers onto the manikin by weighted least squares (retarget.hpp).
//
// Per frame the unknowns are the chosen joints and, when the mapping asks for it, the body's
// placement in the lab (a translation, or a translation and a rotation), found by
// Levenberg-Marquardt from the previous frame's answer. The residual of point i is
//     r_i = p_i(q) - (R m_i + t)
// with p_i the point fixed on the body (forward kinematics) and m_i the measured marker; the
// placement moves the measurement onto the manikin, which stays where its scene put it.
// Jacobians: d r_i / d q = the point's geometric Jacobian (frame_jacobian); for the placement,
// perturbed as R' = exp([w]) R, t' = t + dt: d r_i / d dt = -I, d r_i / d w = [x_i]_x with
// x_i = R m_i + t. Joint limits by projection (a joint at a limit whose step points out of
// the range is frozen for that iteration).
//
// Written here rather than through a solver library: Ceres is not packaged for this use and
// the problem (at most 34 unknowns, a few dozen residuals) is a handful of Eigen lines; the
// per-frame cost is what the throughput target is about (docs/performance.md).
#include "manikin/retarget.hpp"

#include "manikin/manikin.hpp"
#include "manikin/text.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

namespace manikin {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Mat3 rotation_exp(const Vec3& w) {
  const double a = w.norm();
  if (a < 1e-12) return Mat3::Identity() + skew(w);
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// The label without a subject prefix ("Daphnee:STER" -> "STER").
std::string bare_label(const std::string& label) {
  const auto colon = label.rfind(':');
  return colon == std::string::npos ? label : label.substr(colon + 1);
}

// Rigid registration (Kabsch): the R, t that best map `from` onto `to` (least squares).
Pose kabsch(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  Pose T = Pose::Identity();
  const std::size_t n = from.size();
  if (n == 0) return T;
  Vec3 cf = Vec3::Zero(), ct = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    cf += from[i];
    ct += to[i];
  }
  cf /= static_cast<double>(n);
  ct /= static_cast<double>(n);
  if (n >= 3) {
    Mat3 H = Mat3::Zero();
    for (std::size_t i = 0; i < n; ++i) H += (from[i] - cf) * (to[i] - ct).transpose();
    Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 D = Mat3::Identity();
    if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
    T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  }
  T.translation() = ct - T.linear() * cf;
  return T;
}

}  // namespace

const char* to_string(RootFit r) {
  switch (r) {
    case RootFit::fixed: return "fixed";
    case RootFit::translation: return "translation";
    case RootFit::free: return "free";
  }
  return "?";
}

int MarkerBinding::bound() const {
  return static_cast<int>(std::count_if(marker_of_point.begin(), marker_of_point.end(), [](int m) { return m >= 0; }));
}

MarkerBinding bind_markers(const MarkerTrajectory& markers, const MarkerMapping& mapping) {
  MarkerBinding b;
  std::vector<char> used(markers.labels.size(), 0);
  for (const MarkerPoint& p : mapping.points) {
    int found = -1;
    for (std::size_t m = 0; m < markers.labels.size() && found < 0; ++m)
      if (markers.labels[m] == p.marker || bare_label(markers.labels[m]) == p.marker) found = static_cast<int>(m);
    // A file that spells the labels in another case (exports differ) still binds.
    for (std::size_t m = 0; m < markers.labels.size() && found < 0; ++m)
      if (lowercase(bare_label(markers.labels[m])) == lowercase(p.marker)) found = static_cast<int>(m);
    b.marker_of_point.push_back(found);
    if (found < 0) b.missing.push_back(p.marker);
    else used[static_cast<std::size_t>(found)] = 1;
  }
  for (std::size_t m = 0; m < markers.labels.size(); ++m)
    if (!used[m]) b.unused.push_back(markers.labels[m]);
  return b;
}

MarkerTrajectory bvh_as_markers(const BvhMotion& motion, double scale) {
  MarkerTrajectory t;
  t.file = motion.file;
  t.rate = motion.frame_time > 0 ? 1.0 / motion.frame_time : 0.0;
  t.file_units = "bvh";
  for (const BvhJoint& j : motion.joints)
    t.labels.push_back(j.end_site ? (j.parent >= 0 ? motion.joints[static_cast<std::size_t>(j.parent)].name : std::string("root")) + "_end"
                                  : j.name);
  const std::size_t frames = motion.frame_count();
  t.positions.reserve(frames * t.labels.size());
  for (std::size_t f = 0; f < frames; ++f)
    for (const Vec3& p : bvh_joint_positions(motion, f)) t.positions.push_back(p * scale);
  return t;
}

double bvh_scale(const BvhMotion& motion, const MarkerMapping& mapping, std::string* note) {
  if (motion.frame_count() == 0) return mapping.scale;
  // The skeleton's height at the first frame along the mapping's up axis, in file units.
  const Vec3 up = mapping.lab_to_world.row(2).transpose();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : bvh_joint_positions(motion, 0)) {
    const double h = up.dot(p);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  const double height = hi - lo;
  if (!(height > 0)) return mapping.scale;
  const auto plausible = [](double m) { return m >= 0.9 && m <= 2.3; };
  if (plausible(height * mapping.scale)) return mapping.scale;
  // The units BVH exporters use: m, cm, mm, inches, the CMU library's 0.056444 m.
  double best = mapping.scale, best_err = std::numeric_limits<double>::infinity();
  for (const double unit : {1.0, 0.01, 0.001, 0.0254, 0.056444}) {
    const double err = std::abs(std::log(height * unit / 1.6));
    if (plausible(height * unit) && err < best_err) {
      best = unit;
      best_err = err;
    }
  }
  if (note) {
    std::ostringstream n;
    n << "the skeleton is " << shortest_number(height * mapping.scale) << " m tall at the mapping's scale of "
      << shortest_number(mapping.scale) << " m per unit";
    if (best != mapping.scale) n << ": read at " << shortest_number(best) << " m per unit instead (" << shortest_number(height * best) << " m tall)";
    else n << ", and no usual unit makes it a person's height";
    *note = n.str();
  }
  return best;
}

std::vector<int> mapping_dofs(const Robot& robot, const MarkerMapping& mapping) {
  const KinematicModel& model = robot.model;
  std::set<int> dofs;
  for (const std::string& name : mapping.joints) {
    const std::vector<int> g = manikin_joint_group(model, name);
    if (g.empty()) {
      std::vector<std::string> known = kManikinJointGroups;
      for (const std::string& d : model.dof_names()) known.push_back(d);
      throw InputError(mapping.file, 0, 0,
                       "unknown joint or joint group '" + name + "' in the mapping's joints" + suggestion(name, known));
    }
    dofs.insert(g.begin(), g.end());
  }
  if (mapping.joints.empty())
    for (const MarkerPoint& p : mapping.points) {
      const int f = model.frame_index(p.frame);
      for (int a = f; a >= 0; a = model.joint(a).antecedent)
        if (model.dof_of_frame(a) >= 0) dofs.insert(model.dof_of_frame(a));
    }
  return {dofs.begin(), dofs.end()};
}

// ---- the per-frame solver ------------------------------------------------------------------

MarkerIk::MarkerIk(const Robot& robot, const MarkerMapping& mapping, const Member& member,
                   const RetargetOptions& options)
    : robot_(&robot), root_fit_(mapping.root), options_(options) {
  const KinematicModel& model = robot.model;
  dofs_ = options.dofs.empty() ? mapping_dofs(robot, mapping) : options.dofs;
  for (int d : dofs_)
    if (d < 0 || d >= model.num_dof()) throw std::invalid_argument("MarkerIk: a dof index out of range");
  // Offsets are written in the manikin's axes at q = 0: turn them into each frame's own axes.
  KinematicData kin(model);
  forward_kinematics(model, kin, VecX::Zero(model.num_dof()));
  const Mat3 base = model.base().linear();
  const double size = mapping.reference_stature > 0 && member.stature > 0 ? member.stature / mapping.reference_stature : 1.0;
  std::vector<std::string> frame_names;
  for (const MdhJoint& j : model.joints()) frame_names.push_back(j.name);
  for (const MarkerPoint& p : mapping.points) {
    const int f = model.frame_index(p.frame);
    if (f < 0)
      throw InputError(mapping.file, p.line, 0,
                       "marker '" + p.marker + "': the manikin has no frame '" + p.frame + "'" + suggestion(p.frame, frame_names));
    point_frame_.push_back(f);
    point_offset_.push_back(kin.frames[static_cast<std::size_t>(f)].R.transpose() * (base * (size * p.offset)));
    point_weight_.push_back(p.weight);
  }
  if (options.seed.size() == model.num_dof()) solution_.q = options.seed;
  else if (model.num_dof() == kManikinDof && std::find(kManikinPostures.begin(), kManikinPostures.end(), mapping.posture) != kManikinPostures.end())
    solution_.q = manikin_posture(model, mapping.posture);
  else solution_.q = robot.neutral.size() == model.num_dof() ? robot.neutral : VecX::Zero(model.num_dof());
  solution_.residuals.assign(mapping.points.size(), kNaN);
}

void MarkerIk::reset(const VecX& q, const Pose& root) {
  solution_.q = q;
  solution_.root = root;
  has_root_ = true;
}

std::vector<Vec3> MarkerIk::model_points(const VecX& q) const {
  KinematicData kin(robot_->model);
  forward_kinematics(robot_->model, kin, q);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < point_frame_.size(); ++i)
    out.push_back(kin.frames[static_cast<std::size_t>(point_frame_[i])].apply(point_offset_[i]));
  return out;
}

const MarkerIk::Solution& MarkerIk::solve(const std::vector<Vec3>& measured) {
  const KinematicModel& model = robot_->model;
  const std::size_t np = point_frame_.size();
  if (measured.size() != np) throw std::invalid_argument("MarkerIk::solve: one measurement per mapping point");
  const int nq = static_cast<int>(dofs_.size());
  const int nroot = root_fit_ == RootFit::free ? 6 : root_fit_ == RootFit::translation ? 3 : 0;
  const int n = nq + nroot;
  thread_local KinematicData kin;
  if (kin.frames.size() != static_cast<std::size_t>(model.num_frames())) kin = KinematicData(model);
  std::vector<std::size_t> present;
  for (std::size_t i = 0; i < np; ++i)
    if (finite(measured[i])) present.push_back(i);
  Solution& s = solution_;
  s.present = static_cast<int>(present.size());
  s.iterations = 0;

  auto points_at = [&](const VecX& q, std::vector<Vec3>& out) {
    forward_kinematics(model, kin, q);
    out.resize(np);
    for (std::size_t i : present) out[i] = kin.frames[static_cast<std::size_t>(point_frame_[i])].apply(point_offset_[i]);
  };
  std::vector<Vec3> p;
  // The first frame: place the measurement on the body by a rigid registration of the points
  // that depend on the fewest joints (the pelvis and trunk markers when there are any), so the
  // iteration starts near the answer.
  if (!has_root_ && nroot > 0 && !present.empty()) {
    points_at(s.q, p);
    std::vector<std::pair<int, std::size_t>> by_chain;
    for (std::size_t i : present) {
      int chain = 0;
      for (int a = point_frame_[i]; a >= 0; a = model.joint(a).antecedent)
        if (std::find(dofs_.begin(), dofs_.end(), model.dof_of_frame(a)) != dofs_.end()) ++chain;
      by_chain.push_back({chain, i});
    }
    std::sort(by_chain.begin(), by_chain.end());
    std::vector<Vec3> from, to;
    for (std::size_t k = 0; k < by_chain.size(); ++k) {
      if (from.size() >= 3 && by_chain[k].first != by_chain[k - 1].first) break;
      from.push_back(measured[by_chain[k].second]);
      to.push_back(p[by_chain[k].second]);
    }
    if (root_fit_ == RootFit::free && from.size() >= 3) {
      s.root = kabsch(from, to);
    } else {
      Vec3 d = Vec3::Zero();
      for (std::size_t k = 0; k < from.size(); ++k) d += to[k] - from[k];
      s.root = Pose::Identity();
      s.root.translation() = d / static_cast<double>(from.size());
    }
    has_root_ = true;
  }
  if (present.empty()) {
    std::fill(s.residuals.begin(), s.residuals.end(), kNaN);
    s.rms = kNaN;
    return s;
  }

  const std::size_t m = 3 * present.size();
  thread_local MatX J, Jf;
  thread_local VecX r, delta, g;
  thread_local MatX A;
  J.resize(static_cast<Eigen::Index>(m), n);
  r.resize(static_cast<Eigen::Index>(m));
  Jf.resize(6, model.num_dof());
  const VecX& lo = model.lower_limits();
  const VecX& hi = model.upper_limits();

  auto cost_at = [&](const VecX& q, const Pose& root) {
    points_at(q, p);
    double c = 0.0;
    for (std::size_t i : present) c += point_weight_[i] * (p[i] - (root * measured[i])).squaredNorm();
    return c;
  };
  double cost = cost_at(s.q, s.root);
  double lambda = options_.damping;
  VecX q_try(s.q.size());
  for (int it = 0; it < options_.max_iterations; ++it) {
    s.iterations = it + 1;
    points_at(s.q, p);  // also leaves kin at s.q for the Jacobians
    for (std::size_t k = 0; k < present.size(); ++k) {
      const std::size_t i = present[k];
      const double w = std::sqrt(point_weight_[i]);
      const Vec3 x = s.root * measured[i];
      const auto row = static_cast<Eigen::Index>(3 * k);
      r.segment<3>(row) = w * (p[i] - x);
      frame_jacobian(model, kin, point_frame_[i], Jf, point_offset_[i]);
      for (int c = 0; c < nq; ++c) J.block<3, 1>(row, c) = w * Jf.block<3, 1>(0, dofs_[static_cast<std::size_t>(c)]);
      if (nroot >= 3) J.block<3, 3>(row, nq) = -w * Mat3::Identity();
      if (nroot == 6) J.block<3, 3>(row, nq + 3) = w * skew(x);
    }
    // Joints at a limit that the gradient pushes outwards stay there this iteration.
    g.noalias() = J.transpose() * r;
    A.noalias() = J.transpose() * J;
    for (int c = 0; c < nq; ++c) {
      const int d = dofs_[static_cast<std::size_t>(c)];
      const double v = s.q[d];
      if ((v <= lo[d] + 1e-12 && g[c] > 0) || (v >= hi[d] - 1e-12 && g[c] < 0)) {
        A.row(c).setZero();
        A.col(c).setZero();
        A(c, c) = 1.0;
        g[c] = 0.0;
      }
    }
    bool improved = false;
    thread_local MatX Ad;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Ad = A;
      Ad.diagonal().array() += lambda;
      delta = -Ad.ldlt().solve(g);
      // No single step larger than 0.5 rad (or 0.5 m): the linearisation holds near q.
      const double big = delta.cwiseAbs().maxCoeff();
      if (big > 0.5) delta *= 0.5 / big;
      q_try = s.q;
      for (int c = 0; c < nq; ++c) {
        const int d = dofs_[static_cast<std::size_t>(c)];
        q_try[d] = std::clamp(s.q[d] + delta[c], lo[d], hi[d]);
      }
      Pose root_try = s.root;
      if (nroot >= 3) root_try.translation() += delta.segment<3>(nq);
      if (nroot == 6) {
        const Mat3 dR = rotation_exp(delta.segment<3>(nq + 3));
        root_try.linear() = dR * s.root.linear();
        root_try.translation() = dR * s.root.translation() + delta.segment<3>(nq);
      }
      const double c_try = cost_at(q_try, root_try);
      if (c_try <= cost) {
        s.q = q_try;
        s.root = root_try;
        cost = c_try;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved || delta.cwiseAbs().maxCoeff() < options_.tolerance) break;
  }
  points_at(s.q, p);
  double sum = 0.0;
  std::fill(s.residuals.begin(), s.residuals.end(), kNaN);
  for (std::size_t i : present) {
    s.residuals[i] = (p[i] - s.root * measured[i]).norm();
    sum += s.residuals[i] * s.residuals[i];
  }
  s.rms = std::sqrt(sum / static_cast<double>(present.size()));
  return s;
}

// ---- whole recordings ----------------------------------------------------------------------

namespace {

// The measured positions per frame and point, in the manikin's axes, with short gaps bridged.
struct Measured {
  std::vector<std::vector<Vec3>> at;  // [frame][point]
  int bridged = 0;
};

Measured measure(const MarkerTrajectory& rec, const MarkerMapping& mapping, const MarkerBinding& bind,
                 std::size_t first, std::size_t count, double max_gap, std::vector<std::string>& warnings) {
  Measured out;
  const std::size_t np = mapping.points.size();
  out.at.assign(count, std::vector<Vec3>(np, Vec3::Constant(kNaN)));
  // (mapping.scale is the BVH unit, which bvh_as_markers has applied.)
  const Mat3 M = mapping.lab_to_world;
  const int max_gap_frames = rec.rate > 0 ? static_cast<int>(std::floor(max_gap * rec.rate + 1e-9)) : 0;
  for (std::size_t i = 0; i < np; ++i) {
    const int mk = bind.marker_of_point[i];
    if (mk < 0) continue;
    for (std::size_t f = 0; f < count; ++f) {
      const Vec3& v = rec.at(first + f, static_cast<std::size_t>(mk));
      if (finite(v)) out.at[f][i] = M * v;
    }
    // Gaps: runs of missing samples inside the range.
    std::size_t f = 0;
    while (f < count) {
      if (finite(out.at[f][i])) {
        ++f;
        continue;
      }
      std::size_t e = f;
      while (e < count && !finite(out.at[e][i])) ++e;
      const int length = static_cast<int>(e - f);
      const bool inside = f > 0 && e < count;
      if (inside && length <= max_gap_frames) {
        const Vec3 a = out.at[f - 1][i], b = out.at[e][i];
        for (std::size_t k = f; k < e; ++k) {
          const double u = static_cast<double>(k - f + 1) / static_cast<double>(length + 1);
          out.at[k][i] = a + u * (b - a);
        }
        out.bridged += length;
      } else if (length == static_cast<int>(count)) {
        warnings.push_back("marker '" + mapping.points[i].marker + "' has no sample in the frames retargeted: left out");
      } else {
        std::ostringstream w;
        w << "marker '" << mapping.points[i].marker << "' is missing in frames " << rec.first_frame + static_cast<int>(first + f)
          << "-" << rec.first_frame + static_cast<int>(first + e - 1) << " (" << shortest_number(length / std::max(rec.rate, 1e-9))
          << " s, longer than the " << shortest_number(max_gap) << " s bridged" << (inside ? "" : ", at an end of the range")
          << "): left out of those frames";
        warnings.push_back(w.str());
      }
      f = e;
    }
  }
  return out;
}

std::pair<std::size_t, std::size_t> frame_range(const MarkerTrajectory& rec, const RetargetOptions& o) {
  const std::size_t total = rec.frame_count();
  if (o.first_frame < 0 || static_cast<std::size_t>(o.first_frame) >= std::max<std::size_t>(total, 1))
    throw InputError(rec.file, 0, 0,
                     "frame " + std::to_string(o.first_frame) + " is not in the recording (it has " + std::to_string(total) + " frames)");
  const std::size_t first = static_cast<std::size_t>(o.first_frame);
  const std::size_t count = o.frame_count < 0 ? total - first : std::min<std::size_t>(static_cast<std::size_t>(o.frame_count), total - first);
  return {first, count};
}

}  // namespace

MocapMotion retarget(const MarkerTrajectory& recording, const MarkerMapping& mapping, const Robot& robot,
                     const Member& member, const RetargetOptions& options) {
  MocapMotion out;
  out.source = recording.file;
  out.mapping = mapping.name;
  const MarkerBinding bind = bind_markers(recording, mapping);
  if (bind.bound() == 0)
    throw InputError(recording.file, 0, 0,
                     "none of the mapping '" + mapping.name + "''s markers is in the recording (it wants " +
                         join_words(bind.missing) + ")");
  if (!bind.missing.empty()) out.warnings.push_back("markers of the mapping not in the recording: " + join_words(bind.missing));
  if (!bind.unused.empty()) out.warnings.push_back("markers of the recording the mapping does not use: " + join_words(bind.unused));
  const auto [first, count] = frame_range(recording, options);
  const Measured meas = measure(recording, mapping, bind, first, count, options.max_gap, out.warnings);
  out.bridged_samples = meas.bridged;

  MarkerIk ik(robot, mapping, member, options);
  out.dofs = ik.dofs();
  for (const MarkerPoint& p : mapping.points) out.points.push_back(p.marker);
  const bool needs_three = mapping.root == RootFit::free;
  int thin = 0;
  for (std::size_t f = 0; f < count; ++f) {
    const MarkerIk::Solution& s = ik.solve(meas.at[f]);
    if (needs_three && s.present < 3) ++thin;
    out.frames.push_back(recording.first_frame + static_cast<int>(first + f));
    out.times.push_back(static_cast<double>(f) / std::max(recording.rate, 1e-9));
    out.postures.push_back(s.q);
    out.roots.push_back(s.root);
    std::vector<Vec3> placed(meas.at[f].size());
    for (std::size_t i = 0; i < placed.size(); ++i)
      placed[i] = finite(meas.at[f][i]) ? Vec3(s.root * meas.at[f][i]) : Vec3::Constant(kNaN);
    out.markers.push_back(std::move(placed));
    out.residuals.push_back(s.residuals);
    out.rms.push_back(s.rms);
    out.iterations.push_back(s.iterations);
  }
  if (thin > 0)
    out.warnings.push_back(std::to_string(thin) + " frames have fewer than three markers: the body's placement there is a guess");
  return out;
}

// ---- fitting the member ----------------------------------------------------------------------

namespace {

// The parameters a fit may change: factors on the starting member's stature and, at the new
// stature, on the survey's prediction of a segment measure.
struct FitParameter {
  const char* name;
  Measure measure;
};
constexpr FitParameter kFitParameters[] = {
    {"stature", Measure::stature},
    {"acromion_radiale", Measure::acromion_radiale},
    {"radiale_stylion", Measure::radiale_stylion},
    {"hand_length", Measure::hand_length},
    {"biacromial_breadth", Measure::biacromial_breadth},
};
constexpr int kFitCount = static_cast<int>(sizeof(kFitParameters) / sizeof(kFitParameters[0]));

Member scaled_member(const Member& start, const Eigen::Matrix<double, kFitCount, 1>& k) {
  Member m = member_at_stature(start.sex, start.stature * k[0]);
  // Measures the start gave (beyond the prediction) keep their ratio to the stature.
  const Member predicted = member_at_stature(start.sex, start.stature);
  for (int i = 0; i < kMeasureCount; ++i) {
    const Measure me = static_cast<Measure>(i);
    if (me == Measure::stature || me == Measure::weight) continue;
    if (predicted.value(me) > 0 && start.value(me) > 0) m.value(me) *= start.value(me) / predicted.value(me);
  }
  m.weight = start.weight;
  // A segment's factor is on the start's own value, so that the stature moves only what the
  // segment factors do not (otherwise the two trade freely and the stature drifts).
  const Member start_full = [&] {
    Member f = member_at_stature(start.sex, start.stature);
    for (int i = 0; i < kMeasureCount; ++i) {
      const Measure me = static_cast<Measure>(i);
      if (start.value(me) > 0) f.value(me) = start.value(me);
    }
    return f;
  }();
  for (int i = 1; i < kFitCount; ++i) m.value(kFitParameters[i].measure) = start_full.value(kFitParameters[i].measure) * k[i];
  return m;
}

}  // namespace

MemberFit fit_member(const MarkerTrajectory& recording, const MarkerMapping& mapping, const Member& start,
                     int static_frame, const RetargetOptions& options, bool place_markers) {
  if (start.stature <= 0) throw InputError("the member to fit has no stature");
  if (static_frame < 0 || static_cast<std::size_t>(static_frame) >= recording.frame_count())
    throw InputError(recording.file, 0, 0,
                     "the static frame " + std::to_string(static_frame) + " is not in the recording (it has " +
                         std::to_string(recording.frame_count()) + " frames)");
  const MarkerBinding bind = bind_markers(recording, mapping);
  std::vector<std::string> warnings;
  const Measured meas = measure(recording, mapping, bind, static_cast<std::size_t>(static_frame), 1, 0.0, warnings);
  const std::vector<Vec3>& frame = meas.at[0];
  int present = 0;
  for (const Vec3& v : frame) present += finite(v) ? 1 : 0;
  if (present < 3)
    throw InputError(recording.file, 0, 0,
                     "the static frame " + std::to_string(static_frame) + " has " + std::to_string(present) +
                         " of the mapping's markers; a fit needs three or more");

  RetargetOptions solve_options = options;
  solve_options.max_iterations = std::max(options.max_iterations, 100);
  // The residual vector on member k: the static frame solved from scratch (a fit compares
  // bodies, so no warm start from another body's answer).
  // Plus a weak prior: each factor's departure from the survey's prediction costs 2 cm per
  // unit (a 10 % change weighs as 2 mm of residual), so a measure the markers barely see (the
  // stature from three arm markers) stays near the prediction instead of drifting to a bound.
  constexpr double kPrior = 0.02;
  // The offsets stay those of the starting member during the fit: skin markers do not grow
  // with the body, and offsets that scale with the stature would let it trade with them.
  MarkerMapping fixed_offsets = mapping;
  if (mapping.reference_stature > 0)
    for (MarkerPoint& p : fixed_offsets.points) p.offset *= start.stature / mapping.reference_stature;
  fixed_offsets.reference_stature = 0.0;
  auto residuals = [&](const Eigen::Matrix<double, kFitCount, 1>& k, double* rms) {
    const Member m = scaled_member(start, k);
    const Robot robot = make_manikin(m);
    MarkerIk ik(robot, fixed_offsets, m, solve_options);
    const MarkerIk::Solution& s = ik.solve(frame);
    if (rms) *rms = s.rms;
    VecX r(static_cast<Eigen::Index>(frame.size() + kFitCount));
    for (std::size_t i = 0; i < frame.size(); ++i) r[static_cast<Eigen::Index>(i)] = std::isfinite(s.residuals[i]) ? s.residuals[i] : 0.0;
    for (int i = 0; i < kFitCount; ++i) r[static_cast<Eigen::Index>(frame.size()) + i] = kPrior * (k[i] - 1.0);
    return r;
  };

  MemberFit fit;
  fit.static_frame = static_frame;
  Eigen::Matrix<double, kFitCount, 1> k = Eigen::Matrix<double, kFitCount, 1>::Ones();
  VecX r = residuals(k, &fit.rms_before);
  // Which parameters the markers constrain: a 5 % change moves some residual by 1 mm or more.
  std::vector<int> active;
  for (int i = 0; i < kFitCount; ++i) {
    Eigen::Matrix<double, kFitCount, 1> kk = k;
    kk[i] *= 1.05;
    const auto markers_only = static_cast<Eigen::Index>(frame.size());
    if ((residuals(kk, nullptr) - r).head(markers_only).cwiseAbs().maxCoeff() >= 1e-3) active.push_back(i);
  }
  double rms = fit.rms_before;
  for (int outer = 0; outer < 12 && !active.empty(); ++outer) {
    MatX Jk(r.size(), static_cast<Eigen::Index>(active.size()));
    for (std::size_t a = 0; a < active.size(); ++a) {
      Eigen::Matrix<double, kFitCount, 1> kk = k;
      const double h = 0.01;
      kk[active[a]] += h;
      Jk.col(static_cast<Eigen::Index>(a)) = (residuals(kk, nullptr) - r) / h;
    }
    // Damped Gauss-Newton; a factor stays within [0.7, 1.4] of the start (a fit that wants
    // more says the mapping or the recording is wrong, not the body).
    MatX A = Jk.transpose() * Jk;
    A.diagonal().array() += 1e-4;
    const VecX step = -A.ldlt().solve(Jk.transpose() * r);
    // The step, or a half or a quarter of it: the residuals come from a solve per body, so
    // their finite-difference slope is rough.
    bool improved = false;
    for (double frac : {1.0, 0.5, 0.25}) {
      Eigen::Matrix<double, kFitCount, 1> kn = k;
      for (std::size_t a = 0; a < active.size(); ++a)
        kn[active[a]] = std::clamp(k[active[a]] + frac * step[static_cast<Eigen::Index>(a)], 0.7, 1.4);
      double rms_new = 0.0;
      const VecX rn = residuals(kn, &rms_new);
      if (rn.squaredNorm() < r.squaredNorm() - 1e-12) {
        k = kn;
        r = rn;
        rms = rms_new;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  fit.member = scaled_member(start, k);
  fit.rms_after = rms;
  std::ostringstream d;
  d << start.sex << " stature " << shortest_number(std::round(fit.member.stature * 1000.0) / 10.0) << " cm (fitted to "
    << (recording.file.empty() ? std::string("a recording") : recording.file) << ")";
  fit.member.description = d.str();
  for (int i : active) fit.fitted.push_back(kFitParameters[i].name);
  fit.mapping = mapping;
  if (place_markers) {
    const Robot robot = make_manikin(fit.member);
    MarkerIk ik(robot, mapping, fit.member, solve_options);
    const MarkerIk::Solution& s = ik.solve(frame);
    KinematicData kin(robot.model);
    forward_kinematics(robot.model, kin, VecX::Zero(robot.model.num_dof()));
    const std::vector<Frame> neutral = kin.frames;
    forward_kinematics(robot.model, kin, s.q);
    const Mat3 base = robot.model.base().linear();
    for (std::size_t i = 0; i < frame.size(); ++i) {
      if (!finite(frame[i])) continue;
      const auto f = static_cast<std::size_t>(robot.model.frame_index(mapping.points[i].frame));
      const Vec3 local = kin.frames[f].R.transpose() * (s.root * frame[i] - kin.frames[f].p);
      fit.mapping.points[i].offset = base.transpose() * (neutral[f].R * local);
    }
    fit.mapping.reference_stature = fit.member.stature;
  }
  return fit;
}

MocapMotion carry_over(const MocapMotion& motion) {
  MocapMotion out = motion;
  for (auto& frame : out.markers) std::fill(frame.begin(), frame.end(), Vec3::Constant(kNaN));
  for (auto& frame : out.residuals) std::fill(frame.begin(), frame.end(), kNaN);
  std::fill(out.rms.begin(), out.rms.end(), kNaN);
  return out;
}

int nearest_frame(const MocapMotion& motion, const VecX& q, int from, int to, const std::vector<int>& dofs) {
  const std::vector<int>& over = dofs.empty() ? motion.dofs : dofs;
  const int n = static_cast<int>(motion.postures.size());
  if (to < 0 || to > n) to = n;
  from = std::max(from, 0);
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int f = from; f < to; ++f) {
    double d = 0.0;
    for (int dof : over) {
      const double e = motion.postures[static_cast<std::size_t>(f)][dof] - q[dof];
      d += e * e;
    }
    if (d < best_d) {
      best_d = d;
      best = f;
    }
  }
  return best;
}

}  // namespace manikin
