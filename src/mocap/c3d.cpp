// C3D motion-capture files (mocap.hpp): the header block, the parameter section and the 3D
// points; analog samples are skipped.
//
// The layout (c3d.org, "The C3D File Format User Guide"), in 512-byte blocks:
//   header block: byte 0 the first parameter block (1-based), byte 1 0x50, then 16-bit words:
//     bytes 2 points, 4 analog values per frame, 6 first frame, 8 last frame, 12 scale
//     (float), 16 DATA_START block, 20 frame rate (float).
//   parameter section: 4 bytes, the 4th the processor type (84 Intel, 85 DEC, 86 MIPS), which
//     fixes the byte order and float format of the whole file, header included. Then records:
//       int8 name length (negative: locked), int8 id (< 0 a group, > 0 a parameter of group
//       -id), the name, uint16 offset from this field to the next record (0: the last);
//       a parameter then has int8 type (-1 char, 1 byte, 2 int16, 4 float), int8 dimension
//       count, a uint8 per dimension, the data (first dimension fastest), a description.
//   data from block POINT:DATA_START: per frame, per point X Y Z and a 4th word (residual and
//     camera mask), int16 times POINT:SCALE when SCALE > 0, floats when SCALE < 0; then the
//     frame's analog samples in the same number format.
// Every read is checked against the file's size first; counts are checked against the bytes
// the file holds before anything is allocated.
#include "manikin/mocap.hpp"

#include "mocap_internal.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>

namespace manikin {
namespace {

constexpr size_t kBlock = 512;

enum class Processor { intel = 84, dec = 85, mips = 86 };

// A parameter as the file holds it: its type, dimensions and where its data are.
struct Parameter {
  std::string key;            // "GROUP:NAME", upper case
  int type = 0;               // -1 char, 1 byte, 2 int16, 4 float
  std::vector<size_t> dims;   // none: a single value
  size_t data = 0;            // byte offset of the data
  size_t count() const {
    size_t n = 1;
    for (size_t d : dims) n *= d;  // at most 7 dimensions of 255: no overflow
    return n;
  }
};

struct File {
  const std::string& bytes;
  const std::string& name;
  Processor processor = Processor::intel;
  std::map<std::string, Parameter> parameters;

  [[noreturn]] void fail(size_t at, const std::string& what) const {
    throw InputError(name, 0, 0, "byte " + std::to_string(at) + ": " + what);
  }
  // Fails unless the n bytes from `at` are in the file.
  void need(size_t at, size_t n, const std::string& what) const {
    if (at > bytes.size() || n > bytes.size() - at)
      fail(at, "expected " + what + " (" + std::to_string(n) + " bytes), found the end of the file (" +
                   std::to_string(bytes.size()) + " bytes)");
  }

  // Unchecked readers: every caller has called need() for the bytes first.
  uint8_t u8(size_t at) const { return static_cast<uint8_t>(bytes[at]); }
  uint16_t u16(size_t at) const {
    return processor == Processor::mips ? static_cast<uint16_t>(u8(at) << 8 | u8(at + 1))
                                        : static_cast<uint16_t>(u8(at + 1) << 8 | u8(at));
  }
  int16_t i16(size_t at) const { return static_cast<int16_t>(u16(at)); }
  float f32(size_t at) const {
    if (processor == Processor::dec) {
      // VAX F-float: two little-endian 16-bit words, the high one first; sign, 8-bit exponent
      // with bias 128 and a mantissa 0.1f (IEEE's 1.f with bias 127): the IEEE value / 4.
      const uint32_t bits = uint32_t(u8(at + 1)) << 24 | uint32_t(u8(at)) << 16 | uint32_t(u8(at + 3)) << 8 | u8(at + 2);
      const int exponent = static_cast<int>(bits >> 23 & 0xff);
      if (exponent == 0) return 0.0f;  // zero (with the sign set a VAX "reserved operand": zero too)
      const double v = std::ldexp(0.5 + (bits & 0x7fffff) / double(1 << 24), exponent - 128);
      return static_cast<float>(bits >> 31 ? -v : v);  // |v| < 2^127: always a finite float
    }
    const uint32_t bits = processor == Processor::mips
                              ? uint32_t(u8(at)) << 24 | uint32_t(u8(at + 1)) << 16 | uint32_t(u8(at + 2)) << 8 | u8(at + 3)
                              : uint32_t(u8(at + 3)) << 24 | uint32_t(u8(at + 2)) << 16 | uint32_t(u8(at + 1)) << 8 | u8(at);
    return std::bit_cast<float>(bits);
  }

