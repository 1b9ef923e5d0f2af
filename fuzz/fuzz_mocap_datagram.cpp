// libFuzzer target for the live stream's datagram decoder (mocap_stream.hpp): any bytes either
// decode to a frame or are rejected with InputError; anything else (another exception, a
// crash, a read outside the buffer, a sanitizer report) is a finding. A frame that decodes is
// encoded again in both formats and must decode to the same frame (the binary format in single
// precision), so the encoders and the decoder agree on every accepted input. The input is
// copied to a buffer of exactly its size, so one byte too far is an ASan report.
//   build-fuzz/fuzz/fuzz_mocap_datagram -max_len=4096 -max_total_time=180 CORPUS
#include "manikin/mocap_stream.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <vector>

namespace {

using manikin::MarkerFrame;

void check(bool ok) {
  if (!ok) std::abort();
}

void same(const MarkerFrame& a, const MarkerFrame& b, bool single) {
  check(a.frame == b.frame && a.time == b.time && a.labels == b.labels && a.positions.size() == b.positions.size());
  for (std::size_t m = 0; m < a.positions.size(); ++m)
    for (int k = 0; k < 3; ++k) {
      const double x = a.positions[m][k], y = b.positions[m][k];
      if (std::isnan(x)) check(std::isnan(y));
      else check(y == (single ? double(float(x)) : x));
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<char> bytes(data, data + size);
  MarkerFrame f;
  try {
    f = manikin::decode_marker_datagram(bytes.data(), bytes.size());
  } catch (const manikin::InputError&) {
    return 0;
  }
  const std::string json = manikin::encode_marker_datagram_json(f);
  same(f, manikin::decode_marker_datagram(json.data(), json.size()), false);
  try {
    const std::string bin = manikin::encode_marker_datagram_binary(f);
    same(f, manikin::decode_marker_datagram(bin.data(), bin.size()), true);
  } catch (const std::invalid_argument&) {
    // A JSON frame beyond the binary format: a number above 2^32 - 1 or beyond f32.
    bool beyond = f.frame > std::numeric_limits<std::uint32_t>::max();
    for (const manikin::Vec3& p : f.positions)
      beyond = beyond || (p.allFinite() && p.cwiseAbs().maxCoeff() > std::numeric_limits<float>::max());
    check(beyond);
  }
  return 0;
}
