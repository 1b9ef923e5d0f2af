// Design studies (issue 13): values addressed by a path into the scenario, the study file's
// located errors, the design grid, and the database: one row per member x design x task,
// never lost and never counted twice, a study killed with SIGKILL at a random moment and
// resumed equal to one that ran through.
#include "manikin/anthropometry.hpp"
#include "manikin/scenario_edit.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study_optimise.hpp"
#include "manikin/study_report.hpp"
#include "manikin/study_run.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <iostream>
#include <sstream>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>

using namespace manikin;
namespace fs = std::filesystem;

extern char** environ;

namespace {

const std::string kOffice = std::string(MANIKIN_SOURCE_DIR) + "/examples/office/mouse-female-p5.yaml";

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("manikin_study_" + name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                      std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string study_text(const std::string& values, const std::string& members) {
  return "name: test-study\n"
         "scenario: " + kOffice + "\n"
         "parameters:\n"
         "  - {name: mouse_x, path: \"target[0]\", values: " + values + "}\n"
         "members: " + members + "\n";
}

// Starts a program with its output thrown away.
// The program's standard output goes to `out` (or nowhere), its errors nowhere.
pid_t spawn(std::vector<std::string> args, const std::string& out = "/dev/null") {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0) << args[0];
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int exit_status(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expect_same_rows(const std::vector<StudyRow>& rows, const std::vector<StudyRow>& reference) {
  ASSERT_EQ(rows.size(), reference.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(rows[i].member_name + " at " + rows[i].values);
    EXPECT_EQ(rows[i].design, reference[i].design);
    EXPECT_EQ(rows[i].member, reference[i].member);
    EXPECT_EQ(rows[i].task, reference[i].task);
    EXPECT_EQ(rows[i].values, reference[i].values);
    EXPECT_EQ(rows[i].reached, reference[i].reached);
    EXPECT_EQ(rows[i].verdict, reference[i].verdict);
    EXPECT_EQ(rows[i].planner, reference[i].planner);
    EXPECT_EQ(rows[i].final_distance, reference[i].final_distance);
    EXPECT_EQ(rows[i].hand_path, reference[i].hand_path);
    EXPECT_EQ(rows[i].rula_max, reference[i].rula_max);
    EXPECT_EQ(rows[i].reba_max, reference[i].reba_max);
    EXPECT_EQ(rows[i].min_remaining_force, reference[i].min_remaining_force);
    EXPECT_EQ(rows[i].visibility_optimal, reference[i].visibility_optimal);
  }
}

// What the reader says of a study text read as "bad.yaml": its error, or "accepted".
std::string error(const std::string& text) {
  try {
    parse_design_study(text, "bad.yaml");
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string("accepted");
}

}  // namespace

TEST(StudyPaths, SetAValueByKeyIndexAndName) {
  const std::string text = slurp(kOffice);
  const Scenario s = parse_scenario(set_yaml_value(text, "target[0]", "50", "t"), kOffice);
  EXPECT_NEAR(s.target.x(), 0.50, 1e-12);  // cm in the file
  const Scenario t = parse_scenario(set_yaml_value(text, "obstacles[screen].center[2]", "140", "t"), kOffice);
  bool found = false;
  for (const Obstacle& o : t.scene.obstacles)
    if (o.name == "screen") {
      EXPECT_NEAR(o.pose.translation().z(), 1.40, 1e-12);
      found = true;
    }
  EXPECT_TRUE(found);
  const Scenario u = parse_scenario(set_yaml_value(text, "robot.member", "male P95", "t"), kOffice);
  EXPECT_EQ(u.manikin->member, "male P95");
}

TEST(StudyPaths, AWrongPathSaysWhereAndSuggests) {
  const std::string text = slurp(kOffice);
  const auto message = [&](const std::string& path) {
    try {
      set_yaml_value(text, path, "1", "study.yaml:7");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("obstacles[dsk].center[2]").find("no item named 'dsk' (did you mean 'desk'?)"), std::string::npos)
      << message("obstacles[dsk].center[2]");
  EXPECT_NE(message("targte[0]").find("did you mean 'target'"), std::string::npos) << message("targte[0]");
  EXPECT_NE(message("target[3]").find("the list has 3 items"), std::string::npos) << message("target[3]");
  EXPECT_NE(message("obstacles[desk]").find("not one value"), std::string::npos) << message("obstacles[desk]");
  EXPECT_NE(message("target..x").find("malformed path"), std::string::npos);
  EXPECT_NE(message("target[0]").find("accepted"), std::string::npos);
}

TEST(StudyFile, GridAndLocatedErrors) {
  const fs::path dir = temp_dir("file");
  const DesignStudy st = parse_design_study(
      "name: grid\nscenario: " + kOffice +
          "\nparameters:\n"
          "  - {name: x, path: \"target[0]\", range: {from: 40, to: 60, steps: 3}}\n"
          "  - {name: z, path: \"target[2]\", values: [95, 100]}\n"
          "population: {sexes: [female], percentiles: [5, 95]}\n",
      (dir / "grid.yaml").string());
  ASSERT_EQ(st.members.size(), 2u);
  EXPECT_EQ(st.members[0].name, "female P5");
  EXPECT_EQ(st.members[1].description, "female P95");
  const auto points = design_points(st);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0], (std::vector<std::string>{"40", "95"}));
  EXPECT_EQ(points[1], (std::vector<std::string>{"40", "100"}));  // the last parameter fastest
  EXPECT_EQ(points[5], (std::vector<std::string>{"60", "100"}));
  EXPECT_NEAR(design_scenario(st, points[3]).target.x(), 0.50, 1e-12);
  const std::string head = "name: bad\nscenario: " + kOffice + "\n";
  EXPECT_NE(error(head + "parameters:\n  - {path: \"obstacles[dek].center[2]\", values: [1]}\n").find("bad.yaml:4:"),
            std::string::npos);
  EXPECT_NE(error(head + "parameters:\n  - {path: \"target[0]\", values: [abc]}\n").find("does not read"), std::string::npos);
  EXPECT_NE(error(head + "parameters:\n  - {path: \"target[0]\"}\n").find("either 'values' or 'range'"), std::string::npos);
  EXPECT_NE(error(head + "members: [femal P5]\n").find("bad.yaml:3:"), std::string::npos) << error(head + "members: [femal P5]\n");
  EXPECT_NE(error("name: bad\nscenario: nowhere.yaml\n").find("no such scenario file"), std::string::npos);
  EXPECT_NE(error(head + "paramters: []\n").find("did you mean 'parameters'"), std::string::npos);
  // A scenario given where a study is expected says so.
  EXPECT_NE(error(slurp(kOffice)).find("this is a scenario file, not a study file"), std::string::npos);
}

TEST(StudyPopulation, PercentilesBoundaryAndASampleThatReadBackToTheSameMeasures) {
  const std::string head = "name: pop\nscenario: " + kOffice + "\n";
  const DesignStudy st = parse_design_study(
      head + "population: {sexes: [female], percentiles: [5, 95], boundary: 4, sample: 3, seed: 7}\n", "pop.yaml");
  ASSERT_EQ(st.members.size(), 2u + 4u + 3u);
  EXPECT_EQ(st.members[0].name, "female P5");
  EXPECT_NE(st.members[2].name.find("female boundary 1/4"), std::string::npos) << st.members[2].name;
  EXPECT_EQ(st.members[6].name, "female #1 (synthetic)");
  // A sampled member travels as a description of all its measures, which reads back to them.
  const Member a = member_from_description(st.members[6].description);
  EXPECT_EQ(a.sex, "female");
  EXPECT_GT(a.stature, 1.3);
  EXPECT_LT(a.stature, 2.0);
  EXPECT_EQ(member_measures_description(a), st.members[6].description);
  // The boundary family spans the survey: its tallest member is far taller than its shortest.
  double lo = 9, hi = 0;
  for (size_t i = 2; i < 6; ++i) {
    const double h = member_from_description(st.members[i].description).stature;
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_GT(hi - lo, 0.15);
  // The same seed gives the same members, another seed others.
  const DesignStudy again = parse_design_study(
      head + "population: {sexes: [female], percentiles: [5, 95], boundary: 4, sample: 3, seed: 7}\n", "pop.yaml");
  EXPECT_EQ(again.members[7].description, st.members[7].description);
  const DesignStudy other = parse_design_study(head + "population: {sexes: [female], sample: 3, seed: 8}\n", "pop.yaml");
  EXPECT_NE(other.members[0].description, st.members[6].description);
}

TEST(StudyPopulation, TheSyntheticSampleKeepsTheSurveysMeanAndSpread) {
  const std::vector<Member> pop = synthetic_population("male", 4000, 3);
  double sum = 0, sum2 = 0;
  for (const Member& m : pop) {
    sum += m.stature;
    sum2 += m.stature * m.stature;
  }
  const double mean = sum / 4000, sd = std::sqrt(sum2 / 4000 - mean * mean);
  const MeasureStats& s = ansur_stats("male", Measure::stature);
  EXPECT_NEAR(mean, s.mean, 3 * s.sd / std::sqrt(4000.0));
  EXPECT_NEAR(sd, s.sd, 0.05 * s.sd);
}

TEST(StudyPopulation, ASampleOfTheAnsurFiles) {
  const std::string data = std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/anthropometry";
  if (!fs::exists(data + "/ansur2_female.csv")) GTEST_SKIP() << "../shared/data/anthropometry is absent";
  const std::string head = "name: pop\nscenario: " + kOffice + "\n";
  const std::string text = head + "population: {sample: 5, seed: 11, data: {female: " + data +
                           "/ansur2_female.csv, male: " + data + "/ansur2_male.csv}}\n";
  const DesignStudy st = parse_design_study(text, "pop.yaml");
  ASSERT_EQ(st.members.size(), 10u);
  EXPECT_NE(st.members[0].name.find("(ansur2_female.csv:"), std::string::npos) << st.members[0].name;
  EXPECT_NE(st.members[9].name.find("(ansur2_male.csv:"), std::string::npos) << st.members[9].name;
  // The member is the file's row: its stature to the 0.1 mm the description keeps.
  const std::vector<Member> women = load_ansur_csv(data + "/ansur2_female.csv", "female");
  const std::string where = st.members[0].name.substr(st.members[0].name.find(':') + 1);
  const int line = std::stoi(where);
  const Member drawn = member_from_description(st.members[0].description);
  bool found = false;
  for (const Member& w : women)
    if (w.description.size() > 4 && std::stoi(w.description.substr(w.description.rfind(':') + 1)) == line) {
      EXPECT_NEAR(drawn.stature, w.stature, 1e-4);
      EXPECT_NEAR(drawn.acromion_radiale, w.acromion_radiale, 1e-4);
      found = true;
    }
  EXPECT_TRUE(found);
  EXPECT_NE(error(head + "population: {sexes: [female], sample: 5000, data: {female: " + data + "/ansur2_female.csv}}\n")
                .find("a sample of 5000 from the 1986"),
            std::string::npos);
  EXPECT_NE(error(head + "population: {sexes: [female], sample: 5, data: {female: nowhere.csv}}\n").find("bad.yaml:3:"),
            std::string::npos);
  EXPECT_NE(error(head + "population: {sexes: [female], percentiles: [5], seed: 3}\n").find("'seed' is for"),
            std::string::npos);
  EXPECT_NE(error(head + "population: {sexes: [female]}\n").find("needs 'percentiles', 'boundary' or 'sample'"),
            std::string::npos);
}

// The report's numbers from rows made by hand: who fails where and why, the designs ranked,
// the same counts in the summary, the map and the comparison.
TEST(StudyReport, RanksDesignsAndSaysWhoFailsWhereAndWhoGainsOrLoses) {
  const DesignStudy st = parse_design_study(study_text("[44, 84]", "[female P5, male P95]"), "s.yaml");
  const auto row = [&](int d, int m, bool reached, int rula, double force) {
    StudyRow r;
    r.design = d;
    r.member = m;
    r.values = d == 0 ? "mouse_x = 44" : "mouse_x = 84";
    r.member_name = st.members[static_cast<size_t>(m)].name;
    r.task_name = "reach the mouse";
    r.reached = reached;
    r.verdict = reached ? "reached" : "out_of_reach";
    r.reason = reached ? "" : "the target is 12 cm beyond the arm's reach";
    r.rula_max = reached ? rula : 0;
    r.min_remaining_force = force;
    r.hand_path = 0.4;
    return r;
  };
  const std::vector<StudyRow> rows = {row(0, 0, true, 3, 80), row(0, 1, true, 5, 70), row(1, 0, false, 0, 90),
                                      row(1, 1, true, 3, 60)};
  const auto designs = summarise_designs(st, design_points(st), rows);
  ASSERT_EQ(designs.size(), 2u);
  EXPECT_EQ(designs[0].members_reaching, 2);
  EXPECT_EQ(designs[0].members_acceptable, 1);  // the man's RULA 5 is above 4
  EXPECT_EQ(designs[0].rula_worst, 5);
  EXPECT_DOUBLE_EQ(designs[0].rula_mean, 4.0);
  EXPECT_DOUBLE_EQ(designs[0].min_remaining_force, 70.0);
  EXPECT_EQ(designs[1].members_reaching, 1);
  EXPECT_EQ(designs[1].members_acceptable, 1);
  EXPECT_DOUBLE_EQ(designs[1].reach_share, 50.0);
  EXPECT_TRUE(design_better(designs[0], designs[1]));  // as many acceptable, more reach
  const auto worst = worst_cases(st, rows, 5);
  ASSERT_EQ(worst.size(), 2u);  // one per member
  EXPECT_EQ(worst[0].member, 0);
  EXPECT_EQ(worst[0].design, 1);
  EXPECT_NE(worst[0].title.find("out_of_reach (the target is 12 cm beyond"), std::string::npos) << worst[0].title;

  StudyReportInput in;
  in.study = &st;
  in.points = design_points(st);
  in.rows = rows;
  const std::string html = study_report_html(in);
  EXPECT_NE(html.find("1 of 2 (50 %)"), std::string::npos);
  EXPECT_NE(html.find("out of reach</td>"), std::string::npos);  // the map's red cell
  EXPECT_NE(html.find("Design 0 against design 1"), std::string::npos);
  EXPECT_NE(html.find("mouse_x 44 &rarr; 84"), std::string::npos);
  EXPECT_NE(html.find("<td>loses</td>"), std::string::npos);     // the woman, who no longer reaches
  EXPECT_NE(html.find("gains (RULA 5 &rarr; 3)"), std::string::npos);  // the man
}

TEST(StudyRun, RowsOncePerMemberDesignAndTaskAndResumeAddsNothing) {
  const fs::path dir = temp_dir("run");
  // Designs and members that plain SOO reaches (no wall-clock budget decides anything).
  const DesignStudy st = parse_design_study(study_text("[44, 52]", "[female P5, male P5]"), (dir / "s.yaml").string());
  StudyRunOptions o;
  o.threads = 2;
  const StudyRunSummary first = run_design_study(st, (dir / "out").string(), o);
  EXPECT_EQ(first.units, 4u);
  EXPECT_EQ(first.evaluated, 4u);
  const std::vector<StudyRow> rows = read_study_rows(first.database);
  ASSERT_EQ(rows.size(), 4u);  // one task each
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].design, static_cast<int>(i / 2));
    EXPECT_EQ(rows[i].member_name, i % 2 ? "male P5" : "female P5");
    EXPECT_TRUE(rows[i].reached) << rows[i].member_name << " " << rows[i].values << ": " << rows[i].reason;
    EXPECT_EQ(rows[i].verdict, "reached");
    EXPECT_GT(rows[i].hand_path, 0.05);
    EXPECT_GE(rows[i].rula_max, 1);
  }
  EXPECT_EQ(rows[0].values, "mouse_x = 44");
  // Again without --resume: refused, nothing changed; with it: nothing to do, the same rows.
  EXPECT_THROW(run_design_study(st, (dir / "out").string(), o), InputError);
  o.resume = true;
  const StudyRunSummary again = run_design_study(st, (dir / "out").string(), o);
  EXPECT_EQ(again.already_done, 4u);
  EXPECT_EQ(again.evaluated, 0u);
  EXPECT_EQ(read_study_rows(again.database).size(), 4u);
  // Another study may not resume this database.
  const DesignStudy other = parse_design_study(study_text("[44, 62]", "[female P5, male P5]"), (dir / "s.yaml").string());
  EXPECT_THROW(run_design_study(other, (dir / "out").string(), o), InputError);
  // The exports hold the same rows.
  const std::string csv = study_rows_csv(rows);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_EQ(study_rows_json(st, rows)["rows"].size(), 4u);
  fs::remove_all(dir);
}

