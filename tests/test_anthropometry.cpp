// Anthropometry: the ANSUR II table against the facts file, member descriptions, segment
// lengths and de Leva inertias, the CSV reader, and boundary manikins.
#include "manikin/anthropometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

using namespace manikin;

namespace {

std::string data_file(const std::string& sex) {
  return std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/anthropometry/ansur2_" + sex + ".csv";
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("manikin_anthro_" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

void expect_rel(double value, double expected, double rel) {
  EXPECT_NEAR(value, expected, rel * expected) << "value " << value << " expected " << expected;
}

}  // namespace

// ergonomics-facts.md section 6: women 1525 / 1626 / 1740 mm, men 1648 / 1755 / 1870 mm.
TEST(Anthropometry, StaturePercentilesMatchTheSurvey) {
  const double p50f = member_from_description("female P50").stature;
  const double p50m = member_from_description("male P50").stature;
  expect_rel(p50f, 1.626, 0.005);
  expect_rel(p50m, 1.755, 0.005);
  expect_rel(member_from_description("female P5").stature, 1.525, 0.01);
  expect_rel(member_from_description("female P95").stature, 1.740, 0.01);
  expect_rel(member_from_description("male P5").stature, 1.648, 0.01);
  expect_rel(member_from_description("male P95").stature, 1.870, 0.01);
  // without a percentile the member is P50
  EXPECT_DOUBLE_EQ(member_from_description("Female").stature, p50f);
  // between tabulated percentiles: monotone
  const double p975 = member_from_description("male P97.5").stature;
  EXPECT_GT(p975, member_from_description("male P95").stature);
  EXPECT_LT(p975, member_from_description("male P99").stature);
}

TEST(Anthropometry, TableAgreesWithFactsFile) {
  expect_rel(ansur_stats("female", Measure::stature).mean, 1.629, 0.001);
  expect_rel(ansur_stats("male", Measure::stature).mean, 1.756, 0.001);
  expect_rel(ansur_stats("female", Measure::acromion_radiale).p50, 0.311, 0.005);
  expect_rel(ansur_stats("male", Measure::hand_length).p95, 0.210, 0.005);
  expect_rel(ansur_stats("female", Measure::weight).p50, 66.8, 0.005);
  expect_rel(ansur_stats("male", Measure::weight).p5, 64.4, 0.005);
  EXPECT_EQ(ansur_sample_size("female"), 1986);
  EXPECT_EQ(ansur_sample_size("male"), 4082);
  EXPECT_THROW(ansur_stats("other", Measure::stature), InputError);
}

TEST(Anthropometry, ArmLengthsOrderedAndSensible) {
  const Member p5 = member_from_description("female P5");
  const Member p50 = member_from_description("female P50");
  const Member p95 = member_from_description("female P95");
  for (Measure m : {Measure::acromion_radiale, Measure::radiale_stylion, Measure::hand_length,
                    Measure::acromial_height, Measure::forearm_hand, Measure::weight}) {
    EXPECT_LT(p5.value(m), p50.value(m)) << measure_name(m);
    EXPECT_LT(p50.value(m), p95.value(m)) << measure_name(m);
  }
  // P5 woman: upper arm about 0.29-0.31 m, forearm 0.22-0.24 m, hand 0.17-0.18 m
  EXPECT_GT(p5.acromion_radiale, 0.28);
  EXPECT_LT(p5.acromion_radiale, 0.31);
  EXPECT_GT(p5.radiale_stylion, 0.21);
  EXPECT_LT(p5.radiale_stylion, 0.24);
  EXPECT_GT(p5.hand_length, 0.165);
  EXPECT_LT(p5.hand_length, 0.182);
  // the regression of a P50 woman gives the survey's medians closely
  expect_rel(p50.acromial_height, 1.332, 0.01);
  const SegmentLengths s = segment_lengths(p5);
  EXPECT_DOUBLE_EQ(s.upper_arm, p5.acromion_radiale);
  EXPECT_DOUBLE_EQ(s.forearm, p5.radiale_stylion);
  EXPECT_GT(s.thigh, 0.3);
  EXPECT_GT(s.shank, 0.3);
  EXPECT_GT(s.trunk, 0.4);
}

TEST(Anthropometry, ExplicitMeasuresAndUnits) {
  const Member m = member_from_description("female stature 1.62 m weight 60 kg");
  EXPECT_DOUBLE_EQ(m.stature, 1.62);
  EXPECT_DOUBLE_EQ(m.weight, 60);
  EXPECT_EQ(m.sex, "female");
  const Member a = member_from_description("male, stature 180 cm, upper_arm 340mm");
  EXPECT_DOUBLE_EQ(a.stature, 1.80);
  EXPECT_DOUBLE_EQ(a.acromion_radiale, 0.34);
  EXPECT_GT(a.weight, 60);  // predicted
}

TEST(Anthropometry, DrillisContiniFallback) {
  Member m;
  m.sex = "male";
  m.stature = 1.8;
  m.weight = 80;
  const SegmentLengths s = segment_lengths(m);
  EXPECT_NEAR(s.upper_arm, 0.186 * 1.8, 1e-12);
  EXPECT_NEAR(s.forearm, 0.146 * 1.8, 1e-12);
  EXPECT_NEAR(s.hand, 0.108 * 1.8, 1e-12);
  EXPECT_NEAR(s.thigh, 0.245 * 1.8, 1e-12);
  EXPECT_NEAR(s.shank, 0.246 * 1.8, 1e-12);
  EXPECT_NEAR(s.shoulder_breadth, 0.259 * 1.8, 1e-12);
}

TEST(Anthropometry, BadDescriptionsThrow) {
  for (const char* bad : {"", "alien P5", "female P0", "female P100", "female Pfoo",
                          "female stature", "female stature tall", "female P5 stature 1.6 m",
                          "female weight 60 m", "female stature 1620", "female elbow 3 cm",
                          "male P5 P10", "female stature 1.6 m stature 1.7 m"}) {
    EXPECT_THROW(member_from_description(bad), InputError) << bad;
  }
  try {
    member_from_description("female banana 3");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("banana"), std::string::npos) << e.what();
  }
}

TEST(Anthropometry, DeLevaInertia) {
  for (const char* d : {"female P50", "male P50"}) {
    const Member m = member_from_description(d);
    const auto segs = segment_inertia(m);
    ASSERT_EQ(segs.size(), 7u);
    double sum = 0;
    for (const auto& s : segs) {
      const bool limb = s.name != "head" && s.name != "trunk";
      sum += (limb ? 2 : 1) * s.mass_fraction;
      EXPECT_GT(s.com, 0) << s.name;
      EXPECT_LT(s.com, s.length) << s.name;
      EXPECT_GT(s.moments().minCoeff(), 0) << s.name;
    }
    // all but the two feet (de Leva: 1.29 % / 1.37 %)
    EXPECT_GT(sum, 0.965) << d;
    EXPECT_LT(sum, 0.980) << d;
  }
  const Member f = member_from_description("female weight 60 kg");
  const auto segs = segment_inertia(f);
  EXPECT_NEAR(segs[2].mass, 0.0255 * 60, 1e-12);  // upper arm 2.55 %
  EXPECT_NEAR(segs[5].mass, 0.1478 * 60, 1e-12);  // thigh 14.78 %
  EXPECT_NEAR(segs[2].com, 0.5754 * segs[2].length, 1e-12);
  const Member m = member_from_description("male weight 80 kg");
  EXPECT_NEAR(segment_inertia(m)[1].mass, 0.4346 * 80, 1e-12);  // trunk 43.46 %
}

TEST(AnsurCsv, ParserHandlesQuotesAndCrlf) {
  const std::string path = write_temp(
      "ok.csv",
      "SubjectId,Stature,weightkg,\"note\",handlength\r\n"
      "1,1620,600,\"quoted, with comma\",180\r\n"
      "2,\"1700\",700,\"say \"\"hi\"\"\r\nacross lines\",\r\n"
      "\r\n"
      "3,1550,550,plain,170");
  const auto ms = load_ansur_csv(path, "female");
  ASSERT_EQ(ms.size(), 3u);
  EXPECT_DOUBLE_EQ(ms[0].stature, 1.620);
  EXPECT_DOUBLE_EQ(ms[0].weight, 60.0);
  EXPECT_DOUBLE_EQ(ms[0].hand_length, 0.180);
  EXPECT_DOUBLE_EQ(ms[1].stature, 1.700);
  EXPECT_EQ(ms[1].hand_length, 0.0);   // empty: not measured
  EXPECT_EQ(ms[1].acromion_radiale, 0.0);  // no column
  EXPECT_DOUBLE_EQ(ms[2].stature, 1.550);
  EXPECT_EQ(ms[2].description, path + ":6");  // the record after a 2-line quoted field
  std::filesystem::remove(path);
}

TEST(AnsurCsv, BadRowsNameTheLine) {
  auto expect_error = [](const std::string& name, const std::string& text, const std::string& where,
                         const std::string& what) {
    const std::string path = write_temp(name, text);
    try {
      load_ansur_csv(path, "male");
      ADD_FAILURE() << "no error for " << name;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(path + ":" + where + ": error: ", 0), 0u) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
    std::filesystem::remove(path);
  };
  expect_error("fields.csv", "stature,weightkg\n1750,800\n1760\n", "3", "1 fields");
  expect_error("number.csv", "stature,weightkg\r\n1750,800\r\n1760,800\r\nabc,800\r\n", "4",
               "'abc' is not");
  expect_error("quote.csv", "stature,weightkg\n1750,\"800\n", "2", "unterminated");
  expect_error("nostature.csv", "height,weightkg\n1750,800\n", "1", "no 'stature' column");
  EXPECT_THROW(load_ansur_csv("/nonexistent/ansur.csv", "male"), InputError);
}

TEST(AnsurCsv, LoadsTheSurvey) {
  for (const std::string sex : {"female", "male"}) {
    const std::string path = data_file(sex);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "ANSUR II data not found at " << path;
    const auto ms = load_ansur_csv(path, sex);
    EXPECT_GT(ms.size(), 1000u);
    EXPECT_EQ(static_cast<int>(ms.size()), ansur_sample_size(sex));
    const double mean = std::accumulate(ms.begin(), ms.end(), 0.0,
                                        [](double a, const Member& m) { return a + m.stature; }) /
                        static_cast<double>(ms.size());
    EXPECT_NEAR(mean, ansur_stats(sex, Measure::stature).mean, 0.001) << sex;
    for (const Member& m : ms) ASSERT_GT(m.radiale_stylion, 0) << m.description;
  }
}

TEST(BoundaryFamily, SpansThePopulation) {
  const std::string path = data_file("female");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "ANSUR II data not found at " << path;
  const auto pop = load_ansur_csv(path, "female");
  const auto fam = boundary_family(pop, 8);
  ASSERT_EQ(fam.size(), 8u);
  double lo = 1e9, hi = 0;
  for (const Member& m : fam) {
    lo = std::min(lo, m.stature);
    hi = std::max(hi, m.stature);
    EXPECT_EQ(m.sex, "female");
    EXPECT_GT(m.acromion_radiale, 0.2);
    EXPECT_GT(m.weight, 30);
    EXPECT_GT(m.tibial_height, 0.3);  // predicted by regression
  }
  const auto& s = ansur_stats("female", Measure::stature);
  // roughly P2.5 .. P97.5 (mean -/+ 1.96 SD); the 95 % ellipse reaches a bit beyond
  EXPECT_LT(lo, s.p5);
  EXPECT_GT(lo, s.mean - 3.0 * s.sd);
  EXPECT_GT(hi, s.p95);
  EXPECT_LT(hi, s.mean + 3.0 * s.sd);
  EXPECT_THROW(boundary_family(pop, 0), InputError);
  EXPECT_THROW(boundary_family(std::vector<Member>(pop.begin(), pop.begin() + 5), 4), InputError);
  EXPECT_EQ(boundary_family(pop, 4).size(), 4u);
}

TEST(BoundaryFamily, WorksOnSyntheticPopulation) {
  // no data file needed: members along the survey's regression plus spread
  std::vector<Member> pop;
  for (int i = 0; i < 200; ++i) {
    const double p = 1 + 98.0 * i / 199.0;
    Member m = member_at_stature("male", stature_at_percentile("male", p));
    m.weight += 10 * std::sin(i * 1.7);
    m.biacromial_breadth += 0.02 * std::cos(i * 2.3);
    m.hand_length += 0.005 * std::sin(i * 0.9);
    pop.push_back(m);
  }
  const auto fam = boundary_family(pop, 6);
  ASSERT_EQ(fam.size(), 6u);
  for (const Member& m : fam) EXPECT_GT(m.stature, 1.4);
}
