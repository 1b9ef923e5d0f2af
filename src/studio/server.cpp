// The studio's local server (studio.hpp): HTTP for the page, its assets, the API's queries and
// commands, and a WebSocket for the events, on Boost.Beast (header-only, in libboost-dev).
//
// Why Beast and a WebSocket, not an HTTP library with server-sent events: a browser keeps at
// most 6 HTTP/1.1 connections per host, and an event stream holds one for as long as the page
// is open, so a seventh studio tab would wait for ever; WebSockets are outside that limit.
// Beast gives HTTP and WebSocket on one port and one io_context (docs/studio.md).
//
// Threads: `io_threads` run the io_context (reads, writes, accepts; nothing blocks there);
// commands (which may plan or evaluate for seconds) run on `pool`; one `hub` thread waits for
// the session's events and hands each to every open socket's strand.
//
// Safety of a local server: only the bundled assets and regular files below the scenario's
// folder are served (the canonical path must stay inside it, so neither ".." nor a symlink
// leads out); request bodies and WebSocket messages are limited; the Host header must name this
// server by a loopback name or an IP address (a DNS name is how a rebinding page reaches a
// local server), and an Origin, when sent, must be this server's own.
#include "manikin/studio.hpp"

#include "manikin/core.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <deque>
#include <filesystem>
#include <fstream>
#include <list>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace manikin {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

std::string mime_of(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},         {".yaml", "text/yaml; charset=utf-8"},     {".yml", "text/yaml; charset=utf-8"},
      {".svg", "image/svg+xml"},             {".png", "image/png"},                     {".csv", "text/csv; charset=utf-8"},
      {".stl", "model/stl"},                 {".obj", "text/plain; charset=utf-8"},     {".txt", "text/plain; charset=utf-8"}};
  auto it = kTypes.find(ext);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

bool is_ip_literal(const std::string& host) {
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') return true;  // IPv6
  boost::system::error_code ec;
  net::ip::make_address_v4(host, ec);
  return !ec;
}

// "host:port" -> host, port (empty port when none).
std::pair<std::string, std::string> split_host(const std::string& h) {
  const size_t colon = h.rfind(':');
  if (colon == std::string::npos || (h.front() == '[' && h.back() == ']')) return {h, ""};
  return {h.substr(0, colon), h.substr(colon + 1)};
}

std::string percent_decode(const std::string& s, bool& ok) {
  std::string out;
  ok = true;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      if (i + 2 >= s.size() || !std::isxdigit(static_cast<unsigned char>(s[i + 1])) ||
          !std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
        ok = false;
        return out;
      }
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  if (out.find('\0') != std::string::npos) ok = false;
  return out;
}

struct Asset {
  std::string body, type;
};

}  // namespace

struct StudioServer::Impl {
  StudioSession& session;
  StudioServerOptions opt;
  net::io_context ioc;
  tcp::acceptor acceptor{ioc};
  net::thread_pool pool;
  std::vector<std::thread> io_threads;
  std::thread hub;
  std::atomic<bool> stopping{false};
  int bound_port = 0;
  std::map<std::string, Asset> assets;  // "/app.js" -> the file
  std::string folder;                   // canonical scenario folder

  struct Ws;
  std::mutex ws_m;
  std::list<std::weak_ptr<Ws>> sockets;

  Impl(StudioSession& s, StudioServerOptions o)
      : session(s), opt(std::move(o)), pool(static_cast<size_t>(std::max(2, std::min(opt.threads, 16)))) {}

  // ---- checks ----

  // Host and Origin must name this server (see the file comment); empty: allowed.
  std::string refused(const http::request<http::string_body>& req) const {
    const std::string host(req[http::field::host]);
    if (host.empty()) return "a request needs a Host header";
    const auto [name, port] = split_host(host);
    const bool loopback = name == "127.0.0.1" || name == "localhost" || name == "[::1]";
    if (!(loopback || is_ip_literal(name))) return "the Host '" + host + "' is not this studio (DNS names other than localhost are refused)";
    if (port != std::to_string(bound_port)) return "the Host '" + host + "' names another port";
    const std::string origin(req[http::field::origin]);
    if (!origin.empty() && origin != "http://" + host) return "requests from the page at '" + origin + "' are refused";
    return "";
  }

  // ---- HTTP ----

  http::response<http::string_body> reply(const http::request<http::string_body>& req, http::status st,
                                          std::string body, const std::string& type) const {
    http::response<http::string_body> res{st, req.version()};
    res.set(http::field::server, "manikin-studio");
    res.set(http::field::content_type, type);
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.keep_alive(req.keep_alive());
    res.body() = std::move(body);
    res.prepare_payload();
    return res;
  }
  http::response<http::string_body> error(const http::request<http::string_body>& req, http::status st,
                                          const std::string& what) const {
    return reply(req, st, json{{"ok", false}, {"error", what}}.dump(), "application/json");
  }

