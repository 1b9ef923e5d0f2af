// The ergonomic evaluation of a scenario (`manikin evaluate`): for each member, plan the
// tasks, time the motion, replay it in MuJoCo, and score it: joint torques (inverse
// dynamics with gravity and the hand load), muscle fatigue and the remaining-force index,
// RULA over time, visibility of the looked-at component, accessibility (distinct solutions
// and the share of a population that reaches). docs/evaluation.md defines every criterion.
#pragma once

#include "manikin/accessibility.hpp"
#include "manikin/fatigue.hpp"
#include "manikin/physics.hpp"
#include "manikin/reba.hpp"
#include "manikin/rula.hpp"
#include "manikin/scenario.hpp"
#include "manikin/visibility.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace manikin {

// The whole timed motion of a member: every task's part, one sample every dt.
struct Timeline {
  std::vector<double> time;           // s
  std::vector<VecX> q, qd, qdd;
  std::vector<int> task;              // index of the task each sample belongs to
  std::vector<double> load;           // N at the hand (the force's magnitude)
  std::vector<Vec3> hand_force;       // N, world: what acts on the hand (Task::hand_force)
  std::vector<int> load_frame;        // the frame the load acts on
  std::vector<double> task_start, task_end;  // s, per task (equal when not attempted)
};

// The plan as the evaluation times it (every task's part shortcut and timed by the scenario's
// hand speed or duration, holds held, one sample every 20 ms): what `manikin plan` writes as
// OpenSim's motion.mot and markers.trc.
Timeline plan_timeline(const Scenario& scenario, const CollisionModel& world, const PlanResult& plan);

struct ChannelReport {
  std::string action;                 // e.g. "r_shoulder_flexion"
  std::string mvc_source;
  double mvc = 0.0;                   // N m
  double ma_k = 0.0;                  // 1/s, Ma's fatigue rate used
  double peak_load = 0.0;             // N m
  double peak_relative = 0.0;         // peak load / MVC
  double min_remaining = 100.0;       // %, of this channel
  double endurance = kInfinity;       // s on the timeline's clock: when the capacity falls to
                                      // the load (infinite: not within the motion)
  double endurance_at_peak = kInfinity;  // s: Ma's MET were the peak load held (finite when
                                         // loaded); the figure the report calls endurance
};

struct TaskReport {
  std::string name, kind;
  bool attempted = false;
  bool reached = false;
  double final_distance = 0.0, final_angle = 0.0;
  double start = 0.0, end = 0.0;      // s on the timeline
  // Visibility at the working posture (end of the task); -1 when not measured.
  double visibility_optimal = -1.0, visibility_acceptable = -1.0;
  std::string visibility_component;
  // Holds: predicted endurance of the held posture (Ma's MET of the most loaded channel).
  double hold_endurance = kInfinity;
  std::string hold_limiting;
  AccessibilityResult access;
  int rula_max = 0;
  int reba_max = 0;
  Verdict verdict;                    // reached, or why not (verdict.hpp)
};

struct MemberReport {
  std::string member;
  double stature = 0.0, mass = 0.0;
  PlanResult plan;
  Verdict verdict;                               // the plan's: the first task not reached
  std::string planner_note;                      // e.g. soo-auto after plain SOO stalled
  Timeline timeline;
  std::vector<std::string> joints;               // DOF names
  std::vector<VecX> torque;                      // per sample (N m)
  std::vector<ChannelReport> channels;
  // Loaded joint actions left out of fatigue for want of an MVC ("trunk_flexion (37 N m)"):
  // when not empty, the fatigue verdict is incomplete and says so.
  std::vector<std::string> missing_mvc;
  FatigueResult fatigue;
  RulaProfile rula;                              // the scenario's variant (published by default)
  RebaProfile reba;
  std::vector<double> visibility_time, visibility_optimal, visibility_acceptable;  // per frame, %
  ReplayResult replay_summary;                   // tracking errors (max over tasks), contacts
  std::vector<TaskReport> tasks;
  std::vector<std::string> warnings;
  std::string picture_svg;                       // the path picture
  std::string perspective_svg;                   // the end posture in perspective
  // Where the member's time went (ms, wall clock), stage by stage: plan, pictures, timeline,
  // physics_model (MuJoCo's model compiled), torques, replay, fatigue, rula_reba, visibility,
  // accessibility (beside the others, on its own branch). For benchmarks (bench_study).
  std::vector<std::pair<std::string, double>> stage_ms;
};

struct Evaluation {
  std::string scenario, file, description;
  std::string fatigue_model;
  std::vector<MemberReport> members;
  double elapsed_ms = 0.0;
};

// Evaluates the scenario for its evaluation.members (or its own member). `members` overrides
// that list when not empty. Throws InputError on bad input.
// Members, the population and the accessibility strategies run in parallel on at most
// `threads` threads (0: all cores; 1: serially); the numbers are the same either way.
// Every member is planned as the population is (plan_member); a member whose start collides
// is a report with that verdict and nothing else. `progress` (may be empty) is called, from
// the worker threads (serialise it), as each member's planning and scoring starts and ends:
// (steps done, steps in all, what is happening).
using EvaluationProgress = std::function<void(size_t done, size_t total, const std::string& what)>;
Evaluation evaluate(const Scenario& scenario, const std::vector<std::string>& members = {}, int threads = 0,
                    const EvaluationProgress& progress = {});

// The names evaluation.fatigue's maps accept for a joint action: every action's plain name
// ("shoulder_flexion") and, on a manikin, its channels' names ("r_shoulder_flexion").
std::vector<std::string> fatigue_action_keys(const KinematicModel& model);

// Whether every member reached every task (what `manikin evaluate`'s exit status says).
bool all_reached(const Evaluation& e);
bool member_reached_all(const MemberReport& m);
// What the member's scores cover, for the summaries: "the whole motion", or "up to where it
// stopped: task 2 'reach handle' not reached (blocked)", or "nothing: the start collides".
std::string scored_note(const MemberReport& m);

// The RULA task of a scenario as the evaluation scores it: the load score from its heaviest
// task load, the muscle use from its longest hold, seated support when it is seated.
RulaTask scenario_rula_task(const Scenario& scenario);
// The REBA task likewise: the heaviest load, static when a hold is longer than a minute, the
// scenario's coupling, seated when it is seated.
RebaTask scenario_reba_task(const Scenario& scenario);

// A verdict (verdict.hpp) as JSON: kind, label, reason, advice and what it measured (m);
// result.json and evaluation.json both write it so.
nlohmann::json verdict_to_json(const Verdict& v);

// evaluation.json (SI units: m, rad, s, N m, %).
nlohmann::json evaluation_to_json(const Evaluation& e);
// report.html: one self-contained page (inline SVG plots and pictures).
std::string evaluation_report_html(const Evaluation& e);

}  // namespace manikin
