// The studio: the session (a person's answers at a stall, undo, edits, save and replay from the
// command line) and the server (HTTP, the WebSocket, the safety of a local server).
#include "manikin/collision.hpp"
#include "manikin/mocap.hpp"
#include "manikin/result.hpp"
#include "manikin/scenario_edit.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/studio.hpp"
#include "manikin/study.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

using namespace manikin;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kHousing = std::string(MANIKIN_SOURCE_DIR) + "/examples/maintenance/housing-male-p50.yaml";

// A copy of the housing example in a fresh folder (saving writes beside the scenario).
std::string housing_copy(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / ("manikin-studio-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(kHousing, dir / "housing.yaml");
  return (dir / "housing.yaml").string();
}

json wait_state(StudioSession& s, const std::string& state, double timeout_s = 30) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  json j;
  while (std::chrono::steady_clock::now() < until) {
    j = s.state_json();
    if (j.value("state", "") == state) return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ADD_FAILURE() << "state " << state << " not reached; last: " << j.value("state", "?");
  return j;
}

const std::vector<std::vector<double>> kViaPoints = {{0.14, -0.20, 1.00}, {0.18, -0.20, 1.10}};

}  // namespace

TEST(StudioSession, StallsWaitsForThePersonAndReachesWithTheirGuide) {
  StudioSession s(housing_copy("guide"));
  EXPECT_EQ(s.state_json()["state"], "idle");
  s.command({{"cmd", "run"}});
  const json stalled = wait_state(s, "stalled");
  ASSERT_TRUE(stalled["stall"].is_object());
  EXPECT_EQ(stalled["stall"]["stall"], 1);
  EXPECT_EQ(stalled["stall"]["kind"], "repeated_posture");
  EXPECT_NE(stalled["stall"]["reason"].get<std::string>().find("cm from the target"), std::string::npos);
  EXPECT_GT(stalled["distance"].get<double>(), 0.2);  // wedged under the opening, as the example says
  // It waits: nothing moves while the person thinks.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(s.state_json()["iteration"], stalled["iteration"]);
  // Resume with nothing queued is refused and says what to give.
  EXPECT_THROW(s.command({{"cmd", "resume"}}), InputError);
  const json q = s.command({{"cmd", "guide_points"}, {"points", kViaPoints}});
  EXPECT_EQ(q["queued"], 1);
  s.command({{"cmd", "resume"}});
  const json reached = wait_state(s, "reached");
  EXPECT_LT(reached["distance"].get<double>(), 0.015);
  EXPECT_EQ(reached["poses"].size(), s.scenario().robot.links.size());
}

TEST(StudioSession, TheSavedFileReplaysTheSamePlanFromTheCommandLine) {
  const std::string file = housing_copy("save");
  StudioSession s(file);
  s.command({{"cmd", "run"}});
  wait_state(s, "stalled");
  s.command({{"cmd", "set_step"}, {"step", 0.04}});
  s.command({{"cmd", "guide_points"}, {"points", kViaPoints}});
  s.command({{"cmd", "resume"}});
  wait_state(s, "reached");
  const json saved = s.command({{"cmd", "save"}, {"file", "saved.yaml"}});
  const std::string out = saved["file"];
  ASSERT_TRUE(fs::exists(out));
  // The saved file, planned as `manikin plan` plans it.
  const Scenario replay = load_scenario(out);
  ASSERT_EQ(replay.interventions.size(), 2u);
  EXPECT_EQ(replay.interventions[0].action.source, "person");
  EXPECT_EQ(replay.interventions[0].on_stall, 1);
  EXPECT_EQ(replay.interventions[1].on_stall, 1);  // one answer of two interventions
  const auto world = make_world(replay, nullptr);
  const PlanResult r = plan_scenario(replay, *world);
  EXPECT_EQ(r.status, PlanStatus::reached);
  // The studio's state after the run is its final snapshot: same iterations, same distance.
  const json st = s.state_json();
  EXPECT_EQ(st["iteration"].get<int>(), r.iterations);
  EXPECT_DOUBLE_EQ(st["distance"].get<double>(), r.final_distance);
  ASSERT_EQ(r.stalls.size(), 2u);
  EXPECT_EQ(r.stalls[0].source, "person");
  EXPECT_TRUE(r.stalls[0].applied);
  // And through the binary, as a user would.
  const fs::path dir = fs::path(out).parent_path() / "plan-out";
  const std::string cmd = std::string(MANIKIN_CLI) + " plan " + out + " --out " + dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "result.json");
  const json rj = json::parse(in);
  EXPECT_EQ(rj["status"], "reached");
  EXPECT_EQ(rj["iterations"].get<int>(), r.iterations);
}

