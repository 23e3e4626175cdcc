// The server in-process on a free port, against Beast clients and raw sockets: static
// files, refusals, the WebSocket protocol, bounds, a client that stops reading, the
// security headers on every response, slow and flooding clients, the client limit
// reserved at the handshake, and the token off loopback.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "ground_station/http_util.h"
#include "ground_station/json.h"
#include "ground_station/server.h"
#include "ground_station/state.h"

using namespace ground_station;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

struct Fixture : ::testing::Test {
  void SetUp() override {
    char tmpl[] = "/tmp/gs_server_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::ofstream(dir_ + "/index.html") << "<html>ground station</html>";
    std::ofstream(dir_ + "/app.js") << "console.log(1)";
    std::ofstream(dir_ + "/../gs_server_outside.txt") << "secret";
  }
  void TearDown() override {
    server_.reset();
    std::system(("rm -rf " + dir_).c_str());
  }
  void startServer(ServerOptions o = {}) {
    if (o.bind_address == ServerOptions().bind_address) o.bind_address = "127.0.0.1";
    o.port = 0;
    o.www_root = dir_;
    if (o.allowed_origins.empty()) o.allowed_origins = {"http://127.0.0.1:1234"};
    server_ = std::make_unique<Server>(
        o,
        [this] {
          ++state_calls_;
          // a test can hold the server thread here, so that requests pile up meanwhile
          if (const int ms = state_sleep_ms_.exchange(0)) usleep(static_cast<useconds_t>(ms) * 1000);
          return state_text_;
        },
        [this](const std::string& frame, Server::CommandDone done) {
          last_frame_ = frame;
          std::thread([done, frame] { done(true, "sent $CP" + frame + "*"); }).detach();  // answers later
        },
        [](bool on, Server::RecordDone done) { done(on, true, on ? "recording" : "stopped", "/tmp/x.bag"); });
    std::string error;
    ASSERT_TRUE(server_->start(&error)) << error;
    port_ = server_->port();
  }

  http::response<http::string_body> get(const std::string& target, const std::string& host = "127.0.0.1:1234") {
    net::io_context ioc;
    beast::tcp_stream s(ioc);
    s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, host);
    http::write(s, req);
    beast::flat_buffer b;
    http::response<http::string_body> res;
    http::read(s, b, res);
    return res;
  }

  // A TCP connection to the server from a source address of our choice (any of 127/8
  // reaches the loopback listener), as another host on the LAN would appear.
  std::unique_ptr<tcp::socket> rawConnect(const std::string& from = "127.0.0.1") {
    auto s = std::make_unique<tcp::socket>(ioc_);
    s->open(tcp::v4());
    s->bind(tcp::endpoint(net::ip::make_address(from), 0));
    s->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    return s;
  }
  // Sends raw request bytes and reads the response's header (or fails within 5 s).
  http::response<http::string_body> rawRequest(const std::string& request, const std::string& from = "127.0.0.1") {
    net::io_context ioc;
    beast::tcp_stream s(ioc);
    s.socket().open(tcp::v4());
    s.socket().bind(tcp::endpoint(net::ip::make_address(from), 0));
    s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    net::write(s.socket(), net::buffer(request));
    beast::flat_buffer b;
    http::response_parser<http::string_body> p;
    p.skip(request.find("Upgrade: websocket") != std::string::npos);  // a 101 has no body to wait for
    beast::error_code ec;
    s.expires_after(std::chrono::seconds(5));
    http::read_header(s, b, p, ec);
    EXPECT_FALSE(ec) << ec.message() << " for " << request;
    if (!ec && p.get().result() != http::status::switching_protocols && !p.is_done()) http::read(s, b, p, ec);
    return p.release();
  }
  // True when the server closed the socket (EOF or reset) within timeout_s.
  static bool closedByServer(tcp::socket& s, double timeout_s) {
    s.non_blocking(true);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    char c[256];
    while (std::chrono::steady_clock::now() < end) {
      beast::error_code ec;
      s.read_some(net::buffer(c), ec);
      if (ec && ec != net::error::would_block) return true;
      usleep(20000);
    }
    return false;
  }

  std::unique_ptr<websocket::stream<tcp::socket>> connect(const std::string& origin, beast::error_code* ec) {
    auto ws = std::make_unique<websocket::stream<tcp::socket>>(ioc_);
    ws->next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    ws->set_option(websocket::stream_base::decorator([origin](websocket::request_type& r) {
      if (!origin.empty()) r.set(http::field::origin, origin);
    }));
    ws->handshake("127.0.0.1:1234", "/ws", *ec);  // the Host of the allowed origin
    return ws;
  }

  static std::string readText(websocket::stream<tcp::socket>& ws) {
    beast::flat_buffer b;
    ws.read(b);
    return beast::buffers_to_string(b.data());
  }
  static std::string typeOf(const std::string& j) {
    FlatObject o;
    std::string e;
    // the messages under test here are flat, except state: look at its first key instead
    if (j.rfind("{\"type\":\"state\"", 0) == 0) return "state";
    if (!parseFlatObject(j, &o, &e)) return "unparsable: " + e;
    return o["type"].text;
  }
  // reads until a message of the type arrives (or n messages went by)
  static std::string readType(websocket::stream<tcp::socket>& ws, const std::string& type, int n = 200) {
    for (int i = 0; i < n; ++i) {
      const std::string m = readText(ws);
      if (typeOf(m) == type) return m;
    }
    return "";
  }

  std::string dir_;
  std::unique_ptr<Server> server_;
  int port_ = 0;
  std::string state_text_ = encodeState(State{}, 0.0);
  std::atomic<int> state_calls_{0}, state_sleep_ms_{0};
  std::string last_frame_;
  net::io_context ioc_;
};

}  // namespace

