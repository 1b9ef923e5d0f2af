// Scenarios and planning: load a scenario, swap its member, build its world; interventions
// constructible from Python; an advisor written in Python (PyAdvisor, the GIL taken to call
// it); plan_scenario with the GIL released; the plan's result (scenario.hpp, study.hpp,
// plan.hpp, advisor.hpp, result.hpp).
#include "bindings.hpp"

#include "manikin/advisor.hpp"
#include "manikin/result.hpp"
#include "manikin/scenario.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <optional>
#include <stdexcept>

namespace manikin::py_bindings {

namespace {

// A stall as a Python advisor sees it: a copy of the StallContext (valid after advise()).
struct PyStall {
  int stall_index = 0;
  int iteration = 0;
  std::string kind;
  VecX posture;
  double distance = 0.0;
  double step = 0.0;
  int repeat_of = -1;
  MatX path;
  Vec3 target = Vec3::Zero();
  double tolerance = 0.0;
  std::string goal_kind;
  std::vector<int> active_dofs;
  Vec3 end_effector = Vec3::Zero();
};

PyStall stall_from(const StallContext& s) {
  PyStall out;
  out.stall_index = s.stall_index;
  out.iteration = s.iteration;
  out.kind = to_string(s.kind);
  out.posture = s.posture;
  out.distance = s.distance;
  out.step = s.step;
  out.repeat_of = s.repeat_of;
  const int n = static_cast<int>(s.posture.size());
  out.path = s.path ? rows_of(*s.path, n) : MatX(0, n);
  if (s.problem) {
    out.target = s.problem->goal.target;
    out.tolerance = s.problem->goal.tolerance;
    out.goal_kind = s.problem->goal.kind == GoalKind::reach ? "reach" : "look";
    if (s.problem->world && s.posture.size() == s.problem->world->kinematics().num_dof()) {
      KinematicData kin(s.problem->world->kinematics());
      out.end_effector = end_effector_frame(*s.problem, kin, s.posture).p;
    }
  }
  if (s.options) out.active_dofs = s.options->active_dofs;
  return out;
}

// An advisor written in Python: any object with a method advise(stall) returning an
// Intervention, a list of them, or None (no help). Called on the planning thread with the GIL
// taken; a Python exception (or an answer of the wrong type) is kept, the run is cancelled,
// and plan_scenario raises it once the planner has returned.
class PyAdvisor : public Advisor {
 public:
  PyAdvisor(py::object advisor, std::atomic<bool>& cancel) : advisor_(std::move(advisor)), cancel_(cancel) {
    if (!py::hasattr(advisor_, "advise")) throw py::type_error("the advisor has no method advise(stall)");
    name_ = "python";
    if (py::hasattr(advisor_, "name")) {
      py::object n = advisor_.attr("name");
      if (PyCallable_Check(n.ptr())) n = n();
      if (py::isinstance<py::str>(n)) name_ = n.cast<std::string>();
    }
  }
  ~PyAdvisor() override = default;

  std::string name() const override { return name_; }
  Intervention advise(const StallContext& stall) override {
    std::vector<Intervention> all = advise_all(stall);
    return all.empty() ? Intervention{} : all.front();
  }
  std::vector<Intervention> advise_all(const StallContext& stall) override {
    Intervention none;
    none.source = name_;
    if (cancel_.load()) return {none};
    py::gil_scoped_acquire gil;
    try {
      py::object answer = advisor_.attr("advise")(py::cast(stall_from(stall)));
      std::vector<Intervention> out;
      if (answer.is_none()) return {none};
      if (py::isinstance<Intervention>(answer)) {
        out.push_back(answer.cast<Intervention>());
      } else if (py::isinstance<py::iterable>(answer) && !py::isinstance<py::str>(answer)) {
        for (py::handle item : answer) {
          if (!py::isinstance<Intervention>(item))
            throw py::type_error("advise() returned a list holding a " +
                                 std::string(py::str(item.get_type().attr("__name__"))) + ", not an Intervention");
          out.push_back(item.cast<Intervention>());
        }
      } else {
        throw py::type_error("advise() must return an Intervention, a list of them, or None; it returned a " +
                             std::string(py::str(answer.get_type().attr("__name__"))));
      }
      for (Intervention& i : out)
        if (i.source.empty()) i.source = name_;
      if (out.empty()) return {none};
      return out;
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
    } catch (const py::builtin_exception& e) {
      e.set_error();
      error_.emplace();
    } catch (const std::exception& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
      error_.emplace();
    }
    cancel_.store(true);
    return {none};
  }

