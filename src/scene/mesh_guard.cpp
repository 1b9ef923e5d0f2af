// The header checks of mesh_guard.hpp. Written here because Assimp trusts the counts a header
// declares and allocates for them before reading the body; it has no option to refuse.
#include "mesh_guard.hpp"

#include "manikin/core.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

namespace manikin {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The first `limit` bytes of the file (a header is small).
std::string head(const std::string& path, size_t limit) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(limit, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(limit));
  bytes.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return bytes;
}

bool whole(const std::string& s, unsigned long long& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Size in bytes of a PLY scalar type; 0 when unknown.
unsigned ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

[[noreturn]] void too_many(const std::string& path, const std::string& element, unsigned long long count,
                           long double need, std::uintmax_t size) {
  throw InputError(path, 0, 0, "the header declares " + std::to_string(count) + " " + element +
                                   (count == 1 ? "" : "s") + ", which need at least " +
                                   std::to_string(static_cast<unsigned long long>(std::min<long double>(need, 1e19L))) +
                                   " bytes, but the file has " + std::to_string(size) + ": a truncated or corrupt file");
}

// PLY: "element NAME COUNT" lines, each followed by its properties; every element needs at
// least its properties' bytes (binary) or two characters per property (ASCII: a digit and a
// separator).
void check_ply(const std::string& path, std::uintmax_t size) {
  const std::string text = head(path, 64 * 1024);
  // Assimp picks its PLY reader by the .ply name: a file that is not PLY goes no further.
  if (text.rfind("ply", 0) != 0) throw InputError(path, 1, 0, "a PLY file starts with the line 'ply'");
  // The header read line by line to its "end_header" line, every line one of the forms the
  // format has: Assimp's reader reads on for ever through a header it cannot follow (a
  // fuzzer found two: no end_header, and junk lines around one).
  std::istringstream lines(text);
  std::string line;
  int line_no = 0;
  bool ascii = true, ended = false;
  size_t end = 0;  // bytes of the header
  struct Element {
    std::string name;
    unsigned long long count = 0;
    long double min_bytes = 0;
  };
  std::vector<Element> elements;
  const auto fail = [&](const std::string& what) { throw InputError(path, line_no, 0, "the PLY header: " + what); };
  while (std::getline(lines, line)) {
    ++line_no;
    end += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // Assimp's reader separates a header's words by spaces and tabs only, and ends its lines at
    // a form feed too; a vertical tab before end_header made it read for ever (a fuzzer found
    // it), where the words below (operator>>, any isspace) would see the line.
    for (const char c : line)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) {
        char code[8];
        std::snprintf(code, sizeof code, "0x%02x", static_cast<unsigned char>(c));
        fail(std::string("a control character (") + code + ") in the line; spaces and tabs separate its words");
      }
    std::istringstream words(line);
    std::string w, x, y, z, extra;
    words >> w;
    if (line_no == 1) {
      if (line != "ply") fail("expected 'ply' alone on the first line");
    } else if (w == "end_header") {
      ended = true;
      break;
    } else if (w == "comment" || w == "obj_info") {
    } else if (w == "format") {
      words >> x >> y;
      if (x != "ascii" && x != "binary_little_endian" && x != "binary_big_endian")
        fail("unknown format '" + x + "' (ascii, binary_little_endian or binary_big_endian)");
      ascii = x == "ascii";
    } else if (w == "element") {
      Element e;
      words >> e.name >> x;
      if (e.name.empty() || !whole(x, e.count)) fail("expected 'element NAME COUNT'");
      elements.push_back(e);
    } else if (w == "property") {
      if (elements.empty()) fail("a property before any element");
      words >> x >> y;
      std::string count_type;
      if (x == "list") {
        count_type = y;
        words >> y >> z;  // the items' type, the name
        if (ply_type_size(lower(count_type)) == 0 || ply_type_size(lower(y)) == 0 || z.empty())
          fail("expected 'property list COUNT_TYPE ITEM_TYPE NAME'");
      } else if (ply_type_size(lower(x)) == 0 || y.empty()) {
        fail("expected 'property TYPE NAME' with a known type");
      }
      // A list holds at least its count.
      const unsigned bytes = ply_type_size(lower(count_type.empty() ? x : count_type));
      elements.back().min_bytes += ascii ? 2 : bytes;
    } else {
      fail("unexpected line '" + line.substr(0, 40) + "'");
    }
    if (words >> extra && w != "comment" && w != "obj_info" && w != "format") fail("unexpected words after '" + w + "'");
  }
  if (!ended) throw InputError(path, 0, 0, "the PLY header does not end: no 'end_header' line in its first 64 KB");
  long double need = static_cast<long double>(end);
  for (const Element& e : elements) {
    need += static_cast<long double>(e.count) * std::max<long double>(e.min_bytes, 1);
    if (need > static_cast<long double>(size)) too_many(path, e.name, e.count, need, size);
  }
}

