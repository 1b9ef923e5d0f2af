// OpenSim's motion (.mot) files written and read, and virtual markers as TRC (opensim.hpp).
// The Storage format is plain text that no Debian package reads, so it is parsed here.
#include "manikin/opensim.hpp"

#include "manikin/input_file.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace manikin {

const std::vector<OpenSimCoordinate>& opensim_coordinates() {
  // Rajagopal, Dembia, DeMers, Delp, Hicks, Delp (2016), "Full-body musculoskeletal model for
  // muscle-driven simulation of human gait", IEEE Trans. Biomed. Eng. 63(10): the coordinate
  // names of its OpenSim model. The neck has no coordinate there (the head rides the torso).
  static const std::vector<OpenSimCoordinate> table = [] {
    std::vector<OpenSimCoordinate> t = {
        {"lumbar_flexion", "lumbar_extension", -1.0, false},
        {"lumbar_lateral_bend", "lumbar_bending", 1.0, true},
        {"lumbar_rotation", "lumbar_rotation", 1.0, true},
    };
    struct Pair {
      const char* ours;
      const char* theirs;
      double sign;
      bool by_name_only;
    };
    const Pair limbs[] = {{"shoulder_flexion", "arm_flex", 1, false},     {"shoulder_abduction", "arm_add", -1, false},
                          {"shoulder_rotation", "arm_rot", 1, true},      {"elbow_flexion", "elbow_flex", 1, false},
                          {"forearm_pronation", "pro_sup", 1, true},      {"wrist_flexion", "wrist_flex", 1, false},
                          {"wrist_deviation", "wrist_dev", 1, true},      {"hip_flexion", "hip_flexion", 1, false},
                          {"hip_abduction", "hip_adduction", -1, false},  {"hip_rotation", "hip_rotation", 1, true},
                          {"knee_flexion", "knee_angle", 1, false}};
    for (const auto& [prefix, suffix] : {std::pair<std::string, std::string>{"r_", "_r"}, {"l_", "_l"}})
      for (const Pair& p : limbs) t.push_back({prefix + p.ours, p.theirs + suffix, p.sign, p.by_name_only});
    return t;
  }();
  return table;
}

namespace {

template <typename... Args>
void append(std::string& out, const char* format, Args... args) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, format, args...);
  if (n > 0) out.append(buf, std::min<size_t>(static_cast<size_t>(n), sizeof buf - 1));
}

bool revolute(const KinematicModel& model, int dof) {
  return model.joint(model.frame_of_dof(dof)).type == JointType::revolute;
}

const OpenSimCoordinate* coordinate_of(const std::string& manikin_joint) {
  for (const OpenSimCoordinate& c : opensim_coordinates())
    if (manikin_joint == c.manikin) return &c;
  return nullptr;
}

}  // namespace

std::string mot_text(const JointMotion& motion, const KinematicModel& model, const std::string& description,
                     const std::vector<int>& dofs_in, OpenSimNames names) {
  if (motion.times.size() != motion.postures.size())
    throw std::invalid_argument("mot_text: " + std::to_string(motion.times.size()) + " times for " +
                                std::to_string(motion.postures.size()) + " postures");
  std::vector<int> dofs = dofs_in;
  if (dofs.empty())
    for (int k = 0; k < model.num_dof(); ++k) dofs.push_back(k);
  const std::vector<std::string> dof_names = model.dof_names();
  std::vector<std::string> labels;
  std::vector<double> factor;
  for (int d : dofs) {
    if (d < 0 || d >= model.num_dof()) throw std::invalid_argument("mot_text: a DOF index out of range");
    std::string label = dof_names[static_cast<size_t>(d)];
    double f = revolute(model, d) ? 180.0 / pi : 1.0;
    if (names == OpenSimNames::rajagopal)
      if (const OpenSimCoordinate* c = coordinate_of(label)) {
        label = c->opensim;
        f *= c->sign;
      }
    labels.push_back(label);
    factor.push_back(f);
  }
  std::string out = "Coordinates\n";
  out += "version=1\n";
  out += "nRows=" + std::to_string(motion.postures.size()) + "\n";
  out += "nColumns=" + std::to_string(dofs.size() + 1) + "\n";
  out += "inDegrees=yes\n";
  out += "\n";
  out += "Units are S.I. units (second, meters, Newtons, ...)\n";
  out += "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in "
         "degrees (yes) or radians (no).\n";
  // One line of our own; words that are not header keys, so that OpenSim reads it as text.
  std::string text = description;
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '=') c = ' ';
  out += text + "\n";
  out += "\n";
  out += "endheader\n";
  out += "time";
  for (const std::string& l : labels) out += "\t" + l;
  out += "\n";
  for (size_t r = 0; r < motion.postures.size(); ++r) {
    append(out, "%16.8f", motion.times[r]);
    const VecX& q = motion.postures[r];
    for (size_t c = 0; c < dofs.size(); ++c) {
      const int d = dofs[c];
      const double v = d < q.size() ? q[d] : std::numeric_limits<double>::quiet_NaN();
      append(out, "\t%16.8f", v * factor[c]);
    }
    out += "\n";
  }
  return out;
}

