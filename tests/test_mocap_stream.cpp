// The live marker stream: the datagram codec (both formats, malformed input), the UDP
// receiver's drop policy on loopback, and the replay of a recording. Every wait is a poll with
// a generous deadline, so a slow machine makes a test slower, not flaky.
#include "manikin/mocap_stream.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <mutex>
#include <thread>
#include <tuple>

#include <sys/wait.h>
#include <unistd.h>

using namespace manikin;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

MarkerFrame sample_frame() {
  MarkerFrame f;
  f.frame = 12;
  f.time = 0.48;
  f.labels = {"R_SHO", "C7", "Subject:R_WRA"};
  f.positions = {Vec3(0.1, -0.25, 1.4), Vec3::Constant(kNaN), Vec3(0.5, 0.125, 0.875)};
  return f;
}

// The message of the InputError a datagram gives, or "(accepted)".
std::string error_of(const std::string& bytes) {
  try {
    (void)decode_marker_datagram(bytes.data(), bytes.size());
  } catch (const InputError& e) {
    return e.message();
  }
  return "(accepted)";
}

// Polls until `done` holds or the deadline passes; true when it held.
bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit = 5000ms) {
  const auto until = Clock::now() + limit;
  while (!done()) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// Frames a receiver delivered, kept under a lock.
struct Collected {
  std::mutex m;
  std::vector<MarkerFrame> frames;
  void add(const MarkerFrame& f) {
    std::lock_guard lock(m);
    frames.push_back(f);
  }
  std::vector<MarkerFrame> get() {
    std::lock_guard lock(m);
    return frames;
  }
};

MarkerTrajectory small_recording(std::size_t frames, double rate) {
  MarkerTrajectory t;
  t.file = "synthetic.trc";
  t.labels = {"RSHO", "RELB", "RWRA"};
  t.rate = rate;
  t.first_frame = 1;
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < t.labels.size(); ++m)
      t.positions.push_back(f == 3 && m == 1 ? Vec3::Constant(kNaN) : Vec3(0.01 * double(f), 0.1 * double(m), 1.0 + 0.001 * double(f)));
  return t;
}

}  // namespace

// ---- the codec -----------------------------------------------------------------------------

TEST(MarkerDatagram, JsonRoundTripKeepsOrderGapsAndNumbers) {
  const MarkerFrame f = sample_frame();
  const std::string bytes = encode_marker_datagram_json(f);
  EXPECT_EQ(bytes.front(), '{');
  const MarkerFrame g = decode_marker_datagram(bytes.data(), bytes.size());
  EXPECT_EQ(g.frame, 12u);
  EXPECT_EQ(g.time, 0.48);
  EXPECT_EQ(g.labels, f.labels);  // the sender's order, not sorted
  ASSERT_EQ(g.positions.size(), 3u);
  EXPECT_EQ(g.positions[0], f.positions[0]);  // shortest round-trip numbers: bit for bit
  EXPECT_TRUE(g.positions[1].array().isNaN().all());
  EXPECT_EQ(g.positions[2], f.positions[2]);
}

TEST(MarkerDatagram, BinaryRoundTripInSinglePrecision) {
  MarkerFrame f = sample_frame();
  f.positions[1] = Vec3(kNaN, 0.2, 0.3);  // one NaN coordinate is a gap: all three NaN
  const std::string bytes = encode_marker_datagram_binary(f);
  ASSERT_EQ(bytes.substr(0, 4), "MKF1");
  EXPECT_EQ(bytes.size(), 18u + (1 + 5 + 12) + (1 + 2 + 12) + (1 + 13 + 12));
  const MarkerFrame g = decode_marker_datagram(bytes.data(), bytes.size());
  EXPECT_EQ(g.frame, 12u);
  EXPECT_EQ(g.time, 0.48);  // f64
  EXPECT_EQ(g.labels, f.labels);
  EXPECT_TRUE(g.positions[1].array().isNaN().all());
  for (int m : {0, 2})
    for (int k = 0; k < 3; ++k) EXPECT_EQ(g.positions[m][k], double(float(f.positions[m][k])));
}