TEST(StudioSession, UndoReplaysToTheStallTheAnswerWasFor) {
  StudioSession s(housing_copy("undo"));
  s.command({{"cmd", "run"}});
  const json first = wait_state(s, "stalled");
  s.command({{"cmd", "guide_points"}, {"points", kViaPoints}});
  // Undo of a queued answer takes it back without planning.
  EXPECT_EQ(s.command({{"cmd", "undo"}})["queued"], 0);
  s.command({{"cmd", "guide_points"}, {"points", kViaPoints}});
  s.command({{"cmd", "resume"}});
  wait_state(s, "reached");
  // Undo of the applied answer: the plan runs again without it, to the same stall.
  EXPECT_EQ(s.command({{"cmd", "undo"}})["undone"], "applied");
  const json again = wait_state(s, "stalled");
  EXPECT_EQ(again["iteration"], first["iteration"]);
  EXPECT_EQ(again["posture"], first["posture"]);
  EXPECT_THROW(s.command({{"cmd", "undo"}}), InputError);  // nothing queued, nothing applied
}

TEST(StudioSession, PauseAndStepMoveOneIterationAtATime) {
  StudioSession s(housing_copy("step"));
  s.command({{"cmd", "step"}, {"n", 5}});
  const json p = wait_state(s, "paused");
  EXPECT_EQ(p["iteration"], 5);
  s.command({{"cmd", "step"}});
  EXPECT_EQ(wait_state(s, "paused")["iteration"], 6);
  s.command({{"cmd", "run"}});
  wait_state(s, "stalled");
  s.command({{"cmd", "cancel"}});
  EXPECT_EQ(wait_state(s, "cancelled")["state"], "cancelled");
}

TEST(StudioSession, EditsChangeThePlanAndBadEditsChangeNothing) {
  StudioSession s(housing_copy("edit"));
  s.command({{"cmd", "run"}});
  const json before = wait_state(s, "stalled");
  // The wall under the opening 4 cm nearer and 4 cm thinner: another scene, another stall.
  s.command({{"cmd", "edit"}, {"obstacle", "front_bottom"}, {"size", {0.02, 0.5, 0.13}}, {"position", {0.24, -0.2, 0.915}},
             {"replan", true}});
  bool found = false;
  for (const Obstacle& o : s.scenario().scene.obstacles)
    if (o.name == "front_bottom") {
      found = true;
      EXPECT_NEAR(o.size.z(), 0.13, 1e-12);
      EXPECT_NEAR(o.pose.translation().x(), 0.24, 1e-12);
    }
  EXPECT_TRUE(found);
  const json after = wait_state(s, "stalled", 60);
  EXPECT_NE(after["posture"], before["posture"]);
  // A box moved onto the manikin's start: refused, naming what collides; nothing changed.
  const Scenario kept = s.scenario();
  try {
    s.command({{"cmd", "edit"}, {"obstacle", "bracket"}, {"position", {0.0, -0.2, 1.2}}});
    FAIL() << "an edit that makes the start collide was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bracket"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.scenario().scene.obstacles[9].pose.translation(), kept.scene.obstacles[9].pose.translation());
  EXPECT_THROW(s.command({{"cmd", "edit"}, {"obstacle", "brackett"}, {"position", {0.3, -0.2, 1.2}}}), InputError);
  EXPECT_THROW(s.command({{"cmd", "edit"}, {"obstacle", "bracket"}, {"size", {0.0, 0.1, 0.1}}}), InputError);
  EXPECT_THROW(s.command({{"cmd", "edit"}, {"obstacle", "bracket"}, {"radius", 0.1}}), InputError);
}

