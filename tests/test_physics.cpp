// The physics layer: MuJoCo's frames against ours, inverse dynamics against hand-computed
// gravity torques, minimum-jerk timing, the replay, and the exported MJCF.
#include "manikin/mjcf_export.hpp"
#include "manikin/manikin.hpp"
#include "manikin/physics.hpp"
#include "manikin/plan.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

using namespace manikin;

namespace {

constexpr double deg = pi / 180.0;
constexpr double g = 9.81;

VecX random_posture(const KinematicModel& m, std::mt19937& rng) {
  VecX q(m.num_dof());
  for (int k = 0; k < m.num_dof(); ++k) {
    // within the limits, or +-pi for a joint that turns fully
    const double lo = std::max(m.lower_limits()[k], -pi), hi = std::min(m.upper_limits()[k], pi);
    q[k] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

// Largest difference over all frames and postures between our forward kinematics and
// MuJoCo's body frames (position in m, rotation matrix entries).
struct FrameError {
  double position = 0.0, rotation = 0.0;
};
FrameError compare_frames(const Robot& robot, int postures, unsigned seed) {
  const PhysicsModel model(robot);
  PhysicsData data(model);
  KinematicData kin(robot.model);
  std::mt19937 rng(seed);
  FrameError e;
  for (int i = 0; i < postures; ++i) {
    const VecX q = random_posture(robot.model, rng);
    forward_kinematics(robot.model, kin, q);
    const std::vector<Frame> mj = physics_frames(model, data, q);
    EXPECT_EQ(mj.size(), kin.frames.size());
    for (size_t j = 0; j < mj.size(); ++j) {
      e.position = std::max(e.position, (mj[j].p - kin.frames[j].p).cwiseAbs().maxCoeff());
      e.rotation = std::max(e.rotation, (mj[j].R - kin.frames[j].R).cwiseAbs().maxCoeff());
    }
  }
  return e;
}

// A random MDH tree: revolute, prismatic and fixed rows, random antecedents, a tilted base.
Robot random_mdh_tree(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-pi, pi), length(-0.3, 0.3), u(0.0, 1.0);
  std::vector<MdhJoint> rows;
  for (int j = 0; j < 24; ++j) {
    MdhJoint J;
    J.name = "f" + std::to_string(j);
    J.antecedent = j == 0 ? -1 : std::uniform_int_distribution<int>(-1, j - 1)(rng);
    const double kind = u(rng);
    J.type = kind < 0.6 ? JointType::revolute : kind < 0.8 ? JointType::prismatic : JointType::fixed;
    J.alpha = u(rng) < 0.3 ? std::round(angle(rng) / (pi / 2)) * (pi / 2) : angle(rng);
    J.d = length(rng);
    J.theta = angle(rng);
    J.r = length(rng);
    if (J.type == JointType::prismatic) {
      J.lower = -0.2;
      J.upper = 0.3;
    } else {
      J.lower = -2.5;
      J.upper = 2.0;
    }
    rows.push_back(J);
  }
  Pose base = Pose::Identity();
  base.rotate(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  base.translation() = Vec3(0.3, -0.2, 1.1);
  return make_from_mdh(rows, 0.02, -1, base);
}

void report(const char* what, const FrameError& e) {
  std::printf("[ frames   ] %-28s max |dp| %.3g m, max |dR| %.3g\n", what, e.position, e.rotation);
}

}  // namespace

// ---- mass properties --------------------------------------------------------------------

TEST(PhysicsMass, PresetsAreSolidsOfWater) {
  const Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  ASSERT_EQ(arm.inertia.size(), 2u);
  const double r = 0.025;
  const double upper = kDefaultLinkDensity * (pi * r * r * 0.4 + 4.0 / 3.0 * pi * r * r * r);
  EXPECT_NEAR(arm.inertia[0].mass, upper, 1e-12);
  EXPECT_TRUE(arm.inertia[0].com.isApprox(Vec3(0.2, 0, 0)));
  EXPECT_EQ(arm.inertia[0].frame, 1);
  const Robot scara = make_scara3r(0.3, 0.25, 0.15, 0.04, 0.02);
  ASSERT_EQ(scara.inertia.size(), 3u);
  EXPECT_NEAR(scara.inertia[0].mass, 1000 * 0.3 * 0.04 * 0.02, 1e-12);
  EXPECT_NEAR(scara.inertia[0].inertia(2, 2), scara.inertia[0].mass / 12 * (0.3 * 0.3 + 0.04 * 0.04), 1e-15);
}

TEST(PhysicsMass, CapsuleInertiaMatchesMuJoCo) {
  // MuJoCo's own capsule inertia (inertiafromgeom) for the same solid.
  const char* xml =
      "<mujoco><worldbody><body><freejoint/>"
      "<geom type='capsule' fromto='0 0 0 0 0 0.3' size='0.04' density='1000'/>"
      "</body></worldbody></mujoco>";
  const std::string path = (std::filesystem::temp_directory_path() / "manikin_capsule.xml").string();
  FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_TRUE(f);
  std::fputs(xml, f);
  std::fclose(f);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  ASSERT_TRUE(m) << err;
  LinkShape s;
  s.kind = LinkShape::Kind::capsule;
  s.b = Vec3(0, 0, 0.3);
  s.radius = 0.04;
  const LinkInertia li = solid_inertia(s, 1000);
  EXPECT_NEAR(li.mass, m->body_mass[1], 1e-12);
  // MuJoCo's principal moments (sorted) against ours
  Vec3 ours(li.inertia(0, 0), li.inertia(1, 1), li.inertia(2, 2)), theirs(m->body_inertia[3], m->body_inertia[4], m->body_inertia[5]);
  std::sort(ours.data(), ours.data() + 3);
  std::sort(theirs.data(), theirs.data() + 3);
  EXPECT_LT((ours - theirs).cwiseAbs().maxCoeff(), 1e-12) << ours.transpose() << " vs " << theirs.transpose();
  mj_deleteModel(m);
  std::filesystem::remove(path);
}

TEST(PhysicsMass, ManikinCarriesTheMembersWeight) {
  for (const char* who : {"female P5", "male P95"}) {
    const Member mem = member_from_description(who);
    const Robot r = make_manikin(mem);
    ASSERT_EQ(r.inertia.size(), 14u) << who;  // every body part but the pelvis
    double total = 0.0;
    for (const LinkInertia& li : r.inertia) {
      total += li.mass;
      EXPECT_GT(li.mass, 0.0) << li.name;
      EXPECT_GT(li.inertia.diagonal().minCoeff(), 0.0) << li.name;
    }
    EXPECT_NEAR(total, mem.weight, 1e-9) << who;
    const PhysicsModel model(r);
    EXPECT_NEAR(model.total_mass(), mem.weight, 1e-6) << who;  // + the tiny masses of joint bodies
  }
  // a member built by hand without weight: the survey's prediction
  Member m;
  m.sex = "male";
  m.stature = 1.80;
  const Robot r = make_manikin(m);
  double total = 0.0;
  for (const LinkInertia& li : r.inertia) total += li.mass;
  EXPECT_NEAR(total, member_at_stature("male", 1.80).weight, 1e-9);
}

// ---- frames -----------------------------------------------------------------------------

TEST(PhysicsFrames, ManikinEqualsOurForwardKinematics) {
  Robot r = make_manikin(member_from_description("female P50"));
  place_manikin(r, Vec3(0.4, -0.2, 0.0), 0.6, false);
  const FrameError e = compare_frames(r, 100, 1);
  report("manikin (62 frames)", e);
  EXPECT_LT(e.position, 1e-9);
  EXPECT_LT(e.rotation, 1e-9);
}

TEST(PhysicsFrames, Arm3dofEqualsOurForwardKinematics) {
  const FrameError e = compare_frames(make_arm3dof(0.4, 0.3, 0.025), 100, 2);
  report("arm3dof", e);
  EXPECT_LT(e.position, 1e-9);
  EXPECT_LT(e.rotation, 1e-9);
}

TEST(PhysicsFrames, RandomMdhTreeEqualsOurForwardKinematics) {
  for (unsigned seed : {3u, 4u, 5u}) {
    const FrameError e = compare_frames(random_mdh_tree(seed), 100, seed);
    report(("random MDH tree, seed " + std::to_string(seed)).c_str(), e);
    EXPECT_LT(e.position, 1e-9);
    EXPECT_LT(e.rotation, 1e-9);
  }
}

TEST(PhysicsFrames, ScaraEqualsOurForwardKinematics) {
  const FrameError e = compare_frames(make_scara3r(0.3, 0.25, 0.15, 0.04, 0.02), 100, 6);
  EXPECT_LT(e.position, 1e-9);
  EXPECT_LT(e.rotation, 1e-9);
}

// ---- inverse dynamics: static postures --------------------------------------------------

TEST(PhysicsInverseDynamics, Arm3dofHorizontalGravityTorques) {
  const double l1 = 0.4, l2 = 0.3;
  const Robot arm = make_arm3dof(l1, l2, 0.025);
  const double m1 = arm.inertia[0].mass, m2 = arm.inertia[1].mass;
  const double c1 = l1 / 2, c2 = l2 / 2;
  const PhysicsModel model(arm);
  PhysicsData data(model);
  // q = 0: the arm straight out along +x; the pitch and elbow axes are horizontal (-y)
  const VecX tau = gravity_torques(model, data, VecX::Zero(3));
  EXPECT_NEAR(tau[0], 0.0, 1e-12);  // the yaw axis is vertical
  EXPECT_NEAR(tau[1], g * (m1 * c1 + m2 * (l1 + c2)), 1e-9);
  EXPECT_NEAR(tau[2], g * m2 * c2, 1e-9);
  std::printf("[ ID       ] arm3dof horizontal: shoulder %.6f N m (hand %.6f), elbow %.6f (hand %.6f)\n", tau[1],
              g * (m1 * c1 + m2 * (l1 + c2)), tau[2], g * m2 * c2);

  // a 2 kg mass in the hand, or the same weight as a force: + 2 g (l1 + l2), + 2 g l2
  HandLoad mass;
  mass.mass = 2.0;
  HandLoad force;
  force.force = Vec3(0, 0, -2.0 * g);
  for (const HandLoad& load : {mass, force}) {
    const VecX t = gravity_torques(model, data, VecX::Zero(3), load);
    EXPECT_NEAR(t[1], g * (m1 * c1 + m2 * (l1 + c2) + 2.0 * (l1 + l2)), 1e-9);
    EXPECT_NEAR(t[2], g * (m2 * c2 + 2.0 * l2), 1e-9);
  }

  // raised 30 deg, yawed 50 deg, the elbow bent 40 deg: moment arms shrink by the cosines
  VecX q(3);
  q << 50 * deg, 30 * deg, 40 * deg;
  const VecX t = gravity_torques(model, data, q, mass);
  const double a1 = std::cos(30 * deg), a2 = std::cos(70 * deg);
  EXPECT_NEAR(t[0], 0.0, 1e-12);
  EXPECT_NEAR(t[1], g * (m1 * c1 * a1 + m2 * (l1 * a1 + c2 * a2) + 2.0 * (l1 * a1 + l2 * a2)), 1e-9);
  EXPECT_NEAR(t[2], g * (m2 * c2 + 2.0 * l2) * a2, 1e-9);
}

TEST(PhysicsInverseDynamics, ManikinElbowAt90WithTwoKilograms) {
  const Member mem = member_from_description("male P50");
  const Robot r = make_manikin(mem);
  const SegmentLengths L = segment_lengths(mem);
  const std::vector<SegmentInertia> seg = segment_inertia(mem);
  auto find = [&](const char* n) {
    for (const SegmentInertia& s : seg)
      if (s.name == n) return s;
    throw std::logic_error("no segment");
  };
  const SegmentInertia fore = find("forearm"), hand = find("hand");
  const PhysicsModel model(r);
  PhysicsData data(model);
  VecX q = VecX::Zero(kManikinDof);
  q[9] = 90 * deg;  // r_elbow_flexion: the forearm and hand horizontal, forwards
  HandLoad load;    // at the end effector: the r_hand grip point, palm below the wrist
  load.mass = 2.0;
  const VecX tau = gravity_torques(model, data, q, load);
  // The forearm's COM c_f in front of the elbow, the hand's (de Leva, from the wrist) at
  // l_f + c_h, the load at the grip point l_f + l_palm; all on the horizontal forearm axis.
  const double expected = g * (fore.mass * fore.com + hand.mass * (L.forearm + hand.com) + 2.0 * (L.forearm + L.palm));
  EXPECT_NEAR(tau[9], expected, 1e-6);
  // the elbow hangs below the shoulder: the shoulder's flexion torque is the same
  EXPECT_NEAR(tau[6], expected, 1e-6);
  std::printf("[ ID       ] manikin male P50, elbow 90 deg, 2 kg: elbow %.6f N m (hand %.6f), shoulder flexion %.6f\n",
              tau[9], expected, tau[6]);
  // the left arm hangs: no torque at its elbow; the right wrist holds the hand and the load
  EXPECT_NEAR(tau[16], 0.0, 1e-6);
  // with the forearm forwards, the wrist's flexion axis is vertical, and the pronation axis
  // (the forearm's) passes through the hand's COM and the load: no torque about either
  EXPECT_NEAR(tau[11], 0.0, 1e-6);
  EXPECT_NEAR(tau[10], 0.0, 1e-6);
  // the wrist's deviation axis is horizontal (+y, where the elbow's is -y): it holds the hand
  // and the load, with the opposite sign
  EXPECT_NEAR(tau[12], -g * (hand.mass * hand.com + 2.0 * L.palm), 1e-6);
}

TEST(PhysicsInverseDynamics, MuJoCoInverseIgnoresAppliedForces) {
  // Why inverse_dynamics subtracts J^T F itself: mj_inverse leaves xfrc_applied and
  // qfrc_applied out of qfrc_inverse (MuJoCo 2.2).
  Robot pendulum;
  pendulum.name = "pendulum";
  MdhJoint j;
  j.name = "hinge";
  j.alpha = pi / 2;  // axis horizontal
  pendulum.model = KinematicModel({j});
  pendulum.inertia.push_back(LinkInertia{"bob", 0, 1.0, Vec3(0.5, 0, 0), Mat3::Identity() * 1e-3});
  const std::string xml = make_mjcf(pendulum, Scene{});
  const std::string path = (std::filesystem::temp_directory_path() / "manikin_pendulum.xml").string();
  FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_TRUE(f);
  std::fputs(xml.c_str(), f);
  std::fclose(f);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  ASSERT_TRUE(m) << err;
  mjData* d = mj_makeData(m);
  mj_inverse(m, d);
  const double plain = d->qfrc_inverse[0];
  EXPECT_NEAR(std::abs(plain), 0.5 * g, 1e-9);
  d->xfrc_applied[6 * mj_name2id(m, mjOBJ_BODY, "hinge") + 2] = -10.0;
  d->qfrc_applied[0] = 3.0;
  mj_inverse(m, d);
  EXPECT_EQ(d->qfrc_inverse[0], plain);
  mj_deleteData(d);
  mj_deleteModel(m);
  std::filesystem::remove(path);
  // ours takes the load into account
  const PhysicsModel model(pendulum);
  PhysicsData data(model);
  HandLoad load;
  load.frame = 0;
  load.point = Vec3(1, 0, 0);
  load.force = Vec3(0, 0, -10);
  EXPECT_NEAR(gravity_torques(model, data, VecX::Zero(1), load)[0], plain + (plain > 0 ? 10.0 : -10.0), 1e-9);
}

TEST(PhysicsInverseDynamics, CarriedMassEqualsAPointMassOnTheHand) {
  // Along a moving trajectory, a 2 kg HandLoad gives the torques of the model with a 2 kg
  // point mass added to the hand frame: weight and inertial force m (g - a) both.
  Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  Robot heavy = arm;
  LinkInertia point;
  point.name = "load";
  point.frame = 3;  // the hand frame
  point.mass = 2.0;
  heavy.inertia.push_back(point);
  const PhysicsModel a(arm), b(heavy);
  PhysicsData da(a), db(b);
  VecX q0(3), q1(3), q2(3);
  q0 << -0.5, -0.4, 0.3;
  q1 << 0.6, 0.5, 1.2;
  q2 << 1.4, -0.2, 0.1;
  const TimedTrajectory tr = time_path({q0, q1, q2}, 0.8);
  HandLoad load;
  load.mass = 2.0;
  double worst = 0.0, largest = 0.0;
  for (size_t i = 0; i < tr.time.size(); ++i) {
    const VecX ta = inverse_dynamics(a, da, tr.q[i], tr.qd[i], tr.qdd[i], load);
    const VecX tb = inverse_dynamics(b, db, tr.q[i], tr.qd[i], tr.qdd[i]);
    worst = std::max(worst, (ta - tb).cwiseAbs().maxCoeff());
    largest = std::max(largest, tb.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-8) << "largest torque " << largest;
  EXPECT_GT(largest, 5.0);
}

TEST(PhysicsInverseDynamics, TorqueProfileAlongATrajectory) {
  const Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  const PhysicsModel model(arm);
  PhysicsData data(model);
  VecX q0 = VecX::Zero(3), q1(3);
  q1 << 0.5, 0.8, 1.0;
  const TimedTrajectory tr = time_path({q0, q1}, 1.0, TimingOptions{TimingMode::through_waypoints, 0.05, 0.0});
  const TorqueProfile p = inverse_dynamics(model, data, tr);
  ASSERT_EQ(p.time.size(), tr.time.size());
  ASSERT_EQ(p.joints, (std::vector<std::string>{"shoulder_yaw", "shoulder_pitch", "elbow"}));
  // at rest at both ends: the static torques
  EXPECT_LT((p.torque.front() - gravity_torques(model, data, q0)).norm(), 1e-9);
  EXPECT_LT((p.torque.back() - gravity_torques(model, data, q1)).norm(), 1e-9);
  EXPECT_GT(p.peak()[1], 0.0);
}

// ---- minimum-jerk timing ----------------------------------------------------------------

TEST(PhysicsTiming, StraightPathIsTheMinimumJerkProfile) {
  VecX a(2), b(2);
  a << 0.1, -0.3;
  b << 1.1, 0.5;
  // collinear waypoints in between are dropped: the same single profile
  const std::vector<VecX> path = {a, a + 0.25 * (b - a), a + 0.5 * (b - a), b};
  const double T = 2.0;
  for (TimingMode mode : {TimingMode::rest_at_waypoints, TimingMode::through_waypoints}) {
  const TimedTrajectory tr = time_path(path, T, TimingOptions{mode, 0.01, 0.0});
  EXPECT_EQ(tr.knot_time.size(), 2u);
  EXPECT_DOUBLE_EQ(tr.time.back(), T);
  EXPECT_EQ(tr.time.size(), 201u);
  double worst = 0.0;
  for (size_t i = 0; i < tr.time.size(); ++i) {
    const double s = tr.time[i] / T;
    const double pos = 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5);
    const double vel = (30 * s * s - 60 * s * s * s + 30 * s * s * s * s) / T;
    const double acc = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
    worst = std::max({worst, (tr.q[i] - (a + pos * (b - a))).cwiseAbs().maxCoeff(),
                      (tr.qd[i] - vel * (b - a)).cwiseAbs().maxCoeff(), (tr.qdd[i] - acc * (b - a)).cwiseAbs().maxCoeff()});
  }
  EXPECT_LT(worst, 1e-12);
  }
}

TEST(PhysicsTiming, ThroughWaypointsEndsAtRestAndIsSmooth) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(-0.15, 0.15);
  std::vector<VecX> path(1, VecX::Zero(4));
  for (int i = 0; i < 40; ++i) {
    VecX q = path.back();
    q[i % 4] += step(rng);  // a staircase, as SOO walks
    path.push_back(q);
  }
  const double T = 3.0;
  const TimedTrajectory tr = time_path(path, T, TimingOptions{TimingMode::through_waypoints, 0.01, 0.0});
  EXPECT_DOUBLE_EQ(tr.duration, T);
  EXPECT_DOUBLE_EQ(tr.time.back(), T);
  EXPECT_LT((tr.q.front() - path.front()).norm(), 1e-12);
  EXPECT_LT((tr.q.back() - path.back()).norm(), 1e-12);
  EXPECT_LT(tr.qd.front().norm() + tr.qdd.front().norm() + tr.qd.back().norm() + tr.qdd.back().norm(), 1e-9);
  // through every waypoint kept, at its time; knot times increase
  ASSERT_GE(tr.knot_time.size(), 10u);
  for (size_t k = 0; k < tr.knot_time.size(); ++k) {
    VecX q, qd, qdd;
    tr.evaluate(tr.knot_time[k], q, qd, qdd);
    EXPECT_LT((q - tr.knot_q[k]).norm(), 1e-10);
    if (k) {
      EXPECT_GT(tr.knot_time[k], tr.knot_time[k - 1]);
    }
  }
  // Velocity, acceleration and jerk continuous across the knots: one-sided extrapolations
  // from the left and from the right agree (a jump would show whole; a smooth function
  // differs by O(e^2) for the values, O(e) for the jerk).
  const double e = 1e-5;
  double jump_v = 0, jump_a = 0, jump_j = 0, scale_j = 0;
  auto at = [&](double t) {
    VecX q, qd, qdd;
    tr.evaluate(t, q, qd, qdd);
    return std::make_pair(qd, qdd);
  };
  for (size_t k = 1; k + 1 < tr.knot_time.size(); ++k) {
    const double t = tr.knot_time[k];
    const auto [v2l, a2l] = at(t - 2 * e);
    const auto [v1l, a1l] = at(t - e);
    const auto [v1r, a1r] = at(t + e);
    const auto [v2r, a2r] = at(t + 2 * e);
    jump_v = std::max(jump_v, ((2 * v1l - v2l) - (2 * v1r - v2r)).cwiseAbs().maxCoeff());
    jump_a = std::max(jump_a, ((2 * a1l - a2l) - (2 * a1r - a2r)).cwiseAbs().maxCoeff());
    const VecX jl = (a1l - a2l) / e, jr = (a2r - a1r) / e;
    jump_j = std::max(jump_j, (jr - jl).cwiseAbs().maxCoeff());
    scale_j = std::max(scale_j, jr.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(jump_v, 1e-6);
  EXPECT_LT(jump_a, 1e-4);
  EXPECT_LT(jump_j, 1e-2 * std::max(1.0, scale_j)) << scale_j;

  // the default timing stays on the path: every sample on one of its segments
  const TimedTrajectory rest = time_path(path, T);
  double off = 0.0;
  for (const VecX& q : rest.q) {
    double best = 1e9;
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      const VecX ab = path[i + 1] - path[i];
      const double u = std::clamp((q - path[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (q - (path[i] + u * ab)).norm());
    }
    off = std::max(off, best);
  }
  EXPECT_LT(off, 1e-12);
}

TEST(PhysicsTiming, RestAtWaypoints) {
  VecX a = VecX::Zero(2), b(2), c(2);
  b << 1.0, 0.0;
  c << 1.0, 0.25;
  const TimedTrajectory tr = time_path({a, b, c}, 1.5, TimingOptions{TimingMode::rest_at_waypoints, 0.01, 0.0});
  ASSERT_EQ(tr.knot_time.size(), 3u);
  // the segment of length 1 takes sqrt(1) / (sqrt(1) + sqrt(0.25)) of the time
  EXPECT_NEAR(tr.knot_time[1], 1.5 * 1.0 / 1.5, 1e-12);
  for (double t : tr.knot_time) {
    VecX q, qd, qdd;
    tr.evaluate(t, q, qd, qdd);
    EXPECT_LT(qd.norm() + qdd.norm(), 1e-12) << t;
  }
}

TEST(PhysicsTiming, SimplifyAndErrors) {
  VecX a = VecX::Zero(2), b(2), c(2);
  b << 0.5, 0.004;
  c << 1.0, 0.0;
  EXPECT_EQ(time_path({a, b, c}, 1.0).knot_time.size(), 3u);
  EXPECT_EQ(time_path({a, b, c}, 1.0, TimingOptions{TimingMode::through_waypoints, 0.01, 0.01}).knot_time.size(), 2u);
  // a single posture is a hold
  const TimedTrajectory hold = time_path({b}, 0.5);
  EXPECT_LT((hold.q.back() - b).norm(), 1e-15);
  EXPECT_THROW(time_path({}, 1.0), std::invalid_argument);
  EXPECT_THROW(time_path({a, c}, 0.0), std::invalid_argument);
  EXPECT_THROW(time_path({a, VecX::Zero(3)}, 1.0), std::invalid_argument);
}

// ---- replay -----------------------------------------------------------------------------

TEST(PhysicsReplay, SlowPlannedMotionTracksWithoutContact) {
  // The 3-DOF arm plans a reach with SOO past a box it does not touch, then replays it.
  Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  Scene scene;
  scene.obstacles.push_back(make_box("block", Vec3(0.35, 0.35, -0.1), Vec3(0.2, 0.2, 0.2)));
  const CollisionModel world(arm, scene);
  PlanProblem problem;
  problem.world = &world;
  problem.start = Vec3(0.0, 0.3, 0.4);
  problem.goal.target = Vec3(0.2, -0.4, 0.2);
  problem.goal.tolerance = 0.01;
  SooOptions soo;
  soo.step = 0.05;
  const PlanResult plan = plan_soo(problem, soo, nullptr);
  ASSERT_EQ(plan.status, PlanStatus::reached);
  ASSERT_GE(plan.path.size(), 10u);

  const PhysicsModel model(arm, scene);
  PhysicsData data(model);
  const TimedTrajectory tr = time_path(plan.path, 3.0);  // at rest at each corner of the path
  for (auto control : {ReplayOptions::Control::computed_torque, ReplayOptions::Control::pd}) {
    ReplayOptions opt;
    opt.control = control;
    opt.load.mass = 1.0;
    const ReplayResult r = replay(model, data, tr, opt);
    std::printf("[ replay   ] arm3dof %s, %zu waypoints over 3 s: max joint error %.3g rad (RMS %.3g), "
                "max hand error %.3g m, %zu contacts\n",
                control == ReplayOptions::Control::pd ? "PD" : "computed torque", plan.path.size(),
                r.max_joint_error, r.rms_joint_error, r.max_hand_error, r.contacts.size());
    EXPECT_EQ(r.steps, 3001);
    // what remains is mostly the semi-implicit Euler step's h^2/2 a per step (1 ms)
    EXPECT_LT(r.max_joint_error, 2e-3);
    EXPECT_LT(r.max_hand_error, 2e-3);
    EXPECT_FALSE(r.in_contact());
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_EQ(r.q.size(), 3000u);
  }
}

TEST(PhysicsReplay, ContactWhenTheMotionPassesThroughAnObstacle) {
  Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  Scene scene;
  scene.obstacles.push_back(make_box("post", Vec3(0.45, 0.0, 0.0), Vec3(0.06, 0.06, 0.6)));
  const PhysicsModel model(arm, scene);
  PhysicsData data(model);
  VecX a(3), b(3);
  a << -60 * deg, 0, 0;
  b << 60 * deg, 0, 0;  // the arm swings straight through the post
  const TimedTrajectory tr = time_path({a, b}, 1.5);
  const ReplayResult r = replay(model, data, tr);
  ASSERT_TRUE(r.in_contact());
  const ReplayContact& c = r.contacts.front();
  std::printf("[ replay   ] swing through a post: %s touches %s from %.3f s to %.3f s, max penetration %.3g m; "
              "max joint error %.3g rad\n",
              c.robot_geom.c_str(), c.other_geom.c_str(), c.first_time, c.last_time, c.max_penetration, r.max_joint_error);
  EXPECT_EQ(c.other_geom, "post");
  EXPECT_TRUE(c.robot_geom == "upper_arm" || c.robot_geom == "forearm") << c.robot_geom;
  EXPECT_TRUE(c.with_scene);
  EXPECT_GT(c.first_time, 0.3);
  EXPECT_GT(c.steps, 1);
  EXPECT_GT(r.max_joint_error, 0.05);  // the post stops the arm
}

TEST(PhysicsReplay, ComputedTorqueIsTheInverseDynamicsOfTheReplayedState) {
  // The replay's controller reads the forward step's own kinematics (mj_step1) instead of
  // computing them again: its torques must be, bit for bit, MuJoCo's constraint-free inverse
  // dynamics at the state it read, also while the arm presses into a post (contact forces in
  // the forward step) and carries a mass (the load's inertial force).
  Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  Scene scene;
  scene.obstacles.push_back(make_box("post", Vec3(0.45, 0.0, 0.0), Vec3(0.06, 0.06, 0.6)));
  const PhysicsModel model(arm, scene);
  PhysicsData data(model), check(model);
  VecX a(3), b(3);
  a << -60 * deg, 0.1, 0.2;
  b << 60 * deg, 0.4, -0.3;
  const TimedTrajectory tr = time_path({a, b}, 1.5);
  ReplayOptions opt;
  opt.load.mass = 1.5;
  const ReplayResult r = replay(model, data, tr, opt);
  ASSERT_TRUE(r.in_contact());
  ASSERT_EQ(r.q.size(), r.torque.size());
  ASSERT_EQ(r.qd.size(), r.torque.size());
  const double w = 2.0 * pi * opt.frequency;
  const double kp = w * w, kd = 2.0 * opt.damping_ratio * w;
  int compared = 0, pressing = 0;
  for (size_t k = 0; k < r.time.size(); k += 7) {
    VecX q_ref, qd_ref, qdd_ref;
    tr.evaluate(std::min(r.time[k], tr.duration), q_ref, qd_ref, qdd_ref);
    const VecX e = q_ref - r.q[k], ed = qd_ref - r.qd[k];
    const VecX acc = qdd_ref + kp * e + kd * ed;
    const VecX expected = inverse_dynamics(model, check, r.q[k], r.qd[k], acc, opt.load);
    for (int j = 0; j < 3; ++j) ASSERT_EQ(r.torque[k][j], expected[j]) << "step " << k << ", joint " << j;
    ++compared;
    pressing += e.cwiseAbs().maxCoeff() > 0.05;
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(pressing, 10);  // steps where the post holds the arm back
}

TEST(PhysicsReplay, PiecesFarFromTheMotionLeftOutTheSameReplay) {
  // A wall of triangles the arm presses into, and a field of triangles far behind it: with
  // only the pieces near the arm's swept links (MjcfOptions::pieces_near) the replay is the
  // same bit for bit (contacts, errors, torques), and the replayed links stayed inside the
  // planned boxes.
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  const auto quad = [&](const Vec3& o, const Vec3& u, const Vec3& w) {
    const int k = static_cast<int>(v.size());
    v.insert(v.end(), {o, o + u, o + u + w, o + w});
    t.push_back({k, k + 1, k + 2});
    t.push_back({k, k + 2, k + 3});
  };
  quad(Vec3(0.45, -0.3, -0.3), Vec3(0, 0.6, 0), Vec3(0, 0, 0.6));  // the wall at x = 0.45
  for (int i = 0; i < 20; ++i)                                       // far away, behind the base
    quad(Vec3(-2.0 - 0.1 * i, -0.5, -0.5), Vec3(0, 0.05, 0), Vec3(0, 0, 0.05));
  Scene scene;
  scene.obstacles.push_back(make_mesh("panels", v, t));
  const Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  VecX a(3), b(3);
  a << -60 * deg, 0.1, 0.2;
  b << 60 * deg, 0.4, -0.3;
  const TimedTrajectory tr = time_path({a, b}, 1.5);
  const std::vector<Eigen::AlignedBox3d> near = swept_link_bounds(arm, tr.q, 0.1);  // the planned samples
  ASSERT_EQ(near.size(), arm.links.size());
  MjcfOptions culled;
  culled.pieces_near = near;
  const std::string all_xml = make_mjcf(arm, scene), near_xml = make_mjcf(arm, scene, culled);
  const auto pieces = [](const std::string& xml) {
    size_t n = 0;
    for (size_t at = xml.find("name=\"panels/"); at != std::string::npos; at = xml.find("name=\"panels/", at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(pieces(all_xml), 2 * 42u);  // each piece: its geom and its mesh asset
  EXPECT_LT(pieces(near_xml), pieces(all_xml));
  EXPECT_GE(pieces(near_xml), 2 * 2u);  // the wall stays
  const PhysicsModel full(arm, scene), part(arm, scene, culled);
  PhysicsData df(full), dp(part);
  ReplayOptions opt;
  const ReplayResult rf = replay(full, df, tr, opt), rp = replay(part, dp, tr, opt);
  ASSERT_TRUE(rf.in_contact());
  EXPECT_EQ(rf.contacts.front().other_geom, "panels");
  ASSERT_EQ(rp.contacts.size(), rf.contacts.size());
  for (size_t i = 0; i < rf.contacts.size(); ++i) {
    EXPECT_EQ(rp.contacts[i].robot_geom, rf.contacts[i].robot_geom);
    EXPECT_EQ(rp.contacts[i].first_time, rf.contacts[i].first_time);
    EXPECT_EQ(rp.contacts[i].max_penetration, rf.contacts[i].max_penetration);
  }
  EXPECT_EQ(rp.max_joint_error, rf.max_joint_error);
  EXPECT_EQ(rp.rms_hand_error, rf.rms_hand_error);
  ASSERT_EQ(rp.torque.size(), rf.torque.size());
  for (size_t k = 0; k < rf.torque.size(); ++k) ASSERT_EQ(rp.torque[k], rf.torque[k]) << "step " << k;
  // The links' swept boxes: inside the planned ones grown by the wall's push-back at most.
  ASSERT_EQ(rf.link_bounds.size(), arm.links.size());
  for (size_t i = 0; i < near.size(); ++i) {
    EXPECT_FALSE(rf.link_bounds[i].isEmpty());
    EXPECT_TRUE(near[i].contains(rf.link_bounds[i])) << arm.links[i].name;
  }
}

TEST(PhysicsReplay, ContactFilterKeepsEveryContactMuJoCoFinds) {
  // The physics layer's contact filter (mjcb_contactfilter) leaves out the geom pairs whose
  // boxes are apart. Over random postures of a manikin among a turned box, a sphere, a
  // cylinder and a capsule (convex meshes of 64 and more vertices) and an open box of
  // triangle pieces, with self-collision on: MuJoCo's contacts with the filter are those
  // without it, in the same order, bit for bit; and the filter did leave pairs out.
  const Robot robot = make_manikin(member_from_description("female P50"));
  Scene scene;
  scene.obstacles.push_back(make_box("desk", Vec3(0.45, 0.0, 1.0), Vec3(0.3, 0.8, 0.04),
                                     Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()).toRotationMatrix()));
  scene.obstacles.push_back(make_sphere("ball", Vec3(0.2, -0.4, 1.3), 0.15));
  scene.obstacles.push_back(make_cylinder("post", Vec3(0.3, 0.35, 1.1), 0.05, 0.8, Vec3(0, 0.3, 1).normalized()));
  scene.obstacles.push_back(make_capsule("bar", Vec3(-0.3, 0.0, 1.5), 0.04, 0.9, Vec3(0, 1, 0)));
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  append_box_surface(v, t, Vec3(0.0, 0.0, 0.85), Vec3(0.5, 0.5, 0.5), 0.25);
  t.erase(t.begin(), t.begin() + 8);  // one face left open
  scene.obstacles.push_back(make_mesh("crate", v, t));
  MjcfOptions opt;
  opt.self_collision = true;
  const PhysicsModel phys(robot, scene, opt);  // installs the filter
  const mjfConFilt filter = mjcb_contactfilter;
  ASSERT_NE(filter, nullptr);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "manikin_contact_filter";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "model.xml").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(phys.mjcf().c_str(), f);
    std::fclose(f);
  }
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(m) << err;
  mjData* d = mj_makeData(m);
  // the filter, counting the pairs of a scene geom (world body) and a robot geom it leaves out
  static mjfConFilt wrapped;
  static int scene_pairs_left_out;
  wrapped = filter;
  scene_pairs_left_out = 0;
  const mjfConFilt counting = [](const mjModel* mm, mjData* dd, int g1, int g2) {
    const int out = wrapped(mm, dd, g1, g2);
    if (out && (mm->geom_bodyid[g1] == 0) != (mm->geom_bodyid[g2] == 0)) ++scene_pairs_left_out;
    return out;
  };
  std::vector<int> qpos;  // our DOF k -> MuJoCo's qpos address
  for (int k = 0; k < robot.model.num_dof(); ++k)
    qpos.push_back(m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, robot.model.joint(robot.model.frame_of_dof(k)).name.c_str())]);
  std::mt19937 rng(7);
  int contacts = 0, postures_in_contact = 0;
  for (int i = 0; i < 400; ++i) {
    const VecX q = random_posture(robot.model, rng);
    for (int k = 0; k < robot.model.num_dof(); ++k) d->qpos[qpos[static_cast<size_t>(k)]] = q[k];
    mj_kinematics(m, d);
    mjcb_contactfilter = counting;
    mj_collision(m, d);
    const std::vector<mjContact> filtered(d->contact, d->contact + d->ncon);
    mjcb_contactfilter = nullptr;  // MuJoCo's own filter
    mj_collision(m, d);
    ASSERT_EQ(static_cast<int>(filtered.size()), d->ncon) << "posture " << i;
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& a = filtered[static_cast<size_t>(c)];
      const mjContact& b = d->contact[c];
      ASSERT_EQ(a.geom1, b.geom1) << "posture " << i << " contact " << c;
      ASSERT_EQ(a.geom2, b.geom2);
      ASSERT_EQ(a.dist, b.dist);
      for (int j = 0; j < 3; ++j) ASSERT_EQ(a.pos[j], b.pos[j]);
      for (int j = 0; j < 9; ++j) ASSERT_EQ(a.frame[j], b.frame[j]);
    }
    contacts += d->ncon;
    postures_in_contact += d->ncon > 0;
  }
  mjcb_contactfilter = filter;
  mj_deleteData(d);
  mj_deleteModel(m);
  std::printf("[ contacts ] 400 postures: %d contacts in %d of them; %d scene pairs left out by their boxes\n",
              contacts, postures_in_contact, scene_pairs_left_out);
  EXPECT_GT(postures_in_contact, 40);
  EXPECT_GT(scene_pairs_left_out, 1000);
}

TEST(PhysicsReplay, HoldAfterTheEnd) {
  const Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  const PhysicsModel model(arm);
  PhysicsData data(model);
  VecX a(3), b(3);
  a << 0.2, 0.3, 0.4;
  b << -0.3, 0.6, 1.0;
  ReplayOptions opt;
  opt.hold = 0.5;
  opt.record = false;
  const ReplayResult r = replay(model, data, time_path({a, b}, 1.0), opt);
  EXPECT_EQ(r.steps, 1501);
  EXPECT_TRUE(r.q.empty());
  EXPECT_LT(r.max_joint_error, 1e-3);
}

TEST(PhysicsReplay, ConcaveMeshKeepsItsOpeningAsTriangles) {
  // An open box (no wall towards the arm) around the forearm's end: the triangles leave the
  // forearm free, as FCL does; MuJoCo's convex hull of the same mesh fills the opening.
  const double x0 = 0.5, x1 = 0.8, w = 0.1;
  std::vector<Vec3> v = {{x0, -w, -w}, {x1, -w, -w}, {x1, w, -w}, {x0, w, -w},
                         {x0, -w, w},  {x1, -w, w},  {x1, w, w},  {x0, w, w}};
  std::vector<std::array<int, 3>> t = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},   // bottom, top
                                       {0, 1, 5}, {0, 5, 4}, {3, 7, 6}, {3, 6, 2},   // sides
                                       {1, 2, 6}, {1, 6, 5}};                        // back; no front
  Scene scene;
  scene.obstacles.push_back(make_mesh("open_box", v, t));
  const Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  VecX a = VecX::Zero(3), b(3);
  b << 0.05, 0.05, -0.05;
  const TimedTrajectory tr = time_path({a, b, a}, 1.0);
  for (auto mode : {MjcfOptions::MeshCollision::triangles, MjcfOptions::MeshCollision::convex_hull}) {
    MjcfOptions o;
    o.mesh_collision = mode;
    const PhysicsModel model(arm, scene, o);
    PhysicsData data(model);
    const ReplayResult r = replay(model, data, tr);
    if (mode == MjcfOptions::MeshCollision::triangles) {
      EXPECT_FALSE(r.in_contact()) << r.contacts.front().robot_geom << " / " << r.contacts.front().other_geom;
      EXPECT_LT(r.max_joint_error, 1e-3);
    } else {
      ASSERT_TRUE(r.in_contact());
      EXPECT_EQ(r.contacts.front().robot_geom, "forearm");
      EXPECT_EQ(r.contacts.front().other_geom, "open_box");
    }
  }
}