namespace {

[[noreturn]] void fail(const std::string& file, int line, int column, const std::string& message) {
  throw InputError(file, line, column, message);
}

std::string trim_text(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// Whitespace-separated fields with their 1-based columns.
std::vector<std::pair<std::string, int>> fields(const std::string& line) {
  std::vector<std::pair<std::string, int>> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    out.emplace_back(line.substr(start, i - start), static_cast<int>(start) + 1);
  }
  return out;
}

bool parse_double(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

}  // namespace

MotTable parse_mot(const std::string& text, const std::string& file) {
  MotTable t;
  t.file = file;
  if (text.find('\0') != std::string::npos) fail(file, 1, 1, "the file holds a NUL byte: not an OpenSim motion file");
  std::istringstream in(text);
  std::string line;
  int n = 0;
  long long rows_said = -1, columns_said = -1;
  bool ended = false;
  while (std::getline(in, line)) {
    ++n;
    const std::string s = trim_text(line);
    if (n == 1) t.name = s;
    if (s == "endheader") {
      ended = true;
      break;
    }
    const size_t eq = s.find('=');
    // SIMM's older header words: datarows N, datacolumns N.
    const auto key_value = [&](std::string key, const std::string& value, int col) {
      for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const auto count = [&](long long& into) {
        long long v = -1;
        const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
        if (r.ec != std::errc() || r.ptr != value.data() + value.size() || v < 0 || v > 1'000'000'000)
          fail(file, n, col, "'" + key + "' must be a whole number, got '" + printable(value) + "'");
        into = v;
      };
      if (key == "nrows" || key == "datarows") count(rows_said);
      if (key == "ncolumns" || key == "datacolumns") count(columns_said);
      if (key == "indegrees") {
        if (value == "yes") t.in_degrees = true;
        else if (value == "no") t.in_degrees = false;
        else fail(file, n, col, "'inDegrees' must be yes or no, got '" + printable(value) + "'");
      }
    };
    if (n > 1 && eq != std::string::npos && s.find(' ') == std::string::npos)
      key_value(s.substr(0, eq), s.substr(eq + 1), static_cast<int>(eq) + 2);
    else if (n > 1) {
      const auto f = fields(s);
      if (f.size() == 2 && (f[0].first == "datarows" || f[0].first == "datacolumns")) key_value(f[0].first, f[1].first, f[1].second);
    }
  }
  if (!ended) fail(file, n, 0, "no 'endheader' line: not an OpenSim motion (.mot/.sto) file");
  // The labels, then the rows.
  std::string labels;
  while (std::getline(in, labels)) {
    ++n;
    if (!trim_text(labels).empty()) break;
  }
  const auto head = fields(labels);
  if (head.empty()) fail(file, n, 0, "no column labels after 'endheader'");
  if (head[0].first != "time") fail(file, n, head[0].second, "the first column must be 'time', got '" + printable(head[0].first) + "'");
  const int label_line = n;
  for (size_t c = 1; c < head.size(); ++c) {
    if (std::find(t.columns.begin(), t.columns.end(), head[c].first) != t.columns.end())
      fail(file, n, head[c].second, "the column '" + printable(head[c].first) + "' appears twice");
    t.columns.push_back(head[c].first);
  }
  if (columns_said >= 0 && columns_said != static_cast<long long>(head.size()))
    fail(file, label_line, 1, "the header says nColumns=" + std::to_string(columns_said) + " but there are " +
                                  std::to_string(head.size()) + " labels (time included)");
  while (std::getline(in, line)) {
    ++n;
    const auto f = fields(line);
    if (f.empty()) continue;
    if (f.size() != head.size())
      fail(file, n, f.size() > head.size() ? f[head.size()].second : static_cast<int>(trim_text(line).size()) + 1,
           "expected " + std::to_string(head.size()) + " values (time and " + std::to_string(t.columns.size()) +
               " columns), got " + std::to_string(f.size()));
    std::vector<double> row(t.columns.size());
    double time = 0.0;
    for (size_t c = 0; c < f.size(); ++c) {
      double v = 0.0;
      if (!parse_double(f[c].first, v))
        fail(file, n, f[c].second, "expected a finite number for '" + (c == 0 ? std::string("time") : t.columns[c - 1]) +
                                       "', got '" + printable(f[c].first.substr(0, 40)) + "'");
      if (c == 0) time = v;
      else row[c - 1] = v;
    }
    if (!t.times.empty() && time < t.times.back())
      fail(file, n, f[0].second, "time " + f[0].first + " s comes after " + std::to_string(t.times.back()) + " s: times must not go back");
    t.times.push_back(time);
    t.rows.push_back(std::move(row));
    t.lines.push_back(n);
  }
  if (t.rows.empty()) fail(file, n, 0, "the motion has no rows");
  if (rows_said >= 0 && rows_said != static_cast<long long>(t.rows.size()))
    fail(file, 2, 1, "the header says nRows=" + std::to_string(rows_said) + " but the table has " +
                         std::to_string(t.rows.size()) + " rows");
  return t;
}

MotTable read_mot(const std::string& path) {
  return parse_mot(read_input_file(path, "OpenSim motion file", input_limit("MOT_BYTES", kMaxMotBytes), "MOT_BYTES"), path);
}

MotColumns match_mot_columns(const MotTable& table, const KinematicModel& model) {
  MotColumns m;
  const std::vector<std::string> names = model.dof_names();
  for (const std::string& col : table.columns) {
    int dof = model.dof_index(col);
    double f = 1.0;
    if (dof < 0)
      for (const OpenSimCoordinate& c : opensim_coordinates())
        if (col == c.opensim && model.dof_index(c.manikin) >= 0) {
          dof = model.dof_index(c.manikin);
          f = c.sign;  // value_manikin = sign * value_opensim (sign is +-1)
          break;
        }
    if (dof >= 0 && revolute(model, dof) && table.in_degrees) f *= pi / 180.0;
    if (dof < 0) m.unmatched.push_back(col);
    m.dof.push_back(dof);
    m.factor.push_back(f);
  }
  return m;
}

namespace {

VecX row_posture(const MotTable& table, const MotColumns& columns, const KinematicModel& model, const VecX& base,
                 size_t a, size_t b, double w) {
  VecX q = base;
  for (size_t c = 0; c < columns.dof.size(); ++c) {
    const int d = columns.dof[c];
    if (d < 0) continue;
    const double v = ((1.0 - w) * table.rows[a][c] + w * table.rows[b][c]) * columns.factor[c];
    const double lo = model.lower_limits()[d], hi = model.upper_limits()[d];
    if (v < lo - 1e-6 || v > hi + 1e-6) {
      const double shown = revolute(model, d) ? 180.0 / pi : 1.0;
      const std::string unit = revolute(model, d) ? " deg" : " m";
      const auto g4 = [](double x) {
        std::string s;
        append(s, "%.4g", x);
        return s;
      };
      fail(table.file, table.lines[w < 0.5 ? a : b], 0,
           "'" + printable(table.columns[c]) + "' = " + g4(v * shown) + unit + " (as joint " +
               model.dof_names()[static_cast<size_t>(d)] + ") is outside its limits [" + g4(lo * shown) + ", " +
               g4(hi * shown) + "]" + unit);
    }
    q[d] = std::clamp(v, lo, hi);
  }
  return q;
}

}  // namespace

VecX mot_posture(const MotTable& table, const MotColumns& columns, const KinematicModel& model, double t,
                 const VecX& base) {
  if (base.size() != model.num_dof()) throw std::invalid_argument("mot_posture: the base posture has the wrong size");
  const auto& T = table.times;
  if (t <= T.front()) return row_posture(table, columns, model, base, 0, 0, 0.0);
  if (t >= T.back()) return row_posture(table, columns, model, base, T.size() - 1, T.size() - 1, 0.0);
  const size_t b = static_cast<size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin());
  const size_t a = b - 1;
  const double span = T[b] - T[a];
  return row_posture(table, columns, model, base, a, b, span > 0 ? (t - T[a]) / span : 0.0);
}

std::vector<VecX> mot_postures(const MotTable& table, const MotColumns& columns, const KinematicModel& model,
                               const VecX& base, int every) {
  if (every < 1) throw std::invalid_argument("mot_postures: every must be at least 1");
  std::vector<VecX> out;
  for (size_t r = 0; r < table.rows.size(); r += static_cast<size_t>(every))
    out.push_back(row_posture(table, columns, model, base, r, r, 0.0));
  if ((table.rows.size() - 1) % static_cast<size_t>(every) != 0)
    out.push_back(row_posture(table, columns, model, base, table.rows.size() - 1, table.rows.size() - 1, 0.0));
  return out;
}

std::string markers_trc(const JointMotion& motion, const Robot& robot, const Member* member, const MarkerMapping* mapping,
                        double rate) {
  const KinematicModel& model = robot.model;
  MarkerTrajectory traj;
  traj.file_units = "m";
  traj.first_frame = 1;
  // The rate: the motion's sampling (its first interval), as TRC files state one rate.
  // TRC files have one rate: the motion resampled at `rate` (joint values linear in between).
  if (!(rate > 0.0) || !std::isfinite(rate)) throw std::invalid_argument("markers_trc: the rate must be positive");
  traj.rate = rate;
  std::vector<VecX> postures;
  if (!motion.postures.empty()) {
    const double t0 = motion.times.front(), t1 = motion.times.back();
    const size_t n = static_cast<size_t>(std::floor((t1 - t0) * rate + 1e-9)) + 1;
    size_t j = 0;
    for (size_t k = 0; k < n; ++k) {
      const double t = t0 + static_cast<double>(k) / rate;
      while (j + 1 < motion.times.size() && motion.times[j + 1] <= t) ++j;
      if (j + 1 >= motion.times.size()) {
        postures.push_back(motion.postures.back());
        continue;
      }
      const double span = motion.times[j + 1] - motion.times[j];
      const double w = span > 0 ? std::clamp((t - motion.times[j]) / span, 0.0, 1.0) : 0.0;
      postures.push_back((1.0 - w) * motion.postures[j] + w * motion.postures[j + 1]);
    }
  }
  if (robot.name == "manikin") {
    const MarkerMapping m = mapping ? *mapping : builtin_marker_mapping("upper_body_13");
    const Member who = member ? *member : Member{};
    const MarkerIk ik(robot, m, who);
    for (const MarkerPoint& p : m.points) traj.labels.push_back(p.marker);
    for (const VecX& q : postures)
      for (const Vec3& v : ik.model_points(q)) traj.positions.push_back(v);
  } else {
    std::vector<int> frames;
    for (int k = 0; k < model.num_dof(); ++k) frames.push_back(model.frame_of_dof(k));
    const int ee = model.frame_or_end_effector(-1);
    if (std::find(frames.begin(), frames.end(), ee) == frames.end()) frames.push_back(ee);
    for (int f : frames) traj.labels.push_back(model.joint(f).name);
    KinematicData data(model);
    for (const VecX& q : postures) {
      forward_kinematics(model, data, q);
      for (int f : frames) traj.positions.push_back(data.frames[static_cast<size_t>(f)].p);
    }
  }
  return trc_text(traj, "mm");
}

}  // namespace manikin
