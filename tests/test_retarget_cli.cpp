// `manikin retarget` and `manikin mapping`, run as a user runs them: the files written (the
// OpenSim .mot read back, the CSV columns against the dofs and the markers, the JSON's numbers
// against the CSV's), bad arguments (exit 2, a message, nothing written), and every recording of
// ../shared/data/mocap (skipped with a message where the folder is absent). A small TRC file the
// test writes itself (markers computed from the manikin at known joint angles) makes the tests
// independent of the shared data.
#include "manikin/anthropometry.hpp"
#include "manikin/manikin.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/retarget.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace manikin;

namespace {

const std::string kCli = MANIKIN_CLI;
const fs::path kShared = fs::path(MANIKIN_SOURCE_DIR) / ".." / "shared" / "data" / "mocap";
const std::vector<std::string> kOutputs = {"motion.csv", "motion.mot", "residuals.csv", "retarget.json", "retarget.svg"};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out = split(text, '\n');
  if (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

// A CSV file: its header and rows of cells.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  // The column's numbers; NaN for an empty cell.
  std::vector<double> numbers(int c) const {
    std::vector<double> v;
    for (const auto& r : rows) v.push_back(r.at(static_cast<size_t>(c)).empty() ? NAN : std::stod(r[static_cast<size_t>(c)]));
    return v;
  }
};

Csv read_csv(const fs::path& p) {
  Csv csv;
  const std::vector<std::string> ls = lines(slurp(p));
  if (ls.empty()) return csv;
  csv.header = split(ls[0], ',');
  for (size_t i = 1; i < ls.size(); ++i) csv.rows.push_back(split(ls[i], ','));
  return csv;
}

// An OpenSim motion file read back as OpenSim's Storage reads it: header lines up to
// "endheader" (key=value where there is an '='), the tab-separated column labels, then rows.
struct Mot {
  std::string name;
  std::map<std::string, std::string> header;
  std::vector<std::string> labels;
  std::vector<std::vector<double>> rows;
  bool has_endheader = false;
};

Mot read_mot(const fs::path& p) {
  Mot m;
  const std::vector<std::string> ls = lines(slurp(p));
  size_t i = 0;
  if (!ls.empty()) m.name = ls[i++];
  for (; i < ls.size(); ++i) {
    if (ls[i] == "endheader") {
      m.has_endheader = true;
      ++i;
      break;
    }
    const size_t eq = ls[i].find('=');
    if (eq != std::string::npos) m.header[ls[i].substr(0, eq)] = ls[i].substr(eq + 1);
  }
  if (i < ls.size()) m.labels = split(ls[i++], '\t');
  for (; i < ls.size(); ++i) {
    std::vector<double> row;
    for (const std::string& cell : split(ls[i], '\t')) row.push_back(std::stod(cell));
    m.rows.push_back(row);
  }
  return m;
}

struct Outcome {
  int status = -1;
  std::string out, err;
};

// The small recording: the upper_body_13 markers of a male P50 manikin raising the right arm
// (shoulder flexion 0 -> 60 deg, elbow 10 -> 80 deg) over 60 frames at 50 Hz, in mm; the
// right wrist's RWRB marker missing in frames 20-39 (0.4 s: longer than the gaps bridged), and
// a box marker the mapping does not know.
constexpr int kFrames = 60;
constexpr double kRate = 50.0;
constexpr int kGapFirst = 20, kGapEnd = 40;

std::string cell(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5f", v);
  return b;
}

std::string small_trc() {
  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  const Member member = member_from_description("male P50");
  const Robot robot = make_manikin(member);
  MarkerIk ik(robot, mapping, member);
  const int flexion = robot.model.dof_index("r_shoulder_flexion"), elbow = robot.model.dof_index("r_elbow_flexion");
  std::vector<std::string> labels;
  for (const MarkerPoint& p : mapping.points) labels.push_back(p.marker);
  labels.push_back("BOX1");
  const int wrist = static_cast<int>(std::find(labels.begin(), labels.end(), "RWRB") - labels.begin());
  std::ostringstream o;
  o << "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n";
  o << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  o << kRate << "\t" << kRate << "\t" << kFrames << "\t" << labels.size() << "\tmm\t" << kRate << "\t1\t" << kFrames << "\n";
  o << "Frame#\tTime";
  for (const std::string& l : labels) o << "\t" << l << "\t\t";
  o << "\n\t";
  for (size_t i = 0; i < labels.size(); ++i) o << "\tX" << i + 1 << "\tY" << i + 1 << "\tZ" << i + 1;
  o << "\n\n";
  for (int f = 0; f < kFrames; ++f) {
    const double s = static_cast<double>(f) / (kFrames - 1);
    VecX q = manikin_posture(robot.model, "standing");
    q[flexion] = s * 60.0 * std::numbers::pi / 180.0;
    q[elbow] = (10.0 + 70.0 * s) * std::numbers::pi / 180.0;
    std::vector<Vec3> points = ik.model_points(q);
    points.push_back(Vec3(0.6, -0.2, 0.9));
    o << f + 1 << "\t" << cell(f / kRate);
    for (size_t i = 0; i < points.size(); ++i) {
      const bool gap = static_cast<int>(i) == wrist && f >= kGapFirst && f < kGapEnd;
      for (int k = 0; k < 3; ++k) o << "\t" << (gap ? std::string() : cell(points[i][k] * 1000.0));
    }
    o << "\n";
  }
  return o.str();
}

class RetargetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("manikin_retarget_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  Outcome run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = "cd " + quote(dir_.string()) + " && " + quote(kCli) + " " + args + " >" + quote(out.string()) +
                            " 2>" + quote(err.string());
    const int raw = std::system(cmd.c_str());
    Outcome r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  fs::path write_small_trc() {
    const fs::path p = dir_ / "small.trc";
    std::ofstream(p) << small_trc();
    return p;
  }

  fs::path dir_;
};

// The dof names a mapping moves on the manikin, in dof order.
std::vector<std::string> mapping_dof_names(const std::string& mapping_name) {
  const Robot robot = make_manikin(member_from_description("male P50"));
  const std::vector<std::string> names = robot.model.dof_names();
  std::vector<std::string> out;
  for (int d : mapping_dofs(robot, builtin_marker_mapping(mapping_name))) out.push_back(names[static_cast<size_t>(d)]);
  return out;
}

}  // namespace

