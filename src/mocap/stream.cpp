// The live marker stream (mocap_stream.hpp): the datagram codec, the receiver with its
// drop policy, the sender and the replay of a recording. Boost.Asio and nlohmann_json stay
// in this file.
#include "manikin/mocap_stream.hpp"

#include "manikin/text.hpp"
#include "mocap_internal.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/udp.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <thread>

namespace manikin {

namespace asio = boost::asio;
using asio::ip::udp;
using ojson = nlohmann::ordered_json;  // keeps the sender's marker order
using Clock = std::chrono::steady_clock;

namespace {

constexpr char kMagic[4] = {'M', 'K', 'F', '1'};
constexpr std::size_t kHeaderBytes = 4 + 4 + 8 + 2;  // magic, frame, time, marker count
const double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(const std::string& what) { throw InputError("datagram: " + what); }
[[noreturn]] void fail_at(std::size_t byte, const std::string& what) {
  fail("byte " + std::to_string(byte) + ": " + what);
}

// Text that came off the network, made safe for a message (and for the JSON of a page that
// may show it): bytes outside printable ASCII become '?', at most 40 characters.
std::string shown(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (out.size() >= 40) return out + "...";
    const auto u = static_cast<unsigned char>(c);
    out += u >= 0x20 && u < 0x7f ? c : '?';
  }
  return out;
}
std::string in_quotes(std::string_view s) { return "\"" + shown(s) + "\""; }

bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // the range of the second byte (overlongs, surrogates)
    if (c < 0x80) len = 1;
    else if (c >= 0xc2 && c <= 0xdf) len = 2;
    else if (c == 0xe0) len = 3, lo = 0xa0;
    else if (c >= 0xe1 && c <= 0xef) len = 3, hi = c == 0xed ? 0x9f : 0xbf;
    else if (c == 0xf0) len = 4, lo = 0x90;
    else if (c >= 0xf1 && c <= 0xf3) len = 4;
    else if (c == 0xf4) len = 4, hi = 0x8f;
    else return false;
    if (s.size() - i < len) return false;
    for (std::size_t k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xbf)) return false;
    }
    i += len;
  }
  return true;
}

// Why a label cannot travel in a datagram ("" when it can). Control characters and invalid
// UTF-8 are refused because labels end up in messages and in the studio's JSON.
std::string label_problem(std::string_view label) {
  if (label.empty()) return "is empty";
  if (label.size() > kMaxMarkerLabelBytes)
    return "has " + std::to_string(label.size()) + " bytes, more than " + std::to_string(kMaxMarkerLabelBytes);
  for (char c : label)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "has a control character";
  if (!valid_utf8(label)) return "is not valid UTF-8";
  return "";
}

// The first label that appears twice, or nullptr.
const std::string* duplicate_label(const std::vector<std::string>& labels) {
  if (labels.size() < 2) return nullptr;
  std::vector<const std::string*> sorted(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) sorted[i] = &labels[i];
  std::sort(sorted.begin(), sorted.end(), [](const std::string* a, const std::string* b) { return *a < *b; });
  for (std::size_t i = 1; i < sorted.size(); ++i)
    if (*sorted[i] == *sorted[i - 1]) return sorted[i];
  return nullptr;
}

bool is_gap(const Vec3& p) { return std::isnan(p.x()) || std::isnan(p.y()) || std::isnan(p.z()); }

// ---- binary --------------------------------------------------------------------------------

// Little-endian fields read one byte at a time, so the layout does not depend on the host's
// byte order; every read checks the remaining length first.
struct Reader {
  const unsigned char* p;
  std::size_t n;
  std::size_t pos = 0;

  void need(std::size_t k, const char* what) const {
    if (n - pos < k)
      fail_at(pos, std::string("expected ") + what + " (" + std::to_string(k) + " byte" + (k == 1 ? "" : "s") +
                       "), but the datagram ends after " + std::to_string(n) + " bytes");
  }
  std::uint64_t uint(std::size_t k, const char* what) {
    need(k, what);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < k; ++i) v |= std::uint64_t(p[pos + i]) << (8 * i);
    pos += k;
    return v;
  }
};

