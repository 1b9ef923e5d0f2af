// Prints the motion-capture section of docs/validation.md (markdown) and writes its plots:
//   build/bin/gen_mocap_validation [REPO] > /tmp/mocap-validation.md
// Every number comes from the library (retarget.hpp, plan.hpp); nothing is typed here. The
// shared recordings are read from REPO/../shared/data/mocap; the plots go to
// REPO/docs/validation/.
#include "manikin/advisor.hpp"
#include "manikin/collision.hpp"
#include "manikin/manikin.hpp"
#include "manikin/mocap.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/plan.hpp"
#include "manikin/render.hpp"
#include "manikin/retarget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

using namespace manikin;

namespace {

constexpr double kDeg = 180.0 / pi;

std::string num(double v, const char* fmt = "%.2f") {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1))];
}

// 1. Known joint angles of a member through 13 noisy markers.
void synthetic() {
  const Member member = member_from_description("female P50");
  const Robot robot = make_manikin(member);
  const KinematicModel& km = robot.model;
  const MarkerMapping mapping = builtin_marker_mapping("upper_body_13");
  MarkerIk ik(robot, mapping, member);
  std::vector<VecX> truth;
  for (int f = 0; f < 300; ++f) {
    const double u = 0.5 - 0.5 * std::cos(2 * pi * f / 300.0);
    VecX q = manikin_posture(km, "standing");
    q[km.dof_index("lumbar_flexion")] = 0.26 * u;
    q[km.dof_index("lumbar_rotation")] = 0.17 * u;
    q[km.dof_index("neck_flexion")] = 0.17 * u;
    q[km.dof_index("r_shoulder_flexion")] = 1.22 * u;
    q[km.dof_index("r_shoulder_abduction")] = 0.17 + 0.26 * u;
    q[km.dof_index("r_shoulder_rotation")] = 0.35 * u;
    q[km.dof_index("r_elbow_flexion")] = 0.35 + 1.05 * u;
    q[km.dof_index("r_forearm_pronation")] = 0.7 * u;
    q[km.dof_index("l_shoulder_flexion")] = 0.35 * u;
    q[km.dof_index("l_elbow_flexion")] = 0.35 + 0.5 * u;
    truth.push_back(q);
  }
  MarkerTrajectory t;
  t.file = "synthetic";
  t.rate = 100;
  for (const MarkerPoint& p : mapping.points) t.labels.push_back(p.marker);
  std::mt19937 rng(2026);
  std::normal_distribution<double> n(0.0, 0.001);
  for (const VecX& q : truth)
    for (const Vec3& p : ik.model_points(q)) t.positions.push_back(p + Vec3(n(rng), n(rng), n(rng)));
  const MocapMotion m = retarget(t, mapping, robot, member);
  std::printf("### Known joint angles through 13 markers with 1 mm noise\n\n");
  std::printf("A female P50 manikin reaches forward and up with the right arm while the trunk bends and turns (300 "
              "frames at 100 Hz); the 13 markers of `upper_body_13` are computed on her and given 1 mm of Gaussian "
              "noise per coordinate; `retarget` solves each frame from the last. RMS of the joint-angle error over "
              "the frames:\n\n| joint | RMS error (deg) | max error (deg) | within 0.5 deg |\n|---|---|---|---|\n");
  for (int d : m.dofs) {
    double sum = 0, worst = 0;
    for (std::size_t f = 0; f < truth.size(); ++f) {
      const double e = std::abs(m.postures[f][d] - truth[f][d]) * kDeg;
      sum += e * e;
      worst = std::max(worst, e);
    }
    const double rms = std::sqrt(sum / static_cast<double>(truth.size()));
    std::printf("| %s | %s | %s | %s |\n", km.dof_names()[static_cast<std::size_t>(d)].c_str(), num(rms).c_str(),
                num(worst).c_str(), rms < 0.5 ? "yes" : "no");
  }
  std::printf("\nMedian marker residual %s mm (the noise alone is sqrt(3) x 1 = 1.7 mm).\n\n",
              num(1000 * percentile(m.rms, 0.5), "%.1f").c_str());
}