// The "done when": a running study killed with SIGKILL at a random moment, then
// --resume: every row present exactly once and equal to a run that was not interrupted.
TEST(StudyRun, KilledAtARandomMomentAndResumedEqualsAnUninterruptedRun) {
  const fs::path dir = temp_dir("kill");
  const std::string file = (dir / "study.yaml").string();
  // Designs and members that plain SOO reaches: every number is then the same in any run
  // (where soo-auto's escape is needed, its wall-clock budget could decide differently).
  std::ofstream(file) << study_text("[44, 48, 52]", "[female P5, female P50, male P5]");
  const DesignStudy st = load_design_study(file);

  // The reference: uninterrupted, in this process.
  StudyRunOptions o;
  o.threads = 2;
  const std::vector<StudyRow> reference = read_study_rows(run_design_study(st, (dir / "reference").string(), o).database);
  ASSERT_EQ(reference.size(), 9u);
  for (const StudyRow& r : reference) EXPECT_EQ(r.planner, "soo") << r.member_name << " at " << r.values;

  // The CLI, killed somewhere between its start and its end.
  const std::string out = (dir / "killed").string();
  const auto start = [&](bool resume) {
    std::vector<std::string> args = {MANIKIN_CLI, "study", file, "--out", out, "--threads", "2"};
    if (resume) args.push_back("--resume");
    return spawn(args);
  };
  std::mt19937 rng(static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  const int after_ms = std::uniform_int_distribution<int>(100, 1500)(rng);
  const pid_t pid = start(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const bool killed = WIFSIGNALED(status);
  std::size_t before = 0;
  if (fs::exists(out + "/study.sqlite")) before = read_study_rows(out + "/study.sqlite").size();
  std::cout << "killed after " << after_ms << " ms (" << (killed ? "killed" : "it had ended") << "), " << before
            << " of 9 rows in the database\n";

  ASSERT_EQ(exit_status(start(true)), 0) << "the resumed run failed";
  expect_same_rows(read_study_rows(out + "/study.sqlite"), reference);
  EXPECT_TRUE(fs::exists(out + "/results.csv"));
  EXPECT_TRUE(fs::exists(out + "/report.html"));
  fs::remove_all(dir);
}

// The "done when": the study under MPI, 2 and 3 ranks (more ranks than units of some
// ranks' share, and than cores), gives the threaded run's database.
TEST(StudyRun, UnderMpiWithTwoAndThreeRanksTheDatabaseIsTheThreadedRuns) {
  const std::string mpiexec = MANIKIN_MPIEXEC;
  if (mpiexec.empty()) GTEST_SKIP() << "built without MPI (libopenmpi-dev)";
  const fs::path dir = temp_dir("mpi");
  const std::string file = (dir / "study.yaml").string();
  std::ofstream(file) << study_text("[44, 52]", "[female P5, male P5]");
  const DesignStudy st = load_design_study(file);
  StudyRunOptions o;
  o.threads = 2;
  const std::vector<StudyRow> reference = read_study_rows(run_design_study(st, (dir / "threads").string(), o).database);
  ASSERT_EQ(reference.size(), 4u);
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " ranks");
    const std::string out = (dir / ("mpi" + std::to_string(ranks))).string();
    // As root in a container, Open MPI wants to be told; --oversubscribe: 3 ranks on 2 cores.
    std::vector<std::string> args = {mpiexec, "--allow-run-as-root", "--oversubscribe", "-n", std::to_string(ranks)};
#ifdef MANIKIN_ASAN
    // Open MPI unloads its plugins before LeakSanitizer reports, so what they keep cannot be told
    // from ours by a suppression: no leak check in the ranks (the threaded runs have one).
    args.insert(args.end(), {"-x", "ASAN_OPTIONS=detect_leaks=0"});
#endif
    args.insert(args.end(), {MANIKIN_CLI, "study", file, "--out", out, "--threads", "1", "--pictures", "0"});
    const std::string said = out + ".txt";
    const pid_t pid = spawn(args, said);
    ASSERT_EQ(exit_status(pid), 0) << "mpirun failed";
    // Shared across the ranks (through manikin-mpi.so), not run whole by each of them.
    std::stringstream text;
    text << std::ifstream(said).rdbuf();
    EXPECT_NE(text.str().find("shared across " + std::to_string(ranks) + " MPI ranks"), std::string::npos) << text.str();
    expect_same_rows(read_study_rows(out + "/study.sqlite"), reference);
    EXPECT_TRUE(fs::exists(out + "/report.html"));
  }
  fs::remove_all(dir);
}

