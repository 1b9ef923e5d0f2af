// Results as files: result.json and trajectory.csv (SI units), written atomically.
#include "manikin/result.hpp"
#include "manikin/evaluate.hpp"
#include "manikin/manikin.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

namespace manikin {
namespace {

nlohmann::json to_json(const VecX& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
nlohmann::json to_json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// Shortest text that reads back as the same double.
std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// End-effector positions of a result's path: the planner's own, or computed when missing.
std::vector<Vec3> end_effector_trace(const Scenario& scenario, const PlanResult& result) {
  if (result.end_effector.size() == result.path.size()) return result.end_effector;
  const KinematicModel& model = scenario.robot.model;
  KinematicData data(model);
  std::vector<Vec3> out;
  out.reserve(result.path.size());
  for (const VecX& q : result.path) {
    forward_kinematics(model, data, q);
    out.push_back(data.frames[static_cast<size_t>(model.end_effector())].p);
  }
  return out;
}

}  // namespace

nlohmann::json stalls_to_json(const PlanResult& result) {
  nlohmann::json stalls = nlohmann::json::array();
  for (const StallRecord& s : result.stalls) {
    stalls.push_back({{"iteration", s.iteration},
                      {"kind", to_string(s.kind)},
                      {"posture", to_json(s.posture)},
                      {"distance", s.distance},
                      {"repeat_of", s.repeat_of >= 0 ? nlohmann::json(s.repeat_of) : nlohmann::json(nullptr)},
                      {"step", s.step},
                      {"intervention", to_string(s.intervention)},
                      {"source", s.source},
                      {"effect", s.effect},
                      {"applied", s.applied}});
  }
  return stalls;
}

nlohmann::json result_to_json(const Scenario& scenario, const PlanResult& result) {
  const KinematicModel& model = scenario.robot.model;
  nlohmann::json j;
  j["scenario"] = scenario.name;
  j["file"] = scenario.file;
  j["description"] = scenario.description;
  j["units"] = "SI: m, rad";
  j["robot"] = scenario.robot.name;
  nlohmann::json joints = nlohmann::json::array();
  for (int k = 0; k < model.num_dof(); ++k) {
    const MdhJoint& J = model.joint(model.frame_of_dof(k));
    joints.push_back({{"name", J.name},
                      {"type", J.type == JointType::prismatic ? "prismatic" : "revolute"},
                      {"lower", J.lower},
                      {"upper", J.upper}});
  }
  j["joints"] = joints;
  j["start"] = to_json(scenario.start);
  j["target"] = to_json(scenario.target);
  j["tolerance"] = scenario.tolerance;
  // The scene as it was read: a CAD file's parts with their tessellation's triangle counts.
  nlohmann::json obstacles = nlohmann::json::array();
  for (const Obstacle& o : scenario.scene.obstacles) {
    nlohmann::json oj;
    oj["name"] = o.name;
    oj["kind"] = o.kind == Obstacle::Kind::box ? "box" : o.kind == Obstacle::Kind::sphere ? "sphere" : "mesh";
    if (o.kind == Obstacle::Kind::mesh) oj["triangles"] = o.triangles.size();
    if (o.color) oj["color"] = {(*o.color)[0], (*o.color)[1], (*o.color)[2]};
    obstacles.push_back(oj);
  }
  j["obstacles"] = obstacles;

  j["status"] = to_string(result.status);
  j["verdict"] = verdict_to_json(result.verdict);
  j["planner"] = result.planner;
  j["step"] = result.step;
  j["iterations"] = result.iterations;
  j["final_distance"] = result.final_distance;
  j["final_angle"] = result.final_angle;
  j["objective"] = result.planner == "rrtconnect" ? "path" : to_string(scenario.soo.objective);
  j["final_discomfort"] = result.final_discomfort;
  {
    // Joints the plan moved that end within 3 deg (or 3 mm) of a limit: a posture a person avoids.
    nlohmann::json near = nlohmann::json::array();
    if (!result.path.empty() && result.path.back().size() == scenario.robot.model.num_dof())
      for (int d : moved_joints_near_limit(scenario.robot.model, result.path.front(), result.path.back()))
        near.push_back(scenario.robot.model.dof_names()[static_cast<size_t>(d)]);
    j["joints_near_limit"] = near;
  }
  if (scenario.manikin && scenario.stance == "standing" && !result.path.empty()) {
    // A standing member's centre of mass over the feet, at the start and at the end.
    const Balance start = manikin_balance(scenario.robot, result.path.front());
    const Balance end = manikin_balance(scenario.robot, result.path.back());
    j["balance"] = {{"com_start", to_json(start.com)}, {"com_end", to_json(end.com)},
                    {"margin_start", start.margin}, {"margin_end", end.margin}, {"over_feet", end.over_feet()}};
  }
  j["stalls"] = stalls_to_json(result);
  nlohmann::json path = nlohmann::json::array();
  for (const VecX& q : result.path) path.push_back(to_json(q));
  j["path"] = path;
  nlohmann::json ee = nlohmann::json::array();
  for (const Vec3& p : end_effector_trace(scenario, result)) ee.push_back(to_json(p));
  j["end_effector"] = ee;
  j["collision_free"] = result.collision_free;
  j["elapsed_ms"] = result.elapsed_ms;
  j["verify_ms"] = result.verify_ms;
  j["posture_checks"] = result.posture_checks;
  // The tasks of the scenario, what each asked and what it did.
  nlohmann::json tasks = nlohmann::json::array();
  for (size_t i = 0; i < scenario.tasks.size(); ++i) {
    const Task& t = scenario.tasks[i];
    nlohmann::json tj;
    tj["name"] = t.name;
    tj["kind"] = to_string(t.kind);
    if (t.kind != Task::Kind::hold) {
      tj["target"] = to_json(t.goal.target);
      if (!t.target_name.empty()) tj["target_name"] = t.target_name;
    }
    tj["frame"] = t.goal.frame >= 0 ? nlohmann::json(model.joint(t.goal.frame).name) : nlohmann::json(nullptr);
    if (t.kind == Task::Kind::reach) tj["tolerance"] = t.goal.tolerance;
    if (t.kind == Task::Kind::look || t.goal.orientation != OrientationKind::none) tj["angle_tolerance"] = t.goal.angle_tolerance;
    if (t.kind == Task::Kind::reach && t.goal.orientation != OrientationKind::none) {
      tj["orientation"] = t.goal.orientation == OrientationKind::rotation ? "rotation" : "axis";
      tj["orientation_weight"] = t.goal.orientation_weight;
    }
    nlohmann::json active = nlohmann::json::array();
    for (int k : t.active_dofs) active.push_back(model.joint(model.frame_of_dof(k)).name);
    tj["active"] = active;
    tj["duration"] = t.duration > 0.0 ? nlohmann::json(t.duration) : nlohmann::json(nullptr);
    tj["load"] = t.load;
    if (i < result.tasks.size()) {
      const TaskOutcome& o = result.tasks[i];
      tj["attempted"] = o.attempted;
      tj["status"] = o.attempted ? to_string(o.status) : "not_attempted";
      tj["verdict"] = verdict_to_json(o.verdict);
      tj["planner"] = o.planner;
      tj["waypoints"] = {o.first_waypoint, o.last_waypoint};
      tj["settle_waypoints"] = o.settle_waypoints;
      tj["stalls"] = {o.first_stall, o.first_stall + o.stalls};
      tj["iterations"] = o.iterations;
      tj["final_distance"] = o.final_distance;
      tj["final_angle"] = o.final_angle;
      tj["final_discomfort"] = o.final_discomfort;
      tj["elapsed_ms"] = o.elapsed_ms;
    }
    tasks.push_back(tj);
  }
  j["tasks"] = tasks;
  return j;
}

namespace {
// evaluation.json holds hundreds of thousands of numbers (3.5 MB for the office sequence), so
// the layout writes each value once, straight into the output: nlohmann's own serializer (the
// text of j.dump(), number for number) appends leaves, and whether a container fits on the
// line is found by writing it compactly into a scratch buffer that stops at the line's room.
using Serializer = nlohmann::detail::serializer<nlohmann::json>;

constexpr size_t kLine = 100;  // characters
constexpr auto kStrict = nlohmann::detail::error_handler_t::strict;  // as j.dump()

class Layout {
 public:
  explicit Layout(std::string& out)
      : out_(out), to_out_(nlohmann::detail::output_adapter<char>(out), ' ', kStrict),
        to_scratch_(nlohmann::detail::output_adapter<char>(scratch_), ' ', kStrict) {}

