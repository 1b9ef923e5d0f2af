// Tasks of the virtual human: reach with an orientation, look, hold, sequences; the seated
// manikin and the start-posture forms of a scenario.
#include "manikin/manikin.hpp"
#include "manikin/result.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace manikin;

namespace {

const double deg = pi / 180.0;

std::string office_yaml(const std::string& tasks, const std::string& extra = "") {
  return "name: t\n"
         "units: {length: cm, angle: deg}\n"
         "robot: {preset: manikin, member: female P50, stance: sitting, seat_height: 45}\n"
         "start: {posture: sitting, r_shoulder_flexion: 30, r_elbow_flexion: 70}\n"
         "targets:\n"
         "  mouse: [42, -22, 76]\n"
         "  screen: [83.5, 10, 105]\n"
         "tasks:\n" +
         tasks +
         "obstacles:\n"
         "  - {type: box, name: desk, center: [60, 0, 70], size: [40, 120, 4]}\n"
         "  - {type: box, name: screen, center: [85, 0, 115], size: [3, 60, 35]}\n"
         "  - {type: box, name: seat, center: [0, 0, 43], size: [45, 45, 4]}\n"
         "planner: {algorithm: soo, step: 3, self_collision: true, resolution: 0.5}\n"
         "interventions:\n"
         "  - {on_stall: 1, set_step: 1.5}\n"
         "  - {on_stall: 2, set_step: 0.75}\n"
         "  - {on_stall: 3, set_step: 0.4}\n" +
         extra;
}

std::string error_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "s.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Angle of the right palm normal (hand frame +y) from straight down.
double palm_down_angle(const Scenario& s, const VecX& q) {
  KinematicData kin(s.robot.model);
  forward_kinematics(s.robot.model, kin, q);
  const Frame& h = kin.frames[static_cast<size_t>(s.robot.model.frame_index("r_hand"))];
  return std::acos(std::clamp(h.R.col(1).dot(Vec3(0, 0, -1)), -1.0, 1.0));
}

}  // namespace

TEST(GoalError, ReachLookAndOrientationMeasures) {
  Robot r = make_manikin(member_from_description("female P50"));
  CollisionModel world(r, Scene{});
  PlanProblem p;
  p.world = &world;
  Frame f;
  f.p = Vec3(0.1, 0.2, 0.3);
  p.goal.target = Vec3(0.1, 0.2, 0.34);
  p.goal.tolerance = 0.05;
  GoalError e = goal_error(p, f);
  EXPECT_NEAR(e.distance, 0.04, 1e-12);
  EXPECT_EQ(e.angle, 0.0);
  EXPECT_TRUE(e.reached);

  // A whole rotation: 30 deg about z away from the target rotation.
  p.goal.orientation = OrientationKind::rotation;
  p.goal.rotation = Mat3::Identity();
  f.R = Eigen::AngleAxisd(30 * deg, Vec3::UnitZ()).toRotationMatrix();
  p.goal.angle_tolerance = 20 * deg;
  p.goal.orientation_weight = 0.1;
  e = goal_error(p, f);
  EXPECT_NEAR(e.angle, 30 * deg, 1e-12);
  EXPECT_NEAR(e.cost, 0.04 + 0.1 * 30 * deg, 1e-12);
  EXPECT_FALSE(e.reached);
  p.goal.angle_tolerance = 31 * deg;
  EXPECT_TRUE(goal_error(p, f).reached);

  // One axis: the frame's x axis (turned 30 deg about z) against the world y direction.
  p.goal.orientation = OrientationKind::axis;
  p.goal.axis = Vec3::UnitX();
  p.goal.direction = Vec3::UnitY();
  EXPECT_NEAR(goal_error(p, f).angle, 60 * deg, 1e-12);

  // Look: gaze along +x from the origin at a point 1 m ahead and 0.1 m up.
  PlanProblem look;
  look.world = &world;
  look.goal.kind = GoalKind::look;
  look.goal.target = Vec3(1.0, 0.0, 0.1);
  look.goal.angle_tolerance = 5 * deg;
  Frame eyes;
  e = goal_error(look, eyes);
  EXPECT_NEAR(e.angle, std::atan2(0.1, 1.0), 1e-12);
  EXPECT_NEAR(e.distance, 0.1, 1e-12);
  EXPECT_FALSE(e.reached);  // 5.7 deg > 5 deg
  look.goal.target = Vec3(-1.0, 0.0, 0.0);  // behind: the distance is to the eyes
  e = goal_error(look, eyes);
  EXPECT_NEAR(e.angle, pi, 1e-12);
  EXPECT_NEAR(e.distance, 1.0, 1e-12);
}

