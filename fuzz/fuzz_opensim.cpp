// libFuzzer target for the OpenSim motion reader (src/io/opensim.cpp): any text must end in a
// table or an InputError, never a crash or a hang. A table it accepts is matched to the
// manikin's joints and read as postures, as a scenario's start and guide do, and written back.
#include "manikin/manikin.hpp"
#include "manikin/opensim.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const manikin::Robot robot = manikin::make_manikin(manikin::member_from_description("female P50"));
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const manikin::MotTable t = manikin::parse_mot(text, "fuzz.mot");
    const manikin::MotColumns c = manikin::match_mot_columns(t, robot.model);
    const manikin::VecX q = manikin::mot_posture(t, c, robot.model, t.times.front() + 0.01, robot.neutral);
    (void)manikin::mot_postures(t, c, robot.model, q, 3);
    (void)manikin::mot_text({t.times, std::vector<manikin::VecX>(t.times.size(), q)}, robot.model, t.name);
  } catch (const manikin::InputError&) {
  }
  return 0;
}
