// Retargeting markers onto members (retarget.hpp) and the mapping files (mocap_mapping.hpp):
// known joint angles recovered from synthetic markers, fits that find the subject's size, the
// shared recordings (skipped when ../shared/data is absent), located mapping errors.
#include "manikin/manikin.hpp"
#include "manikin/mocap.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/retarget.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

using namespace manikin;

namespace {

const std::string kData = std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/mocap";
constexpr double kDeg = pi / 180.0;

// Markers of a mapping computed on a member at postures qs (the manikin's world, which for a
// fixed-root mapping with identity axes is the lab), with Gaussian noise of `noise` m.
MarkerTrajectory synthetic(const Robot& robot, const MarkerMapping& mapping, const Member& member,
                           const std::vector<VecX>& qs, double noise, unsigned seed) {
  MarkerIk ik(robot, mapping, member);
  MarkerTrajectory t;
  t.file = "synthetic";
  t.rate = 100.0;
  t.file_units = "m";
  for (const MarkerPoint& p : mapping.points) t.labels.push_back(p.marker);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  const Mat3 to_lab = mapping.lab_to_world.transpose();
  for (const VecX& q : qs)
    for (const Vec3& p : ik.model_points(q)) t.positions.push_back(to_lab * (p + Vec3(n(rng), n(rng), n(rng))));
  return t;
}

// A reach forward and up with the right arm, the trunk turning and bending a little.
std::vector<VecX> reach_motion(const KinematicModel& model, int frames) {
  std::vector<VecX> qs;
  const VecX start = manikin_posture(model, "standing");
  for (int f = 0; f < frames; ++f) {
    const double u = 0.5 - 0.5 * std::cos(pi * f / (frames - 1));
    VecX q = start;
    q[model.dof_index("lumbar_flexion")] = 15 * kDeg * u;
    q[model.dof_index("lumbar_rotation")] = 10 * kDeg * u;
    q[model.dof_index("neck_flexion")] = 10 * kDeg * u;
    q[model.dof_index("r_shoulder_flexion")] = 70 * kDeg * u;
    q[model.dof_index("r_shoulder_abduction")] = (10 + 15 * u) * kDeg;
    q[model.dof_index("r_shoulder_rotation")] = 20 * kDeg * u;
    q[model.dof_index("r_elbow_flexion")] = (20 + 60 * u) * kDeg;
    q[model.dof_index("r_forearm_pronation")] = 40 * kDeg * u;
    q[model.dof_index("l_shoulder_flexion")] = 20 * kDeg * u;
    q[model.dof_index("l_elbow_flexion")] = (20 + 30 * u) * kDeg;
    qs.push_back(q);
  }
  return qs;
}

}  // namespace

TEST(Retarget, RecoversKnownJointAnglesFromThirteenNoisyMarkers) {
  const Member member = member_from_description("female P50");
  const Robot robot = make_manikin(member);
  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  ASSERT_EQ(mapping.points.size(), 13u);
  const std::vector<VecX> truth = reach_motion(robot.model, 120);
  const MarkerTrajectory rec = synthetic(robot, mapping, member, truth, 0.001, 7);
  const MocapMotion motion = retarget(rec, mapping, robot, member);
  ASSERT_EQ(motion.postures.size(), truth.size());
  // Per joint RMS over the frames (the first frame starts from the standing posture, so all
  // frames count).
  for (int d : motion.dofs) {
    double sum = 0.0;
    for (std::size_t f = 0; f < truth.size(); ++f) sum += std::pow(motion.postures[f][d] - truth[f][d], 2);
    const double rms_deg = std::sqrt(sum / static_cast<double>(truth.size())) / kDeg;
    const std::string name = robot.model.dof_names()[static_cast<std::size_t>(d)];
    // The noise sets the bound, through how far the markers sit from the joint's axis: the
    // forearm's two styloids are 2.7 cm off the pronation axis (1 mm / (27 mm sqrt 2) = 1.5
    // deg per frame, whatever the estimator), the humerus's rotation is seen through the
    // forearm only once the elbow bends; the other joints are recovered within 0.5 deg.
    const double bound = name.find("pronation") != std::string::npos ? 2.0
                         : name.find("shoulder_rotation") != std::string::npos ? 1.0 : 0.5;
    EXPECT_LT(rms_deg, bound) << name;
  }
  // The residuals are the noise: about sqrt(3) mm per marker.
  double mean_rms = 0.0;
  for (double r : motion.rms) mean_rms += r;
  mean_rms /= static_cast<double>(motion.rms.size());
  EXPECT_LT(mean_rms, 0.0025);
  EXPECT_GT(mean_rms, 0.0005);
}

