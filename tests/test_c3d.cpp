// The C3D reader (mocap.hpp): small files written here in all three processor formats, the
// c3d.org Sample02 files (one recording as Intel, DEC and MIPS, float and integer), a Vicon
// Nexus file with analog data, and malformed files, each of which must give an InputError
// naming the file and never a crash.
#include "manikin/mocap.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace manikin;
namespace fs = std::filesystem;

namespace {

const std::string kDataDir = MANIKIN_SOURCE_DIR "/../shared/data/mocap/c3d/";

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("manikin-c3d-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                  "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(d);
  return d;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---- a small C3D writer ---------------------------------------------------------------------

// The bytes of 16-bit integers and floats in a processor's format (84 Intel, 85 DEC, 86 MIPS).
struct Encoder {
  int processor = 84;
  std::string i16(int v) const {
    const auto u = static_cast<uint16_t>(v);
    const char lo = static_cast<char>(u & 0xff), hi = static_cast<char>(u >> 8);
    return processor == 86 ? std::string{hi, lo} : std::string{lo, hi};
  }
  std::string f32(float v) const {
    if (processor == 85) {
      // VAX F-float: the IEEE bits of 4v, as two little-endian words, the high word first.
      if (v == 0.0f) return std::string(4, '\0');
      const uint32_t b = std::bit_cast<uint32_t>(4.0f * v);
      return {static_cast<char>(b >> 16 & 0xff), static_cast<char>(b >> 24), static_cast<char>(b & 0xff), static_cast<char>(b >> 8 & 0xff)};
    }
    const uint32_t b = std::bit_cast<uint32_t>(v);
    std::string s{static_cast<char>(b & 0xff), static_cast<char>(b >> 8 & 0xff), static_cast<char>(b >> 16 & 0xff), static_cast<char>(b >> 24)};
    return processor == 86 ? std::string(s.rbegin(), s.rend()) : s;
  }
};

struct Synthetic {
  int processor = 84;
  bool floats = true;
  float scale = 0.5f;            // for integer data (mm per count)
  int markers = 3, frames = 4, first_frame = 7;
  int analog_channels = 2, analog_samples = 3;
  float rate = 50.0f;
  std::string units = "mm";
  std::string bytes;
  std::map<std::string, size_t> at;  // "GROUP:NAME" -> byte offset of the parameter's data

  // Marker m at frame f, in mm; marker 1 is missing at frame 2.
  static Vec3 expected_mm(int m, int f) { return Vec3(10.0 * m + f + 0.5, -3.0 * f, 1000.0 + m); }
  static bool missing(int m, int f) { return m == 1 && f == 2; }

  void build() {
    const Encoder e{processor};
    struct Param {
      int group;
      std::string name;
      int type;
      std::vector<int> dims;
      std::string data;
    };
    std::vector<Param> ps;
    auto chars = [](std::vector<std::string> v, int len) {
      std::string s;
      for (std::string x : v) s += x.append(static_cast<size_t>(len) - x.size(), ' ').substr(0, static_cast<size_t>(len));
      return s;
    };
    const std::string analog = std::to_string(analog_channels);
    ps.push_back({1, "USED", 2, {}, e.i16(markers)});
    ps.push_back({1, "FRAMES", 2, {}, e.i16(frames)});
    ps.push_back({1, "SCALE", 4, {}, e.f32(floats ? -1.0f : scale)});
    ps.push_back({1, "RATE", 4, {}, e.f32(rate)});
    ps.push_back({1, "DATA_START", 2, {}, e.i16(0)});  // set below
    ps.push_back({1, "UNITS", -1, {static_cast<int>(units.size())}, units});
    // Labels padded with blanks and NULs: read trimmed.
    ps.push_back({1, "LABELS", -1, {4, markers}, chars({"LASI", std::string("RA\0\0", 4), "T1", "M4", "M5"}, 4).substr(0, 4 * static_cast<size_t>(markers))});
    ps.push_back({2, "USED", 2, {}, e.i16(analog_channels)});
    ps.push_back({2, "RATE", 4, {}, e.f32(rate * static_cast<float>(analog_samples))});
    ps.push_back({3, "USED", 2, {}, e.i16(2)});
    ps.push_back({3, "TIMES", 4, {2, 2}, e.f32(0) + e.f32(0.5f) + e.f32(1) + e.f32(2.25f)});
    ps.push_back({3, "LABELS", -1, {12, 2}, chars({"Foot Strike", "Foot Off"}, 12)});
    ps.push_back({3, "CONTEXTS", -1, {5, 2}, chars({"Left", "Right"}, 5)});

    std::string section;
    auto record = [&](int length, int id, const std::string& name, const std::string& body) {
      section += static_cast<char>(length);
      section += static_cast<char>(id);
      section += name + e.i16(static_cast<int>(2 + body.size())) + body;
    };
    const char* groups[] = {"POINT", "ANALOG", "EVENT"};
    for (int g = 0; g < 3; ++g) record(static_cast<int>(std::string(groups[g]).size()), -(g + 1), groups[g], std::string(1, '\0'));
    std::vector<size_t> data_at;
    for (const Param& p : ps) {
      std::string body{static_cast<char>(p.type), static_cast<char>(p.dims.size())};
      for (int d : p.dims) body += static_cast<char>(d);
      data_at.push_back(512 + 4 + section.size() + 2 + p.name.size() + 2 + body.size());
      at[std::string(groups[p.group - 1]) + ":" + p.name] = data_at.back();
      body += p.data + std::string(1, '\0');
      record(-static_cast<int>(p.name.size()), p.group, p.name, body);  // locked: a negative length
    }
    section += std::string(2, '\0');  // an empty record ends the section
    const int blocks = static_cast<int>((4 + section.size() + 511) / 512);
    const int data_start = 2 + blocks;

    bytes.assign(512, '\0');
    bytes[0] = 2;
    bytes[1] = 0x50;
    auto put = [&](size_t where, const std::string& s) { bytes.replace(where, s.size(), s); };
    put(2, e.i16(markers));
    put(4, e.i16(analog_channels * analog_samples));
    put(6, e.i16(first_frame));
    put(8, e.i16(first_frame + frames - 1));
    put(12, e.f32(floats ? -1.0f : scale));
    put(16, e.i16(data_start));
    put(18, e.i16(analog_samples));
    put(20, e.f32(rate));
    bytes += std::string{1, 0x50, static_cast<char>(blocks), static_cast<char>(processor)} + section;
    bytes.resize(static_cast<size_t>(data_start - 1) * 512, '\0');
    put(at["POINT:DATA_START"], e.i16(data_start));

    for (int f = 0; f < frames; ++f) {
      for (int m = 0; m < markers; ++m) {
        const Vec3 p = expected_mm(m, f);
        for (int k = 0; k < 3; ++k)
          bytes += floats ? e.f32(static_cast<float>(p[k])) : e.i16(static_cast<int>(std::lround(p[k] / scale)));
        bytes += floats ? e.f32(missing(m, f) ? -1.0f : 1.5f) : e.i16(missing(m, f) ? -1 : 0x0302);
      }
      // Analog samples that would be implausible markers if read as such.
      for (int a = 0; a < analog_channels * analog_samples; ++a) bytes += floats ? e.f32(-9e9f) : e.i16(-32000);
    }
  }
};

// Fails the test unless parsing `bytes` gives an InputError naming `name`; returns its message.
std::string expect_input_error(const std::string& bytes, const std::string& name) {
  try {
    parse_c3d(bytes, name);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), name);
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    EXPECT_EQ(e.message().rfind("byte ", 0), 0u) << e.message();
    return e.message();
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << ": another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << name << ": parsed without an error";
  return "";
}

// The data offset and type of parameter GROUP:NAME in an Intel file (a test's own walk of the
// parameter records, to patch real files).
size_t intel_parameter(const std::string& b, const std::string& group, const std::string& name) {
  const size_t start = (static_cast<uint8_t>(b[0]) - 1u) * 512u;
  std::map<int, std::string> groups;
  std::vector<std::tuple<int, std::string, size_t>> params;
  size_t at = start + 4;
  while (at + 2 < b.size()) {
    const size_t len = static_cast<size_t>(std::abs(static_cast<int8_t>(b[at])));
    const int id = static_cast<int8_t>(b[at + 1]);
    if (len == 0) break;
    const std::string n = b.substr(at + 2, len);
    const size_t link = at + 2 + len;
    const size_t offset = static_cast<uint8_t>(b[link]) | static_cast<size_t>(static_cast<uint8_t>(b[link + 1])) << 8;
    if (id < 0) groups[-id] = n;
    else params.emplace_back(id, n, link + 4 + static_cast<uint8_t>(b[link + 3]));
    if (offset == 0) break;
    at = link + offset;
  }
  for (auto& [id, n, data] : params)
    if (groups[id] == group && n == name) return data;
  ADD_FAILURE() << "no parameter " << group << ":" << name;
  return 0;
}

float intel_f32(const std::string& b, size_t at) {
  uint32_t bits = 0;
  for (int i = 3; i >= 0; --i) bits = bits << 8 | static_cast<uint8_t>(b[at + static_cast<size_t>(i)]);
  return std::bit_cast<float>(bits);
}

void put_i16(std::string& b, size_t at, int v) {
  b[at] = static_cast<char>(v & 0xff);
  b[at + 1] = static_cast<char>(v >> 8 & 0xff);
}

bool have(const std::string& file) {
  return fs::exists(kDataDir + file);
}

}  // namespace