// 2. The arm26 elbow-flexion trial.
void arm26(const std::string& data, const std::string& out_dir) {
  const MarkerTrajectory rec = read_trc(data + "/trc/arm26_elbow_flex.trc");
  const MarkerMapping mapping = builtin_marker_mapping("arm26");
  const MemberFit fit = fit_member(rec, mapping, member_from_description("male P50"), 0);
  const Robot robot = make_manikin(fit.member);
  const MocapMotion m = retarget(rec, fit.mapping, robot, fit.member);
  const KinematicModel& km = robot.model;
  ChartSeries elbow{"elbow flexion", {}, {}, "", false, false};
  ChartSeries flex{"shoulder flexion", {}, {}, "", false, true};
  ChartSeries abd{"shoulder abduction", {}, {}, "", false, true};
  double flex_range[2] = {1e9, -1e9}, abd_range[2] = {1e9, -1e9};
  for (std::size_t f = 0; f < m.postures.size(); ++f) {
    const double e = m.postures[f][km.dof_index("r_elbow_flexion")] * kDeg;
    const double sf = m.postures[f][km.dof_index("r_shoulder_flexion")] * kDeg;
    const double sa = m.postures[f][km.dof_index("r_shoulder_abduction")] * kDeg;
    elbow.x.push_back(m.times[f]);
    elbow.y.push_back(e);
    flex.x.push_back(m.times[f]);
    flex.y.push_back(sf);
    abd.x.push_back(m.times[f]);
    abd.y.push_back(sa);
    flex_range[0] = std::min(flex_range[0], sf);
    flex_range[1] = std::max(flex_range[1], sf);
    abd_range[0] = std::min(abd_range[0], sa);
    abd_range[1] = std::max(abd_range[1], sa);
  }
  ChartOptions o;
  o.title = "OpenSim arm26 elbow-flexion trial retargeted onto a fitted manikin";
  o.xlabel = "time (s)";
  o.ylabel = "joint angle (deg)";
  std::ofstream(out_dir + "/arm26-elbow.svg") << svg_line_chart({elbow, flex, abd}, o);
  std::printf("### OpenSim's arm26 elbow-flexion trial\n\n");
  std::printf("`arm26_elbow_flex.trc` (3 markers, %zu frames at %g Hz) on a male P50 fitted to its first frame "
              "(measures fitted: %zu; static-frame RMS %s mm before the fit, %s mm after, then the markers placed). "
              "The elbow goes from %s deg to %s deg; the shoulder's flexion stays within [%s, %s] deg and its "
              "abduction within [%s, %s] deg; marker residual RMS per frame: median %s mm, max %s mm. Plot: "
              "[validation/arm26-elbow.svg](validation/arm26-elbow.svg).\n\n",
              rec.frame_count(), rec.rate, fit.fitted.size(), num(1000 * fit.rms_before, "%.1f").c_str(),
              num(1000 * fit.rms_after, "%.1f").c_str(), num(elbow.y.front(), "%.1f").c_str(),
              num(elbow.y.back(), "%.1f").c_str(), num(flex_range[0], "%.1f").c_str(), num(flex_range[1], "%.1f").c_str(),
              num(abd_range[0], "%.1f").c_str(), num(abd_range[1], "%.1f").c_str(),
              num(1000 * percentile(m.rms, 0.5), "%.1f").c_str(), num(1000 * percentile(m.rms, 1.0), "%.1f").c_str());
  std::printf("| time (s) | elbow flexion (deg) | shoulder flexion (deg) | shoulder abduction (deg) |\n|---|---|---|---|\n");
  for (std::size_t f = 0; f < m.postures.size(); f += 20)
    std::printf("| %s | %s | %s | %s |\n", num(m.times[f]).c_str(), num(elbow.y[f], "%.1f").c_str(),
                num(flex.y[f], "%.1f").c_str(), num(abd.y[f], "%.1f").c_str());
  std::printf("\n");
}