TEST_F(RetargetCli, SmallTrcWritesEveryFile) {
  const fs::path trc = write_small_trc();
  const Outcome r = run("retarget " + quote(trc.string()) + " --out out");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  for (const std::string& f : kOutputs) EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / f)) << f;
  // The summary: the mapping it guessed, the markers by name, the RMS, the speed.
  EXPECT_TRUE(contains(r.out, "mapping: upper_body_13 (guessed")) << r.out;
  EXPECT_TRUE(contains(r.out, "unused (1): BOX1")) << r.out;
  EXPECT_TRUE(contains(r.out, "missing (0): none")) << r.out;
  EXPECT_TRUE(contains(r.out, "RMS per frame: mean")) << r.out;
  EXPECT_TRUE(contains(r.out, "frames/s")) << r.out;
  EXPECT_TRUE(contains(r.out, "RWRB")) << "the long gap is reported by the marker's name:\n" << r.out;
}

TEST_F(RetargetCli, MotFileReadsBackAsOpenSimWritesIt) {
  const fs::path trc = write_small_trc();
  ASSERT_EQ(run("retarget " + quote(trc.string()) + " --out out").status, 0);
  const Mot mot = read_mot(dir_ / "out" / "motion.mot");
  const Csv csv = read_csv(dir_ / "out" / "motion.csv");
  const std::vector<std::string> dofs = mapping_dof_names("upper_body_13");

  EXPECT_FALSE(mot.name.empty());
  EXPECT_EQ(mot.name.find('='), std::string::npos) << "the first line is the motion's name";
  ASSERT_TRUE(mot.has_endheader);
  EXPECT_EQ(mot.header.at("version"), "1");
  EXPECT_EQ(mot.header.at("inDegrees"), "yes");
  EXPECT_EQ(std::stoi(mot.header.at("nRows")), kFrames);
  EXPECT_EQ(std::stoi(mot.header.at("nColumns")), static_cast<int>(dofs.size()) + 1);
  // The first lines in OpenSim's order.
  const std::vector<std::string> ls = lines(slurp(dir_ / "out" / "motion.mot"));
  ASSERT_GE(ls.size(), 5u);
  EXPECT_EQ(ls[1], "version=1");
  EXPECT_EQ(ls[2], "nRows=" + std::to_string(kFrames));
  EXPECT_EQ(ls[3], "nColumns=" + std::to_string(dofs.size() + 1));
  EXPECT_EQ(ls[4], "inDegrees=yes");

  std::vector<std::string> expected = {"time"};
  expected.insert(expected.end(), dofs.begin(), dofs.end());
  EXPECT_EQ(mot.labels, expected);
  ASSERT_EQ(mot.rows.size(), static_cast<size_t>(kFrames));
  for (const auto& row : mot.rows) ASSERT_EQ(row.size(), expected.size());
  // The same angles (deg) and times as motion.csv.
  for (size_t k = 0; k < dofs.size(); ++k) {
    const int c = csv.column(dofs[k]);
    ASSERT_GE(c, 0) << dofs[k];
    const std::vector<double> v = csv.numbers(c);
    for (size_t f = 0; f < mot.rows.size(); ++f) EXPECT_NEAR(mot.rows[f][k + 1], v[f], 2e-6) << dofs[k] << " frame " << f;
  }
  const std::vector<double> t = csv.numbers(csv.column("time"));
  for (size_t f = 0; f < mot.rows.size(); ++f) {
    EXPECT_NEAR(mot.rows[f][0], t[f], 2e-6);
    EXPECT_NEAR(mot.rows[f][0], f / kRate, 1e-6);
  }
  // The motion itself: shoulder flexion 0 -> 60 deg, elbow 10 -> 80 deg (markers exact but
  // for the printed precision).
  const size_t fl = static_cast<size_t>(std::find(dofs.begin(), dofs.end(), "r_shoulder_flexion") - dofs.begin()) + 1;
  const size_t el = static_cast<size_t>(std::find(dofs.begin(), dofs.end(), "r_elbow_flexion") - dofs.begin()) + 1;
  ASSERT_LT(fl, expected.size());
  ASSERT_LT(el, expected.size());
  EXPECT_NEAR(mot.rows.front()[fl], 0.0, 1.0);
  EXPECT_NEAR(mot.rows.back()[fl], 60.0, 1.0);
  EXPECT_NEAR(mot.rows.front()[el], 10.0, 1.0);
  EXPECT_NEAR(mot.rows.back()[el], 80.0, 1.0);
}