// ---- files written here ---------------------------------------------------------------------

TEST(C3d, SyntheticInAllProcessorFormats) {
  for (int processor : {84, 85, 86}) {
    for (bool floats : {true, false}) {
      SCOPED_TRACE("processor " + std::to_string(processor) + (floats ? " float" : " int"));
      Synthetic s;
      s.processor = processor;
      s.floats = floats;
      s.build();
      const MarkerTrajectory t = parse_c3d(s.bytes, "synthetic.c3d");
      EXPECT_EQ(t.file, "synthetic.c3d");
      ASSERT_EQ(t.labels, (std::vector<std::string>{"LASI", "RA", "T1"}));
      ASSERT_EQ(t.frame_count(), 4u);
      EXPECT_EQ(t.rate, 50.0);
      EXPECT_EQ(t.first_frame, 7);
      EXPECT_EQ(t.file_units, "mm");
      for (int f = 0; f < 4; ++f)
        for (int m = 0; m < 3; ++m) {
          const Vec3& p = t.at(static_cast<size_t>(f), static_cast<size_t>(m));
          if (Synthetic::missing(m, f)) {
            EXPECT_TRUE(p.array().isNaN().all()) << "frame " << f << " marker " << m;
          } else {
            EXPECT_LT((p - 0.001 * Synthetic::expected_mm(m, f)).norm(), 1e-9) << "frame " << f << " marker " << m;
          }
        }
      ASSERT_EQ(t.events.size(), 2u);
      EXPECT_EQ(t.events[0].label, "Foot Strike");
      EXPECT_EQ(t.events[0].context, "Left");
      EXPECT_DOUBLE_EQ(t.events[0].time, 0.5);
      EXPECT_EQ(t.events[1].label, "Foot Off");
      EXPECT_EQ(t.events[1].context, "Right");
      EXPECT_DOUBLE_EQ(t.events[1].time, 62.25);
    }
  }
}