// 3 and 4. The Vicon upper-limb recording: residuals on a fitted member, and the planner's
// postures against the recorded ones at the recorded hand positions.
void vicon(const std::string& data, const std::string& out_dir) {
  const MarkerTrajectory rec = read_c3d(data + "/c3d/vicon_upper_limb_box.c3d");
  const MarkerMapping mapping = builtin_marker_mapping("vicon_upper_limb");
  const MemberFit fit = fit_member(rec, mapping, member_from_description("female P50"), 0);
  const Robot robot = make_manikin(fit.member);
  const MocapMotion m = retarget(rec, fit.mapping, robot, fit.member);
  ChartSeries rms{"marker RMS", {}, {}, "", false, false};
  for (std::size_t f = 0; f < m.rms.size(); ++f) {
    rms.x.push_back(m.times[f]);
    rms.y.push_back(1000 * m.rms[f]);
  }
  ChartOptions o;
  o.title = "Vicon upper-limb recording on a fitted manikin: marker residual RMS per frame";
  o.xlabel = "time (s)";
  o.ylabel = "RMS (mm)";
  o.ymin = 0;
  std::ofstream(out_dir + "/vicon-residuals.svg") << svg_line_chart({rms}, o);
  std::printf("### The Vicon upper-limb recording\n\n");
  std::printf("`vicon_upper_limb_box.c3d` (%zu frames at %g Hz; 15 of its 51 markers are tied to the manikin by "
              "`vicon_upper_limb`) on a female member fitted to frame 0 (stature %s m; static-frame RMS %s mm before "
              "the markers are placed). Marker residual RMS per frame: median %s mm, 95th percentile %s mm, max %s mm "
              "(plot: [validation/vicon-residuals.svg](validation/vicon-residuals.svg)). Per marker, RMS over the "
              "trial:\n\n| marker | RMS (mm) |\n|---|---|\n",
              rec.frame_count(), rec.rate, num(fit.member.stature, "%.3f").c_str(), num(1000 * fit.rms_after, "%.1f").c_str(),
              num(1000 * percentile(m.rms, 0.5), "%.1f").c_str(), num(1000 * percentile(m.rms, 0.95), "%.1f").c_str(),
              num(1000 * percentile(m.rms, 1.0), "%.1f").c_str());
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    double sum = 0;
    int n = 0;
    for (const auto& r : m.residuals)
      if (std::isfinite(r[i])) {
        sum += r[i] * r[i];
        ++n;
      }
    std::printf("| %s | %s |\n", m.points[i].c_str(), num(n ? 1000 * std::sqrt(sum / n) : NAN, "%.1f").c_str());
  }
  std::printf("\nThe largest residuals are the acromion's while the arm is raised: the acromion rides on the "
              "scapula, which the manikin (a rigid trunk with the shoulder joint fixed to it) does not have.\n\n");

  // Posture realism: reach targets = the recorded hand at 8 frames spread over the trial.
  const KinematicModel& km = robot.model;
  const CollisionModel world(robot, Scene{});
  const int hand = km.frame_index("r_hand");
  KinematicData kin(km);
  std::vector<int> picks;
  for (int k = 1; k <= 8; ++k) picks.push_back(static_cast<int>(m.postures.size() - 1) * k / 8);
  std::vector<double> sum(static_cast<std::size_t>(km.num_dof()), 0.0);
  int reached = 0;
  std::vector<std::string> lines;
  for (int f : picks) {
    forward_kinematics(km, kin, m.postures[static_cast<std::size_t>(f)]);
    PlanProblem problem;
    problem.world = &world;
    problem.start = m.postures.front();
    problem.goal.target = kin.frames[static_cast<std::size_t>(hand)].p;
    problem.goal.tolerance = 0.01;
    problem.goal.frame = hand;
    problem.comfort = manikin_comfort(km, true);
    SooOptions so;
    so.objective = SooObjective::comfort;
    so.step = 2.0 / kDeg;
    so.active_dofs = m.dofs;
    StepScheduleAdvisor schedule;
    const PlanResult r = plan_soo(problem, so, &schedule);
    reached += r.status == PlanStatus::reached ? 1 : 0;
    const VecX& q = r.path.back();
    for (int d : m.dofs) sum[static_cast<std::size_t>(d)] += std::pow((q[d] - m.postures[static_cast<std::size_t>(f)][d]) * kDeg, 2);
    lines.push_back("| " + num(m.times[static_cast<std::size_t>(f)]) + " | " + to_string(r.status) + " | " +
                    num(100 * r.final_distance, "%.1f") + " |");
  }
  std::printf("### Posture realism: the planner against the recorded person\n\n");
  std::printf("Reach targets: the recorded right hand (the manikin's grip point on the retargeted posture) at %zu "
              "frames spread over the trial. From the recorded first posture, SOO with the comfort objective "
              "(2 deg steps, the step schedule at stalls, the recording's 10 joints) plans to each, tolerance 1 cm; its "
              "final posture is compared with the recorded one at that frame. Reached: %d of %zu.\n\n",
              picks.size(), reached, picks.size());
  std::printf("| target frame time (s) | status | final distance (cm) |\n|---|---|---|\n");
  for (const std::string& l : lines) std::printf("%s\n", l.c_str());
  std::printf("\n| joint | RMS, planner - recorded (deg) |\n|---|---|\n");
  for (int d : m.dofs)
    std::printf("| %s | %s |\n", km.dof_names()[static_cast<std::size_t>(d)].c_str(),
                num(std::sqrt(sum[static_cast<std::size_t>(d)] / static_cast<double>(picks.size())), "%.1f").c_str());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string repo = argc > 1 ? argv[1] : MANIKIN_SOURCE_DIR;
  const std::string data = repo + "/../shared/data/mocap";
  const std::string out_dir = repo + "/docs/validation";
  std::printf("## Motion capture: retargeting\n\nGenerated by `build/bin/gen_mocap_validation` (tools/gen_mocap_validation.cpp).\n\n");
  synthetic();
  arm26(data, out_dir);
  vicon(data, out_dir);
  return 0;
}
