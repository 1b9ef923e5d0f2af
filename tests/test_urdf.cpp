// URDF robots (io/urdf.cpp): the frames against independent computations (the URDF's own
// composition of origins and axis rotations, the published UR5 DH and Franka Panda MDH tables),
// geometry, errors located in the URDF, and URDF robots in scenarios.
#include "manikin/collision.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"
#include "manikin/urdf.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>

namespace fs = std::filesystem;
using namespace manikin;

namespace {

fs::path temp_dir(const std::string& name) { return test_support::test_folder("urdf-" + name); }
void write(const fs::path& p, const std::string& text) { test_support::write_text(p, text); }

// A UR5-like arm in the layout of ROS-Industrial's ur_description (joint origins with pitch
// 90 degree turns, axes along y and z), with the UR5's published dimensions (m).
const char* kUr5 = R"(<?xml version="1.0"?>
<robot name="ur5_like">
  <link name="base_link">
    <collision><origin xyz="0 0 0.019"/><geometry><cylinder radius="0.075" length="0.038"/></geometry></collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <collision><origin xyz="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
    <inertial><mass value="3.7"/><origin xyz="0 0 0"/><inertia ixx="0.0102" ixy="0" ixz="0" iyy="0.0102" iyz="0" izz="0.00666"/></inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.570796325 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <collision><origin xyz="0 0 0.2125"/><geometry><cylinder radius="0.05" length="0.32"/></geometry></collision>
    <inertial><mass value="8.393"/><origin xyz="0 0 0.28"/><inertia ixx="0.2269" ixy="0" ixz="0" iyy="0.2269" iyz="0" izz="0.0151"/></inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <collision><origin xyz="0 0 0.196"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.570796325 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_1_link"/>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_2_link"/>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_3_link">
    <collision><origin xyz="0 0.05 0" rpy="1.570796325 0 0"/><geometry><box size="0.06 0.06 0.04"/></geometry></collision>
  </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.570796325"/>
  </joint>
  <link name="tool0"/>
</robot>
)";

// The Franka Emika Panda's arm as its URDF writes it (origins turned by +-90 degrees about x,
// every axis along z), with the published dimensions (m).
const char* kPanda = R"(<robot name="panda_like">
  <link name="panda_link0"><collision><origin xyz="-0.04 0 0.05"/><geometry><box size="0.2 0.15 0.1"/></geometry></collision></link>
  <joint name="panda_joint1" type="revolute"><parent link="panda_link0"/><child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/></joint>
  <link name="panda_link1"><collision><origin xyz="0 0 -0.1"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision></link>
  <joint name="panda_joint2" type="revolute"><parent link="panda_link1"/><child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/></joint>
  <link name="panda_link2"><collision><origin xyz="0 -0.12 0" rpy="1.570796326794897 0 0"/><geometry><cylinder radius="0.055" length="0.12"/></geometry></collision></link>
  <joint name="panda_joint3" type="revolute"><parent link="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/></joint>
  <link name="panda_link3"/>
  <joint name="panda_joint4" type="revolute"><parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/></joint>
  <link name="panda_link4"><collision><origin xyz="-0.04 0.08 0" rpy="1.570796326794897 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision></link>
  <joint name="panda_joint5" type="revolute"><parent link="panda_link4"/><child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/></joint>
  <link name="panda_link5"><collision><origin xyz="0 0 -0.13"/><geometry><cylinder radius="0.045" length="0.16"/></geometry></collision></link>
  <joint name="panda_joint6" type="revolute"><parent link="panda_link5"/><child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/></joint>
  <link name="panda_link6"/>
  <joint name="panda_joint7" type="revolute"><parent link="panda_link6"/><child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/></joint>
  <link name="panda_link7"><collision><origin xyz="0 0 0.05"/><geometry><sphere radius="0.04"/></geometry></collision></link>
  <joint name="panda_joint8" type="fixed"><parent link="panda_link7"/><child link="panda_link8"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <link name="panda_link8"/>
</robot>
)";

