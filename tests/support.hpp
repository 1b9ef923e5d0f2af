// Helpers shared by the tests (not a test program itself: the build globs tests/test_*.cpp).
#pragma once

#include "manikin/core.hpp"

#include <algorithm>
#include <vector>

namespace manikin::test_support {

// Largest distance from a point of trace a to the nearest point of trace b (m).
inline double directed_hausdorff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double worst = 0;
  for (const Vec3& p : a) {
    double best = 1e9;
    for (const Vec3& q : b) best = std::min(best, (p - q).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace manikin::test_support