TEST(StudioSession, BadCommandsAreRefusedWithAReason) {
  StudioSession s(housing_copy("bad"));
  auto message = [&](const json& cmd) {
    try {
      s.command(cmd);
    } catch (const InputError& e) {
      return e.message();
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message({{"cmd", "rnu"}}).find("did you mean 'run'"), std::string::npos);
  EXPECT_NE(message(json::array()).find("JSON object"), std::string::npos);
  EXPECT_NE(message({{"cmd", 3}}).find("cmd"), std::string::npos);
  EXPECT_NE(message({{"cmd", "set_step"}, {"step", 0.05}}).find("at a stall"), std::string::npos);
  EXPECT_NE(message({{"cmd", "ik"}, {"point", {1e300, 0, 0}}}).find("finite"), std::string::npos);
  EXPECT_NE(message({{"cmd", "pose"}, {"posture", {0, 0}}}).find("28 joint values"), std::string::npos);
  std::vector<double> q(28, 0.0);
  q[9] = 10.0;  // far outside the shoulder's limits
  const std::string m = message({{"cmd", "pose"}, {"posture", q}});
  EXPECT_NE(m.find("outside its limits"), std::string::npos) << m;
  EXPECT_NE(message({{"cmd", "save"}, {"file", "../escape.yaml"}}).find("plain file name"), std::string::npos);
  EXPECT_NE(message({{"cmd", "member"}, {"member", "giraffe P5"}}), "(accepted)");
}

TEST(StudioSession, DraggingTheHandFollowsByInverseKinematicsAndShowsCollisions) {
  StudioSession s(housing_copy("ik"));
  const json free_pose = s.command({{"cmd", "ik"}, {"point", {0.15, -0.25, 1.05}}});
  EXPECT_TRUE(free_pose["converged"].get<bool>());
  const json hand = free_pose["hand"];
  EXPECT_NEAR(hand[0].get<double>(), 0.15, 2e-3);
  EXPECT_TRUE(free_pose["colliding"].empty());
  // Into the housing's front wall: the arm is drawn red where it meets it.
  const json blocked = s.command({{"cmd", "ik"}, {"point", {0.28, -0.2, 0.95}}});
  EXPECT_FALSE(blocked["colliding"].empty());
  // Only the right arm moves (the scenario's active joints).
  const Scenario sc = s.scenario();
  const std::vector<int> arm = sc.soo.active_dofs;
  for (int k = 0; k < 28; ++k)
    if (std::find(arm.begin(), arm.end(), k) == arm.end()) {
      EXPECT_DOUBLE_EQ(blocked["posture"][static_cast<size_t>(k)].get<double>(), sc.start[k]) << k;
    }
}

TEST(ScenarioEdit, WritesValuesInTheFilesUnitsAndReadsBack) {
  const Scenario s = load_scenario(kHousing);
  std::ifstream in(kHousing);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ObstacleEdit e;
  e.name = "bracket";
  e.position = Vec3(0.3712345, -0.2, 1.245);
  e.rotation = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix();
  const std::string edited = edit_obstacle_yaml(text, s, e);
  EXPECT_NE(edited.find("center: [37.123, -20, 124.5]"), std::string::npos) << edited;
  EXPECT_NE(edited.find("rotation: [0, 0, 17.189]"), std::string::npos) << edited;
  const Scenario back = parse_scenario(edited, kHousing);
  EXPECT_NEAR(back.scene.obstacles[9].pose.translation().x(), 0.37123, 1e-12);
  EXPECT_TRUE(back.scene.obstacles[9].pose.linear().isApprox(*e.rotation, 1e-4));
  Intervention iv;
  iv.kind = Intervention::Kind::follow_points;
  iv.points = {Vec3(0.14, -0.2, 1.0)};
  iv.source = "person";
  EXPECT_EQ(intervention_yaml(s, 2, iv), "{on_stall: 2, source: person, follow_guide: {points: [[14, -20, 100]]}}");
}

// ---- the server ----

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct Served {
  std::unique_ptr<StudioSession> session;
  std::unique_ptr<StudioServer> server;
  std::thread thread;
  int port = 0;
  explicit Served(const std::string& file) {
    session = std::make_unique<StudioSession>(file);
    StudioServerOptions o;
    o.port = 0;
    o.assets = "";
    std::promise<void> ready;
    o.on_listening = [&](const std::string&) { ready.set_value(); };
    server = std::make_unique<StudioServer>(*session, o);
    thread = std::thread([this] { server->run(); });
    ready.get_future().wait();
    port = server->port();
  }
  ~Served() {
    server->stop();
    thread.join();
  }
};

struct Reply {
  int status = 0;
  std::string body;
};

Reply request(int port, http::verb verb, const std::string& target, const std::string& body = "",
              const std::string& host = "", const std::string& origin = "") {
  net::io_context ioc;
  tcp::socket sock(ioc);
  sock.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port) : host);
  if (!origin.empty()) req.set(http::field::origin, origin);
  req.body() = body;
  req.prepare_payload();
  http::write(sock, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  beast::error_code ec;
  http::read(sock, buf, res, ec);
  return {static_cast<int>(res.result_int()), res.body()};
}

