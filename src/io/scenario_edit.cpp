// Writing a scenario back as YAML (scenario_edit.hpp): the document of the file's own text,
// changed node by node and emitted again by yaml-cpp, with every value in the file's units.
#include "manikin/scenario_edit.hpp"
#include "manikin/cad_file.hpp"

#include "manikin/core.hpp"
#include "manikin/text.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace manikin {
namespace {

double length_factor(const Scenario& s) { return s.length_unit == "mm" ? 0.001 : s.length_unit == "cm" ? 0.01 : 1.0; }
double angle_factor(const Scenario& s) { return s.angle_unit == "deg" ? pi / 180.0 : 1.0; }

YAML::Node load(const std::string& text, const Scenario& s) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw InputError(s.file, 0, 0, "the scenario is not a map of keys");
    return root;
  } catch (const YAML::Exception& e) {
    throw InputError(s.file, e.mark.line + 1, e.mark.column + 1, "malformed YAML: " + e.msg);
  }
}

std::string emit(const YAML::Node& root) {
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

// A value rounded to `quantum` of the file's unit, as its shortest text.
YAML::Node scalar(double value_in_unit, double quantum) {
  const double v = std::round(value_in_unit / quantum) * quantum;
  return YAML::Node(shortest_number(std::abs(v) < quantum / 2 ? 0.0 : v));
}

YAML::Node flow_seq() {
  YAML::Node n(YAML::NodeType::Sequence);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node lengths(const Scenario& s, const Vec3& v, double quantum = 1e-3) {
  YAML::Node n = flow_seq();
  for (int i = 0; i < 3; ++i) n.push_back(scalar(v[i] / length_factor(s), quantum));
  return n;
}

// R = Rx(a) Ry(b) Rz(c), the reader's rotation (docs/scenario-format.md, Rotations).
Vec3 euler_xyz_of(const Mat3& R) {
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  if (std::abs(R(0, 2)) < 1.0 - 1e-12) return {std::atan2(-R(1, 2), R(2, 2)), b, std::atan2(-R(0, 1), R(0, 0))};
  // Gimbal lock: the x and z turns share an axis; put it all on x.
  return {std::atan2(R(2, 1), R(1, 1)), b, 0.0};
}

YAML::Node angles(const Scenario& s, const Vec3& a) {
  YAML::Node n = flow_seq();
  for (int i = 0; i < 3; ++i) n.push_back(scalar(a[i] / angle_factor(s), 1e-3));
  return n;
}

void check_finite(const Scenario& s, const std::string& what, const Vec3& v) {
  if (!v.allFinite()) throw InputError(s.file, 0, 0, what + " must be finite numbers");
}

// The obstacle's item in the document and its index in the scene.
struct Found {
  YAML::Node item;
  size_t index = 0;
};
Found find_obstacle(const YAML::Node& root, const Scenario& s, const std::string& name) {
  std::vector<std::string> names;
  for (const Obstacle& o : s.scene.obstacles) names.push_back(o.name);
  const YAML::Node list = root["obstacles"];
  // An item that names a STEP or IGES file is one obstacle per part (docs/cad.md): the items
  // no longer match the obstacles one to one.
  if (list && list.IsSequence())
    for (const YAML::Node& item : list)
      if (item.IsMap() && item["file"] && item["file"].IsScalar() && is_cad_file(item["file"].Scalar()))
        throw InputError(s.file, 0, 0, "the scenario reads obstacles from the CAD file '" + shorten(item["file"].Scalar()) +
                                           "': its obstacles cannot be edited in place; edit the scenario's YAML");
  if (!list || !list.IsSequence() || list.size() != s.scene.obstacles.size())
    throw InputError(s.file, 0, 0, "the scenario's obstacles do not match its file (was the file changed?)");
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return {list[i], i};
  throw InputError(s.file, 0, 0, "no obstacle named '" + shorten(name) + "'" + suggestion(name, names));
}

std::string member_of_root(const YAML::Node& root) {
  const YAML::Node robot = root["robot"];
  return robot && robot.IsMap() && robot["preset"] && robot["preset"].Scalar() == "manikin" ? "manikin" : "";
}

}  // namespace

std::optional<std::string> obstacle_not_editable(const Scenario& scenario, const std::string& name) {
  for (const Obstacle& o : scenario.scene.obstacles) {
    if (o.name != name) continue;
    if (o.kind == Obstacle::Kind::mesh && o.convex) return "a triangle prism is placed by its vertices: edit them in the file";
    return std::nullopt;
  }
  return "no obstacle named '" + shorten(name) + "'";
}

std::string edit_obstacle_yaml(const std::string& text, const Scenario& scenario, const ObstacleEdit& edit) {
  if (auto why = obstacle_not_editable(scenario, edit.name)) {
    std::vector<std::string> names;
    for (const Obstacle& o : scenario.scene.obstacles) names.push_back(o.name);
    throw InputError(scenario.file, 0, 0, "obstacle '" + shorten(edit.name) + "': " + *why +
                                              (why->rfind("no obstacle", 0) == 0 ? suggestion(edit.name, names) : ""));
  }
  YAML::Node root = load(text, scenario);
  Found f = find_obstacle(root, scenario, edit.name);
  const Obstacle& o = scenario.scene.obstacles[f.index];
  const std::string what = "obstacle '" + o.name + "'";
  YAML::Node item = f.item;
  const bool mesh = o.kind == Obstacle::Kind::mesh;
  if (edit.position) {
    check_finite(scenario, what + " position", *edit.position);
    item[mesh ? "position" : "center"] = lengths(scenario, *edit.position);
  }
  if (edit.rotation) {
    if (o.kind == Obstacle::Kind::sphere) throw InputError(scenario.file, 0, 0, what + " is a sphere: it has no rotation");
    if (!edit.rotation->allFinite() || std::abs(edit.rotation->determinant() - 1.0) > 1e-6 ||
        !(*edit.rotation * edit.rotation->transpose()).isApprox(Mat3::Identity(), 1e-6))
      throw InputError(scenario.file, 0, 0, what + ": the rotation is not a rotation matrix");
    item["rotation"] = angles(scenario, euler_xyz_of(*edit.rotation));
  }
  if (edit.size) {
    if (o.kind != Obstacle::Kind::box) throw InputError(scenario.file, 0, 0, what + " is not a box: it has no size");
    check_finite(scenario, what + " size", *edit.size);
    if ((edit.size->array() <= 0.0).any()) throw InputError(scenario.file, 0, 0, what + ": every size must be positive");
    item["size"] = lengths(scenario, *edit.size);
  }
  if (edit.radius) {
    if (o.kind != Obstacle::Kind::sphere) throw InputError(scenario.file, 0, 0, what + " is not a sphere: it has no radius");
    if (!(std::isfinite(*edit.radius) && *edit.radius > 0.0))
      throw InputError(scenario.file, 0, 0, what + ": the radius must be positive");
    item["radius"] = scalar(*edit.radius / length_factor(scenario), 1e-3);
  }
  return emit(root);
}

bool has_single_target(const std::string& text) {
  try {
    const YAML::Node root = YAML::Load(text);
    return root.IsMap() && root["target"];
  } catch (const YAML::Exception&) {
    return false;
  }
}

std::string edit_target_yaml(const std::string& text, const Scenario& scenario, const Vec3& point) {
  YAML::Node root = load(text, scenario);
  if (!root["target"])
    throw InputError(scenario.file, 0, 0, "only a scenario with one top-level 'target' can have it moved here; "
                                          "this one lists its tasks: edit them in the file");
  check_finite(scenario, "the target", point);
  root["target"] = lengths(scenario, point);
  return emit(root);
}

std::string edit_member_yaml(const std::string& text, const Scenario& scenario, const std::string& member) {
  YAML::Node root = load(text, scenario);
  if (member_of_root(root).empty()) throw InputError(scenario.file, 0, 0, "the robot is not the manikin: it has no member");
  root["robot"]["member"] = member;
  return emit(root);
}

std::string set_yaml_value(const std::string& text, const std::string& path, const std::string& value,
                           const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(what + ": the scenario is malformed YAML: " + e.msg);
  }
  if (path.empty()) throw InputError(what + ": an empty path");
  // Split "a.b[c][2].d" into steps: keys, and [selectors] that follow a key.
  struct Step {
    std::string key;       // a map key ("" for a selector)
    std::string selector;  // inside [...]
  };
  std::vector<Step> steps;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      if (i == 0 || i + 1 == path.size() || path[i + 1] == '.' || path[i + 1] == '[')
        throw InputError(what + ": a malformed path '" + shorten(path) + "' (a key is missing around a '.')");
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1)
        throw InputError(what + ": a malformed path '" + shorten(path) + "' (a '[' without an index or name and ']')");
      steps.push_back({"", path.substr(i + 1, close - i - 1)});
      i = close + 1;
      continue;
    }
    const size_t end = path.find_first_of(".[", i);
    steps.push_back({path.substr(i, end == std::string::npos ? std::string::npos : end - i), ""});
    i = end == std::string::npos ? path.size() : end;
  }
  // Walk the steps (yaml-cpp nodes are handles: assigning to the last one writes into root).
  std::vector<YAML::Node> chain = {root};
  std::string walked;
  for (const Step& st : steps) {
    YAML::Node cur = chain.back();
    if (!st.key.empty()) {
      walked += (walked.empty() ? "" : ".") + st.key;
      if (!cur.IsMap()) throw InputError(what + ": '" + shorten(walked) + "': what comes before it is not a map");
      if (!cur[st.key]) {
        std::vector<std::string> keys;
        for (const auto& kv : cur) keys.push_back(kv.first.as<std::string>());
        throw InputError(what + ": the scenario has no '" + shorten(walked) + "'" + suggestion(st.key, keys));
      }
      chain.push_back(cur[st.key]);
      continue;
    }
    walked += "[" + st.selector + "]";
    if (!cur.IsSequence()) throw InputError(what + ": '" + shorten(walked) + "': what comes before it is not a list");
    const bool numeric = st.selector.find_first_not_of("0123456789") == std::string::npos;
    if (numeric) {
      const size_t k = std::stoul(st.selector.substr(0, 9));
      if (k >= cur.size())
        throw InputError(what + ": '" + shorten(walked) + "': the list has " + std::to_string(cur.size()) + " items (from 0)");
      chain.push_back(cur[k]);
      continue;
    }
    std::vector<std::string> names;
    bool found = false;
    for (size_t k = 0; k < cur.size() && !found; ++k) {
      if (!cur[k].IsMap() || !cur[k]["name"]) continue;
      const std::string n = cur[k]["name"].as<std::string>();
      names.push_back(n);
      if (n == st.selector) {
        chain.push_back(cur[k]);
        found = true;
      }
    }
    if (!found)
      throw InputError(what + ": '" + shorten(walked) + "': no item named '" + shorten(st.selector) + "'" +
                       suggestion(st.selector, names));
  }
  if (!chain.back().IsScalar())
    throw InputError(what + ": '" + shorten(path) + "' is a " + (chain.back().IsMap() ? "map" : "list") +
                     ", not one value: address one of its items");
  chain.back() = value;
  return emit(root);
}