// NSGA-II (pagmo) over the office mouse's distance: a front of feasible designs, none of which
// another evaluated design beats in every objective, each with its rows in the database.
TEST(StudyOptimise, TheFrontIsFeasibleNonDominatedAndInTheDatabase) {
  const fs::path dir = temp_dir("optimise");
  const std::string text = "name: opt\nscenario: " + kOffice +
                           "\nparameters:\n  - {name: mouse_x, path: \"target[0]\", range: {from: 44, to: 56, steps: 4}}\n"
                           "members: [female P5, male P5]\n"
                           "optimise: {objectives: [rula_mean, {maximise: mouse_x}], constraints: {min_reach_share: 100 %},"
                           " population: 8, generations: 2, seed: 3}\n";
  const DesignStudy st = parse_design_study(text, (dir / "s.yaml").string());
  ASSERT_TRUE(st.optimise.given);
  EXPECT_EQ(st.optimise.objectives[1], "maximise mouse_x");
  OptimiseOptions o;
  o.threads = 2;
  const OptimiseResult r = optimise_design_study(st, (dir / "out").string(), o);
  EXPECT_EQ(r.fitness_calls, 8u * 3u);  // the first population and two generations
  EXPECT_GE(r.evaluated.size(), 4u);
  EXPECT_LE(r.evaluated.size(), r.fitness_calls);
  ASSERT_FALSE(r.front.empty());
  ASSERT_EQ(r.reevaluated.size(), r.front.size());
  for (const ParetoPoint& p : r.front) {
    ASSERT_GE(p.found_as, 0);
    const DesignSummary& d = r.evaluated.at(static_cast<size_t>(p.found_as));
    // Re-evaluated after the optimiser's designs; plain SOO reaches here, so the same numbers.
    EXPECT_EQ(p.design, static_cast<int>(r.evaluated.size() + static_cast<size_t>(&p - r.front.data())));
    EXPECT_EQ(p.reevaluated, p.objectives);
    EXPECT_TRUE(design_feasible(st, d));
    EXPECT_GE(p.x[0], 44.0);
    EXPECT_LE(p.x[0], 56.0);
    for (const DesignSummary& other : r.evaluated) {
      if (!design_feasible(st, other)) continue;
      const bool better_rula = design_objective(st, other, "rula_mean") < design_objective(st, d, "rula_mean");
      const bool better_x = design_objective(st, other, "maximise mouse_x") > design_objective(st, d, "maximise mouse_x");
      const bool no_worse = design_objective(st, other, "rula_mean") <= design_objective(st, d, "rula_mean") &&
                            design_objective(st, other, "maximise mouse_x") >= design_objective(st, d, "maximise mouse_x");
      EXPECT_FALSE(no_worse && (better_rula || better_x)) << other.values << " dominates " << d.values;
    }
  }
  // Every evaluated design and every re-evaluation is in the database, each member once.
  const std::vector<StudyRow> rows = read_study_rows(r.database);
  EXPECT_EQ(rows.size(), (r.evaluated.size() + r.front.size()) * 2);
  EXPECT_EQ(read_study_points(r.database).size(), r.evaluated.size() + r.front.size());
  const std::string csv = pareto_csv(st, r.front);
  EXPECT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), r.front.size() + 1);
  EXPECT_GT(pareto_hypervolume(st, r.evaluated, pareto_set(st, r.evaluated)), 0.0);
  // The optimiser needs ranges, and names only what exists.
  const std::string head = "name: bad\nscenario: " + kOffice + "\n";
  EXPECT_NE(error(head + "parameters:\n  - {name: x, path: \"target[0]\", values: [44, 50]}\n"
                         "optimise: {objectives: [reach_share, rula_worst]}\n")
                .find("the optimiser needs a range"),
            std::string::npos);
  EXPECT_NE(error(head + "parameters:\n  - {name: x, path: \"target[0]\", range: {from: 44, to: 50, steps: 2}}\n"
                         "optimise: {objectives: [reach_share, {minimise: y}]}\n")
                .find("no parameter named 'y'"),
            std::string::npos);
  EXPECT_NE(error(head + "parameters:\n  - {name: x, path: \"target[0]\", range: {from: 44, to: 50, steps: 2}}\n"
                         "optimise: {objectives: [reach_share, rula_worst], population: 10}\n")
                .find("multiple of 4"),
            std::string::npos);
  fs::remove_all(dir);
}