TEST(Sitting, FeetOnTheFloorAndBodyOnTheSeat) {
  Robot r = make_manikin(member_from_description("female P5"));
  const double seat = place_manikin(r, Vec3(0.5, -0.2, 0.0), 30 * deg, true);
  const VecX q = manikin_posture(r.model, "sitting");
  KinematicData kin(r.model);
  forward_kinematics(r.model, kin, q);
  const ManikinFrames F = manikin_frames(r.model);
  const auto z = [&](int f) { return kin.frames[static_cast<size_t>(f)].p.z(); };
  // thighs horizontal, shanks vertical
  EXPECT_NEAR(z(F.r_knee), z(F.r_hip), 1e-9);
  const Vec3 shank = kin.frames[static_cast<size_t>(F.r_knee)].p - kin.frames[static_cast<size_t>(F.r_ankle)].p;
  EXPECT_NEAR(shank.normalized().z(), 1.0, 1e-9);
  // the soles 2 mm above the floor, as standing; the buttocks on the seat
  for (const LinkShape& l : r.links) {
    const Frame& fr = kin.frames[static_cast<size_t>(l.frame)];
    if (l.name == "r_foot") {
      EXPECT_NEAR(fr.apply(l.a).z() - l.radius, 0.002, 1e-9);
    }
    if (l.name == "pelvis") {
      EXPECT_NEAR(fr.apply(l.a).z() - l.radius, seat, 1e-9);
    }
  }
  // placed and turned: the pelvis above (0.5, -0.2), the gaze 30 deg to the left of +x
  EXPECT_NEAR(kin.frames[static_cast<size_t>(F.pelvis)].p.x(), 0.5, 1e-12);
  EXPECT_NEAR(kin.frames[static_cast<size_t>(F.pelvis)].p.y(), -0.2, 1e-12);
  const Vec3 gaze = kin.frames[static_cast<size_t>(F.eyes)].R.col(0);
  EXPECT_NEAR(std::atan2(gaze.y(), gaze.x()), 30 * deg, 1e-9);
  // a seated manikin does not touch itself
  CollisionOptions opt;
  opt.self_collision = true;
  CollisionModel world(r, Scene{}, opt);
  CollisionData data(world);
  EXPECT_FALSE(in_collision(world, data, q));
  for (const char* who : {"female P1", "male P99"}) {
    Robot m = make_manikin(member_from_description(who));
    place_manikin(m, Vec3::Zero(), 0.0, true);
    CollisionModel w(m, Scene{}, opt);
    CollisionData d(w);
    EXPECT_FALSE(in_collision(w, d, manikin_posture(m.model, "sitting"))) << who;
    EXPECT_FALSE(in_collision(w, d, manikin_posture(m.model, "standing"))) << who;
  }
}

TEST(Sitting, GivenSeatHeight) {
  Robot r = make_manikin(member_from_description("male P50"));
  EXPECT_DOUBLE_EQ(place_manikin(r, Vec3::Zero(), 0.0, true, 0.45), 0.45);
  KinematicData kin(r.model);
  forward_kinematics(r.model, kin, manikin_posture(r.model, "sitting"));
  for (const LinkShape& l : r.links)
    if (l.name == "pelvis") {
      EXPECT_NEAR(kin.frames[static_cast<size_t>(l.frame)].apply(l.a).z() - l.radius, 0.45, 1e-9);
    }
  EXPECT_EQ(place_manikin(r, Vec3::Zero(), 0.0, false), 0.0);
}