  // The Python exception the advisor raised, if any (the GIL must be held).
  std::optional<py::error_already_set>& error() { return error_; }

 private:
  py::object advisor_;
  std::atomic<bool>& cancel_;
  std::string name_;
  std::optional<py::error_already_set> error_;
};

// A flag another Python thread sets to cancel a plan.
struct CancelFlag {
  std::atomic<bool> flag{false};
};

std::unique_ptr<PyWorld> world_of(const Scenario& s) {
  return std::make_unique<PyWorld>(make_world(s, make_scene_geometry(s.scene)));
}

Intervention of_kind(Intervention::Kind k, std::string note) {
  Intervention i;
  i.kind = k;
  i.note = std::move(note);
  return i;
}

const char* objective_name(SooObjective o) { return o == SooObjective::distance ? "distance" : "comfort"; }

}  // namespace

void bind_plan(py::module_& m) {
  // ---- interventions and stalls ----------------------------------------------------------
  py::class_<Intervention>(m, "Intervention",
                           "What an advisor does about a stall. Make one with the static constructors "
                           "(follow_points, follow_postures, set_posture, set_step, abandon_guide, decline).")
      .def_static(
          "follow_points",
          [](const MatX& points, const std::string& note) {
            Intervention i = of_kind(Intervention::Kind::follow_points, note);
            i.points = points_from(points, "points");
            if (i.points.empty()) throw std::invalid_argument("follow_points needs at least one point");
            return i;
          },
          py::arg("points"), py::arg("note") = "",
          "A guide for the end effector: points (m x 3, m, world) it walks through in order, then on to the target.")
      .def_static(
          "follow_postures",
          [](const MatX& postures, const std::string& note) {
            Intervention i = of_kind(Intervention::Kind::follow_postures, note);
            for (Eigen::Index r = 0; r < postures.rows(); ++r) i.postures.push_back(postures.row(r).transpose());
            if (i.postures.empty()) throw std::invalid_argument("follow_postures needs at least one posture");
            return i;
          },
          py::arg("postures"), py::arg("note") = "", "A joint-space guide: postures (m x num_dof, rad), in order.")
      .def_static(
          "set_posture",
          [](const VecX& q, const std::string& note) {
            Intervention i = of_kind(Intervention::Kind::set_posture, note);
            i.posture = q;
            return i;
          },
          py::arg("q"), py::arg("note") = "", "A new posture to go on from (rad; its motion must be free).")
      .def_static(
          "set_step",
          [](double step, const std::string& note) {
            if (!(step > 0.0)) throw std::invalid_argument("the step must be positive");
            Intervention i = of_kind(Intervention::Kind::set_step, note);
            i.step = step;
            return i;
          },
          py::arg("step"), py::arg("note") = "", "A new step (rad, or m for prismatic joints).")
      .def_static(
          "abandon_guide", [](const std::string& note) { return of_kind(Intervention::Kind::abandon_guide, note); },
          py::arg("note") = "", "Drop the guide in force.")
      .def_static(
          "decline", [](const std::string& note) { return of_kind(Intervention::Kind::none, note); },
          py::arg("note") = "", "No help: the planner stops and reports the stall.")
      .def_property_readonly("kind", [](const Intervention& i) { return to_string(i.kind); },
                             "'none', 'set_step', 'set_posture', 'follow_postures', 'follow_points', 'abandon_guide'.")
      .def_readonly("step", &Intervention::step, "set_step: the step.")
      .def_readonly("posture", &Intervention::posture, "set_posture: the posture.")
      .def_property_readonly("postures", [](const Intervention& i) {
        return rows_of(i.postures, i.postures.empty() ? 0 : static_cast<int>(i.postures.front().size()));
      }, "follow_postures: the postures (m x num_dof).")
      .def_property_readonly("points", [](const Intervention& i) { return rows_of(i.points); },
                             "follow_points: the points (m x 3).")
      .def_readwrite("source", &Intervention::source, "Who advised (default: the advisor's name).")
      .def_readwrite("note", &Intervention::note, "Free text for the result.")
      .def("__repr__", [](const Intervention& i) { return "<Intervention " + to_string(i.kind) + ">"; });

  py::class_<PyStall>(m, "Stall",
                      "A stall as an advisor's advise(stall) is told it: where the planner is trapped and why.")
      .def_readonly("stall_index", &PyStall::stall_index, "1 for the first stall of the run.")
      .def_readonly("iteration", &PyStall::iteration, "The iteration it stalled at.")
      .def_readonly("kind", &PyStall::kind, "'repeated_posture', 'no_valid_candidate' or 'requested'.")
      .def_readonly("posture", &PyStall::posture, "Where it is trapped (num_dof array).")
      .def_readonly("distance", &PyStall::distance, "End effector to target (m).")
      .def_readonly("step", &PyStall::step, "The step in force.")
      .def_readonly("repeat_of", &PyStall::repeat_of, "The iteration at which the repeated posture first appeared.")
      .def_readonly("path", &PyStall::path, "The task's path so far (m x num_dof), start first, posture last.")
      .def_readonly("target", &PyStall::target, "The task's target (m).")
      .def_readonly("tolerance", &PyStall::tolerance, "The task's tolerance (m).")
      .def_readonly("goal_kind", &PyStall::goal_kind, "'reach' or 'look'.")
      .def_readonly("active_dofs", &PyStall::active_dofs, "The joints the planner moves (empty: all).")
      .def_readonly("end_effector", &PyStall::end_effector, "Where the end effector is (m).")
      .def("__repr__", [](const PyStall& s) {
        return "<Stall " + std::to_string(s.stall_index) + " (" + s.kind + ") at iteration " +
               std::to_string(s.iteration) + ", " + std::to_string(s.distance) + " m from the target>";
      });

  py::class_<CancelFlag>(m, "CancelFlag", "Set it from another thread to cancel a plan_scenario run.")
      .def(py::init<>())
      .def("set", [](CancelFlag& c) { c.flag.store(true); }, "Cancel the run (it ends cancelled within one iteration).")
      .def("is_set", [](const CancelFlag& c) { return c.flag.load(); }, "Whether it was set.");

  // ---- results ---------------------------------------------------------------------------
  py::class_<Verdict>(m, "Verdict", "Why a task was or was not reached (verdict.hpp).")
      .def_property_readonly("kind", [](const Verdict& v) { return to_string(v.kind); },
                             "'reached', 'out_of_reach', 'target_in_obstacle', 'blocked', 'start_collides', "
                             "'planner_gave_up', 'not_attempted'.")
      .def_property_readonly("label", [](const Verdict& v) { return verdict_label(v.kind); }, "The kind for people.")
      .def_readonly("reason", &Verdict::reason, "One sentence.")
      .def_readonly("advice", &Verdict::advice, "What to try next.")
      .def_readonly("final_distance", &Verdict::final_distance, "Where the plan ended (m from the target).")
      .def_readonly("free_distance", &Verdict::free_distance, "out_of_reach: closest without obstacles (m; NaN: not measured).")
      .def_readonly("short_by", &Verdict::short_by, "out_of_reach: by how much it misses the tolerance (m).")
      .def_readonly("obstacles", &Verdict::obstacles, "Obstacles involved.")
      .def_readonly("parts", &Verdict::parts, "Body parts involved.")
      .def_readonly("free_goal_postures", &Verdict::free_goal_postures, "Free postures at the target found (-1: not looked for).")
      .def_property_readonly("reached", &Verdict::reached, "kind == 'reached'.")
      .def("__repr__", [](const Verdict& v) { return "<Verdict " + to_string(v.kind) + ": " + v.reason + ">"; });

  py::class_<StallRecord>(m, "StallRecord", "One stall and one intervention that answered it.")
      .def_readonly("iteration", &StallRecord::iteration)
      .def_property_readonly("kind", [](const StallRecord& r) { return to_string(r.kind); }, "Why it stalled.")
      .def_readonly("posture", &StallRecord::posture, "Where it was trapped.")
      .def_readonly("distance", &StallRecord::distance, "End effector to target (m).")
      .def_readonly("repeat_of", &StallRecord::repeat_of)
      .def_readonly("step", &StallRecord::step, "The step in force.")
      .def_property_readonly("intervention", [](const StallRecord& r) { return to_string(r.intervention); },
                             "The intervention's kind ('none': no help).")
      .def_readonly("source", &StallRecord::source, "Which advisor answered.")
      .def_readonly("effect", &StallRecord::effect, "What it changed ('rejected: ...' says why not).")
      .def_readonly("applied", &StallRecord::applied, "False when the advice was rejected.")
      .def_readonly("stall", &StallRecord::stall, "Which stall of the run it answers (1-based).")
      .def("__repr__", [](const StallRecord& r) {
        return "<StallRecord stall " + std::to_string(r.stall) + ": " + to_string(r.intervention) + " from '" +
               r.source + "': " + r.effect + ">";
      });

  py::class_<TaskOutcome>(m, "TaskOutcome", "What one task of the sequence did.")
      .def_readonly("name", &TaskOutcome::name)
      .def_readonly("kind", &TaskOutcome::kind, "'reach', 'look' or 'hold'.")
      .def_property_readonly("status", [](const TaskOutcome& t) { return to_string(t.status); })
      .def_readonly("attempted", &TaskOutcome::attempted)
      .def_readonly("first_waypoint", &TaskOutcome::first_waypoint, "Its part of PlanResult.path: [first, last].")
      .def_readonly("last_waypoint", &TaskOutcome::last_waypoint)
      .def_readonly("settle_waypoints", &TaskOutcome::settle_waypoints,
                    "Postures ending its part that settle on the reached target (the comfort objective).")
      .def_readonly("first_stall", &TaskOutcome::first_stall)
      .def_readonly("stalls", &TaskOutcome::stalls)
      .def_readonly("iterations", &TaskOutcome::iterations)
      .def_readonly("final_distance", &TaskOutcome::final_distance, "m")
      .def_readonly("final_angle", &TaskOutcome::final_angle, "rad")
      .def_readonly("final_discomfort", &TaskOutcome::final_discomfort)
      .def_readonly("elapsed_ms", &TaskOutcome::elapsed_ms)
      .def_readonly("planner", &TaskOutcome::planner)
      .def_readonly("verdict", &TaskOutcome::verdict)
      .def("__repr__", [](const TaskOutcome& t) { return "<TaskOutcome '" + t.name + "' " + to_string(t.status) + ">"; });

  py::class_<PlanResult>(m, "PlanResult", "A plan: its status, the path, the stalls and what each task did.")
      .def_property_readonly("status", [](const PlanResult& r) { return to_string(r.status); },
                             "'reached', 'stalled', 'limit' or 'cancelled'.")
      .def_property_readonly("reached",
                             [](const PlanResult& r) { return r.status == PlanStatus::reached && r.collision_free; },
                             "Reached every task, on a path the dense re-check found free.")
      .def_readonly("planner", &PlanResult::planner)
      .def_readonly("step", &PlanResult::step, "The final step.")
      .def_readonly("iterations", &PlanResult::iterations)
      .def_readonly("final_distance", &PlanResult::final_distance, "End effector to target at the end (m).")
      .def_readonly("final_angle", &PlanResult::final_angle, "rad")
      .def_readonly("final_discomfort", &PlanResult::final_discomfort, "Discomfort of the last posture (NaN: none).")
      .def_readonly("stalls", &PlanResult::stalls, "One StallRecord per stall and answer.")
      .def_readonly("stall_count", &PlanResult::stall_count, "Stalls of the run.")
      .def_property_readonly("path", [](const PlanResult& r) {
        return rows_of(r.path, r.path.empty() ? 0 : static_cast<int>(r.path.front().size()));
      }, "The postures (m x num_dof), the start first.")
      .def_property_readonly("end_effector", [](const PlanResult& r) { return rows_of(r.end_effector); },
                             "The end effector's trace (k x 3, m).")
      .def_property_readonly("path_length", [](const PlanResult& r) { return polyline_length(r.end_effector); },
                             "Length of the end effector's trace (m).")
      .def_readonly("collision_free", &PlanResult::collision_free, "The dense re-check of the whole path.")
      .def_readonly("elapsed_ms", &PlanResult::elapsed_ms)
      .def_readonly("verify_ms", &PlanResult::verify_ms)
      .def_readonly("posture_checks", &PlanResult::posture_checks)
      .def_readonly("tasks", &PlanResult::tasks, "One TaskOutcome per task of the scenario.")
      .def_readonly("verdict", &PlanResult::verdict, "The first task's verdict that is not reached (else reached).")
      .def("__repr__", [](const PlanResult& r) {
        return "<PlanResult " + to_string(r.status) + " (" + r.planner + "): " + std::to_string(r.iterations) +
               " iterations, " + std::to_string(r.stall_count) + " stalls, " + std::to_string(r.final_distance) +
               " m from the target>";
      });

  py::class_<MemberPlan>(m, "MemberPlan", "One member of a population planned (plan_member).")
      .def_readonly("member", &MemberPlan::member, "The member's description.")
      .def_readonly("stature", &MemberPlan::stature, "m")
      .def_readonly("start_collides", &MemberPlan::start_collides, "Nothing was planned.")
      .def_readonly("planner", &MemberPlan::planner, "The planner of `plan`.")
      .def_readonly("plan", &MemberPlan::plan, "The PlanResult.")
      .def_property_readonly("reached", &MemberPlan::reached, "Reached, collision-free, from a free start.")
      .def("__repr__", [](const MemberPlan& p) {
        return "<MemberPlan '" + p.member + "': " + (p.reached() ? "reached" : "not reached") + ">";
      });

  // ---- the scenario ----------------------------------------------------------------------
  py::class_<Task>(m, "Task", "One task of a scenario: a reach, a look or a hold.")
      .def_property_readonly("kind", [](const Task& t) { return to_string(t.kind); }, "'reach', 'look' or 'hold'.")
      .def_readonly("name", &Task::name)
      .def_readonly("target_name", &Task::target_name)
      .def_property_readonly("target", [](const Task& t) { return t.goal.target; }, "The target (m).")
      .def_property_readonly("tolerance", [](const Task& t) { return t.goal.tolerance; }, "m")
      .def_property_readonly("frame", [](const Task& t) { return t.goal.frame; }, "The moving frame (-1: end effector).")
      .def_readonly("hand", &Task::hand, "'right' or 'left'.")
      .def_readonly("active_dofs", &Task::active_dofs, "The joints the planner moves (empty: all).")
      .def_readonly("duration", &Task::duration, "s (0: not given).")
      .def_readonly("load", &Task::load, "N at the hand.")
      .def("__repr__", [](const Task& t) { return "<Task " + to_string(t.kind) + " '" + t.name + "'>"; });

  py::class_<Scenario>(m, "Scenario",
                       "A scenario in SI units: the robot (or a member's manikin), the scene, the start, the "
                       "tasks, the planner settings and scripted interventions. load_scenario reads one.")
      .def("copy", [](const Scenario& s) { return Scenario(s); }, "An independent copy.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("file", &Scenario::file, "Where it was read from.")
      .def_property_readonly(
          "robot", [](const Scenario& s) -> const Robot& { return s.robot; }, py::return_value_policy::reference_internal,
          "The robot (Robot; the manikin of `member` for a manikin scenario).")
      .def_property_readonly(
          "scene", [](const Scenario& s) -> const Scene& { return s.scene; }, py::return_value_policy::reference_internal,
          "The scene (Scene).")
      .def("obstacle_names",
           [](const Scenario& s) {
             std::vector<std::string> out;
             for (const Obstacle& o : s.scene.obstacles) out.push_back(o.name);
             return out;
           },
           "The scene's obstacles' names.")
      .def_property(
          "start", [](const Scenario& s) { return s.start; },
          [](Scenario& s, const VecX& q) {
            check_size(q, s.robot.model.num_dof(), "start");
            s.start = q;
          },
          "The start posture (num_dof array, rad / m).")
      .def_readonly("target", &Scenario::target, "The first reach (or look) task's target (m).")
      .def_readonly("tolerance", &Scenario::tolerance, "The first reach task's tolerance (m).")
      .def_readonly("tasks", &Scenario::tasks, "The tasks (list of Task).")
      .def_readonly("stance", &Scenario::stance, "The manikin's stance: 'standing' or 'sitting'.")
      .def_property_readonly(
          "member", [](const Scenario& s) -> std::optional<std::string> {
            if (!s.manikin) return std::nullopt;
            return s.manikin->member;
          },
          "The member's description for a manikin scenario, else None.")
      .def_property(
          "planner", [](const Scenario& s) { return s.planner; },
          [](Scenario& s, const std::string& p) {
            const auto& names = planner_names();
            if (std::find(names.begin(), names.end(), p) == names.end())
              throw std::invalid_argument("unknown planner '" + p + "': soo, soo-auto or rrtconnect");
            s.planner = p;
          },
          "'soo', 'soo-auto' or 'rrtconnect'.")
      .def_property(
          "step", [](const Scenario& s) { return s.soo.step; },
          [](Scenario& s, double step) {
            if (!(step > 0.0 && step <= pi)) throw std::invalid_argument("the step must be in (0, pi]");
            s.soo.step = step;
          },
          "SOO's step (rad).")
      .def_property(
          "objective", [](const Scenario& s) { return std::string(objective_name(s.soo.objective)); },
          [](Scenario& s, const std::string& o) {
            if (o == "distance") s.soo.objective = SooObjective::distance;
            else if (o == "comfort") s.soo.objective = SooObjective::comfort;
            else throw std::invalid_argument("objective must be 'distance' or 'comfort', got '" + o + "'");
          },
          "What SOO ranks by: 'distance' (the paper's rule) or 'comfort'.")
      .def_property(
          "max_iterations", [](const Scenario& s) { return s.soo.max_iterations; },
          [](Scenario& s, int n) {
            if (n < 1) throw std::invalid_argument("max_iterations must be at least 1");
            s.soo.max_iterations = n;
          },
          "SOO's iteration limit.")
      .def_property(
          "max_stalls", [](const Scenario& s) { return s.soo.max_stalls; },
          [](Scenario& s, int n) {
            if (n < 0) throw std::invalid_argument("max_stalls must not be negative");
            s.soo.max_stalls = n;
          },
          "SOO gives up after this many stalls.")
      .def_property_readonly("self_collision", [](const Scenario& s) { return s.collision.self_collision; })
      .def_property_readonly("resolution", [](const Scenario& s) { return s.collision.resolution; },
                             "The continuous-motion resolution (m).")
      .def_property_readonly("num_interventions", [](const Scenario& s) { return s.interventions.size(); },
                             "Scripted interventions (the scenario's `interventions:`).")
      .def(
          "add_intervention",
          [](Scenario& s, const std::string& yaml) { s.interventions.push_back(parse_intervention(s, yaml, "<python>")); },
          py::arg("yaml"),
          "Adds a scripted intervention written as the CLI's --intervene takes it, in the scenario's "
          "units: '{on_stall: 1, set_step: 1.5}'. InputError when malformed.")
      .def("clear_interventions", [](Scenario& s) { s.interventions.clear(); }, "Drops the scripted interventions.")
      .def_readonly("length_unit", &Scenario::length_unit, "The file's length unit.")
      .def_readonly("angle_unit", &Scenario::angle_unit, "The file's angle unit.")
      .def("__repr__", [](const Scenario& s) {
        return "<Scenario '" + s.name + "': " + s.robot.name + ", " + std::to_string(s.tasks.size()) + " tasks, " +
               std::to_string(s.scene.obstacles.size()) + " obstacles>";
      });

  m.def(
      "load_scenario",
      [](const py::object& path) {
        const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
        py::gil_scoped_release release;
        return load_scenario(p);
      },
      py::arg("path"), "Reads a scenario file (YAML, docs/scenario-format.md). InputError (file:line:col) on a mistake.");
  m.def("parse_scenario", &parse_scenario, py::arg("text"), py::arg("file_name") = "<string>",
        "A scenario from YAML text; errors name `file_name`.");
  m.def("scenario_for_member", &scenario_for_member, py::arg("scenario"), py::arg("member"),
        "The scenario with the manikin of another member ('female P95', ...), placed the same way, the "
        "same start joint values (clamped). InputError if the robot is not the manikin.");
  m.def("planner_names", &planner_names, "The planners: soo, soo-auto, rrtconnect.");
  m.def(
      "make_world",
      [](const Scenario& s) {
        py::gil_scoped_release release;
        return world_of(s);
      },
      py::arg("scenario"), "The scenario's collision world (World): its robot in its scene with its collision options.");

  m.def(
      "plan_scenario",
      [](const Scenario& scenario, py::object advisor, const std::string& planner, PyWorld* world, bool diagnose,
         std::optional<double> timeout, CancelFlag* cancel) {
        std::unique_ptr<PyWorld> own;
        if (!world) {
          py::gil_scoped_release release;
          own = world_of(scenario);
          world = own.get();
        }
        if (world->model->kinematics().num_dof() != scenario.robot.model.num_dof())
          throw std::invalid_argument("the world's robot is not the scenario's (" +
                                      std::to_string(world->model->kinematics().num_dof()) + " DOF, not " +
                                      std::to_string(scenario.robot.model.num_dof()) + ")");
        if (timeout && !(*timeout > 0.0)) throw std::invalid_argument("timeout must be positive (s)");
        std::atomic<bool> advisor_failed{false};
        std::optional<PyAdvisor> py_advisor;
        if (!advisor.is_none()) py_advisor.emplace(advisor, advisor_failed);
        RunOptions run;
        run.planner = planner;
        run.diagnose = diagnose;
        run.advisor = py_advisor ? &*py_advisor : nullptr;
        if (timeout) run.stop = StopCondition::after(*timeout);
        const std::atomic<bool>* user_flag = cancel ? &cancel->flag : nullptr;
        run.stop.condition = [&advisor_failed, user_flag] {
          return advisor_failed.load(std::memory_order_relaxed) || (user_flag && user_flag->load(std::memory_order_relaxed));
        };
        PlanResult result;
        {
          py::gil_scoped_release release;
          std::lock_guard<std::mutex> lock(world->mutex);  // the world's model, planned on alone
          check_scenario_world(scenario, *world->model);
          result = plan_scenario(scenario, *world->model, run);
        }
        if (py_advisor && py_advisor->error()) {
          py::error_already_set e = std::move(*py_advisor->error());
          py_advisor->error().reset();
          throw e;
        }
        return result;
      },
      py::arg("scenario"), py::arg("advisor") = py::none(), py::arg("planner") = "", py::arg("world") = py::none(),
      py::arg("diagnose") = true, py::arg("timeout") = py::none(), py::arg("cancel") = py::none(),
      "Plans the scenario's tasks in turn (manikin plan): its planner (or `planner`), its scripted "
      "interventions, then `advisor` on a stall: any object with a method advise(stall) -> an "
      "Intervention, a list of them, or None (no help), called with the GIL on the planning thread; "
      "an exception it raises is raised here once the run has stopped. The GIL is released while "
      "planning. `world`: the scenario's World (default: made here); `timeout` (s) and `cancel` "
      "(CancelFlag) end the run cancelled. InputError when the start collides.");

  m.def(
      "plan_member",
      [](const Scenario& scenario, const std::string& member) {
        py::gil_scoped_release release;
        const Scenario s = scenario_for_member(scenario, member);
        const std::unique_ptr<CollisionModel> world = make_world(s, make_scene_geometry(s.scene));
        return plan_member(s, *world, member);
      },
      py::arg("scenario"), py::arg("member"),
      "One member planned as the population is: the scenario made for the member, its planner, then "
      "soo-auto, then RRT-Connect while it falls short; diagnosed. Returns a MemberPlan.");
  m.def(
      "plan_population",
      [](const Scenario& scenario, const std::vector<std::string>& members, int threads) {
        if (threads < 0) throw std::invalid_argument("threads must not be negative (0: all cores)");
        py::gil_scoped_release release;
        return plan_population(scenario, members, make_scene_geometry(scenario.scene), threads);
      },
      py::arg("scenario"), py::arg("members"), py::arg("threads") = 0,
      "Every member (descriptions) planned by plan_member, in parallel on `threads` threads (0: all "
      "cores) on one shared scene; the list in the order of `members`, identical to a serial run.");

  m.def(
      "result_to_json",
      [](const Scenario& scenario, const PlanResult& result) { return json_to_python(result_to_json(scenario, result)); },
      py::arg("scenario"), py::arg("result"), "result.json (what manikin plan writes) as a dict.");
}

}  // namespace manikin::py_bindings
