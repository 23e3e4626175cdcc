// The server in-process on a free port, against Beast clients: static files, refusals,
// the WebSocket protocol, bounds, and a client that stops reading.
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
    o.bind_address = "127.0.0.1";
    o.port = 0;
    o.www_root = dir_;
    if (o.allowed_origins.empty()) o.allowed_origins = {"http://127.0.0.1:1234"};
    server_ = std::make_unique<Server>(
        o, [this] { ++state_calls_; return state_text_; },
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
  std::atomic<int> state_calls_{0};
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
  startServer();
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