TEST(StartPostures, NamedMapAndErrors) {
  const std::string head =
      "units: {length: cm, angle: deg}\n"
      "robot: {preset: manikin, member: female P50}\n"
      "target: [40, -20, 110]\n";
  Scenario s = parse_scenario(head, "s.yaml");
  const KinematicModel& m = s.robot.model;
  const int elbow = m.dof_of_frame(m.frame_index("r_elbow_flexion"));
  const int hip = m.dof_of_frame(m.frame_index("r_hip_flexion"));
  const int shoulder = m.dof_of_frame(m.frame_index("r_shoulder_flexion"));
  EXPECT_NEAR(s.start[elbow], 20 * deg, 1e-12);  // the stance's posture by default
  EXPECT_EQ(s.stance, "standing");

  s = parse_scenario(head + "start: sitting\n", "s.yaml");
  EXPECT_NEAR(s.start[hip], 90 * deg, 1e-12);
  s = parse_scenario(head + "start: {posture: sitting, r_shoulder_flexion: 30, r_elbow_flexion: 1.2 rad}\n", "s.yaml");
  EXPECT_NEAR(s.start[hip], 90 * deg, 1e-12);
  EXPECT_NEAR(s.start[shoulder], 30 * deg, 1e-12);
  EXPECT_NEAR(s.start[elbow], 1.2, 1e-12);
  // a joint given before 'posture' still wins
  s = parse_scenario(head + "start: {r_elbow_flexion: 45, posture: sitting}\n", "s.yaml");
  EXPECT_NEAR(s.start[elbow], 45 * deg, 1e-12);

  EXPECT_EQ(error_of(head + "start: {r_elbow_flexon: 30}\n"),
            "s.yaml:4:9: error: unknown joint 'r_elbow_flexon' in 'start' (did you mean 'r_elbow_flexion'?)");
  EXPECT_EQ(error_of(head + "start: {r_elbow_flexion: 200}\n"),
            "s.yaml:4:26: error: 'start.r_elbow_flexion' = 200 is outside the limits [0, 150] deg");
  EXPECT_EQ(error_of(head + "start: siting\n"),
            "s.yaml:4:8: error: unknown start posture 'siting' (did you mean 'sitting'?)");
  EXPECT_EQ(error_of("units: {length: cm, angle: deg}\n"
                     "robot: {preset: manikin, member: female P50, seat_height: 45}\n"
                     "target: [40, -20, 110]\n"),
            "s.yaml:2:59: error: 'robot.seat_height' needs 'stance: sitting'");
  EXPECT_EQ(error_of("robot: {preset: arm3dof, links: [0.3, 0.3]}\nstart: sitting\ntarget: [0.3, 0, 0.3]\n"),
            "s.yaml:2:8: error: expected a list of 3 joint values for 'start' (named postures are for the manikin), got "
            "'sitting'");
}

