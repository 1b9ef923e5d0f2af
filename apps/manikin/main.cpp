// The command-line program: a thin shell over the library.
//
//   manikin plan FILE [--step X] [--planner soo|soo-auto|rrtconnect] [--out DIR] [--json]
//                     [--intervene "{on_stall: 1, set_step: 0.06 rad}"]...
//   manikin pose FILE [--q v1,v2,...] [--json]
//   manikin --version
//
// Exit status: 0 reached (or a successful pose), 3 stalled, 4 iteration limit, 5 cancelled, 2 bad input
// (nothing is written), 1 internal error.
#include "manikin/anthropometry.hpp"
#include "manikin/evaluate.hpp"
#include "progress.hpp"
#include "manikin/fatigue.hpp"
#include "manikin/manikin.hpp"
#include "manikin/physics.hpp"
#include "manikin/render.hpp"
#include "manikin/result.hpp"
#include "manikin/output_folder.hpp"
#include "manikin/mjcf_export.hpp"
#include "manikin/opensim.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"
#include "manikin/mocap_mapping.hpp"
#include "manikin/text.hpp"
#include "manikin/studio.hpp"

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include <pthread.h>
#include <csignal>
#include <cstdlib>
#include <thread>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <sstream>

#ifndef MANIKIN_VERSION
#define MANIKIN_VERSION "0.1.0"
#endif

namespace fs = std::filesystem;
using namespace manikin;

