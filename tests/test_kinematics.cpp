#include "manikin/kinematics.hpp"
#include "manikin/robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using namespace manikin;

namespace {

// Independent reference: the product of the four elementary transforms of each row, built
// with Eigen's AngleAxis, composed along the antecedents.
std::vector<Pose> reference_frames(const KinematicModel& m, const VecX& q) {
  std::vector<Pose> T(m.num_frames());
  for (int j = 0; j < m.num_frames(); ++j) {
    const int dof = m.dof_of_frame(j);
    const Pose local = mdh_transform(m.joint(j), dof >= 0 ? q[dof] : 0.0);
    T[j] = (m.joint(j).antecedent < 0 ? m.base() : T[m.joint(j).antecedent]) * local;
  }
  return T;
}

KinematicModel random_tree(std::mt19937& rng, int n, bool tree) {
  std::uniform_real_distribution<double> ang(-pi, pi), len(-0.5, 0.5);
  std::vector<MdhJoint> rows;
  for (int j = 0; j < n; ++j) {
    MdhJoint J;
    J.antecedent = tree ? std::uniform_int_distribution<int>(-1, j - 1)(rng) : j - 1;
    const int kind = std::uniform_int_distribution<int>(0, 5)(rng);
    J.type = kind == 0 ? JointType::prismatic : kind == 1 ? JointType::fixed : JointType::revolute;
    J.alpha = ang(rng);
    J.d = len(rng);
    J.theta = ang(rng);
    J.r = len(rng);
    J.lower = -2;
    J.upper = 2;
    rows.push_back(J);
  }
  Pose base = Pose::Identity();
  base.rotate(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  base.translation() = Vec3(0.1, -0.2, 0.3);
  return KinematicModel(rows, base);
}

}  // namespace

TEST(Kinematics, PaperArmAtKnownPostures) {
  const double d3 = 0.40, d4 = 0.30;
  const Robot arm = make_arm3dof(d3, d4, 0.03);
  KinematicData data(arm.model);
  const int hand = arm.model.end_effector();
  ASSERT_EQ(arm.model.num_dof(), 3);
  ASSERT_EQ(arm.model.num_frames(), 4);

  // All zero: the arm stretched along x0; frame 2 is Rot(x, pi/2): its z axis is -y0.
  forward_kinematics(arm.model, data, Vec3(0, 0, 0));
  EXPECT_TRUE(data.frames[2].p.isApprox(Vec3(d3, 0, 0), 1e-14));
  EXPECT_TRUE(data.frames[hand].p.isApprox(Vec3(d3 + d4, 0, 0), 1e-14));
  EXPECT_TRUE(data.frames[1].R.col(2).isApprox(Vec3(0, -1, 0), 1e-14));

  // Shoulder raised 90 deg: the arm points up.
  forward_kinematics(arm.model, data, Vec3(0, pi / 2, 0));
  EXPECT_NEAR((data.frames[2].p - Vec3(0, 0, d3)).norm(), 0, 1e-14);
  EXPECT_NEAR((data.frames[hand].p - Vec3(0, 0, d3 + d4)).norm(), 0, 1e-14);

  // Turned 90 deg about the vertical, elbow bent 90 deg: upper arm along y0, forearm up.
  forward_kinematics(arm.model, data, Vec3(pi / 2, 0, pi / 2));
  EXPECT_NEAR((data.frames[2].p - Vec3(0, d3, 0)).norm(), 0, 1e-14);
  EXPECT_NEAR((data.frames[hand].p - Vec3(0, d3, d4)).norm(), 0, 1e-14);
  // Hand frame orientation: x3 up, z3 = z2 = x0.
  EXPECT_TRUE(data.frames[hand].R.col(0).isApprox(Vec3(0, 0, 1), 1e-14));
  EXPECT_TRUE(data.frames[hand].R.col(2).isApprox(Vec3(1, 0, 0), 1e-14));
}

TEST(Kinematics, ScaraPlanarChain) {
  const Robot s = make_scara3r(0.2, 0.1, 0.2, 0.02, 0.01);
  KinematicData data(s.model);
  forward_kinematics(s.model, data, Vec3(pi / 2, -pi / 2, 0));
  EXPECT_NEAR((data.frames[1].p - Vec3(0, 0.2, 0)).norm(), 0, 1e-14);
  EXPECT_NEAR((data.frames[3].p - Vec3(0.3, 0.2, 0)).norm(), 0, 1e-14);
}

TEST(Kinematics, RandomChainsAndTreesMatchElementaryProduct) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> qd(-2, 2);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 28;
    const KinematicModel m = random_tree(rng, n, trial % 2 == 1);
    KinematicData data(m);
    VecX q(m.num_dof());
    for (int k = 0; k < q.size(); ++k) q[k] = qd(rng);
    forward_kinematics(m, data, q);
    const auto ref = reference_frames(m, q);
    for (int j = 0; j < n; ++j) {
      EXPECT_LT((data.frames[j].p - ref[j].translation()).norm(), 1e-12) << "trial " << trial << " frame " << j;
      EXPECT_LT((data.frames[j].R - ref[j].linear()).norm(), 1e-12) << "trial " << trial << " frame " << j;
    }
  }
}