TEST_F(RetargetCli, CsvColumnsAreTheDofsAndTheMarkers) {
  const fs::path trc = write_small_trc();
  ASSERT_EQ(run("retarget " + quote(trc.string()) + " --out out").status, 0);
  const Csv motion = read_csv(dir_ / "out" / "motion.csv");
  std::vector<std::string> expected = {"time", "frame"};
  for (const std::string& d : mapping_dof_names("upper_body_13")) expected.push_back(d);
  expected.push_back("rms_mm");
  EXPECT_EQ(motion.header, expected);
  ASSERT_EQ(motion.rows.size(), static_cast<size_t>(kFrames));
  for (const auto& row : motion.rows) EXPECT_EQ(row.size(), expected.size());
  const std::vector<double> frame = motion.numbers(1);
  for (int f = 0; f < kFrames; ++f) EXPECT_EQ(frame[static_cast<size_t>(f)], f + 1) << "the file's frame numbers";

  const Csv res = read_csv(dir_ / "out" / "residuals.csv");
  std::vector<std::string> markers = {"time", "frame"};
  for (const MarkerPoint& p : builtin_marker_mapping("upper_body_13").points) markers.push_back(p.marker);
  markers.push_back("rms_mm");
  EXPECT_EQ(res.header, markers) << "one column per marker of the mapping";
  ASSERT_EQ(res.rows.size(), static_cast<size_t>(kFrames));
  const int wrist = res.column("RWRB");
  ASSERT_GE(wrist, 0);
  for (int f = 0; f < kFrames; ++f) {
    const auto& row = res.rows[static_cast<size_t>(f)];
    ASSERT_EQ(row.size(), markers.size());
    const bool gap = f >= kGapFirst && f < kGapEnd;
    EXPECT_EQ(row[static_cast<size_t>(wrist)].empty(), gap) << "frame " << f << ": an empty cell where the marker is missing";
    for (size_t c = 2; c < row.size(); ++c) {
      if (static_cast<int>(c) != wrist) {
        EXPECT_FALSE(row[c].empty()) << markers[c] << " frame " << f;
      }
    }
    EXPECT_EQ(row.back(), motion.rows[static_cast<size_t>(f)].back()) << "the same RMS in both files";
    EXPECT_LT(std::stod(row.back()), 2.0) << "markers made from the manikin itself, frame " << f;
  }
}

