// Motion capture files: marker trajectories from C3D (Vicon, Qualisys, ...) and TRC (OpenSim
// pipelines), joint motions from BVH (inertial suits, the CMU library). Written by hand: no
// maintained C++ library for these formats is packaged in Debian 12 (ezc3d is not), and the
// formats are small. Every reader takes the whole file into memory first (with a size limit),
// never reads outside it, and reports a malformed or truncated file with an InputError naming
// the file and the byte offset (C3D) or line (TRC, BVH) and what was expected.
//
// Units: marker positions in metres (converted from the file's unit), times in seconds. A
// missing marker sample (a C3D residual < 0, an empty TRC cell) is NaN: a gap, not a zero.
#pragma once

#include "manikin/core.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace manikin {

// Files larger than this are refused before they are read (bytes).
inline constexpr std::size_t kMaxMocapFileBytes = std::size_t(1) << 30;

struct MocapEvent {
  std::string label;    // "Foot Strike", ...
  std::string context;  // "Left", "Right", "General", ...
  double time = 0.0;    // s
};

// Markers over time, as a C3D or TRC file holds them.
struct MarkerTrajectory {
  std::string file;
  std::vector<std::string> labels;   // one per marker, as the file names them (trimmed)
  double rate = 0.0;                 // frames per second
  int first_frame = 1;               // the file's number of the first frame
  std::string file_units;            // the unit the file stated ("mm", "m", ...)
  // positions[f * labels.size() + m]: marker m at frame f, m; NaN where the sample is missing.
  std::vector<Vec3> positions;
  std::vector<MocapEvent> events;    // C3D EVENT group, if present
  std::vector<std::string> warnings; // what the reader accepted but a user should know

  std::size_t frame_count() const { return labels.empty() ? 0 : positions.size() / labels.size(); }
  const Vec3& at(std::size_t frame, std::size_t marker) const { return positions[frame * labels.size() + marker]; }
  double time(std::size_t frame) const { return rate > 0 ? static_cast<double>(frame) / rate : 0.0; }
  // The index of a marker by its label, or -1.
  int marker(const std::string& label) const;
};

// Reads a C3D file: the header, the parameter section (POINT:LABELS, USED, FRAMES, RATE,
// SCALE, UNITS, DATA_START; EVENT group), the 3D points as integers times the scale factor or
// as floats, in Intel, DEC or MIPS processor format, with analog samples skipped.
MarkerTrajectory read_c3d(const std::string& path);
MarkerTrajectory parse_c3d(const std::string& bytes, const std::string& file_name);

// Reads a TRC file (OpenSim's marker format): the header rows (DataRate, CameraRate,
// NumFrames, NumMarkers, Units, OrigDataStartFrame), the marker names, then Frame#, Time and
// X Y Z per marker; an empty or missing cell is a gap.
MarkerTrajectory read_trc(const std::string& path);
MarkerTrajectory parse_trc(const std::string& text, const std::string& file_name);
// A trajectory as TRC text (tab-separated, in `units`: mm, cm or m; gaps as empty cells), as
// OpenSim writes it; read_trc reads it back.
std::string trc_text(const MarkerTrajectory& trajectory, const std::string& units = "mm");

// A BVH skeleton and its motion, as the file states them (offsets in the file's unit, angles
// in degrees).
struct BvhJoint {
  enum class Channel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };
  std::string name;
  int parent = -1;                   // index in BvhMotion::joints; -1 for the root
  Vec3 offset = Vec3::Zero();
  std::vector<Channel> channels;     // in the file's order (the rotation order is theirs)
  int first_channel = 0;             // where its channels start in a frame's values
  bool end_site = false;             // an End Site: no channels, an offset only
};
struct BvhMotion {
  std::string file;
  std::vector<BvhJoint> joints;      // parents before children
  double frame_time = 0.0;           // s
  int channel_count = 0;
  std::vector<double> values;        // values[f * channel_count + c]
  std::size_t frame_count() const { return channel_count ? values.size() / static_cast<std::size_t>(channel_count) : 0; }
  int joint(const std::string& name) const;  // index or -1
};
BvhMotion read_bvh(const std::string& path);
BvhMotion parse_bvh(const std::string& text, const std::string& file_name);

// The world positions of every joint (and end site) of a BVH motion at frame f, in the file's
// unit: each joint's rotation channels applied in their order (intrinsic, as BVH means them).
std::vector<Vec3> bvh_joint_positions(const BvhMotion& motion, std::size_t frame);

}  // namespace manikin
