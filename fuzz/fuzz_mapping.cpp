// libFuzzer target for the marker mapping reader (src/io/mocap_mapping.cpp): any text must end
// in a MarkerMapping or an InputError, never a crash or a hang. A mapping it accepts is bound
// to a recording of its own markers, as the retargeting does.
#include "manikin/mocap_mapping.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const manikin::MarkerMapping m = manikin::parse_marker_mapping(text, "fuzz.yaml");
    manikin::MarkerTrajectory t;
    for (const manikin::MarkerPoint& p : m.points) t.labels.push_back(p.marker);
    (void)manikin::bind_markers(t, m);
  } catch (const manikin::InputError&) {
  }
  return 0;
}