Pose origin(const Vec3& xyz, const Vec3& rpy) {
  Pose T = Pose::Identity();
  T.translation() = xyz;
  // URDF: fixed-axis roll, pitch, yaw = Rz(yaw) Ry(pitch) Rx(roll)
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                   .toRotationMatrix();
  return T;
}

// The URDF's own forward kinematics, composed directly: T_link = T_parent T_origin Rot(axis, q).
struct Chain {
  struct J {
    std::string child;
    Pose origin;
    Vec3 axis;  // zero for a fixed joint
  };
  std::vector<J> joints;
  std::map<std::string, Pose> links(const VecX& q) const {
    std::map<std::string, Pose> out;
    Pose T = Pose::Identity();
    int k = 0;
    for (const J& j : joints) {
      T = T * j.origin;
      if (j.axis.norm() > 0) T = T * Pose(Eigen::AngleAxisd(q[k++], j.axis));
      out[j.child] = T;
    }
    return out;
  }
};

const double h = 1.570796325, hp = 1.570796326794897;
const Chain kUr5Chain{{{"shoulder_link", origin({0, 0, 0.089159}, {0, 0, 0}), Vec3::UnitZ()},
                       {"upper_arm_link", origin({0, 0.13585, 0}, {0, h, 0}), Vec3::UnitY()},
                       {"forearm_link", origin({0, -0.1197, 0.425}, {0, 0, 0}), Vec3::UnitY()},
                       {"wrist_1_link", origin({0, 0, 0.39225}, {0, h, 0}), Vec3::UnitY()},
                       {"wrist_2_link", origin({0, 0.093, 0}, {0, 0, 0}), Vec3::UnitZ()},
                       {"wrist_3_link", origin({0, 0, 0.09465}, {0, 0, 0}), Vec3::UnitY()},
                       {"tool0", origin({0, 0.0823, 0}, {0, 0, h}), Vec3::Zero()}}};
const Chain kPandaChain{{{"panda_link1", origin({0, 0, 0.333}, {0, 0, 0}), Vec3::UnitZ()},
                         {"panda_link2", origin({0, 0, 0}, {-hp, 0, 0}), Vec3::UnitZ()},
                         {"panda_link3", origin({0, -0.316, 0}, {hp, 0, 0}), Vec3::UnitZ()},
                         {"panda_link4", origin({0.0825, 0, 0}, {hp, 0, 0}), Vec3::UnitZ()},
                         {"panda_link5", origin({-0.0825, 0.384, 0}, {-hp, 0, 0}), Vec3::UnitZ()},
                         {"panda_link6", origin({0, 0, 0}, {hp, 0, 0}), Vec3::UnitZ()},
                         {"panda_link7", origin({0.088, 0, 0}, {hp, 0, 0}), Vec3::UnitZ()},
                         {"panda_link8", origin({0, 0, 0.107}, {0, 0, 0}), Vec3::Zero()}}};

VecX random_posture(const KinematicModel& m, std::mt19937& rng) {
  VecX q(m.num_dof());
  for (int k = 0; k < m.num_dof(); ++k) {
    std::uniform_real_distribution<double> u(m.lower_limits()[k], m.upper_limits()[k]);
    q[k] = u(rng);
  }
  return q;
}