TEST(MarkerDatagram, BinaryLayoutIsLittleEndianAsDocumented) {
  MarkerFrame f;
  f.frame = 0x01020304;
  f.time = 1.5;
  f.labels = {"A"};
  f.positions = {Vec3(1.0, -2.0, 0.5)};
  const std::string b = encode_marker_datagram_binary(f);
  const unsigned char expected[] = {'M', 'K', 'F', '1', 4, 3, 2, 1,
                                    0, 0, 0, 0, 0, 0, 0xf8, 0x3f,  // 1.5 as f64
                                    1, 0, 1, 'A',
                                    0, 0, 0x80, 0x3f, 0, 0, 0, 0xc0, 0, 0, 0, 0x3f};  // 1, -2, 0.5 as f32
  ASSERT_EQ(b.size(), sizeof expected);
  EXPECT_EQ(std::memcmp(b.data(), expected, sizeof expected), 0);
}

TEST(MarkerDatagram, JsonUnitsNullsAndEmptyArrays) {
  const std::string mm = R"({"frame": 7, "time": 0.25, "units": "mm", "markers": {"R_SHO": [100, -250.5, 1400], "C7": null, "T10": []}})";
  const MarkerFrame f = decode_marker_datagram(mm.data(), mm.size());
  EXPECT_EQ(f.frame, 7u);
  ASSERT_EQ(f.labels, (std::vector<std::string>{"R_SHO", "C7", "T10"}));
  EXPECT_NEAR(f.positions[0].x(), 0.1, 1e-15);
  EXPECT_NEAR(f.positions[0].y(), -0.2505, 1e-15);
  EXPECT_NEAR(f.positions[0].z(), 1.4, 1e-15);
  EXPECT_TRUE(f.positions[1].array().isNaN().all());
  EXPECT_TRUE(f.positions[2].array().isNaN().all());
  const std::string cm = R"({"frame": 7, "time": 0, "units": "cm", "markers": {"A": [1, 2, 3]}})";
  EXPECT_NEAR(decode_marker_datagram(cm.data(), cm.size()).positions[0].z(), 0.03, 1e-15);
  // No "units": metres.
  const std::string m = R"({"frame": 7, "time": 0, "markers": {"A": [1, 2, 3]}})";
  EXPECT_EQ(decode_marker_datagram(m.data(), m.size()).positions[0].z(), 3.0);
  // No markers at all is a frame (everything occluded).
  const std::string none = R"({"frame": 7, "time": 0, "markers": {}})";
  EXPECT_TRUE(decode_marker_datagram(none.data(), none.size()).labels.empty());
}

