// The ergonomic evaluation (evaluate.hpp): evaluate() with the GIL released, its result as
// the dict of evaluation.json and typed accessors for the cheap fields; RULA of one posture.
#include "bindings.hpp"

#include "manikin/anthropometry.hpp"
#include "manikin/evaluate.hpp"
#include "manikin/result.hpp"
#include "manikin/rula.hpp"
#include "manikin/scenario_file.hpp"

#include <stdexcept>

namespace manikin::py_bindings {

namespace {

py::dict rula_side(const RulaSide& s) {
  py::dict d;
  d["upper_arm"] = s.scores.upper_arm;
  d["lower_arm"] = s.scores.lower_arm;
  d["wrist"] = s.scores.wrist;
  d["wrist_twist"] = s.scores.wrist_twist;
  d["neck"] = s.scores.neck;
  d["trunk"] = s.scores.trunk;
  d["legs"] = s.scores.legs;
  d["grand"] = s.scores.grand;
  d["action_level"] = s.scores.action_level;
  return d;
}

}  // namespace

void bind_evaluate(py::module_& m) {
  py::class_<TaskReport>(m, "TaskReport", "One task of a member's evaluation.")
      .def_readonly("name", &TaskReport::name)
      .def_readonly("kind", &TaskReport::kind)
      .def_readonly("attempted", &TaskReport::attempted)
      .def_readonly("reached", &TaskReport::reached)
      .def_readonly("final_distance", &TaskReport::final_distance, "m")
      .def_readonly("final_angle", &TaskReport::final_angle, "rad")
      .def_readonly("start", &TaskReport::start, "s on the timeline")
      .def_readonly("end", &TaskReport::end, "s on the timeline")
      .def_readonly("visibility_optimal", &TaskReport::visibility_optimal, "% in the optimal cone (-1: not measured)")
      .def_readonly("visibility_acceptable", &TaskReport::visibility_acceptable, "% in the acceptable cone (-1: not measured)")
      .def_readonly("hold_endurance", &TaskReport::hold_endurance, "s (holds; inf: not limited)")
      .def_readonly("rula_max", &TaskReport::rula_max)
      .def_readonly("reba_max", &TaskReport::reba_max)
      .def_readonly("verdict", &TaskReport::verdict)
      .def("__repr__", [](const TaskReport& t) {
        return "<TaskReport '" + t.name + "' " + (t.reached ? "reached" : "not reached") + ">";
      });

  py::class_<MemberReport>(m, "MemberReport", "One member's evaluation (the cheap parts; to_dict has everything).")
      .def_readonly("member", &MemberReport::member)
      .def_readonly("stature", &MemberReport::stature, "m")
      .def_readonly("mass", &MemberReport::mass, "kg")
      .def_readonly("plan", &MemberReport::plan, "The PlanResult.")
      .def_readonly("verdict", &MemberReport::verdict)
      .def_readonly("planner_note", &MemberReport::planner_note)
      .def_readonly("joints", &MemberReport::joints, "DOF names.")
      .def_property_readonly("time", [](const MemberReport& r) { return r.timeline.time; }, "The timeline (s).")
      .def_property_readonly("torque", [](const MemberReport& r) {
        return rows_of(r.torque, static_cast<int>(r.joints.size()));
      }, "Joint torques per sample (k x num_dof, N m).")
      .def_property_readonly("rula_max", [](const MemberReport& r) { return r.rula.max_grand; }, "RULA's highest grand score.")
      .def_property_readonly("reba_max", [](const MemberReport& r) { return r.reba.max_reba; }, "REBA's highest score.")
      .def_property_readonly("min_remaining_force", [](const MemberReport& r) { return r.fatigue.min_remaining_force; },
                             "The remaining-force index's minimum (%).")
      .def_readonly("tasks", &MemberReport::tasks, "One TaskReport per task.")
      .def_readonly("warnings", &MemberReport::warnings)
      .def_property_readonly("reached_all", &member_reached_all, "Whether the member reached every task.")
      .def("__repr__", [](const MemberReport& r) { return "<MemberReport '" + r.member + "'>"; });

  py::class_<Evaluation>(m, "Evaluation", "What manikin evaluate computes; to_dict() is evaluation.json.")
      .def_readonly("scenario", &Evaluation::scenario)
      .def_readonly("file", &Evaluation::file)
      .def_readonly("fatigue_model", &Evaluation::fatigue_model)
      .def_readonly("members", &Evaluation::members, "One MemberReport per evaluated member.")
      .def_readonly("elapsed_ms", &Evaluation::elapsed_ms)
      .def_property_readonly("all_reached", &all_reached, "Whether every member reached every task.")
      .def("to_dict", [](const Evaluation& e) { return json_to_python(evaluation_to_json(e)); },
           "evaluation.json as a dict (SI units: m, rad, s, N m, %).")
      .def("to_json", [](const Evaluation& e) { return format_json(evaluation_to_json(e)); },
           "evaluation.json's text, as manikin evaluate writes it.")
      .def("report_html", [](const Evaluation& e) { return evaluation_report_html(e); },
           "report.html: one self-contained page.")
      .def("__repr__", [](const Evaluation& e) {
        return "<Evaluation '" + e.scenario + "': " + std::to_string(e.members.size()) + " members>";
      });

  m.def(
      "evaluate",
      [](const Scenario& scenario, const std::vector<std::string>& members, int threads) {
        if (threads < 0) throw std::invalid_argument("threads must not be negative (0: all cores)");
        py::gil_scoped_release release;
        for (const std::string& d : members) member_from_description(d);  // a bad one fails before any work
        {
          CollisionModel world(scenario.robot, scenario.scene, scenario.collision);
          check_scenario_world(scenario, world);
        }
        return evaluate(scenario, members, threads);
      },
      py::arg("scenario"), py::arg("members") = std::vector<std::string>{}, py::arg("threads") = 0,
      "manikin evaluate: every member of the scenario's evaluation (or `members`, descriptions) "
      "planned, timed, replayed in MuJoCo and scored (torques, fatigue, RULA, REBA, visibility, "
      "accessibility), in parallel on `threads` (0: all cores; the same numbers either way). The "
      "GIL is released. Returns an Evaluation; .to_dict() is evaluation.json.");

  m.def(
      "rula_from_posture",
      [](const Scenario& scenario, const VecX& q) {
        check_size(q, scenario.robot.model.num_dof(), "q");
        if (!scenario.manikin) throw std::invalid_argument("RULA needs the manikin");
        const RulaAssessment a = rula_from_posture(scenario.robot.model, q, scenario_rula_task(scenario),
                                                   rula_posture_options(rula_variant_from_string(scenario.evaluation.rula_variant)));
        py::dict d;
        d["grand"] = a.grand;
        d["action_level"] = a.action_level;
        d["worse_side"] = a.worse_side;
        d["right"] = rula_side(a.right);
        d["left"] = rula_side(a.left);
        return d;
      },
      py::arg("scenario"), py::arg("q"),
      "RULA of the scenario's manikin at posture q, with the scenario's task (load, holds, seated) and "
      "variant: a dict {grand, action_level, worse_side, right: {...}, left: {...}} of scores.");

  m.def("evaluation_to_json", [](const Evaluation& e) { return json_to_python(evaluation_to_json(e)); },
        py::arg("evaluation"), "evaluation.json as a dict.");
}

}  // namespace manikin::py_bindings