TEST(Retarget, FreeRootFindsTheBodyTurnedAndMovedInTheLab) {
  // The Vicon mapping (pelvis markers, root free) on markers of a seated member whose lab frame
  // is turned 30 deg and moved: the fit finds the joint angles and the placement.
  const Member member = member_from_description("male P50");
  const Robot robot = make_manikin(member);
  MarkerMapping mapping = builtin_marker_mapping("vicon_upper_limb");
  std::vector<VecX> truth = reach_motion(robot.model, 40);
  const VecX sit = manikin_posture(robot.model, "sitting");
  for (VecX& q : truth) {
    for (int d : manikin_joint_group(robot.model, "right_leg")) q[d] = sit[d];
    for (int d : manikin_joint_group(robot.model, "left_leg")) q[d] = sit[d];
    for (int d : manikin_joint_group(robot.model, "neck")) q[d] = 0;
    for (int d : manikin_joint_group(robot.model, "left_arm")) q[d] = sit[d];
  }
  MarkerTrajectory rec = synthetic(robot, mapping, member, truth, 0.0005, 3);
  Pose lab = Pose::Identity();
  lab.linear() = Eigen::AngleAxisd(30 * kDeg, Vec3::UnitZ()).toRotationMatrix();
  lab.translation() = Vec3(0.7, 0.2, -0.3);
  for (Vec3& p : rec.positions) p = lab * p;
  const MocapMotion motion = retarget(rec, mapping, robot, member);
  for (int d : motion.dofs) {
    double worst = 0.0;
    for (std::size_t f = 0; f < truth.size(); ++f) worst = std::max(worst, std::abs(motion.postures[f][d] - truth[f][d]));
    const std::string name = robot.model.dof_names()[static_cast<std::size_t>(d)];
    EXPECT_LT(worst / kDeg, name.find("pronation") != std::string::npos ? 3.5 : 2.0) << name;
  }
  EXPECT_LT(motion.rms.back(), 0.002);
}

TEST(Retarget, FitFindsTheSubjectsSize) {
  // Markers of a tall man fitted from a P50 start: the stature comes out within 3 cm and the
  // static frame's residual drops.
  const Member subject = member_from_description("male stature 1.90 m");
  const Robot robot = make_manikin(subject);
  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  const MarkerTrajectory rec = synthetic(robot, mapping, subject, reach_motion(robot.model, 5), 0.0005, 11);
  const MemberFit fit = fit_member(rec, mapping, member_from_description("male P50"), 0, {}, false);
  EXPECT_NEAR(fit.member.stature, 1.90, 0.03);
  EXPECT_LT(fit.rms_after, fit.rms_before / 3);
  EXPECT_FALSE(fit.fitted.empty());
}

TEST(Retarget, GapsAreBridgedOrReportedNeverZero) {
  const Member member = member_from_description("female P50");
  const Robot robot = make_manikin(member);
  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  const std::vector<VecX> truth = reach_motion(robot.model, 100);
  MarkerTrajectory rec = synthetic(robot, mapping, member, truth, 0.0, 1);
  const int rwra = rec.marker("RWRA");
  const std::size_t nm = rec.labels.size();
  for (int f = 20; f < 30; ++f) rec.positions[static_cast<std::size_t>(f) * nm + static_cast<std::size_t>(rwra)] = Vec3::Constant(NAN);  // 0.1 s: bridged
  for (int f = 50; f < 90; ++f) rec.positions[static_cast<std::size_t>(f) * nm + static_cast<std::size_t>(rwra)] = Vec3::Constant(NAN);  // 0.4 s: reported
  const MocapMotion motion = retarget(rec, mapping, robot, member);
  EXPECT_EQ(motion.bridged_samples, 10);
  bool reported = false;
  for (const std::string& w : motion.warnings) reported |= w.find("RWRA") != std::string::npos && w.find("51-90") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_TRUE(std::isnan(motion.residuals[60][static_cast<std::size_t>(rwra)]));
  EXPECT_FALSE(std::isnan(motion.residuals[25][static_cast<std::size_t>(rwra)]));
}

TEST(Retarget, ThroughputOnTheWholeBody) {
  // Not a timing test: a long trial runs through and every frame converges near the truth.
  const Member member = member_from_description("male P95");
  const Robot robot = make_manikin(member);
  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  const MarkerTrajectory rec = synthetic(robot, mapping, member, reach_motion(robot.model, 600), 0.001, 5);
  const MocapMotion motion = retarget(rec, mapping, robot, member);
  for (double r : motion.rms) ASSERT_LT(r, 0.004);
}

TEST(MarkerMapping, ShippedMappingsReadAndNameTheirMarkers) {
  for (const std::string& name : builtin_marker_mappings()) {
    const MarkerMapping m = builtin_marker_mapping(name);
    EXPECT_EQ(m.name, name);
    EXPECT_GE(m.points.size(), 3u) << name;
    EXPECT_NEAR(m.lab_to_world.determinant(), 1.0, 1e-12) << name;
  }
  EXPECT_THROW(builtin_marker_mapping("vicon_upper_limp"), InputError);
  try {
    marker_mapping("vicon_upper_limp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vicon_upper_limb"), std::string::npos) << e.what();
  }
}