TEST(MarkerDatagram, EveryTruncationOfABinaryDatagramIsAnInputError) {
  const std::string b = encode_marker_datagram_binary(sample_frame());
  for (std::size_t n = 0; n < b.size(); ++n) {
    // A copy of exactly n bytes, so that a read past it is a sanitizer report, not luck.
    const std::vector<char> cut(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW((void)decode_marker_datagram(cut.data(), cut.size()), InputError) << n << " bytes";
  }
  EXPECT_NO_THROW((void)decode_marker_datagram(b.data(), b.size()));
  // The messages say where and what.
  EXPECT_EQ(error_of(b.substr(0, 10)), "datagram: byte 8: expected the time (f64, s) (8 bytes), but the datagram ends after 10 bytes");
  EXPECT_NE(error_of(b + "x").find("1 bytes after the last marker"), std::string::npos) << error_of(b + "x");
}

TEST(MarkerDatagram, MalformedBinaryIsRejectedWithItsByte) {
  const std::string good = encode_marker_datagram_binary(sample_frame());
  std::string bad_magic = good;
  bad_magic[3] = '2';
  EXPECT_NE(error_of(bad_magic).find("byte 0: expected '{' (a JSON frame) or the magic \"MKF1\""), std::string::npos)
      << error_of(bad_magic);
  EXPECT_NE(error_of("").find("byte 0"), std::string::npos);
  EXPECT_NE(error_of("MK").find("byte 0"), std::string::npos);

  auto with = [](std::uint16_t count, const std::string& markers) {
    std::string b = "MKF1";
    b += std::string("\x01\x00\x00\x00", 4);
    b += std::string(8, '\0');
    b += static_cast<char>(count & 0xff);
    b += static_cast<char>(count >> 8);
    return b + markers;
  };
  const std::string xyz(12, '\0');
  EXPECT_EQ(error_of(with(1, std::string(1, '\x01') + "A" + xyz)), "(accepted)");
  // Too many markers, before anything is allocated for them.
  EXPECT_NE(error_of(with(1025, "")).find("1025 markers, more than the 1024"), std::string::npos);
  EXPECT_NE(error_of(with(1000, std::string(1, '\x01') + "A" + xyz)).find("byte 16: 1000 markers need at least"), std::string::npos);
  // Labels: empty, too long, control characters, invalid UTF-8, twice.
  EXPECT_NE(error_of(with(1, std::string(1, '\0') + xyz + "..")).find("byte 18: marker 0's label is empty"), std::string::npos);
  EXPECT_NE(error_of(with(1, std::string(1, char(65)) + std::string(65, 'L') + xyz)).find("more than 64"), std::string::npos);
  EXPECT_NE(error_of(with(1, std::string(1, '\x02') + "A\n" + xyz)).find("control character"), std::string::npos);
  EXPECT_NE(error_of(with(1, std::string(1, '\x02') + "A\xff" + xyz)).find("not valid UTF-8"), std::string::npos);
  EXPECT_EQ(error_of(with(1, std::string(1, '\x04') + "R\xc3\xa9" "A" + xyz)), "(accepted)");  // UTF-8 is fine
  EXPECT_NE(error_of(with(2, std::string(1, '\x01') + "A" + xyz + std::string(1, '\x01') + "A" + xyz)).find("appears twice"),
            std::string::npos);
  // Infinite coordinates and times.
  const std::string inf_f32("\x00\x00\x80\x7f", 4);
  EXPECT_NE(error_of(with(1, std::string(1, '\x01') + "A" + inf_f32 + std::string(8, '\0'))).find("byte 20: marker \"A\": an infinite"),
            std::string::npos);
  std::string inf_time = with(0, "");
  const double inf = std::numeric_limits<double>::infinity();
  std::memcpy(&inf_time[8], &inf, 8);  // the tests run on little-endian machines
  EXPECT_NE(error_of(inf_time).find("byte 8: the time is not a finite number"), std::string::npos);
}

TEST(MarkerDatagram, MalformedJsonIsRejectedWithWhereAndWhat) {
  auto err = [](const std::string& s) { return error_of(s); };
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": [1, 2, 3]})").find("invalid JSON"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": tru, "markers": {}})").find("datagram: byte 24: invalid JSON"), std::string::npos)
      << err(R"({"frame": 1, "time": tru, "markers": {}})");
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {}} trailing)").find("invalid JSON"), std::string::npos);
  EXPECT_NE(err("{\"frame\": 1, \"time\": 0, \"markers\": {\"A\xff\": null}}").find("invalid JSON"), std::string::npos);
  // Missing and wrong keys.
  EXPECT_NE(err(R"({"time": 0, "markers": {}})").find("\"frame\" (the frame number) is missing"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "markers": {}})").find("\"time\" (s) is missing"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0})").find("\"markers\" is missing"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "unit": "mm", "markers": {}})").find("unknown key \"unit\" (did you mean 'units'?)"),
            std::string::npos)
      << err(R"({"frame": 1, "time": 0, "unit": "mm", "markers": {}})");
  EXPECT_NE(err(R"({"frame": 1, "frame": 2, "time": 0, "markers": {}})").find("a key appears twice"), std::string::npos);
  // Wrong types.
  EXPECT_NE(err(R"({"frame": "1", "time": 0, "markers": {}})").find("\"frame\": expected an integer frame number, got a string"),
            std::string::npos);
  EXPECT_NE(err(R"({"frame": -1, "time": 0, "markers": {}})").find(">= 0, got -1"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1.5, "time": 0, "markers": {}})").find("got 1.5"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": "0", "markers": {}})").find("\"time\": expected a number, got a string"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "units": "in", "markers": {}})").find("\"units\": expected \"mm\", \"cm\" or \"m\""),
            std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": [1, 2, 3]})").find("\"markers\": expected an object"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": [1, 2]}})").find("\"markers\": \"A\": expected [x, y, z] or null (a gap), got an array of 2"),
            std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": [1, "2", 3]}})").find("\"A\"[1]: expected a number, got a string"),
            std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": true}})").find("got a boolean"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": [1, 2, [3]]}})").find("nested deeper"), std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": [1, 2, 1e400]}})").find("invalid JSON"), std::string::npos);
  // Labels.
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A": null, "A": [1, 2, 3]}})").find("the marker label \"A\" appears twice"),
            std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"": null}})").find("is empty"), std::string::npos);
  EXPECT_NE(err("{\"frame\": 1, \"time\": 0, \"markers\": {\"" + std::string(65, 'L') + "\": null}}").find("65 bytes, more than 64"),
            std::string::npos);
  EXPECT_NE(err(R"({"frame": 1, "time": 0, "markers": {"A\u0001": null}})").find("control character"), std::string::npos);
  // Not a frame at all; a frame that is not an object.
  EXPECT_NE(err("[1, 2]").find("byte 0: expected '{'"), std::string::npos);
  EXPECT_NE(err(" {\"frame\": 1}").find("byte 0"), std::string::npos);
}

