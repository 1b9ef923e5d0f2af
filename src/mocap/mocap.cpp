// What the motion-capture readers share (mocap.hpp): the file read with its limits, lookups.
#include "manikin/mocap.hpp"

#include "mocap_internal.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace manikin {

int MarkerTrajectory::marker(const std::string& label) const {
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) return static_cast<int>(i);
  return -1;
}

int BvhMotion::joint(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace mocap_detail {

std::string read_mocap_file(const std::string& path, const char* what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, 0, 0, std::string("no such ") + what + " file");
  // A FIFO or a device would block or never end: regular files only, of a bounded size.
  if (!fs::is_regular_file(st)) throw InputError(path, 0, 0, std::string("is not a regular file (a ") + what + " file was expected)");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, 0, "cannot tell the file's size: " + ec.message());
  if (size > kMaxMocapFileBytes)
    throw InputError(path, 0, 0, "the file has " + std::to_string(size) + " bytes, more than the " +
                                     std::to_string(kMaxMocapFileBytes) + " a " + what + " file may have here");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, std::string("cannot open the ") + what + " file");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<size_t>(in.gcount()) != size) throw InputError(path, 0, 0, std::string("cannot read the ") + what + " file");
  return bytes;
}

double length_unit_factor(const std::string& unit) {
  std::string u;
  for (char c : unit)
    if (!std::isspace(static_cast<unsigned char>(c))) u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (u == "mm") return 0.001;
  if (u == "cm") return 0.01;
  if (u == "m") return 1.0;
  return 0.0;
}

}  // namespace mocap_detail
}  // namespace manikin
