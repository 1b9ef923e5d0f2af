// Inputs an adversarial user gives (docs/reliability.md): each class of issue 14's findings,
// run as a user runs the program. Bad input: exit 2, a located message, nothing written. No
// input hangs, exhausts memory, or turns into a wrong answer; a result folder is all new or all
// old, whatever moment a run is killed at.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "manikin/collision.hpp"
#include "manikin/evaluate.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"
#include "manikin/robot.hpp"
#include "manikin/text.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace manikin;
using cli_util::Outcome;
using cli_util::quote;
using cli_util::slurp;

namespace {

const std::string kCli = MANIKIN_CLI;
const fs::path kData = fs::path(MANIKIN_SOURCE_DIR) / "tests" / "data";

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class Hardening : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("manikin_hard_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  Outcome run(const std::string& args) { return cli_util::run_in(dir_, kCli, args); }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name, std::ios::binary) << text; }

  // The SCARA reach with `extra` appended (a top-level key or a planner setting).
  std::string scara(const std::string& extra) { return slurp(kData / "scara_reach.yaml") + extra; }

  // `plan FILE` must fail as bad input: exit 2, the message `expected` (file:line:col ...), no
  // output folder.
  void expect_rejected(const std::string& file, const std::string& expected, const std::string& args = "") {
    const Outcome o = run("plan " + file + " " + args);
    EXPECT_EQ(o.status, 2) << file << ": " << o.err;
    EXPECT_TRUE(contains(o.err, expected)) << "expected '" << expected << "' in: " << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << file;
  }

  fs::path dir_;
};

// ---- a wrong answer ---------------------------------------------------------------------

TEST_F(Hardening, AResolutionTheCheckCannotWalkIsRefusedNeverWeakened) {
  write("fine.yaml", scara("  resolution: 1e-12 cm\n"));
  expect_rejected("fine.yaml", "fine.yaml:16:15: error: 'planner.resolution' = '1e-12 cm' is outside the range");
  // The library refuses it too, and a count of checks it cannot walk is an error, not one check.
  const Robot robot = make_scara3r(0.2, 0.1, 0.2, 0.02, 0.02);
  CollisionOptions tiny;
  tiny.resolution = 1e-14;
  EXPECT_THROW(CollisionModel(robot, Scene{}, tiny), std::invalid_argument);
  CollisionOptions finest;
  finest.resolution = kMinResolution;
  const CollisionModel world(robot, Scene{}, finest);
  VecX q0 = VecX::Zero(3), q1 = VecX::Zero(3);
  q1[0] = 1.0;
  EXPECT_GT(motion_intervals(world, q0, q1), 100000);  // 0.5 m of arm turned 1 rad at 1 um
  q1[0] = 1e6;  // a million radians: no motion of this robot
  EXPECT_THROW(motion_intervals(world, q0, q1), std::range_error);
}

// ---- numbers that would become infinite after the finite check ---------------------------

TEST_F(Hardening, EveryQuantityHasARangeAfterItsUnit) {
  struct Case {
    std::string extra, expected;
  };
  const Case cases[] = {
      {"  rrt: {time_limit: 1e10}\n", "'planner.rrt.time_limit' = '1e10' is outside the range (0, 3600] s"},
      {"  escape: {time_limit: 1e10 s}\n", "'planner.escape.time_limit' = '1e10 s' is outside the range"},
      {"  escape: {range: 0}\n", "'planner.escape.range'"},
      {"  escape: {range_from_start: 1.5}\n", "'planner.escape.range_from_start'"},
      {"  rrt: {range: -0.1}\n", "'planner.rrt.range'"},
  };
  for (const Case& c : cases) {
    write("q.yaml", scara(c.extra));
    expect_rejected("q.yaml", c.expected);
  }
  std::string step = slurp(kData / "scara_reach.yaml");
  step.replace(step.find("step: 0.05 rad"), 14, "step: 1e300 rad");
  write("step.yaml", step);
  expect_rejected("step.yaml", "'planner.step' = '1e300 rad' is outside the range (0, 180] deg");
  // A target at 1e308: the length range (100 m) in the file's unit.
  std::string far = slurp(kData / "scara_reach.yaml");
  far.replace(far.find("target: [30, 20, 0]"), 19, "target: [1e308, 20, 0]");
  write("far.yaml", far);
  expect_rejected("far.yaml", "far.yaml:10:10: error: 'target[1]' = '1e308' is outside the range [-10000, 10000] cm");

  // Times, masses, forces, speeds of a manikin scenario.
  const std::string office = slurp(fs::path(MANIKIN_SOURCE_DIR) / "examples/office/sequence-female-p50-sitting.yaml");
  const auto variant = [&](const std::string& from, const std::string& to) {
    std::string s = office;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const Case manikin_cases[] = {
      {"{hold: 10 s, mass: 0.2 kg}", "'tasks[3].hold' = '1e308 h' is outside the range (0, 86400] s"},
      {"{hold: 10 s, mass: 0.2 kg}", "'tasks[3].mass' = '1e308 kg' is outside the range [0, 1000] kg"},
      {"{hold: 10 s, mass: 0.2 kg}", "'tasks[3].load' = '1e308 kN' is outside the range [0, 10000] N"},
  };
  const std::string replacements[] = {"{hold: 1e308 h, mass: 0.2 kg}", "{hold: 10 s, mass: 1e308 kg}",
                                      "{hold: 10 s, load: 1e308 kN}"};
  for (size_t i = 0; i < 3; ++i) {
    write("m.yaml", variant(manikin_cases[i].extra, replacements[i]));
    expect_rejected("m.yaml", manikin_cases[i].expected);
    // evaluate rejects it the same way, before planning.
    const Outcome e = run("evaluate m.yaml");
    EXPECT_EQ(e.status, 2) << e.err;
    EXPECT_TRUE(contains(e.err, "m.yaml:17:")) << e.err;
  }
  write("slow.yaml", office + "  timing: {hand_speed: 1e-300}\n");
  expect_rejected("slow.yaml", "'evaluation.timing.hand_speed' = '1e-300' is outside the range [1, 1000] cm");
  // A mesh scaled by 1e308.
  write("cube.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  write("big.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: cube.obj, scale: 1e308}\n"));
  expect_rejected("big.yaml", "'obstacles[1].scale' = '1e308' is outside the range [1e-06, 1e+06]");
  // Within range but huge after the scale: the mesh's extent is checked after scaling.
  write("huge.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: cube.obj, units: m, scale: 1e5}\n"));
  expect_rejected("huge.yaml", "m from its origin after scaling");
}

TEST_F(Hardening, TheLibraryChecksTheRangesWhereTheValuesAreUsed) {
  // A scenario made in code passes no reader: evaluate and RRT-Connect check what they take.
  Scenario s = load_scenario((fs::path(MANIKIN_SOURCE_DIR) / "examples/office/sequence-female-p50-sitting.yaml").string());
  s.tasks.back().duration = 1e308;
  EXPECT_THROW(evaluate(s), std::invalid_argument);
  s = load_scenario((kData / "scara_reach.yaml").string());
  s.rrt.time_limit = 1e10;
  const CollisionModel world(s.robot, s.scene, s.collision);
  EXPECT_THROW(plan_scenario(s, world, "rrtconnect"), std::invalid_argument);
}

// ---- inputs that would hang or eat memory ------------------------------------------------

TEST_F(Hardening, FifosAndDevicesAreRefusedBeforeAByteIsRead) {
  ASSERT_EQ(::mkfifo((dir_ / "pipe.yaml").c_str(), 0644), 0);
  expect_rejected("pipe.yaml", "pipe.yaml: error: is not a regular file");
  expect_rejected("/dev/zero", "/dev/zero: error: is not a regular file");
  ASSERT_EQ(::mkfifo((dir_ / "pipe.stl").c_str(), 0644), 0);
  write("mesh.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: pipe.stl}\n"));
  expect_rejected("mesh.yaml", "is not a regular file");
  write("zero.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: /dev/zero}\n"));
  expect_rejected("zero.yaml", "is not a regular file");
}

