// The live marker stream (mocap_stream.hpp): decoding one datagram of 13 markers (an
// upper-body set like the paper's) and of 51 (a full-body set), in JSON and in binary; and the
// latency of the stream itself: datagrams sent at 100 Hz through loopback UDP into a
// MarkerReceiver, from just before the send to the callback's first line, as p50 / p99 / max
// counters (microseconds), with the frames lost or dropped. Target (issue 11): from a datagram
// to the posture under 20 ms at the 99th percentile at 100 Hz; this is the part before the
// retargeting.
//
//   build/bin/bench_mocap_stream [--benchmark_filter=Decode]
//
// Positions are rounded to 0.1 mm, as a lab system states them, so the JSON numbers have the
// length they would have in practice ("1.2345", not 17 digits).
#include "manikin/mocap_stream.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using manikin::DatagramFormat;
using manikin::MarkerFrame;
using Clock = std::chrono::steady_clock;

MarkerFrame make_frame(int markers, unsigned seed) {
  static const char* upper[] = {"C7", "T10", "CLAV", "STRN", "RSHO", "RELB", "RWRA", "RWRB", "RFIN", "LSHO", "LELB", "LWRA", "LFIN"};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.0, 2.0);
  MarkerFrame f;
  f.frame = 123456;
  f.time = 1234.56;
  for (int m = 0; m < markers; ++m) {
    f.labels.push_back(m < 13 ? std::string(upper[m]) : "Subject:M" + std::to_string(m));
    manikin::Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = std::round(pos(rng) * 1e4) / 1e4;
    f.positions.push_back(p);
  }
  f.positions[1] = manikin::Vec3::Constant(std::nan(""));  // one gap, as there usually is
  return f;
}

void BM_Decode(benchmark::State& state) {
  const int markers = static_cast<int>(state.range(0));
  const auto format = state.range(1) ? DatagramFormat::binary : DatagramFormat::json;
  const std::string bytes = manikin::encode_marker_datagram(make_frame(markers, 7), format);
  for (auto _ : state) {
    MarkerFrame f = manikin::decode_marker_datagram(bytes.data(), bytes.size());
    benchmark::DoNotOptimize(f.positions.data());
  }
  state.SetLabel(std::string(manikin::to_string(format)) + ", " + std::to_string(bytes.size()) + " bytes");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_Decode)->ArgNames({"markers", "binary"})->Args({13, 0})->Args({13, 1})->Args({51, 0})->Args({51, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_Encode(benchmark::State& state) {
  const int markers = static_cast<int>(state.range(0));
  const auto format = state.range(1) ? DatagramFormat::binary : DatagramFormat::json;
  const MarkerFrame frame = make_frame(markers, 7);
  for (auto _ : state) {
    std::string bytes = manikin::encode_marker_datagram(frame, format);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetLabel(manikin::to_string(format));
}
BENCHMARK(BM_Encode)->ArgNames({"markers", "binary"})->Args({13, 0})->Args({13, 1})->Args({51, 0})->Args({51, 1})
    ->Unit(benchmark::kMicrosecond);

// 100 Hz for `frames` frames (3 s): one measured run, the percentiles as counters.
void BM_Latency100Hz(benchmark::State& state) {
  const int markers = static_cast<int>(state.range(0));
  const auto format = state.range(1) ? DatagramFormat::binary : DatagramFormat::json;
  constexpr int frames = 300;
  constexpr auto period = std::chrono::milliseconds(10);
  for (auto _ : state) {
    // Per frame: when it was sent (ns since t0), and the latency the callback saw (ns, -1: none).
    std::vector<std::atomic<std::int64_t>> sent(frames + 1), seen(frames + 1);
    for (auto& s : seen) s = -1;
    const Clock::time_point t0 = Clock::now();
    auto since = [t0](Clock::time_point t) {
      return std::chrono::duration_cast<std::chrono::nanoseconds>(t - t0).count();
    };
    manikin::MarkerReceiver rx("127.0.0.1", 0, [&](const MarkerFrame& f) {
      const std::int64_t now = since(Clock::now());
      if (f.frame >= 1 && f.frame <= frames) seen[f.frame] = now - sent[f.frame].load(std::memory_order_acquire);
    });
    manikin::MarkerSender tx("127.0.0.1", rx.port());
    MarkerFrame f = make_frame(markers, 11);
    for (int k = 1; k <= frames; ++k) {
      std::this_thread::sleep_until(t0 + k * period);
      f.frame = static_cast<std::uint64_t>(k);
      f.time = k * 0.01;
      const std::string bytes = manikin::encode_marker_datagram(f, format);  // the sender's work
      sent[k].store(since(Clock::now()), std::memory_order_release);
      tx.send_bytes(bytes.data(), bytes.size());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the last one arrives
    rx.stop();
    std::vector<double> us;
    for (int k = 1; k <= frames; ++k)
      if (const std::int64_t ns = seen[k].load(); ns >= 0) us.push_back(ns * 1e-3);
    std::sort(us.begin(), us.end());
    auto pct = [&](double p) { return us.empty() ? NAN : us[std::min(us.size() - 1, static_cast<std::size_t>(p * double(us.size())))]; };
    state.counters["p50_us"] = pct(0.50);
    state.counters["p99_us"] = pct(0.99);
    state.counters["max_us"] = us.empty() ? NAN : us.back();
    state.counters["delivered"] = static_cast<double>(us.size());
    state.counters["not_delivered"] = static_cast<double>(frames - static_cast<int>(us.size()));
  }
  state.SetLabel(std::string(manikin::to_string(format)) + ", " + std::to_string(markers) + " markers, 100 Hz, loopback");
}
BENCHMARK(BM_Latency100Hz)->ArgNames({"markers", "binary"})->Args({13, 0})->Args({13, 1})->Args({51, 0})->Args({51, 1})
    ->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
