// The `manikin` program, run as a user runs it: exit codes, files written (or not), the
// summary line, located errors, and `pose` against hand-computed SCARA frames.
#include <gtest/gtest.h>

#include "cli_util.hpp"
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
const std::string kCli = MANIKIN_CLI;
const fs::path kData = fs::path(MANIKIN_SOURCE_DIR) / "tests" / "data";

using cli_util::Outcome;
using cli_util::quote;
using cli_util::slurp;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("manikin_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Runs the CLI in the temp dir with `args` (already shell-quoted where needed).
  Outcome run(const std::string& args) { return cli_util::run_in(dir_, kCli, args); }
  static std::string data(const std::string& name) { return quote((kData / name).string()); }

  fs::path dir_;
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_F(Cli, Version) {
  const Outcome r = run("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(contains(r.out, "manikin ")) << r.out;
}

TEST_F(Cli, PlanReachesAndWritesItsFiles) {
  const Outcome r = run("plan " + data("scara_reach.yaml"));
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const fs::path out = dir_ / "out" / "cli-scara-reach";  // the default: out/<scenario name>
  EXPECT_TRUE(contains(r.out, "cli-scara-reach: reached after ")) << r.out;
  EXPECT_TRUE(contains(r.out, "cm from the target (0 stalls), step 0.05 rad")) << r.out;
  EXPECT_TRUE(contains(r.out, "collision-free -> out/cli-scara-reach/")) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;

  const nlohmann::json j = nlohmann::json::parse(slurp(out / "result.json"));
  EXPECT_EQ(j["status"], "reached");
  EXPECT_EQ(j["planner"], "soo");
  EXPECT_EQ(j["scenario"], "cli-scara-reach");
  EXPECT_EQ(j["units"], "SI: m, rad");
  EXPECT_TRUE(j["collision_free"].get<bool>());
  EXPECT_LE(j["final_distance"].get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(j["step"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j["tolerance"].get<double>(), 0.005);
  EXPECT_EQ(j["target"], nlohmann::json::parse("[0.3, 0.2, 0.0]"));
  EXPECT_TRUE(j["stalls"].is_array());
  for (const char* key : {"iterations", "elapsed_ms", "posture_checks"}) EXPECT_TRUE(j[key].is_number()) << key;
  const auto& path = j["path"];
  ASSERT_GE(path.size(), 2u);
  ASSERT_EQ(j["end_effector"].size(), path.size());
  EXPECT_EQ(path[0], nlohmann::json::parse("[0.0, 0.0, 0.0]"));
  const auto& last = j["end_effector"].back();
  EXPECT_NEAR(std::hypot(last[0].get<double>() - 0.3, last[1].get<double>() - 0.2), j["final_distance"].get<double>(),
              1e-9);

  std::istringstream csv(slurp(out / "trajectory.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "index,q1,q2,q3,x,y,z,task");
  size_t rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 7) << line;
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(rows));
    ++rows;
  }
  EXPECT_EQ(rows, path.size());
  EXPECT_TRUE(contains(slurp(out / "path.svg"), "<svg"));
  // The motion for OpenSim: one row per 20 ms sample, the time and the three joints.
  EXPECT_TRUE(contains(slurp(out / "motion.mot"), "endheader\ntime\tq1\tq2\tq3\n"));
  EXPECT_TRUE(contains(slurp(out / "markers.trc"), "PathFileType"));
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_TRUE(e.path().filename() == "result.json" || e.path().filename() == "trajectory.csv" ||
                e.path().filename() == "path.svg" || e.path().filename() == "motion.mot" ||
                e.path().filename() == "markers.trc" || e.path().filename() == ".manikin-run")
        << e.path();
}

TEST_F(Cli, PlanOptions) {
  const Outcome r = run("plan " + data("scara_reach.yaml") + " --step '2 deg' --out mine --json");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // --json: the result on stdout
  EXPECT_NEAR(j["step"].get<double>(), 2.0 * kPi / 180.0, 1e-12);
  EXPECT_TRUE(fs::exists(dir_ / "mine" / "result.json"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  const Outcome rrt = run("plan " + data("scara_reach.yaml") + " --planner rrtconnect --out rrt");
  EXPECT_EQ(rrt.status, 0) << rrt.out << rrt.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "rrt" / "result.json"))["planner"], "rrtconnect");
}

TEST_F(Cli, ExitStatusTellsTheOutcome) {
  const Outcome stall = run("plan " + data("scara_stall.yaml") + " --out s");
  EXPECT_EQ(stall.status, 3) << stall.out << stall.err;
  EXPECT_TRUE(contains(stall.out, "cli-scara-stall: stalled after")) << stall.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "s" / "result.json"));
  EXPECT_EQ(j["status"], "stalled");
  ASSERT_GE(j["stalls"].size(), 1u);
  for (const char* key : {"iteration", "kind", "posture", "distance", "repeat_of", "step", "intervention", "source",
                          "effect", "applied"})
    EXPECT_TRUE(j["stalls"][0].contains(key)) << key;

  std::string text = slurp(kData / "scara_reach.yaml");
  text.replace(text.find("max_iterations: 5000"), 20, "max_iterations: 3");
  std::ofstream(dir_ / "limit.yaml") << text;
  const Outcome limit = run("plan limit.yaml --out l");
  EXPECT_EQ(limit.status, 4) << limit.out << limit.err;
  EXPECT_TRUE(contains(limit.out, "hit the iteration limit after 3 iterations")) << limit.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "l" / "result.json"))["status"], "limit");

  // A scripted intervention from the command line changes the outcome of the stall.
  const Outcome helped = run("plan " + data("scara_stall.yaml") + " --out h --intervene '{on_stall: 1, set_posture: [180, 0, 0]}'");
  const nlohmann::json h = nlohmann::json::parse(slurp(dir_ / "h" / "result.json"));
  ASSERT_GE(h["stalls"].size(), 1u) << helped.out;
  EXPECT_EQ(h["stalls"][0]["intervention"], "set_posture");
  EXPECT_EQ(h["stalls"][0]["source"], "script");
}