TEST(MarkerMapping, ErrorsAreLocated) {
  auto message = [](const std::string& text) {
    try {
      parse_marker_mapping(text, "m.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("markers:\n  - {marker: A, frame: r_elbw}\n").find("m.yaml:2:"), std::string::npos);
  EXPECT_NE(message("markers:\n  - {marker: A, frame: r_elbw}\n").find("r_elbow"), std::string::npos);
  EXPECT_NE(message("axes: {forward: x, left: x, up: z}\nmarkers: [{marker: A, frame: r_hand}]\n").find("twice"),
            std::string::npos);
  EXPECT_NE(message("axes: {forward: x, left: -y, up: z}\nmarkers: [{marker: A, frame: r_hand}]\n").find("mirror"),
            std::string::npos);
  EXPECT_NE(message("markers:\n  - {marker: A, frame: r_hand}\n  - {marker: A, frame: r_wrist}\n").find("m.yaml:3:"),
            std::string::npos);
  EXPECT_NE(message("markers:\n  - {marker: A, frame: r_hand, wieght: 2}\n").find("weight"), std::string::npos);
  EXPECT_NE(message("markers:\n  - {marker: A, frame: r_hand, weight: -1}\n").find("positive"), std::string::npos);
  EXPECT_NE(message("joints: [right_arn]\nmarkers: [{marker: A, frame: r_hand}]\n").find("right_arm"), std::string::npos);
  EXPECT_NE(message("reference_stature: 1750\nmarkers: [{marker: A, frame: r_hand}]\n").find("unit"), std::string::npos);
  EXPECT_NE(message("").find("empty"), std::string::npos);
  EXPECT_NE(message("markers: [").find("m.yaml:"), std::string::npos);
}

// ---- the shared recordings -------------------------------------------------------------------

#define NEED(path)                                                                      \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "not here: " << (path) << " (../shared/data is absent)"

TEST(RetargetShared, Arm26ElbowFlexes) {
  const std::string file = kData + "/trc/arm26_elbow_flex.trc";
  NEED(file);
  const MarkerTrajectory rec = read_trc(file);
  const MarkerMapping mapping = guess_marker_mapping(rec, false);
  EXPECT_EQ(mapping.name, "arm26");
  const MemberFit fit = fit_member(rec, mapping, member_from_description("male P50"), 0);
  const Robot robot = make_manikin(fit.member);
  const MocapMotion motion = retarget(rec, fit.mapping, robot, fit.member);
  const KinematicModel& model = robot.model;
  const int elbow = model.dof_index("r_elbow_flexion");
  const int flex = model.dof_index("r_shoulder_flexion");
  const int abd = model.dof_index("r_shoulder_abduction");
  EXPECT_LT(motion.postures.front()[elbow] / kDeg, 10.0);
  EXPECT_NEAR(motion.postures.back()[elbow] / kDeg, 90.0, 10.0);
  for (const VecX& q : motion.postures) {
    EXPECT_LT(std::abs(q[flex] - motion.postures.front()[flex]) / kDeg, 5.0);
    EXPECT_LT(std::abs(q[abd] - motion.postures.front()[abd]) / kDeg, 5.0);
  }
  // arm26's elbow axis is not the manikin's (its carrying angle): about 1 cm at 90 deg.
  for (double r : motion.rms) EXPECT_LT(r, 0.015);
}

TEST(RetargetShared, ViconUpperLimbFitsWithinTwoCentimetres) {
  const std::string file = kData + "/c3d/vicon_upper_limb_box.c3d";
  NEED(file);
  const MarkerTrajectory rec = read_c3d(file);
  const MarkerMapping mapping = guess_marker_mapping(rec, false);
  EXPECT_EQ(mapping.name, "vicon_upper_limb");
  const MarkerBinding bind = bind_markers(rec, mapping);
  EXPECT_TRUE(bind.missing.empty());
  const MemberFit fit = fit_member(rec, mapping, member_from_description("female P50"), 0);
  const Robot robot = make_manikin(fit.member);
  const MocapMotion motion = retarget(rec, fit.mapping, robot, fit.member);
  std::vector<double> rms = motion.rms;
  std::sort(rms.begin(), rms.end());
  // The manikin has no shoulder girdle: the acromion and the trunk markers move with the
  // scapula and the skin, which the rigid trunk cannot follow (docs/validation.md).
  EXPECT_LT(rms[rms.size() / 2], 0.02);
}

TEST(RetargetShared, CmuBvhOnTheWholeBody) {
  const std::string file = kData + "/bvh/cmu_131_01.bvh";
  NEED(file);
  const BvhMotion bvh = read_bvh(file);
  const MarkerMapping mapping = builtin_marker_mapping("cmu_bvh");
  const MarkerTrajectory rec = bvh_as_markers(bvh, mapping.scale);
  EXPECT_EQ(bind_markers(rec, mapping).missing.size(), 0u);
  const MemberFit fit = fit_member(rec, mapping, member_from_description("male P50"), 0);
  const Robot robot = make_manikin(fit.member);
  RetargetOptions o;
  o.frame_count = 200;
  const MocapMotion motion = retarget(rec, fit.mapping, robot, fit.member, o);
  std::vector<double> rms = motion.rms;
  std::sort(rms.begin(), rms.end());
  EXPECT_LT(rms[rms.size() / 2], 0.03);
}
