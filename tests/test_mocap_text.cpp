// The text motion-capture readers: TRC (OpenSim) and BVH, on the shared recordings and on
// malformed files written here.
#include "manikin/mocap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace manikin;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/mocap/";

#define NEED(path)                                                                      \
  if (!fs::exists(path)) GTEST_SKIP() << "the shared mocap data is absent: " << (path)

double distance(const MarkerTrajectory& t, size_t f, int a, int b) { return (t.at(f, a) - t.at(f, b)).norm(); }

// The message a parser gives for a text, or "(accepted)".
template <class Parse>
std::string error_of(Parse parse, const std::string& text, const std::string& file) {
  try {
    (void)parse(text, file);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return "(accepted)";
}

}  // namespace

TEST(Trc, ReadsOpenSimsArmRecordingInMetres) {
  const std::string f = kData + "trc/arm26_elbow_flex.trc";
  NEED(f);
  const MarkerTrajectory t = read_trc(f);
  ASSERT_EQ(t.labels.size(), 3u);
  EXPECT_EQ(t.labels[0], "r_acromion");
  EXPECT_EQ(t.labels[2], "r_radius_styloid");
  EXPECT_EQ(t.frame_count(), 121u);
  EXPECT_DOUBLE_EQ(t.rate, 120.0);
  EXPECT_EQ(t.file_units, "mm");
  EXPECT_NEAR(t.at(0, 0).y(), 0.83950547557, 1e-12);  // 839.5 mm
  // The elbow flexes from straight to about 90 degrees while the shoulder stays still: the
  // angle at the epicondyle between the acromion and the styloid.
  auto elbow = [&](size_t fr) {
    const Vec3 u = t.at(fr, 0) - t.at(fr, 1), v = t.at(fr, 2) - t.at(fr, 1);
    return std::acos(u.dot(v) / (u.norm() * v.norm())) * 180.0 / pi;
  };
  EXPECT_GT(elbow(0), 170.0);
  EXPECT_NEAR(elbow(120), 90.0, 10.0);
  EXPECT_LT((t.at(120, 0) - t.at(0, 0)).norm(), 0.005);
  // Segment lengths are nearly rigid: the humerus markers keep their distance within 2 mm.
  for (size_t fr = 0; fr < t.frame_count(); fr += 10) EXPECT_NEAR(distance(t, fr, 0, 1), distance(t, 0, 0, 1), 2e-3);
  EXPECT_TRUE(t.warnings.empty());
}

TEST(Trc, ReadsACommaSeparatedViconExportWithGaps) {
  const std::string f = kData + "trc/vicon_upper_limb_box.trc";
  NEED(f);
  const MarkerTrajectory t = read_trc(f);
  EXPECT_EQ(t.labels.size(), 51u);
  // The header says 652 frames; this excerpt of the recording holds 93: read, with a warning.
  EXPECT_EQ(t.frame_count(), 93u);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("NumFrames says 652"), std::string::npos);
  EXPECT_DOUBLE_EQ(t.rate, 100.0);
  EXPECT_GE(t.marker("EPICl"), 0);
  EXPECT_EQ(t.marker("nope"), -1);
  size_t present = 0;
  for (const Vec3& p : t.positions) present += p.allFinite();
  EXPECT_GT(present, t.positions.size() / 2);
  for (const Vec3& p : t.positions) {
    if (p.allFinite()) {
      EXPECT_LT(p.norm(), 3.0);
    }
  }
}

TEST(Trc, MalformedFilesAreLocatedErrors) {
  const std::string good =
      "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "100\t100\t2\t2\tmm\n"
      "Frame#\tTime\tA\t\t\tB\t\t\n"
      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
      "\n"
      "1\t0\t1\t2\t3\t4\t5\t6\n"
      "2\t0.01\t1\t2\t3\t\t\t\n";
  const MarkerTrajectory t = parse_trc(good, "x.trc");
  ASSERT_EQ(t.frame_count(), 2u);
  EXPECT_NEAR(t.at(0, 1).z(), 0.006, 1e-15);
  EXPECT_TRUE(std::isnan(t.at(1, 1).x()));  // a gap, not a zero
  EXPECT_TRUE(t.at(1, 0).allFinite());
  auto error = [](const std::string& text) { return error_of(parse_trc, text, "bad.trc"); };
  EXPECT_NE(error("").find("bad.trc"), std::string::npos);
  std::string units = good;
  units.replace(units.find("mm"), 2, "furlong");
  EXPECT_NE(error(units).find("unknown Units 'furlong'"), std::string::npos);
  std::string letter = good;
  letter.replace(letter.rfind("\t5\t"), 3, "\tx\t");
  EXPECT_NE(error(letter).find("bad.trc:7"), std::string::npos) << error(letter);
  std::string many = good;
  many.replace(many.find("\t2\t2\tmm"), 7, "\t9\t2\tmm");
  EXPECT_EQ(parse_trc(many, "m.trc").warnings.size(), 1u);  // fewer rows than promised: a warning
  std::string few = good;
  few.replace(few.find("\t2\t2\tmm"), 7, "\t1\t2\tmm");
  EXPECT_NE(error(few).find("more frames than NumFrames"), std::string::npos) << error(few);
  std::string huge = good;
  huge.replace(huge.find("\t2\t2\tmm"), 7, "\t99999999999\t2\tmm");
  EXPECT_NE(error(huge).find("more than the file can hold"), std::string::npos) << error(huge);
  // Every truncation is an error or a shorter valid file, never a crash.
  for (size_t n = 0; n < good.size(); ++n) (void)error(good.substr(0, n));
}

