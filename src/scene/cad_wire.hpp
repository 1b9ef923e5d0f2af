// The CAD reader's wire (internal to the scene layer): how src/scene/cad_file.cpp and the
// reader's own executable, manikin-cad-reader (src/scene/occt/cad_reader.cpp, the only code
// that links Open CASCADE), pass the options and the parts through argv and a pipe. Both are
// built from one tree, so the bytes are the machine's own (no versioning).
#pragma once

#include "manikin/cad_file.hpp"

#include <cctype>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace manikin::cad_wire {

constexpr double kMaxCadExtent = 1000.0;  // m from the scene's origin, after unit and scale

// The file name's extension, lowercased ("" without one).
std::string lower_extension(const std::string& path);
inline bool is_step_extension(const std::string& e) { return e == "step" || e == "stp"; }
inline bool is_iges_extension(const std::string& e) { return e == "iges" || e == "igs"; }

// Without leading and trailing white space (and NULs).
inline std::string trim_copy(std::string s) {
  const auto space = [](unsigned char c) { return std::isspace(c) != 0 || c == 0; };
  while (!s.empty() && space(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t b = 0;
  while (b < s.size() && space(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

inline void put_u64(std::string& b, std::uint64_t v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
inline void put_f64(std::string& b, double v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
inline void put_str(std::string& b, const std::string& s) {
  put_u64(b, s.size());
  b += s;
}

// Reads what put_* wrote; std::runtime_error("truncated") past the end.
struct Reader {
  const std::string& b;
  size_t at = 0;
  void need(size_t n) const {
    if (b.size() - at < n) throw std::runtime_error("truncated");
  }
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    std::memcpy(&v, b.data() + at, 8);
    at += 8;
    return v;
  }
  double f64() {
    need(8);
    double v = 0;
    std::memcpy(&v, b.data() + at, 8);
    at += 8;
    return v;
  }
  std::string str() {
    const std::uint64_t n = u64();
    need(static_cast<size_t>(n));
    std::string s = b.substr(at, static_cast<size_t>(n));
    at += static_cast<size_t>(n);
    return s;
  }
};

// The parts (the reader's answer after its 'K'), and back; `deserialize` places them at `pose`.
std::string serialize(const CadFile& f);
CadFile deserialize(const std::string& bytes, const Pose& pose);

// The options as one argument of the reader's command line (hex of their bytes), and back.
std::string encode_options(const CadFileOptions& o);
CadFileOptions decode_options(const std::string& hex);

}  // namespace manikin::cad_wire
