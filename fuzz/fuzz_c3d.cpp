// libFuzzer target: any bytes either parse as a C3D file or are rejected with InputError.
// Anything else (another exception, a crash, a sanitizer report) is a finding. Seed it with
// real files, e.g. the shared C3D samples:
//   fuzz_c3d -max_len=100000 corpus-c3d ../shared/data/mocap/c3d
#include "manikin/mocap.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    manikin::parse_c3d(bytes, "fuzz.c3d");
  } catch (const manikin::InputError&) {
  }
  return 0;
}