TEST(MarkerDatagram, TooManyMarkersInEitherFormat) {
  std::string json = R"({"frame": 1, "time": 0, "markers": {)";
  for (int i = 0; i < 1025; ++i) json += (i ? ", \"M" : "\"M") + std::to_string(i) + "\": null";
  json += "}}";
  EXPECT_NE(error_of(json).find("more than the 1024 markers"), std::string::npos) << error_of(json);
  MarkerFrame f;
  for (int i = 0; i < 1025; ++i) {
    f.labels.push_back("M" + std::to_string(i));
    f.positions.push_back(Vec3::Zero());
  }
  EXPECT_THROW((void)encode_marker_datagram_binary(f), std::invalid_argument);
  EXPECT_THROW((void)encode_marker_datagram_json(f), std::invalid_argument);
  f.labels.pop_back();
  f.positions.pop_back();
  const std::string b = encode_marker_datagram_binary(f);  // 1024 fit
  EXPECT_EQ(decode_marker_datagram(b.data(), b.size()).labels.size(), 1024u);
}

TEST(MarkerDatagram, EncodersRefuseWhatADatagramCannotCarry) {
  MarkerFrame f = sample_frame();
  f.positions.pop_back();
  EXPECT_THROW((void)encode_marker_datagram_json(f), std::invalid_argument);
  f = sample_frame();
  f.labels[1] = "R_SHO";
  EXPECT_THROW((void)encode_marker_datagram_binary(f), std::invalid_argument);
  f = sample_frame();
  f.frame = std::uint64_t(1) << 32;
  EXPECT_THROW((void)encode_marker_datagram_binary(f), std::invalid_argument);
  EXPECT_NO_THROW((void)encode_marker_datagram_json(f));  // JSON numbers go further
  f.positions[0].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)encode_marker_datagram_json(f), std::invalid_argument);
}

TEST(MarkerDatagram, UdpUrls) {
  const UdpEndpoint a = parse_udp_url("udp://127.0.0.1:9000");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 9000);
  const UdpEndpoint b = parse_udp_url("udp://[::1]:65535");
  EXPECT_EQ(b.host, "::1");
  EXPECT_EQ(b.port, 65535);
  EXPECT_EQ(parse_udp_url("udp://localhost:1").host, "localhost");
  EXPECT_EQ(parse_udp_url("udp://127.0.0.1:0", true).port, 0);  // a receiver's any free port
  EXPECT_THROW((void)parse_udp_url("udp://127.0.0.1:-1", true), InputError);
  for (const char* bad : {"127.0.0.1:9000", "tcp://127.0.0.1:9000", "udp://127.0.0.1", "udp://:9000", "udp://127.0.0.1:0",
                          "udp://127.0.0.1:65536", "udp://127.0.0.1:90x", "udp://127.0.0.1:+90", "udp://::1:9000",
                          "udp://[::1]9000", "udp://a b:9000", "udp://127.0.0.1:9000/path", ""})
    EXPECT_THROW((void)parse_udp_url(bad), InputError) << bad;
  try {
    (void)parse_udp_url("udp://127.0.0.1");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected udp://HOST:PORT"), std::string::npos) << e.what();
  }
}

// ---- the receiver and the sender on loopback -------------------------------------------------