TEST_F(Fixture, StaticFilesStateAndRefusals) {
  startServer();
  auto r = get("/");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r.body(), "<html>ground station</html>");
  EXPECT_EQ(r[http::field::content_type], "text/html; charset=utf-8");
  r = get("/app.js?x=1");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get("/missing.css").result(), http::status::not_found);
  EXPECT_EQ(get("/../gs_server_outside.txt").result(), http::status::not_found);
  EXPECT_EQ(get("/%2e%2e/gs_server_outside.txt").result(), http::status::not_found);
  r = get("/api/state");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r.body(), state_text_);
  EXPECT_EQ(r[http::field::content_type], "application/json; charset=utf-8");
  EXPECT_EQ(get("/ws").result(), http::status::upgrade_required);
  // DNS rebinding: a page of another site reaching this server names its own host
  EXPECT_EQ(get("/api/state", "evil.example:1234").result(), http::status::forbidden);
}

TEST_F(Fixture, OriginIsChecked) {
  startServer();
  beast::error_code ec;
  auto ws = connect("http://evil.example", &ec);
  EXPECT_EQ(ec, websocket::error::upgrade_declined);
  ws = connect("http://127.0.0.1:1234", &ec);
  EXPECT_FALSE(ec) << ec.message();
  ws = connect("", &ec);  // no Origin: not a browser
  EXPECT_FALSE(ec) << ec.message();
}

TEST_F(Fixture, HelloStateRateAndConsole) {
  startServer();
  beast::error_code ec;
  auto ws = connect("http://127.0.0.1:1234", &ec);
  ASSERT_FALSE(ec);
  EXPECT_EQ(readText(*ws), R"({"type":"hello","allow_commands":false,"rate_hz":10,"version":1})");
  EXPECT_EQ(readText(*ws), state_text_);
  ws->write(net::buffer(std::string(R"({"type":"rate","hz":50})")));
  for (int i = 0; i < 20; ++i) EXPECT_EQ(typeOf(readText(*ws)), "state");
  server_->broadcast(encodeConsole("board", "info", "hello from the board", 1.0));
  const std::string c = readType(*ws, "console");
  EXPECT_NE(c.find("hello from the board"), std::string::npos);
}

TEST_F(Fixture, CommandsRefusedUnlessAllowed) {
  ServerOptions o;
  o.allow_record = true;  // recording allowed, commands not
  startServer(o);
  beast::error_code ec;
  auto ws = connect("", &ec);
  ASSERT_FALSE(ec);
  ws->write(net::buffer(std::string(R"({"type":"command","frame":"R1"})")));
  const std::string r = readType(*ws, "command_result");
  EXPECT_NE(r.find("\"ok\":false"), std::string::npos) << r;
  EXPECT_TRUE(last_frame_.empty());
  ws->write(net::buffer(std::string(R"({"type":"record","on":true})")));
  EXPECT_NE(readType(*ws, "record_result").find("\"ok\":true"), std::string::npos);
}

