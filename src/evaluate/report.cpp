// evaluation.json and report.html of `manikin evaluate`. The report is one self-contained
// HTML page (it opens offline, from a file): the plots are inline SVG (svg_line_chart).
#include "manikin/evaluate.hpp"
#include "manikin/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace manikin {
namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json vec_json(const VecX& v) {
  nlohmann::json a = nlohmann::json::array();
  a.get_ref<nlohmann::json::array_t&>().reserve(static_cast<size_t>(v.size()));
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

std::string esc(const std::string& s) { return xml_escape(s); }
std::string num(double v, int precision = 3) { return html_number(v, precision); }

// The report's charts: svg_line_chart (render.hpp).
struct Series {
  std::string name;
  std::vector<double> x, y;
  std::string colour;
  bool step = false;
  bool dashed = false;
};

std::string chart(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                  const std::vector<Series>& series, double ymin = NAN, double ymax = NAN,
                  const std::vector<std::pair<double, std::string>>& bands = {}) {
  std::vector<ChartSeries> cs;
  for (const Series& s : series) cs.push_back({s.name, s.x, s.y, s.colour, s.step, s.dashed});
  ChartOptions o;
  o.title = title;
  o.xlabel = xlabel;
  o.ylabel = ylabel;
  o.ymin = ymin;
  o.ymax = ymax;
  o.marks = bands;
  return svg_line_chart(cs, o);
}

// An endurance, the same way in every table: seconds (and minutes when long), or "unlimited"
// when the load never wears the capacity down to it.
std::string endurance_text(double seconds) {
  if (!std::isfinite(seconds)) return "unlimited";
  std::string t = num(seconds) + " s";
  if (seconds >= 120.0) t += " (" + num(seconds / 60.0) + " min)";
  return t;
}

// A verdict as a table cell: its label, coloured, and its reason under it.
std::string verdict_cell(const Verdict& v) {
  std::string cls = v.reached() ? "ok" : (v.kind == VerdictKind::not_attempted ? "na" : "fail");
  std::string out = "<td class=\"" + cls + "\"><b>" + esc(verdict_label(v.kind)) + "</b>";
  if (!v.reason.empty()) out += "<br><small>" + esc(v.reason) + "</small>";
  if (!v.advice.empty()) out += "<br><small><i>try: " + esc(v.advice) + "</i></small>";
  return out + "</td>";
}

std::string missing_text(const std::vector<std::string>& missing) {
  std::string t;
  for (size_t i = 0; i < missing.size(); ++i) t += (i ? ", " : "") + missing[i];
  return t;
}

std::vector<std::pair<double, std::string>> task_bands(const MemberReport& m) {
  std::vector<std::pair<double, std::string>> b;
  for (size_t i = 0; i < m.tasks.size(); ++i)
    if (m.tasks[i].attempted) b.emplace_back(m.tasks[i].start, std::to_string(i + 1));
  return b;
}

// Per-sample columns: one array per quantity, a value per timeline sample.
template <class Frame, class Get>
nlohmann::json column(const std::vector<Frame>& frames, Get get) {
  nlohmann::json a = nlohmann::json::array();
  a.get_ref<nlohmann::json::array_t&>().reserve(frames.size());
  for (const Frame& f : frames) a.push_back(get(f));
  return a;
}

// The angles both methods read (PostureAngles), per sample.
template <class Frame>
nlohmann::json angle_columns(const std::vector<Frame>& f) {
  nlohmann::json j;
  j["trunk_flexion_deg"] = column(f, [](const Frame& x) { return x.angles.trunk_flexion_deg; });
  j["trunk_side_bend_deg"] = column(f, [](const Frame& x) { return x.angles.trunk_side_bend_deg; });
  j["trunk_twist_deg"] = column(f, [](const Frame& x) { return x.angles.trunk_twist_deg; });
  j["neck_flexion_deg"] = column(f, [](const Frame& x) { return x.angles.neck_flexion_deg; });
  j["neck_side_bend_deg"] = column(f, [](const Frame& x) { return x.angles.neck_side_bend_deg; });
  j["neck_twist_deg"] = column(f, [](const Frame& x) { return x.angles.neck_twist_deg; });
  j["r_knee_flexion_deg"] = column(f, [](const Frame& x) { return x.angles.r_knee_flexion_deg; });
  j["l_knee_flexion_deg"] = column(f, [](const Frame& x) { return x.angles.l_knee_flexion_deg; });
  for (const bool right : {true, false}) {
    const auto arm = [right](const Frame& x) -> const ArmAngles& { return right ? x.angles.right : x.angles.left; };
    nlohmann::json a;
    a["upper_arm_sagittal_deg"] = column(f, [&](const Frame& x) { return arm(x).upper_arm_sagittal_deg; });
    a["upper_arm_elevation_deg"] = column(f, [&](const Frame& x) { return arm(x).upper_arm_elevation_deg; });
    a["upper_arm_abduction_deg"] = column(f, [&](const Frame& x) { return arm(x).upper_arm_abduction_deg; });
    a["shoulder_rotation_deg"] = column(f, [&](const Frame& x) { return arm(x).shoulder_rotation_deg; });
    a["elbow_flexion_deg"] = column(f, [&](const Frame& x) { return arm(x).elbow_flexion_deg; });
    a["forearm_rotation_deg"] = column(f, [&](const Frame& x) { return arm(x).forearm_rotation_deg; });
    a["wrist_flexion_deg"] = column(f, [&](const Frame& x) { return arm(x).wrist_flexion_deg; });
    a["wrist_deviation_deg"] = column(f, [&](const Frame& x) { return arm(x).wrist_deviation_deg; });
    j[right ? "right" : "left"] = std::move(a);
  }
  return j;
}

nlohmann::json rula_json(const RulaProfile& p) {
  nlohmann::json shares = nlohmann::json::array();
  for (double v : p.share_at_level) shares.push_back(v);
  nlohmann::json j = {{"method", "RULA, McAtamney & Corlett 1993"},
                      {"variant", p.variant},
                      {"grand", p.grand},
                      {"grand_right", p.grand_right},
                      {"grand_left", p.grand_left},
                      {"action_level", p.action_level},
                      {"max_grand", p.max_grand},
                      {"time_of_max", p.time_of_max},
                      {"max_action_level", p.max_action_level},
                      {"share_at_action_level", shares}};
  const std::vector<RulaAssessment>& f = p.frames;
  for (const bool right : {true, false}) {
    const auto sc = [right](const RulaAssessment& x) -> const RulaScores& {
      return right ? x.right.scores : x.left.scores;
    };
    nlohmann::json sj;
    sj["upper_arm"] = column(f, [&](const RulaAssessment& x) { return sc(x).upper_arm; });
    sj["lower_arm"] = column(f, [&](const RulaAssessment& x) { return sc(x).lower_arm; });
    sj["wrist"] = column(f, [&](const RulaAssessment& x) { return sc(x).wrist; });
    sj["wrist_twist"] = column(f, [&](const RulaAssessment& x) { return sc(x).wrist_twist; });
    sj["neck"] = column(f, [&](const RulaAssessment& x) { return sc(x).neck; });
    sj["trunk"] = column(f, [&](const RulaAssessment& x) { return sc(x).trunk; });
    sj["legs"] = column(f, [&](const RulaAssessment& x) { return sc(x).legs; });
    sj["A"] = column(f, [&](const RulaAssessment& x) { return sc(x).table_a; });
    sj["C"] = column(f, [&](const RulaAssessment& x) { return sc(x).score_c; });
    sj["B"] = column(f, [&](const RulaAssessment& x) { return sc(x).table_b; });
    sj["D"] = column(f, [&](const RulaAssessment& x) { return sc(x).score_d; });
    sj["grand"] = column(f, [&](const RulaAssessment& x) { return sc(x).grand; });
    j["scores"][right ? "right" : "left"] = std::move(sj);
  }
  j["angles"] = angle_columns(f);
  return j;
}

nlohmann::json reba_json(const RebaProfile& p) {
  nlohmann::json shares = nlohmann::json::array();
  for (double v : p.share_at_level) shares.push_back(v);
  nlohmann::json j = {{"method", "REBA, Hignett & McAtamney 2000"},
                      {"reba", p.reba},
                      {"reba_right", p.reba_right},
                      {"reba_left", p.reba_left},
                      {"action_level", p.action_level},
                      {"max_reba", p.max_reba},
                      {"time_of_max", p.time_of_max},
                      {"max_action_level", p.max_action_level},
                      {"share_at_action_level", shares}};
  const std::vector<RebaAssessment>& f = p.frames;
  for (const bool right : {true, false}) {
    const auto sc = [right](const RebaAssessment& x) -> const RebaScores& {
      return right ? x.right.scores : x.left.scores;
    };
    nlohmann::json sj;
    sj["trunk"] = column(f, [&](const RebaAssessment& x) { return sc(x).trunk; });
    sj["neck"] = column(f, [&](const RebaAssessment& x) { return sc(x).neck; });
    sj["legs"] = column(f, [&](const RebaAssessment& x) { return sc(x).legs; });
    sj["A"] = column(f, [&](const RebaAssessment& x) { return sc(x).score_a; });
    sj["upper_arm"] = column(f, [&](const RebaAssessment& x) { return sc(x).upper_arm; });
    sj["lower_arm"] = column(f, [&](const RebaAssessment& x) { return sc(x).lower_arm; });
    sj["wrist"] = column(f, [&](const RebaAssessment& x) { return sc(x).wrist; });
    sj["B"] = column(f, [&](const RebaAssessment& x) { return sc(x).score_b; });
    sj["C"] = column(f, [&](const RebaAssessment& x) { return sc(x).table_c; });
    sj["activity"] = column(f, [&](const RebaAssessment& x) { return sc(x).activity; });
    sj["reba"] = column(f, [&](const RebaAssessment& x) { return sc(x).reba; });
    j["scores"][right ? "right" : "left"] = std::move(sj);
  }
  j["angles"] = angle_columns(f);
  return j;
}

}  // namespace