TEST_F(RetargetCli, JsonNumbersAreTheCsvNumbers) {
  const fs::path trc = write_small_trc();
  ASSERT_EQ(run("retarget " + quote(trc.string()) + " --out out").status, 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "out" / "retarget.json"));
  const Csv motion = read_csv(dir_ / "out" / "motion.csv");
  const Csv res = read_csv(dir_ / "out" / "residuals.csv");

  EXPECT_EQ(j.at("frames").get<int>(), kFrames);
  EXPECT_DOUBLE_EQ(j.at("rate").get<double>(), kRate);
  EXPECT_EQ(j.at("mapping").get<std::string>(), "upper_body_13");
  EXPECT_EQ(j.at("member").at("description").get<std::string>(), "male P50");
  EXPECT_TRUE(contains(j.at("source").get<std::string>(), "small.trc"));
  EXPECT_EQ(j.at("markers").at("unused"), nlohmann::json::array({"BOX1"}));
  EXPECT_TRUE(j.at("markers").at("missing").empty());
  EXPECT_FALSE(j.at("warnings").empty());

  // Per-frame RMS: mean, median, p95 and max of residuals.csv's rms_mm column.
  std::vector<double> rms = res.numbers(res.column("rms_mm"));
  double sum = 0.0;
  for (double v : rms) sum += v;
  std::sort(rms.begin(), rms.end());
  const auto pct = [&](double p) {
    const double pos = p * static_cast<double>(rms.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(lo + 1, rms.size() - 1);
    return rms[lo] + (pos - static_cast<double>(lo)) * (rms[hi] - rms[lo]);
  };
  const nlohmann::json& fr = j.at("frame_rms_mm");
  EXPECT_NEAR(fr.at("mean").get<double>(), sum / static_cast<double>(rms.size()), 1e-4);
  EXPECT_NEAR(fr.at("median").get<double>(), pct(0.5), 1e-4);
  EXPECT_NEAR(fr.at("p95").get<double>(), pct(0.95), 1e-4);
  EXPECT_NEAR(fr.at("max").get<double>(), rms.back(), 1e-4);

  // Per marker: the RMS over the frames where it has a residual.
  const nlohmann::json& per = j.at("marker_rms");
  ASSERT_EQ(per.size(), res.header.size() - 3);
  for (const nlohmann::json& m : per) {
    const std::string name = m.at("marker").get<std::string>();
    const int c = res.column(name);
    ASSERT_GE(c, 0) << name;
    double s2 = 0.0;
    int n = 0;
    for (double v : res.numbers(c))
      if (std::isfinite(v)) s2 += v * v, ++n;
    EXPECT_EQ(m.at("frames").get<int>(), n) << name;
    EXPECT_NEAR(m.at("rms_mm").get<double>(), std::sqrt(s2 / n), 1e-4) << name;
  }
  EXPECT_EQ(per[10].at("marker"), "RWRB");
  EXPECT_EQ(per[10].at("frames").get<int>(), kFrames - (kGapEnd - kGapFirst));

  // Range of motion: min and max of each joint's column in motion.csv.
  const nlohmann::json& rom = j.at("range_of_motion");
  ASSERT_EQ(rom.size(), motion.header.size() - 3);
  for (const nlohmann::json& r : rom) {
    const std::string name = r.at("joint").get<std::string>();
    const int c = motion.column(name);
    ASSERT_GE(c, 0) << name;
    const std::vector<double> v = motion.numbers(c);
    EXPECT_NEAR(r.at("min_deg").get<double>(), *std::min_element(v.begin(), v.end()), 2e-6) << name;
    EXPECT_NEAR(r.at("max_deg").get<double>(), *std::max_element(v.begin(), v.end()), 2e-6) << name;
  }
}