struct WsClient {
  net::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  explicit WsClient(int port) {
    ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws.handshake("127.0.0.1:" + std::to_string(port), "/api/ws");
  }
  json next() {
    beast::flat_buffer b;
    ws.read(b);
    return json::parse(beast::buffers_to_string(b.data()));
  }
  // The reply to a command (events in between are skipped).
  json command(const json& cmd, int id) {
    json m = cmd;
    m["id"] = id;
    ws.write(net::buffer(m.dump()));
    for (;;) {
      json j = next();
      if (j["type"] == "reply" && j["id"] == id) return j["data"];
    }
  }
};

}  // namespace

TEST(StudioServer, ServesTheSceneAndRefusesOtherHostsOriginsAndPaths) {
  const std::string file = housing_copy("http");
  const fs::path dir = fs::path(file).parent_path();
  fs::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "part.obj") << "v 0 0 0\n";
  fs::create_symlink("/etc/passwd", dir / "meshes" / "link");
  Served srv(file);
  const int port = srv.port;
  Reply r = request(port, http::verb::get, "/api/scene");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(json::parse(r.body)["name"], "housing-male-p50");
  EXPECT_EQ(request(port, http::verb::get, "/files/meshes/part.obj").status, 200);
  // DNS rebinding: a page on another name that resolves here.
  EXPECT_EQ(request(port, http::verb::get, "/api/scene", "", "attacker.example:" + std::to_string(port)).status, 403);
  EXPECT_EQ(request(port, http::verb::post, "/api/command", R"({"cmd":"run"})", "", "http://attacker.example").status, 403);
  EXPECT_EQ(request(port, http::verb::get, "/api/scene", "", "127.0.0.1:1").status, 403);
  // Out of the folder: by .., by its percent-encoding, by a symlink, by an absolute path.
  for (const std::string t : {"/files/../../../../etc/passwd", "/files/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/files/meshes/link",
                              "/files//etc/passwd", "/files/meshes/%00x"}) {
    const Reply x = request(port, http::verb::get, t);
    EXPECT_TRUE(x.status == 403 || x.status == 400 || x.status == 404) << t << ": " << x.status;
    EXPECT_EQ(x.body.find("root:"), std::string::npos) << t;
  }
  EXPECT_EQ(request(port, http::verb::get, "/api/nothing").status, 404);
}

