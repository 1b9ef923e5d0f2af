// STEP and IGES files (cad_file.hpp, docs/cad.md): the checks before Open CASCADE sees a file,
// and the reader's own process. Open CASCADE itself is in the reader's executable,
// manikin-cad-reader (src/scene/occt/cad_reader.cpp), so that nothing else loads its some 60
// shared libraries (about 60 ms at every start of a program that links them), and so that its
// crashes stay in a process of their own.
#include "manikin/cad_file.hpp"
#include "manikin/input_file.hpp"
#include "manikin/text.hpp"

#include "cad_wire.hpp"
#include "manikin/helper_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

namespace manikin {

namespace cad_wire {

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of("/\\");
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lowercase(path.substr(dot + 1));
}

std::string serialize(const CadFile& f) {
  std::string b;
  put_str(b, f.format);
  put_f64(b, f.file_unit);
  put_str(b, f.file_unit_name);
  put_u64(b, f.all_parts.size());
  for (const std::string& n : f.all_parts) put_str(b, n);
  put_u64(b, f.parts.size());
  for (const CadPart& p : f.parts) {
    const Obstacle& o = p.obstacle;
    put_str(b, o.name);
    put_str(b, p.path);
    put_u64(b, p.triangles);
    put_f64(b, p.exact_volume);
    put_u64(b, o.color ? 1 : 0);
    for (int k = 0; k < 3; ++k) put_f64(b, o.color ? (*o.color)[static_cast<size_t>(k)] : 0.0);
    put_u64(b, o.vertices.size());
    for (const Vec3& v : o.vertices)
      for (int k = 0; k < 3; ++k) put_f64(b, v[k]);
    put_u64(b, o.triangles.size());
    for (const auto& t : o.triangles)
      for (int k = 0; k < 3; ++k) put_u64(b, static_cast<std::uint64_t>(t[static_cast<size_t>(k)]));
  }
  return b;
}

CadFile deserialize(const std::string& bytes, const Pose& pose) {
  Reader r{bytes};
  CadFile f;
  f.format = r.str();
  f.file_unit = r.f64();
  f.file_unit_name = r.str();
  const std::uint64_t names = r.u64();
  r.need(static_cast<size_t>(std::min<std::uint64_t>(names, bytes.size())) * 8);
  for (std::uint64_t k = 0; k < names; ++k) f.all_parts.push_back(r.str());
  const std::uint64_t parts = r.u64();
  r.need(static_cast<size_t>(std::min<std::uint64_t>(parts, bytes.size())) * 8);
  for (std::uint64_t k = 0; k < parts; ++k) {
    CadPart p;
    const std::string name = r.str();
    p.path = r.str();
    p.triangles = static_cast<size_t>(r.u64());
    p.exact_volume = r.f64();
    const bool has_color = r.u64() != 0;
    std::array<double, 3> c{};
    for (double& x : c) x = r.f64();
    const std::uint64_t nv = r.u64();
    r.need(static_cast<size_t>(std::min<std::uint64_t>(nv, bytes.size())) * 24);
    std::vector<Vec3> vertices(static_cast<size_t>(nv));
    for (Vec3& v : vertices)
      for (int j = 0; j < 3; ++j) v[j] = r.f64();
    const std::uint64_t nt = r.u64();
    r.need(static_cast<size_t>(std::min<std::uint64_t>(nt, bytes.size())) * 24);
    std::vector<std::array<int, 3>> triangles(static_cast<size_t>(nt));
    for (auto& t : triangles)
      for (int& i : t) {
        const std::uint64_t v = r.u64();
        if (v >= nv) throw std::runtime_error("bad index");
        i = static_cast<int>(v);
      }
    p.obstacle = make_mesh(name, std::move(vertices), std::move(triangles), pose);
    if (has_color) p.obstacle.color = c;
    f.parts.push_back(std::move(p));
  }
  if (r.at != bytes.size()) throw std::runtime_error("trailing bytes");
  return f;
}

std::string encode_options(const CadFileOptions& o) {
  std::string b;
  put_f64(b, o.linear_deflection);
  put_f64(b, o.angular_deflection);
  put_u64(b, o.unit ? 1 : 0);
  put_f64(b, o.unit.value_or(0.0));
  put_f64(b, o.scale);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k) put_f64(b, o.pose.matrix()(r, k));
  put_u64(b, o.parts.size());
  for (const std::string& p : o.parts) put_str(b, p);
  static const char* digits = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * b.size());
  for (unsigned char ch : b) {
    hex += digits[ch >> 4];
    hex += digits[ch & 15];
  }
  return hex;
}