TEST(PhysicsReplay, ManikinReachPlannedInTheOffice) {
  // The office example's P5 woman takes the mouse; the planned motion replayed over 4 s.
  const Scenario s = load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/office/mouse-female-p5.yaml");
  const CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult plan = plan_scenario(s, world);
  ASSERT_EQ(plan.status, PlanStatus::reached);
  const PhysicsModel model(s.robot, s.scene);
  PhysicsData data(model);
  const TimedTrajectory tr = time_path(plan.path, 4.0);
  ReplayOptions opt;
  opt.load.mass = 0.1;  // the mouse
  const ReplayResult r = replay(model, data, tr, opt);
  std::printf("[ replay   ] office P5 mouse, %zu waypoints over 4 s: max joint error %.3g rad, max hand error %.3g m, "
              "%zu contacts\n",
              plan.path.size(), r.max_joint_error, r.max_hand_error, r.contacts.size());
  for (const ReplayContact& c : r.contacts)
    std::printf("             contact %s / %s at %.3f s, %.3g m\n", c.robot_geom.c_str(), c.other_geom.c_str(), c.first_time,
                c.max_penetration);
  EXPECT_LT(r.max_joint_error, 1e-3);
  EXPECT_LT(r.max_hand_error, 1e-3);
  EXPECT_TRUE(r.warnings.empty());
  // and the torques at the shoulder along it stay below what a hanging-arm posture needs x 10
  const TorqueProfile p = inverse_dynamics(model, data, tr, opt.load);
  EXPECT_GT(p.peak()[6], 1.0);
  EXPECT_LT(p.peak()[6], 40.0);
}

