// A retargeted motion as files: motion.csv, motion.mot (OpenSim), residuals.csv, retarget.json.
#include "manikin/mocap_output.hpp"

#include "manikin/opensim.hpp"
#include "manikin/result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace manikin {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// printf into a std::string (short fields only).
template <typename... Args>
void append(std::string& out, const char* format, Args... args) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, format, args...);
  if (n > 0) out.append(buf, std::min<size_t>(static_cast<size_t>(n), sizeof buf - 1));
}

// A CSV field: quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

bool revolute(const KinematicModel& model, int dof) {
  return model.joint(model.frame_of_dof(dof)).type == JointType::revolute;
}
// A joint value in the files' unit: degrees for a revolute joint, m for a prismatic one.
double shown_value(const KinematicModel& model, int dof, double v) { return revolute(model, dof) ? v * 180.0 / pi : v; }

std::string dof_name(const std::vector<std::string>& names, int dof) {
  return dof >= 0 && dof < static_cast<int>(names.size()) ? names[static_cast<size_t>(dof)] : "dof" + std::to_string(dof);
}

double posture_value(const MocapMotion& motion, size_t frame, int dof) {
  const VecX& q = motion.postures[frame];
  return dof >= 0 && dof < q.size() ? q[dof] : kNaN;
}

double frame_time(const MocapMotion& motion, size_t f) { return f < motion.times.size() ? motion.times[f] : kNaN; }
int frame_number(const MocapMotion& motion, size_t f) {
  return f < motion.frames.size() ? motion.frames[f] : static_cast<int>(f) + 1;
}
double frame_rms(const MocapMotion& motion, size_t f) { return f < motion.rms.size() ? motion.rms[f] : kNaN; }

// The value at fraction p of the sorted values, interpolating linearly between neighbours.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json mm(double metres) { return number_or_null(metres * 1000.0); }

}  // namespace

MocapStats mocap_stats(const MocapMotion& motion) {
  MocapStats s;
  s.frames = static_cast<int>(motion.postures.size());
  std::vector<double> rms;
  for (double r : motion.rms)
    if (std::isfinite(r)) rms.push_back(r);
  s.solved_frames = static_cast<int>(rms.size());
  if (!rms.empty()) {
    double sum = 0.0;
    for (double r : rms) sum += r;
    s.rms_mean = sum / static_cast<double>(rms.size());
    std::sort(rms.begin(), rms.end());
    s.rms_median = percentile(rms, 0.5);
    s.rms_p95 = percentile(rms, 0.95);
    s.rms_max = rms.back();
  }
  const size_t points = motion.points.size();
  std::vector<double> sum2(points, 0.0);
  s.marker_frames.assign(points, 0);
  for (const std::vector<double>& row : motion.residuals)
    for (size_t i = 0; i < points && i < row.size(); ++i)
      if (std::isfinite(row[i])) {
        sum2[i] += row[i] * row[i];
        s.marker_frames[i] += 1;
      }
  s.marker_rms.assign(points, kNaN);
  for (size_t i = 0; i < points; ++i)
    if (s.marker_frames[i] > 0) s.marker_rms[i] = std::sqrt(sum2[i] / s.marker_frames[i]);
  s.joint_min.assign(motion.dofs.size(), kNaN);
  s.joint_max.assign(motion.dofs.size(), kNaN);
  for (size_t f = 0; f < motion.postures.size(); ++f)
    for (size_t k = 0; k < motion.dofs.size(); ++k) {
      const double v = posture_value(motion, f, motion.dofs[k]);
      if (!std::isfinite(v)) continue;
      if (!(v >= s.joint_min[k])) s.joint_min[k] = v;  // NaN compares false: the first value
      if (!(v <= s.joint_max[k])) s.joint_max[k] = v;
    }
  return s;
}

std::string motion_csv(const MocapMotion& motion, const KinematicModel& model) {
  const std::vector<std::string> names = model.dof_names();
  std::string out = "time,frame";
  for (int d : motion.dofs) out += "," + csv_field(dof_name(names, d));
  out += ",rms_mm\n";
  for (size_t f = 0; f < motion.postures.size(); ++f) {
    append(out, "%.6f", frame_time(motion, f));
    append(out, ",%d", frame_number(motion, f));
    for (int d : motion.dofs) {
      const double v = posture_value(motion, f, d);
      out += ',';
      if (std::isfinite(v)) append(out, "%.6f", shown_value(model, d, v));
    }
    out += ',';
    const double r = frame_rms(motion, f);
    if (std::isfinite(r)) append(out, "%.4f", r * 1000.0);
    out += '\n';
  }
  return out;
}

std::string motion_mot(const MocapMotion& motion, const KinematicModel& model) {
  JointMotion m;
  m.postures = motion.postures;
  for (size_t f = 0; f < motion.postures.size(); ++f) m.times.push_back(frame_time(motion, f));
  return mot_text(m, model, "Retargeted by manikin from " + motion.source + " (mapping " + motion.mapping + ")",
                  motion.dofs);
}