TEST_F(Hardening, AMeshHeaderPromisingMoreThanTheFileHoldsIsRefused) {
  // 240 bytes that promise 10^9 faces: Assimp would ask for 18 GB.
  write("liar.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1000000000\nproperty list uchar int vertex_indices\nend_header\n" +
            std::string(36, '\0'));
  write("ply.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: liar.ply}\n"));
  const auto start = std::chrono::steady_clock::now();
  expect_rejected("ply.yaml", "the header declares 1000000000 faces");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  write("liar.off", "OFF\n100000000 100000000 0\n0 0 0\n");
  write("off.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: liar.off}\n"));
  expect_rejected("off.yaml", "the header declares");
}

TEST_F(Hardening, AHugePolygonIsRefusedBeforeTriangulation) {
  // One OBJ face of 200 000 corners: Assimp triangulates it in O(n^2), about a minute.
  std::string obj;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / n;
    obj += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0\n";
  }
  obj += "f";
  for (int i = 1; i <= n; ++i) obj += " " + std::to_string(i);
  obj += "\n";
  write("disc.obj", obj);
  write("disc.yaml", scara("obstacles:\n  - {type: mesh, name: disc, file: disc.obj, units: cm}\n"));
  expect_rejected("disc.yaml", "has 200000 corners, more than the limit of 4096");
}