TEST(C3d, UnitsAreConvertedToMetres) {
  for (const auto& [units, factor] : std::vector<std::pair<std::string, double>>{{"mm", 0.001}, {"cm", 0.01}, {"m", 1.0}}) {
    Synthetic s;
    s.units = units;
    s.build();
    const MarkerTrajectory t = parse_c3d(s.bytes, "units.c3d");
    EXPECT_EQ(t.file_units, units);
    EXPECT_LT((t.at(0, 0) - factor * Synthetic::expected_mm(0, 0)).norm(), 1e-9) << units;
  }
  Synthetic s;
  s.units = "ft";
  s.build();
  const std::string message = expect_input_error(s.bytes, "feet.c3d");
  EXPECT_NE(message.find("'ft'"), std::string::npos) << message;
}

TEST(C3d, MalformedSyntheticFiles) {
  Synthetic s;
  s.build();
  const std::string& good = s.bytes;
  ASSERT_NO_THROW(parse_c3d(good, "good.c3d"));
  expect_input_error("", "empty.c3d");
  // Every cut of the file short of its data's end.
  for (size_t cut = 0; cut < good.size(); ++cut) expect_input_error(good.substr(0, cut), "cut" + std::to_string(cut) + ".c3d");

  std::string b = good;
  b[1] = 0x51;
  expect_input_error(b, "key.c3d");
  b = good;
  b[512 + 3] = 83;
  EXPECT_NE(expect_input_error(b, "processor.c3d").find("processor"), std::string::npos);
  b = good;
  b[0] = 100;  // the parameter section past the end
  expect_input_error(b, "section.c3d");
  b = good;
  put_i16(b, 512 + 4 + 2 + 5, 0x7fff);  // the POINT group's offset to the next record: past the end
  EXPECT_NE(expect_input_error(b, "offset.c3d").find("past the end"), std::string::npos);
  b = good;
  put_i16(b, s.at["POINT:USED"] - 4, 1);  // the next record inside POINT:USED's own data
  expect_input_error(b, "inside.c3d");
  b = good;
  b[s.at["POINT:USED"] - 2] = 3;  // not a data type
  expect_input_error(b, "type.c3d");
  b = good;
  put_i16(b, s.at["POINT:DATA_START"], 30000);
  EXPECT_NE(expect_input_error(b, "data_start.c3d").find("DATA_START"), std::string::npos);
  b = good;
  put_i16(b, s.at["POINT:FRAMES"], 65000);
  put_i16(b, s.at["POINT:USED"], 65000);  // 65000 x 65000 points: 67 GB of data
  expect_input_error(b, "huge.c3d");
  b = good;
  put_i16(b, s.at["POINT:FRAMES"], 65000);  // more frames than the file holds
  EXPECT_NE(expect_input_error(b, "frames.c3d").find("65000 frames"), std::string::npos);
  b = good;
  put_i16(b, s.at["ANALOG:USED"], 65535);
  expect_input_error(b, "analog.c3d");
  b = good;
  b.replace(s.at["POINT:SCALE"], 4, std::string(4, '\0'));
  expect_input_error(b, "scale.c3d");
  b = good;
  b.replace(s.at["ANALOG:RATE"], 4, Encoder{}.f32(123.0f));  // not a multiple of 50 Hz
  expect_input_error(b, "analog_rate.c3d");
  b = good;
  put_i16(b, s.at["EVENT:USED"], 5);  // more events than EVENT:TIMES has
  expect_input_error(b, "events.c3d");
}