std::string residuals_csv(const MocapMotion& motion) {
  std::string out = "time,frame";
  for (const std::string& p : motion.points) out += "," + csv_field(p);
  out += ",rms_mm\n";
  for (size_t f = 0; f < motion.postures.size(); ++f) {
    append(out, "%.6f", frame_time(motion, f));
    append(out, ",%d", frame_number(motion, f));
    for (size_t i = 0; i < motion.points.size(); ++i) {
      out += ',';
      const double r = f < motion.residuals.size() && i < motion.residuals[f].size() ? motion.residuals[f][i] : kNaN;
      if (std::isfinite(r)) append(out, "%.4f", r * 1000.0);
    }
    out += ',';
    const double r = frame_rms(motion, f);
    if (std::isfinite(r)) append(out, "%.4f", r * 1000.0);
    out += '\n';
  }
  return out;
}

nlohmann::json motion_summary(const MocapMotion& motion, const KinematicModel& model, const MocapSummaryInfo& info) {
  const MocapStats st = mocap_stats(motion);
  const std::vector<std::string> names = model.dof_names();
  nlohmann::json j;
  j["source"] = motion.source;
  j["mapping"] = motion.mapping;
  j["units"] = "time s, joint angles deg (prismatic joints m), residuals mm, measures m";

  nlohmann::json member;
  member["description"] = info.member.description;
  member["sex"] = info.member.sex;
  member["stature"] = info.member.stature;
  if (!info.carried_from.empty()) member["carried_over_from"] = info.carried_from;
  if (info.fit) {
    nlohmann::json fitted = nlohmann::json::array();
    for (const std::string& name : info.fit->fitted) {
      nlohmann::json m = {{"measure", name}};
      for (int k = 0; k < kMeasureCount; ++k)
        if (name == measure_name(static_cast<Measure>(k))) m["value"] = info.member.value(static_cast<Measure>(k));
      fitted.push_back(m);
    }
    member["fit"] = {{"static_frame", info.fit->static_frame},
                     {"rms_before_mm", mm(info.fit->rms_before)},
                     {"rms_after_mm", mm(info.fit->rms_after)},
                     {"fitted", fitted}};
  }
  j["member"] = member;

  j["frames"] = st.frames;
  j["solved_frames"] = st.solved_frames;
  j["rate"] = info.rate;
  if (!motion.frames.empty()) j["frame_range"] = {motion.frames.front(), motion.frames.back()};
  j["duration"] = motion.times.empty() ? 0.0 : motion.times.back() - motion.times.front();

  nlohmann::json joints = nlohmann::json::array();
  for (int d : motion.dofs) joints.push_back(dof_name(names, d));
  j["joints"] = joints;

  if (info.binding) {
    nlohmann::json used = nlohmann::json::array();
    for (size_t i = 0; i < motion.points.size() && i < info.binding->marker_of_point.size(); ++i)
      if (info.binding->marker_of_point[i] >= 0) used.push_back(motion.points[i]);
    j["markers"] = {{"used", used}, {"unused", info.binding->unused}, {"missing", info.binding->missing}};
  }

  nlohmann::json per_marker = nlohmann::json::array();
  for (size_t i = 0; i < motion.points.size(); ++i)
    per_marker.push_back({{"marker", motion.points[i]},
                          {"rms_mm", mm(st.marker_rms[i])},
                          {"frames", st.marker_frames[i]}});
  j["marker_rms"] = per_marker;
  j["frame_rms_mm"] = {{"mean", mm(st.rms_mean)},
                       {"median", mm(st.rms_median)},
                       {"p95", mm(st.rms_p95)},
                       {"max", mm(st.rms_max)}};
  j["bridged_samples"] = motion.bridged_samples;
  j["warnings"] = motion.warnings;

  nlohmann::json rom = nlohmann::json::array();
  for (size_t k = 0; k < motion.dofs.size(); ++k) {
    const int d = motion.dofs[k];
    rom.push_back({{"joint", dof_name(names, d)},
                   {"min_deg", number_or_null(shown_value(model, d, st.joint_min[k]))},
                   {"max_deg", number_or_null(shown_value(model, d, st.joint_max[k]))}});
  }
  j["range_of_motion"] = rom;

  if (std::isfinite(info.elapsed_s)) {
    j["elapsed_s"] = info.elapsed_s;
    j["frames_per_second"] = info.elapsed_s > 0.0 ? number_or_null(st.frames / info.elapsed_s) : nlohmann::json(nullptr);
  }
  return j;
}

std::string motion_summary_json(const MocapMotion& motion, const KinematicModel& model, const MocapSummaryInfo& info) {
  return format_json(motion_summary(motion, model, info));
}

}  // namespace manikin