  void value(const nlohmann::json& j, int indent) {
    const bool container = j.is_array() || j.is_object();
    if (!container || j.empty()) {
      to_out_.dump(j, false, false, 0);
      return;
    }
    if (indent > 0) {
      scratch_.clear();
      if (compact(j, kLine - std::min(kLine, static_cast<size_t>(indent)))) {
        out_ += scratch_;
        return;
      }
    }
    const std::string pad(static_cast<size_t>(indent) + 2, ' ');
    if (all_numbers(j)) {
      numbers(j, pad, indent);
      return;
    }
    out_ += j.is_array() ? "[\n" : "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) out_ += ",\n";
      first = false;
      out_ += pad;
      if (j.is_object()) {
        to_out_.dump(nlohmann::json(it.key()), false, false, 0);
        out_ += ": ";
      }
      value(*it, indent + 2);
    }
    out_ += '\n';
    out_.append(static_cast<size_t>(indent), ' ');
    out_ += j.is_array() ? ']' : '}';
  }

 private:
  static bool all_numbers(const nlohmann::json& j) {
    if (!j.is_array()) return false;
    for (const nlohmann::json& v : j)
      if (!v.is_number()) return false;
    return true;
  }

  // A long array of numbers (a time series), as many to a line as fit in kLine: one number a
  // line made evaluation.json 60 % indentation.
  void numbers(const nlohmann::json& j, const std::string& pad, int indent) {
    out_ += "[\n";
    out_ += pad;
    size_t line = pad.size();
    bool first = true;
    for (const nlohmann::json& v : j) {
      scratch_.clear();
      to_scratch_.dump(v, false, false, 0);
      if (!first) {
        if (line + 2 + scratch_.size() > kLine) {
          out_ += ",\n";
          out_ += pad;
          line = pad.size();
        } else {
          out_ += ", ";
          line += 2;
        }
      }
      first = false;
      out_ += scratch_;
      line += scratch_.size();
    }
    out_ += '\n';
    out_.append(static_cast<size_t>(indent), ' ');
    out_ += ']';
  }

