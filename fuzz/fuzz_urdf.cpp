// libFuzzer target for the URDF reader (src/io/urdf.cpp over urdfdom and TinyXML): any text must
// end in a robot or an InputError, never a crash or a hang. A robot it accepts is placed as
// obstacles at its neutral posture, as a scenario's `type: robot` obstacle is.
#include "manikin/urdf.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    manikin::UrdfOptions o;
    o.require_end_effector = false;
    const manikin::UrdfRobot r = manikin::parse_urdf(text, "/nonexistent/fuzz.urdf", o);
    (void)manikin::robot_obstacles(r, r.robot.neutral, "r/");
  } catch (const manikin::InputError&) {
  }
  return 0;
}