TEST(C3d, ReadRefusesWhatIsNotARegularFile) {
  for (const std::string& path : std::vector<std::string>{"/dev/zero", temp_dir().string(), (temp_dir() / "absent.c3d").string()}) {
    try {
      read_c3d(path);
      ADD_FAILURE() << path << " was read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
    }
  }
  const fs::path fifo = temp_dir() / "fifo.c3d";
  fs::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(read_c3d(fifo.string()), InputError);  // refused before opening: no blocking
  fs::remove(fifo);

  Synthetic s;
  s.build();
  const fs::path file = temp_dir() / "file.c3d";
  std::ofstream(file, std::ios::binary) << s.bytes;
  EXPECT_EQ(read_c3d(file.string()).frame_count(), 4u);
  fs::remove_all(temp_dir());
}

// ---- real files -----------------------------------------------------------------------------

TEST(C3d, Sample02InFourFormats) {
  const char* names[] = {"sample02_intel_float.c3d", "sample02_dec_float.c3d", "sample02_mips_float.c3d", "sample02_intel_int.c3d"};
  for (const char* n : names)
    if (!have(n)) GTEST_SKIP() << kDataDir << n << " is absent (../shared/data is not part of the repository)";
  std::vector<MarkerTrajectory> t;
  for (const char* n : names) t.push_back(read_c3d(kDataDir + n));
  for (const MarkerTrajectory& x : t) {
    SCOPED_TRACE(x.file);
    EXPECT_EQ(x.labels.size(), 36u);
    EXPECT_EQ(x.frame_count(), 89u);
    EXPECT_EQ(x.rate, 50.0);
    EXPECT_EQ(x.first_frame, 1);
    EXPECT_EQ(x.file_units, "mm");
    EXPECT_EQ(x.labels, t[0].labels);
    EXPECT_GE(x.marker("RTH1"), 0);
  }
  // The integer file's quantisation step: |POINT:SCALE| file units, here mm.
  const std::string int_bytes = slurp(kDataDir + names[3]);
  const float scale = intel_f32(int_bytes, intel_parameter(int_bytes, "POINT", "SCALE"));
  ASSERT_GT(scale, 0.0f);
  const double step = std::abs(scale) * 0.001;

  double float_diff = 0.0, int_diff = 0.0;
  size_t gaps = 0;
  for (size_t i = 0; i < t[0].positions.size(); ++i) {
    const bool gap = t[0].positions[i].array().isNaN().any();
    gaps += gap;
    for (size_t k = 1; k < t.size(); ++k) {
      ASSERT_EQ(t[k].positions[i].array().isNaN().any(), gap) << t[k].file << " sample " << i;
      if (gap) continue;
      const double d = (t[k].positions[i] - t[0].positions[i]).cwiseAbs().maxCoeff();
      double& worst = k < 3 ? float_diff : int_diff;
      worst = std::max(worst, d);
    }
  }
  std::printf("Sample02: %zu of %zu samples are gaps; float formats differ by at most %.3g m; the integer file by "
              "%.3g m, its step (POINT:SCALE %.6g mm) %.3g m\n",
              gaps, t[0].positions.size(), float_diff, int_diff, static_cast<double>(scale), step);
  EXPECT_GT(gaps, 0u);
  EXPECT_LT(gaps, t[0].positions.size() / 2);
  EXPECT_LE(float_diff, 1e-6);
  // The float files hold the integer file's counts times the scale, a few coordinates one count
  // off: at most one step (and rounding of the product).
  EXPECT_LE(int_diff, step * (1 + 1e-6));
}