TEST(MarkerReceiver, BadHostOrPortIsAnInputError) {
  EXPECT_THROW(MarkerReceiver("127.0.0.1", -1), InputError);
  EXPECT_THROW(MarkerReceiver("127.0.0.1", 65536), InputError);
  EXPECT_THROW(MarkerReceiver("192.0.2.1", 0), InputError);  // TEST-NET: not this machine's
  MarkerReceiver taken("127.0.0.1", 0);
  try {
    MarkerReceiver again("127.0.0.1", taken.port());
    ADD_FAILURE() << "a bound port was bound twice";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(taken.port())), std::string::npos) << e.what();
  }
  EXPECT_THROW(MarkerSender("127.0.0.1", 0), InputError);
}

TEST(ThreadsMarkerReceiver, GetsTheFramesOfAReplayedRecording) {
  for (DatagramFormat format : {DatagramFormat::json, DatagramFormat::binary}) {
    Collected got;
    MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) { got.add(f); });
    ASSERT_GT(rx.port(), 0);
    const MarkerTrajectory rec = small_recording(20, 200.0);
    MarkerSendOptions o;
    o.format = format;
    const auto t0 = Clock::now();
    EXPECT_EQ(send_marker_file(rec, "127.0.0.1", rx.port(), o), 20u);
    const double took = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_GE(took, 19 / 200.0 - 1e-3);  // the schedule: frame k at k / rate
    EXPECT_LT(took, 2.0);
    ASSERT_TRUE(wait_for([&] { return rx.stats().received == 20; })) << rx.stats().received;
    ASSERT_TRUE(wait_for([&] { return rx.stats().last_frame == 20; }));  // numbered from first_frame = 1
    rx.stop();
    const MarkerReceiverStats s = rx.stats();
    EXPECT_EQ(s.malformed, 0u);
    EXPECT_EQ(s.delivered + s.dropped_late, 20u);  // a busy machine may drain a few
    const std::vector<MarkerFrame> frames = got.get();
    ASSERT_EQ(frames.size(), s.delivered);
    std::uint64_t previous = 0;
    for (const MarkerFrame& f : frames) {
      EXPECT_GT(f.frame, previous);
      previous = f.frame;
      const std::size_t i = f.frame - 1;
      EXPECT_NEAR(f.time, double(i) / 200.0, 1e-12);
      ASSERT_EQ(f.labels, rec.labels);
      for (std::size_t m = 0; m < 3; ++m) {
        if (i == 3 && m == 1) {
          EXPECT_TRUE(f.positions[m].array().isNaN().all());
          continue;
        }
        EXPECT_NEAR((f.positions[m] - rec.at(i, m)).norm(), 0.0, format == DatagramFormat::json ? 0.0 : 1e-6);
      }
      EXPECT_NE(f.received, Clock::time_point{});
    }
    EXPECT_EQ(frames.back().frame, 20u);
  }
}

TEST(ThreadsMarkerReceiver, LoopsKeepNumberingAndCancelStops) {
  Collected got;
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) { got.add(f); });
  MarkerSendOptions o;
  o.loops = 2;
  o.format = DatagramFormat::binary;
  EXPECT_EQ(send_marker_file(small_recording(5, 500.0), "127.0.0.1", rx.port(), o), 10u);
  ASSERT_TRUE(wait_for([&] { return rx.stats().received == 10; }));
  EXPECT_EQ(rx.stats().last_frame, 10u);  // the second pass is not dropped as going back
  EXPECT_EQ(rx.stats().dropped_late + rx.stats().delivered, 10u);

  // Until cancelled: a 1 Hz replay stops within the 50 ms slices, not at the next frame.
  std::atomic<bool> cancel{false};
  o.loops = 0;
  o.rate = 1.0;
  o.cancel = &cancel;
  std::size_t sent = 0;
  const auto t0 = Clock::now();
  std::thread replay([&] { sent = send_marker_file(small_recording(5, 500.0), "127.0.0.1", rx.port(), o); });
  std::this_thread::sleep_for(100ms);
  cancel = true;
  replay.join();
  EXPECT_EQ(sent, 1u);  // frame 0 leaves at once, frame 1 would at 1 s
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 0.9);
}