nlohmann::json verdict_to_json(const Verdict& v) {
  nlohmann::json j;
  j["kind"] = to_string(v.kind);
  j["label"] = verdict_label(v.kind);
  j["reason"] = v.reason;
  j["advice"] = v.advice;
  j["final_distance"] = v.final_distance;
  j["free_distance"] = finite_or_null(v.free_distance);
  j["short_by"] = finite_or_null(v.short_by);
  j["obstacles"] = v.obstacles;
  j["parts"] = v.parts;
  j["free_goal_postures"] = v.free_goal_postures;
  return j;
}

nlohmann::json evaluation_to_json(const Evaluation& e) {
  nlohmann::json j;
  j["scenario"] = e.scenario;
  j["file"] = e.file;
  j["description"] = e.description;
  j["units"] = "SI: m, rad, s, N m; shares and F_R in %";
  j["fatigue_model"] = e.fatigue_model;
  j["elapsed_ms"] = e.elapsed_ms;
  nlohmann::json members = nlohmann::json::array();
  for (const MemberReport& m : e.members) {
    nlohmann::json mj;
    mj["member"] = m.member;
    mj["stature"] = m.stature;
    mj["mass"] = m.mass;
    mj["status"] = to_string(m.plan.status);
    mj["verdict"] = verdict_to_json(m.verdict);
    mj["reached_all"] = member_reached_all(m);
    mj["scored"] = scored_note(m);
    mj["planner"] = m.plan.planner;
    mj["planner_note"] = m.planner_note;
    mj["collision_free"] = m.plan.collision_free;
    mj["duration"] = m.timeline.time.empty() ? 0.0 : m.timeline.time.back();
    mj["warnings"] = m.warnings;
    nlohmann::json tasks = nlohmann::json::array();
    for (const TaskReport& t : m.tasks) {
      nlohmann::json tj;
      tj["name"] = t.name;
      tj["kind"] = t.kind;
      tj["attempted"] = t.attempted;
      tj["reached"] = t.reached;
      tj["verdict"] = verdict_to_json(t.verdict);
      tj["final_distance"] = t.final_distance;
      tj["final_angle"] = t.final_angle;
      tj["start"] = t.start;
      tj["end"] = t.end;
      tj["rula_max"] = t.rula_max;
      tj["reba_max"] = t.reba_max;
      tj["visibility"] = t.visibility_optimal < 0.0
                             ? nlohmann::json(nullptr)
                             : nlohmann::json{{"component", t.visibility_component},
                                              {"optimal_percent", t.visibility_optimal},
                                              {"acceptable_percent", t.visibility_acceptable}};
      if (t.kind == "hold") {
        tj["hold_endurance"] = finite_or_null(t.hold_endurance);
        tj["hold_limiting"] = t.hold_limiting;
      }
      nlohmann::json acc;
      acc["solutions"] = static_cast<int>(t.access.solutions.size());
      acc["reached"] = t.access.reached;
      acc["distinct"] = t.access.distinct;
      nlohmann::json sols = nlohmann::json::array();
      for (const AccessSolution& s : t.access.solutions)
        sols.push_back({{"strategy", s.strategy}, {"status", to_string(s.status)}, {"collision_free", s.collision_free},
                        {"final_distance", s.final_distance}, {"path_length", s.path_length},
                        {"cluster", s.cluster >= 0 ? nlohmann::json(s.cluster) : nlohmann::json(nullptr)}});
      acc["strategies"] = std::move(sols);
      nlohmann::json pop = nlohmann::json::array();
      for (const MemberAccess& a : t.access.members)
        pop.push_back({{"member", a.member}, {"stature", a.stature}, {"reached", a.reached}, {"planner", a.planner},
                       {"final_distance", a.final_distance}, {"verdict", to_string(a.verdict.kind)},
                       {"reason", a.verdict.reason}});
      acc["population"] = std::move(pop);
      acc["population_share"] = t.access.members.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.access.population_share);
      tj["accessibility"] = std::move(acc);
      tasks.push_back(std::move(tj));
    }
    mj["tasks"] = std::move(tasks);
    // Profiles over time.
    mj["time"] = m.timeline.time;
    mj["joints"] = m.joints;
    nlohmann::json torque = nlohmann::json::array();
    for (const VecX& t : m.torque) torque.push_back(vec_json(t));
    mj["torque"] = std::move(torque);
    nlohmann::json ch = nlohmann::json::array();
    for (size_t c = 0; c < m.channels.size(); ++c) {
      const ChannelReport& r = m.channels[c];
      nlohmann::json cj = {{"action", r.action}, {"mvc", r.mvc}, {"mvc_source", r.mvc_source}, {"peak_load", r.peak_load},
                           {"peak_relative", r.peak_relative}, {"min_remaining_percent", r.min_remaining},
                           {"endurance", finite_or_null(r.endurance)},
                           {"endurance_at_peak", finite_or_null(r.endurance_at_peak)}};
      if (c < m.fatigue.channels.size()) cj["capacity"] = m.fatigue.channels[c].capacity;
      ch.push_back(std::move(cj));
    }
    mj["fatigue"] = {{"channels", std::move(ch)},
                     {"complete", m.missing_mvc.empty()},
                     {"missing_mvc", m.missing_mvc},
                     {"remaining_force_percent", m.fatigue.remaining_force},
                     {"min_remaining_force_percent", m.fatigue.time.empty() ? nlohmann::json(nullptr)
                                                                              : nlohmann::json(m.fatigue.min_remaining_force)},
                     {"time_of_min", m.fatigue.time_of_min},
                     {"endurance", finite_or_null(m.fatigue.endurance)}};
    mj["rula"] = rula_json(m.rula);
    mj["reba"] = reba_json(m.reba);
    mj["visibility"] = {{"time", m.visibility_time},
                        {"optimal_percent", m.visibility_optimal},
                        {"acceptable_percent", m.visibility_acceptable}};
    nlohmann::json contacts = nlohmann::json::array();
    for (const ReplayContact& c : m.replay_summary.contacts)
      contacts.push_back({{"robot", c.robot_geom}, {"other", c.other_geom}, {"with_scene", c.with_scene},
                          {"first_time", c.first_time}, {"last_time", c.last_time}, {"max_penetration", c.max_penetration}});
    mj["replay"] = {{"max_joint_error", m.replay_summary.max_joint_error},
                    {"rms_joint_error", m.replay_summary.rms_joint_error},
                    {"max_hand_error", m.replay_summary.max_hand_error},
                    {"rms_hand_error", m.replay_summary.rms_hand_error},
                    {"contacts", std::move(contacts)},
                    {"warnings", m.replay_summary.warnings}};
    members.push_back(std::move(mj));
  }
  j["members"] = std::move(members);
  return j;
}