  // A file below the scenario's folder, or why not.
  http::response<http::string_body> serve_file(const http::request<http::string_body>& req, const std::string& rel_raw) const {
    namespace fs = std::filesystem;
    bool ok = true;
    const std::string rel = percent_decode(rel_raw, ok);
    if (!ok || rel.empty() || rel.front() == '/') return error(req, http::status::bad_request, "a bad file path");
    std::error_code ec;
    const fs::path full = fs::weakly_canonical(fs::path(folder) / rel, ec);
    const std::string f = full.string();
    if (ec || f.size() <= folder.size() || f.compare(0, folder.size(), folder) != 0 || f[folder.size()] != '/')
      return error(req, http::status::forbidden, "only files below the scenario's folder are served");
    if (!fs::is_regular_file(full, ec)) return error(req, http::status::not_found, "no such file");
    const auto size = fs::file_size(full, ec);
    if (ec || size > 64u * 1024 * 1024) return error(req, http::status::payload_too_large, "the file is larger than 64 MB");
    std::ifstream in(full, std::ios::binary);
    std::ostringstream b;
    b << in.rdbuf();
    return reply(req, http::status::ok, b.str(), mime_of(f));
  }

  http::response<http::string_body> handle(const http::request<http::string_body>& req) {
    if (std::string why = refused(req); !why.empty()) return error(req, http::status::forbidden, why);
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    try {
      if (req.method() == http::verb::get || req.method() == http::verb::head) {
        if (path == "/api/scene") return reply(req, http::status::ok, session.scene_json().dump(), "application/json");
        if (path == "/api/state") return reply(req, http::status::ok, session.state_json().dump(), "application/json");
        if (path == "/api/result") return reply(req, http::status::ok, session.result_json().dump(), "application/json");
        if (path.rfind("/files/", 0) == 0) return serve_file(req, path.substr(7));
        auto it = assets.find(path == "/" ? "/index.html" : path);
        if (it != assets.end()) return reply(req, http::status::ok, it->second.body, it->second.type);
        if (path == "/" || path == "/index.html")
          return reply(req, http::status::not_found,
                       "<!doctype html><p>The studio's page was not built (no index.html in " + xml_escape(opt.assets) +
                           "). Build it with <code>make</code> (it runs npm ci and esbuild).</p>",
                       "text/html; charset=utf-8");
        return error(req, http::status::not_found, "no such page: " + path);
      }
      if (req.method() == http::verb::post && path == "/api/command") {
        json body = json::parse(req.body(), nullptr, false);
        if (body.is_discarded()) return error(req, http::status::bad_request, "the body is not JSON");
        return reply(req, http::status::ok, session.command(body).dump(), "application/json");
      }
      return error(req, http::status::method_not_allowed, "no such request: " + std::string(req.method_string()) + " " + path);
    } catch (const InputError& e) {
      return error(req, http::status::bad_request, e.message());
    } catch (const std::exception& e) {
      return error(req, http::status::internal_server_error, std::string("internal error: ") + e.what());
    }
  }

  // One HTTP connection: read a request, answer it on the pool, write, again (keep-alive);
  // an upgrade becomes a Ws.
  struct Http : std::enable_shared_from_this<Http> {
    Impl& srv;
    beast::tcp_stream stream;
    beast::flat_buffer buffer;
    std::optional<http::request_parser<http::string_body>> parser;
    std::shared_ptr<http::response<http::string_body>> res;
    Http(Impl& s, tcp::socket&& socket) : srv(s), stream(std::move(socket)) {}

