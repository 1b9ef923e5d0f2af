// Joint-space paths and hand traces: the trace at a given spacing, lengths, Hausdorff
// distances, and the shortcut of SOO's staircase by straight collision-free moves.
#include "manikin/path.hpp"

#include "manikin/goal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace manikin {

std::vector<Vec3> end_effector_trace(const CollisionModel& world, const std::vector<VecX>& path,
                                     int end_effector, double spacing) {
  const KinematicModel& km = world.kinematics();
  const int ee = goal_frame(km, end_effector);
  const double res = world.options().resolution;
  const double scale = spacing > 0.0 ? res / spacing : 1.0;  // intervals at `spacing`
  KinematicData kin(km);
  std::vector<Vec3> out;
  if (path.empty()) return out;
  forward_kinematics(km, kin, path.front());
  out.push_back(kin.frames[ee].p);
  for (size_t i = 1; i < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil(motion_intervals(world, path[i - 1], path[i]) * scale)));
    for (int k = 1; k <= n; ++k) {
      forward_kinematics(km, kin, path[i - 1] + (static_cast<double>(k) / n) * (path[i] - path[i - 1]));
      out.push_back(kin.frames[ee].p);
    }
  }
  return out;
}

double polyline_length(const std::vector<Vec3>& points) {
  double s = 0.0;
  for (size_t i = 1; i < points.size(); ++i) s += (points[i] - points[i - 1]).norm();
  return s;
}

std::vector<VecX> shortcut_path(const CollisionModel& world, const std::vector<VecX>& path) {
  if (path.size() < 3) return path;
  CollisionData data(world);
  std::vector<VecX> out = {path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t next = i + 1;  // always reachable: it is the planner's own step
    for (size_t j = path.size() - 1; j > i + 1; --j)
      if (motion_is_free(world, data, path[i], path[j])) {
        next = j;
        break;
      }
    out.push_back(path[next]);
    i = next;
  }
  return out;
}

double directed_hausdorff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (const Vec3& p : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& q : b) best = std::min(best, (p - q).squaredNorm());
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

double hausdorff_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return std::max(directed_hausdorff(a, b), directed_hausdorff(b, a));
}

}  // namespace manikin
