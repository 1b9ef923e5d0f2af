// OpenSim exchange (io/opensim.cpp): .mot written and read back, OpenSim's coordinate names,
// located errors, a .mot as a start posture and as a guide, markers as TRC, and the CLI's
// motion.mot / markers.trc agreeing with result.json.
#include "cli_util.hpp"
#include "support.hpp"
#include "manikin/collision.hpp"
#include "manikin/manikin.hpp"
#include "manikin/mocap.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/opensim.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace manikin;

namespace {

fs::path temp_dir(const std::string& name) { return test_support::test_folder("opensim-" + name); }

std::string error_of(const std::string& text) {
  try {
    parse_mot(text, "m.mot");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const std::string kHeader = "Coordinates\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\nendheader\n";

}  // namespace

TEST(OpenSimMot, WrittenAndReadBackToThePrintedDigits) {
  const Robot r = make_manikin(member_from_description("female P50"));
  const KinematicModel& m = r.model;
  JointMotion motion;
  for (int k = 0; k < 5; ++k) {
    VecX q = manikin_posture(m, "standing");
    q[m.dof_index("r_shoulder_flexion")] = 0.2 * k;
    q[m.dof_index("r_shoulder_abduction")] = 0.1 * k;
    q[m.dof_index("lumbar_flexion")] = 0.05 * k;
    motion.times.push_back(0.02 * k);
    motion.postures.push_back(q);
  }
  for (OpenSimNames names : {OpenSimNames::manikin, OpenSimNames::rajagopal}) {
    const std::string text = mot_text(motion, m, "test", {}, names);
    const MotTable t = parse_mot(text, "x.mot");
    ASSERT_EQ(t.rows.size(), 5u);
    ASSERT_EQ(t.columns.size(), static_cast<size_t>(m.num_dof()));
    EXPECT_TRUE(t.in_degrees);
    const MotColumns c = match_mot_columns(t, m);
    EXPECT_TRUE(c.unmatched.empty());
    for (size_t r = 0; r < 5; ++r) {
      const VecX q = mot_posture(t, c, m, t.times[r], VecX::Zero(m.num_dof()));
      EXPECT_LT((q - motion.postures[r]).cwiseAbs().maxCoeff(), 1e-9 * pi / 180.0 * 10);
    }
    if (names == OpenSimNames::rajagopal) {
      // Adduction is minus abduction; extension minus flexion; the neck keeps its own names.
      const auto col = [&](const std::string& n) {
        return static_cast<size_t>(std::find(t.columns.begin(), t.columns.end(), n) - t.columns.begin());
      };
      ASSERT_LT(col("arm_add_r"), t.columns.size());
      EXPECT_NEAR(t.rows[4][col("arm_add_r")], -0.4 * 180 / pi, 1e-6);
      EXPECT_NEAR(t.rows[4][col("arm_flex_r")], 0.8 * 180 / pi, 1e-6);
      EXPECT_NEAR(t.rows[4][col("lumbar_extension")], -0.2 * 180 / pi, 1e-6);
      EXPECT_LT(col("neck_flexion"), t.columns.size());
      EXPECT_LT(col("knee_angle_l"), t.columns.size());
    }
  }
  // Between rows: linear.
  const MotTable t = parse_mot(mot_text(motion, m, "x"), "x.mot");
  const VecX q = mot_posture(t, match_mot_columns(t, m), m, 0.03, VecX::Zero(m.num_dof()));
  EXPECT_NEAR(q[m.dof_index("r_shoulder_flexion")], 0.3, 1e-9);
}

TEST(OpenSimMot, ReadsRadiansAndTheOldSimmHeader) {
  const MotTable t = parse_mot("arm\ndatacolumns 2\ndatarows 1\ninDegrees=no\nendheader\ntime r_elbow_flexion\n0 1.0\n", "a.mot");
  EXPECT_FALSE(t.in_degrees);
  const Robot r = make_manikin(member_from_description("male P50"));
  const VecX q = mot_posture(t, match_mot_columns(t, r.model), r.model, 0, VecX::Zero(r.model.num_dof()));
  EXPECT_DOUBLE_EQ(q[r.model.dof_index("r_elbow_flexion")], 1.0);
}

TEST(OpenSimMot, ErrorsSayWhere) {
  EXPECT_NE(error_of("Coordinates\nversion=1\n").find("no 'endheader' line"), std::string::npos);
  EXPECT_EQ(error_of(kHeader + "time\ta\tb\n0\t1\t2\n0.1\t1\n").rfind("m.mot:9:", 0), 0u) << error_of(kHeader + "time\ta\tb\n0\t1\t2\n0.1\t1\n");
  EXPECT_NE(error_of(kHeader + "time\ta\tb\n0\t1\t2\n0.1\t1\n").find("expected 3 values"), std::string::npos);
  EXPECT_EQ(error_of(kHeader + "time\ta\tb\n0\t1\tx2\n0.1\t1\t2\n").rfind("m.mot:8:5: error: expected a finite number for 'b'", 0), 0u)
      << error_of(kHeader + "time\ta\tb\n0\t1\tx2\n0.1\t1\t2\n");
  EXPECT_NE(error_of(kHeader + "time\ta\tb\n0.2\t1\t2\n0.1\t1\t2\n").find("must not go back"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "time\ta\tb\n0\t1\t2\n").find("nRows=2 but the table has 1 rows"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "t\ta\tb\n0\t1\t2\n").find("the first column must be 'time'"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "time\ta\ta\n0\t1\t2\n").find("appears twice"), std::string::npos);
  EXPECT_NE(error_of("x\ninDegrees=maybe\nendheader\n").find("must be yes or no"), std::string::npos);
  EXPECT_NE(error_of(kHeader + "time\ta\tb\n0\tnan\t2\n0.1\t1\t2\n").find("finite number"), std::string::npos);
  // A value outside the joint's limits names the column, the joint and the limits, at its row.
  const MotTable t = parse_mot("x\nendheader\ntime\tr_elbow_flexion\n0\t10\n1\t170\n", "e.mot");
  const Robot r = make_manikin(member_from_description("male P50"));
  try {
    mot_posture(t, match_mot_columns(t, r.model), r.model, 1.0, VecX::Zero(r.model.num_dof()));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(e.message().find("'r_elbow_flexion' = 170 deg (as joint r_elbow_flexion) is outside its limits [0, 150] deg"),
              std::string::npos)
        << e.what();
  }
}

TEST(OpenSimMot, AsAStartAndAsAGuideInAScenario) {
  const fs::path dir = temp_dir("scenario");
  const std::string src = MANIKIN_SOURCE_DIR "/examples/maintenance/housing-male-p50-guide.yaml";
  // The guided plan's path, as if it came back from OpenSim: a .mot in OpenSim's names.
  const Scenario guided = load_scenario(src);
  const CollisionModel world(guided.robot, guided.scene, guided.collision);
  const PlanResult r = plan_scenario(guided, world);
  ASSERT_EQ(r.status, PlanStatus::reached);
  JointMotion path;
  for (size_t k = 0; k < r.path.size(); ++k) {
    path.times.push_back(0.01 * static_cast<double>(k));
    path.postures.push_back(r.path[k]);
  }
  std::ofstream(dir / "guide.mot") << mot_text(path, guided.robot.model, "the guided reach", {}, OpenSimNames::rajagopal);

  // The same scenario without its points, guided by the motion file instead.
  std::ifstream in(src);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  const std::string points = "{on_stall: 1, follow_guide: {points: [[14, -20, 100], [18, -20, 110]]}}";
  const size_t at = yaml.find(points);
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, points.size(), "{on_stall: 1, follow_guide: {mot: guide.mot, every: 20}}");
  std::ofstream(dir / "mot-guide.yaml") << yaml;
  const Scenario s = load_scenario((dir / "mot-guide.yaml").string());
  ASSERT_EQ(s.interventions.size(), 1u);
  EXPECT_EQ(s.interventions[0].action.kind, Intervention::Kind::follow_postures);
  EXPECT_EQ(s.interventions[0].action.postures.size(), (r.path.size() - 1) / 20 + 1 + ((r.path.size() - 1) % 20 != 0));
  const PlanResult g = plan_scenario(s, world);
  EXPECT_EQ(g.status, PlanStatus::reached);
  EXPECT_TRUE(g.collision_free);

  // A start from the motion at a time: its posture there.
  std::string start_yaml = ss.str();
  start_yaml.replace(start_yaml.find("interventions:"), std::string("interventions:").size(),
                     "start: {mot: guide.mot, time: 0.05}\ninterventions:");
  std::ofstream(dir / "mot-start.yaml") << start_yaml;
  const Scenario st = load_scenario((dir / "mot-start.yaml").string());
  EXPECT_LT((st.start - r.path[5]).cwiseAbs().maxCoeff(), 1e-8);
  start_yaml.replace(start_yaml.find("time: 0.05"), std::string("time: 0.05").size(), "time: 0 s");
  std::ofstream(dir / "mot-start0.yaml") << start_yaml;
  EXPECT_LT((load_scenario((dir / "mot-start0.yaml").string()).start - r.path[0]).cwiseAbs().maxCoeff(), 1e-8);

  // A file whose columns are no joint of the robot: named, with the way out.
  std::ofstream(dir / "other.mot") << "x\nendheader\ntime\tr_elbow_flexion\tpelvis_tx\n0\t10\t0.1\n";
  std::string bad = ss.str();
  bad.replace(bad.find("interventions:"), std::string("interventions:").size(), "start: {mot: other.mot}\ninterventions:");
  std::ofstream(dir / "bad.yaml") << bad;
  try {
    load_scenario((dir / "bad.yaml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("1 columns are no joint of this robot (pelvis_tx)"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("unmatched: ignore"), std::string::npos) << e.what();
  }
  bad.replace(bad.find("start: {mot: other.mot}"), std::string("start: {mot: other.mot}").size(),
              "start: {mot: other.mot, unmatched: ignore}");
  std::ofstream(dir / "ok.yaml") << bad;
  const Scenario ok = load_scenario((dir / "ok.yaml").string());
  EXPECT_NEAR(ok.start[ok.robot.model.dof_index("r_elbow_flexion")], 10 * pi / 180, 1e-12);
  fs::remove_all(dir);
}

TEST(OpenSimTrc, MarkersOnTheBodyAtAFixedRate) {
  const Member who = member_from_description("male P50");
  const Robot r = make_manikin(who);
  JointMotion motion;
  VecX q0 = manikin_posture(r.model, "standing"), q1 = q0;
  q1[r.model.dof_index("r_shoulder_flexion")] = 1.2;
  motion.times = {0.0, 0.03, 0.1};  // uneven: resampled at 50 Hz
  motion.postures = {q0, 0.5 * (q0 + q1), q1};
  const MarkerTrajectory t = parse_trc(markers_trc(motion, r, &who), "m.trc");
  EXPECT_DOUBLE_EQ(t.rate, 50.0);
  ASSERT_EQ(t.frame_count(), 6u);  // 0, 0.02, ..., 0.1 s
  const MarkerMapping m = builtin_marker_mapping("upper_body_13");
  ASSERT_EQ(t.labels.size(), m.points.size());
  const MarkerIk ik(r, m, who);
  const std::vector<Vec3> last = ik.model_points(q1);
  for (size_t i = 0; i < last.size(); ++i) EXPECT_LT((t.at(5, i) - last[i]).norm(), 1e-4) << t.labels[i];  // TRC in mm, 5 decimals
  // At 0.04 s: between the samples at 0.03 and 0.1 s.
  const std::vector<Vec3> mid = ik.model_points(0.5 * (q0 + q1) + (0.01 / 0.07) * (q1 - 0.5 * (q0 + q1)));
  for (size_t i = 0; i < mid.size(); ++i) EXPECT_LT((t.at(2, i) - mid[i]).norm(), 1e-4) << t.labels[i];
}

TEST(OpenSimCli, PlanWritesMotionAndMarkersThatAgreeWithTheResult) {
  const fs::path dir = temp_dir("cli");
  const auto run = cli_util::run_in(dir, MANIKIN_CLI,
                                    "plan " + cli_util::quote(MANIKIN_SOURCE_DIR "/examples/maintenance/housing-male-p50-guide.yaml") +
                                        " --out out --opensim-names rajagopal");
  ASSERT_EQ(run.status, 0) << run.err;
  const MotTable mot = read_mot((dir / "out" / "motion.mot").string());
  const MarkerTrajectory trc = read_trc((dir / "out" / "markers.trc").string());
  std::ifstream in(dir / "out" / "result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const Scenario s = load_scenario(MANIKIN_SOURCE_DIR "/examples/maintenance/housing-male-p50-guide.yaml");
  const VecX end = mot_posture(mot, match_mot_columns(mot, s.robot.model), s.robot.model, mot.times.back(), s.start);
  const auto& path = j.at("path");
  const auto& final_q = path.back();
  ASSERT_EQ(final_q.size(), static_cast<size_t>(s.robot.model.num_dof()));
  for (int k = 0; k < s.robot.model.num_dof(); ++k) EXPECT_NEAR(end[k], final_q[k].get<double>(), 1e-7) << k;
  EXPECT_NEAR(static_cast<double>(trc.frame_count() - 1) / trc.rate, mot.times.back(), 0.02);
  EXPECT_NE(std::find(mot.columns.begin(), mot.columns.end(), "arm_flex_r"), mot.columns.end());
  fs::remove_all(dir);
}