TEST_F(Fixture, CommandsForwardedWhenAllowed) {
  ServerOptions o;
  o.allow_commands = true;
  startServer(o);
  beast::error_code ec;
  auto ws = connect("", &ec);
  ASSERT_FALSE(ec);
  EXPECT_NE(readText(*ws).find("\"allow_commands\":true"), std::string::npos);
  ws->write(net::buffer(std::string(R"({"type":"command","frame":"G600"})")));
  const std::string r = readType(*ws, "command_result");
  EXPECT_EQ(r, R"({"type":"command_result","frame":"G600","ok":true,"message":"sent $CPG600*"})");
  EXPECT_EQ(last_frame_, "G600");
}

TEST_F(Fixture, OversizeAndMalformedMessagesCloseWithAReason) {
  startServer();
  for (const std::string& bad : {std::string(5000, 'x'), std::string("{\"type\":\"rate\"")}) {
    beast::error_code ec;
    auto ws = connect("", &ec);
    ASSERT_FALSE(ec);
    ws->write(net::buffer(bad));
    const std::string e = readType(*ws, "error");
    EXPECT_FALSE(e.empty());
    // then the close
    beast::flat_buffer b;
    for (int i = 0; i < 200 && !ec; ++i) ws->read(b, ec);
    EXPECT_EQ(ec, websocket::error::closed);
    EXPECT_EQ(ws->reason().code, bad.size() > 4096 ? websocket::close_code::too_big : websocket::close_code::policy_error);
  }
  EXPECT_EQ(server_->counters().protocol_errors.load(), 2u);
}

TEST_F(Fixture, MaxClients) {
  ServerOptions o;
  o.max_clients = 1;
  startServer(o);
  beast::error_code ec;
  auto a = connect("", &ec);
  ASSERT_FALSE(ec);
  readText(*a);  // hello: the session is registered
  auto b = connect("", &ec);
  EXPECT_EQ(ec, websocket::error::upgrade_declined);
  a->close(websocket::close_code::normal);
  beast::flat_buffer buf;
  while (!ec || ec != websocket::error::closed) {
    a->read(buf, ec);
    if (ec) break;
  }
  for (int i = 0; i < 100; ++i) {  // the server notices the close
    if (server_->counters().clients.load() == 0) break;
    usleep(10000);
  }
  auto c = connect("", &ec);
  EXPECT_FALSE(ec) << ec.message();
}

TEST_F(Fixture, AClientThatStopsReadingGetsFramesSkippedNotQueued) {
  state_text_ = "{\"type\":\"state\",\"pad\":\"" + std::string(200000, 'p') + "\"}";
  startServer();
  beast::error_code ec;
  auto ws = connect("", &ec);
  ASSERT_FALSE(ec);
  ws->write(net::buffer(std::string(R"({"type":"rate","hz":50})")));
  // never read: the socket buffers fill within a few frames
  for (int i = 0; i < 300 && server_->counters().state_frames_skipped.load() < 20; ++i) usleep(10000);
  EXPECT_GE(server_->counters().state_frames_skipped.load(), 20u);
  // the other clients are served meanwhile
  auto other = connect("", &ec);
  ASSERT_FALSE(ec);
  EXPECT_EQ(typeOf(readText(*other)), "hello");
  EXPECT_EQ(typeOf(readText(*other)), "state");
}

namespace {

const std::string kUpgrade =
    "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
    "Sec-WebSocket-Version: 13\r\n";

void expectSecurityHeaders(const http::response<http::string_body>& r, const std::string& what) {
  EXPECT_EQ(r["Content-Security-Policy"], kContentSecurityPolicy) << what;
  EXPECT_EQ(r["X-Frame-Options"], "DENY") << what;
  EXPECT_EQ(r["X-Content-Type-Options"], "nosniff") << what;
}

}  // namespace

