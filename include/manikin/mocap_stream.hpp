// The live motion-capture stream: marker frames over UDP, one frame per datagram, as lab
// systems send them (Vicon, Qualisys and OptiTrack bridges all have a "send a UDP packet per
// frame" mode), in JSON for scripts or in a small binary layout for speed. docs/mocap-stream.md
// states both formats byte for byte.
//
// A live stream must never fall behind: the receiver keeps only the newest frame. Before it
// hands a frame on it reads everything already waiting in the socket and keeps the last
// datagram, so a slow consumer sees fewer frames, never older ones; a frame numbered at or
// below the last one delivered (reordered or repeated by the network) is dropped, unless the
// stream was silent for a second before it (a sender that started again). Nothing is queued
// but what the operating system's socket buffer holds.
//
// The datagram is the input boundary: anything malformed is an InputError whose message reads
// "datagram: byte 12: expected ..." (binary) or names the JSON key; the decoder never reads
// outside the buffer. Boost.Asio stays behind src/mocap/stream.cpp.
#pragma once

#include "manikin/core.hpp"
#include "manikin/mocap.hpp"

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace manikin {

// Limits of one datagram (both formats): more markers, or longer labels, are refused.
inline constexpr std::size_t kMaxDatagramMarkers = 1024;
inline constexpr std::size_t kMaxMarkerLabelBytes = 64;
// The largest UDP payload over IPv4: a frame that encodes larger cannot be sent.
inline constexpr std::size_t kMaxDatagramBytes = 65507;

// One frame of markers as it arrived.
struct MarkerFrame {
  std::uint64_t frame = 0;            // the sender's frame number (increasing)
  double time = 0;                    // s, the sender's clock
  std::vector<std::string> labels;    // in the datagram's order; unique, 1..64 bytes of UTF-8
  std::vector<Vec3> positions;        // per label, m; NaN (all three) where the marker is missing
  // When the receiver read the datagram from the socket (default: never received).
  std::chrono::steady_clock::time_point received;
};

enum class DatagramFormat { json, binary };
const char* to_string(DatagramFormat f);

// One datagram to one frame. The first byte picks the format: '{' JSON, "MKF1" binary.
// InputError for anything malformed: bad JSON, a wrong type, an unknown key, a non-finite
// number, more than kMaxDatagramMarkers markers, an empty, duplicate or too long label, a
// length that runs past the end, bytes after the last marker.
MarkerFrame decode_marker_datagram(const char* data, std::size_t n);

// A frame to a datagram, in metres. std::invalid_argument when the frame breaks the limits
// above (labels and positions of different sizes, a bad label, too many markers, and for the
// binary format a frame number above 2^32 - 1 or a coordinate beyond single precision);
// `received` is not sent.
std::string encode_marker_datagram_json(const MarkerFrame& frame);
std::string encode_marker_datagram_binary(const MarkerFrame& frame);
std::string encode_marker_datagram(const MarkerFrame& frame, DatagramFormat format);

// "udp://HOST:PORT" (an IPv6 address in brackets: udp://[::1]:9000), port 1..65535; with
// `listening`, port 0 too (a receiver's "any free port").
struct UdpEndpoint {
  std::string host;
  int port = 0;
};
UdpEndpoint parse_udp_url(const std::string& url, bool listening = false);

struct MarkerReceiverStats {
  std::uint64_t received = 0;      // datagrams read from the socket
  std::uint64_t delivered = 0;     // frames handed to the callback
  std::uint64_t dropped_late = 0;  // superseded by a newer datagram, or numbered at or below the last delivered
  std::uint64_t malformed = 0;     // rejected by decode_marker_datagram (last_error() says why)
  std::uint64_t callback_errors = 0;  // exceptions thrown by the callback (caught; last_error())
  std::uint64_t last_frame = 0;    // the number of the last frame delivered
  // received == delivered + dropped_late + malformed at every snapshot.
};

// Listens on a UDP port and calls the callback, on its own thread, for each frame that is the
// newest when the previous callback returns. The callback may be slow: datagrams that arrive
// meanwhile are drained and only the newest is delivered. A malformed datagram is counted and
// remembered, never fatal; so is an exception from the callback.
class MarkerReceiver {
 public:
  using Callback = std::function<void(const MarkerFrame&)>;

  // Binds host:port (port 0: any free port; port() tells which). InputError when the host
  // does not resolve or the port cannot be bound. Receives nothing until start().
  MarkerReceiver(const std::string& host, int port);
  // Binds and starts.
  MarkerReceiver(const std::string& host, int port, Callback on_frame);
  ~MarkerReceiver();  // stop()
  MarkerReceiver(const MarkerReceiver&) = delete;
  MarkerReceiver& operator=(const MarkerReceiver&) = delete;

  // Starts the receiving thread (once; std::logic_error the second time). Datagrams that
  // arrived since the bind are waiting in the socket: the newest of them comes first.
  void start(Callback on_frame);
  // Closes the socket and joins the thread; returns once a callback in progress has returned.
  // Idempotent. Called from within the callback it does not join (the destructor will).
  void stop();

  int port() const;
  std::string host() const;          // the bound address
  MarkerReceiverStats stats() const;
  std::string last_error() const;    // the last malformed datagram's message ("" if none)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A UDP socket that sends frames to one address (the replay, tests, a bridge).
class MarkerSender {
 public:
  // InputError when the host does not resolve or the port is outside 1..65535.
  MarkerSender(const std::string& host, int port);
  ~MarkerSender();
  MarkerSender(const MarkerSender&) = delete;
  MarkerSender& operator=(const MarkerSender&) = delete;

  // InputError when the datagram exceeds kMaxDatagramBytes or the system refuses to send it.
  // No receiver listening is not an error (UDP cannot tell).
  void send(const MarkerFrame& frame, DatagramFormat format);
  void send_bytes(const char* data, std::size_t n);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct MarkerSendOptions {
  double rate = 0.0;                        // frames per second; 0: the recording's own rate
  DatagramFormat format = DatagramFormat::json;
  int loops = 1;                            // times through the recording; 0: until cancelled
  const std::atomic<bool>* cancel = nullptr;  // set by another thread (Ctrl-C): stops within 50 ms
};

// Replays a recording as a live system would send it: one datagram per frame at the rate, on
// a steady-clock schedule (frame k leaves at start + k / rate, so sleeping late never adds up
// to drift). Frames are numbered from the recording's first frame and keep counting through
// the loops (a receiver drops numbers that go back), and the time field is k / rate. Returns
// the frames sent. InputError naming the recording's file when it has no frames, no rate (and
// none is given), too many markers, a label a datagram cannot carry, or a frame too large for
// one datagram.
std::size_t send_marker_file(const MarkerTrajectory& recording, const std::string& host, int port,
                             const MarkerSendOptions& options = {});

}  // namespace manikin