TEST(ThreadsMarkerReceiver, ReorderedAndRepeatedFramesAreDropped) {
  Collected got;
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) { got.add(f); });
  MarkerSender tx("127.0.0.1", rx.port());
  MarkerFrame f = sample_frame();
  f.frame = 5;
  tx.send(f, DatagramFormat::json);
  ASSERT_TRUE(wait_for([&] { return rx.stats().delivered == 1; }));
  f.frame = 3;
  tx.send(f, DatagramFormat::binary);
  ASSERT_TRUE(wait_for([&] { return rx.stats().received == 2; }));
  f.frame = 5;
  tx.send(f, DatagramFormat::binary);
  ASSERT_TRUE(wait_for([&] { return rx.stats().received == 3; }));
  MarkerReceiverStats s = rx.stats();
  EXPECT_EQ(s.delivered, 1u);
  EXPECT_EQ(s.dropped_late, 2u);
  EXPECT_EQ(s.last_frame, 5u);
  f.frame = 6;
  tx.send(f, DatagramFormat::binary);
  ASSERT_TRUE(wait_for([&] { return rx.stats().delivered == 2; }));
  rx.stop();
  const std::vector<MarkerFrame> frames = got.get();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].frame, 5u);
  EXPECT_EQ(frames[1].frame, 6u);
}

TEST(ThreadsMarkerReceiver, ASenderThatStartsAgainAfterASilenceIsTaken) {
  // A second replay into the same receiver counts from 1 again: after a second of silence
  // that is a new stream, not a reordered frame.
  Collected got;
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) { got.add(f); });
  MarkerSender tx("127.0.0.1", rx.port());
  MarkerFrame f = sample_frame();
  f.frame = 200;
  tx.send(f, DatagramFormat::binary);
  ASSERT_TRUE(wait_for([&] { return rx.stats().delivered == 1; }));
  std::this_thread::sleep_for(1200ms);
  f.frame = 1;
  tx.send(f, DatagramFormat::binary);
  ASSERT_TRUE(wait_for([&] { return rx.stats().delivered == 2; }));
  EXPECT_EQ(rx.stats().last_frame, 1u);
  EXPECT_EQ(rx.stats().dropped_late, 0u);
}

TEST(ThreadsMarkerReceiver, MalformedDatagramsAreCountedNotFatal) {
  Collected got;
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) { got.add(f); });
  MarkerSender tx("127.0.0.1", rx.port());
  tx.send_bytes("MKF1\x01", 5);
  ASSERT_TRUE(wait_for([&] { return rx.stats().malformed == 1; }));
  EXPECT_NE(rx.last_error().find("127.0.0.1:"), std::string::npos) << rx.last_error();
  EXPECT_NE(rx.last_error().find("datagram: byte 4: expected the frame number"), std::string::npos) << rx.last_error();
  tx.send_bytes("", 0);
  ASSERT_TRUE(wait_for([&] { return rx.stats().malformed == 2; }));
  tx.send(sample_frame(), DatagramFormat::binary);
  ASSERT_TRUE(wait_for([&] { return rx.stats().delivered == 1; }));
  const MarkerReceiverStats s = rx.stats();
  EXPECT_EQ(s.received, 3u);
  EXPECT_EQ(s.received, s.delivered + s.dropped_late + s.malformed);
}

TEST(ThreadsMarkerReceiver, ACallbackThatThrowsIsCountedNotFatal) {
  std::atomic<int> calls{0};
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame&) {
    ++calls;
    throw std::runtime_error("consumer broke");
  });
  MarkerSender tx("127.0.0.1", rx.port());
  MarkerFrame f = sample_frame();
  for (std::uint64_t k = 1; k <= 2; ++k) {
    f.frame = k;
    tx.send(f, DatagramFormat::binary);
    ASSERT_TRUE(wait_for([&] { return rx.stats().callback_errors == k; }));
  }
  EXPECT_EQ(calls.load(), 2);
  EXPECT_NE(rx.last_error().find("consumer broke"), std::string::npos);
}