TEST_F(Fixture, SecurityHeadersOnEveryResponse) {
  ServerOptions o;
  o.max_clients = 1;
  startServer(o);
  const std::string host = "Host: 127.0.0.1:1234\r\n";
  struct Case { const char* what; std::string request; http::status status; };
  const std::vector<Case> cases = {
      {"200 page", "GET / HTTP/1.1\r\n" + host + "\r\n", http::status::ok},
      {"200 script", "GET /app.js HTTP/1.1\r\n" + host + "\r\n", http::status::ok},
      {"200 HEAD", "HEAD /app.js HTTP/1.1\r\n" + host + "\r\n", http::status::ok},
      {"200 state", "GET /api/state HTTP/1.1\r\n" + host + "\r\n", http::status::ok},
      {"404", "GET /missing.css HTTP/1.1\r\n" + host + "\r\n", http::status::not_found},
      {"405", "POST / HTTP/1.1\r\n" + host + "Content-Length: 0\r\n\r\n", http::status::method_not_allowed},
      {"400", "GET / HTTP/1.1\r\n" + host + "Bad Header\r\n\r\n", http::status::bad_request},
      {"431", "GET / HTTP/1.1\r\n" + host + "X-Pad: " + std::string(9000, 'p') + "\r\n\r\n",
       http::status::request_header_fields_too_large},
      {"403 host", "GET / HTTP/1.1\r\nHost: evil.example:1234\r\n\r\n", http::status::forbidden},
      {"403 origin", "GET /ws HTTP/1.1\r\n" + host + kUpgrade + "Origin: http://evil.example\r\n\r\n",
       http::status::forbidden},
      {"426", "GET /ws HTTP/1.1\r\n" + host + "\r\n", http::status::upgrade_required},
      {"400 upgrade (no key)", "GET /ws HTTP/1.1\r\n" + host +
       "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n\r\n", http::status::bad_request},
  };
  for (const Case& c : cases) {
    const auto r = rawRequest(c.request);
    EXPECT_EQ(r.result(), c.status) << c.what;
    expectSecurityHeaders(r, c.what);
  }
  // the upgrade itself, then 503 for the next one (max_clients 1) while it is open
  net::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
  net::write(s.socket(), net::buffer("GET /ws HTTP/1.1\r\n" + host + kUpgrade + "\r\n"));
  beast::flat_buffer b;
  http::response_parser<http::string_body> p;
  p.skip(true);
  http::read_header(s, b, p);
  EXPECT_EQ(p.get().result(), http::status::switching_protocols);
  expectSecurityHeaders(p.get(), "101");
  const auto full = rawRequest("GET /ws HTTP/1.1\r\n" + host + kUpgrade + "\r\n");
  EXPECT_EQ(full.result(), http::status::service_unavailable);
  expectSecurityHeaders(full, "503");
}

TEST_F(Fixture, RecordingIsRefusedByDefault) {
  bool asked = false;
  ServerOptions o;
  o.bind_address = "127.0.0.1";
  o.port = 0;
  o.www_root = dir_;
  o.allowed_origins = {"http://127.0.0.1:1234"};
  server_ = std::make_unique<Server>(
      o, [] { return std::string("{}"); }, [](const std::string&, Server::CommandDone) {},
      [&asked](bool on, Server::RecordDone done) { asked = true; done(on, true, "recording", "/tmp/x.bag"); });
  std::string error;
  ASSERT_TRUE(server_->start(&error)) << error;
  port_ = server_->port();
  beast::error_code ec;
  auto ws = connect("", &ec);
  ASSERT_FALSE(ec);
  ws->write(net::buffer(std::string(R"({"type":"record","on":true})")));
  const std::string r = readType(*ws, "record_result");
  EXPECT_NE(r.find("\"ok\":false"), std::string::npos) << r;
  EXPECT_NE(r.find("allow_record:=true"), std::string::npos) << r;
  EXPECT_FALSE(asked);
}

TEST_F(Fixture, ASlowClientDoesNotBlockOthersAndIsDroppedAfterTheHeaderTimeout) {
  startServer();  // header_timeout_s: the default, 5 s
  ASSERT_EQ(ServerOptions().header_timeout_s, 5.0);
  // Eight clients of another host trickle a request, one header byte at a time.
  std::vector<std::unique_ptr<tcp::socket>> slow;
  for (int i = 0; i < 8; ++i) {
    slow.push_back(rawConnect("127.0.0.2"));
    net::write(*slow.back(), net::buffer(std::string("GET / HTTP/1.1\r\nHost: 127.0.0.1:1234\r\nX-Slow: ")));
  }
  const auto t0 = std::chrono::steady_clock::now();
  bool dropped[8] = {};
  int served = 0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(9)) {
    for (int i = 0; i < 8; ++i) {
      if (dropped[i]) continue;
      beast::error_code ec;
      net::write(*slow[i], net::buffer("x", 1), ec);  // still sending, never finishing
      if (ec || closedByServer(*slow[i], 0.0)) dropped[i] = true;
    }
    // meanwhile the page is served to its user at once
    if (served < 5) {
      EXPECT_EQ(get("/").result(), http::status::ok);
      ++served;
    }
    usleep(300000);
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(dropped[i]) << "slow client " << i << " still connected after " << elapsed_s << " s";
  EXPECT_EQ(served, 5);
  EXPECT_GE(server_->counters().header_timeouts.load(), 8u);
}

