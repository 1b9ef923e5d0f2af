// `manikin evaluate`: plan, time, replay and score a scenario for each member.
#include "manikin/evaluate.hpp"

#include "manikin/anthropometry.hpp"
#include "manikin/manikin.hpp"
#include "manikin/render.hpp"
#include "manikin/study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

namespace manikin {
namespace {

constexpr double kGravity = 9.80665;

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// The gaze direction of the eyes at posture q (look tasks' motion measure).
Vec3 gaze_of(const KinematicModel& model, KinematicData& kin, int frame, const VecX& q) {
  forward_kinematics(model, kin, q);
  return kin.frames[static_cast<size_t>(frame)].R.col(0);
}

// The motion of one task as a timed trajectory: its waypoints of the joined path.
struct TaskMotion {
  int task = -1;
  TimedTrajectory trajectory;
  HandLoad load;
};

Timeline build_timeline(const Scenario& s, const CollisionModel& world, const PlanResult& plan,
                        std::vector<TaskMotion>& motions) {
  const EvaluationSpec& spec = s.evaluation;
  const KinematicModel& model = world.kinematics();
  const double dt = 0.02;
  Timeline tl;
  double t0 = 0.0;
  VecX q_last = plan.path.empty() ? s.start : plan.path.front();
  auto push = [&](double t, const VecX& q, const VecX& qd, const VecX& qdd, int task, const Vec3& force, int frame) {
    tl.time.push_back(t);
    tl.q.push_back(q);
    tl.qd.push_back(qd);
    tl.qdd.push_back(qdd);
    tl.task.push_back(task);
    tl.load.push_back(force.norm());
    tl.hand_force.push_back(force);
    tl.load_frame.push_back(frame);
  };
  const VecX zero = VecX::Zero(model.num_dof());
  push(0.0, q_last, zero, zero, 0,
       s.tasks.empty() || s.tasks.front().kind != Task::Kind::hold ? Vec3::Zero() : s.tasks.front().hand_force(),
       s.tasks.empty() ? model.end_effector() : s.tasks.front().goal.frame);
  KinematicData kin(model);
  for (size_t i = 0; i < s.tasks.size(); ++i) {
    const Task& t = s.tasks[i];
    tl.task_start.push_back(t0);
    const bool attempted = i < plan.tasks.size() && plan.tasks[i].attempted;
    if (!attempted) {
      tl.task_end.push_back(t0);
      continue;
    }
    const TaskOutcome& o = plan.tasks[i];
    const int frame = goal_frame(model, t.goal.frame);
    if (t.kind == Task::Kind::hold) {
      const int n = std::max(1, static_cast<int>(std::ceil(t.duration / dt)));
      for (int k = 1; k <= n; ++k) push(t0 + t.duration * k / n, q_last, zero, zero, static_cast<int>(i), t.hand_force(), frame);
      t0 += t.duration;
      tl.task_end.push_back(t0);
      continue;
    }
    // The task's part of the path, its staircase shortcut by straight collision-free moves
    // (unless the planner did that already: shortcut_path of its own answer is that answer).
    std::vector<VecX> waypoints(plan.path.begin() + o.first_waypoint, plan.path.begin() + o.last_waypoint + 1);
    if (!o.shortcut) waypoints = shortcut_path(world, waypoints);
    if (waypoints.size() < 2) {
      tl.task_end.push_back(t0);
      continue;
    }
    double duration = t.duration;
    if (!(duration > 0.0)) {
      if (t.kind == Task::Kind::look) {
        const Vec3 a = gaze_of(model, kin, frame, waypoints.front()), b = gaze_of(model, kin, frame, waypoints.back());
        duration = std::atan2(a.cross(b).norm(), a.dot(b)) / spec.gaze_speed;
      } else {
        duration = polyline_length(end_effector_trace(world, waypoints, frame, 0.01)) / spec.hand_speed;
      }
      duration = std::max(duration, spec.min_duration);
    }
    TimingOptions topt;
    topt.mode = TimingMode::rest_at_waypoints;  // stays on the (collision-free) straight moves
    topt.dt = dt;
    TaskMotion m;
    m.task = static_cast<int>(i);
    m.trajectory = time_path(waypoints, duration, topt);
    m.load.frame = frame;
    m.load.force = t.hand_force();
    for (size_t k = 1; k < m.trajectory.time.size(); ++k)
      push(t0 + m.trajectory.time[k], m.trajectory.q[k], m.trajectory.qd[k], m.trajectory.qdd[k], static_cast<int>(i),
           t.hand_force(), frame);
    motions.push_back(std::move(m));
    t0 += duration;
    q_last = waypoints.back();
    tl.task_end.push_back(t0);
  }
  return tl;
}

// Joint actions of the manikin's DOFs: (positive torque, negative torque). Legs are left
// out: the model's base is the pelvis, so a fixed-base inverse dynamics makes the legs hang
// from it, while in the world a seat or the floor carries them.
struct ActionPair {
  const char* dof;
  JointAction positive, negative;
};
const ActionPair kActions[] = {
    {"shoulder_flexion", JointAction::shoulder_flexion, JointAction::shoulder_extension},
    {"shoulder_abduction", JointAction::shoulder_abduction, JointAction::shoulder_adduction},
    {"elbow_flexion", JointAction::elbow_flexion, JointAction::elbow_extension},
    {"wrist_flexion", JointAction::wrist_flexion, JointAction::wrist_extension},
};

struct Channel {
  std::string name;
  int dof = -1;
  bool positive = true;
  JointAction action = JointAction::elbow_flexion;
};

std::vector<Channel> manikin_channels(const KinematicModel& model) {
  std::vector<Channel> out;
  auto add = [&](const std::string& dof_name, const std::string& prefix, JointAction pos, JointAction neg) {
    const int dof = model.dof_index(dof_name);
    if (dof < 0) return;
    // One action both ways (side bending): its two directions are named apart.
    const bool same = pos == neg;
    out.push_back({prefix + joint_action_name(pos) + (same ? "_left" : ""), dof, true, pos});
    out.push_back({prefix + joint_action_name(neg) + (same ? "_right" : ""), dof, false, neg});
  };
  for (const char* side : {"r_", "l_"})
    for (const ActionPair& a : kActions) add(std::string(side) + a.dof, side, a.positive, a.negative);
  add("lumbar_flexion", "", JointAction::trunk_flexion, JointAction::trunk_extension);
  // Side bending either way is one joint action (the same muscles mirrored); + bends to the
  // person's left.
  add("lumbar_lateral_bend", "", JointAction::trunk_lateral_bending, JointAction::trunk_lateral_bending);
  add("neck_flexion", "", JointAction::neck_flexion, JointAction::neck_extension);
  return out;
}

}  // namespace

Timeline plan_timeline(const Scenario& scenario, const CollisionModel& world, const PlanResult& plan) {
  std::vector<TaskMotion> motions;
  return build_timeline(scenario, world, plan, motions);
}

std::vector<std::string> fatigue_action_keys(const KinematicModel& model) {
  std::vector<std::string> out;
  for (int a = 0; a < kJointActionCount; ++a) out.push_back(joint_action_name(static_cast<JointAction>(a)));
  for (const Channel& c : manikin_channels(model)) out.push_back(c.name);
  return out;
}

namespace {

// ---- the stages of a member's evaluation ------------------------------------------------
// evaluate_member runs them in this order; each reads what the earlier ones wrote into the
// MemberReport. Warnings are appended in stage order.

// Who is evaluated: the manikin's stature and mass, the names of the degrees of freedom.
void describe_member(const Scenario& s, const std::string& label, MemberReport& r) {
  r.member = label;
  const KinematicModel& model = s.robot.model;
  if (s.manikin) {
    const Member m = member_from_description(s.manikin->member);
    r.stature = m.stature;
    r.mass = m.weight;
  }
  r.joints = model.dof_names();
}

// The member's plan (planned by plan_member with the population's) and its picture.
void plan_and_picture(const Scenario& s, const std::string& label, const CollisionModel& world, const MemberPlan& mp,
                      MemberReport& r) {
  r.plan = mp.plan;
  r.verdict = mp.plan.verdict;
  if (mp.planner != s.planner && !mp.start_collides)
    r.planner_note = "the scenario's planner (" + s.planner + ") fell short for this member; the motion evaluated is " +
                     mp.planner + "'s, as in the population table";
  if (!s.evaluation.pictures) return;
  SvgOptions so;
  so.title = s.name + " (" + label + ", " + r.plan.planner + ")";
  so.targets = scenario_targets(s, world, r.plan);
  r.picture_svg = render_svg(world, make_problem(s, world, first_reach_task(s)), r.plan, so);
  if (!r.plan.path.empty()) {
    PerspectiveOptions po;
    po.title = label + ": the end posture";
    po.targets = so.targets;
    r.perspective_svg = render_perspective_svg(world, r.plan.path.back(), po);
  }
}

// Joint torques along the timeline: MuJoCo's inverse dynamics with the hand load.
std::vector<VecX> joint_torques(const PhysicsModel& phys, PhysicsData& pdata, const Timeline& tl) {
  std::vector<VecX> torque;
  torque.reserve(tl.time.size());
  for (size_t k = 0; k < tl.time.size(); ++k) {
    HandLoad load;
    load.frame = tl.load_frame[k];
    load.force = tl.hand_force[k];
    torque.push_back(inverse_dynamics(phys, pdata, tl.q[k], tl.qd[k], tl.qdd[k], load));
  }
  return torque;
}

// The physical replay of each motion (the following hold simulated too): the largest tracking
// errors over the motions, every contact and MuJoCo warning, and (with link_bounds) the box
// each link swept.
ReplayResult replay_motions(const Scenario& s, const PhysicsModel& phys, PhysicsData& pdata,
                            const std::vector<TaskMotion>& motions, bool link_bounds) {
  ReplayResult summary;
  for (size_t m = 0; m < motions.size(); ++m) {
    ReplayOptions ro;
    ro.load = motions[m].load;
    ro.record = false;
    ro.link_bounds = link_bounds;
    const int next = motions[m].task + 1;
    if (next < static_cast<int>(s.tasks.size()) && s.tasks[static_cast<size_t>(next)].kind == Task::Kind::hold)
      ro.hold = std::min(2.0, s.tasks[static_cast<size_t>(next)].duration);
    const ReplayResult rr = replay(phys, pdata, motions[m].trajectory, ro);
    if (summary.link_bounds.size() != rr.link_bounds.size()) summary.link_bounds.resize(rr.link_bounds.size());
    for (size_t i = 0; i < rr.link_bounds.size(); ++i) summary.link_bounds[i].extend(rr.link_bounds[i]);
    summary.steps += rr.steps;
    summary.max_joint_error = std::max(summary.max_joint_error, rr.max_joint_error);
    summary.rms_joint_error = std::max(summary.rms_joint_error, rr.rms_joint_error);
    summary.max_hand_error = std::max(summary.max_hand_error, rr.max_hand_error);
    summary.rms_hand_error = std::max(summary.rms_hand_error, rr.rms_hand_error);
    for (const ReplayContact& c : rr.contacts) summary.contacts.push_back(c);
    for (const std::string& w : rr.warnings) summary.warnings.push_back(w);
  }
  return summary;
}

// The replay's model leaves out the triangle pieces of scene meshes (MjcfOptions::pieces_near)
// farther than this from the box each link sweeps along the planned timeline; the replayed
// motion must then stay within kReplayStay of those boxes, or it is replayed again with every
// piece. MuJoCo (margin 0) makes a contact only where geoms touch, so a piece left out, at
// least kReplayReach - kReplayStay from anywhere a link went, could not have touched it: the
// replay is the same, bit for bit, as with the whole scene (the pieces kept are in their
// order, and MuJoCo tests the world body's geoms in order).
constexpr double kReplayReach = 0.10;  // m
constexpr double kReplayStay = 0.05;   // m

bool has_triangle_pieces(const Scene& scene) {
  for (const Obstacle& o : scene.obstacles)
    if (written_as_triangles(o)) return true;
  return false;
}

// The boxes grown by `margin` (m) on every side; an empty box stays empty.
std::vector<Eigen::AlignedBox3d> grown(std::vector<Eigen::AlignedBox3d> boxes, double margin) {
  for (Eigen::AlignedBox3d& b : boxes)
    if (!b.isEmpty()) b = Eigen::AlignedBox3d(b.min() - Vec3::Constant(margin), b.max() + Vec3::Constant(margin));
  return boxes;
}

// Whether each link's replayed box lies inside its allowed box (a link that never moved: yes).
bool stayed_within(const std::vector<Eigen::AlignedBox3d>& replayed, const std::vector<Eigen::AlignedBox3d>& allowed) {
  if (replayed.size() != allowed.size()) return false;
  for (size_t i = 0; i < replayed.size(); ++i)
    if (!replayed[i].isEmpty() && !allowed[i].contains(replayed[i])) return false;
  return true;
}

// The load (N m) a joint action carries at each sample: the part of its DOF's torque in the
// action's direction.
std::vector<double> action_load(const Channel& c, const std::vector<VecX>& torque) {
  std::vector<double> load(torque.size());
  for (size_t k = 0; k < torque.size(); ++k) {
    const double tau = torque[k][c.dof];
    load[k] = c.positive ? std::max(tau, 0.0) : std::max(-tau, 0.0);
  }
  return load;
}

// A loaded joint action as a fatigue channel: its MVC (the scenario's, else default_mvc), the
// joint group's model parameters, then the scenario's by group, then by action (the action
// wins). Fills the channel's report; without an MVC, warns and gives nothing.
std::optional<FatigueChannel> loaded_channel(const Channel& c, const EvaluationSpec& spec, const Member& member,
                                             double peak, ChannelReport& rep, std::vector<std::string>& warnings) {
  rep.action = c.name;
  rep.peak_load = peak;
  FatigueChannel fc;
  fc.name = c.name;
  const std::string plain = joint_action_name(c.action);
  double mvc = 0.0;
  for (const auto& [key, value] : spec.mvc)
    if (key == plain || key == c.name) {
      mvc = value;
      rep.mvc_source = "the scenario (evaluation.fatigue.mvc." + key + ")";
    }
  if (mvc <= 0.0) {
    const MvcValue v = default_mvc(c.action, member);
    mvc = v.torque;
    rep.mvc_source = v.source;
  }
  if (mvc <= 0.0) {
    warnings.push_back("no MVC for " + c.name + " (peak load " + fmt(peak) + " N m): give evaluation.fatigue.mvc." +
                       plain + "; it is left out of the fatigue figures");
    return std::nullopt;
  }
  const FatigueChannel defaults = relative_channel(joint_group_name(joint_group_of(c.action)));
  fc.ma = defaults.ma;
  fc.tcc = defaults.tcc;
  const std::string group = joint_group_name(joint_group_of(c.action));
  const auto apply = [&](const std::vector<std::pair<std::string, double>>& given, double& into) {
    for (const auto& [key, value] : given)
      if (key == group) into = value;
    for (const auto& [key, value] : given)
      if (key == plain || key == c.name) into = value;
  };
  apply(spec.ma_k, fc.ma.k);
  apply(spec.ma_R, fc.ma.R);
  apply(spec.tcc_F, fc.tcc.F);
  apply(spec.tcc_R, fc.tcc.R);
  fc.mvc = mvc;
  fc.rest_fraction = spec.rest_fraction;
  rep.mvc = mvc;
  rep.ma_k = fc.ma.k;
  rep.peak_relative = peak / mvc;
  if (peak > mvc) warnings.push_back(c.name + " needs " + fmt(peak) + " N m, more than its MVC " + fmt(mvc) + " N m");
  return fc;
}

// Fatigue: one channel per loaded joint action, simulated over the timeline's torques.
void fatigue_channels(const Scenario& s, const Member& member, MemberReport& r) {
  const EvaluationSpec& spec = s.evaluation;
  const Timeline& tl = r.timeline;
  std::vector<FatigueChannel> channels;
  LoadHistory history;
  history.time = tl.time;
  for (const Channel& c : manikin_channels(s.robot.model)) {
    std::vector<double> load = action_load(c, r.torque);
    double peak = 0.0;
    for (double v : load) peak = std::max(peak, v);
    if (peak < 0.05) continue;  // N m: not loaded
    ChannelReport rep;
    const std::optional<FatigueChannel> fc = loaded_channel(c, spec, member, peak, rep, r.warnings);
    if (!fc) {
      r.missing_mvc.push_back(c.name + " (" + fmt(peak) + " N m)");
      continue;
    }
    channels.push_back(*fc);
    history.load.push_back(std::move(load));
    r.channels.push_back(rep);
  }
  if (channels.empty()) return;
  FatigueOptions fo;
  fo.model = fatigue_model_from_string(spec.fatigue_model);
  fo.interpolation = LoadInterpolation::linear;
  // simulate_fatigue needs loads within MVC: cap them, the warning above says so.
  for (size_t c = 0; c < channels.size(); ++c)
    for (double& v : history.load[c]) v = std::min(v, channels[c].mvc);
  r.fatigue = simulate_fatigue(channels, history, fo);
  for (size_t c = 0; c < channels.size(); ++c) {
    r.channels[c].endurance = r.fatigue.channels[c].endurance;
    const double f = std::min(r.channels[c].peak_relative, 1.0);
    if (f > 0.0) r.channels[c].endurance_at_peak = ma_endurance_time(f, r.channels[c].ma_k);
    double mn = 100.0;
    for (double v : r.fatigue.channels[c].remaining) mn = std::min(mn, 100.0 * v);
    r.channels[c].min_remaining = mn;
  }
}

// RULA over the timeline: the load score from the heaviest task load, muscle use from the
// longest hold.
RulaProfile rula_over_timeline(const Scenario& s, const Timeline& tl) {
  return rula_profile(s.robot.model, tl.q, tl.time, scenario_rula_task(s),
                      rula_posture_options(rula_variant_from_string(s.evaluation.rula_variant)));
}

// The component whose visibility is measured: the scenario's, else the obstacle nearest to the
// first look's target; "" when there is none.
std::string visibility_component(const Scenario& s) {
  std::string component = s.evaluation.visibility_component;
  if (component.empty())
    for (const Task& t : s.tasks)
      if (t.kind == Task::Kind::look) {
        component = nearest_obstacle(s.scene, t.goal.target);
        break;
      }
  return component;
}

// What measures a member's view of the component: the member's model on the design's shared
// visibility scene, this evaluation's workspace, the options (the scenario's cones, in rad)
// and the component's samples.
struct MemberVisibility {
  MemberVisibility(const Scenario& s, std::shared_ptr<const VisibilityScene> scene, std::string name)
      : model(s.robot, std::move(scene)), data(model), component(std::move(name)) {
    options.optimal_cone = s.evaluation.optimal_cone;
    options.acceptable_cone = s.evaluation.acceptable_cone;
    options.samples = s.evaluation.visibility_samples;
    target = target_from_obstacle(model, component, options.samples, options.seed);
  }
  VisibilityModel model;
  VisibilityData data;
  VisibilityOptions options;
  std::string component;
  VisibilityTarget target;
};

// Null when nothing is measured: no component, or a robot without eyes.
std::unique_ptr<MemberVisibility> member_visibility(const Scenario& s, const std::shared_ptr<const VisibilityScene>& scene) {
  const std::string component = visibility_component(s);
  const bool has_eyes = s.robot.model.frame_index("eyes") >= 0;
  if (component.empty() || !has_eyes) return nullptr;
  return std::make_unique<MemberVisibility>(s, scene, component);
}

// Visibility per frame of the timeline (up to about 150 frames).
void visibility_over_timeline(MemberVisibility& v, const Timeline& tl, MemberReport& r) {
  const size_t stride = std::max<size_t>(1, tl.time.size() / 150);
  for (size_t k = 0; k < tl.time.size(); k += stride) {
    const VisibilityResult res = visibility(v.model, v.data, tl.q[k], v.target, v.options);
    r.visibility_time.push_back(tl.time[k]);
    r.visibility_optimal.push_back(res.optimal_percent);
    r.visibility_acceptable.push_back(res.acceptable_percent);
  }
}

AccessibilityOptions accessibility_options(const EvaluationSpec& spec) {
  AccessibilityOptions ao;
  ao.step_factors = spec.step_factors;
  ao.escape_seeds = spec.escape_seeds;
  ao.rrt_seeds = spec.rrt_seeds;
  ao.distinct_distance = spec.distinct_distance;
  return ao;
}

// A hold's predicted endurance: Ma's MET of each loaded channel at the held posture's static
// torques; the smallest, and which channel gives it.
void hold_endurance(const Task& t, const VecX& q_end, const MemberReport& r, const KinematicModel& model,
                    const PhysicsModel& phys, PhysicsData& pdata, TaskReport& tr) {
  const VecX tau = gravity_torques(phys, pdata, q_end, HandLoad{t.goal.frame, Vec3::Zero(), t.hand_force(), 0.0});
  for (const ChannelReport& c : r.channels) {
    for (const Channel& ch : manikin_channels(model)) {
      if (ch.name != c.action) continue;
      const double load = ch.positive ? std::max(tau[ch.dof], 0.0) : std::max(-tau[ch.dof], 0.0);
      const double f = std::min(load / c.mvc, 1.0);
      if (f <= 0.0) continue;
      const double met = ma_endurance_time(f, c.ma_k);
      if (met < tr.hold_endurance) {
        tr.hold_endurance = met;
        tr.hold_limiting = c.action;
      }
    }
  }
}

// Task i: its outcome, visibility at the working posture, hold endurance, accessibility from
// its start posture, RULA maximum, and its warnings (appended to r.warnings).
// Where task i starts in the member's plan (its accessibility is counted from there).
const VecX& task_start_posture(const Scenario& s, const PlanResult& plan, size_t i) {
  const TaskOutcome* o = i < plan.tasks.size() ? &plan.tasks[i] : nullptr;
  return o ? plan.path[static_cast<size_t>(std::max(0, o->first_waypoint))] : s.start;
}

TaskReport task_report(const Scenario& s, size_t i, MemberReport& r, MemberVisibility* vis, const PhysicsModel& phys,
                       PhysicsData& pdata, AccessibilityResult access) {
  const EvaluationSpec& spec = s.evaluation;
  const Timeline& tl = r.timeline;
  const Task& t = s.tasks[i];
  TaskReport tr;
  tr.name = t.name;
  tr.kind = to_string(t.kind);
  const TaskOutcome* o = i < r.plan.tasks.size() ? &r.plan.tasks[i] : nullptr;
  tr.attempted = o && o->attempted;
  tr.reached = tr.attempted && o->status == PlanStatus::reached;
  if (o) tr.verdict = o->verdict;
  if (o) {
    tr.final_distance = o->final_distance;
    tr.final_angle = o->final_angle;
  }
  tr.start = i < tl.task_start.size() ? tl.task_start[i] : 0.0;
  tr.end = i < tl.task_end.size() ? tl.task_end[i] : tr.start;
  const VecX& q_end = tr.attempted ? r.plan.path[static_cast<size_t>(o->last_waypoint)] : s.start;
  if (vis && (t.kind == Task::Kind::look || !spec.visibility_component.empty()) && tr.attempted) {
    const VisibilityResult v = visibility(vis->model, vis->data, q_end, vis->target, vis->options);
    tr.visibility_optimal = v.optimal_percent;
    tr.visibility_acceptable = v.acceptable_percent;
    tr.visibility_component = vis->component;
  }
  if (t.kind == Task::Kind::hold && tr.attempted && s.manikin) {
    hold_endurance(t, q_end, r, s.robot.model, phys, pdata, tr);
    if (tr.hold_endurance < t.duration)
      r.warnings.push_back("task '" + t.name + "': the hold of " + fmt(t.duration) + " s exceeds the predicted endurance " +
                           fmt(tr.hold_endurance) + " s of " + tr.hold_limiting);
  }
  // Accessibility from the task's start posture (the population share: see evaluate()).
  tr.access = std::move(access);
  if (!r.rula.grand.empty())
    for (size_t k = 0; k < tl.time.size(); ++k)
      if (tl.task[k] == static_cast<int>(i)) tr.rula_max = std::max(tr.rula_max, r.rula.grand[k]);
  if (!r.reba.reba.empty())
    for (size_t k = 0; k < tl.time.size(); ++k)
      if (tl.task[k] == static_cast<int>(i)) tr.reba_max = std::max(tr.reba_max, r.reba.reba[k]);
  if (!tr.reached)
    r.warnings.push_back("task '" + t.name + "': " + verdict_label(tr.verdict.kind) + ": " + tr.verdict.reason);
  if (t.kind == Task::Kind::look && tr.visibility_optimal >= 0.0 && tr.visibility_optimal < 50.0)
    r.warnings.push_back("task '" + t.name + "': only " + fmt(tr.visibility_optimal) + " % of " + tr.visibility_component +
                         " is in the optimal cone at the working posture");
  return tr;
}

// The member's own warnings after the tasks': RULA, remaining force, contacts in the replay.
void member_warnings(MemberReport& r) {
  if (r.rula.max_action_level >= 3)
    r.warnings.push_back("RULA grand score " + std::to_string(r.rula.max_grand) + " (action level " +
                         std::to_string(r.rula.max_action_level) + ": " + rula_action_text(r.rula.max_action_level) +
                         ") at t = " + fmt(r.rula.time_of_max) + " s");
  if (!r.fatigue.time.empty() && r.fatigue.min_remaining_force < 50.0)
    r.warnings.push_back("remaining force F_R falls to " + fmt(r.fatigue.min_remaining_force) + " % at t = " +
                         fmt(r.fatigue.time_of_min) + " s");
  for (const ReplayContact& c : r.replay_summary.contacts)
    if (c.with_scene)
      r.warnings.push_back("replay: " + c.robot_geom + " touches " + c.other_geom + " (" + fmt(c.max_penetration * 1000.0) +
                           " mm) from t = " + fmt(c.first_time) + " s");
}

// One member, stage by stage, on the design's shared scene geometry (collision) and visibility
// scene. Runs in parallel with the other members: it writes only its own report and workspaces.
MemberReport evaluate_member(const Scenario& s, const std::string& label, const MemberPlan& mp,
                             const std::shared_ptr<const SceneGeometry>& scene,
                             const std::shared_ptr<const VisibilityScene>& visibility_scene, int threads) {
  MemberReport r;
  describe_member(s, label, r);
  const std::unique_ptr<CollisionModel> world_ptr = make_world(s, scene);
  const CollisionModel& world = *world_ptr;
  if (mp.start_collides) {
    // A row with its verdict, never dropped: every task says the start collides.
    r.plan = mp.plan;
    r.verdict = mp.plan.verdict;
    for (size_t i = 0; i < s.tasks.size(); ++i) {
      TaskReport tr;
      tr.name = s.tasks[i].name;
      tr.kind = to_string(s.tasks[i].kind);
      tr.verdict = r.verdict;
      r.tasks.push_back(std::move(tr));
    }
    r.warnings.push_back(r.verdict.reason);
    return r;
  }
  using clock = std::chrono::steady_clock;
  const auto ms_since = [](clock::time_point t) { return std::chrono::duration<double, std::milli>(clock::now() - t).count(); };
  auto t = clock::now();
  plan_and_picture(s, label, world, mp, r);
  r.stage_ms.push_back({"pictures", ms_since(t)});
  std::vector<std::pair<std::string, double>> motion_ms;  // the first branch's
  double access_ms = 0;

  // Two branches side by side: the motion's dynamics and ergonomics (timeline, MuJoCo, fatigue,
  // RULA, visibility), and the accessibility of each task, which needs only the plan (each task's
  // strategies in parallel again). Each writes only its own results.
  std::vector<AccessibilityResult> access(s.tasks.size());
  std::unique_ptr<PhysicsModel> phys;
  std::unique_ptr<PhysicsData> pdata;
  std::unique_ptr<MemberVisibility> vis;
  parallel_for(
      2,
      [&](size_t branch) {
        if (branch == 1) {
          const auto t_access = clock::now();
          AccessibilityOptions ao = accessibility_options(s.evaluation);
          ao.threads = threads;
          parallel_for(
              s.tasks.size(),
              [&](size_t i) { access[i] = evaluate_accessibility(s, i, task_start_posture(s, r.plan, i), ao, scene); },
              threads);
          access_ms = ms_since(t_access);
          return;
        }
        auto ts = clock::now();
        const auto stage = [&](const char* name) {
          motion_ms.push_back({name, ms_since(ts)});
          ts = clock::now();
        };
        std::vector<TaskMotion> motions;
        r.timeline = build_timeline(s, world, r.plan, motions);
        stage("timeline");
        // Without the replay only the inverse dynamics needs MuJoCo, and the obstacles do not
        // enter it: the robot alone, whose compiled model a study's design points share.
        // With the replay, the scene near the planned motion (kReplayReach above).
        const bool near_only = s.evaluation.replay && has_triangle_pieces(s.scene);
        std::vector<Eigen::AlignedBox3d> planned;  // each link's box along the timeline
        MjcfOptions mo;
        if (near_only) {
          planned = swept_link_bounds(s.robot, r.timeline.q);
          mo.pieces_near = grown(planned, kReplayReach);
        }
        phys = std::make_unique<PhysicsModel>(s.robot, s.evaluation.replay ? s.scene : Scene{}, mo);
        pdata = std::make_unique<PhysicsData>(*phys);
        stage("physics_model");
        r.torque = joint_torques(*phys, *pdata, r.timeline);
        stage("torques");
        if (s.evaluation.replay) {
          // The boxes the links swept only where the replay must show it stayed near the plan.
          r.replay_summary = replay_motions(s, *phys, *pdata, motions, near_only);
          if (near_only && !stayed_within(r.replay_summary.link_bounds, grown(planned, kReplayStay))) {
            // The replay strayed from the plan (a contact pushed it away): again, with every piece.
            phys = std::make_unique<PhysicsModel>(s.robot, s.scene);
            pdata = std::make_unique<PhysicsData>(*phys);
            r.replay_summary = replay_motions(s, *phys, *pdata, motions, false);
          }
        }
        stage("replay");
        if (s.manikin) {
          fatigue_channels(s, member_from_description(s.manikin->member), r);
          stage("fatigue");
          r.rula = rula_over_timeline(s, r.timeline);
          r.reba = reba_profile(s.robot.model, r.timeline.q, r.timeline.time, scenario_reba_task(s));
          stage("rula_reba");
        }
        // Visibility: the component of each look (or the scenario's), per frame and at the end.
        vis = member_visibility(s, visibility_scene);
        if (vis) visibility_over_timeline(*vis, r.timeline, r);
        stage("visibility");
      },
      threads);
  r.stage_ms.insert(r.stage_ms.end(), motion_ms.begin(), motion_ms.end());
  r.stage_ms.push_back({"accessibility", access_ms});
  t = clock::now();

  for (size_t i = 0; i < s.tasks.size(); ++i)
    r.tasks.push_back(task_report(s, i, r, vis.get(), *phys, *pdata, std::move(access[i])));
  member_warnings(r);
  r.stage_ms.push_back({"task_reports", ms_since(t)});
  return r;
}

// What RULA's and REBA's task scores read from a scenario: the heaviest load at the hand (N)
// and the longest hold (s).
std::pair<double, double> heaviest_load_and_longest_hold(const Scenario& s) {
  double max_load = 0.0, longest_hold = 0.0;
  for (const Task& t : s.tasks) {
    max_load = std::max(max_load, t.load);
    if (t.kind == Task::Kind::hold) longest_hold = std::max(longest_hold, t.duration);
  }
  return {max_load, longest_hold};
}

}  // namespace

RebaTask scenario_reba_task(const Scenario& s) {
  RebaTask rt;
  const auto [max_load, longest_hold] = heaviest_load_and_longest_hold(s);
  rt.load_kg = max_load / kGravity;
  rt.static_posture = longest_hold > 60.0;
  rt.sitting = s.stance == "sitting";
  const std::string& c = s.evaluation.reba_coupling;
  rt.coupling = c == "fair" ? RebaCoupling::fair : c == "poor" ? RebaCoupling::poor
              : c == "unacceptable" ? RebaCoupling::unacceptable : RebaCoupling::good;
  return rt;
}

bool member_reached_all(const MemberReport& m) {
  if (!m.verdict.reached() || m.tasks.empty()) return false;
  for (const TaskReport& t : m.tasks)
    if (!t.reached) return false;
  return true;
}

bool all_reached(const Evaluation& e) {
  for (const MemberReport& m : e.members)
    if (!member_reached_all(m)) return false;
  return !e.members.empty();
}

std::string scored_note(const MemberReport& m) {
  if (m.verdict.kind == VerdictKind::start_collides) return "nothing: the start posture collides";
  for (size_t i = 0; i < m.tasks.size(); ++i)
    if (!m.tasks[i].reached)
      return "up to where it stopped: task " + std::to_string(i + 1) + " '" + m.tasks[i].name + "' not reached (" +
             verdict_label(m.tasks[i].verdict.kind) + ")";
  return "the whole motion";
}

RulaTask scenario_rula_task(const Scenario& s) {
  RulaTask rt;
  const auto [max_load, longest_hold] = heaviest_load_and_longest_hold(s);
  rt.load_kg = max_load / kGravity;
  rt.pattern = longest_hold > 0.0 ? RulaLoadPattern::static_load : RulaLoadPattern::intermittent;
  rt.static_posture = longest_hold > 60.0;
  rt.sitting_well_supported = s.stance == "sitting";
  return rt;
}

namespace {

// What the timeline, the dynamics and the fatigue models can take, checked where they are used
// as well as where they are read (docs/scenario-format.md, "Ranges"): a scenario made in code
// passes no reader. Out of range is a bug of the caller.
void check_evaluation_ranges(const Scenario& s) {
  const auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("evaluate: " + what);
  };
  using R = EvaluationRanges;
  for (const Task& t : s.tasks) {
    need(t.duration >= 0.0 && t.duration <= R::max_duration, "task '" + t.name + "': a duration outside [0, 86400] s");
    need(t.load >= 0.0 && t.load <= R::max_load, "task '" + t.name + "': a load outside [0, 10 kN]");
  }
  const EvaluationSpec& e = s.evaluation;
  need(e.hand_speed >= R::min_hand_speed && e.hand_speed <= R::max_hand_speed, "hand_speed outside [0.01, 10] m/s");
  need(e.gaze_speed >= R::min_gaze_speed && e.gaze_speed <= R::max_gaze_speed, "gaze_speed outside [1, 1000] deg/s");
  need(e.min_duration > 0.0 && e.min_duration <= R::max_min_duration, "min_duration outside (0, 3600] s");
}

}  // namespace

