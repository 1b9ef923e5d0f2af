// Reading a user's file with the limits every reader shares (docs/reliability.md, "Limits"):
// a regular file only (a FIFO or a device would block or never end) and a bounded size,
// checked before a byte is read; InputError naming the file otherwise. A limit a real user may
// need to pass is overridable from the environment: MANIKIN_LIMIT_<NAME>=<number>.
#pragma once

#include "manikin/core.hpp"

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace manikin {

// The limit `name` (e.g. "MESH_BYTES"): MANIKIN_LIMIT_<name> when set to a positive whole
// number, else `fallback`. A malformed value is an error, not silently the default.
inline std::uintmax_t input_limit(const std::string& name, std::uintmax_t fallback) {
  const std::string var = "MANIKIN_LIMIT_" + name;
  const char* text = std::getenv(var.c_str());
  if (!text || !*text) return fallback;
  std::uintmax_t v = 0;
  const std::string s(text);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v == 0)
    throw InputError(var + ": expected a positive whole number, got '" + s + "'");
  return v;
}

// The file's size after checking that it exists, is a regular file and has at most
// `max_bytes` bytes (limit_name: the environment override named in the message).
inline std::uintmax_t check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes,
                                       const std::string& limit_name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, 0, 0, "no such " + what);
  if (fs::is_directory(st)) throw InputError(path, 0, 0, "is a folder, not a " + what);
  if (!fs::is_regular_file(st))
    throw InputError(path, 0, 0, "is not a regular file (a FIFO or a device would block or never end): not a " + what);
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, 0, "cannot tell the size of the " + what + ": " + ec.message());
  if (size > max_bytes)
    throw InputError(path, 0, 0, "the " + what + " has " + std::to_string(size) + " bytes, more than the limit of " +
                                     std::to_string(max_bytes) + " (set MANIKIN_LIMIT_" + limit_name + " to allow more)");
  return size;
}

// The whole file as bytes, within the limits above.
inline std::string read_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes,
                                   const std::string& limit_name) {
  const std::uintmax_t size = check_input_file(path, what, max_bytes, limit_name);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "cannot open the " + what);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) throw InputError(path, 0, 0, "cannot read the " + what);
  return bytes;
}

// The limits (bytes unless said), each overridable as above.
inline constexpr std::uintmax_t kMaxScenarioBytes = 16u << 20;     // SCENARIO_BYTES: YAML text
inline constexpr std::uintmax_t kMaxMeshBytes = 512u << 20;        // MESH_BYTES: a CAD mesh file
inline constexpr std::uintmax_t kMaxMeshTriangles = 5'000'000;     // MESH_TRIANGLES: after loading
inline constexpr std::uintmax_t kMaxCadBytes = 512u << 20;         // CAD_BYTES: a STEP or IGES file (cad_file.hpp)
inline constexpr std::uintmax_t kMaxPolygonVertices = 4096;        // one face of an OBJ / PLY / OFF

}  // namespace manikin