MarkerFrame decode_binary(const unsigned char* p, std::size_t n) {
  Reader r{p, n};
  r.need(4, "the magic \"MKF1\"");
  r.pos = 4;  // the caller checked the magic
  MarkerFrame f;
  f.frame = r.uint(4, "the frame number (u32)");
  const std::size_t time_at = r.pos;
  f.time = std::bit_cast<double>(r.uint(8, "the time (f64, s)"));
  if (!std::isfinite(f.time)) fail_at(time_at, "the time is not a finite number");
  const std::size_t count_at = r.pos;
  const std::size_t count = r.uint(2, "the marker count (u16)");
  if (count > kMaxDatagramMarkers)
    fail_at(count_at, std::to_string(count) + " markers, more than the " + std::to_string(kMaxDatagramMarkers) +
                          " a datagram may carry");
  // The smallest marker takes 1 + 1 + 12 bytes: a count the rest cannot hold is refused before
  // anything is allocated for it.
  if ((n - r.pos) / 14 < count)
    fail_at(count_at, std::to_string(count) + " markers need at least " + std::to_string(count * 14) +
                          " more bytes, the datagram has " + std::to_string(n - r.pos));
  f.labels.reserve(count);
  f.positions.reserve(count);
  for (std::size_t m = 0; m < count; ++m) {
    const std::size_t label_at = r.pos;
    const std::size_t len = r.uint(1, "a marker's label length (u8)");
    r.need(len, "the marker's label");
    std::string label(reinterpret_cast<const char*>(p + r.pos), len);
    if (const std::string why = label_problem(label); !why.empty())
      fail_at(label_at, "marker " + std::to_string(m) + "'s label " + (len ? in_quotes(label) + " " : "") + why);
    r.pos += len;
    const std::size_t xyz_at = r.pos;
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      v[k] = std::bit_cast<float>(static_cast<std::uint32_t>(r.uint(4, "a coordinate (f32, m)")));
    if (is_gap(v)) v.setConstant(kNaN);
    else if (!v.allFinite()) fail_at(xyz_at, "marker " + in_quotes(label) + ": an infinite coordinate");
    f.labels.push_back(std::move(label));
    f.positions.push_back(v);
  }
  if (r.pos != n)
    fail_at(r.pos, std::to_string(n - r.pos) + " bytes after the last marker (the count says " + std::to_string(count) + ")");
  if (const std::string* d = duplicate_label(f.labels)) fail("the marker label " + in_quotes(*d) + " appears twice");
  return f;
}

// ---- JSON ----------------------------------------------------------------------------------

