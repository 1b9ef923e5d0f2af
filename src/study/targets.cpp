// The targets of a scenario's tasks as the pictures draw them (points, tolerances, lines of sight).
#include "manikin/study.hpp"

#include <algorithm>

namespace manikin {

std::vector<SvgTarget> scenario_targets(const Scenario& scenario, const CollisionModel& world, const PlanResult& result) {
  std::vector<SvgTarget> out;
  const KinematicModel& model = world.kinematics();
  KinematicData kin(model);
  const int eyes = model.frame_index("eyes");
  for (size_t i = 0; i < scenario.tasks.size(); ++i) {
    const Task& t = scenario.tasks[i];
    if (t.kind == Task::Kind::hold) continue;
    SvgTarget st;
    st.point = t.goal.target;
    st.tolerance = t.kind == Task::Kind::reach ? t.goal.tolerance : 0.0;
    if (scenario.tasks.size() > 1) st.label = std::to_string(i + 1) + " " + t.name;
    if (t.kind == Task::Kind::look) {
      st.gaze = true;
      // the line of sight from where the eyes are at the end of the look (or at the start)
      const int w = i < result.tasks.size() ? result.tasks[i].last_waypoint : 0;
      const VecX& q = result.path.empty() ? scenario.start
                                          : result.path[static_cast<size_t>(std::clamp<int>(w, 0, static_cast<int>(result.path.size()) - 1))];
      forward_kinematics(model, kin, q);
      st.eyes = kin.frames[static_cast<size_t>(t.goal.frame >= 0 ? t.goal.frame : std::max(eyes, 0))].p;
    }
    out.push_back(st);
  }
  return out;
}

}  // namespace manikin