TEST(StudioServer, SurvivesAThousandMalformedMessages) {
  Served srv(housing_copy("fuzz"));
  const int port = srv.port;
  const std::vector<std::string> bad = {"",
                                        "{",
                                        "null",
                                        "[]",
                                        "{\"cmd\":null}",
                                        "{\"cmd\":\"ik\",\"point\":[\"a\",2,3]}",
                                        "{\"cmd\":\"ik\",\"point\":[1e309,2,3]}",
                                        "{\"cmd\":\"set_step\",\"step\":-1}",
                                        "{\"cmd\":\"pose\",\"posture\":{}}",
                                        "{\"cmd\":\"edit\",\"obstacle\":7}",
                                        "{\"cmd\":\"edit\",\"obstacle\":\"bracket\",\"rotation\":[1,2,3]}",
                                        "{\"cmd\":\"population\",\"members\":[1]}",
                                        "{\"cmd\":\"save\",\"file\":\"/etc/x.yaml\"}",
                                        "\xff\xfe{",
                                        std::string(100 * 1024, '{')};
  int refused = 0;
  for (int i = 0; i < 1000; ++i) {
    const Reply r = request(port, http::verb::post, "/api/command", bad[static_cast<size_t>(i) % bad.size()]);
    refused += r.status == 400 || r.status == 413;
  }
  EXPECT_EQ(refused, 1000);
  EXPECT_EQ(request(port, http::verb::post, "/api/command", std::string(300 * 1024, ' ')).status, 413);
  // The same over the WebSocket: each gets an error reply; the socket and the server live on.
  WsClient ws(port);
  EXPECT_EQ(ws.next()["type"], "snapshot");
  for (int i = 0; i < 200; ++i) {
    json j = json::parse(bad[static_cast<size_t>(i) % 13], nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      ws.ws.write(net::buffer(bad[static_cast<size_t>(i) % 13]));
      json reply;
      do reply = ws.next();
      while (reply["type"] != "reply");
      EXPECT_FALSE(reply["data"]["ok"].get<bool>());
    } else {
      EXPECT_FALSE(ws.command(j, i)["ok"].get<bool>());
    }
  }
  EXPECT_TRUE(ws.command({{"cmd", "pose"}, {"posture", std::vector<double>(28, 0.0)}}, 9999)["ok"].get<bool>());
  EXPECT_EQ(request(port, http::verb::get, "/api/scene").status, 200);
}

TEST(StudioServer, TwentyPagesFollowOneRunOverWebSockets) {
  Served srv(housing_copy("tabs"));
  std::vector<std::unique_ptr<WsClient>> tabs;
  for (int i = 0; i < 20; ++i) {
    tabs.push_back(std::make_unique<WsClient>(srv.port));
    EXPECT_EQ(tabs.back()->next()["type"], "snapshot");
  }
  EXPECT_TRUE(tabs[0]->command({{"cmd", "run"}}, 1)["ok"].get<bool>());
  // Every tab sees the stall.
  for (auto& t : tabs) {
    bool stalled = false;
    for (int k = 0; k < 2000 && !stalled; ++k) stalled = t->next()["type"] == "stall";
    EXPECT_TRUE(stalled);
  }
  EXPECT_EQ(request(srv.port, http::verb::get, "/api/state").status, 200);
}

// Under ThreadSanitizer (make tsan): commands from several threads while the planner's thread
// runs, pauses and waits at a stall, and pages following it over the server.
TEST(ThreadsStudio, CommandsFromManyThreadsWhileThePlannerRuns) {
  Served srv(housing_copy("threads"));
  StudioSession& s = *srv.session;
  std::atomic<bool> done{false};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t)
    readers.emplace_back([&] {
      while (!done) {
        (void)s.state_json();
        (void)s.events_after(s.last_event() - 3, 0.001);
        (void)request(srv.port, http::verb::get, "/api/state");
      }
    });
  WsClient page(srv.port);
  s.command({{"cmd", "step"}, {"n", 3}});
  wait_state(s, "paused");
  std::thread stepper([&] { s.command({{"cmd", "step"}, {"n", 2}}); });
  stepper.join();
  wait_state(s, "paused");
  s.command({{"cmd", "run"}});
  wait_state(s, "stalled");
  std::thread helper([&] { s.command({{"cmd", "guide_points"}, {"points", kViaPoints}}); });
  helper.join();
  EXPECT_TRUE(page.command({{"cmd", "resume"}}, 1)["ok"].get<bool>());
  wait_state(s, "reached");
  s.command({{"cmd", "undo"}});
  wait_state(s, "stalled");
  s.command({{"cmd", "cancel"}});
  done = true;
  for (std::thread& t : readers) t.join();
}