TEST(Bvh, ReadsTheCmuSkeletonWithItsChannelOrders) {
  const std::string f = kData + "bvh/cmu_131_01.bvh";
  NEED(f);
  const BvhMotion m = read_bvh(f);
  EXPECT_EQ(m.frame_count(), 994u);
  EXPECT_NEAR(m.frame_time, 0.0083333, 1e-9);
  int joints = 0;
  for (const BvhJoint& j : m.joints) joints += !j.end_site;
  EXPECT_EQ(joints, 31);
  const int arm = m.joint("LeftShoulder"), hip = m.joint("LeftHip");
  ASSERT_GE(arm, 0);
  ASSERT_GE(hip, 0);
  // Arm joints use Z X Y, the rest Z Y X (the data's README).
  using C = BvhJoint::Channel;
  EXPECT_EQ(m.joints[static_cast<size_t>(arm)].channels, (std::vector<C>{C::z_rotation, C::x_rotation, C::y_rotation}));
  EXPECT_EQ(m.joints[static_cast<size_t>(hip)].channels, (std::vector<C>{C::z_rotation, C::y_rotation, C::x_rotation}));
  EXPECT_EQ(m.joints[0].channels.size(), 6u);
  // Bones are rigid: the distance between a joint and its parent is its offset's length.
  for (size_t fr : {size_t(0), size_t(500), size_t(993)}) {
    const std::vector<Vec3> p = bvh_joint_positions(m, fr);
    for (size_t i = 1; i < m.joints.size(); ++i)
      EXPECT_NEAR((p[i] - p[static_cast<size_t>(m.joints[i].parent)]).norm(), m.joints[i].offset.norm(), 1e-9) << m.joints[i].name;
  }
}

TEST(Bvh, ReadsTabsAfterFramesAndZxyRotations) {
  const std::string f = kData + "bvh/mocapbank_30hz.bvh";
  NEED(f);
  const BvhMotion m = read_bvh(f);
  EXPECT_EQ(m.frame_count(), 455u);
  EXPECT_NEAR(m.frame_time, 0.033333, 1e-9);
  int joints = 0;
  for (const BvhJoint& j : m.joints) joints += !j.end_site;
  EXPECT_EQ(joints, 19);
  EXPECT_GE(m.joint("LeftElbow"), 0);
}

TEST(Bvh, RotationsComposeInTheOrderWritten) {
  // A root turned 90 deg about z then 90 deg about x (Z X order): its child's offset (1, 0, 0)
  // goes to Rz(90) Rx(90) (1, 0, 0) = (0, 1, 0).
  const std::string text =
      "HIERARCHY\nROOT r\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT c\n\t{\n\t\tOFFSET 1 0 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\n"
      "MOTION\nFrames:\t1\nFrame Time: 0.01\n10 20 30 90 90 0 0 0 0\n";
  const BvhMotion m = parse_bvh(text, "t.bvh");
  const std::vector<Vec3> p = bvh_joint_positions(m, 0);
  EXPECT_TRUE(p[0].isApprox(Vec3(10, 20, 30)));
  EXPECT_TRUE((p[1] - p[0]).isApprox(Vec3(0, 1, 0), 1e-12)) << (p[1] - p[0]).transpose();
  // the end site: (0, 1, 0) in the child's frame, which has the root's rotation
  EXPECT_TRUE((p[2] - p[1]).isApprox(Vec3(0, 0, 1), 1e-12)) << (p[2] - p[1]).transpose();
}

TEST(Bvh, MalformedFilesAreLocatedErrors) {
  const std::string good =
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n1 2 3\n4 5 6\n";
  ASSERT_EQ(parse_bvh(good, "g.bvh").frame_count(), 2u);
  auto error = [](const std::string& text) { return error_of(parse_bvh, text, "bad.bvh"); };
  std::string channel = good;
  channel.replace(channel.find("Yposition"), 9, "Wposition");
  EXPECT_NE(error(channel).find("bad.bvh:5"), std::string::npos) << error(channel);
  EXPECT_NE(error(channel).find("unknown channel 'Wposition'"), std::string::npos);
  std::string frames = good;
  frames.replace(frames.find("Frames: 2"), 9, "Frames: 2000000000");
  EXPECT_NE(error(frames).find("more than the rest of the file can hold"), std::string::npos) << error(frames);
  EXPECT_NE(error(good + "7\n").find("more values"), std::string::npos);
  std::string deep = "HIERARCHY\nROOT r\n";
  for (int i = 0; i < 300; ++i) deep += "{\nOFFSET 0 0 0\nCHANNELS 0\nJOINT j" + std::to_string(i) + "\n";
  EXPECT_NE(error(deep).find("nested more than 256"), std::string::npos);
  for (size_t n = 0; n < good.size(); ++n) {
    const std::string e = error(good.substr(0, n));
    EXPECT_TRUE(e == "(accepted)" || e.find("bad.bvh") != std::string::npos) << n;
  }
}

TEST(MocapFiles, OnlyRegularFilesOfBoundedSize) {
  EXPECT_THROW((void)read_trc("/dev/zero"), InputError);
  EXPECT_THROW((void)read_bvh("/"), InputError);
  EXPECT_THROW((void)read_bvh("/nonexistent.bvh"), InputError);
}