// ---- MJCF -------------------------------------------------------------------------------

TEST(PhysicsMjcf, FlatMeshesAndNamesLoad) {
  Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  Scene scene;
  // a flat mesh (one triangle): MuJoCo gets a thin slab; a prism; names with XML characters
  scene.obstacles.push_back(make_mesh("sheet <1> & \"two\"", {Vec3(0.5, 0, 0), Vec3(0.6, 0, 0), Vec3(0.5, 0.1, 0)}, {{{0, 1, 2}}}));
  scene.obstacles.push_back(make_triangle_prism("upper_arm", Vec3(0.3, 0.3, 0), Vec3(0.4, 0.3, 0), Vec3(0.3, 0.4, 0), 0.02));
  scene.obstacles.push_back(make_sphere("ball", Vec3(-0.5, 0, 0.2), 0.05));
  const std::string xml = make_mjcf(arm, scene);
  EXPECT_NE(xml.find("<compiler angle=\"radian\""), std::string::npos);
  EXPECT_NE(xml.find("sheet &lt;1&gt; &amp; &quot;two&quot;"), std::string::npos);
  EXPECT_NE(xml.find("name=\"upper_arm_2\""), std::string::npos);  // the obstacle, renamed
  EXPECT_NE(xml.find("convex hull"), std::string::npos);
  const PhysicsModel model(arm, scene);
  EXPECT_EQ(model.num_dof(), 3);
  EXPECT_DOUBLE_EQ(model.timestep(), 0.001);
  EXPECT_TRUE(model.gravity().isApprox(Vec3(0, 0, -9.81)));
}