TEST_F(RetargetCli, FitAndOntoAnotherMember) {
  const fs::path trc = write_small_trc();
  const Outcome r = run("retarget " + quote(trc.string()) +
                        " --mapping upper_body_13 --fit --static-frame 5 --onto 'female P5' --joints right_arm,torso,neck --out out");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "fit: male P50 on frame 5: RMS")) << r.out;
  EXPECT_TRUE(contains(r.out, "onto: female P5")) << r.out;
  for (const std::string& f : kOutputs) EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / f)) << f;
  for (const std::string f : {"motion.csv", "motion.mot", "retarget.json", "retarget.svg"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "onto" / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "onto" / "residuals.csv")) << "no markers on the other body";

  // --joints: the right arm, the torso and the neck only.
  const Robot robot = make_manikin(member_from_description("male P50"));
  std::vector<std::string> dofs = {"time", "frame"};
  for (const std::string g : {"torso", "neck", "right_arm"})
    for (int d : manikin_joint_group(robot.model, g)) dofs.push_back(robot.model.dof_names()[static_cast<size_t>(d)]);
  dofs.push_back("rms_mm");
  const Csv motion = read_csv(dir_ / "out" / "motion.csv");
  EXPECT_EQ(motion.header, dofs);

  // The same joint angles on the other member; its summary says where they come from.
  const Csv onto = read_csv(dir_ / "out" / "onto" / "motion.csv");
  EXPECT_EQ(onto.header, motion.header);
  ASSERT_EQ(onto.rows.size(), motion.rows.size());
  for (size_t f = 0; f < onto.rows.size(); ++f) {
    for (size_t c = 0; c + 1 < onto.header.size(); ++c) EXPECT_EQ(onto.rows[f][c], motion.rows[f][c]);
    EXPECT_TRUE(onto.rows[f].back().empty()) << "no residuals on the other body";
  }
  const nlohmann::json fitted = nlohmann::json::parse(slurp(dir_ / "out" / "retarget.json"));
  EXPECT_EQ(fitted.at("member").at("fit").at("static_frame").get<int>(), 5);
  EXPECT_TRUE(fitted.at("member").at("fit").contains("rms_before_mm"));
  const nlohmann::json other = nlohmann::json::parse(slurp(dir_ / "out" / "onto" / "retarget.json"));
  EXPECT_EQ(other.at("member").at("description").get<std::string>(), "female P5");
  EXPECT_EQ(other.at("member").at("carried_over_from").get<std::string>(),
            fitted.at("member").at("description").get<std::string>());
}

TEST_F(RetargetCli, FramesSliceTheRecording) {
  const fs::path trc = write_small_trc();
  ASSERT_EQ(run("retarget " + quote(trc.string()) + " --frames 10:25 --out a").status, 0);
  const Csv a = read_csv(dir_ / "a" / "motion.csv");
  ASSERT_EQ(a.rows.size(), 15u);
  EXPECT_EQ(a.rows.front()[1], "11") << "frame 10 counted from 0 is the file's frame 11";
  EXPECT_EQ(a.rows.back()[1], "25");
  EXPECT_EQ(a.rows.front()[0], "0.000000") << "times from the first retargeted frame";
  // An end past the recording is cut to it, with a note.
  const Outcome r = run("retarget " + quote(trc.string()) + " --frames 50:1000 --out b");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "note: --frames 50:1000")) << r.out;
  EXPECT_EQ(read_csv(dir_ / "b" / "motion.csv").rows.size(), 10u);
}