std::string evaluation_report_html(const Evaluation& e) {
  std::ostringstream o;
  o << "<!doctype html><html><head><meta charset=\"utf-8\"><title>manikin evaluation: " << esc(e.scenario) << "</title>"
    << "<style>body{font:14px sans-serif;margin:2em;max-width:1500px}table{border-collapse:collapse;margin:0.5em 0}"
       "td,th{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}th{background:#f3f3f3}"
       ".fail{background:#fde2e2}.ok{background:#e5f5e0}.inc{background:#fff1cc}.na{background:#eee;color:#666}.warn{color:#a00}h2{margin-top:2em;border-bottom:2px solid #ddd}"
       "svg.chart{margin:4px 8px 4px 0}.pic svg{max-width:100%;height:auto}</style></head><body>";
  o << "<h1>Ergonomic evaluation: " << esc(e.scenario) << "</h1><p>" << esc(e.description) << "<br><code>" << esc(e.file)
    << "</code> &middot; fatigue model " << esc(e.fatigue_model) << " &middot; computed in " << num(e.elapsed_ms / 1000.0)
    << " s</p>";

  // Who fails and why: every evaluated member, then the population, one verdict per task.
  o << "<h2>Who fails and why</h2><table><tr><th>member</th><th>scored</th>";
  const size_t ntasks = e.members.empty() ? 0 : e.members.front().tasks.size();
  for (size_t i = 0; i < ntasks; ++i) o << "<th>task " << i + 1 << ": " << esc(e.members.front().tasks[i].name) << "</th>";
  o << "</tr>";
  for (const MemberReport& m : e.members) {
    o << "<tr><td>" << esc(m.member) << " (evaluated)</td><td>" << esc(scored_note(m)) << "</td>";
    for (const TaskReport& t : m.tasks) o << verdict_cell(t.verdict);
    o << "</tr>";
  }
  if (ntasks > 0 && !e.members.front().tasks.front().access.members.empty()) {
    const MemberReport& first = e.members.front();
    for (size_t p = 0; p < first.tasks.front().access.members.size(); ++p) {
      o << "<tr><td>" << esc(first.tasks.front().access.members[p].member) << " (population)</td><td>&ndash;</td>";
      for (size_t i = 0; i < ntasks; ++i) {
        const std::vector<MemberAccess>& pop = first.tasks[i].access.members;
        if (p < pop.size()) o << verdict_cell(pop[p].verdict);
        else o << "<td>&ndash;</td>";
      }
      o << "</tr>";
    }
  }
  o << "</table><p>Verdicts (docs/evaluation.md): reached; out of reach (beyond the member's reach with the task's "
       "joints, nothing in the way); target inside an obstacle; blocked (reachable in free space, every posture at the "
       "target meets the scene); start collides; planner gave up (collision-free postures at the target exist, no "
       "advisor found the way). Every member is planned with the scenario's planner and, while that falls short, "
       "with the automatic help: soo-auto after plain SOO, then RRT-Connect for reaches to a position.</p>";

  // Summary: one row per member and task, flags where a criterion fails.
  o << "<h2>Summary</h2><table><tr><th>member</th><th>task</th><th>verdict</th><th>accessibility N</th>"
       "<th>population reaching</th><th>visibility (optimal / acceptable)</th><th>RULA max</th>"
       "<th>REBA max</th><th>min F<sub>R</sub></th><th>hold endurance</th></tr>";
  for (const MemberReport& m : e.members) {
    const double fr = m.fatigue.time.empty() ? NAN : m.fatigue.min_remaining_force;
    for (size_t i = 0; i < m.tasks.size(); ++i) {
      const TaskReport& t = m.tasks[i];
      auto cell = [&](bool ok, const std::string& text) {
        return std::string("<td class=\"") + (ok ? "ok" : "fail") + "\">" + text + "</td>";
      };
      o << "<tr><td>" << esc(m.member) << "</td><td>" << i + 1 << " " << esc(t.name) << "</td>";
      o << "<td class=\"" << (t.reached ? "ok" : "fail") << "\">" << esc(verdict_label(t.verdict.kind)) << "</td>";
      if (t.access.solutions.empty()) o << "<td>&ndash;</td>";
      else o << cell(t.access.distinct >= 1, std::to_string(t.access.distinct) + " of " + std::to_string(t.access.solutions.size()));
      if (t.access.members.empty()) o << "<td>&ndash;</td>";
      else {
        int n = 0;
        for (const MemberAccess& a : t.access.members) n += a.reached;
        o << cell(n == static_cast<int>(t.access.members.size()), std::to_string(n) + " of " + std::to_string(t.access.members.size()));
      }
      if (t.visibility_optimal < 0.0) o << "<td>&ndash;</td>";
      else o << cell(t.visibility_optimal >= 50.0, num(t.visibility_optimal) + " % / " + num(t.visibility_acceptable) + " %");
      o << (t.rula_max > 0 ? cell(t.rula_max <= 4, std::to_string(t.rula_max)) : "<td>&ndash;</td>");
      o << (t.reba_max > 0 ? cell(t.reba_max <= 3, std::to_string(t.reba_max)) : "<td>&ndash;</td>");
      if (!std::isfinite(fr)) o << "<td>&ndash;</td>";
      else if (!m.missing_mvc.empty())
        o << "<td class=\"inc\">" << num(fr) << " % <small>(incomplete: no MVC for " << esc(missing_text(m.missing_mvc))
          << ")</small></td>";
      else o << cell(fr >= 50.0, num(fr) + " %");
      if (t.kind == "hold" && t.attempted) {
        const double need = t.end - t.start;
        o << cell(t.hold_endurance >= need, endurance_text(t.hold_endurance) + " (hold " + num(need) + " s)");
      } else {
        o << "<td>&ndash;</td>";
      }
      o << "</tr>";
    }
  }
  o << "</table><p>Criteria (docs/evaluation.md): reached; at least one solution; every member of the population "
       "reaches; at least 50 % of the component in the optimal cone; RULA grand score at most 4 (action level 1-2); "
       "REBA score at most 3 (low risk); remaining force F<sub>R</sub> at least 50 % (amber: some loaded joint action has no MVC, so the figure leaves "
       "it out); a hold no longer than the predicted endurance. A member who does not reach is scored up to where it "
       "stopped.</p>";

  for (const MemberReport& m : e.members) {
    o << "<h2>" << esc(m.member) << "</h2><p>stature " << num(m.stature * 100.0, 4) << " cm, mass " << num(m.mass, 3)
      << " kg &middot; verdict <b>" << esc(verdict_label(m.verdict.kind)) << "</b>"
      << (m.verdict.reason.empty() ? std::string() : ": " + esc(m.verdict.reason)) << " &middot; scored: "
      << esc(scored_note(m)) << "</p>";
    if (m.verdict.kind == VerdictKind::start_collides) {
      o << "<p class=\"warn\">Nothing was planned for this member; try: " << esc(m.verdict.advice) << ".</p>";
      continue;
    }
    o << "<p>plan " << to_string(m.plan.status) << " (" << esc(m.plan.planner) << ", "
      << (m.plan.collision_free ? "collision-free" : "NOT collision-free") << ")"
      << (m.planner_note.empty() ? std::string() : " &middot; " + esc(m.planner_note)) << " &middot; motion "
      << num(m.timeline.time.empty() ? 0.0 : m.timeline.time.back()) << " s &middot; replay: max joint error "
      << num(m.replay_summary.max_joint_error * 180.0 / pi) << " deg, max hand error "
      << num(m.replay_summary.max_hand_error * 1000.0) << " mm, " << m.replay_summary.contacts.size() << " contacts</p>";
    if (!m.missing_mvc.empty())
      o << "<p class=\"warn\">The fatigue verdict is incomplete: no MVC for " << esc(missing_text(m.missing_mvc))
        << " (give evaluation.fatigue.mvc); the remaining force leaves them out.</p>";
    if (!m.warnings.empty()) {
      o << "<ul>";
      for (const std::string& w : m.warnings) o << "<li class=\"warn\">" << esc(w) << "</li>";
      o << "</ul>";
    }
    o << "<div class=\"pic\">" << m.picture_svg << "</div>";
    const auto bands = task_bands(m);
    if (!m.perspective_svg.empty()) o << "<div class=\"pic\">" << m.perspective_svg << "</div>";
    // F_R and the capacities, on an axis that shows the drop from 100 %; the joint action that
    // falls furthest drawn strongest and named first in the legend.
    if (!m.fatigue.time.empty()) {
      std::vector<ChartSeries> cs;
      cs.push_back({"F_R", m.fatigue.time, m.fatigue.remaining_force, "#000", false, false, false});
      double lowest = 100.0;
      for (double v : m.fatigue.remaining_force) lowest = std::min(lowest, v);
      size_t worst = 0;
      double worst_min = 101.0;
      for (size_t c = 0; c < m.channels.size() && c < m.fatigue.channels.size(); ++c) {
        std::vector<double> cap;
        for (double v : m.fatigue.channels[c].capacity) cap.push_back(100.0 * v / m.channels[c].mvc);
        double mn = 100.0;
        for (double v : cap) mn = std::min(mn, v);
        lowest = std::min(lowest, mn);
        if (mn < worst_min) {
          worst_min = mn;
          worst = cs.size();
        }
        cs.push_back({m.channels[c].action, m.fatigue.time, cap, "", false, true, false});
      }
      if (worst > 0) {
        cs[worst].emphasis = true;
        cs[worst].dashed = false;
      }
      const AxisRange ax = nice_axis_range(lowest, 100.0, 5, 1.0);
      ChartOptions co;
      co.title = "Fatigue: remaining force F_R and each joint action's capacity (% MVC)";
      co.xlabel = "time (s)";
      co.ylabel = "%";
      co.ymin = ax.lo;
      co.ymax = ax.hi;
      co.marks = bands;
      co.emphasis_note = "falls furthest";
      o << svg_line_chart(cs, co);
    }
    // torques of the loaded DOFs
    {
      std::vector<Series> s;
      const int n = m.torque.empty() ? 0 : static_cast<int>(m.torque.front().size());
      std::vector<std::pair<double, int>> peaks;
      for (int d = 0; d < n; ++d) {
        // the legs hang from the fixed pelvis in the model; a seat or the floor carries them
        const std::string& jn = m.joints[static_cast<size_t>(d)];
        if (jn.find("_hip_") != std::string::npos || jn.find("_knee_") != std::string::npos) continue;
        double p = 0.0;
        for (const VecX& t : m.torque) p = std::max(p, std::abs(t[d]));
        peaks.emplace_back(p, d);
      }
      std::sort(peaks.rbegin(), peaks.rend());
      for (size_t i = 0; i < peaks.size() && i < 6; ++i) {
        if (peaks[i].first < 0.05) break;
        std::vector<double> y;
        for (const VecX& t : m.torque) y.push_back(t[peaks[i].second]);
        s.push_back({m.joints[static_cast<size_t>(peaks[i].second)], m.timeline.time, y, "", false, false});
      }
      if (!s.empty()) o << chart("Joint torques (inverse dynamics, largest six; legs left out)", "time (s)", "N m", s, NAN, NAN, bands);
    }
    if (!m.rula.grand.empty()) {
      std::vector<double> g(m.rula.grand.begin(), m.rula.grand.end()), r(m.rula.grand_right.begin(), m.rula.grand_right.end()),
          l(m.rula.grand_left.begin(), m.rula.grand_left.end());
      o << chart("RULA grand score", "time (s)", "score", {{"worse side", m.rula.time, g, "#000", true, false},
                                                        {"right", m.rula.time, r, "", true, true},
                                                        {"left", m.rula.time, l, "", true, true}},
                 1.0, 7.0, bands);
      o << "<p>RULA (" << esc(m.rula.variant) << " reading): maximum " << m.rula.max_grand << " at t = "
        << num(m.rula.time_of_max) << " s (action level " << m.rula.max_action_level << "); share of time at action levels 1-4: ";
      for (int k = 0; k < 4; ++k) o << (k ? ", " : "") << num(100.0 * m.rula.share_at_level[static_cast<size_t>(k)]) << " %";
      o << ".";
      if (!m.rula.frames.empty()) {
        // The sub-scores at the worst sample, so the grand score can be checked by hand.
        size_t k = 0;
        for (size_t i = 0; i < m.rula.grand.size(); ++i)
          if (m.rula.grand[i] == m.rula.max_grand) { k = i; break; }
        const RulaAssessment& a = m.rula.frames[k];
        const RulaSide& sd = a.worse_side == "left" ? a.left : a.right;
        o << " At its maximum (" << esc(a.worse_side) << " side): upper arm " << sd.scores.upper_arm << ", lower arm "
          << sd.scores.lower_arm << ", wrist " << sd.scores.wrist << ", twist " << sd.scores.wrist_twist << " &rarr; A "
          << sd.scores.table_a << ", C " << sd.scores.score_c << "; neck " << sd.scores.neck << ", trunk " << sd.scores.trunk
          << ", legs " << sd.scores.legs << " &rarr; B " << sd.scores.table_b << ", D " << sd.scores.score_d << "; grand "
          << sd.scores.grand << " (upper arm " << num(sd.input.upper_arm_deg) << " deg, trunk " << num(sd.input.trunk_deg)
          << " deg, neck " << num(sd.input.neck_deg) << " deg).";
      }
      o << "</p>";
    }
    if (!m.reba.reba.empty()) {
      std::vector<double> g(m.reba.reba.begin(), m.reba.reba.end());
      o << "<p>REBA (Hignett &amp; McAtamney 2000): maximum " << m.reba.max_reba << " at t = " << num(m.reba.time_of_max)
        << " s (" << reba_risk_text(m.reba.max_action_level) << " risk, action " << reba_action_text(m.reba.max_action_level)
        << "); share of time at risk levels negligible / low / medium / high / very high: ";
      for (int k = 0; k < 5; ++k) o << (k ? ", " : "") << num(100.0 * m.reba.share_at_level[static_cast<size_t>(k)]) << " %";
      o << ".</p>";
    }
    if (!m.visibility_time.empty())
      o << chart("Visibility of the component", "time (s)", "% of its surface",
                 {{"optimal cone", m.visibility_time, m.visibility_optimal, "", false, false},
                  {"acceptable cone", m.visibility_time, m.visibility_acceptable, "", false, true}},
                 0.0, 100.0, bands);
    // channels table
    if (!m.channels.empty()) {
      o << "<table><tr><th>joint action</th><th>MVC (N m)</th><th>peak load (N m)</th><th>peak % MVC</th>"
           "<th>min remaining</th><th>endurance at the peak load</th><th>MVC source</th></tr>";
      for (const ChannelReport& c : m.channels)
        o << "<tr><td>" << esc(c.action) << "</td><td>" << num(c.mvc) << "</td><td>" << num(c.peak_load) << "</td><td>"
          << num(100.0 * c.peak_relative) << "</td><td>" << num(c.min_remaining) << " %</td><td>"
          << endurance_text(c.endurance_at_peak) << "</td><td>" << esc(c.mvc_source) << "</td></tr>";
      o << "</table>";
    }
    // accessibility detail
    for (size_t i = 0; i < m.tasks.size(); ++i) {
      const TaskReport& t = m.tasks[i];
      if (t.access.solutions.empty()) continue;
      o << "<details><summary>Accessibility of task " << i + 1 << " (" << esc(t.name) << "): N = " << t.access.distinct
        << " distinct of " << t.access.reached << " reaching solutions</summary><table><tr><th>strategy</th><th>status</th>"
        << "<th>hand path (m)</th><th>solution</th></tr>";
      for (const AccessSolution& s : t.access.solutions)
        o << "<tr><td>" << esc(s.strategy) << "</td><td>" << to_string(s.status) << (s.collision_free ? "" : " (collides)")
          << "</td><td>" << num(s.path_length) << "</td><td>" << (s.cluster >= 0 ? std::to_string(s.cluster + 1) : "&ndash;")
          << "</td></tr>";
      o << "</table>";
      if (!t.access.members.empty()) {
        o << "<table><tr><th>member</th><th>stature (cm)</th><th>verdict</th><th>planner</th></tr>";
        for (const MemberAccess& a : t.access.members)
          o << "<tr><td>" << esc(a.member) << "</td><td>" << num(a.stature * 100.0, 4) << "</td>" << verdict_cell(a.verdict)
            << "<td>" << esc(a.planner) << "</td></tr>";
        o << "</table>";
      }
      o << "</details>";
    }
  }
  o << "</body></html>\n";
  return o.str();
}

}  // namespace manikin