TEST(PhysicsMjcf, ExportedScenarioOpensAndHoldsStill) {
  for (const char* file : {"examples/paper/arm3dof-concave.yaml", "examples/paper/scara-local-minimum.yaml",
                           "examples/office/sequence-female-p50-sitting.yaml"}) {
    const Scenario s = load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/" + file);
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("manikin_mjcf_" + s.name);
    std::filesystem::remove_all(dir);
    const std::string xml_path = write_mjcf_files(s, dir.string());
    EXPECT_EQ(xml_path, (dir / "model.xml").string());
    char err[2000] = "";
    mjModel* m = mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err);
    ASSERT_TRUE(m) << file << ": " << err;
    EXPECT_EQ(m->nu, s.robot.model.num_dof());
    EXPECT_EQ(m->nkey, 1);
    // from the keyframe, the servos hold the start posture for a second of simulated time
    mjData* d = mj_makeData(m);
    mj_resetDataKeyframe(m, d, 0);
    // the keyframe is the start posture, joint by joint (MuJoCo's qpos is in the XML's order)
    const KinematicModel& km = s.robot.model;
    for (int k = 0; k < km.num_dof(); ++k) {
      const int jid = mj_name2id(m, mjOBJ_JOINT, km.joint(km.frame_of_dof(k)).name.c_str());
      ASSERT_GE(jid, 0);
      EXPECT_EQ(d->qpos[m->jnt_qposadr[jid]], s.start[k]) << file << " joint " << k;
      EXPECT_EQ(d->ctrl[mj_name2id(m, mjOBJ_ACTUATOR, km.joint(km.frame_of_dof(k)).name.c_str())], s.start[k]);
    }
    const std::vector<mjtNum> q0(d->qpos, d->qpos + m->nq);
    while (d->time < 1.0) mj_step(m, d);
    double drift = 0.0;
    for (int i = 0; i < m->nq; ++i) drift = std::max(drift, std::abs(d->qpos[i] - q0[static_cast<size_t>(i)]));
    int warnings = 0;
    for (int i = 0; i < mjNWARNING; ++i) warnings += d->warning[i].number;
    EXPECT_EQ(warnings, 0) << file;
    EXPECT_LT(drift, 0.5) << file;  // a servo sags under gravity, it does not fall or explode
    std::printf("[ export   ] %s: %d bodies, %d geoms, %d meshes; 1 s from the keyframe: drift %.3g rad\n", file,
                m->nbody, m->ngeom, m->nmesh, drift);
    mj_deleteData(d);
    mj_deleteModel(m);
    std::filesystem::remove_all(dir);
  }
}