    void read() {
      parser.emplace();
      parser->body_limit(srv.opt.max_body);
      parser->header_limit(16 * 1024);
      stream.expires_after(std::chrono::seconds(30));
      http::async_read(stream, buffer, *parser, beast::bind_front_handler(&Http::on_read, shared_from_this()));
    }
    void on_read(beast::error_code ec, size_t) {
      if (ec == http::error::end_of_stream || ec == beast::error::timeout || srv.stopping) return close();
      if (ec) {
        http::request<http::string_body> dummy;
        dummy.version(11);
        dummy.keep_alive(false);
        const bool big = ec == http::error::body_limit || ec == http::error::header_limit;
        return write(srv.error(dummy, big ? http::status::payload_too_large : http::status::bad_request,
                               big ? "the request is too large" : "a malformed request: " + ec.message()));
      }
      http::request<http::string_body> req = parser->release();
      if (websocket::is_upgrade(req)) {
        if (std::string why = srv.refused(req); !why.empty() || req.target() != "/api/ws")
          return write(srv.error(req, http::status::forbidden, why.empty() ? "the WebSocket is at /api/ws" : why));
        stream.expires_never();
        std::make_shared<Ws>(srv, stream.release_socket())->accept(std::move(req));
        return;
      }
      // Commands may take seconds (planning, evaluation): on the pool, not on the io threads.
      auto self = shared_from_this();
      net::post(srv.pool, [self, req = std::move(req)]() mutable {
        auto r = self->srv.handle(req);
        net::post(self->stream.get_executor(), [self, r = std::move(r)]() mutable { self->write(std::move(r)); });
      });
    }
    void write(http::response<http::string_body>&& r) {
      res = std::make_shared<http::response<http::string_body>>(std::move(r));
      stream.expires_after(std::chrono::seconds(30));
      http::async_write(stream, *res, [self = shared_from_this()](beast::error_code ec, size_t) {
        if (ec || !self->res->keep_alive()) return self->close();
        self->read();
      });
    }
    void close() {
      beast::error_code ec;
      stream.socket().shutdown(tcp::socket::shutdown_send, ec);
    }
  };

  // One WebSocket: events out (queued, written in order on its strand), commands in.
  struct Ws : std::enable_shared_from_this<Ws> {
    Impl& srv;
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer buffer;
    std::deque<std::shared_ptr<const std::string>> out;
    // Written on the socket's strand, read by the hub's thread (hub_main) when it hands out an
    // event: atomic (ThreadSanitizer saw the plain bool race in ThreadsStudio).
    std::atomic<bool> open{false};
    Ws(Impl& s, tcp::socket&& socket) : srv(s), ws(std::move(socket)) {}

    void accept(http::request<http::string_body> req) {
      ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
      ws.read_message_max(srv.opt.max_body);
      ws.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
        if (ec) return;
        self->open = true;
        {
          std::lock_guard<std::mutex> lk(self->srv.ws_m);
          self->srv.sockets.push_back(self);
        }
        // The state now, before any event.
        self->send(std::make_shared<const std::string>(R"({"type":"snapshot","seq":)" +
                                                       std::to_string(self->srv.session.last_event()) +
                                                       R"(,"data":)" + self->srv.session.state_json().dump() + "}"));
        self->read();
      });
    }
    void read() { ws.async_read(buffer, beast::bind_front_handler(&Ws::on_read, shared_from_this())); }
    void on_read(beast::error_code ec, size_t) {
      if (ec) {
        open = false;
        return;  // closed, too large (1009 sent by Beast), or the server stops
      }
      std::string text = beast::buffers_to_string(buffer.data());
      buffer.consume(buffer.size());
      auto self = shared_from_this();
      net::post(srv.pool, [self, text = std::move(text)] {
        json msg = json::parse(text, nullptr, false);
        json id = nullptr, data;
        if (msg.is_discarded() || !msg.is_object()) {
          data = {{"ok", false}, {"error", "a message is a JSON object like {\"id\": 1, \"cmd\": \"run\"}"}};
        } else {
          if (msg.contains("id")) id = msg["id"];
          msg.erase("id");
          try {
            data = self->srv.session.command(msg);
          } catch (const InputError& e) {
            data = {{"ok", false}, {"error", e.message()}};
          } catch (const std::exception& e) {
            data = {{"ok", false}, {"error", std::string("internal error: ") + e.what()}};
          }
        }
        auto reply = std::make_shared<const std::string>(json{{"type", "reply"}, {"id", id}, {"data", data}}.dump());
        net::post(self->ws.get_executor(), [self, reply] { self->send(reply); });
      });
      read();
    }
    // On the strand. Snapshots are dropped for a page that cannot keep up (the next one
    // replaces them); other events are kept.
    void send(std::shared_ptr<const std::string> msg) {
      if (!open) return;
      if (out.size() > 64) {
        if (msg->rfind(R"({"type":"snapshot")", 0) == 0) return;
        if (out.size() > 1024) {
          open = false;
          beast::error_code ec;
          beast::get_lowest_layer(ws).socket().close(ec);
          return;
        }
      }
      out.push_back(std::move(msg));
      if (out.size() == 1) write();
    }
    void write() {
      ws.text(true);
      ws.async_write(net::buffer(*out.front()), [self = shared_from_this()](beast::error_code ec, size_t) {
        if (ec) {
          self->open = false;
          return;
        }
        self->out.pop_front();
        if (!self->out.empty()) self->write();
      });
    }
  };

  void accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (stopping) return;
      if (!ec) std::make_shared<Http>(*this, std::move(socket))->read();
      accept();
    });
  }

  void hub_main() {
    long long last = session.last_event();
    while (!stopping) {
      const std::vector<StudioEvent> events = session.events_after(last, 0.25);
      if (events.empty()) continue;
      last = events.back().seq;
      std::vector<std::shared_ptr<Ws>> open;
      {
        std::lock_guard<std::mutex> lk(ws_m);
        for (auto it = sockets.begin(); it != sockets.end();) {
          if (auto s = it->lock(); s && s->open) {
            open.push_back(std::move(s));
            ++it;
          } else {
            it = sockets.erase(it);
          }
        }
      }
      for (const StudioEvent& e : events) {
        auto msg = std::make_shared<const std::string>(R"({"type":")" + e.type + R"(","seq":)" + std::to_string(e.seq) +
                                                       R"(,"data":)" + e.data + "}");
        for (const auto& s : open) net::post(s->ws.get_executor(), [s, msg] { s->send(msg); });
      }
    }
  }
};