TEST_F(Fixture, ConnectionsPerAddressAreCapped) {
  ServerOptions o;
  o.max_connections_per_address = 4;
  startServer(o);
  std::vector<std::unique_ptr<tcp::socket>> held;
  for (int i = 0; i < 4; ++i) held.push_back(rawConnect("127.0.0.2"));
  usleep(200000);  // accepted
  auto fifth = rawConnect("127.0.0.2");
  EXPECT_TRUE(closedByServer(*fifth, 2.0)) << "a fifth connection of the same address was kept";
  EXPECT_GE(server_->counters().refused_per_address.load(), 1u);
  // another address is served meanwhile
  EXPECT_EQ(get("/").result(), http::status::ok);
  // one of the four goes: its address gets the room back
  held.front()->close();
  held.erase(held.begin());
  usleep(200000);
  const auto r = rawRequest("GET / HTTP/1.1\r\nHost: 127.0.0.1:1234\r\n\r\n", "127.0.0.2");
  EXPECT_EQ(r.result(), http::status::ok);
}

TEST_F(Fixture, TheClientLimitIsReservedAtTheHandshake) {
  ServerOptions o;
  o.max_clients = 2;
  startServer(o);
  // Six handshakes that arrive together (the server thread is held in a state
  // snapshot meanwhile, so it reads all six in one go): two sessions, four refusals.
  std::vector<std::unique_ptr<tcp::socket>> socks;
  for (int i = 0; i < 6; ++i) socks.push_back(rawConnect());
  usleep(100000);  // accepted, reads pending
  state_sleep_ms_ = 800;
  const int calls = state_calls_;
  std::thread hold([this] { get("/api/state"); });
  while (state_calls_ == calls) usleep(1000);
  for (auto& s : socks) net::write(*s, net::buffer("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:1234\r\n" + kUpgrade + "\r\n"));
  hold.join();
  int switched = 0, refused = 0;
  for (auto& s : socks) {
    beast::flat_buffer b;
    http::response_parser<http::string_body> p;
    p.skip(true);
    beast::error_code ec;
    http::read_header(*s, b, p, ec);
    ASSERT_FALSE(ec) << ec.message();
    if (p.get().result() == http::status::switching_protocols) ++switched;
    if (p.get().result() == http::status::service_unavailable) ++refused;
  }
  EXPECT_EQ(switched, 2);
  EXPECT_EQ(refused, 4);
  EXPECT_LE(server_->counters().clients.load(), 2);
}

TEST_F(Fixture, ATokenIsRequiredOffLoopback) {
  ServerOptions o;
  o.bind_address = "0.0.0.0";
  startServer(o);
  const std::string token = server_->token();
  ASSERT_EQ(token.size(), 32u);
  const std::string host = "Host: 127.0.0.1:1234\r\n";
  for (const std::string& target : {std::string("/"), std::string("/api/state"), "/?token=" + token.substr(1),
                                    std::string("/?token=")}) {
    const auto r = rawRequest("GET " + target + " HTTP/1.1\r\n" + host + "\r\n");
    EXPECT_EQ(r.result(), http::status::unauthorized) << target;
    expectSecurityHeaders(r, "401 " + target);
  }
  EXPECT_EQ(rawRequest("GET /ws HTTP/1.1\r\n" + host + kUpgrade + "\r\n").result(), http::status::unauthorized);
  // the URL printed at start: the page, and a cookie for the page's own requests
  auto r = rawRequest("GET /?token=" + token + " HTTP/1.1\r\n" + host + "\r\n");
  EXPECT_EQ(r.result(), http::status::ok);
  const std::string cookie = std::string(r[http::field::set_cookie]);
  EXPECT_EQ(cookie.rfind(std::string(kTokenCookie) + "=" + token + ";", 0), 0u) << cookie;
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos);
  const std::string with_cookie = "Cookie: other=1; " + std::string(kTokenCookie) + "=" + token + "\r\n";
  EXPECT_EQ(rawRequest("GET /app.js HTTP/1.1\r\n" + host + with_cookie + "\r\n").result(), http::status::ok);
  EXPECT_EQ(rawRequest("GET /api/state HTTP/1.1\r\n" + host + "Authorization: Bearer " + token + "\r\n\r\n").result(),
            http::status::ok);
  EXPECT_EQ(rawRequest("GET /ws HTTP/1.1\r\n" + host + with_cookie + kUpgrade + "\r\n").result(),
            http::status::switching_protocols);
  EXPECT_GE(server_->counters().token_refused.load(), 5u);
}

TEST_F(Fixture, NoTokenOnLoopback) {
  startServer();
  EXPECT_TRUE(server_->token().empty());
  EXPECT_EQ(get("/").result(), http::status::ok);
}