CadFileOptions decode_options(const std::string& hex) {
  if (hex.size() % 2 != 0) throw std::runtime_error("odd options");
  std::string b(hex.size() / 2, '\0');
  const auto nibble = [](char ch) -> int {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    throw std::runtime_error("bad options");
  };
  for (size_t i = 0; i < b.size(); ++i) b[i] = static_cast<char>(nibble(hex[2 * i]) * 16 + nibble(hex[2 * i + 1]));
  Reader r{b};
  CadFileOptions o;
  o.linear_deflection = r.f64();
  o.angular_deflection = r.f64();
  const bool has_unit = r.u64() != 0;
  const double unit = r.f64();
  if (has_unit) o.unit = unit;
  o.scale = r.f64();
  for (int row = 0; row < 3; ++row)
    for (int k = 0; k < 4; ++k) o.pose.matrix()(row, k) = r.f64();
  const std::uint64_t n = r.u64();
  r.need(static_cast<size_t>(std::min<std::uint64_t>(n, b.size())) * 8);
  for (std::uint64_t k = 0; k < n; ++k) o.parts.push_back(r.str());
  if (r.at != b.size()) throw std::runtime_error("trailing option bytes");
  return o;
}

}  // namespace cad_wire

namespace {

using namespace cad_wire;

// The first and last few kilobytes of the file (its size checked already): enough to tell a
// STEP or IGES file from anything else, and a truncated one from a whole one, before Open
// CASCADE parses a byte of it.
struct Ends {
  std::string head, tail;
};
Ends read_ends(const std::string& path, std::uintmax_t size) {
  constexpr std::uintmax_t kEnd = 4096;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "cannot open the CAD file");
  Ends e;
  e.head.resize(static_cast<size_t>(std::min(size, kEnd)));
  in.read(e.head.data(), static_cast<std::streamsize>(e.head.size()));
  if (static_cast<size_t>(in.gcount()) != e.head.size()) throw InputError(path, 0, 0, "cannot read the CAD file");
  const std::uintmax_t from = size > kEnd ? size - kEnd : 0;
  in.seekg(static_cast<std::streamoff>(from));
  e.tail.resize(static_cast<size_t>(size - from));
  in.read(e.tail.data(), static_cast<std::streamsize>(e.tail.size()));
  if (static_cast<size_t>(in.gcount()) != e.tail.size()) throw InputError(path, 0, 0, "cannot read the CAD file");
  return e;
}

// ISO 10303-21: "ISO-10303-21;" first, "END-ISO-10303-21;" last.
void check_step_text(const std::string& path, const Ends& e) {
  const std::string head = trim_copy(e.head);
  if (head.rfind("ISO-10303-21", 0) != 0)
    throw InputError(path, 0, 0, "is not a STEP file: it does not begin with 'ISO-10303-21;' (ISO 10303-21)");
  const std::string tail = trim_copy(e.tail);
  if (tail.size() < 17 || tail.compare(tail.size() - 17, 17, "END-ISO-10303-21;") != 0)
    throw InputError(path, 0, 0, "the STEP file is truncated or damaged: it does not end with 'END-ISO-10303-21;'");
}

// IGES: fixed 80-column records, the section letter in column 73 (S start, G global, D, P, T
// terminate last).
void check_iges_text(const std::string& path, const Ends& e) {
  const std::string first = e.head.substr(0, e.head.find('\n'));
  if (first.size() < 73 || (first[72] != 'S' && first[72] != 'G' && first[72] != 'F'))
    throw InputError(path, 0, 0, "is not an IGES file: its first record has no section letter (S) in column 73");
  std::string tail = trim_copy(e.tail);
  const size_t nl = tail.find_last_of('\n');
  const std::string last = nl == std::string::npos ? tail : tail.substr(nl + 1);
  if (last.size() < 73 || last[72] != 'T')
    throw InputError(path, 0, 0, "the IGES file is truncated or damaged: its last record is not the terminate section (T)");
}