TEST_F(Hardening, ManyKeysAreReadInLinearTime) {
  std::string text = slurp(kData / "scara_reach.yaml");
  std::string keys;
  for (int i = 0; i < 240000; ++i) keys += "k" + std::to_string(i) + ": 1\n";
  write("keys.yaml", text + keys);
  const auto start = std::chrono::steady_clock::now();
  expect_rejected("keys.yaml", "unknown key 'k0'");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  // Duplicates are still found, and said where the first one was.
  write("dup.yaml", text + "k: 1\nk: 2\n");
  expect_rejected("dup.yaml", "dup.yaml:17:1: error: duplicate key 'k' (first given at line 16)");
}

TEST_F(Hardening, CountsOnTheCommandLineAreBounded) {
  const Outcome o = run("fatigue --load 0.3 --duration 60 --points 200000000");
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_TRUE(contains(o.err, "--points must be from 2 to 100000")) << o.err;
}

TEST_F(Hardening, ALargeMeshGivesPicturesOfBoundedSize) {
  // A sphere of 2 x 160 x 320 = 102 400 triangles beside the arm, as binary STL.
  const int rings = 160, sectors = 320;
  std::string stl(80, '\0');
  const uint32_t count = 2u * rings * sectors;
  stl.append(reinterpret_cast<const char*>(&count), 4);
  const auto at = [&](int r, int s) {
    const double th = 3.14159265358979 * r / rings, ph = 2 * 3.14159265358979 * s / sectors;
    return std::array<float, 3>{static_cast<float>(40 + 5 * std::sin(th) * std::cos(ph)),
                                static_cast<float>(-30 + 5 * std::sin(th) * std::sin(ph)),
                                static_cast<float>(5 * std::cos(th))};
  };
  const auto tri = [&](const std::array<float, 3>& a, const std::array<float, 3>& b, const std::array<float, 3>& c) {
    const float zero[3] = {0, 0, 0};
    stl.append(reinterpret_cast<const char*>(zero), 12);
    for (const auto* p : {&a, &b, &c}) stl.append(reinterpret_cast<const char*>(p->data()), 12);
    stl.append(2, '\0');
  };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < sectors; ++s) {
      tri(at(r, s), at(r + 1, s), at(r + 1, s + 1));
      tri(at(r, s), at(r + 1, s + 1), at(r, s + 1));
    }
  write("ball.stl", stl);
  write("ball.yaml", scara("obstacles:\n  - {type: mesh, name: ball, file: ball.stl, units: cm}\n"));
  const Outcome o = run("plan ball.yaml --out o");
  EXPECT_EQ(o.status, 0) << o.err;
  ASSERT_TRUE(fs::exists(dir_ / "o" / "path.svg"));
  // Drawn with at most 20 000 of its triangles: well under 5 MB instead of about 12.
  EXPECT_LT(fs::file_size(dir_ / "o" / "path.svg"), 5u << 20);
  EXPECT_TRUE(contains(slurp(dir_ / "o" / "path.svg"), "<title>ball</title>"));
}

// ---- silently ignored input ------------------------------------------------------------