StudioServer::StudioServer(StudioSession& session, StudioServerOptions options)
    : impl_(std::make_unique<Impl>(session, std::move(options))) {
  Impl& s = *impl_;
  namespace fs = std::filesystem;
  std::error_code ec;
  s.folder = fs::weakly_canonical(session.folder(), ec).string();
  if (!s.opt.assets.empty() && fs::is_directory(s.opt.assets, ec)) {
    // The bundle: every regular file at the top of the assets folder, read once.
    for (const auto& e : fs::directory_iterator(s.opt.assets, ec)) {
      if (!e.is_regular_file()) continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::ostringstream b;
      b << in.rdbuf();
      s.assets["/" + e.path().filename().string()] = {b.str(), mime_of(e.path().string())};
    }
  }
}

StudioServer::~StudioServer() {
  stop();
  Impl& s = *impl_;
  if (s.hub.joinable()) s.hub.join();
  s.pool.join();
}

void StudioServer::run() {
  Impl& s = *impl_;
  // The live motion-capture stream: its address is checked before anything is bound. Port 0
  // (any free port) is for tests and scripts; on_mocap_listening says which was taken.
  std::unique_ptr<MarkerReceiver> mocap;
  UdpEndpoint mocap_at;
  if (!s.opt.mocap_udp.empty()) {
    mocap_at = parse_udp_url(s.opt.mocap_udp, /*listening=*/true);
  }
  beast::error_code ec;
  const auto address = net::ip::make_address(s.opt.host, ec);
  if (ec) throw InputError("cannot listen on '" + s.opt.host + "': not an IP address (for example 127.0.0.1 or 0.0.0.0)");
  const tcp::endpoint ep(address, static_cast<unsigned short>(s.opt.port));
  s.acceptor.open(ep.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(ep, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw InputError("cannot listen on " + s.opt.host + ":" + std::to_string(s.opt.port) + ": " + ec.message());
  s.bound_port = s.acceptor.local_endpoint().port();
  s.accept();
  s.hub = std::thread(&Impl::hub_main, &s);
  // Two io threads: this one and another (reads and writes never block; commands are on the pool).
  s.io_threads.emplace_back([&s] { s.ioc.run(); });
  std::string host = s.opt.host;
  if (host == "0.0.0.0" || host == "::") host = "127.0.0.1";
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  if (s.opt.on_listening) s.opt.on_listening("http://" + host + ":" + std::to_string(s.bound_port) + "/");
  if (!s.opt.mocap_udp.empty()) {
    // Each frame is solved on the receiver's thread; frames that arrive meanwhile are drained
    // there and only the newest is taken (mocap_stream.hpp). A bad frame is counted, not fatal.
    mocap = std::make_unique<MarkerReceiver>(mocap_at.host, mocap_at.port,
                                             [&s](const MarkerFrame& f) { s.session.live_frame(f); });
    std::string mhost = mocap->host();
    if (mhost.find(':') != std::string::npos) mhost = "[" + mhost + "]";
    if (s.opt.on_mocap_listening) s.opt.on_mocap_listening("udp://" + mhost + ":" + std::to_string(mocap->port()));
  }
  s.ioc.run();  // until stop()
  if (mocap) mocap->stop();
  for (std::thread& t : s.io_threads) t.join();
  s.io_threads.clear();
  if (s.hub.joinable()) s.hub.join();
  s.pool.join();
}

void StudioServer::stop() {
  Impl& s = *impl_;
  s.stopping = true;
  s.ioc.stop();
}

int StudioServer::port() const { return impl_->bound_port; }

}  // namespace manikin