namespace {

// The demonstration of the mocap-guided maintenance example as marker frames.
std::vector<MarkerFrame> demo_frames() {
  const MarkerTrajectory t = read_trc(std::string(MANIKIN_SOURCE_DIR) + "/examples/maintenance/housing-demo.trc");
  std::vector<MarkerFrame> frames;
  for (std::size_t f = 0; f < t.frame_count(); ++f) {
    MarkerFrame m;
    m.frame = f + 1;
    m.time = t.time(f);
    m.labels = t.labels;
    for (std::size_t k = 0; k < t.labels.size(); ++k) m.positions.push_back(t.at(f, k));
    frames.push_back(std::move(m));
  }
  return frames;
}

}  // namespace

TEST(StudioSession, LiveMarkerFramesDriveTheManikin) {
  StudioSession s(housing_copy("live"));
  const std::vector<MarkerFrame> frames = demo_frames();
  for (const MarkerFrame& f : frames) s.live_frame(f);
  const json live = s.live_json();
  EXPECT_EQ(live["taken"].get<int>(), static_cast<int>(frames.size()));
  EXPECT_EQ(live["last_frame"].get<int>(), static_cast<int>(frames.size()));
  // The last live event: the hand where the demonstration ends (in the opening).
  json last;
  for (const StudioEvent& e : s.events_after(0, 0.1))
    if (e.type == "live") last = json::parse(e.data);
  ASSERT_TRUE(last.is_object());
  const Vec3 hand(last["hand"][0].get<double>(), last["hand"][1].get<double>(), last["hand"][2].get<double>());
  EXPECT_LT((hand - Vec3(0.46, -0.20, 1.09)).norm(), 0.15);
  EXPECT_LT(last["rms_mm"].get<double>(), 5.0);
  // The same frame as the page's WebSocket would send it.
  json cmd = {{"cmd", "mocap_frame"},
              {"frame", {{"frame", 1000}, {"time", 40.0}, {"units", "m"}, {"markers", json::object()}}}};
  for (std::size_t k = 0; k < frames.back().labels.size(); ++k) {
    const Vec3& p = frames.back().positions[k];
    cmd["frame"]["markers"][frames.back().labels[k]] = {p.x(), p.y(), p.z()};
  }
  EXPECT_TRUE(s.command(cmd)["ok"].get<bool>());
  // A frame without any of the mapping's markers is refused with a reason.
  json bad = {{"cmd", "mocap_frame"}, {"frame", {{"frame", 1001}, {"time", 40.1}, {"markers", {{"BOX1", {0, 0, 0}}}}}}};
  EXPECT_THROW(s.command(bad), InputError);
}

TEST(ThreadsStudio, LiveFramesFromTwoSourcesWhileThePlannerRuns) {
  StudioSession s(housing_copy("live-threads"));
  const std::vector<MarkerFrame> frames = demo_frames();
  s.command({{"cmd", "run"}});
  std::thread udp([&] {
    for (const MarkerFrame& f : frames) s.live_frame(f);
  });
  std::thread page([&] {
    for (std::size_t i = 0; i < 50; ++i) (void)s.command({{"cmd", "live"}});
  });
  udp.join();
  page.join();
  wait_state(s, "stalled");
  const json live = s.live_json();
  EXPECT_EQ(live["taken"].get<int>() + live["dropped"].get<int>(), static_cast<int>(frames.size()));
  s.command({{"cmd", "cancel"}});
}