// OFF: "OFF", then "vertices faces edges", the vertices (x y z per line) and the faces (n, then
// n vertex indices). Read whole here: Assimp's OFF reader trusts the indices and the counts,
// and reads out of bounds on a file that breaks them (a fuzzer found it). A vertex takes at
// least 6 characters ("0 0 0\n"), a face at least 8 ("3 0 1 2\n"): counts beyond the file's
// bytes are refused before anything is read.
void check_off(const std::string& path, std::uintmax_t size) {
  std::ifstream file(path, std::ios::binary);
  std::string line, magic;
  // The lines without their comments, one at a time, with their numbers for the messages.
  int line_no = 0;
  const auto next_line = [&](std::istringstream& words) {
    while (std::getline(file, line)) {
      ++line_no;
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      words.clear();
      words.str(line);
      return true;
    }
    return false;
  };
  const auto fail = [&](const std::string& what) { throw InputError(path, line_no, 0, what); };
  std::istringstream words;
  // Assimp's OFF reader (picked by the .off name) takes any first word, or none, and reads the
  // counts out of what follows (a fuzzer's "OFF0000000000020000000003" and a file of digits
  // asked it for 40 GB): plain OFF only.
  if (!next_line(words) || !(words >> magic)) fail("an empty OFF file");
  if (magic != "OFF")
    fail("an OFF file starts with the word OFF, not '" + magic.substr(0, 20) + "' (COFF, NOFF, ...: convert to OFF or PLY)");
  unsigned long long nv = 0, nf = 0;
  std::string a, b;
  if (!(words >> a)) {
    if (!next_line(words)) fail("the OFF file ends before its counts");
    words >> a;
  }
  words >> b;
  if (!whole(a, nv) || !whole(b, nf)) fail("expected the counts 'vertices faces edges' after OFF");
  const long double need = 6.0L * nv + 8.0L * nf;
  if (need > static_cast<long double>(size)) too_many(path, nv * 6 > nf * 8 ? "vertex" : "face", nv * 6 > nf * 8 ? nv : nf, need, size);
  for (unsigned long long v = 0; v < nv; ++v) {
    double x = 0, y = 0, z = 0;
    if (!next_line(words) || !(words >> x >> y >> z))
      fail("expected vertex " + std::to_string(v + 1) + " of " + std::to_string(nv) + " (three numbers)");
  }
  for (unsigned long long f = 0; f < nf; ++f) {
    unsigned long long n = 0, index = 0;
    std::string w;
    if (!next_line(words) || !(words >> w) || !whole(w, n) || n == 0 || n > 4096)
      fail("expected face " + std::to_string(f + 1) + " of " + std::to_string(nf) + " (its corner count, 1 to 4096)");
    for (unsigned long long k = 0; k < n; ++k)
      if (!(words >> w) || !whole(w, index) || index >= nv)
        fail("face " + std::to_string(f + 1) + ": expected " + std::to_string(n) + " vertex indices from 0 to " +
             std::to_string(nv == 0 ? 0 : nv - 1));
  }
}

}  // namespace

void check_mesh_counts(const std::string& path, std::uintmax_t size) {
  const size_t dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : lower(path.substr(dot + 1));
  if (ext == "ply") check_ply(path, size);
  else if (ext == "off") check_off(path, size);
}

}  // namespace manikin