TEST_F(Cli, BadKeyExits2AndWritesNothing) {
  const Outcome r = run("plan " + data("scara_bad_key.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "scara_bad_key.yaml:11:3: error: unknown key 'stp' (did you mean 'step'?)")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  const Outcome given = run("plan " + data("scara_bad_key.yaml") + " --out there");
  EXPECT_EQ(given.status, 2);
  EXPECT_FALSE(fs::exists(dir_ / "there"));
}

TEST_F(Cli, OtherBadInputExits2) {
  const Outcome missing = run("plan no-such-file.yaml");
  EXPECT_EQ(missing.status, 2);
  EXPECT_TRUE(contains(missing.err, "no-such-file.yaml")) << missing.err;

  const Outcome step = run("plan " + data("scara_reach.yaml") + " --step '0.1 cm'");
  EXPECT_EQ(step.status, 2);
  EXPECT_TRUE(contains(step.err, "--step")) << step.err;
  const Outcome zero = run("plan " + data("scara_reach.yaml") + " --step 0");
  EXPECT_EQ(zero.status, 2);
  const Outcome planner = run("plan " + data("scara_reach.yaml") + " --planner astar");
  EXPECT_EQ(planner.status, 2);
  const Outcome intervene = run("plan " + data("scara_reach.yaml") + " --intervene '{on_stall: 1, set_stpe: 1}'");
  EXPECT_EQ(intervene.status, 2);
  EXPECT_TRUE(contains(intervene.err, "--intervene:1:15: error: unknown key 'set_stpe'")) << intervene.err;
  const Outcome option = run("plan " + data("scara_reach.yaml") + " --bogus");
  EXPECT_EQ(option.status, 2);
  const Outcome none = run("");
  EXPECT_EQ(none.status, 2);
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  // A start posture inside an obstacle is the user's mistake too, found before writing.
  std::ofstream(dir_ / "inside.yaml") << slurp(kData / "scara_reach.yaml")
                                      << "obstacles:\n  - {type: sphere, center: [10, 0, 0], radius: 3}\n";
  const Outcome inside = run("plan inside.yaml");
  EXPECT_EQ(inside.status, 2);
  EXPECT_TRUE(contains(inside.err, "inside.yaml:9:8: error: the start posture collides")) << inside.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// `pose` against the SCARA's frames computed by hand: links 20, 10, 20 cm, joint angles add up.
TEST_F(Cli, PoseMatchesHandComputedScaraFrames) {
  const double q[3] = {30, 45, -60};
  const double len[3] = {20, 10, 20};
  std::vector<std::array<double, 3>> expected;  // x, y (cm) and heading (deg) of frames 1..4
  double x = 0, y = 0, heading = 0;
  for (int i = 0; i < 4; ++i) {
    if (i > 0) {
      x += len[i - 1] * std::cos(heading * kPi / 180);
      y += len[i - 1] * std::sin(heading * kPi / 180);
    }
    if (i < 3) heading += q[i];
    expected.push_back({x, y, heading});
  }

  const Outcome r = run("pose " + data("scara_reach.yaml") + " --q 30,45,-60");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "translations in cm")) << r.out;
  // Each "frame N" header is followed by 4 rows "[ r0 r1 r2 t ]".
  std::istringstream in(r.out);
  std::string line;
  int checked = 0;
  while (std::getline(in, line)) {
    int n = -1;
    if (std::sscanf(line.c_str(), "frame %d", &n) != 1 || n < 1 || n > 4) continue;
    double m[4][4];
    for (auto& row : m) {
      ASSERT_TRUE(std::getline(in, line));
      ASSERT_EQ(std::sscanf(line.c_str(), " [ %lf %lf %lf %lf ]", &row[0], &row[1], &row[2], &row[3]), 4) << line;
    }
    const auto& e = expected[static_cast<size_t>(n - 1)];
    EXPECT_NEAR(m[0][3], e[0], 1e-5) << "frame " << n;
    EXPECT_NEAR(m[1][3], e[1], 1e-5) << "frame " << n;
    EXPECT_NEAR(m[2][3], 0.0, 1e-5) << "frame " << n;
    EXPECT_NEAR(m[0][0], std::cos(e[2] * kPi / 180), 1e-5) << "frame " << n;
    EXPECT_NEAR(m[1][0], std::sin(e[2] * kPi / 180), 1e-5) << "frame " << n;
    EXPECT_NEAR(m[3][3], 1.0, 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 4) << r.out;
  EXPECT_TRUE(contains(r.out, "end effector: frame 4 'tool'")) << r.out;

  // --json: SI units, and negative values after '='.
  const Outcome j = run("pose " + data("scara_reach.yaml") + " --q=-30,45,-60 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["units"], "SI: m, rad");
  EXPECT_NEAR(doc["q"][0].get<double>(), -kPi / 6, 1e-12);
  const auto& frames = doc["frames"];
  ASSERT_EQ(frames.size(), 5u);  // the base and four frames
  EXPECT_EQ(frames[0]["name"], "base");
  EXPECT_NEAR(frames[2]["pose"][0][3].get<double>(), 0.2 * std::cos(-kPi / 6), 1e-12);
  EXPECT_NEAR(frames[2]["pose"][1][3].get<double>(), 0.2 * std::sin(-kPi / 6), 1e-12);
  const double h3 = -30 + 45 - 60;
  EXPECT_NEAR(doc["end_effector"]["position"][0].get<double>(),
              0.2 * std::cos(-kPi / 6) + 0.1 * std::cos(kPi / 12) + 0.2 * std::cos(h3 * kPi / 180), 1e-12);

  // The scenario's start posture by default: all zeros, the arm along x.
  const Outcome start = run("pose " + data("scara_reach.yaml") + " --json");
  ASSERT_EQ(start.status, 0) << start.err;
  EXPECT_NEAR(nlohmann::json::parse(start.out)["end_effector"]["position"][0].get<double>(), 0.5, 1e-12);
}

TEST_F(Cli, PoseRejectsBadPostures) {
  const Outcome count = run("pose " + data("scara_reach.yaml") + " --q 30,45");
  EXPECT_EQ(count.status, 2);
  EXPECT_TRUE(contains(count.err, "--q has 2 values but the robot has 3 joints")) << count.err;
  const Outcome word = run("pose " + data("scara_reach.yaml") + " --q 30,abc,0");
  EXPECT_EQ(word.status, 2);
  EXPECT_TRUE(contains(word.err, "--q: value 2 'abc'")) << word.err;
  EXPECT_TRUE(count.out.empty() && word.out.empty());
}

namespace {
TEST_F(Cli, MemberPrintsSurveyDimensions) {
  // ANSUR II medians (ergonomics-facts.md section 6): women 1626 mm, men 1755 mm.
  Outcome r = run("member " + quote("female P50") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["measures"]["stature"].get<double>(), 1.626, 1.626 * 0.005);
  EXPECT_GT(j["segments"]["upper_arm"].get<double>(), 0.25);
  r = run("member " + quote("male P50"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "1755.0"));
  r = run("member " + quote("female P200"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "P1..P99"));
}
}  // namespace

namespace {
TEST_F(Cli, PoseOfAMemberPrintsDimensionsAndFrames) {
  Outcome r = run("pose --member " + quote("female P5"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "stature                       1525.0"));  // ANSUR II women's P5
  EXPECT_TRUE(contains(r.out, "'r_shoulder'"));
  EXPECT_TRUE(contains(r.out, "end effector: frame"));
  // Shoulder flexed 90 deg: the hand straight ahead at shoulder height.
  std::string q = "0,0,0,0,0,0,90";
  for (int k = 7; k < 28; ++k) q += ",0";
  r = run("pose --member " + quote("female P5") + " --json --q " + q);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto p = j["end_effector"]["position"];
  EXPECT_GT(p[0].get<double>(), 0.5);
  EXPECT_NEAR(p[2].get<double>(), 1.244, 0.01);
  EXPECT_EQ(run("pose").status, 2);  // neither FILE nor --member
}
}  // namespace

// `manikin fatigue`: Ma's closed form MET = -ln(f) / (k f), exactly, and the curve.
TEST_F(Cli, FatigueReproducesMasClosedForm) {
  const Outcome o = run("fatigue --model ma --joint elbow --load 0.3 --json --points 5");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  const double k = j["parameters"]["k_per_s"].get<double>();
  const double met = -std::log(0.3) / (k * 0.3);
  EXPECT_NEAR(j["endurance_closed_form_s"].get<double>(), met, 1e-9 * met);
  EXPECT_NEAR(j["endurance_s"].get<double>(), met, 1e-6 * met);
  ASSERT_EQ(j["curve"].size(), 5u);
  EXPECT_DOUBLE_EQ(j["curve"][0]["capacity"].get<double>(), 1.0);
  // F_cem/MVC = exp(-k f t) along the curve
  for (const auto& p : j["curve"]) {
    const double t = p["t"].get<double>();
    EXPECT_NEAR(p["capacity"].get<double>(), std::exp(-k * 0.3 * t), 1e-9) << t;
  }
  const Outcome tcc = run("fatigue --model 3cc --joint shoulder --load 0.5");
  EXPECT_EQ(tcc.status, 0) << tcc.err;
  EXPECT_NE(tcc.out.find("endurance"), std::string::npos);
}

TEST_F(Cli, FatigueRejectsBadArguments) {
  Outcome o = run("fatigue --load 1.5");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--load must be a fraction of MVC"), std::string::npos) << o.err;
  o = run("fatigue --load 0.4 --joint sholder");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("unknown joint group 'sholder'"), std::string::npos) << o.err;
  o = run("fatigue --load 0.4 --duration 3x");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--duration"), std::string::npos) << o.err;
}

TEST_F(Cli, EvaluateTakesMembersSeparatedByCommasOrSemicolons) {
  // A comma separates members where the next one starts with a sex word; a description's own
  // commas ("stature 1.62 m, weight 60 kg") stay in it.
  const std::string file = quote(std::string(MANIKIN_SOURCE_DIR) + "/examples/office/mouse-female-p5.yaml");
  const Outcome r = run("evaluate " + file + " --members \"female P5, female stature 1.62 m, weight 60 kg\" --out ev");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "evaluated 2 members")) << r.out;
  EXPECT_TRUE(contains(r.out, "  female P5: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "  female stature 1.62 m, weight 60 kg: ")) << r.out;
  const Outcome bad = run("evaluate " + file + " --members \"female P5; femal P95\" --out ev2");
  EXPECT_EQ(bad.status, 2);
  EXPECT_FALSE(fs::exists(dir_ / "ev2"));
}

TEST_F(Cli, EvaluateExitStatusSaysWhetherEveryoneReached) {
  // A shelf at 1.75 m: above a P5 woman's head, through a P95 man's. Everyone is a line with
  // a verdict; the exit status is 3 because one member did not reach (0 when all do).
  const std::string office = slurp(std::string(MANIKIN_SOURCE_DIR) + "/examples/office/mouse-female-p5.yaml");
  std::string text = office;
  text.replace(text.find("obstacles:\n"), std::string("obstacles:\n").size(),
               "obstacles:\n  - {type: box, name: shelf, center: [0, 0, 175], size: [60, 60, 4]}\n");
  text = text.substr(0, text.find("evaluation:")) +
         "evaluation:\n  accessibility: {step_factors: [1], escape_seeds: 0, rrt_seeds: 0, population: [female P5]}\n";
  std::ofstream(dir_ / "shelf.yaml") << text;
  const Outcome r = run("evaluate shelf.yaml --members \"female P5, male P95\" --out ev");
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "  female P5: 1 of 1 tasks reached")) << r.out;
  EXPECT_TRUE(contains(r.out, "  male P95: start collides: head with obstacle 'shelf'")) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "ev" / "report.html"));
  const Outcome ok = run("evaluate shelf.yaml --members \"female P5\" --out ev2");
  EXPECT_EQ(ok.status, 0) << ok.out << ok.err;
}
