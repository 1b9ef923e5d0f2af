// OpenSim exchange: motions as OpenSim's motion files (.mot, "Storage" version 1, coordinates in
// degrees) and markers as .trc, from any planned or retargeted motion; .mot files read back as a
// start posture or a guide. docs/opensim.md gives the formats and the joint-name mapping.
#pragma once

#include "manikin/anthropometry.hpp"
#include "manikin/mocap.hpp"
#include "manikin/retarget.hpp"
#include "manikin/robot.hpp"

#include <optional>
#include <string>
#include <vector>

namespace manikin {

// Which names the coordinates of a written .mot carry: the manikin's own joint names, or the
// coordinates of OpenSim's full-body model of Rajagopal et al. (2016, "Rajagopal2015.osim")
// where a manikin joint has one (opensim_coordinates); joints without one keep their names.
enum class OpenSimNames { manikin, rajagopal };

// A manikin joint and the Rajagopal et al. (2016) coordinate that measures the same motion:
// value_opensim = sign * value_manikin. The sign follows the coordinate's name (adduction is
// minus abduction, extension minus flexion); `by_name_only` marks coordinates whose name gives
// no direction (rotations, lateral bending, pronation), mapped with sign +1: check one frame
// against your model before trusting them.
struct OpenSimCoordinate {
  std::string manikin;
  std::string opensim;
  double sign;
  bool by_name_only;
};
const std::vector<OpenSimCoordinate>& opensim_coordinates();

// A motion: times (s, increasing) and full postures (robot DOF count; rad, m).
struct JointMotion {
  std::vector<double> times;
  std::vector<VecX> postures;
};

// The motion as OpenSim's motion file: the name line, version=1, nRows, nColumns (time
// included), inDegrees=yes, a description line, endheader, the labels (time and `dofs`, every
// DOF when empty), then one row per sample, "%16.8f" with tabs between. Revolute joints in
// degrees, prismatic ones in m.
std::string mot_text(const JointMotion& motion, const KinematicModel& model, const std::string& description,
                     const std::vector<int>& dofs = {}, OpenSimNames names = OpenSimNames::manikin);

// A .mot (or .sto) file's table as written: column labels after time, one row per sample.
struct MotTable {
  std::string file;
  std::string name;                       // the first line
  bool in_degrees = true;                 // inDegrees=yes|no (absent: yes, as SIMM's files)
  std::vector<std::string> columns;       // the labels after "time"
  std::vector<double> times;
  std::vector<std::vector<double>> rows;  // rows[r][c]: columns[c] at times[r]
  std::vector<int> lines;                 // the file's line of each row (1-based)
};
// Located errors (file:line:col): no endheader, a header count that the table contradicts, a
// row with a missing or extra value, a value that is not a finite number, times that go back.
MotTable parse_mot(const std::string& text, const std::string& file);
MotTable read_mot(const std::string& path);  // bounded like every input (kMaxMotBytes)

// How the table's columns meet a model's joints: per column the DOF it sets (-1: none) and the
// factor from the file's unit and naming to the model's (rad or m).
struct MotColumns {
  std::vector<int> dof;
  std::vector<double> factor;
  std::vector<std::string> unmatched;  // columns no joint takes (by name or opensim_coordinates)
};
MotColumns match_mot_columns(const MotTable& table, const KinematicModel& model);

// The posture at time t (linear between rows, clamped to the table's times): `base` with the
// matched columns set. Throws InputError at the row's line when a value lies outside the
// joint's limits (more than 1e-6 past them; values just past are clamped).
VecX mot_posture(const MotTable& table, const MotColumns& columns, const KinematicModel& model, double t,
                 const VecX& base);
// Every `every`-th row as a posture (the last row always), for a guide.
std::vector<VecX> mot_postures(const MotTable& table, const MotColumns& columns, const KinematicModel& model,
                               const VecX& base, int every = 1);

// Markers on the moving body as a TRC text (mm) for OpenSim's inverse kinematics or a viewer:
// for the manikin, the points of a marker mapping (builtin "upper_body_13" unless given) placed
// on `member`'s body; for another robot, the origin of every moving joint's frame and of the end
// effector, named after the frames. TRC states one frame rate: the motion is resampled at
// `rate` (Hz), joint values linear between its samples.
std::string markers_trc(const JointMotion& motion, const Robot& robot, const Member* member = nullptr,
                        const MarkerMapping* mapping = nullptr, double rate = 50.0);

inline constexpr std::uintmax_t kMaxMotBytes = 256u << 20;  // MOT_BYTES: an OpenSim motion file

}  // namespace manikin