std::string type_of(const ojson& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

// nlohmann's message without its "[json.exception...] parse error at line 1, column 9: " head.
std::string json_reason(const std::string& what) {
  std::string s = what;
  if (const auto b = s.find("] "); b != std::string::npos) s = s.substr(b + 2);
  if (s.rfind("parse error", 0) == 0)
    if (const auto c = s.find(": "); c != std::string::npos) s = s.substr(c + 2);
  // It quotes what it read, which came off the network: printable ASCII only, bounded.
  std::string out;
  for (char c : s) {
    if (out.size() >= 160) return out + "...";
    const auto u = static_cast<unsigned char>(c);
    out += u >= 0x20 && u < 0x7f ? c : '?';
  }
  return out;
}

double json_number(const ojson& v, const std::string& where) {
  if (!v.is_number()) fail(where + ": expected a number, got " + type_of(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(where + ": not a finite number");
  return d;
}

MarkerFrame decode_json(const char* data, std::size_t n) {
  // The parser's callback sees every key, so that a repeated one (which the parsed object
  // would silently overwrite) is caught, and stops nesting a frame never has before any of
  // it is built. Depths: the frame 0, "markers" 1, a position 2.
  std::string top_key;
  std::size_t top_keys = 0, marker_keys = 0;
  std::vector<std::string> marker_labels;
  auto callback = [&](int depth, nlohmann::json::parse_event_t event, ojson& parsed) {
    using E = nlohmann::json::parse_event_t;
    if ((event == E::object_start || event == E::array_start) && depth >= 3)
      fail("nested deeper than a frame's {\"markers\": {\"LABEL\": [x, y, z]}}");
    if (event == E::key) {
      if (depth == 1) {
        top_key = parsed.get<std::string>();
        ++top_keys;
      } else if (depth == 2 && top_key == "markers") {
        if (++marker_keys > kMaxDatagramMarkers)
          fail("\"markers\": more than the " + std::to_string(kMaxDatagramMarkers) + " markers a datagram may carry");
        marker_labels.push_back(parsed.get<std::string>());
      }
    }
    return true;
  };
  ojson doc;
  try {
    doc = ojson::parse(data, data + n, callback);
  } catch (const nlohmann::json::parse_error& e) {
    fail_at(e.byte > 0 ? e.byte - 1 : 0, "invalid JSON: " + json_reason(e.what()));
  } catch (const nlohmann::json::exception& e) {  // a number out of range, ...
    fail("invalid JSON: " + json_reason(e.what()));
  }
  if (!doc.is_object()) fail("expected a JSON object {\"frame\": ..., \"markers\": {...}}");
  if (doc.size() != top_keys) {
    std::vector<std::string> keys;
    for (auto it = doc.begin(); it != doc.end(); ++it) keys.push_back(it.key());
    fail("a key appears twice in the frame (" + shown(join_words(keys)) + ")");
  }
  static const std::vector<std::string> known = {"frame", "time", "units", "markers"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      fail("unknown key " + in_quotes(it.key()) + suggestion(shown(it.key()), known));

  MarkerFrame f;
  const auto frame = doc.find("frame");
  if (frame == doc.end()) fail("the key \"frame\" (the frame number) is missing");
  if (frame->is_number_unsigned()) f.frame = frame->get<std::uint64_t>();
  else if (frame->is_number_integer()) fail("\"frame\": expected a frame number >= 0, got " + frame->dump());
  else fail("\"frame\": expected an integer frame number, got " + (frame->is_number() ? frame->dump() : type_of(*frame)));
  const auto time = doc.find("time");
  if (time == doc.end()) fail("the key \"time\" (s) is missing");
  f.time = json_number(*time, "\"time\"");

  double scale = 1.0;
  if (const auto units = doc.find("units"); units != doc.end()) {
    if (!units->is_string()) fail("\"units\": expected \"mm\", \"cm\" or \"m\", got " + type_of(*units));
    scale = mocap_detail::length_unit_factor(units->get<std::string>());
    if (scale == 0.0) fail("\"units\": expected \"mm\", \"cm\" or \"m\", got " + in_quotes(units->get<std::string>()));
  }
  const auto markers = doc.find("markers");
  if (markers == doc.end()) fail("the key \"markers\" is missing");
  if (!markers->is_object()) fail("\"markers\": expected an object {\"LABEL\": [x, y, z] or null, ...}, got " + type_of(*markers));
  if (markers->size() != marker_labels.size()) {
    if (const std::string* d = duplicate_label(marker_labels)) fail("the marker label " + in_quotes(*d) + " appears twice");
  }
  f.labels.reserve(markers->size());
  f.positions.reserve(markers->size());
  for (auto it = markers->begin(); it != markers->end(); ++it) {
    const std::string& label = it.key();
    if (const std::string why = label_problem(label); !why.empty())
      fail("\"markers\": the label " + in_quotes(label) + " " + why);
    const std::string where = "\"markers\": " + in_quotes(label);
    const ojson& v = it.value();
    Vec3 p = Vec3::Constant(kNaN);  // null or [] is a gap
    if (v.is_array() && v.size() == 3) {
      for (int k = 0; k < 3; ++k) p[k] = json_number(v[static_cast<std::size_t>(k)], where + "[" + std::to_string(k) + "]") * scale;
      if (!p.allFinite()) fail(where + ": not a finite position");
    } else if (!v.is_null() && !(v.is_array() && v.empty())) {
      fail(where + ": expected [x, y, z] or null (a gap), got " + (v.is_array() ? "an array of " + std::to_string(v.size()) : type_of(v)));
    }
    f.labels.push_back(label);
    f.positions.push_back(p);
  }
  return f;
}

// The encoders' precondition: a frame a datagram can carry.
void check_encodable(const MarkerFrame& f) {
  if (f.labels.size() != f.positions.size())
    throw std::invalid_argument("marker frame: " + std::to_string(f.labels.size()) + " labels but " +
                                std::to_string(f.positions.size()) + " positions");
  if (f.labels.size() > kMaxDatagramMarkers)
    throw std::invalid_argument("marker frame: " + std::to_string(f.labels.size()) + " markers, more than " +
                                std::to_string(kMaxDatagramMarkers));
  for (const std::string& l : f.labels)
    if (const std::string why = label_problem(l); !why.empty())
      throw std::invalid_argument("marker frame: the label " + in_quotes(l) + " " + why);
  if (const std::string* d = duplicate_label(f.labels))
    throw std::invalid_argument("marker frame: the label " + in_quotes(*d) + " appears twice");
  if (!std::isfinite(f.time)) throw std::invalid_argument("marker frame: the time is not finite");
  for (std::size_t m = 0; m < f.positions.size(); ++m)
    if (!is_gap(f.positions[m]) && !f.positions[m].allFinite())
      throw std::invalid_argument("marker frame: marker " + in_quotes(f.labels[m]) + " has an infinite coordinate");
}

void put(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

// ---- sockets -------------------------------------------------------------------------------

void check_port(int port, int lowest, const std::string& host) {
  if (port < lowest || port > 65535)
    throw InputError("udp: port " + std::to_string(port) + " for " + shown(host) + " is outside " +
                     std::to_string(lowest) + "..65535");
}

// A numeric address as it is, a name through the resolver (IPv4 preferred, so that
// "localhost" means the same on both ends).
udp::endpoint resolve(asio::io_context& io, const std::string& host, int port) {
  boost::system::error_code ec;
  const asio::ip::address a = asio::ip::make_address(host, ec);
  if (!ec) return udp::endpoint(a, static_cast<unsigned short>(port));
  udp::resolver resolver(io);
  const auto results = resolver.resolve(host, std::to_string(port), ec);
  if (ec || results.empty())
    throw InputError("udp: cannot resolve the host " + in_quotes(host) + (ec ? ": " + ec.message() : ""));
  for (const auto& r : results)
    if (r.endpoint().address().is_v4()) return r.endpoint();
  return results.begin()->endpoint();
}

std::string endpoint_text(const udp::endpoint& e) {
  const std::string a = e.address().to_string();
  return (e.address().is_v6() ? "[" + a + "]" : a) + ":" + std::to_string(e.port());
}

}  // namespace

const char* to_string(DatagramFormat f) { return f == DatagramFormat::json ? "json" : "binary"; }

MarkerFrame decode_marker_datagram(const char* data, std::size_t n) {
  if (n == 0 || data == nullptr) fail_at(0, "an empty datagram (expected '{' for JSON or \"MKF1\" for binary)");
  if (data[0] == '{') return decode_json(data, n);
  if (n >= 4 && std::memcmp(data, kMagic, 4) == 0) return decode_binary(reinterpret_cast<const unsigned char*>(data), n);
  fail_at(0, "expected '{' (a JSON frame) or the magic \"MKF1\" (a binary frame), got " +
                 in_quotes(std::string_view(data, std::min<std::size_t>(n, 4))));
}

std::string encode_marker_datagram_json(const MarkerFrame& f) {
  check_encodable(f);
  ojson markers = ojson::object();
  for (std::size_t m = 0; m < f.labels.size(); ++m) {
    const Vec3& p = f.positions[m];
    markers[f.labels[m]] = is_gap(p) ? ojson(nullptr) : ojson::array({p.x(), p.y(), p.z()});
  }
  ojson doc = ojson::object();
  doc["frame"] = f.frame;
  doc["time"] = f.time;
  doc["units"] = "m";
  doc["markers"] = std::move(markers);
  return doc.dump();
}

std::string encode_marker_datagram_binary(const MarkerFrame& f) {
  check_encodable(f);
  if (f.frame > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("marker frame: frame number " + std::to_string(f.frame) +
                                " does not fit the binary format's u32");
  // A coordinate beyond single precision would arrive as an infinity, which the decoder refuses.
  for (std::size_t m = 0; m < f.positions.size(); ++m)
    if (!is_gap(f.positions[m]) && f.positions[m].cwiseAbs().maxCoeff() > std::numeric_limits<float>::max())
      throw std::invalid_argument("marker frame: marker " + in_quotes(f.labels[m]) + " lies beyond the binary format's f32 range");
  std::string out;
  std::size_t size = kHeaderBytes;
  for (const std::string& l : f.labels) size += 1 + l.size() + 12;
  out.reserve(size);
  out.append(kMagic, 4);
  put(out, f.frame, 4);
  put(out, std::bit_cast<std::uint64_t>(f.time), 8);
  put(out, f.labels.size(), 2);
  for (std::size_t m = 0; m < f.labels.size(); ++m) {
    put(out, f.labels[m].size(), 1);
    out += f.labels[m];
    const Vec3& p = f.positions[m];
    const bool gap = is_gap(p);
    for (int k = 0; k < 3; ++k)
      put(out, std::bit_cast<std::uint32_t>(gap ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(p[k])), 4);
  }
  return out;
}

std::string encode_marker_datagram(const MarkerFrame& frame, DatagramFormat format) {
  return format == DatagramFormat::json ? encode_marker_datagram_json(frame) : encode_marker_datagram_binary(frame);
}

UdpEndpoint parse_udp_url(const std::string& url, bool listening) {
  auto bad = [&](const std::string& why) -> InputError {
    return InputError(in_quotes(url) + " is not a UDP address: " + why + " (expected udp://HOST:PORT, for example udp://127.0.0.1:9000)");
  };
  const std::string scheme = "udp://";
  if (url.rfind(scheme, 0) != 0) throw bad("it does not start with udp://");
  const std::string rest = url.substr(scheme.size());
  UdpEndpoint e;
  std::size_t colon;
  if (!rest.empty() && rest[0] == '[') {
    const std::size_t close = rest.find(']');
    if (close == std::string::npos) throw bad("the IPv6 address has no closing ']'");
    e.host = rest.substr(1, close - 1);
    colon = close + 1;
    if (colon >= rest.size() || rest[colon] != ':') throw bad("no :PORT after the address");
  } else {
    colon = rest.rfind(':');
    if (colon == std::string::npos) throw bad("no :PORT");
    e.host = rest.substr(0, colon);
    if (e.host.find(':') != std::string::npos) throw bad("an IPv6 address goes in brackets, udp://[::1]:9000");
  }
  if (e.host.empty()) throw bad("no host");
  for (char c : e.host)
    if (static_cast<unsigned char>(c) <= 0x20 || c == '/' || c == '@' || c == '?' || c == '#' || static_cast<unsigned char>(c) >= 0x7f)
      throw bad("the host has a character a host cannot have");
  const std::string port = rest.substr(colon + 1);
  int p = 0;
  const auto r = std::from_chars(port.data(), port.data() + port.size(), p);
  if (port.empty() || r.ec != std::errc() || r.ptr != port.data() + port.size() || port[0] == '+' || port[0] == '-')
    throw bad("the port " + in_quotes(port) + " is not a number");
  const int lowest = listening ? 0 : 1;
  if (p < lowest || p > 65535) throw bad("the port " + port + " is outside " + std::to_string(lowest) + "..65535");
  e.port = p;
  return e;
}

// ---- MarkerReceiver ------------------------------------------------------------------------

namespace {
// The receiver whose thread this is, so that stop() from within its callback does not join
// itself (nor wait on a stop() in progress elsewhere that is joining it).
thread_local const void* current_receiver = nullptr;
}  // namespace

struct MarkerReceiver::Impl {
  asio::io_context io;
  udp::socket socket{io};
  std::string host;
  int port = 0;
  Callback on_frame;
  std::thread thread;
  bool started = false, stopped = false;
  std::mutex control;  // start() and stop() from different threads

  // Two buffers, so that draining swaps instead of copying: `kept` holds the newest datagram.
  // 64 KiB: no UDP datagram over IPv4 or (non-jumbo) IPv6 is cut.
  std::vector<char> kept = std::vector<char>(65536), spare = std::vector<char>(65536);
  udp::endpoint kept_from, spare_from;
  bool have_last = false;        // the receiving thread's own
  std::uint64_t last_number = 0;
  Clock::time_point last_at{};   // when the last delivered frame was read

  mutable std::mutex stats_mutex;  // one update per delivery: every snapshot adds up
  MarkerReceiverStats stats;
  std::string last_error;

  // The socket stays non-blocking for the synchronous reads of the drain; Asio's own wait is
  // unaffected.
  void wait() {
    socket.async_wait(udp::socket::wait_read, [this](const boost::system::error_code& ec) {
      if (ec) {
        // Cancelled: stop() is under way. Anything else ends the receiving; it says why.
        if (ec != asio::error::operation_aborted) {
          std::lock_guard lock(stats_mutex);
          last_error = "udp: waiting for datagrams failed: " + ec.message();
        }
        return;
      }
      on_readable();
      wait();
    });
  }

  void on_readable() {
    // Everything already waiting, the newest kept: a bounded number of reads, so that a
    // sender faster than the reads cannot keep this loop from delivering.
    constexpr int kMaxDrain = 4096;
    std::size_t n = 0, reads = 0;
    Clock::time_point at;
    std::string read_error;
    for (int k = 0; k < kMaxDrain; ++k) {
      boost::system::error_code ec;
      const std::size_t m = socket.receive_from(asio::buffer(spare), spare_from, 0, ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) break;
      if (ec) {
        read_error = "udp: receive: " + ec.message();
        break;
      }
      at = Clock::now();
      std::swap(kept, spare);
      std::swap(kept_from, spare_from);
      n = m;
      ++reads;
    }
    if (!read_error.empty()) {  // what the system said; the datagrams read before still count
      std::lock_guard lock(stats_mutex);
      last_error = read_error;
    }
    if (reads == 0) return;
    MarkerFrame frame;
    std::string error;
    bool late = false;
    try {
      frame = decode_marker_datagram(kept.data(), n);
      // Numbered at or below the last: reordered or repeated by the network, unless the
      // stream was silent for a second or more before it: then a sender that started again
      // (a second replay, a restarted capture), whose count starts anew.
      const bool restarted = have_last && at - last_at >= std::chrono::seconds(1);
      late = have_last && !restarted && frame.frame <= last_number;
    } catch (const InputError& e) {
      error = endpoint_text(kept_from) + ": " + e.message();
    }
    {
      std::lock_guard lock(stats_mutex);
      stats.received += reads;
      stats.dropped_late += reads - 1 + (late ? 1 : 0);
      if (!error.empty()) {
        ++stats.malformed;
        last_error = error;
      } else if (!late) {
        ++stats.delivered;
        stats.last_frame = frame.frame;
      }
    }
    if (!error.empty() || late) return;
    have_last = true;
    last_number = frame.frame;
    last_at = at;
    frame.received = at;
    try {
      on_frame(frame);
    } catch (const std::exception& e) {
      std::lock_guard lock(stats_mutex);
      ++stats.callback_errors;
      last_error = std::string("marker receiver: the callback threw: ") + e.what();
    } catch (...) {
      std::lock_guard lock(stats_mutex);
      ++stats.callback_errors;
      last_error = "marker receiver: the callback threw something that is not a std::exception";
    }
  }
};

MarkerReceiver::MarkerReceiver(const std::string& host, int port) : impl_(std::make_unique<Impl>()) {
  check_port(port, 0, host);
  const udp::endpoint ep = resolve(impl_->io, host, port);
  boost::system::error_code ec;
  impl_->socket.open(ep.protocol(), ec);
  if (!ec) impl_->socket.bind(ep, ec);
  if (!ec) impl_->socket.non_blocking(true, ec);
  if (ec) throw InputError("udp: cannot listen on " + endpoint_text(ep) + ": " + ec.message());
  const udp::endpoint local = impl_->socket.local_endpoint(ec);
  if (ec) throw InputError("udp: cannot tell the bound port: " + ec.message());
  impl_->host = local.address().to_string();
  impl_->port = local.port();
}

MarkerReceiver::MarkerReceiver(const std::string& host, int port, Callback on_frame) : MarkerReceiver(host, port) {
  start(std::move(on_frame));
}

MarkerReceiver::~MarkerReceiver() { stop(); }

void MarkerReceiver::start(Callback on_frame) {
  if (!on_frame) throw std::invalid_argument("MarkerReceiver::start: an empty callback");
  std::lock_guard lock(impl_->control);
  if (impl_->started || impl_->stopped) throw std::logic_error("MarkerReceiver::start: already started or stopped");
  impl_->started = true;
  impl_->on_frame = std::move(on_frame);
  impl_->wait();
  impl_->thread = std::thread([impl = impl_.get()] {
    current_receiver = impl;
    try {
      impl->io.run();
    } catch (const std::exception& e) {  // not a datagram's fault (those are caught): memory, ...
      std::lock_guard lock(impl->stats_mutex);
      impl->last_error = std::string("marker receiver stopped: ") + e.what();
    } catch (...) {
      std::lock_guard lock(impl->stats_mutex);
      impl->last_error = "marker receiver stopped: an unknown exception";
    }
  });
}

void MarkerReceiver::stop() {
  // run() returns once the handler in progress (a callback, perhaps) has returned.
  impl_->io.stop();
  if (current_receiver == impl_.get()) return;  // from the callback: the owner joins later
  std::lock_guard lock(impl_->control);
  impl_->stopped = true;
  if (impl_->thread.joinable()) impl_->thread.join();
  boost::system::error_code ec;
  impl_->socket.close(ec);  // only now: the thread no longer uses it
}

int MarkerReceiver::port() const { return impl_->port; }
std::string MarkerReceiver::host() const { return impl_->host; }

MarkerReceiverStats MarkerReceiver::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->stats;
}

std::string MarkerReceiver::last_error() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->last_error;
}

// ---- MarkerSender, send_marker_file ----------------------------------------------------------

struct MarkerSender::Impl {
  asio::io_context io;
  udp::socket socket{io};
  udp::endpoint to;
};

MarkerSender::MarkerSender(const std::string& host, int port) : impl_(std::make_unique<Impl>()) {
  check_port(port, 1, host);
  impl_->to = resolve(impl_->io, host, port);
  boost::system::error_code ec;
  impl_->socket.open(impl_->to.protocol(), ec);
  if (ec) throw InputError("udp: cannot open a socket to " + endpoint_text(impl_->to) + ": " + ec.message());
}

MarkerSender::~MarkerSender() = default;

void MarkerSender::send_bytes(const char* data, std::size_t n) {
  if (n > kMaxDatagramBytes)
    throw InputError("udp: a datagram of " + std::to_string(n) + " bytes is larger than the " +
                     std::to_string(kMaxDatagramBytes) + " UDP can carry");
  // Unconnected: a port nobody listens on yet is no error (a receiver may start later).
  boost::system::error_code ec;
  impl_->socket.send_to(asio::buffer(data, n), impl_->to, 0, ec);
  if (ec) throw InputError("udp: cannot send to " + endpoint_text(impl_->to) + ": " + ec.message());
}

void MarkerSender::send(const MarkerFrame& frame, DatagramFormat format) {
  const std::string bytes = encode_marker_datagram(frame, format);
  send_bytes(bytes.data(), bytes.size());
}

std::size_t send_marker_file(const MarkerTrajectory& rec, const std::string& host, int port,
                             const MarkerSendOptions& options) {
  const std::string file = rec.file.empty() ? "recording" : rec.file;
  auto bad = [&](const std::string& why) { return InputError(file, 0, 0, why); };
  const std::size_t markers = rec.labels.size(), frames = rec.frame_count();
  if (markers == 0 || frames == 0) throw bad("no marker frames to send");
  if (markers > kMaxDatagramMarkers)
    throw bad(std::to_string(markers) + " markers, more than the " + std::to_string(kMaxDatagramMarkers) +
              " a datagram may carry");
  for (const std::string& l : rec.labels)
    if (const std::string why = label_problem(l); !why.empty())
      throw bad("the marker label " + in_quotes(l) + " " + why + " (a datagram's labels are 1 to " +
                std::to_string(kMaxMarkerLabelBytes) + " bytes of UTF-8)");
  if (const std::string* d = duplicate_label(rec.labels))
    throw bad("the marker label " + in_quotes(*d) + " appears twice; a datagram's labels must be unique");
  if (options.rate < 0 || !std::isfinite(options.rate)) throw bad("the rate must be a positive number of frames per second");
  const double rate = options.rate > 0 ? options.rate : rec.rate;
  if (!(rate > 0) || !std::isfinite(rate)) throw bad("the recording states no frame rate; give one (--rate HZ)");
  if (options.loops < 0) throw bad("the loop count must be 0 (until stopped) or more");

  MarkerSender sender(host, port);
  MarkerFrame f;
  f.labels = rec.labels;
  f.positions.resize(markers);
  const std::uint64_t first = rec.first_frame > 0 ? static_cast<std::uint64_t>(rec.first_frame) : 0;
  const auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };
  const Clock::time_point t0 = Clock::now();
  std::size_t k = 0;  // frames sent, over all loops
  for (int loop = 0; options.loops == 0 || loop < options.loops; ++loop) {
    for (std::size_t i = 0; i < frames; ++i, ++k) {
      // Due at t0 + k / rate, not "a period after the last send": late wake-ups do not add up.
      const auto due = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(double(k) / rate));
      // Slept in slices, so that a cancel at a low rate is seen within 50 ms.
      for (;;) {
        if (cancelled()) return k;
        const auto now = Clock::now();
        if (now >= due) break;
        std::this_thread::sleep_until(std::min(due, now + std::chrono::milliseconds(50)));
      }
      f.frame = first + k;
      f.time = double(k) / rate;
      for (std::size_t m = 0; m < markers; ++m) f.positions[m] = rec.at(i, m);
      if (options.format == DatagramFormat::binary && f.frame > std::numeric_limits<std::uint32_t>::max())
        return k;  // four billion frames: the binary format's numbers end here
      const std::string bytes = encode_marker_datagram(f, options.format);
      if (bytes.size() > kMaxDatagramBytes)
        throw bad("frame " + std::to_string(i) + " encodes to " + std::to_string(bytes.size()) + " bytes, more than the " +
                  std::to_string(kMaxDatagramBytes) + " one UDP datagram carries (try --format binary)");
      sender.send_bytes(bytes.data(), bytes.size());
    }
  }
  return k;
}

}  // namespace manikin