void expect_frames_match(const UrdfRobot& ur, const Chain& chain, int samples) {
  const KinematicModel& m = ur.robot.model;
  KinematicData data(m);
  std::mt19937 rng(7);
  double worst_p = 0, worst_R = 0;
  for (int s = 0; s < samples; ++s) {
    const VecX q = s == 0 ? VecX::Zero(m.num_dof()).cwiseMax(m.lower_limits()).cwiseMin(m.upper_limits()).eval()
                          : random_posture(m, rng);
    forward_kinematics(m, data, q);
    for (const auto& [link, T] : chain.links(q)) {
      const int f = ur.frame_of_link(link);
      ASSERT_GE(f, 0) << link;
      worst_p = std::max(worst_p, (data.frames[f].p - T.translation()).norm());
      worst_R = std::max(worst_R, (data.frames[f].R - T.linear()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_R, 1e-12);
}

}  // namespace

TEST(MdhDecompose, EveryRigidTransformIsAProductOfRows) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int two_rows = 0;
  for (int s = 0; s < 500; ++s) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    T.translation() = Vec3(u(rng), u(rng), u(rng));
    if (s % 5 == 1) T.linear() = Eigen::AngleAxisd(u(rng) * 3, Vec3::UnitZ()).toRotationMatrix();  // parallel z
    if (s % 5 == 2) T.linear() = Mat3::Identity();
    if (s % 5 == 3) T.translation() = Vec3(u(rng), 0, 0);
    Pose P = Pose::Identity();
    const auto rows = mdh_decompose(T);
    ASSERT_GE(rows.size(), 1u);
    ASSERT_LE(rows.size(), 2u);
    two_rows += rows.size() == 2;
    for (const MdhParameters& p : rows) {
      MdhJoint J;
      J.type = JointType::fixed;
      J.alpha = p.alpha;
      J.d = p.d;
      J.theta = p.theta;
      J.r = p.r;
      P = P * mdh_transform(J, 0.0);
    }
    EXPECT_LT((P.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "sample " << s;
  }
  EXPECT_GT(two_rows, 100);  // general poses need the second row
}

TEST(MdhDecompose, AnMdhRowStaysOneRowWithItsParameters) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int s = 0; s < 200; ++s) {
    MdhJoint J;
    J.type = JointType::fixed;
    J.alpha = u(rng);
    J.d = u(rng) / 3;
    J.theta = u(rng);
    J.r = u(rng) / 3;
    const auto rows = mdh_decompose(mdh_transform(J, 0.0));
    ASSERT_EQ(rows.size(), 1u) << "sample " << s;
    // The same transform (the parameters may differ by the sign conventions of the normal).
    MdhJoint K = J;
    K.alpha = rows[0].alpha;
    K.d = rows[0].d;
    K.theta = rows[0].theta;
    K.r = rows[0].r;
    EXPECT_LT((mdh_transform(K, 0).matrix() - mdh_transform(J, 0).matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Urdf, Ur5FramesEqualTheUrdfsOwnComposition) {
  const UrdfRobot ur = parse_urdf(kUr5, "ur5.urdf", {.end_effector = "tool0"});
  const KinematicModel& m = ur.robot.model;
  ASSERT_EQ(m.num_dof(), 6);
  EXPECT_EQ(m.dof_names(), (std::vector<std::string>{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                                     "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"}));
  EXPECT_EQ(m.end_effector(), ur.frame_of_link("tool0"));
  expect_frames_match(ur, kUr5Chain, 200);
}

// The UR5's published DH parameters (Universal Robots): ur_description's base_link is the DH
// base turned half a turn about z, and its joint angles are the DH angles.
TEST(Urdf, Ur5ToolPositionEqualsThePublishedDhTable) {
  const UrdfRobot ur = parse_urdf(kUr5, "ur5.urdf", {.end_effector = "tool0"});
  const KinematicModel& m = ur.robot.model;
  KinematicData data(m);
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823}, a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {pi / 2, 0, 0, pi / 2, -pi / 2, 0};
  std::mt19937 rng(11);
  double worst = 0;
  for (int s = 0; s < 100; ++s) {
    const VecX q = s == 0 ? VecX::Zero(6).eval() : random_posture(m, rng);
    Pose T = Pose(Eigen::AngleAxisd(pi, Vec3::UnitZ()));
    for (int i = 0; i < 6; ++i)  // standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)
      T = T * Pose(Eigen::AngleAxisd(q[i], Vec3::UnitZ())) * Eigen::Translation3d(0, 0, d[i]) *
          Eigen::Translation3d(a[i], 0, 0) * Pose(Eigen::AngleAxisd(alpha[i], Vec3::UnitX()));
    forward_kinematics(m, data, q);
    worst = std::max(worst, (data.frames[m.end_effector()].p - T.translation()).norm());
    if (s == 0) {
      EXPECT_NEAR(data.frames[m.end_effector()].p.x(), 0.81725, 1e-6);
      EXPECT_NEAR(data.frames[m.end_effector()].p.y(), 0.19145, 1e-6);
      EXPECT_NEAR(data.frames[m.end_effector()].p.z(), -0.005491, 1e-6);
    }
  }
  EXPECT_LT(worst, 1e-6);  // the URDF's pi/2 is written to 9 digits
}

TEST(Urdf, PandaIsItsPublishedMdhTableRowForRow) {
  const UrdfRobot ur = parse_urdf(kPanda, "panda.urdf", {.end_effector = "panda_link8"});
  const KinematicModel& m = ur.robot.model;
  ASSERT_EQ(m.num_dof(), 7);
  expect_frames_match(ur, kPandaChain, 200);
  // Franka's MDH (Craig) table: every joint origin has the MDH form, so no ".origin" frames.
  for (const MdhJoint& J : m.joints()) EXPECT_EQ(J.name.find(".origin"), std::string::npos) << J.name;
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088}, d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -pi / 2, pi / 2, pi / 2, -pi / 2, pi / 2, pi / 2};
  std::vector<MdhJoint> table;
  for (int i = 0; i < 7; ++i) {
    MdhJoint J;
    J.name = "j" + std::to_string(i + 1);
    J.antecedent = i - 1;
    J.alpha = alpha[i];
    J.d = a[i];
    J.r = d[i];
    table.push_back(J);
  }
  MdhJoint flange;
  flange.name = "flange";
  flange.antecedent = 6;
  flange.type = JointType::fixed;
  flange.r = 0.107;
  table.push_back(flange);
  const KinematicModel franka(table);
  KinematicData a_data(m), b_data(franka);
  std::mt19937 rng(13);
  for (int s = 0; s < 100; ++s) {
    const VecX q = random_posture(m, rng);
    forward_kinematics(m, a_data, q);
    forward_kinematics(franka, b_data, q);
    EXPECT_LT((a_data.frames[m.end_effector()].p - b_data.frames[7].p).norm(), 1e-12);
    EXPECT_LT((a_data.frames[m.end_effector()].R - b_data.frames[7].R).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Urdf, GeometryAndMassesOfTheLinks) {
  const UrdfRobot ur = parse_urdf(kUr5, "ur5.urdf", {.end_effector = "tool0"});
  const Robot& r = ur.robot;
  // The base link's cylinder does not move: an obstacle of the robot, not a link shape.
  ASSERT_EQ(ur.base_obstacles.size(), 1u);
  EXPECT_EQ(ur.base_obstacles[0].name, "base_link");
  // shoulder (cylinder r 0.06, l 0.15: the box 12 x 12 x 15 cm holds it in less volume than
  // the capsule), upper arm (r 0.05, l 0.32: the capsule is smaller), forearm, wrist 3 (a
  // turned box).
  ASSERT_EQ(r.links.size(), 4u);
  EXPECT_EQ(r.links[0].kind, LinkShape::Kind::box);
  EXPECT_LT((r.links[0].size - Vec3(0.12, 0.12, 0.15)).norm(), 1e-12);
  EXPECT_EQ(r.links[1].kind, LinkShape::Kind::capsule);
  EXPECT_DOUBLE_EQ(r.links[1].radius, 0.05);
  EXPECT_LT((r.links[1].b - r.links[1].a - Vec3(0, 0, 0.32)).norm(), 1e-12);
  EXPECT_EQ(r.links[3].kind, LinkShape::Kind::box);
  EXPECT_NE(r.links[3].frame, ur.frame_of_link("wrist_3_link"));  // its own turned frame
  // The box's centre lies 5 cm along wrist_3_link's y.
  KinematicData data(r.model);
  forward_kinematics(r.model, data, r.neutral);
  const Frame& W = data.frames[ur.frame_of_link("wrist_3_link")];
  const Frame& B = data.frames[r.links[3].frame];
  EXPECT_LT((B.p - (W.p + W.R * Vec3(0, 0.05, 0))).norm(), 1e-12);
  // Inertials: the two links that have them, in their link frames.
  ASSERT_EQ(r.inertia.size(), 2u);
  EXPECT_DOUBLE_EQ(r.inertia[1].mass, 8.393);
  EXPECT_EQ(r.inertia[1].frame, ur.frame_of_link("upper_arm_link"));
  EXPECT_DOUBLE_EQ(r.inertia[1].com.z(), 0.28);
  // Adjacent links may touch; the shoulder and the forearm may not.
  const auto allowed = [&](int a, int b) {
    return std::find(r.allowed_contacts.begin(), r.allowed_contacts.end(), std::make_pair(a, b)) != r.allowed_contacts.end();
  };
  EXPECT_TRUE(allowed(0, 1));
  EXPECT_TRUE(allowed(1, 2));
  EXPECT_FALSE(allowed(0, 2));
}

TEST(Urdf, AMeshLinkIsTheCapsuleThatHoldsIt) {
  const fs::path dir = temp_dir("mesh");
  fs::create_directories(dir / "meshes");
  // A 0.3 x 0.1 x 0.1 box as an ASCII STL, long along x.
  std::ostringstream stl;
  stl << "solid bar\n";
  const Vec3 c[8] = {{0, -.05, -.05}, {.3, -.05, -.05}, {.3, .05, -.05}, {0, .05, -.05},
                     {0, -.05, .05},  {.3, -.05, .05},  {.3, .05, .05},  {0, .05, .05}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (const auto& t : f) {
    stl << "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) stl << "vertex " << c[t[k]].x() << " " << c[t[k]].y() << " " << c[t[k]].z() << "\n";
    stl << "endloop\nendfacet\n";
  }
  stl << "endsolid bar\n";
  write(dir / "meshes" / "bar.stl", stl.str());
  write(dir / "arm.urdf", R"(<robot name="bar_arm">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="bar"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="bar"><collision><geometry><mesh filename="package://bar_description/meshes/bar.stl" scale="1 1 2"/></geometry></collision></link>
</robot>)");
  fs::create_directories(dir / "bar_description");
  fs::rename(dir / "meshes", dir / "bar_description" / "meshes");
  const UrdfRobot ur = load_urdf((dir / "arm.urdf").string());
  ASSERT_EQ(ur.robot.links.size(), 1u);
  const LinkShape& s = ur.robot.links[0];
  EXPECT_EQ(s.kind, LinkShape::Kind::capsule);
  // Every corner (z scaled by 2) lies within the capsule.
  for (const Vec3& v : c) {
    const Vec3 p(v.x(), v.y(), 2 * v.z());
    const Vec3 ab = s.b - s.a;
    const double t = std::clamp((p - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    EXPECT_LE((p - (s.a + t * ab)).norm(), s.radius + 1e-9);
  }
  EXPECT_NEAR(std::abs((s.b - s.a).normalized().x()), 1.0, 1e-6);  // along the bar
  EXPECT_NEAR(s.radius, std::hypot(0.05, 0.1), 1e-6);
  ASSERT_EQ(ur.notes.size(), 1u);
  EXPECT_NE(ur.notes[0].find("bar.stl (12 triangles) as a capsule"), std::string::npos) << ur.notes[0];
  fs::remove_all(dir);
}

TEST(Urdf, ErrorsSayWhereInTheUrdf) {
  const auto message = [](const std::string& text, const UrdfOptions& o = {}) {
    try {
      parse_urdf(text, "bad.urdf", o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("<robot name='x'>\n  <link name='a'>\n</robot>").rfind("bad.urdf:3:", 0), 0u)
      << message("<robot name='x'>\n  <link name='a'>\n</robot>");
  EXPECT_NE(message("<robot name='x'>\n  <link name='a'>\n</robot>").find("the XML does not parse"), std::string::npos);
  EXPECT_NE(message("<mujoco/>").find("the root element must be <robot>"), std::string::npos);
  const std::string floating = R"(<robot name="f">
  <link name="a"/>
  <link name="b"/>
  <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>
</robot>)";
  EXPECT_EQ(message(floating).rfind("bad.urdf:4:3: error: joint 'free' is floating", 0), 0u) << message(floating);
  const std::string mimic = R"(<robot name="m">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>
</robot>)";
  EXPECT_NE(message(mimic).find("bad.urdf:4:3: error: joint 'j2' mimics 'j1'"), std::string::npos) << message(mimic);
  // urdfdom's own refusal (a revolute joint without limits), pointed at the joint it names.
  const std::string nolimit = R"(<robot name="n">
  <link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint>
</robot>)";
  EXPECT_NE(message(nolimit).find("urdfdom rejects the model"), std::string::npos) << message(nolimit);
  EXPECT_NE(message(kPanda, {.end_effector = "panda_link88"}).find("did you mean 'panda_link8'"), std::string::npos)
      << message(kPanda, {.end_effector = "panda_link88"});
  const std::string two_leaves = R"(<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="c"/></joint>
</robot>)";
  EXPECT_NE(message(two_leaves).find("2 leaf links (b, c): say which is the end effector"), std::string::npos)
      << message(two_leaves);
  const std::string missing_mesh = R"(<robot name="t">
  <link name="a"/>
  <link name="b"><collision><geometry><mesh filename="nowhere.stl"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
</robot>)";
  EXPECT_NE(message(missing_mesh).find("bad.urdf:3:3: error: link 'b': mesh 'nowhere.stl'"), std::string::npos)
      << message(missing_mesh);
  EXPECT_NE(message(std::string("<robot>\0</robot>", 16)).find("NUL"), std::string::npos);
  // A truncated UTF-8 sequence (TinyXML would read past the text): refused where it starts.
  EXPECT_EQ(message("<robot name='x'>\n  <link name='a\xc3\xa9'/><link name='\xed\xed\n"),
            "bad.urdf:2:32: error: the text is not UTF-8 (a malformed byte sequence here): a URDF is XML in UTF-8");
  const std::string loop = R"(<robot name="l">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="continuous"><parent link="b"/><child link="c"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="b"/></joint>
</robot>)";
  EXPECT_NE(message(loop).find("bad.urdf:5:3: error: link 'b' is the child of two joints ('j1' and 'j3')"), std::string::npos)
      << message(loop);
  const std::string cycle = R"(<robot name="l">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="continuous"><parent link="c"/><child link="b"/></joint>
  <joint name="j2" type="continuous"><parent link="b"/><child link="c"/></joint>
</robot>)";
  EXPECT_NE(message(cycle).find("the joints form a loop through link 'b'"), std::string::npos) << message(cycle);
  std::string chain = "<robot name='c'>\n<link name='l0'/>\n";
  for (int k = 1; k <= 1001; ++k)
    chain += "<link name='l" + std::to_string(k) + "'/><joint name='j" + std::to_string(k) +
             "' type='continuous'><parent link='l" + std::to_string(k - 1) + "'/><child link='l" + std::to_string(k) +
             "'/></joint>\n";
  EXPECT_NE(message(chain + "</robot>").find("more than 1000 links or joints"), std::string::npos);
  try {
    load_urdf("/dev/zero");
    ADD_FAILURE() << "no error for /dev/zero";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

TEST(Urdf, ScenarioPlansWithAUrdfRobot) {
  const fs::path dir = temp_dir("scenario");
  write(dir / "panda.urdf", kPanda);
  write(dir / "reach.yaml", R"(name: panda-reach
units: {length: cm, angle: deg}
robot: {urdf: panda.urdf, end_effector: panda_link8, base: {position: [0, 0, 0]}}
start: {panda_joint4: -90, panda_joint6: 90}
target: [45, 20, 40]
tolerance: 1
obstacles:
  - {type: box, name: wall, center: [30, -30, 40], size: [40, 4, 80]}
planner: {algorithm: soo-auto}
)");
  const Scenario s = load_scenario((dir / "reach.yaml").string());
  EXPECT_EQ(s.robot.model.num_dof(), 7);
  EXPECT_EQ(s.robot.name, "panda_like");
  const CollisionModel world(s.robot, s.scene, s.collision);
  CollisionData cd(world);
  EXPECT_FALSE(in_collision(world, cd, s.start));
  const PlanResult r = plan_scenario(s, world);
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
  EXPECT_LT(r.final_distance, 0.01);

  write(dir / "bad.yaml", "robot: {urdf: panda.urdf, end_effector: panda_hand}\ntarget: [0.3, 0, 0.4]\n");
  try {
    load_scenario((dir / "bad.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.column(), 41);  // at 'panda_hand' 
    EXPECT_NE(e.message().find("no link 'panda_hand'"), std::string::npos) << e.what();
  }
  write(dir / "broken.urdf", "<robot name='x'>\n<link name='a'>\n</robot>\n");
  write(dir / "broken.yaml", "robot: {urdf: broken.urdf}\ntarget: [0.3, 0, 0.4]\n");
  try {
    load_scenario((dir / "broken.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(e.message().find("URDF 'broken.urdf' (line 3, column"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Urdf, TheRobotAtAPostureAsObstacles) {
  const UrdfRobot ur = parse_urdf(kUr5, "ur5.urdf", {.end_effector = "tool0"});
  VecX q = VecX::Zero(6);
  q[1] = -pi / 2;  // upper arm straight up
  const std::vector<Obstacle> obs = robot_obstacles(ur, q, "cobot/");
  ASSERT_EQ(obs.size(), 5u);  // the base's cylinder and the four link shapes
  EXPECT_EQ(obs[0].name, "cobot/base_link");
  EXPECT_EQ(obs[2].name, "cobot/upper_arm_link");
  // The upper arm's capsule now stands above the shoulder: its centre about 0.30 m up.
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  for (const Vec3& v : obs[2].vertices) {
    lo = lo.cwiseMin(obs[2].pose * v);
    hi = hi.cwiseMax(obs[2].pose * v);
  }
  EXPECT_NEAR(0.5 * (lo.z() + hi.z()), 0.089159 + 0.2125, 1e-3);
  EXPECT_THROW(robot_obstacles(ur, VecX::Zero(5), "x"), std::invalid_argument);
}

TEST(Urdf, ACobotBesideTheManikin) {
  const fs::path dir = temp_dir("cobot");
  write(dir / "ur5.urdf", kUr5);
  // The person reaches for a part on the bench; the cobot stands at the bench's far end with
  // its arm raised over the bench, between the person and a second part.
  write(dir / "shared.yaml", R"(name: shared-bench
units: {length: cm, angle: deg}
robot: {preset: manikin, member: male P50}
target: [45, -25, 100]
tolerance: 1.5
obstacles:
  - {type: box, name: bench, center: [60, 0, 45], size: [60, 120, 90]}
  - type: robot
    name: cobot
    urdf: ur5.urdf
    base: {position: [70, 40, 90], rotation: [0, 0, 180]}
    joints: {shoulder_lift_joint: -60, elbow_joint: 60}
planner: {algorithm: soo-auto, active: [right_arm], step: 3}
)");
  const Scenario s = load_scenario((dir / "shared.yaml").string());
  std::vector<std::string> names;
  for (const Obstacle& o : s.scene.obstacles) names.push_back(o.name);
  EXPECT_EQ(names, (std::vector<std::string>{"bench", "cobot/base_link", "cobot/shoulder_link", "cobot/upper_arm_link",
                                             "cobot/forearm_link", "cobot/wrist_3_link"}));
  // The cobot's base cylinder stands on the bench top at its base position.
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  for (const Vec3& v : s.scene.obstacles[1].vertices) {
    lo = lo.cwiseMin(s.scene.obstacles[1].pose * v);
    hi = hi.cwiseMax(s.scene.obstacles[1].pose * v);
  }
  EXPECT_NEAR(lo.z(), 0.90, 1e-6);
  EXPECT_NEAR(0.5 * (lo.x() + hi.x()), 0.70, 1e-6);
  const CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult r = plan_scenario(s, world);
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);

  write(dir / "bad.yaml", R"(robot: {preset: manikin, member: male P50}
target: [0.45, -0.25, 1.0]
obstacles:
  - {type: robot, urdf: ur5.urdf, joints: {elbow: 0.5}}
)");
  try {
    load_scenario((dir / "bad.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(e.message().find("unknown joint 'elbow' of 'ur5.urdf'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("elbow_joint"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