TEST(TaskScenarios, ParseTargetsAndTasks) {
  const Scenario s = parse_scenario(
      office_yaml("  - {reach: mouse, tolerance: 1, orientation: {axis: y, direction: [0, 0, -2], tolerance: 20 deg}}\n"
                  "  - {look: screen}\n"
                  "  - {reach: [30, 20, 80], hand: left, name: left reach, duration: 1.5 s, load: 5 N}\n"
                  "  - {hold: 2 min, mass: 2 kg}\n"),
      "s.yaml");
  ASSERT_EQ(s.tasks.size(), 4u);
  const KinematicModel& m = s.robot.model;
  const Task& a = s.tasks[0];
  EXPECT_EQ(a.kind, Task::Kind::reach);
  EXPECT_EQ(a.name, "reach mouse");
  EXPECT_EQ(a.goal.frame, m.frame_index("r_hand"));
  EXPECT_TRUE(a.goal.target.isApprox(Vec3(0.42, -0.22, 0.76)));
  EXPECT_DOUBLE_EQ(a.goal.tolerance, 0.01);
  EXPECT_EQ(a.goal.orientation, OrientationKind::axis);
  EXPECT_TRUE(a.goal.axis.isApprox(Vec3::UnitY()));
  EXPECT_TRUE(a.goal.direction.isApprox(Vec3(0, 0, -1)));
  EXPECT_NEAR(a.goal.angle_tolerance, 20 * deg, 1e-12);
  const Task& b = s.tasks[1];
  EXPECT_EQ(b.kind, Task::Kind::look);
  EXPECT_EQ(b.goal.frame, m.frame_index("eyes"));
  EXPECT_NEAR(b.goal.angle_tolerance, 5 * deg, 1e-12);  // default
  ASSERT_EQ(b.active_dofs.size(), 3u);            // the neck by default
  EXPECT_EQ(m.joint(m.frame_of_dof(b.active_dofs[0])).name, "neck_flexion");
  const Task& c = s.tasks[2];
  EXPECT_EQ(c.name, "left reach");
  EXPECT_EQ(c.goal.frame, m.frame_index("l_hand"));
  EXPECT_DOUBLE_EQ(c.duration, 1.5);
  EXPECT_DOUBLE_EQ(c.load, 5.0);
  const Task& d = s.tasks[3];
  EXPECT_EQ(d.kind, Task::Kind::hold);
  EXPECT_DOUBLE_EQ(d.duration, 120.0);
  EXPECT_NEAR(d.load, 2 * 9.80665, 1e-12);
  EXPECT_TRUE(s.target.isApprox(a.goal.target));  // the first reach

  // A named target with a rotation gives the reach its orientation.
  const Scenario r = parse_scenario(
      "units: {length: cm, angle: deg}\nrobot: {preset: manikin, member: female P50}\n"
      "targets: {handle: {position: [40, -30, 100], rotation: [0, -90, 0]}}\n"
      "tasks: [{reach: handle}]\n",
      "r.yaml");
  EXPECT_EQ(r.tasks[0].goal.orientation, OrientationKind::rotation);
  EXPECT_NEAR(r.tasks[0].goal.angle_tolerance, 15 * deg, 1e-12);
}

TEST(TaskScenarios, LocatedErrors) {
  EXPECT_EQ(error_of(office_yaml("  - {reach: mose}\n")),
            "s.yaml:9:13: error: unknown target 'mose' in 'tasks[1]' (did you mean 'mouse'?)");
  EXPECT_EQ(error_of(office_yaml("  - {reech: mouse}\n")),
            "s.yaml:9:6: error: unknown key 'reech' in 'tasks[1]' (did you mean 'reach'?)");
  EXPECT_EQ(error_of(office_yaml("  - {reach: mouse, look: screen}\n")),
            "s.yaml:9:26: error: a task is one of 'reach', 'look', 'hold'; 'tasks[1]' gives both 'reach' and 'look'");
  EXPECT_EQ(error_of(office_yaml("  - {hold: 10 s, load: 20 lb}\n")),
            "s.yaml:9:24: error: unknown unit 'lb' for 'tasks[1].load', expected a force (expected one of: N, kN)");
  EXPECT_EQ(error_of(office_yaml("  - {hold: -3 s}\n")), "s.yaml:9:12: error: 'tasks[1].hold' must be positive, got '-3 s'");
  EXPECT_EQ(error_of(office_yaml("  - {look: screen, hand: left}\n")),
            "s.yaml:9:20: error: unknown key 'hand' for a look task (known keys in 'tasks[1]': look, name, frame, "
            "tolerance, active, duration)");
  EXPECT_EQ(error_of(office_yaml("  - {reach: mouse, orientation: {axis: w, direction: [0, 0, 1]}}\n")),
            "s.yaml:9:40: error: unknown axis 'w' (expected one of: x, y, z, -x, -y, -z)");
  EXPECT_EQ(error_of(office_yaml("  - {reach: mouse, active: [right_arn]}\n")),
            "s.yaml:9:29: error: unknown joint or group 'right_arn' in 'tasks[1].active' (did you mean 'right_arm'?)");
  EXPECT_EQ(error_of(office_yaml("  - {reach: mouse}\n", "target: [1, 2, 3]\n")),
            "s.yaml:9:3: error: give either 'target' (one reach) or 'tasks' (a sequence), not both");
}

