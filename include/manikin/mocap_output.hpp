// A retargeted motion as files (`manikin retarget`, docs/mocap.md): the joint angles as CSV and
// as an OpenSim motion file (.mot), the marker residuals as CSV, and a summary as JSON. Every
// function returns the text; the caller writes it with write_file_atomic (result.hpp), so a run
// that fails leaves the files of an earlier run intact.
//
// Units: times in s; revolute joints in degrees (prismatic ones, which the manikin has none of,
// in m); residuals in mm. Numbers are printed with enough digits that the JSON's statistics
// are those of the CSV files to the printed precision (angles 1e-6 deg, residuals 1e-4 mm).
#pragma once

#include "manikin/anthropometry.hpp"
#include "manikin/retarget.hpp"

#include <nlohmann/json.hpp>

#include <limits>
#include <string>
#include <vector>

namespace manikin {

// Numbers over a motion, the same for the CLI's summary, the JSON and the picture.
struct MocapStats {
  int frames = 0;          // frames in the motion
  int solved_frames = 0;   // frames with a finite RMS (at least one marker present)
  // Per-frame RMS over the solved frames (m): mean, median, 95th percentile (linear
  // interpolation between order statistics, as numpy's default), largest; NaN when none.
  double rms_mean = std::numeric_limits<double>::quiet_NaN();
  double rms_median = std::numeric_limits<double>::quiet_NaN();
  double rms_p95 = std::numeric_limits<double>::quiet_NaN();
  double rms_max = std::numeric_limits<double>::quiet_NaN();
  // Per mapping point (motion.points): the RMS of its residual over the frames where it was
  // present (m; NaN when never), and in how many frames that was.
  std::vector<double> marker_rms;
  std::vector<int> marker_frames;
  // Per moved joint (motion.dofs): the range of motion over the finite postures (rad or m).
  std::vector<double> joint_min, joint_max;
};
MocapStats mocap_stats(const MocapMotion& motion);

// time, frame (the file's frame number), one column per moved joint (motion.dofs, named by
// model.dof_names(), degrees), rms_mm (empty when no marker was present).
std::string motion_csv(const MocapMotion& motion, const KinematicModel& model);

// The joint angles as OpenSim writes a motion ("Storage", version 1, as its inverse kinematics
// tool does): the name line, version=1, nRows=, nColumns= (time included), inDegrees=yes, a
// description, endheader; then the tab-separated column labels (time and the moved joints) and
// one row per frame, each number as "%16.8f" with tabs between.
std::string motion_mot(const MocapMotion& motion, const KinematicModel& model);

// time, frame, one column per mapping point (its residual in mm; an empty cell where the
// marker was missing), rms_mm.
std::string residuals_csv(const MocapMotion& motion);

// What the summary says beyond the motion itself.
struct MocapSummaryInfo {
  Member member;                    // the member the motion is on
  const MemberFit* fit = nullptr;   // the fit that made that member, if any
  const MarkerBinding* binding = nullptr;  // how the recording's markers were matched, if known
  double rate = 0.0;                // the recording's frames per second
  std::string carried_from;         // a motion carried over: the member it was recorded on
  double elapsed_s = std::numeric_limits<double>::quiet_NaN();  // time the retargeting took
};

// The summary: source, mapping, member (description, sex, stature, the fitted measures and the
// fit's RMS before and after), frames, rate, markers (used, unused, missing), per-marker RMS,
// per-frame RMS statistics (mean, median, p95, max, in mm), warnings, per-joint range of
// motion (min and max in degrees), timing. As nlohmann::json, and as text (format_json).
nlohmann::json motion_summary(const MocapMotion& motion, const KinematicModel& model, const MocapSummaryInfo& info);
std::string motion_summary_json(const MocapMotion& motion, const KinematicModel& model, const MocapSummaryInfo& info);

}  // namespace manikin