TEST(C3d, ViconWithAnalogData) {
  if (!have("vicon_upper_limb_box.c3d")) GTEST_SKIP() << kDataDir << "vicon_upper_limb_box.c3d is absent";
  const MarkerTrajectory t = read_c3d(kDataDir + "vicon_upper_limb_box.c3d");
  EXPECT_EQ(t.labels.size(), 51u);
  ASSERT_EQ(t.frame_count(), 580u);
  EXPECT_EQ(t.rate, 100.0);
  size_t valid = 0;
  for (size_t m = 0; m < t.labels.size(); ++m) {
    const Vec3& p = t.at(t.frame_count() - 1, m);
    if (p.array().isNaN().any()) continue;
    ++valid;
    EXPECT_LT(p.norm(), 3.0) << t.labels[m];
  }
  EXPECT_GT(valid, 40u);
  // Markers on one rigid body (the box) keep their distance over the whole trial; an analog
  // block skipped wrongly would shift every frame after the first.
  const std::pair<const char*, const char*> pairs[] = {{"boite:gauche_ext", "boite:droite_ext"},
                                                       {"boite:avant_gauche", "boite:arriere_droit"},
                                                       {"boite:gauche_int", "boite:arriere_gauche"}};
  for (const auto& [a, b] : pairs) {
    const int i = t.marker(a), j = t.marker(b);
    ASSERT_GE(i, 0) << a;
    ASSERT_GE(j, 0) << b;
    double lo = 1e9, hi = 0;
    size_t n = 0;
    for (size_t f = 0; f < t.frame_count(); ++f) {
      const Vec3 d = t.at(f, static_cast<size_t>(i)) - t.at(f, static_cast<size_t>(j));
      if (d.array().isNaN().any()) continue;
      lo = std::min(lo, d.norm());
      hi = std::max(hi, d.norm());
      ++n;
    }
    std::printf("%s - %s: %.4f to %.4f m over %zu frames\n", a, b, lo, hi, n);
    EXPECT_GT(n, 500u);
    EXPECT_LT(hi - lo, 0.005) << a << " - " << b;  // 1 to 3.3 mm in this trial
  }
}

TEST(C3d, MalformedRealFiles) {
  for (const char* n : {"sample02_intel_float.c3d", "sample02_intel_int.c3d", "vicon_upper_limb_box.c3d"}) {
    if (!have(n)) GTEST_SKIP() << kDataDir << n << " is absent";
    SCOPED_TRACE(n);
    const std::string good = slurp(kDataDir + n);
    ASSERT_NO_THROW(parse_c3d(good, n));
    // Cuts: every 97 bytes of the first 5 kB, then through the data (the last 512 bytes may
    // be padding after it).
    for (size_t cut = 0; cut < 5000; cut += 97) expect_input_error(good.substr(0, cut), "cut.c3d");
    for (size_t cut = 5000; cut + 512 < good.size(); cut += 1 + good.size() / 97) expect_input_error(good.substr(0, cut), "cut.c3d");

    std::string b = good;
    b[(static_cast<uint8_t>(b[0]) - 1u) * 512u + 3] = 1;
    expect_input_error(b, "processor.c3d");
    b = good;
    put_i16(b, intel_parameter(good, "POINT", "DATA_START"), 32000);
    expect_input_error(b, "data_start.c3d");
    b = good;
    put_i16(b, intel_parameter(good, "POINT", "FRAMES"), 0xffff - 1);
    put_i16(b, intel_parameter(good, "POINT", "USED"), 0xffff - 1);
    expect_input_error(b, "huge.c3d");
    b = good;
    put_i16(b, intel_parameter(good, "POINT", "USED") - 4, 1);  // its record ends inside its data
    expect_input_error(b, "offset.c3d");
  }
}