Evaluation evaluate(const Scenario& scenario, const std::vector<std::string>& members_in, int threads,
                    const EvaluationProgress& progress) {
  check_evaluation_ranges(scenario);
  const auto t0 = std::chrono::steady_clock::now();
  Evaluation e;
  e.scenario = scenario.name;
  e.file = scenario.file;
  e.description = scenario.description;
  e.fatigue_model = scenario.evaluation.fatigue_model;
  std::vector<std::string> members = members_in.empty() ? scenario.evaluation.members : members_in;
  if (members.empty()) members.push_back(scenario.manikin ? scenario.manikin->member : std::string());
  if (!scenario.manikin && (members.size() > 1 || !members.front().empty()))
    throw InputError(scenario.file, 0, 0, "members can be evaluated only with the manikin (robot.preset: manikin)");
  // The scene's collision geometry once, for every member, strategy and thread; its
  // visibility geometry (Embree) once, for every member.
  const std::shared_ptr<const SceneGeometry> scene = make_scene_geometry(scenario.scene);
  const std::shared_ptr<const VisibilityScene> visibility_scene = make_visibility_scene(scenario.scene);
  const std::vector<std::string> population =
      scenario.evaluation.population.empty() ? default_population() : scenario.evaluation.population;
  // Every member's plan first, the evaluated members' and the population's together (one
  // plan per distinct member: an evaluated member who is also in the population is planned
  // once, so the two tables cannot disagree), in parallel; then the evaluated members'
  // motions are timed, replayed and scored, in parallel again. Every result lands in its own
  // slot, so the order and the numbers are those of a serial run.
  std::vector<std::string> to_plan;  // "" = the scenario's own member, unchanged
  std::vector<size_t> member_plan(members.size()), population_plan(scenario.manikin ? population.size() : 0);
  const auto slot = [&](const std::string& m) {
    const auto it = std::find(to_plan.begin(), to_plan.end(), m);
    if (it != to_plan.end()) return static_cast<size_t>(it - to_plan.begin());
    to_plan.push_back(m);
    return to_plan.size() - 1;
  };
  for (size_t m = 0; m < members.size(); ++m) member_plan[m] = slot(members[m]);
  for (size_t p = 0; p < population_plan.size(); ++p) population_plan[p] = slot(population[p]);
  std::vector<Scenario> scenarios(to_plan.size());
  std::vector<MemberPlan> plans(to_plan.size());
  std::vector<double> plan_ms(to_plan.size(), 0.0);
  // Progress: one step per member planned and per member scored.
  const size_t steps = to_plan.size() + members.size();
  std::atomic<size_t> done{0};
  const auto report = [&](bool finished, const std::string& what) {
    if (progress) progress(finished ? ++done : done.load(), steps, what);
  };
  parallel_for(to_plan.size(), [&](size_t k) {
    const std::string who = to_plan[k].empty() ? scenario.robot.name : to_plan[k];
    report(false, "planning " + who + "'s tasks");
    const auto tp = std::chrono::steady_clock::now();
    scenarios[k] = to_plan[k].empty() ? scenario : scenario_for_member(scenario, to_plan[k]);
    const std::unique_ptr<CollisionModel> world = make_world(scenarios[k], scene);
    plans[k] = plan_member(scenarios[k], *world, who);
    plan_ms[k] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tp).count();
    report(true, who + ": " + verdict_label(plans[k].plan.verdict.kind) + " (" + plans[k].planner + ")");
  }, threads);
  e.members.resize(members.size());
  parallel_for(members.size(), [&](size_t m) {
    const size_t k = member_plan[m];
    const std::string who = members[m].empty() ? scenarios[k].robot.name : members[m];
    report(false, "scoring " + who + ": replay, torques, fatigue, RULA, visibility, accessibility");
    e.members[m] = evaluate_member(scenarios[k], who, plans[k], scene, visibility_scene, threads);
    e.members[m].stage_ms.insert(e.members[m].stage_ms.begin(), {"plan", plan_ms[k]});
    report(true, "scored " + who);
  }, threads);
  // Who in the population gets there at all: the whole sequence planned for each member, from
  // the scenario's start, with its planner and then (if that was plain SOO and fell short)
  // with the automatic escape; a task counts as reached by a member when that member's plan
  // reaches it.
  if (scenario.manikin) {
    std::vector<std::vector<MemberAccess>> per_task(scenario.tasks.size());
    for (size_t k : population_plan) {
      const MemberPlan& p = plans[k];
      for (size_t i = 0; i < scenario.tasks.size(); ++i) {
        MemberAccess a;
        a.member = p.member;
        a.stature = p.stature;
        a.planner = p.planner;
        if (i < p.plan.tasks.size()) {
          a.verdict = p.plan.tasks[i].verdict;
          a.reached = p.plan.tasks[i].attempted && p.plan.tasks[i].status == PlanStatus::reached && p.plan.collision_free;
          a.final_distance = p.plan.tasks[i].final_distance;
        }
        per_task[i].push_back(a);
      }
    }
    for (MemberReport& r : e.members)
      for (size_t i = 0; i < r.tasks.size() && i < per_task.size(); ++i) {
        r.tasks[i].access.members = per_task[i];
        int n = 0;
        for (const MemberAccess& a : per_task[i]) n += a.reached;
        r.tasks[i].access.population_share = per_task[i].empty() ? 0.0 : static_cast<double>(n) / per_task[i].size();
      }
  }
  for (MemberReport& r : e.members)
    for (const TaskReport& t : r.tasks)
      if (!t.access.members.empty() && t.access.population_share < 1.0) {
        int n = 0;
        for (const MemberAccess& a : t.access.members) n += a.reached;
        r.warnings.push_back("task '" + t.name + "' is reached by " + std::to_string(n) + " of " +
                             std::to_string(t.access.members.size()) + " members of the population");
      }
  e.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace manikin
