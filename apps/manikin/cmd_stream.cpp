// manikin stream FILE --to udp://HOST:PORT [--rate HZ] [--format json|binary] [--loop N]
//
// Replays a recording (C3D, TRC, or BVH read as joint markers) into the live stream's UDP
// endpoint at its own frame rate, one datagram per frame (docs/mocap-stream.md): a stand-in
// for a lab's capture system, for trying the live path without one. Ctrl-C stops it.
#include "commands.hpp"

#include "manikin/mocap.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/mocap_stream.hpp"
#include "manikin/retarget.hpp"

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

using namespace manikin;

namespace {

struct StreamArgs {
  std::string file, to, format = "json";
  double rate = 0.0;
  int loops = 1;
};

MarkerTrajectory read_recording(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".c3d") return read_c3d(file);
  if (ext == ".trc") return read_trc(file);
  if (ext == ".bvh") {
    // BVH states no unit: the CMU library's, unless the skeleton then is no person's height.
    const BvhMotion motion = read_bvh(file);
    MarkerTrajectory t = bvh_as_markers(motion, bvh_scale(motion, builtin_marker_mapping("cmu_bvh")));
    if (t.file.empty()) t.file = file;
    return t;
  }
  throw InputError(file, 0, 0, "cannot tell the recording's format from its name (expected .c3d, .trc or .bvh)");
}

int run_stream(const StreamArgs& a) {
  // The address first: a typo in it is reported before a large file is read.
  UdpEndpoint to;
  try {
    to = parse_udp_url(a.to);
  } catch (const InputError& e) {
    throw InputError("--to: " + e.message());
  }
  const MarkerTrajectory rec = read_recording(a.file);
  MarkerSendOptions o;
  o.rate = a.rate;
  o.format = a.format == "binary" ? DatagramFormat::binary : DatagramFormat::json;
  o.loops = a.loops;
  const double rate = a.rate > 0 ? a.rate : rec.rate;

  // Ctrl-C (SIGINT) or SIGTERM sets the cancel flag from a thread that waits for the signal,
  // so that the replay ends between two frames and still prints its line.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::atomic<bool> cancel{false}, finished{false};
  o.cancel = &cancel;
  std::thread watcher([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    if (!finished) cancel = true;
  });
  auto end_watcher = [&] {
    finished = true;
    pthread_kill(watcher.native_handle(), SIGTERM);  // blocked here: sigwait takes it
    watcher.join();
  };
  // A note on stderr while it runs; the one line of the result goes to stdout at the end.
  if (rate > 0)
    std::cerr << "manikin stream: " << rec.labels.size() << " markers, " << rec.frame_count() << " frames of " << a.file
              << " to " << a.to << " at " << rate << " Hz (" << to_string(o.format)
              << (a.loops == 0 ? ", looping" : a.loops > 1 ? ", " + std::to_string(a.loops) + " times" : "")
              << "); Ctrl-C stops" << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t sent = 0;
  try {
    sent = send_marker_file(rec, to.host, to.port, o);
  } catch (...) {
    end_watcher();
    throw;
  }
  const bool stopped = cancel.load();
  end_watcher();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream line;
  line.precision(3);
  line << std::fixed << seconds;
  std::cout << "manikin stream: " << sent << " frames sent in " << line.str() << " s" << (stopped ? " (stopped)" : "")
            << std::endl;
  return 0;
}

}  // namespace

Command add_stream_command(CLI::App& app) {
  auto args = std::make_shared<StreamArgs>();
  CLI::App* cmd = app.add_subcommand(
      "stream", "replay a recording (C3D, TRC, BVH) as a live capture system would: one UDP datagram per frame "
                "at the file's frame rate (docs/mocap-stream.md)");
  cmd->add_option("FILE", args->file, "recording: .c3d, .trc or .bvh")->required();
  cmd->add_option("--to", args->to, "where to send: udp://HOST:PORT, e.g. udp://127.0.0.1:9000")->required();
  // CLI11's PositiveNumber would print the largest double as the range's end.
  const CLI::Validator positive_rate(
      [](std::string& text) -> std::string {
        double v = 0.0;
        std::istringstream in(text);
        if (!(in >> v) || !in.eof() || !(v > 0) || !std::isfinite(v))
          return "expected a positive number of frames per second, got '" + text + "'";
        return "";
      },
      "HZ > 0");
  cmd->add_option("--rate", args->rate, "frames per second (default: the file's own rate)")->check(positive_rate);
  cmd->add_option("--format", args->format, "datagram format: json (default) or binary")
      ->check(CLI::IsMember({"json", "binary"}));
  cmd->add_option("--loop", args->loops, "times through the recording (default 1; 0: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  return {cmd, [args] { return run_stream(*args); }};
}