std::string intervention_yaml(const Scenario& scenario, int on_stall, const Intervention& iv) {
  const KinematicModel& km = scenario.robot.model;
  auto posture = [&](const VecX& q) {
    if (q.size() != km.num_dof())
      throw InputError(scenario.file, 0, 0, "a posture needs " + std::to_string(km.num_dof()) + " joint values, got " +
                                                std::to_string(q.size()));
    YAML::Node n = flow_seq();
    for (int k = 0; k < km.num_dof(); ++k) {
      const bool revolute = km.joint(km.frame_of_dof(k)).type == JointType::revolute;
      n.push_back(scalar(q[k] / (revolute ? angle_factor(scenario) : length_factor(scenario)), 1e-6));
    }
    return n;
  };
  YAML::Node item(YAML::NodeType::Map);
  item.SetStyle(YAML::EmitterStyle::Flow);
  item["on_stall"] = on_stall;
  item["source"] = iv.source == "person" ? "person" : "script";
  switch (iv.kind) {
    case Intervention::Kind::set_step: {
      // The step is a joint step: an angle for the revolute joints (the reader's convention).
      if (!(std::isfinite(iv.step) && iv.step > 0.0)) throw InputError(scenario.file, 0, 0, "the step must be positive");
      item["set_step"] = scalar(iv.step / angle_factor(scenario), 1e-6);
      break;
    }
    case Intervention::Kind::set_posture:
      item["set_posture"] = posture(iv.posture);
      break;
    case Intervention::Kind::follow_postures: {
      YAML::Node list = flow_seq();
      for (const VecX& q : iv.postures) list.push_back(posture(q));
      YAML::Node g(YAML::NodeType::Map);
      g.SetStyle(YAML::EmitterStyle::Flow);
      g["postures"] = list;
      item["follow_guide"] = g;
      break;
    }
    case Intervention::Kind::follow_points: {
      YAML::Node list = flow_seq();
      for (const Vec3& p : iv.points) {
        check_finite(scenario, "a guide point", p);
        list.push_back(lengths(scenario, p, 1e-6));
      }
      YAML::Node g(YAML::NodeType::Map);
      g.SetStyle(YAML::EmitterStyle::Flow);
      g["points"] = list;
      item["follow_guide"] = g;
      break;
    }
    default:
      throw InputError(scenario.file, 0, 0, "an intervention of kind '" + to_string(iv.kind) + "' cannot be written");
  }
  if (!iv.note.empty()) item["note"] = iv.note;
  YAML::Emitter out;
  out << item;
  return out.c_str();
}

std::string scenario_yaml_with_interventions(const std::string& text, const std::vector<std::string>& items,
                                             const std::string& comment) {
  Scenario none;
  none.file = "<studio>";
  YAML::Node root = load(text, none);
  if (!items.empty()) {
    YAML::Node list = root["interventions"];
    if (!list || !list.IsSequence()) {
      root["interventions"] = YAML::Node(YAML::NodeType::Sequence);
      list = root["interventions"];
    }
    for (const std::string& i : items) list.push_back(YAML::Load(i));
  }
  std::string out;
  for (size_t a = 0, b; a < comment.size(); a = b + 1) {
    b = comment.find('\n', a);
    if (b == std::string::npos) b = comment.size();
    out += "# " + comment.substr(a, b - a) + "\n";
  }
  return out + emit(root);
}

}  // namespace manikin
