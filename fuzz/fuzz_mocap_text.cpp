// libFuzzer target for the text motion-capture readers (TRC, BVH): the first byte picks the
// reader, the rest is the file. A malformed input must end in InputError, never a crash, a
// hang or a read outside the buffer. See fuzz/CMakeLists.txt for how to build and run it.
#include "manikin/mocap.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 1) {
      const manikin::BvhMotion m = manikin::parse_bvh(text, "fuzz.bvh");
      if (m.frame_count() > 0) (void)manikin::bvh_joint_positions(m, m.frame_count() - 1);
    } else {
      (void)manikin::parse_trc(text, "fuzz.trc");
    }
  } catch (const manikin::InputError&) {
  }
  return 0;
}