TEST_F(Hardening, UnknownKeysInsideFatigueAreErrorsWithASuggestion) {
  const std::string office = slurp(fs::path(MANIKIN_SOURCE_DIR) / "examples/office/sequence-female-p50-sitting.yaml");
  write("mvc.yaml", office + "  fatigue: {mvc: {shoulder_flexon: 40 N m}}\n");
  expect_rejected("mvc.yaml", "unknown key 'shoulder_flexon' in 'evaluation.fatigue.mvc' (a joint action) (did you mean "
                              "'shoulder_flexion'?)");
  write("k.yaml", office + "  fatigue: {k: {tail: 1 /min}}\n");
  expect_rejected("k.yaml", "unknown key 'tail' in 'evaluation.fatigue.k'");
  // The names it does take: actions, channels, groups.
  write("ok.yaml", office + "  fatigue: {mvc: {r_shoulder_flexion: 40 N m}, k: {shoulder: 1 /min, elbow_flexion: 1 /min}}\n");
  const Outcome ok = run("pose ok.yaml");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST_F(Hardening, ASecondYamlDocumentIsAnError) {
  write("two.yaml", scara("---\nname: another\n"));
  expect_rejected("two.yaml", "two.yaml:16:1: error: a second YAML document");
}

TEST_F(Hardening, AnEmptyOptionValueIsAnError) {
  const Outcome o = run("plan " + quote((kData / "scara_reach.yaml").string()) + " --step ''");
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(contains(o.err, "--step: an empty value")) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- what the fuzzers found ---------------------------------------------------------------

TEST_F(Hardening, TheFuzzersFindingsStayFixed) {
  // yaml-cpp 0.7 loops for ever on a ',' it cannot place when asked for every document.
  for (const std::string& text : {std::string(","), std::string("\"a\",\n"), scara(",\n")}) {
    write("comma.yaml", text);
    const auto start = std::chrono::steady_clock::now();
    const Outcome o = run("plan comma.yaml");
    EXPECT_EQ(o.status, 2) << text;
    EXPECT_TRUE(contains(o.err, "comma.yaml:")) << o.err;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  }
  write("comma.yaml", ",");
  expect_rejected("comma.yaml", "comma.yaml:1:1: error: a ',' outside a [...] or {...} list");
  // A PLY header without its end, or with junk around an end_header: Assimp read on for ever.
  write("open.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: open.ply}\n"));
  write("open.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  expect_rejected("open.yaml", "the PLY header does not end");
  write("open.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend\n0 0 0\n");
  expect_rejected("open.yaml", "mesh file 'open.ply': the PLY header: unexpected line 'end'");
  write("open.ply", "ply\nformat ascii 1.0\nelement vertex 3\npropeend_headery\nend_header\n0\n0\n0\n");
  expect_rejected("open.yaml", "the PLY header: unexpected line 'propeend_headery'");
  // Vertical tabs before end_header: Assimp's reader never found the header's end (a fuzzer).
  write("open.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\n\v\v\vend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_rejected("open.yaml", "mesh file 'open.ply': the PLY header: a control character (0x0b) in the line");
  // A malformed PLY header made Assimp's reader mark triangles as polygons, and its
  // triangulation aborted the program (Debian builds Assimp with its assertions on).
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproat z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float xy[6] = {0, 0, 1, 0, 0, 1};
  ply.append(reinterpret_cast<const char*>(xy), sizeof xy);
  const unsigned char corners = 3;
  const int face[3] = {0, 1, 2};
  ply.append(reinterpret_cast<const char*>(&corners), 1);
  ply.append(reinterpret_cast<const char*>(face), sizeof face);
  write("bad.ply", ply);
  write("bad.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: bad.ply}\n"));
  const Outcome bad = run("plan bad.yaml --out b");
  EXPECT_TRUE(bad.status == 0 || bad.status == 2 || bad.status == 3) << "status " << bad.status << ": " << bad.err;
  // An OFF face naming vertices the file does not have: Assimp's reader read out of bounds.
  write("bad.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 9 3\n");
  write("off.yaml", scara("obstacles:\n  - {type: mesh, name: part, file: bad.off}\n"));
  expect_rejected("off.yaml", "mesh file 'bad.off': face 2: expected 3 vertex indices from 0 to 3");
  // An OFF header run into its counts: Assimp read counts out of the word and asked for 45 GB.
  write("bad.off", "OFF0000000000020000000003 20000000007\n");
  expect_rejected("off.yaml", "an OFF file starts with the word OFF, not 'OFF0000000000020000");
  write("bad.off", "00000004040000000000404 4\n");
  expect_rejected("off.yaml", "an OFF file starts with the word OFF, not '00000004040000000000'");
  // A TRC's NumFrames of 2.2e63 became a count by undefined behaviour.
  write("many.trc",
        "PathFileType\t4\t(X/Y/Z)\tmany.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        "100\t100\t2222222222222222222222222222222222222222222222222222222222222224\t1\tmm\n"
        "Frame#\tTime\tA\nX1\tY1\tZ1\n1\t0\t1\t2\t3\n");
  const Outcome trc = run("retarget many.trc --mapping arm26 --member 'male P50' --out r");
  EXPECT_EQ(trc.status, 2) << trc.err;
  EXPECT_TRUE(contains(trc.err, "NumFrames must be a whole number up to 10^15")) << trc.err;
  // A BVH's Frames: 2.9e70 was printed through a conversion to long long, undefined too.
  write("many.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
                    "  End Site\n  {\n    OFFSET 0 5 0\n  }\n}\nMOTION\nFrames: 2.9e70\nFrame Time: 0.01\n0 0 0\n");
  const Outcome bvh = run("retarget many.bvh --mapping cmu_bvh --member 'male P50' --out r");
  EXPECT_EQ(bvh.status, 2) << bvh.err;
  EXPECT_TRUE(contains(bvh.err, "the number of frames must be a whole number up to 10^15")) << bvh.err;
}

// ---- errors with a location and the right exit status -------------------------------------

TEST_F(Hardening, ErrorsFoundAfterReadingStillPointAtTheFile) {
  const fs::path office = fs::path(MANIKIN_SOURCE_DIR) / "examples/office/sequence-female-p50-sitting.yaml";
  const Outcome o = run("plan " + quote(office.string()) + " --planner rrtconnect");
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(contains(o.err, "sequence-female-p50-sitting.yaml:15:5: error: planner 'rrtconnect' plans to positions only"))
      << o.err;
}

TEST_F(Hardening, ABadOutputFolderIsFoundBeforeTheWork) {
  const std::string scenario = quote((kData / "scara_reach.yaml").string());
  write("F", "a file");
  for (const std::string& out : {std::string("/proc/x"), std::string("F/sub")}) {
    for (const std::string& command : {std::string("plan"), std::string("export-mjcf")}) {
      const Outcome o = run(command + " " + scenario + " --out " + out);
      EXPECT_EQ(o.status, 2) << command << " --out " << out << ": " << o.err;
      EXPECT_TRUE(contains(o.err, "error: --out: cannot")) << o.err;
      EXPECT_FALSE(contains(o.err, "internal error")) << o.err;
      EXPECT_FALSE(contains(o.out, "reached")) << "planned before the check: " << o.out;
    }
  }
  // A folder of someone else's files is never replaced by a result.
  fs::create_directories(dir_ / "mine");
  write("mine/thesis.tex", "years of work");
  const Outcome mine = run("plan " + scenario + " --out mine");
  EXPECT_EQ(mine.status, 2);
  EXPECT_TRUE(contains(mine.err, "holds files that are not a manikin result")) << mine.err;
  EXPECT_EQ(slurp(dir_ / "mine/thesis.tex"), "years of work");
}

TEST_F(Hardening, InconsistentMeasuresAreRefusedNotTurnedIntoNegativeLengths) {
  const Outcome o = run("member 'female trochanterion_height 1.6 m'");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_TRUE(contains(o.err, "the measures disagree: the trunk would be -272 mm long")) << o.err;
  EXPECT_FALSE(contains(o.out, "-")) << o.out;
}

// ---- terminal injection ---------------------------------------------------------------

TEST_F(Hardening, ControlCharactersAreNeverEchoedRaw) {
  EXPECT_EQ(manikin::printable("a\x1b[2Jb\a\n"), "a\\x1b[2Jb\\x07\n");
  EXPECT_EQ(manikin::printable("\xc2\x9b" "31m"), "\\xc2\\x9b31m");  // C1 CSI in UTF-8
  EXPECT_EQ(manikin::printable("caf\xc3\xa9"), "caf\xc3\xa9");         // text stays text
  write("esc.yaml", scara("\x1b]0;owned\a: 1\n"));
  const Outcome key = run("plan esc.yaml");
  EXPECT_EQ(key.status, 2);
  EXPECT_FALSE(contains(key.err, "\x1b")) << key.err;
  EXPECT_TRUE(contains(key.err, "\\x1b]0;owned\\x07")) << key.err;
  const Outcome arg = run("plan $'\\x1b[31mred' --step 1");
  EXPECT_EQ(arg.status, 2);
  EXPECT_FALSE(contains(arg.err, "\x1b")) << arg.err;
  write("name.yaml", "name: \"bad\\e[31m\"\n" + scara("").substr(scara("").find("description:")));
  const Outcome name = run("plan name.yaml");
  EXPECT_EQ(name.status, 2);
  EXPECT_TRUE(contains(name.err, "'name' holds a control character (\\x1b)")) << name.err;
}

// ---- a result folder is all new or all old ----------------------------------------------

// The folder's files agree with one another: trajectory.csv has the rows of result.json's
// path, and result.json's step is the one the run was given. Returns the step, or -1 when
// the folder does not exist.
double consistent_folder(const fs::path& dir) {
  if (!fs::exists(dir)) return -1.0;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "result.json"));
  std::ifstream csv(dir / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, j["path"].size()) << dir;
  EXPECT_TRUE(fs::exists(dir / "path.svg")) << dir;
  EXPECT_TRUE(fs::exists(dir / ".manikin-run")) << dir;
  return j["step"].get<double>();
}