TEST(TaskSequence, ReachPalmDownThenLookThenHold) {
  const Scenario s = parse_scenario(
      office_yaml("  - {reach: mouse, tolerance: 1, active: [right_arm, torso], orientation: {axis: y, direction: [0, 0, -1], "
                  "tolerance: 20 deg}}\n"
                  "  - {look: screen, tolerance: 5 deg}\n"
                  "  - {hold: 10 s, mass: 0.2 kg}\n"),
      "s.yaml");
  CollisionModel world(s.robot, s.scene, s.collision);
  check_scenario_world(s, world);
  const PlanResult r = plan_scenario(s, world);
  ASSERT_EQ(r.status, PlanStatus::reached);
  EXPECT_TRUE(r.collision_free);
  ASSERT_EQ(r.tasks.size(), 3u);
  for (const TaskOutcome& t : r.tasks) EXPECT_EQ(t.status, PlanStatus::reached) << t.name;
  // the reach: within 1 cm and the palm within 20 deg of facing down
  const VecX& end_reach = r.path[static_cast<size_t>(r.tasks[0].last_waypoint)];
  EXPECT_LE(r.tasks[0].final_distance, 0.01);
  EXPECT_LE(palm_down_angle(s, end_reach), 20 * deg + 1e-9);
  EXPECT_NEAR(palm_down_angle(s, end_reach), r.tasks[0].final_angle, 1e-9);
  // the look moved the neck only, and ends within 5 deg of the screen point
  const KinematicModel& m = s.robot.model;
  for (int w = r.tasks[1].first_waypoint; w <= r.tasks[1].last_waypoint; ++w)
    for (int k = 0; k < m.num_dof(); ++k)
      if (m.joint(m.frame_of_dof(k)).name.rfind("neck_", 0) != 0) {
        ASSERT_EQ(r.path[static_cast<size_t>(w)][k], end_reach[k]);
      }
  EXPECT_GT(r.tasks[1].last_waypoint, r.tasks[1].first_waypoint);  // it did have to turn
  EXPECT_LE(r.tasks[1].final_angle, 5 * deg);
  // the hold keeps the posture
  EXPECT_EQ(r.tasks[2].first_waypoint, r.tasks[2].last_waypoint);
  EXPECT_NEAR(r.tasks[2].load, 0.2 * 9.80665, 1e-12);
  // the stalls of the sequence are all the reach's, and the script's numbering ran over it
  EXPECT_EQ(r.tasks[0].stalls, static_cast<int>(r.stalls.size()));

  // Without the orientation the palm ends far from facing down: the term does the work.
  const Scenario plain = parse_scenario(office_yaml("  - {reach: mouse, tolerance: 1, active: [right_arm, torso]}\n"), "s.yaml");
  CollisionModel w2(plain.robot, plain.scene, plain.collision);
  const PlanResult p = plan_scenario(plain, w2);
  ASSERT_EQ(p.status, PlanStatus::reached);
  EXPECT_GT(palm_down_angle(plain, p.path.back()), 45 * deg);

  // result.json carries the tasks; trajectory.csv says which task each row belongs to
  const nlohmann::json j = result_to_json(s, r);
  ASSERT_EQ(j["tasks"].size(), 3u);
  EXPECT_EQ(j["tasks"][1]["kind"], "look");
  EXPECT_EQ(j["tasks"][1]["status"], "reached");
  EXPECT_EQ(j["tasks"][2]["duration"], 10.0);
  const std::string csv = trajectory_csv(s, r);
  EXPECT_NE(csv.find(",2\n"), std::string::npos);  // the look's rows (the hold adds none)
}

TEST(TaskSequence, AFailedTaskStopsTheSequence) {
  // The mouse moved under the desk: out of reach from above, the reach stalls and the look
  // is not attempted.
  std::string yaml = office_yaml("  - {reach: [42, -22, 55], tolerance: 1, active: [right_arm]}\n  - {look: screen}\n");
  const Scenario s = parse_scenario(yaml, "s.yaml");
  CollisionModel world(s.robot, s.scene, s.collision);
  const PlanResult r = plan_scenario(s, world);
  EXPECT_NE(r.status, PlanStatus::reached);
  ASSERT_EQ(r.tasks.size(), 2u);
  EXPECT_TRUE(r.tasks[0].attempted);
  EXPECT_NE(r.tasks[0].status, PlanStatus::reached);
  EXPECT_FALSE(r.tasks[1].attempted);
  EXPECT_EQ(result_to_json(s, r)["tasks"][1]["status"], "not_attempted");
}