// The point of the drop policy: a consumer slower than the stream sees the newest frame, and
// nothing piles up behind it.
TEST(ThreadsMarkerReceiver, ABurstIsNotQueuedBehindASlowCallback) {
  Collected got;
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) {
    got.add(f);
    std::this_thread::sleep_for(2ms);
  });
  MarkerSender tx("127.0.0.1", rx.port());
  MarkerFrame f = sample_frame();
  // 500 frames over about 25 ms (20 kHz): ten times what the callback can take, yet paced so
  // that the socket buffer never overflows and the kernel delivers every datagram.
  const auto t0 = Clock::now();
  for (std::uint64_t k = 1; k <= 500; ++k) {
    std::this_thread::sleep_until(t0 + std::chrono::microseconds(50 * k));
    f.frame = k;
    tx.send(f, DatagramFormat::binary);
  }
  ASSERT_TRUE(wait_for([&] { return rx.stats().last_frame == 500; })) << rx.stats().last_frame;
  ASSERT_TRUE(wait_for([&] { return rx.stats().received == 500; })) << rx.stats().received;
  const auto stop0 = Clock::now();
  rx.stop();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - stop0).count(), 1.0);
  const MarkerReceiverStats s = rx.stats();
  EXPECT_LT(s.delivered, 250u) << "frames were queued, not dropped";
  RecordProperty("delivered", static_cast<int>(s.delivered));
  EXPECT_EQ(s.received, s.delivered + s.dropped_late + s.malformed);
  EXPECT_EQ(s.malformed, 0u);
  const std::vector<MarkerFrame> frames = got.get();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back().frame, 500u);  // the newest, not whatever was next in line
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].frame, frames[i - 1].frame);
}

TEST(ThreadsMarkerReceiver, StopIsPromptAndIdempotent) {
  // Idle (waiting for a datagram that never comes).
  {
    MarkerReceiver rx("127.0.0.1", 0, [](const MarkerFrame&) {});
    const auto t0 = Clock::now();
    rx.stop();
    rx.stop();
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
  }
  // Never started, and destroyed while a datagram waits.
  {
    MarkerReceiver rx("127.0.0.1", 0);
    MarkerSender("127.0.0.1", rx.port()).send(sample_frame(), DatagramFormat::json);
  }
  // From within the callback: it does not join itself; the destructor does.
  {
    std::atomic<bool> called{false};
    std::unique_ptr<MarkerReceiver> rx;
    rx = std::make_unique<MarkerReceiver>("127.0.0.1", 0);
    rx->start([&](const MarkerFrame&) {
      rx->stop();
      called = true;
    });
    MarkerSender("127.0.0.1", rx->port()).send(sample_frame(), DatagramFormat::binary);
    ASSERT_TRUE(wait_for([&] { return called.load(); }));
    const auto t0 = Clock::now();
    rx.reset();
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
  }
  // Starting twice is a bug.
  MarkerReceiver rx("127.0.0.1", 0, [](const MarkerFrame&) {});
  EXPECT_THROW(rx.start([](const MarkerFrame&) {}), std::logic_error);
}

TEST(MarkerReplay, RefusesRecordingsADatagramCannotCarry) {
  MarkerTrajectory rec = small_recording(3, 100.0);
  MarkerTrajectory none = rec;
  none.positions.clear();
  EXPECT_THROW((void)send_marker_file(none, "127.0.0.1", 9, {}), InputError);
  MarkerTrajectory no_rate = rec;
  no_rate.rate = 0;
  try {
    (void)send_marker_file(no_rate, "127.0.0.1", 9, {});
    ADD_FAILURE() << "sent without a rate";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "synthetic.trc");
    EXPECT_NE(e.message().find("--rate"), std::string::npos);
  }
  MarkerTrajectory twice = rec;
  twice.labels[2] = "RSHO";
  EXPECT_THROW((void)send_marker_file(twice, "127.0.0.1", 9, {}), InputError);
  MarkerTrajectory long_label = rec;
  long_label.labels[0] = std::string(65, 'x');
  EXPECT_THROW((void)send_marker_file(long_label, "127.0.0.1", 9, {}), InputError);
  // 1000 markers of 64-byte labels fit the marker limit but not one JSON datagram.
  MarkerTrajectory big;
  big.file = "big.trc";
  big.rate = 100;
  for (int m = 0; m < 1000; ++m) {
    big.labels.push_back(std::string(60, 'M') + std::to_string(1000 + m));
    big.positions.push_back(Vec3(0.123456789, 0.987654321, 1.23456789));
  }
  try {
    (void)send_marker_file(big, "127.0.0.1", 9, {});
    ADD_FAILURE() << "sent a frame too large for a datagram";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("more than the 65507"), std::string::npos) << e.what();
  }
}