// What a run leaves beside and inside the folder besides the results: only the lock.
std::vector<std::string> strays(const fs::path& parent) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(parent)) {
    const std::string f = e.path().filename().string();
    if (f == ".o.lock" || f == "o" || f == "result.json" || f == "trajectory.csv" || f == "path.svg" ||
        f == "motion.mot" || f == "markers.trc" || f == ".manikin-run")
      continue;
    out.push_back(e.path().string());
  }
  return out;
}

TEST_F(Hardening, AKilledRunNeverLeavesAMixedFolder) {
  // The stalling SCARA (many iterations, a few ms) and the reaching one alternate with two
  // steps, so consecutive runs write different files; each run is killed with SIGKILL at a
  // random moment of its life.
  const std::string files[] = {(kData / "scara_stall.yaml").string(), (kData / "scara_reach.yaml").string()};
  const double steps[] = {0.05, 0.08};
  std::mt19937 rng(14);
  // A whole run, timed: the kills fall anywhere from its start to half again its length.
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome full = run("plan " + quote(files[0]) + " --out o --step 0.05");
  ASSERT_NE(full.status, 2) << full.err;
  const int span_us =
      static_cast<int>(1.5e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  int killed = 0, finished = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int k = trial % 2;
    const std::string step = trial % 4 < 2 ? "0.05" : "0.08";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      if (::chdir(dir_.c_str()) != 0) ::_exit(99);
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
      ::execl(kCli.c_str(), kCli.c_str(), "plan", files[k].c_str(), "--out", "o", "--step", step.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(98);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, span_us)(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) ++killed;
    else ++finished;
    // Whatever the moment, the folder is one run's: its files agree, its step is one given.
    const double s = consistent_folder(dir_ / "o");
    EXPECT_TRUE(s == steps[0] || s == steps[1]) << "trial " << trial << ": step " << s;
  }
  EXPECT_GT(killed, 20);
  EXPECT_GT(finished, 5);
  // The next run cleans what the killed ones left: only the results and the lock remain.
  const Outcome last = run("plan " + quote(files[1]) + " --out o --step 0.08");
  EXPECT_TRUE(last.status == 0 || last.status == 3) << last.err;  // reached or stalled: written
  EXPECT_EQ(consistent_folder(dir_ / "o"), 0.08);
  EXPECT_EQ(strays(dir_), std::vector<std::string>{});
  std::cout << "[ killed " << killed << ", finished " << finished << " of 100 runs ]\n";
}