TEST_F(RetargetCli, MappingFromItsPrintedYaml) {
  const Outcome list = run("mapping");
  ASSERT_EQ(list.status, 0) << list.err;
  for (const std::string& name : builtin_marker_mappings()) EXPECT_TRUE(contains(list.out, name)) << list.out;
  const Outcome yaml = run("mapping upper_body_13");
  ASSERT_EQ(yaml.status, 0) << yaml.err;
  EXPECT_EQ(yaml.out, builtin_marker_mapping_yaml("upper_body_13"));
  std::ofstream(dir_ / "mine.yaml") << yaml.out;
  const fs::path trc = write_small_trc();
  const Outcome r = run("retarget " + quote(trc.string()) + " --mapping mine.yaml --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "(given;")) << r.out;
  EXPECT_TRUE(contains(r.out, "mine.yaml")) << r.out;

  const Outcome bad = run("mapping nope");
  EXPECT_EQ(bad.status, 2);
  EXPECT_TRUE(contains(bad.err, "unknown marker mapping 'nope'")) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

TEST_F(RetargetCli, BadArgumentsExitTwoAndWriteNothing) {
  const fs::path trc = write_small_trc();
  const std::string file = quote(trc.string());
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"retarget missing.trc --out out", "missing.trc"},
      {"retarget " + file + " --mapping nope --out out", "unknown marker mapping 'nope'"},
      {"retarget " + file + " --mapping missing.yaml --out out", "missing.yaml"},
      {"retarget " + file + " --frames abc --out out", "--frames 'abc'"},
      {"retarget " + file + " --frames 30:10 --out out", "--frames '30:10'"},
      {"retarget " + file + " --frames 60: --out out", "the recording has 60 frames"},
      {"retarget " + file + " --frames : --out out", "--frames ':'"},
      {"retarget " + file + " --joints right_armm --out out", "did you mean 'right_arm'"},
      {"retarget " + file + " --member 'martian P50' --out out", "martian"},
      {"retarget " + file + " --onto 'female P200' --out out", "P200"},
      {"retarget " + file + " --static-frame 3 --out out", "--fit"},
      {"retarget " + file + " --fit --static-frame 99 --out out", "--static-frame 99"},
      {"retarget " + file + " --mapping arm26 --out out", "none of the mapping 'arm26'"},
      {"retarget " + file, "--out"},
  };
  std::ofstream(dir_ / "notes.txt") << "not a recording\n";
  std::vector<Case> all = cases;
  all.push_back({"retarget notes.txt --out out", "give a .c3d, .trc or .bvh file"});
  for (const Case& c : all) {
    SCOPED_TRACE(c.args);
    const Outcome r = run(c.args);
    EXPECT_EQ(r.status, 2) << r.out << r.err;
    EXPECT_TRUE(contains(r.err, c.message)) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "nothing is written";
  }
  // A folder of an earlier run stays as it was.
  fs::create_directories(dir_ / "old");
  std::ofstream(dir_ / "old" / "motion.csv") << "earlier\n";
  const Outcome r = run("retarget " + file + " --frames 5:2 --out old");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(slurp(dir_ / "old" / "motion.csv"), "earlier\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "old"), fs::directory_iterator()), 1);
  // --out naming a file.
  const Outcome f = run("retarget " + file + " --out notes.txt");
  EXPECT_EQ(f.status, 2);
  EXPECT_TRUE(contains(f.err, "not a folder")) << f.err;
  EXPECT_EQ(slurp(dir_ / "notes.txt"), "not a recording\n");
}

// Every recording of the shared data, capped at 150 frames each to keep the test short.
TEST_F(RetargetCli, EverySharedRecording) {
  if (!fs::is_directory(kShared)) GTEST_SKIP() << "no shared motion-capture data at " << kShared.string();
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(kShared)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".c3d" || ext == ".trc" || ext == ".bvh")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  const auto start = std::chrono::steady_clock::now();
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    const std::string out = p.stem().string() + "_" + p.extension().string().substr(1);
    const Outcome r = run("retarget " + quote(p.string()) + " --frames 0:150 --out " + quote(out));
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    if (r.status != 0) continue;
    for (const std::string& f : kOutputs) {
      EXPECT_TRUE(fs::is_regular_file(dir_ / out / f)) << f;
      EXPECT_GT(fs::file_size(dir_ / out / f), 0u) << f;
    }
    const Mot mot = read_mot(dir_ / out / "motion.mot");
    const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / out / "retarget.json"));
    EXPECT_EQ(std::stoi(mot.header.at("nRows")), j.at("frames").get<int>());
    EXPECT_EQ(mot.rows.size(), j.at("frames").get<size_t>());
    EXPECT_GT(j.at("frames").get<int>(), 0);
    // A plausible body: the median residual of a recording on a P50 manikin well under 10 cm.
    EXPECT_LT(j.at("frame_rms_mm").at("median").get<double>(), 100.0) << "mapping " << j.at("mapping");
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(s, 20.0) << "the shared recordings took " << s << " s";
}