TEST(ThreadsMarkerReceiver, WorksOverIpv6Loopback) {
  std::unique_ptr<MarkerReceiver> rx;
  Collected got;
  try {
    rx = std::make_unique<MarkerReceiver>("::1", 0, [&](const MarkerFrame& f) { got.add(f); });
  } catch (const InputError& e) {
    GTEST_SKIP() << "no IPv6 loopback here: " << e.what();
  }
  EXPECT_EQ(rx->host(), "::1");
  const UdpEndpoint to = parse_udp_url("udp://[::1]:" + std::to_string(rx->port()));
  MarkerSender(to.host, to.port).send(sample_frame(), DatagramFormat::json);
  ASSERT_TRUE(wait_for([&] { return rx->stats().delivered == 1; }));
  EXPECT_EQ(got.get().at(0).labels, sample_frame().labels);
}

// `manikin stream` as a user runs it: a TRC file written here replayed into a receiver.
TEST(ThreadsMarkerReceiver, TheStreamCommandReplaysAFile) {
  const fs::path dir = fs::temp_directory_path() / ("manikin_stream_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path trc = dir / "reach.trc";
  {
    std::ofstream out(trc);
    out << "PathFileType\t4\t(X/Y/Z)\treach.trc\n"
        << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        << "100\t100\t10\t2\tmm\n"
        << "Frame#\tTime\tRSHO\t\t\tRWRA\t\t\n"
        << "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n";
    for (int f = 1; f <= 10; ++f)
      out << f << "\t" << (f - 1) * 0.01 << "\t0\t-200\t1400\t" << (f == 4 ? std::string("\t\t") : std::to_string(300 + f) + "\t-200\t1100") << "\n";
  }
  auto run = [&](const std::string& args) {
    const std::string cmd = std::string("'") + MANIKIN_CLI + "' stream " + args + " >'" + (dir / "out.txt").string() +
                            "' 2>'" + (dir / "err.txt").string() + "'";
    const int raw = std::system(cmd.c_str());
    std::ifstream o(dir / "out.txt"), e(dir / "err.txt");
    std::string out((std::istreambuf_iterator<char>(o)), {}), err((std::istreambuf_iterator<char>(e)), {});
    return std::make_tuple(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out, err);
  };
  Collected got;
  MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) { got.add(f); });
  const std::string url = "udp://127.0.0.1:" + std::to_string(rx.port());
  {
    const auto [status, out, err] = run("'" + trc.string() + "' --to " + url + " --format binary --rate 200 --loop 2");
    EXPECT_EQ(status, 0) << err;
    EXPECT_EQ(out.rfind("manikin stream: 20 frames sent in ", 0), 0u) << out;
  }
  ASSERT_TRUE(wait_for([&] { return rx.stats().received == 20; })) << rx.stats().received;
  EXPECT_EQ(rx.stats().last_frame, 20u);
  const std::vector<MarkerFrame> frames = got.get();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back().labels, (std::vector<std::string>{"RSHO", "RWRA"}));
  EXPECT_NEAR(frames.back().positions[1].x(), 0.310, 1e-6);  // frame 10 of the second pass, mm to m
  for (const MarkerFrame& f : frames) {
    if (f.frame == 4 || f.frame == 14) {
      EXPECT_TRUE(f.positions[1].array().isNaN().all()) << f.frame;
    }
  }
  {
    const auto [status, out, err] = run("'" + trc.string() + "' --to tcp://127.0.0.1:9");
    EXPECT_EQ(status, 2);
    EXPECT_NE(err.find("--to: \"tcp://127.0.0.1:9\" is not a UDP address"), std::string::npos) << err;
  }
  {
    const auto [status, out, err] = run("'" + (dir / "reach.txt").string() + "' --to " + url);
    EXPECT_EQ(status, 2);
    EXPECT_NE(err.find("reach.txt: error: cannot tell the recording's format"), std::string::npos) << err;
  }
  fs::remove_all(dir);
}