namespace {

double length_factor(const Scenario& s) { return s.length_unit == "mm" ? 0.001 : s.length_unit == "cm" ? 0.01 : 1.0; }
double angle_factor(const Scenario& s) { return s.angle_unit == "deg" ? pi / 180.0 : 1.0; }

std::string num(double v, int precision = 3) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

// ---- manikin plan ------------------------------------------------------------------------

struct PlanArgs {
  std::string file, step, planner, out, objective, opensim_names;
  std::vector<std::string> intervene;
  bool json = false;
  std::optional<unsigned> seed;
};

// --seed: the random seed of the escape and of RRT-Connect (each derives its own streams).
void apply_seed(Scenario& s, const std::optional<unsigned>& seed) {
  if (!seed) return;
  s.escape.seed = *seed;
  s.rrt.seed = *seed;
}

// The output folder of a scenario: --out, or out/<scenario name> (OutputFolder checks it).
fs::path output_dir(const Scenario& s, const std::string& out) {
  return out.empty() ? fs::path("out") / s.name : fs::path(out);
}

// Writes the files into the folder and swaps it in (all new or all old); false (and a
// message) when that fails.
bool write_outputs(OutputFolder& folder, const std::vector<std::pair<std::string, std::string>>& files) {
  try {
    // The files side by side: each write ends with an fsync, which waits for the disk.
    std::vector<std::exception_ptr> failed(files.size());
    parallel_for(files.size(), [&](size_t i) {
      try {
        folder.write(files[i].first, files[i].second);
      } catch (...) {
        failed[i] = std::current_exception();
      }
    });
    for (const std::exception_ptr& f : failed)
      if (f) std::rethrow_exception(f);
    folder.commit();
  } catch (const std::exception& e) {
    std::cerr << "error: " << printable(e.what()) << "\n";
    return false;
  }
  return true;
}

// "DIR/" for the summary lines.
std::string shown(const fs::path& dir) {
  std::string where = dir.string();
  if (where.empty() || where.back() != '/') where += '/';
  return where;
}

int run_plan(const PlanArgs& a) {
  // Everything is read and checked before anything is written.
  Scenario s = load_scenario(a.file);
  if (!a.step.empty()) {
    double step = 0.0;
    try {
      step = parse_quantity(a.step, 1.0, true);
    } catch (const std::invalid_argument& e) {
      throw InputError("--step: " + std::string(e.what()));
    }
    if (!(step > 0.0)) throw InputError("--step must be positive, got '" + a.step + "'");
    if (!(step <= pi)) throw InputError("--step must be at most half a turn (3.14159 rad, 180 deg), got '" + a.step + "'");
    s.soo.step = step;
  }
  for (const std::string& text : a.intervene) s.interventions.push_back(parse_intervention(s, text, "--intervene"));
  apply_seed(s, a.seed);
  if (!a.objective.empty()) s.soo.objective = a.objective == "distance" ? SooObjective::distance : SooObjective::comfort;
  const std::string planner = a.planner.empty() ? s.planner : a.planner;
  const fs::path dir = output_dir(s, a.out);
  CollisionModel world(s.robot, s.scene, s.collision);
  check_scenario_world(s, world);
  OutputFolder folder(dir);  // locked and staged before the work: a bad --out costs nothing
  ProgressLine progress(s.name + ":", !a.json);
  RunOptions run;
  run.planner = planner;
  run.observer = [&](size_t task, const SooSnapshot& snap) {
    progress.update(task, s.tasks.size(),
                    "task " + std::to_string(task + 1) + " '" + s.tasks[task].name + "': iteration " +
                        std::to_string(snap.iteration) + ", " + std::to_string(snap.stalls) + " stalls, " +
                        num(snap.error.distance / length_factor(s)) + " " + s.length_unit + " from the target");
  };
  const PlanResult result = plan_scenario(s, world, run);
  progress.finish();

  const PlanProblem problem = make_problem(s, world, first_reach_task(s));
  SvgOptions svg_options;
  svg_options.title = s.name + " (" + result.planner + ")";
  svg_options.targets = scenario_targets(s, world, result);
  const nlohmann::json json = result_to_json(s, result);
  const std::string json_text = format_json(json);
  const std::string csv = trajectory_csv(s, result);
  const std::string svg = render_svg(world, problem, result, svg_options);
  std::vector<std::pair<std::string, std::string>> files = {
      {"result.json", json_text}, {"trajectory.csv", csv}, {"path.svg", svg}};
  if (!result.path.empty()) {
    // The motion as the evaluation times it, for OpenSim (docs/opensim.md).
    const Timeline tl = plan_timeline(s, world, result);
    const JointMotion motion{tl.time, tl.q};
    const OpenSimNames names = a.opensim_names == "rajagopal" ? OpenSimNames::rajagopal : OpenSimNames::manikin;
    files.emplace_back("motion.mot", mot_text(motion, s.robot.model, "Planned by manikin (" + result.planner + "): " + s.name,
                                              {}, names));
    std::optional<Member> member;
    if (s.manikin) member = member_from_description(s.manikin->member);
    files.emplace_back("markers.trc", markers_trc(motion, s.robot, member ? &*member : nullptr));
  }
  if (!s.robot.planar && !result.path.empty()) {
    // A spatial robot's end posture in perspective (a planar one's top view says it all).
    PerspectiveOptions po;
    po.title = s.name + ": the end posture (" + result.planner + ")";
    po.targets = svg_options.targets;
    files.emplace_back("perspective.svg", render_perspective_svg(world, result.path.back(), po));
  }

  if (!write_outputs(folder, files)) return 1;

  if (a.json) {
    std::cout << json_text;
  } else {
    const std::string where = shown(dir);
    const std::string status = result.status == PlanStatus::reached   ? "reached"
                               : result.status == PlanStatus::stalled ? "stalled"
                                                                      : "hit the iteration limit";
    std::cout << s.name << ": " << status << " after " << result.iterations << " iterations";
    if (s.tasks.size() == 1 && s.tasks.front().kind == Task::Kind::reach)
      std::cout << " at " << num(result.final_distance / length_factor(s)) << " " << s.length_unit << " from the target";
    else if (s.tasks.size() == 1 && s.tasks.front().kind == Task::Kind::look)
      std::cout << " with the gaze " << num(result.final_angle * 180.0 / pi) << " deg off the target";
    std::cout << " (" << result.stalls.size() << (result.stalls.size() == 1 ? " stall" : " stalls") << "), ";
    if (result.step > 0.0) std::cout << "step " << num(result.step) << " rad, ";
    std::cout << num(result.elapsed_ms) << " ms, " << (result.collision_free ? "collision-free" : "NOT collision-free")
              << " -> " << where << "\n";
    if (!result.verdict.reached()) {
      std::cout << "  " << verdict_label(result.verdict.kind) << ": " << result.verdict.reason << "\n";
      if (!result.verdict.advice.empty()) std::cout << "  try: " << result.verdict.advice << "\n";
    }
    if (s.tasks.size() > 1)
      for (size_t i = 0; i < result.tasks.size(); ++i) {
        const TaskOutcome& o = result.tasks[i];
        std::cout << "  task " << i + 1 << " " << o.name << ": ";
        if (!o.attempted) {
          std::cout << "not attempted\n";
          continue;
        }
        std::cout << to_string(o.status);
        if (o.kind == "reach") std::cout << ", " << num(o.final_distance / length_factor(s)) << " " << s.length_unit << " from the target";
        if (o.kind == "look" || s.tasks[i].goal.orientation != OrientationKind::none)
          std::cout << ", " << num(o.final_angle * 180.0 / pi) << " deg off";
        if (o.kind == "hold") std::cout << ", " << num(o.load) << " N for " << num(o.duration) << " s";
        else std::cout << ", " << o.iterations << " iterations, " << o.stalls << (o.stalls == 1 ? " stall" : " stalls");
        std::cout << "\n";
      }
  }
  return exit_status(result.status);
}

// ---- manikin pose ------------------------------------------------------------------------

struct PoseArgs {
  std::string file, q, member;
  bool json = false;
};

VecX parse_posture_option(const Scenario& s, const std::string& text) {
  const KinematicModel& model = s.robot.model;
  std::vector<std::string> parts;
  std::string cur;
  for (char c : text) {
    if (c == ',') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  const int dof = model.num_dof();
  if (static_cast<int>(parts.size()) != dof)
    throw InputError("--q has " + std::to_string(parts.size()) + (parts.size() == 1 ? " value" : " values") +
                     " but the robot has " + std::to_string(dof) + " joints (give them as v1,v2,...)");
  VecX q(dof);
  for (int k = 0; k < dof; ++k) {
    const bool revolute = model.joint(model.frame_of_dof(k)).type == JointType::revolute;
    try {
      q[k] = parse_quantity(parts[static_cast<size_t>(k)], revolute ? angle_factor(s) : length_factor(s), revolute);
    } catch (const std::invalid_argument& e) {
      throw InputError("--q: value " + std::to_string(k + 1) + " '" + parts[static_cast<size_t>(k)] + "': " + e.what());
    }
  }
  return q;
}

nlohmann::json pose_json(const Frame& f) {
  nlohmann::json rows = nlohmann::json::array();
  const Pose T = f.to_pose();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

void print_pose(std::ostream& os, const Frame& f, double lf) {
  const Pose T = f.to_pose();
  char line[160];
  for (int r = 0; r < 4; ++r) {
    const double t = r < 3 ? T(r, 3) / lf : 1.0;
    std::snprintf(line, sizeof line, "  [%10.6f %10.6f %10.6f %12.6f ]\n", T(r, 0), T(r, 1), T(r, 2), t);
    os << line;
  }
}

std::string type_name(JointType t) {
  return t == JointType::revolute ? "revolute" : t == JointType::prismatic ? "prismatic" : "fixed";
}

std::vector<std::pair<const char*, double>> member_segments(const SegmentLengths& L) {
  return {{"head", L.head}, {"trunk", L.trunk}, {"upper_arm", L.upper_arm}, {"forearm", L.forearm},
          {"hand", L.hand}, {"palm", L.palm}, {"thigh", L.thigh}, {"shank", L.shank}, {"foot", L.foot},
          {"shoulder_breadth", L.shoulder_breadth}, {"hip_width", L.hip_width},
          {"shoulder_height", L.shoulder_height}, {"hip_height", L.hip_height},
          {"knee_height", L.knee_height}, {"ankle_height", L.ankle_height}};
}

// The member's survey measures (beside the survey's P5/P50/P95 for the same sex), segment
// lengths and de Leva segment inertia, as a table in mm and kg.
void print_member_table(const Member& m) {
  const SegmentLengths L = segment_lengths(m);
  const std::vector<SegmentInertia> inertia = segment_inertia(m);
  const std::vector<std::pair<const char*, double>> segments = member_segments(L);
  std::cout << m.description << " (" << m.sex << "; ANSUR II, " << ansur_sample_size(m.sex) << " " << m.sex
            << " soldiers; lengths in mm, weight in kg)\n\n";
  std::printf("%-26s %9s   %8s %8s %8s\n", "measure", "member", "P5", "P50", "P95");
  for (int k = 0; k < kMeasureCount; ++k) {
    const auto id = static_cast<Measure>(k);
    const MeasureStats& st = ansur_stats(m.sex, id);
    const bool kg = std::string(measure_name(id)) == "weight";
    const double f = kg ? 1.0 : 1000.0;
    std::printf("%-26s %9.1f   %8.1f %8.1f %8.1f\n", measure_name(id), f * m.value(id), f * st.p5, f * st.p50, f * st.p95);
  }
  std::printf("\n%-26s %9s\n", "segment", "length");
  for (const auto& [name, v] : segments) std::printf("%-26s %9.1f\n", name, 1000.0 * v);
  std::printf("\n%-12s %9s %9s %9s   %s\n", "segment", "mass kg", "length", "COM", "radii of gyration (sag, trans, long)");
  for (const SegmentInertia& s : inertia)
    std::printf("%-12s %9.2f %9.1f %9.1f   %.1f, %.1f, %.1f\n", s.name.c_str(), s.mass, 1000 * s.length, 1000 * s.com,
                1000 * s.r_sagittal, 1000 * s.r_transverse, 1000 * s.r_longitudinal);
}

struct MemberArgs {
  std::string description;
  bool json = false;
};

// A population member's dimensions: the survey measures (with the survey's P5/P50/P95 for
// the same sex beside them), the segment lengths and the de Leva segment inertia.
int run_member(const MemberArgs& a) {
  const Member m = member_from_description(a.description);
  const SegmentLengths L = segment_lengths(m);
  const std::vector<SegmentInertia> inertia = segment_inertia(m);
  const std::vector<std::pair<const char*, double>> segments = member_segments(L);
  if (a.json) {
    nlohmann::json j;
    j["description"] = m.description;
    j["sex"] = m.sex;
    j["units"] = "SI: m, kg";
    for (int k = 0; k < kMeasureCount; ++k) j["measures"][measure_name(static_cast<Measure>(k))] = m.value(static_cast<Measure>(k));
    for (const auto& [name, v] : segments) j["segments"][name] = v;
    for (const SegmentInertia& s : inertia)
      j["inertia"][s.name] = {{"length", s.length}, {"mass", s.mass}, {"com", s.com},
                              {"radii_of_gyration", {s.r_sagittal, s.r_transverse, s.r_longitudinal}}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  print_member_table(m);
  return 0;
}


// The virtual human of a member description, as a scenario with no scene (mm and deg).
Scenario member_scenario(const std::string& description) {
  const Member m = member_from_description(description);
  Scenario s;
  s.name = "manikin " + m.description;
  s.file = "--member";
  s.robot = make_manikin(m);
  s.start = s.robot.neutral;
  s.length_unit = "mm";
  s.angle_unit = "deg";
  return s;
}

int run_pose(const PoseArgs& a) {
  if (a.file.empty() == a.member.empty())
    throw InputError("pose: give a scenario FILE or --member \"female P5\" (one of the two)");
  if (!a.member.empty() && !a.json) {
    // The member's dimensions first, then the frames of the manikin built from them.
    print_member_table(member_from_description(a.member));
    std::cout << "\n";
  }
  const Scenario s = a.member.empty() ? load_scenario(a.file) : member_scenario(a.member);
  const KinematicModel& model = s.robot.model;
  const VecX q = a.q.empty() ? s.start : parse_posture_option(s, a.q);
  if (!model.within_limits(q)) std::cerr << "warning: the posture is outside the joint limits\n";
  KinematicData data(model);
  forward_kinematics(model, data, q);
  const int ee = model.end_effector();
  const Frame base = Frame::from_pose(model.base());

  if (a.json) {
    nlohmann::json j;
    j["scenario"] = s.name;
    j["robot"] = s.robot.name;
    j["units"] = "SI: m, rad";
    nlohmann::json qj = nlohmann::json::array();
    for (int k = 0; k < q.size(); ++k) qj.push_back(q[k]);
    j["q"] = qj;
    nlohmann::json frames = nlohmann::json::array();
    frames.push_back({{"j", 0}, {"name", "base"}, {"type", "base"}, {"pose", pose_json(base)}});
    for (int i = 0; i < model.num_frames(); ++i) {
      const MdhJoint& J = model.joint(i);
      frames.push_back({{"j", i + 1},
                        {"name", J.name},
                        {"type", type_name(J.type)},
                        {"antecedent", J.antecedent + 1},
                        {"pose", pose_json(data.frames[static_cast<size_t>(i)])}});
    }
    j["frames"] = frames;
    const Frame& fe = data.frames[static_cast<size_t>(ee)];
    j["end_effector"] = {{"j", ee + 1},
                         {"name", model.joint(ee).name},
                         {"pose", pose_json(fe)},
                         {"position", {fe.p.x(), fe.p.y(), fe.p.z()}}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  const double lf = length_factor(s);
  std::ostream& os = std::cout;
  os << s.name << ": robot " << s.robot.name << ", " << model.num_dof() << " joints, q = [";
  for (int k = 0; k < q.size(); ++k) {
    const bool revolute = model.joint(model.frame_of_dof(k)).type == JointType::revolute;
    os << (k ? ", " : "") << num(q[k] / (revolute ? angle_factor(s) : lf), 6) << " "
       << (revolute ? s.angle_unit : s.length_unit);
  }
  os << "]\n";
  os << "world pose of each frame as a 4x4 matrix; translations in " << s.length_unit
     << " (the file's length unit)\n";
  os << "frame 0 'base'\n";
  print_pose(os, base, lf);
  for (int i = 0; i < model.num_frames(); ++i) {
    const MdhJoint& J = model.joint(i);
    os << "frame " << i + 1 << " '" << J.name << "' (" << type_name(J.type) << ", antecedent " << J.antecedent + 1
       << ")\n";
    print_pose(os, data.frames[static_cast<size_t>(i)], lf);
  }
  const Frame& fe = data.frames[static_cast<size_t>(ee)];
  os << "end effector: frame " << ee + 1 << " '" << model.joint(ee).name << "'\n";
  print_pose(os, fe, lf);
  char line[160];
  std::snprintf(line, sizeof line, "end effector position: %.6f %.6f %.6f %s\n", fe.p.x() / lf, fe.p.y() / lf,
                fe.p.z() / lf, s.length_unit.c_str());
  os << line;
  return 0;
}

// ---- manikin evaluate / export-mjcf -------------------------------------------------------

struct EvaluateArgs {
  std::string file, out, members;
  bool json = false;
  int threads = 0;
  std::optional<unsigned> seed;
};

int run_evaluate(const EvaluateArgs& a) {
  Scenario s = load_scenario(a.file);
  apply_seed(s, a.seed);
  std::vector<std::string> members;
  if (!a.members.empty()) {
    // "female P5; female P95" or "female P5, female P95". A description may hold commas of its
    // own ("female stature 1.62 m, weight 60 kg"), so a comma separates members only where
    // the next piece starts with a sex word; ';' always does.
    const auto starts_member = [](std::string piece) {
      piece.erase(0, piece.find_first_not_of(' '));
      const std::string word = lowercase(piece.substr(0, piece.find(' ')));
      return word == "female" || word == "male" || word == "woman" || word == "man" || word == "women" || word == "men";
    };
    std::vector<std::string> pieces;
    std::stringstream ss(a.members);
    std::string item;
    while (std::getline(ss, item, ';')) {
      std::stringstream cs(item);
      std::string part;
      bool first = true;
      while (std::getline(cs, part, ',')) {
        if (first || starts_member(part)) pieces.push_back(part);
        else pieces.back() += "," + part;
        first = false;
      }
    }
    for (std::string& p : pieces) {
      p.erase(0, p.find_first_not_of(' '));
      p.erase(p.find_last_not_of(' ') + 1);
      if (p.empty()) continue;
      member_from_description(p);  // a bad one is an InputError here, before any work
      members.push_back(p);
    }
  }
  const fs::path dir = output_dir(s, a.out);
  {
    CollisionModel world(s.robot, s.scene, s.collision);
    check_scenario_world(s, world);
  }
  OutputFolder folder(dir);
  ProgressLine progress(s.name + ":");
  const Evaluation e = evaluate(s, members, a.threads, [&](size_t done, size_t total, const std::string& what) {
    progress.update(done, total, what);
  });
  progress.finish();
  // evaluation.json and the report side by side (each reads only the evaluation)
  std::string json_text, html;
  parallel_for(
      2,
      [&](size_t i) {
        if (i == 0) json_text = format_json(evaluation_to_json(e));
        else html = evaluation_report_html(e);
      },
      a.threads);
  // Moved, not copied: the texts are megabytes, and fresh memory is what costs here.
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back("evaluation.json", std::move(json_text));
  files.emplace_back("report.html", std::move(html));
  if (!write_outputs(folder, files)) return 1;
  // 0: every member reached every task; 3: someone did not (the verdicts say who and why).
  const int status = all_reached(e) ? 0 : 3;
  if (a.json) {
    std::cout << files.front().second;
    return status;
  }
  const std::string where = shown(dir);
  std::cout << s.name << ": evaluated " << e.members.size() << (e.members.size() == 1 ? " member" : " members") << " in "
            << num(e.elapsed_ms / 1000.0) << " s -> " << where << "report.html\n";
  for (const MemberReport& m : e.members) {
    int reached = 0;
    for (const TaskReport& t : m.tasks) reached += t.reached;
    std::cout << "  " << m.member << ": ";
    if (m.verdict.kind == VerdictKind::start_collides) {
      std::cout << "start collides: " << m.verdict.reason << "\n";
      continue;
    }
    std::cout << reached << " of " << m.tasks.size() << " tasks reached";
    if (!m.verdict.reached()) std::cout << " (scored up to where it stopped)";
    std::cout << ", RULA max " << m.rula.max_grand << ", min F_R "
              << (m.fatigue.time.empty() ? std::string("-") : num(m.fatigue.min_remaining_force) + " %")
              << (m.missing_mvc.empty() ? "" : " (incomplete)") << ", " << m.warnings.size()
              << (m.warnings.size() == 1 ? " warning" : " warnings") << "\n";
    for (size_t i = 0; i < m.tasks.size(); ++i) {
      const TaskReport& t = m.tasks[i];
      if (t.reached || t.verdict.kind == VerdictKind::not_attempted) continue;
      std::cout << "    task " << i + 1 << " " << t.name << ": " << verdict_label(t.verdict.kind) << ": " << t.verdict.reason
                << "\n";
    }
  }
  return status;
}

struct ExportArgs {
  std::string file, out;
};

int run_export_mjcf(const ExportArgs& a) {
  const Scenario s = load_scenario(a.file);
  OutputFolder folder(output_dir(s, a.out));
  write_mjcf_files(s, folder.staging().string());
  folder.commit();
  std::cout << s.name << ": MuJoCo model -> " << (folder.dir() / "model.xml").string()
            << " (open it with MuJoCo's 'simulate' viewer)\n";
  return 0;
}

// ---- manikin fatigue ---------------------------------------------------------------------

struct FatigueArgs {
  std::string model = "ma", joint = "shoulder", duration;
  double load = -1.0;
  int points = 101;
  bool json = false;
};

int run_fatigue(const FatigueArgs& a) {
  const FatigueModel model = fatigue_model_from_string(a.model);
  if (!(a.load >= 0.0 && a.load <= 1.0))
    throw InputError("--load must be a fraction of MVC from 0 to 1 (0.4 is 40 % MVC), got " + num(a.load));
  double duration = 0.0;
  if (!a.duration.empty()) {
    // seconds, or with a unit: "90 s", "2 min"
    const std::string d = a.duration;
    size_t end = 0;
    double v = 0.0;
    try {
      v = std::stod(d, &end);
    } catch (const std::exception&) {
      throw InputError("--duration: expected a time in s (or \"2 min\"), got '" + d + "'");
    }
    std::string unit = d.substr(end);
    unit.erase(0, unit.find_first_not_of(' '));
    const double f = unit.empty() || unit == "s" ? 1.0 : unit == "min" ? 60.0 : unit == "h" ? 3600.0 : -1.0;
    if (f < 0.0 || !(v > 0.0) || !std::isfinite(v))
      throw InputError("--duration: expected a positive time in s, min or h, got '" + d + "'");
    duration = v * f;
  }
  if (a.points < 2 || a.points > 100000) throw InputError("--points must be from 2 to 100000, got " + std::to_string(a.points));
  const HoldCurve curve = simulate_hold(model, a.joint, a.load, duration, a.points);
  const std::string text = a.json ? hold_curve_json(curve) : hold_curve_text(curve);
  std::cout << text << (text.empty() || text.back() != '\n' ? "\n" : "");
  return 0;
}

}  // namespace

struct StudioArgs {
  std::string file;
  std::string host = "127.0.0.1";
  int port = 8421;
  bool open = false;
  std::string assets = MANIKIN_STUDIO_ASSETS;
  std::string mocap;    // udp://HOST:PORT
  std::string mapping;  // the live mapping (name or file)
};

// The studio until Ctrl-C (SIGINT) or SIGTERM: a thread waits for the signal and stops the
// server, so that the planner thread is cancelled and joined and nothing is left half-written.
int run_studio(const StudioArgs& a) {
  if (a.file.empty())
    throw InputError("manikin studio needs a scenario file, for example: manikin studio "
                     "examples/maintenance/housing-male-p50.yaml");
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);  // every thread made from here on too
  StudioSession session(a.file);
  StudioServerOptions opt;
  opt.host = a.host;
  opt.port = a.port;
  opt.assets = a.assets;
  if (!std::filesystem::exists(std::filesystem::path(a.assets) / "index.html"))
    std::cerr << "manikin studio: warning: the page is not built (no index.html in " << a.assets
              << "); run make, or give --assets DIR\n";
  opt.mocap_udp = a.mocap;
  if (!a.mapping.empty()) {
    if (a.mocap.empty()) throw InputError("--mapping is the live stream's marker mapping: give --mocap udp://HOST:PORT too");
    session.set_live_mapping(marker_mapping(a.mapping));
  }
  opt.on_mocap_listening = [](const std::string& url) {
    std::cout << "manikin studio: motion capture on " << url << " (marker datagrams, docs/mocap.md)" << std::endl;
  };
  opt.on_listening = [&](const std::string& url) {
    if (a.host != "127.0.0.1" && a.host != "::1")
      std::cerr << "manikin studio: warning: listening on " << a.host
                << " lets other machines drive this studio and read the files below " << session.folder() << "\n";
    std::cout << "manikin studio: " << url << std::endl;
    std::cout << "  " << session.scenario().name << " from " << a.file << "; Ctrl-C stops" << std::endl;
    if (a.open) {
      const std::string cmd = "xdg-open '" + url + "' >/dev/null 2>&1 &";
      if (std::system(cmd.c_str()) != 0) std::cerr << "manikin studio: could not open a browser; open " << url << "\n";
    }
  };
  StudioServer server(session, opt);
  std::thread watcher([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    server.stop();
  });
  try {
    server.run();
  } catch (...) {
    pthread_kill(watcher.native_handle(), SIGTERM);
    watcher.join();
    throw;
  }
  if (watcher.joinable()) {
    pthread_kill(watcher.native_handle(), SIGTERM);
    watcher.join();
  }
  std::cout << "manikin studio: stopped" << std::endl;
  return 0;
}

namespace {
std::vector<std::string>& saved_command_line() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

void set_command_line(int argc, char** argv) { saved_command_line().assign(argv, argv + argc); }
const std::vector<std::string>& command_line() { return saved_command_line(); }

int main(int argc, char** argv) {
  set_command_line(argc, argv);
  CLI::App app{"manikin: plans a robot's or a virtual human's reach in a scene and checks it"};
  app.set_version_flag("--version", std::string("manikin ") + MANIKIN_VERSION);
  app.require_subcommand(1);

  PlanArgs plan_args;
  CLI::App* plan = app.add_subcommand("plan", "plan the motion of a scenario and write result.json, "
                                              "trajectory.csv, path.svg, motion.mot and markers.trc");
  plan->add_option("FILE", plan_args.file, "scenario file (YAML)")->required();
  plan->add_option("--step", plan_args.step,
                   "SOO step: a number in rad, or with a unit (\"5 deg\", \"0.08 rad\")");
  plan->add_option("--planner", plan_args.planner, "planner: soo, soo-auto or rrtconnect")
      ->check(CLI::IsMember({"soo", "soo-auto", "rrtconnect"}));
  plan->add_option("--out", plan_args.out, "output folder (default out/<scenario name>)");
  plan->add_option("--intervene", plan_args.intervene,
                   "scripted intervention, as in the scenario's 'interventions' list: "
                   "\"{on_stall: 1, set_step: 0.06 rad}\" (repeatable)");
  plan->add_flag("--json", plan_args.json, "print result.json instead of the summary line");
  plan->add_option("--opensim-names", plan_args.opensim_names,
                   "coordinate names of motion.mot: manikin (the joints' own, the default) or rajagopal "
                   "(OpenSim's full-body model where a joint has one; docs/opensim.md)")
      ->check(CLI::IsMember({"manikin", "rajagopal"}));
  plan->add_option("--seed", plan_args.seed, "random seed of the escape (soo-auto) and of RRT-Connect (default: the scenario's)");
  plan->add_option("--objective", plan_args.objective,
                   "what SOO ranks by: comfort (distance plus discomfort, the default) or distance (the paper's rule)")
      ->check(CLI::IsMember({"comfort", "distance"}));

  PoseArgs pose_args;
  CLI::App* pose = app.add_subcommand("pose", "print the 4x4 pose of every frame and of the end effector");
  pose->add_option("FILE", pose_args.file, "scenario file (YAML)");
  pose->add_option("--member", pose_args.member,
                   "instead of a scenario: the virtual human of a population member, \"female P5\" "
                   "(see 'manikin member'); --q in deg");
  pose->add_option("--q", pose_args.q,
                   "posture v1,v2,... in the file's angle unit (length unit for prismatic joints); "
                   "default: the scenario's start");
  pose->add_flag("--json", pose_args.json, "print JSON in SI units (m, rad)");

  MemberArgs member_args;
  CLI::App* member = app.add_subcommand(
      "member", "print a population member's dimensions: \"female P5\", \"male P50\", "
                "\"female stature 1.62 m weight 60 kg\" (ANSUR II)");
  member->add_option("DESCRIPTION", member_args.description, "who: sex, then a stature percentile or measures")
      ->required();
  member->add_flag("--json", member_args.json, "print JSON in SI units (m, kg)");

  EvaluateArgs evaluate_args;
  CLI::App* evaluate_cmd = app.add_subcommand(
      "evaluate", "plan a scenario for each member, replay it in MuJoCo and score it (torques, fatigue, RULA, "
                  "visibility, accessibility): writes evaluation.json and report.html");
  evaluate_cmd->add_option("FILE", evaluate_args.file, "scenario file (YAML)")->required();
  evaluate_cmd->add_option("--out", evaluate_args.out, "output folder (default out/<scenario name>)");
  evaluate_cmd->add_option("--members", evaluate_args.members,
                           "members to evaluate, separated by ';' or ',': \"female P5; female P95\" (default: the "
                           "scenario's evaluation.members, or its own member)");
  evaluate_cmd->add_option("--threads", evaluate_args.threads,
                           "threads for members, the population and the accessibility strategies (default: all "
                           "cores; 1: one after another; the numbers are the same)")
      ->check(CLI::Range(0, 1024));
  evaluate_cmd->add_flag("--json", evaluate_args.json, "print evaluation.json instead of the summary");
  evaluate_cmd->add_option("--seed", evaluate_args.seed, "random seed of the escape and of RRT-Connect (default: the scenario's)");

  ExportArgs export_args;
  CLI::App* export_cmd = app.add_subcommand("export-mjcf", "write the scenario's robot and scene as a MuJoCo model (MJCF)");
  export_cmd->add_option("FILE", export_args.file, "scenario file (YAML)")->required();
  export_cmd->add_option("--out", export_args.out, "output folder (default out/<scenario name>)");

  FatigueArgs fatigue_args;
  CLI::App* fatigue = app.add_subcommand(
      "fatigue", "endurance time and capacity curve of a joint holding a constant relative load "
                 "(Ma's model or the three-compartment model)");
  fatigue->add_option("--model", fatigue_args.model, "ma (Ma et al. 2009) or 3cc (three-compartment)")
      ->check(CLI::IsMember({"ma", "3cc", "three-compartment"}));
  fatigue->add_option("--joint", fatigue_args.joint,
                      "joint group (shoulder, elbow, trunk, grip, knee, ankle, all) or joint action "
                      "(elbow_flexion, ...)");
  fatigue->add_option("--load", fatigue_args.load, "load as a fraction of MVC, 0..1 (0.4 = 40 % MVC)")->required();
  fatigue->add_option("--duration", fatigue_args.duration,
                      "span of the curve: s, or \"2 min\" (default 1.5 x the endurance time)");
  fatigue->add_option("--points", fatigue_args.points, "samples of the curve (default 101)");
  fatigue->add_flag("--json", fatigue_args.json, "print JSON (s, fractions of MVC, %)");

  StudioArgs studio_args;
  CLI::App* studio = app.add_subcommand(
      "studio", "serve the studio: the scenario in 3D in a browser, planning live, a person's help at a stall, "
                "scene edits, evaluation, save (docs/studio.md)");
  studio->add_option("FILE", studio_args.file, "scenario file (YAML)");
  studio->add_option("--port", studio_args.port, "TCP port (default 8421; 0: any free port)")->check(CLI::Range(0, 65535));
  studio->add_option("--host", studio_args.host, "address to listen on (default 127.0.0.1, this machine only)");
  studio->add_flag("--open", studio_args.open, "open the page in the default browser (xdg-open)");
  studio->add_option("--assets", studio_args.assets, "folder of the built page (default: the build's web/)");
  studio->add_option("--mocap", studio_args.mocap,
                     "listen for live marker frames (UDP datagrams, docs/mocap.md) that drive the manikin: "
                     "udp://127.0.0.1:9400 (port 0: any free port)");
  studio->add_option("--mapping", studio_args.mapping,
                     "the live stream's marker mapping: a shipped one (manikin mapping) or a file (default upper_body_13)");

  const Command extra[] = {add_retarget_command(app), add_mapping_command(app), add_stream_command(app),
                           add_study_command(app)};

  // An option given an empty value ("--step ''") is an error, never the default in disguise.
  const CLI::Validator not_empty(
      [](std::string& v) { return v.empty() ? std::string("an empty value (give one, or leave the option out)") : std::string(); },
      "", "not empty");
  std::function<void(CLI::App*)> check_values = [&](CLI::App* a) {
    for (CLI::Option* o : a->get_options())
      if (o->get_type_size() != 0) o->check(not_empty);
    for (CLI::App* sub : a->get_subcommands({})) check_values(sub);
  };
  check_values(&app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // The message may echo an argument: printed escaped (printable), like every error.
    std::ostringstream out, err;
    const int rc = app.exit(e, out, err);
    std::cout << out.str();
    std::cerr << printable(err.str());
    return rc == 0 ? 0 : 2;
  }

  try {
    if (*plan) return run_plan(plan_args);
    if (*pose) return run_pose(pose_args);
    if (*member) return run_member(member_args);
    if (*fatigue) return run_fatigue(fatigue_args);
    if (*evaluate_cmd) return run_evaluate(evaluate_args);
    if (*export_cmd) return run_export_mjcf(export_args);
    if (*studio) return run_studio(studio_args);
    for (const Command& c : extra)
      if (*c.app) return c.run();
  } catch (const InputError& e) {
    std::cerr << printable(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "manikin: internal error: " << printable(e.what()) << "\n";
    return 1;
  }
  return 1;
}
