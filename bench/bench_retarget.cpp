// Retargeting throughput (issue 11's target: 1000 frames per second or more for 13 markers on
// the 28-DOF manikin on one core; OpenSim's inverse kinematics is reported at about 17-21
// frames per second on a 478-frame trial, the figure the issue gives, which this program
// cannot run: OpenSim is not packaged here). One thread; each trial retargeted 5 times, the
// median reported.
//   build/bin/bench_retarget
#include "manikin/manikin.hpp"
#include "manikin/mocap.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/mocap_stream.hpp"
#include "manikin/retarget.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>
#include <random>
#include <string>
#include <vector>

using namespace manikin;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kOpenSimFps = 19.0;  // the middle of the 17-21 frames per second quoted

struct Row {
  std::string trial;
  std::size_t frames = 0, markers = 0;
  int dofs = 0;
  double fps = 0, rms_mm = 0, iterations = 0;
};

Row run(const std::string& name, const MarkerTrajectory& rec, const MarkerMapping& mapping, const Member& member) {
  const Robot robot = make_manikin(member);
  std::vector<double> seconds;
  MocapMotion m;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = Clock::now();
    m = retarget(rec, mapping, robot, member);
    seconds.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(seconds.begin(), seconds.end());
  Row r;
  r.trial = name;
  r.frames = m.postures.size();
  r.markers = static_cast<std::size_t>(bind_markers(rec, mapping).bound());
  r.dofs = static_cast<int>(m.dofs.size());
  r.fps = static_cast<double>(r.frames) / seconds[2];
  std::vector<double> rms;
  for (double v : m.rms)
    if (std::isfinite(v)) rms.push_back(v);
  std::sort(rms.begin(), rms.end());
  r.rms_mm = rms.empty() ? NAN : 1000.0 * rms[rms.size() / 2];
  double it = 0;
  for (int i : m.iterations) it += i;
  r.iterations = it / std::max<std::size_t>(1, m.iterations.size());
  return r;
}

}  // namespace

int main() {
  std::vector<Row> rows;
  {
    // 13 markers on the whole manikin from known postures (a reach and back, 2000 frames at
    // 100 Hz), 1 mm noise.
    const Member member = member_from_description("male P50");
    const Robot robot = make_manikin(member);
    const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
    MarkerIk ik(robot, mapping, member);
    MarkerTrajectory t;
    t.file = "synthetic";
    t.rate = 100;
    for (const MarkerPoint& p : mapping.points) t.labels.push_back(p.marker);
    std::mt19937 rng(1);
    std::normal_distribution<double> n(0.0, 0.001);
    const KinematicModel& km = robot.model;
    for (int f = 0; f < 2000; ++f) {
      const double u = 0.5 - 0.5 * std::cos(2 * pi * f / 400.0);
      VecX q = manikin_posture(km, "standing");
      q[km.dof_index("lumbar_flexion")] = 0.3 * u;
      q[km.dof_index("r_shoulder_flexion")] = 1.3 * u;
      q[km.dof_index("r_shoulder_abduction")] = 0.2 + 0.2 * u;
      q[km.dof_index("r_elbow_flexion")] = 0.35 + 1.0 * u;
      q[km.dof_index("r_forearm_pronation")] = 0.6 * u;
      q[km.dof_index("l_shoulder_flexion")] = 0.4 * u;
      for (const Vec3& p : ik.model_points(q)) t.positions.push_back(p + Vec3(n(rng), n(rng), n(rng)));
    }
    rows.push_back(run("synthetic, upper_body_13 (root fixed)", t, mapping, member));
  }
  const std::string data = std::string(MANIKIN_SOURCE_DIR) + "/../shared/data/mocap";
  if (std::filesystem::exists(data)) {
    const MarkerTrajectory vicon = read_c3d(data + "/c3d/vicon_upper_limb_box.c3d");
    const MarkerMapping vm = builtin_marker_mapping("vicon_upper_limb");
    const MemberFit vf = fit_member(vicon, vm, member_from_description("female P50"), 0);
    rows.push_back(run("vicon_upper_limb_box.c3d (root free, fitted)", vicon, vf.mapping, vf.member));
    const MarkerTrajectory arm = read_trc(data + "/trc/arm26_elbow_flex.trc");
    const MarkerMapping am = builtin_marker_mapping("arm26");
    const MemberFit af = fit_member(arm, am, member_from_description("male P50"), 0);
    rows.push_back(run("arm26_elbow_flex.trc (translation, fitted)", arm, af.mapping, af.member));
    const MarkerMapping cm = builtin_marker_mapping("cmu_bvh");
    const MarkerTrajectory cmu = bvh_as_markers(read_bvh(data + "/bvh/cmu_131_01.bvh"), cm.scale);
    const MemberFit cf = fit_member(cmu, cm, member_from_description("male P50"), 0, {}, false);
    rows.push_back(run("cmu_131_01.bvh (root free, whole body, fitted)", cmu, cm, cf.member));
    const MemberFit cp = fit_member(cmu, cm, member_from_description("male P50"), 0);
    rows.push_back(run("cmu_131_01.bvh (root free, whole body, fitted, joints placed)", cmu, cp.mapping, cp.member));
  } else {
    std::printf("(../shared/data/mocap is absent: the shared recordings are skipped)\n");
  }
  // Live: the maintenance demonstration (13 markers) sent at 100 Hz over loopback UDP to a
  // MarkerReceiver whose callback retargets each frame, as the studio's does: the time from the
  // datagram read from the socket to the posture solved.
  {
    const std::string demo = std::string(MANIKIN_SOURCE_DIR) + "/examples/maintenance/housing-demo.trc";
    const MarkerTrajectory rec = read_trc(demo);
    const Member member = member_from_description("male P50");
    const Robot robot = make_manikin(member);
    const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
    MarkerIk ik(robot, mapping, member);
    std::mutex mu;
    std::vector<double> latency;
    MarkerReceiver receiver("127.0.0.1", 0, [&](const MarkerFrame& f) {
      std::vector<Vec3> measured(mapping.points.size(), Vec3::Constant(NAN));
      for (std::size_t i = 0; i < mapping.points.size(); ++i)
        for (std::size_t k = 0; k < f.labels.size(); ++k)
          if (f.labels[k] == mapping.points[i].marker) measured[i] = f.positions[k];
      ik.solve(measured);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - f.received).count();
      std::lock_guard<std::mutex> lk(mu);
      latency.push_back(ms);
    });
    MarkerSendOptions so;
    so.rate = 100;
    so.loops = 4;
    const std::size_t sent = send_marker_file(rec, "127.0.0.1", receiver.port(), so);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    receiver.stop();
    std::sort(latency.begin(), latency.end());
    const auto pct = [&](double p) { return latency.empty() ? NAN : latency[static_cast<std::size_t>(p * (latency.size() - 1))]; };
    std::printf("live: %zu frames sent at 100 Hz, %zu retargeted, %llu dropped as late; datagram read to posture: p50 %.3f ms, "
                "p99 %.3f ms, max %.3f ms (target: p99 under 20 ms)\n\n",
                sent, latency.size(), static_cast<unsigned long long>(receiver.stats().dropped_late), pct(0.5), pct(0.99), pct(1.0));
  }
  std::printf("| trial | frames | markers | joints | frames/s | x OpenSim (19 fps) | median RMS (mm) | iterations/frame |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %s | %zu | %zu | %d | %.0f | %.0f | %.1f | %.1f |\n", r.trial.c_str(), r.frames, r.markers, r.dofs, r.fps,
                r.fps / kOpenSimFps, r.rms_mm, r.iterations);
  return 0;
}