  const Parameter* find(const std::string& key) const {
    const auto it = parameters.find(key);
    return it == parameters.end() ? nullptr : &it->second;
  }
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim_label(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0' || s.back() == '\t')) s.pop_back();
  size_t a = 0;
  while (a < s.size() && (s[a] == ' ' || s[a] == '\t')) ++a;
  return s.substr(a);
}

// The parameter section from byte `start` (its 4-byte header already read): every group and
// parameter record, the parameters keyed by their group's name (groups may come after their
// parameters, so names are put together at the end). The section spans the number of blocks
// its header's 3rd byte states: a record whose offset points beyond that (but inside the file)
// is the last one. c3d.org's own Sample02 MIPS file needs this: the offset of its last record
// is stored byte-swapped (16129 for 319).
void read_parameters(File& f, size_t start) {
  const size_t blocks = f.u8(start + 2);
  const size_t end = blocks > 0 ? start + blocks * kBlock : f.bytes.size();
  std::map<int, std::string> groups;
  std::vector<std::pair<int, Parameter>> found;
  size_t at = start + 4;
  for (;;) {
    f.need(at, 2, "a parameter record (name length and id)");
    const size_t length = static_cast<size_t>(std::abs(static_cast<int8_t>(f.u8(at))));
    const int id = static_cast<int8_t>(f.u8(at + 1));
    if (length == 0) break;  // some writers end the section with an empty record
    f.need(at + 2, length + 2, "the record's name and its offset to the next record");
    const std::string name = upper(f.bytes.substr(at + 2, length));
    const size_t link = at + 2 + length;
    const size_t offset = f.u16(link);
    const size_t next = link + offset;
    if (offset != 0 && next + 2 > f.bytes.size())
      f.fail(link, "expected the offset to the record after '" + name + "', found " + std::to_string(offset) +
                       ", which points past the end of the file (byte " + std::to_string(next) + " of " +
                       std::to_string(f.bytes.size()) + ")");
    if (id < 0) {
      groups[-id] = name;
    } else if (id > 0) {
      Parameter p;
      const size_t head = link + 2;
      f.need(head, 2, "the type and dimension count of parameter '" + name + "'");
      p.type = static_cast<int8_t>(f.u8(head));
      const int dim_count = static_cast<int8_t>(f.u8(head + 1));
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
        f.fail(head, "expected the data type of parameter '" + name + "' (-1, 1, 2 or 4), found " + std::to_string(p.type));
      if (dim_count < 0 || dim_count > 7)
        f.fail(head + 1, "expected 0 to 7 dimensions for parameter '" + name + "', found " + std::to_string(dim_count));
      f.need(head + 2, static_cast<size_t>(dim_count), "the dimensions of parameter '" + name + "'");
      for (int d = 0; d < dim_count; ++d) p.dims.push_back(f.u8(head + 2 + static_cast<size_t>(d)));
      p.data = head + 2 + static_cast<size_t>(dim_count);
      const size_t size = static_cast<size_t>(std::abs(p.type)) * p.count();
      f.need(p.data, size, "the data of parameter '" + name + "'");
      if (offset != 0 && p.data + size > next)
        f.fail(link, "the offset to the next record (" + std::to_string(offset) + ") falls inside the data of parameter '" +
                         name + "', which end at byte " + std::to_string(p.data + size));
      p.key = name;
      found.emplace_back(id, std::move(p));
    }
    // id 0 is neither a group nor a parameter: skipped.
    if (offset == 0 || next >= end) break;
    at = next;  // offset > 0: always forward, so the loop ends
  }
  for (auto& [group, p] : found) {
    const auto g = groups.find(group);
    if (g == groups.end()) continue;  // a parameter of no group: nobody can ask for it
    p.key = g->second + ":" + p.key;
    f.parameters[p.key] = std::move(p);
  }
}

// Element i of a numeric parameter as a number.
double number(const File& f, const Parameter& p, size_t i) {
  if (p.type == -1) f.fail(p.data, "expected a number in " + p.key + ", found characters");
  if (i >= p.count())
    f.fail(p.data, "expected at least " + std::to_string(i + 1) + " values in " + p.key + ", found " + std::to_string(p.count()));
  const size_t at = p.data + i * static_cast<size_t>(p.type);
  if (p.type == 1) return f.u8(at);
  if (p.type == 2) return f.i16(at);
  return f.f32(at);
}

// A count (POINT:USED, FRAMES, DATA_START, ...): int16 read unsigned, as writers store 32768 to
// 65535 in it; a float must be a whole number >= 0.
size_t count(const File& f, const Parameter& p) {
  if (p.type == 2 && p.count() >= 1) return f.u16(p.data);
  const double v = number(f, p, 0);
  if (!(v >= 0) || v != std::floor(v) || v > 4294967295.0)
    f.fail(p.data, "expected a whole number >= 0 in " + p.key + ", found " + std::to_string(v));
  return static_cast<size_t>(v);
}

// A character parameter as at most `limit` strings: dimensions [length][count...], each string
// trimmed.
std::vector<std::string> strings(const File& f, const Parameter& p, size_t limit) {
  if (p.type != -1) f.fail(p.data, "expected characters in " + p.key + ", found numbers");
  std::vector<std::string> out;
  const size_t length = p.dims.empty() ? 1 : p.dims[0];
  if (length == 0) return out;
  for (size_t i = 0; i < p.count() / length && i < limit; ++i)
    out.push_back(trim_label(f.bytes.substr(p.data + i * length, length)));
  return out;
}

// The first n labels of POINT:LABELS, then LABELS2, LABELS3, ... (writers continue there past
// 255 markers).
std::vector<std::string> point_labels(const File& f, size_t n) {
  std::vector<std::string> labels;
  for (int i = 1; labels.size() < n; ++i) {
    const Parameter* p = f.find(i == 1 ? "POINT:LABELS" : "POINT:LABELS" + std::to_string(i));
    if (!p) break;
    for (std::string& s : strings(f, *p, n - labels.size())) labels.push_back(std::move(s));
  }
  return labels;
}

// A parameter's number, or the header's value when the file has no such parameter; `at`: where
// the value was found (for messages).
double number_or(const File& f, const char* key, double header_value, size_t header_at, size_t& at) {
  const Parameter* p = f.find(key);
  at = p ? p->data : header_at;
  return p ? number(f, *p, 0) : header_value;
}
size_t count_or(const File& f, const char* key, size_t header_value, size_t header_at, size_t& at) {
  const Parameter* p = f.find(key);
  at = p ? p->data : header_at;
  return p ? count(f, *p) : header_value;
}

// The number of frames: POINT:FRAMES (unsigned 16 bit) or the header's last - first + 1;
// beyond 65535 frames writers store POINT:LONG_FRAMES (float) or TRIAL:ACTUAL_START_FIELD
// and ACTUAL_END_FIELD (two 16-bit words each, the low one first) and leave FRAMES at 65535
// (-1 as int16).
size_t frame_count(const File& f, size_t header_first, size_t header_last) {
  if (const Parameter* p = f.find("POINT:LONG_FRAMES")) return count(f, *p);
  const size_t from_header = header_last >= header_first ? header_last - header_first + 1 : 0;
  size_t at = 0;
  const size_t frames = count_or(f, "POINT:FRAMES", from_header, 6, at);
  const Parameter* start = f.find("TRIAL:ACTUAL_START_FIELD");
  const Parameter* end = f.find("TRIAL:ACTUAL_END_FIELD");
  if (frames == 65535 && start && end && start->type == 2 && end->type == 2 && start->count() >= 2 && end->count() >= 2) {
    const size_t first = f.u16(start->data) | size_t(f.u16(start->data + 2)) << 16;
    const size_t last = f.u16(end->data) | size_t(f.u16(end->data + 2)) << 16;
    if (last >= first) return last - first + 1;
  }
  return frames;
}

void read_events(const File& f, MarkerTrajectory& t) {
  const Parameter* used = f.find("EVENT:USED");
  if (!used) return;
  const size_t n = count(f, *used);
  if (n == 0) return;
  const Parameter* times = f.find("EVENT:TIMES");
  if (!times) f.fail(used->data, "EVENT:USED says " + std::to_string(n) + " events, but the file has no EVENT:TIMES");
  if (times->count() < 2 * n)
    f.fail(times->data, "expected 2 x " + std::to_string(n) + " values in EVENT:TIMES (minutes, seconds per event), found " +
                            std::to_string(times->count()));
  const Parameter* labels_p = f.find("EVENT:LABELS");
  const Parameter* contexts_p = f.find("EVENT:CONTEXTS");
  const std::vector<std::string> labels = labels_p ? strings(f, *labels_p, n) : std::vector<std::string>{};
  const std::vector<std::string> contexts = contexts_p ? strings(f, *contexts_p, n) : std::vector<std::string>{};
  for (size_t i = 0; i < n; ++i) {
    MocapEvent e;
    e.time = 60.0 * number(f, *times, 2 * i) + number(f, *times, 2 * i + 1);
    if (i < labels.size()) e.label = labels[i];
    if (i < contexts.size()) e.context = contexts[i];
    t.events.push_back(std::move(e));
  }
}

}  // namespace

MarkerTrajectory parse_c3d(const std::string& bytes, const std::string& file_name) {
  File f{bytes, file_name, Processor::intel, {}};
  f.need(0, kBlock, "the C3D header block");
  if (f.u8(1) != 0x50) f.fail(1, "expected the C3D key 0x50 (80), found " + std::to_string(f.u8(1)) + ": not a C3D file");
  if (f.u8(0) == 0) f.fail(0, "expected the number of the first parameter block (1 or more), found 0");
  const size_t section = (f.u8(0) - size_t(1)) * kBlock;
  f.need(section, 4, "the parameter section's 4-byte header (block " + std::to_string(f.u8(0)) + ")");
  const int processor = f.u8(section + 3);
  if (processor < 84 || processor > 86)
    f.fail(section + 3, "expected the processor type 84 (Intel), 85 (DEC) or 86 (MIPS), found " + std::to_string(processor));
  f.processor = static_cast<Processor>(processor);
  read_parameters(f, section);

  MarkerTrajectory t;
  t.file = file_name;
  t.first_frame = f.u16(6);
  size_t markers_at = 0, scale_at = 0, rate_at = 0, start_at = 0;
  const size_t markers = count_or(f, "POINT:USED", f.u16(2), 2, markers_at);
  const double scale = number_or(f, "POINT:SCALE", f.f32(12), 12, scale_at);
  if (markers > bytes.size()) f.fail(markers_at, "POINT:USED (" + std::to_string(markers) + ") is more than the file can hold");
  const double rate = number_or(f, "POINT:RATE", f.f32(20), 20, rate_at);
  const size_t start_block = count_or(f, "POINT:DATA_START", f.u16(16), 16, start_at);
  const size_t frames = frame_count(f, f.u16(6), f.u16(8));
  if (!std::isfinite(scale) || scale == 0.0)
    f.fail(scale_at, "expected POINT:SCALE to be a non-zero number (< 0: float data), found " + std::to_string(scale));
  if (!std::isfinite(rate) || rate < 0.0 || rate > 1e6)
    f.fail(rate_at, "expected POINT:RATE to be a frame rate (Hz), found " + std::to_string(rate));
  t.rate = rate;

  // Analog values per 3D frame: ANALOG:USED channels x (ANALOG:RATE / POINT:RATE) samples, or
  // the header's count when the file has no ANALOG group.
  size_t analog = f.u16(4);
  if (const Parameter* used = f.find("ANALOG:USED")) {
    const size_t channels = count(f, *used);
    analog = 0;
    if (channels > 0) {
      const Parameter* analog_rate = f.find("ANALOG:RATE");
      if (!analog_rate) f.fail(used->data, "ANALOG:USED says " + std::to_string(channels) + " channels, but the file has no ANALOG:RATE");
      const double ratio = rate > 0.0 ? number(f, *analog_rate, 0) / rate : 0.0;
      const double samples = std::round(ratio);
      if (!(samples >= 1.0) || std::abs(ratio - samples) > 1e-3 || samples > double(bytes.size()))
        f.fail(analog_rate->data, "expected ANALOG:RATE to be a whole multiple of POINT:RATE (" + std::to_string(rate) +
                                      " Hz), found " + std::to_string(number(f, *analog_rate, 0)) + " Hz");
      if (channels > bytes.size()) f.fail(used->data, "ANALOG:USED (" + std::to_string(channels) + ") is more than the file can hold");
      analog = channels * static_cast<size_t>(samples);
    }
  }

  // Units: metres from the file's unit (C3D's default is mm).
  t.file_units = "mm";
  size_t units_at = 0;
  if (const Parameter* units = f.find("POINT:UNITS")) {
    const std::vector<std::string> s = strings(f, *units, 1);
    t.file_units = s.empty() ? "" : s[0];
    units_at = units->data;
  }
  const double unit = mocap_detail::length_unit_factor(t.file_units);
  if (unit == 0.0) f.fail(units_at, "expected POINT:UNITS mm, cm or m, found '" + t.file_units + "'");

  // The data: checked to be in the file before the positions are allocated.
  const bool floats = scale < 0.0;
  const size_t word = floats ? 4 : 2;
  if (start_block == 0) f.fail(start_at, "expected POINT:DATA_START, the first data block (1 or more), found 0");
  const size_t data = (start_block - 1) * kBlock;
  if (data > bytes.size())
    f.fail(start_at, "expected POINT:DATA_START to be a block in the file, found block " + std::to_string(start_block) +
                         " (byte " + std::to_string(data) + "), past the end of the file (" + std::to_string(bytes.size()) + " bytes)");
  const size_t frame_bytes = (4 * markers + analog) * word;  // both at most the file's size squared: no overflow
  if (frame_bytes > 0 && frames > (bytes.size() - data) / frame_bytes)
    f.fail(data, "expected " + std::to_string(frames) + " frames of " + std::to_string(markers) + " points and " +
                     std::to_string(analog) + " analog values (" + std::to_string(frame_bytes) + " bytes each) from byte " +
                     std::to_string(data) + ", found " + std::to_string(bytes.size() - data) +
                     " bytes: the file is truncated or FRAMES/USED is wrong");
  // Labels: a marker the file does not name is called M001, M002, ... (by its number).
  t.labels = point_labels(f, markers);
  while (t.labels.size() < markers) {
    std::string n = std::to_string(t.labels.size() + 1);
    t.labels.push_back("M" + std::string(n.size() < 3 ? 3 - n.size() : 0, '0') + n);
  }
  read_events(f, t);

  if (markers == 0) return t;

  // Only the 4th word decides whether a sample is valid (negative: a gap). A valid sample at
  // exactly (0, 0, 0) is kept as a point at the origin, not taken for a gap: the files here mark
  // every gap with a negative 4th word. Non-finite float coordinates are gaps as well.
  const double factor = (floats ? 1.0 : scale) * unit;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t.positions.assign(frames * markers, Vec3(nan, nan, nan));
  size_t at = data;
  for (size_t fr = 0; fr < frames; ++fr) {
    for (size_t m = 0; m < markers; ++m, at += 4 * word) {
      Vec3 p;
      bool valid;
      if (floats) {
        p = Vec3(f.f32(at), f.f32(at + 4), f.f32(at + 8));
        valid = f.f32(at + 12) >= 0.0f;
      } else {
        p = Vec3(f.i16(at), f.i16(at + 2), f.i16(at + 4));
        valid = f.i16(at + 6) >= 0;
      }
      if (valid && p.allFinite()) t.positions[fr * markers + m] = p * factor;
    }
    at += analog * word;
  }
  return t;
}

MarkerTrajectory read_c3d(const std::string& path) { return parse_c3d(mocap_detail::read_mocap_file(path, "C3D"), path); }

}  // namespace manikin
