// The studio: a person as a co-operating agent, in the browser. A StudioSession holds one
// open scenario (its YAML text, the scenario read back from it, the shared scene geometry and
// the collision world), runs the planner on a thread of its own, and lets a person pause,
// step and watch it, answer its stalls (a step, a posture, a guide of postures or points, the
// automatic escape), undo, edit the scene, switch members, evaluate and save. Every answer is
// turned into the YAML item it will be saved as and read back before it is applied, so the saved
// file replays, with `manikin plan`, the plan the person saw. serve_studio puts a session behind
// a local HTTP server (cpp-httplib; events by server-sent events). docs/studio.md, web/API.md.
//
// The studio layer sits above io (it reads and writes scenario files) and below the apps.
#pragma once

#include "manikin/mocap_stream.hpp"
#include "manikin/retarget.hpp"
#include "manikin/scenario.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace manikin {

// One event for the pages: `type` is the SSE event name (snapshot, stall, result, scene,
// population, message), `data` its JSON text (web/API.md).
struct StudioEvent {
  long long seq = 0;
  std::string type;
  std::string data;
};

class StudioSession {
 public:
  // Opens a scenario file. Throws InputError (located) when it cannot be read.
  explicit StudioSession(const std::string& file);
  ~StudioSession();  // cancels the run and joins its thread
  StudioSession(const StudioSession&) = delete;
  StudioSession& operator=(const StudioSession&) = delete;

  // One command of web/API.md (`{"cmd": ..., ...}`) and its reply. Throws InputError on a
  // malformed or impossible command: the reply is then an error naming what was wrong.
  nlohmann::json command(const nlohmann::json& request);

  nlohmann::json scene_json() const;     // GET /api/scene
  nlohmann::json state_json() const;     // GET /api/state: the latest snapshot
  // GET /api/result: result.json of the last finished plan (as `manikin plan` writes it).
  // Throws InputError when none has finished.
  nlohmann::json result_json() const;

  // Events newer than `after` (sequence numbers from 1), waiting up to `timeout_s` for one.
  // A reader that fell behind the kept events gets the latest snapshot and a scene event first.
  std::vector<StudioEvent> events_after(long long after, double timeout_s) const;
  long long last_event() const;

  // Live motion capture (docs/mocap.md): a frame of markers (from the UDP receiver or the
  // page's `mocap_frame` command) retargeted onto the open scenario's member with the live
  // mapping (default upper_body_13: markers in the scene's frame), warm-started from the last
  // frame, and published as a `live` event (posture, link poses, the markers placed, the
  // residual RMS, the latency from `frame.received` to the posture). One frame at a time:
  // a frame that arrives while another is solved is dropped (counted), never queued.
  // Throws InputError when the frame has none of the mapping's markers.
  void live_frame(const MarkerFrame& frame);
  void set_live_mapping(const MarkerMapping& mapping);
  // Frames taken and dropped, the last frame, latency percentiles (ms) of the last 1000.
  nlohmann::json live_json() const;

  // The folder of the opened scenario: the only files the server serves besides its assets.
  std::string folder() const;
  // The scenario as it is now (edits applied), for tests.
  Scenario scenario() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// How serve_studio listens.
struct StudioServerOptions {
  std::string host = "127.0.0.1";
  int port = 8421;                 // 0: any free port
  std::string assets;              // the bundled page (index.html, app.js, app.css)
  int threads = 48;                // HTTP worker threads (each open page holds one for events)
  size_t max_body = 256 * 1024;    // bytes of a request body
  // Called once the socket is bound, with the URL to open (the CLI prints it).
  std::function<void(const std::string& url)> on_listening;
  // Live motion capture: "udp://HOST:PORT" to listen for marker datagrams (mocap_stream.hpp)
  // and drive the manikin (StudioSession::live_frame); empty: none. Port 0: any free port.
  std::string mocap_udp;
  std::function<void(const std::string& url)> on_mocap_listening;
};

// Serves a session: the page, the API and the events (web/API.md) on one port.
class StudioServer {
 public:
  StudioServer(StudioSession& session, StudioServerOptions options);
  ~StudioServer();
  // Binds and serves on this thread; returns after stop(). Throws InputError when the host is
  // not an IP address or the address cannot be bound (a port in use).
  void run();
  // From any thread (a signal watcher, a test): run() returns soon after.
  void stop();
  int port() const;  // after binding

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manikin