  // j.dump() appended to scratch_, given up (false) as soon as scratch_ is longer than room.
  bool compact(const nlohmann::json& j, size_t room) {
    if (!j.is_array() && !j.is_object()) {
      to_scratch_.dump(j, false, false, 0);
      return scratch_.size() <= room;
    }
    scratch_ += j.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) scratch_ += ',';
      first = false;
      if (j.is_object()) {
        to_scratch_.dump(nlohmann::json(it.key()), false, false, 0);
        scratch_ += ':';
      }
      if (scratch_.size() > room || !compact(*it, room)) return false;
    }
    scratch_ += j.is_array() ? ']' : '}';
    return scratch_.size() <= room;
  }

  std::string& out_;
  std::string scratch_;
  Serializer to_out_, to_scratch_;
};
}  // namespace

std::string format_json(const nlohmann::json& j) {
  std::string out;
  Layout(out).value(j, 0);
  out += '\n';
  return out;
}

std::string trajectory_csv(const Scenario& scenario, const PlanResult& result) {
  const int dof = scenario.robot.model.num_dof();
  std::string out = "index";
  for (int k = 1; k <= dof; ++k) {
    out += ",q";
    out += std::to_string(k);
  }
  out += ",x,y,z,task\n";
  const std::vector<Vec3> ee = end_effector_trace(scenario, result);
  // The task each waypoint belongs to (1-based; the start posture counts to the first task).
  std::vector<int> task_of(result.path.size(), 1);
  for (size_t t = 0; t < result.tasks.size(); ++t)
    for (int w = result.tasks[t].first_waypoint + 1; w <= result.tasks[t].last_waypoint; ++w)
      if (w >= 0 && static_cast<size_t>(w) < task_of.size()) task_of[static_cast<size_t>(w)] = static_cast<int>(t) + 1;
  for (size_t i = 0; i < result.path.size(); ++i) {
    out += std::to_string(i);
    const VecX& q = result.path[i];
    for (int k = 0; k < q.size(); ++k) {
      out += ',';
      out += number(q[k]);
    }
    for (int c = 0; c < 3; ++c) {
      out += ',';
      out += number(ee[i][c]);
    }
    out += ',';
    out += std::to_string(task_of[i]);
    out += '\n';
  }
  return out;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  static std::atomic<unsigned> counter{0};
  const auto fail = [&](const std::string& what, int err) {
    throw std::runtime_error("cannot write '" + path + "': " + what + ": " + std::strerror(err));
  };
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string tmp_name = ".";
  tmp_name += target.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  tmp_name += '.';
  tmp_name += std::to_string(counter++);
  const std::string tmp = (dir / tmp_name).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot create a temporary file", errno);
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail("write failed", err);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail("fsync failed", err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("close failed", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("rename failed", err);
  }
}

int exit_status(PlanStatus status) {
  switch (status) {
    case PlanStatus::reached: return 0;
    case PlanStatus::stalled: return 3;
    case PlanStatus::limit: return 4;
    case PlanStatus::cancelled: return 5;
  }
  return 1;
}

}  // namespace manikin