// What is checked before Open CASCADE sees the file: the name, the options, the size, the head
// and the tail.
void check_before_occt(const std::string& path, const CadFileOptions& options) {
  const std::string ext = lower_extension(path);
  const bool step = is_step_extension(ext);
  if (!step && !is_iges_extension(ext))
    throw InputError(path, 0, 0, "is not a STEP (.step, .stp) or IGES (.iges, .igs) file name");
  if (!(options.linear_deflection > 0.0) || !std::isfinite(options.linear_deflection))
    throw InputError(path, 0, 0, "the linear deflection must be a positive length");
  if (!(options.angular_deflection > 0.0) || !(options.angular_deflection <= 3.14159265358979323846))
    throw InputError(path, 0, 0, "the angular deflection must be in (0, pi] rad");
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) throw InputError(path, 0, 0, "the scale must be a positive number");
  if (options.unit && (!(*options.unit > 0.0) || !std::isfinite(*options.unit)))
    throw InputError(path, 0, 0, "the unit must be a positive length");
  const std::uintmax_t size = check_input_file(path, "CAD file", input_limit("CAD_BYTES", kMaxCadBytes), "CAD_BYTES");
  if (size == 0) throw InputError(path, 0, 0, std::string("is empty: not a ") + (step ? "STEP" : "IGES") + " file");
  const Ends ends = read_ends(path, size);
  if (step) check_step_text(path, ends);
  else check_iges_text(path, ends);
}

// ---- the reader's own process ----------------------------------------------------------------
// Open CASCADE 7.6's readers dereference null entities on some damaged files (an IGES loop whose
// edge pointer is broken crashes inside IGESControl_Reader::ReadFile, before any check can
// look at the model), and no exception is thrown that could be caught. So the reading runs in
// a process of its own, the executable manikin-cad-reader, which sends the parts back through
// a pipe: a crash there is an InputError here, and the caller's process is never at OCCT's
// mercy. Between fork and exec the child calls only async-signal-safe functions, so a caller
// with threads (the studio) is safe.

// Where the reader is: $MANIKIN_CAD_READER; else beside the program or shared library holding
// this code (the CLI and the tests in build/bin, the Python module in its package); else the
// build's own bin folder.
std::string find_cad_reader() { return find_helper_file("manikin-cad-reader", "MANIKIN_CAD_READER", true); }

const std::string& cad_reader() {
  static const std::string path = find_cad_reader();
  return path;
}

CadFile run_isolated(const std::string& path, const CadFileOptions& options) {
  const std::string& reader = cad_reader();
  if (reader.empty())
    throw InputError(path, 0, 0,
                     "cannot read STEP or IGES files here: the CAD reader 'manikin-cad-reader' is not beside this "
                     "program (set MANIKIN_CAD_READER to its path)");
  // Everything the child needs is made before the fork.
  const std::string encoded = encode_options(options);
  char* const argv[] = {const_cast<char*>(reader.c_str()), const_cast<char*>(path.c_str()),
                        const_cast<char*>(encoded.c_str()), nullptr};
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw InputError(path, 0, 0, std::string("cannot start the CAD reader: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw InputError(path, 0, 0, std::string("cannot start the CAD reader: ") + std::strerror(err));
  }
  if (pid == 0) {  // the child: the pipe as its standard output, then the reader
    const struct rlimit no_core {0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);  // a crash on a damaged file is expected: no core dump
    // (A caller whose standard output was closed may have got the pipe as fd 1 itself: then
    // it only needs to stay open across the exec.)
    if (fds[1] == STDOUT_FILENO ? ::fcntl(STDOUT_FILENO, F_SETFD, 0) < 0 : ::dup2(fds[1], STDOUT_FILENO) < 0) ::_exit(126);
    ::execv(reader.c_str(), argv);
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string bytes;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buffer, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    throw InputError(path, 0, 0, "Open CASCADE crashed reading the file (signal " + std::to_string(WTERMSIG(status)) + ", " +
                                     printable(strsignal(WTERMSIG(status))) +
                                     "): it is damaged in a way its reader does not check");
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127 && bytes.empty())
    throw InputError(path, 0, 0, "cannot start the CAD reader '" + printable(reader) + "'");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.empty())
    // (Under AddressSanitizer a crash is this: its handler reports it and exits with status 1.)
    throw InputError(path, 0, 0, "the CAD reader stopped without an answer (exit status " +
                                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                                     "): Open CASCADE failed on the file");
  try {
    const std::string body = bytes.substr(1);
    if (bytes[0] == 'K') return deserialize(body, options.pose);
    Reader r{body};
    if (bytes[0] == 'P') {
      const size_t index = static_cast<size_t>(r.u64());
      throw CadPartMissing(path, r.str(), index);
    }
    if (bytes[0] == 'E') throw InputError(path, 0, 0, r.str());
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
  }
  throw InputError(path, 0, 0, "the CAD reader's answer is garbled");
}

}  // namespace

bool is_cad_file(const std::string& path) {
  const std::string e = lower_extension(path);
  return is_step_extension(e) || is_iges_extension(e);
}

CadFile load_cad_file(const std::string& path, const CadFileOptions& options) {
  check_before_occt(path, options);
  return run_isolated(path, options);
}

}  // namespace manikin