// frame_pose computes one frame's path alone, with forward_kinematics's own operations: every
// frame of random chains and trees comes out with the same bits, and a forward_kinematics after
// it (on the data whose other frames it left stale) is still the whole computation's.
TEST(Kinematics, OneFramesPoseHasTheBitsOfTheWholeComputation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> qd(-3, 3);
  const auto same = [](const Frame& a, const Frame& b) {
    return std::memcmp(a.p.data(), b.p.data(), sizeof(double) * 3) == 0 &&
           std::memcmp(a.R.data(), b.R.data(), sizeof(double) * 9) == 0;
  };
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 1 + trial % 28;
    const KinematicModel m = random_tree(rng, n, trial % 2 == 1);
    VecX q(m.num_dof()), q2(m.num_dof());
    for (int k = 0; k < q.size(); ++k) q[k] = qd(rng), q2[k] = qd(rng);
    KinematicData full(m), one(m);
    forward_kinematics(m, full, q);
    forward_kinematics(m, one, q2);  // then one frame at q: the others stay at q2
    for (int j = 0; j < n; ++j)
      EXPECT_TRUE(same(frame_pose(m, one, q, j), full.frames[j])) << "trial " << trial << " frame " << j;
    forward_kinematics(m, one, q2);
    KinematicData fresh(m);
    forward_kinematics(m, fresh, q2);
    for (int j = 0; j < n; ++j) EXPECT_TRUE(same(one.frames[j], fresh.frames[j])) << "trial " << trial << " frame " << j;
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> qd(-2, 2);
  for (int trial = 0; trial < 50; ++trial) {
    const KinematicModel m = random_tree(rng, 3 + trial % 12, trial % 3 == 0);
    KinematicData data(m), probe(m);
    VecX q(m.num_dof());
    for (int k = 0; k < q.size(); ++k) q[k] = qd(rng);
    const int frame = m.num_frames() - 1;
    const Vec3 point(0.05, -0.02, 0.1);
    forward_kinematics(m, data, q);
    MatX J(6, m.num_dof());
    frame_jacobian(m, data, frame, J, point);
    const double h = 1e-6;
    for (int k = 0; k < m.num_dof(); ++k) {
      VecX qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      forward_kinematics(m, probe, qp);
      const Vec3 pp = probe.frames[frame].apply(point);
      const Mat3 Rp = probe.frames[frame].R;
      forward_kinematics(m, probe, qm);
      const Vec3 pm = probe.frames[frame].apply(point);
      const Mat3 Rm = probe.frames[frame].R;
      const Vec3 v = (pp - pm) / (2 * h);
      // Angular velocity from dR R^T (skew-symmetric).
      const Mat3 W = (Rp - Rm) / (2 * h) * data.frames[frame].R.transpose();
      const Vec3 w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((J.block<3, 1>(0, k) - v).norm(), 1e-7) << "trial " << trial << " dof " << k;
      EXPECT_LT((J.block<3, 1>(3, k) - w).norm(), 1e-7) << "trial " << trial << " dof " << k;
    }
  }
}

TEST(Kinematics, BatchedSinCosMatchesLibm) {
  std::mt19937 rng(3);
  std::vector<double> x;
  for (double v : {0.0, -0.0, pi / 4, -pi / 4, pi / 2, pi, 3 * pi / 2, 2 * pi, 1e-300, 100.0, -1000.0}) x.push_back(v);
  std::uniform_real_distribution<double> wide(-1e4, 1e4), narrow(-7, 7);
  for (int i = 0; i < 20000; ++i) x.push_back(i % 2 ? wide(rng) : narrow(rng));
  std::vector<double> s(x.size()), c(x.size());
  sincos_batch(x.data(), s.data(), c.data(), static_cast<int>(x.size()));
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    worst = std::max({worst, std::abs(s[i] - std::sin(x[i])), std::abs(c[i] - std::cos(x[i]))});
  }
  EXPECT_LT(worst, 4e-16);
}

TEST(Kinematics, TableChecks) {
  MdhJoint a;
  a.name = "a";
  MdhJoint b = a;  // duplicate name
  EXPECT_THROW(KinematicModel({a, b}), std::invalid_argument);
  b.name = "b";
  b.antecedent = 1;  // itself: not above
  EXPECT_THROW(KinematicModel({a, b}), std::invalid_argument);
  b.antecedent = 0;
  b.lower = 1;
  b.upper = -1;
  EXPECT_THROW(KinematicModel({a, b}), std::invalid_argument);
  EXPECT_THROW(KinematicModel(std::vector<MdhJoint>{}), std::invalid_argument);
}

TEST(Kinematics, AncestorsAndLimits) {
  const Robot arm = make_arm3dof(0.4, 0.3, 0.03);
  EXPECT_TRUE(arm.model.is_ancestor(0, 3));
  EXPECT_TRUE(arm.model.is_ancestor(3, 3));
  EXPECT_FALSE(arm.model.is_ancestor(3, 0));
  EXPECT_TRUE(arm.model.within_limits(Vec3(0, 0, 0)));
  EXPECT_FALSE(arm.model.within_limits(Vec3(0, 2.0, 0)));  // shoulder pitch beyond 90 deg
  EXPECT_FALSE(arm.model.within_limits(VecX::Zero(2)));
}