// A parameter that moves several numbers: each written as offset + scale x level.
// `manikin study --optimise` is run by manikin-optimise (the CLI does not link pagmo): the same
// front as the optimiser called in this process, its files written, its refusals kept.
TEST(StudyOptimise, TheCliHandsTheRunToManikinOptimiseWithTheSameFront) {
  const fs::path dir = temp_dir("optimise_cli");
  const std::string file = (dir / "s.yaml").string();
  std::ofstream(file) << "name: opt\nscenario: " + kOffice +
                             "\nparameters:\n  - {name: mouse_x, path: \"target[0]\", range: {from: 44, to: 56, steps: 4}}\n"
                             "members: [female P5]\n"
                             "optimise: {objectives: [rula_mean, {maximise: mouse_x}], population: 8, generations: 1, seed: 3}\n";
  const DesignStudy st = load_design_study(file);
  OptimiseOptions o;
  o.threads = 1;
  const OptimiseResult r = optimise_design_study(st, (dir / "here").string(), o);
  const std::string out = (dir / "cli").string();
  ASSERT_EQ(exit_status(spawn({MANIKIN_CLI, "study", file, "--optimise", "--threads", "1", "--out", out})), 0);
  std::ifstream in(out + "/pareto.csv");
  const std::string csv((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(csv, pareto_csv(st, r.front));
  EXPECT_TRUE(fs::exists(out + "/report.html"));
  // Refused before the hand-over, with the CLI's own exit status for bad input.
  EXPECT_EQ(exit_status(spawn({MANIKIN_CLI, "study", file, "--optimise", "--resume", "--out", out})), 2);
  fs::remove_all(dir);
}

TEST(StudyFile, ALinkedParameterWritesEveryValueItMoves) {
  const std::string text = "name: linked\nscenario: " + kOffice +
                           "\nparameters:\n  - name: x\n    range: {from: 40, to: 60, steps: 3}\n    set:\n"
                           "      - {path: \"target[0]\"}\n      - {path: \"target[1]\", offset: -2, scale: -0.5}\n";
  const DesignStudy st = parse_design_study(text, "s.yaml");
  ASSERT_EQ(st.parameters.at(0).links.size(), 2u);
  const Scenario s = design_scenario(st, design_points(st)[2]);  // x = 60 (cm, the scenario's unit)
  EXPECT_NEAR(s.target.x(), 0.60, 1e-9);
  EXPECT_NEAR(s.target.y(), (-2 - 30) / 100.0, 1e-9);
  EXPECT_THROW(parse_design_study("name: b\nscenario: " + kOffice +
                                      "\nparameters:\n  - {name: x, values: [a], set: [{path: \"target[0]\"}]}\n",
                                  "b.yaml"),
               InputError);
}

// The shipped studies read (the kitchen's needs the meshes beside the clone), and their grids
// are what docs/study.md describes.
TEST(StudyFile, TheShippedStudiesRead) {
  const std::string dir = std::string(MANIKIN_SOURCE_DIR) + "/examples/studies/";
  const DesignStudy office = load_design_study(dir + "office-mouse-distance.yaml");
  EXPECT_EQ(design_points(office).size(), 6u);
  EXPECT_EQ(office.members.size(), 6u);
  const DesignStudy housing = load_design_study(dir + "housing-opening.yaml");
  EXPECT_EQ(design_points(housing).size(), 25u);
  EXPECT_EQ(housing.members.size(), 20u);
  EXPECT_TRUE(housing.optimise.given);
  // The opening's walls move with it: 10 cm wide leaves 20 cm of wall on either side.
  const Scenario narrow = design_scenario(housing, {"10", "14"});
  bool found = false;
  for (const Obstacle& o : narrow.scene.obstacles)
    if (o.name == "front_right") {
      found = true;
      EXPECT_NEAR(o.size.y(), 0.20, 1e-9);
      EXPECT_NEAR(o.size.z(), 0.14, 1e-9);  // as high as the opening
    }
  EXPECT_TRUE(found);
  // The desk's height moves its top, the screen and the mouse together.
  const DesignStudy desk = load_design_study(dir + "office-desk-height.yaml");
  EXPECT_EQ(design_points(desk).size(), 12u);
  const Scenario low = design_scenario(desk, {"70", "52"});
  EXPECT_NEAR(low.target.x(), 0.52, 1e-9);
  EXPECT_NEAR(low.target.z(), 0.74, 1e-9);  // 4 cm above the 70 cm top
  for (const Obstacle& o : low.scene.obstacles) {
    if (o.name == "desk") {
      EXPECT_NEAR(o.pose.translation().z() + 0.5 * o.size.z(), 0.70, 1e-9);
    } else if (o.name == "screen") {
      EXPECT_NEAR(o.pose.translation().z(), 1.11, 1e-9);
    }
  }
  // The screen's height moves the screen and the point looked at; the start is where the
  // hands rest, so the arms are fitted to each member.
  const DesignStudy screen = load_design_study(dir + "office-screen-height.yaml");
  EXPECT_EQ(design_points(screen).size(), 5u);
  const Scenario high = design_scenario(screen, {"135"});
  ASSERT_EQ(high.tasks.size(), 3u);
  EXPECT_NEAR(high.tasks[1].goal.target.z(), 1.25, 1e-9);
  for (const Obstacle& o : high.scene.obstacles) {
    if (o.name == "screen") {
      EXPECT_NEAR(o.pose.translation().z(), 1.35, 1e-9);
    }
  }
  // The bracket: its depth behind the front wall's inner face (29 cm) and its lower edge.
  const DesignStudy bracket = load_design_study(dir + "housing-bracket.yaml");
  EXPECT_EQ(design_points(bracket).size(), 16u);
  EXPECT_EQ(bracket.members.size(), 20u);
  found = false;
  for (const Obstacle& o : design_scenario(bracket, {"12", "112"}).scene.obstacles)
    if (o.name == "bracket") {
      found = true;
      EXPECT_NEAR(o.pose.translation().x(), 0.41, 1e-9);
      EXPECT_NEAR(o.pose.translation().z() - 0.5 * o.size.z(), 1.12, 1e-9);  // the lower edge
      EXPECT_NEAR(o.pose.translation().z() + 0.5 * o.size.z(), 1.33, 1e-9);  // still at the top
    }
  EXPECT_TRUE(found);
  if (!fs::exists(std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/scenes/cupboard.stl"))
    GTEST_SKIP() << "../shared/data/scenes is absent: the kitchen study is not read";
  const DesignStudy kitchen = load_design_study(dir + "kitchen-cupboard-height.yaml");
  EXPECT_EQ(design_points(kitchen).size(), 7u);
  EXPECT_NEAR(design_scenario(kitchen, {"30"}).target.z(), 1.46, 1e-9);  // the grip 30 cm lower
}