TEST_F(Hardening, TwoRunsIntoOneFolderNeverMix) {
  // Two runs started together into one folder: one waits for nothing and fails at once with a
  // clear message, or they ran one after the other; the folder is one run's either way.
  const std::string a = "plan " + quote((kData / "scara_stall.yaml").string()) + " --out o --step 0.05";
  const std::string b = "plan " + quote((kData / "scara_reach.yaml").string()) + " --out o --step 0.08";
  int refused = 0;
  for (int round = 0; round < 20; ++round) {
    Outcome ra, rb;
    std::thread ta([&] { ra = cli_util::run_in(dir_, kCli, a); });
    std::thread tb([&] { rb = cli_util::run_in(dir_, kCli, b); });
    ta.join();
    tb.join();
    for (const Outcome* r : {&ra, &rb})
      if (r->status == 2) {
        ++refused;
        EXPECT_TRUE(contains(r->err, "another manikin run is writing 'o' now")) << r->err;
      }
    const double s = consistent_folder(dir_ / "o");
    EXPECT_TRUE(s == 0.05 || s == 0.08) << s;
  }
  std::cout << "[ " << refused << " of 40 runs refused while the other wrote ]\n";
  EXPECT_EQ(strays(dir_), std::vector<std::string>{});
}

}  // namespace