TEST(PhysicsMjcf, KitchenExportAndReplay) {
  // The kitchen's CAD meshes (../shared/data beside the clone): the cupboard, door and
  // counter as triangle pieces, the 4740-triangle mug whole (a mesh file, its hull).
  const std::string scenes = std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/scenes";
  if (!std::filesystem::exists(scenes)) GTEST_SKIP() << "no shared data folder " << scenes;
  const Scenario s = load_scenario(std::string(MANIKIN_SOURCE_DIR) + "/examples/kitchen/mug-high-shelf-male-p95.yaml");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "manikin_mjcf_kitchen";
  std::filesystem::remove_all(dir);
  const std::string xml_path = write_mjcf_files(s, dir.string());
  EXPECT_TRUE(std::filesystem::exists(dir / "meshes" / "mug.stl"));
  char err[2000] = "";
  mjModel* m = mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err);
  ASSERT_TRUE(m) << err;
  EXPECT_GT(m->ngeom, 200);
  mj_deleteModel(m);
  std::filesystem::remove_all(dir);

  // The P95 man reaches into the cupboard: as triangles MuJoCo lets him, as the cupboard's
  // hull it would not.
  const CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult plan = plan_scenario(s, world);
  ASSERT_TRUE(plan.collision_free);
  const TimedTrajectory tr = time_path(plan.path, 4.0);
  const PhysicsModel model(s.robot, s.scene);
  PhysicsData data(model);
  const ReplayResult r = replay(model, data, tr);
  // The cupboard, its door and the counter are triangles in MuJoCo as in our checks: the hand
  // passes them. The mug alone is its convex hull there (its handle's hole filled), so a hand
  // that takes the mug by the handle, free for our triangles, may touch that hull, and only it.
  bool mug_touched = false;
  for (const ReplayContact& c : r.contacts) {
    EXPECT_EQ(c.other_geom, "mug") << c.robot_geom << " / " << c.other_geom;
    mug_touched = mug_touched || c.other_geom == "mug";
  }
  if (!mug_touched) {
    EXPECT_LT(r.max_joint_error, 1e-3);
  }
  MjcfOptions hull;
  hull.mesh_collision = MjcfOptions::MeshCollision::convex_hull;
  const PhysicsModel filled(s.robot, s.scene, hull);
  PhysicsData filled_data(filled);
  const ReplayResult rh = replay(filled, filled_data, tr);
  ASSERT_TRUE(rh.in_contact());
  EXPECT_EQ(rh.contacts.front().other_geom, "cupboard");
}

TEST(PhysicsMjcf, RejectsBadInput) {
  Robot arm = make_arm3dof(0.4, 0.3, 0.025);
  MjcfOptions o;
  o.keyframe = VecX::Zero(2);
  EXPECT_THROW(make_mjcf(arm, Scene{}, o), std::invalid_argument);
  arm.inertia.push_back(LinkInertia{"bad", 7, 1.0, Vec3::Zero(), Mat3::Identity()});
  EXPECT_THROW(make_mjcf(arm, Scene{}), std::invalid_argument);
  Robot arm2 = make_arm3dof(0.4, 0.3, 0.025);
  MjcfOptions servo;
  servo.actuators = true;
  EXPECT_THROW(PhysicsModel(arm2, Scene{}, servo), std::invalid_argument);
}
