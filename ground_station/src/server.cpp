#include "ground_station/server.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/version.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

#include "ground_station/http_util.h"
#include "ground_station/state.h"

namespace ground_station {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {
constexpr std::size_t kMaxBroadcastPending = 256;
constexpr std::size_t kHeaderLimit = 8192;
constexpr const char* kServerName = "ground_station";

std::string_view sv(beast::string_view s) { return {s.data(), s.size()}; }

// On every response (README "Safety"): no foreign script, style, frame or connection.
template <class Fields>
void setSecurityHeaders(Fields& f) {
  f.set("Content-Security-Policy", kContentSecurityPolicy);
  f.set("X-Frame-Options", "DENY");
  f.set("X-Content-Type-Options", "nosniff");
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

class WsSession;

struct Server::Impl : std::enable_shared_from_this<Server::Impl> {
  ServerOptions opt;
  StateFn state_fn;
  CommandFn command_fn;
  RecordFn record_fn;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;
  ServerCounters counters;
  std::atomic<int> http_connections{0};
  // sessions: touched on the server thread only
  std::vector<std::weak_ptr<WsSession>> sessions;
  // console messages from other threads
  std::mutex pending_mutex;
  std::deque<std::string> pending;
  bool drain_posted = false;
  // connections per remote address (HTTP and WebSocket)
  std::mutex address_mutex;
  std::map<net::ip::address, int> per_address;

  void doAccept();
  void drain();
  // A WebSocket slot, taken at the handshake so that concurrent handshakes cannot
  // exceed max_clients; released by the session's destructor.
  bool reserveClient() {
    int n = counters.clients.load();
    while (n < opt.max_clients)
      if (counters.clients.compare_exchange_weak(n, n + 1)) return true;
    return false;
  }
};

// One connection's share of its address's cap; released when the last holder (the HTTP
// session, then the WebSocket session it became) goes away.
class AddressSlot {
 public:
  static std::shared_ptr<AddressSlot> take(const std::shared_ptr<Server::Impl>& server, const net::ip::address& a) {
    std::lock_guard<std::mutex> lock(server->address_mutex);
    int& n = server->per_address[a];
    if (n >= server->opt.max_connections_per_address) {
      if (n == 0) server->per_address.erase(a);
      return nullptr;
    }
    ++n;
    return std::shared_ptr<AddressSlot>(new AddressSlot(server, a));
  }
  ~AddressSlot() {
    std::lock_guard<std::mutex> lock(server_->address_mutex);
    auto it = server_->per_address.find(address_);
    if (it != server_->per_address.end() && --it->second <= 0) server_->per_address.erase(it);
  }

 private:
  AddressSlot(std::shared_ptr<Server::Impl> server, net::ip::address a) : server_(std::move(server)), address_(a) {}
  std::shared_ptr<Server::Impl> server_;
  net::ip::address address_;
};

// --------------------------------------------------------------- WebSocket session

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  // The caller has reserved a client slot (Impl::reserveClient) for this session.
  WsSession(tcp::socket&& socket, std::shared_ptr<Server::Impl> server, std::shared_ptr<AddressSlot> slot)
      : ws_(std::move(socket)), server_(std::move(server)), slot_(std::move(slot)), timer_(ws_.get_executor()) {}

  void run(http::request<http::empty_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    // the 101 and Beast's own refusals of a bad handshake (400, 426) carry them too
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, kServerName);
      setSecurityHeaders(res);
    }));
    // the message limit is enforced by reading at most kMaxClientMessageBytes + 1 bytes
    // of a message (onRead), so that the client can be told why it is dropped
    ws_.read_message_max(1 << 20);
    ws_.auto_fragment(false);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::onAccept, shared_from_this()));
  }

  // server thread only
  void enqueue(std::string msg) {
    if (closing_) return;
    if (queue_.size() >= server_->opt.max_queued_messages) {
      queue_.pop_front();
      ++server_->counters.messages_dropped;
    }
    queue_.push_back(std::move(msg));
    if (!writing_) writeNext();
  }

  void abort() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  void onAccept(beast::error_code ec) {
    if (ec) return;
    ++server_->counters.ws_sessions;
    server_->sessions.push_back(weak_from_this());
    enqueue(encodeHello(server_->opt.allow_commands, rate_hz_));
    next_tick_ = std::chrono::steady_clock::now();
    armTimer();
    doRead();
  }

 public:
  ~WsSession() { --server_->counters.clients; }

 private:
  void armTimer() {
    const auto period = std::chrono::microseconds(1000000 / rate_hz_);
    next_tick_ += period;
    const auto now = std::chrono::steady_clock::now();
    if (next_tick_ < now) next_tick_ = now + period;  // fell behind: skip, do not burst
    timer_.expires_at(next_tick_);
    timer_.async_wait(beast::bind_front_handler(&WsSession::onTimer, shared_from_this(), timer_generation_));
  }

  void onTimer(unsigned generation, beast::error_code ec) {
    if (ec || generation != timer_generation_ || closing_ || closed_) return;
    if (writing_) {
      const double busy_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start_).count();
      if (busy_s > server_->opt.write_timeout_s) {  // the client stopped reading
        abort();
        return;
      }
      if (state_pending_) ++server_->counters.state_frames_skipped;
      state_pending_ = true;  // sent when the current write ends (the newest snapshot then)
    } else {
      writeState();
    }
    armTimer();
  }

  void writeState() {
    state_pending_ = false;
    ++server_->counters.state_frames_sent;
    startWrite(server_->state_fn());
  }

  void writeNext() {
    if (closed_) return;
    if (!queue_.empty()) {
      std::string m = std::move(queue_.front());
      queue_.pop_front();
      startWrite(std::move(m));
    } else if (close_after_write_) {
      close_after_write_ = false;
      ws_.async_close(close_reason_, beast::bind_front_handler(&WsSession::onClose, shared_from_this()));
    } else if (state_pending_ && !closing_) {
      writeState();
    }
  }

  void startWrite(std::string msg) {
    writing_ = true;
    write_start_ = std::chrono::steady_clock::now();
    current_ = std::move(msg);
    ws_.text(true);
    ws_.async_write(net::buffer(current_), beast::bind_front_handler(&WsSession::onWrite, shared_from_this()));
  }

  void onWrite(beast::error_code ec, std::size_t n) {
    writing_ = false;
    if (ec) {
      closed_ = true;
      timer_.cancel();
      return;
    }
    server_->counters.bytes_sent += n;
    writeNext();
  }

  void onClose(beast::error_code) {
    closed_ = true;
    timer_.cancel();
  }

  void doRead() {
    const std::size_t room = kMaxClientMessageBytes + 1 - buffer_.size();
    ws_.async_read_some(buffer_, room, beast::bind_front_handler(&WsSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, std::size_t) {
    if (ec) {  // closed by the peer, or the socket went away
      closed_ = true;
      timer_.cancel();
      return;
    }
    if (closing_) return;
    if (buffer_.size() > kMaxClientMessageBytes) {
      fail(websocket::close_code::too_big,
           "message too large (more than " + std::to_string(kMaxClientMessageBytes) + " bytes)");
      return;
    }
    if (!ws_.is_message_done()) {
      doRead();
      return;
    }
    if (!ws_.got_text()) {
      fail(websocket::close_code::bad_payload, "binary messages are not accepted");
      return;
    }
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    handle(text);
    if (!closing_) doRead();
  }

  // A protocol error: tell the client why, then close.
  void fail(websocket::close_code code, const std::string& why) {
    ++server_->counters.protocol_errors;
    closing_ = true;
    queue_.clear();
    queue_.push_back(encodeError(why));
    close_reason_ = websocket::close_reason(code, why.substr(0, 120));
    close_after_write_ = true;
    if (!writing_) writeNext();
  }

  void handle(const std::string& text) {
    ClientMessage m;
    std::string error;
    if (!parseClientMessage(text, &m, &error)) {
      fail(websocket::close_code::policy_error, "bad message: " + error);
      return;
    }
    switch (m.type) {
      case ClientMessage::Type::kRate:
        if (m.rate_hz != rate_hz_) {
          rate_hz_ = m.rate_hz;
          ++timer_generation_;  // the wait in flight (if any) is now stale
          timer_.cancel();
          next_tick_ = std::chrono::steady_clock::now();
          armTimer();
        }
        break;
      case ClientMessage::Type::kCommand: {
        if (!server_->opt.allow_commands) {
          enqueue(encodeCommandResult(m.frame, false,
                                      "commands are disabled (start the ground station with allow_commands:=true)"));
          break;
        }
        if (command_busy_) {
          enqueue(encodeCommandResult(m.frame, false, "busy: the previous command has not been answered yet"));
          break;
        }
        command_busy_ = true;
        std::weak_ptr<WsSession> weak = weak_from_this();
        net::io_context& ioc = server_->ioc;
        const std::string frame = m.frame;
        server_->command_fn(frame, [weak, &ioc, frame](bool ok, const std::string& message) {
          net::post(ioc, [weak, frame, ok, message] {
            if (auto s = weak.lock()) {
              s->command_busy_ = false;
              s->enqueue(encodeCommandResult(frame, ok, message));
            }
          });
        });
        break;
      }
      case ClientMessage::Type::kRecord: {
        if (!server_->opt.allow_record) {
          enqueue(encodeRecordResult(m.record_on, false,
                                     "recording is disabled (start the ground station with allow_record:=true)", ""));
          break;
        }
        std::weak_ptr<WsSession> weak = weak_from_this();
        net::io_context& ioc = server_->ioc;
        server_->record_fn(m.record_on, [weak, &ioc](bool on, bool ok, const std::string& message,
                                                     const std::string& file) {
          net::post(ioc, [weak, on, ok, message, file] {
            if (auto s = weak.lock()) s->enqueue(encodeRecordResult(on, ok, message, file));
          });
        });
        break;
      }
    }
  }

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<Server::Impl> server_;
  std::shared_ptr<AddressSlot> slot_;
  net::steady_timer timer_;
  std::chrono::steady_clock::time_point next_tick_, write_start_;
  beast::flat_buffer buffer_;
  std::deque<std::string> queue_;
  std::string current_;
  websocket::close_reason close_reason_;
  int rate_hz_ = kDefaultRateHz;
  unsigned timer_generation_ = 0;
  bool writing_ = false, state_pending_ = false, closing_ = false, closed_ = false,
       close_after_write_ = false, command_busy_ = false;
};

// --------------------------------------------------------------- plain HTTP session

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<Server::Impl> server, std::shared_ptr<AddressSlot> slot)
      : stream_(std::move(socket)), server_(std::move(server)), slot_(std::move(slot)) {
    ++server_->http_connections;
  }
  ~HttpSession() { --server_->http_connections; }

  void run() { doRead(); }

 private:
  void doRead() {
    parser_.emplace();
    parser_->header_limit(kHeaderLimit);
    parser_->body_limit(1024);
    // the whole request within header_timeout_s: a client that trickles its headers
    // (or idles on a kept-alive connection) gives its connection back
    stream_.expires_after(seconds(server_->opt.header_timeout_s));
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    if (ec == beast::error::timeout) {
      ++server_->counters.header_timeouts;
      return;  // the stream is closed: nothing more to say to a client this slow
    }
    if (ec) {
      ++server_->counters.http_refused;
      if (ec == http::error::header_limit || ec == http::error::body_limit) {
        sendSimple(http::status::request_header_fields_too_large, "request too large\n", 11, false);
      } else if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
        sendSimple(http::status::bad_request, "bad request\n", 11, false);
      }
      return;
    }
    ++server_->counters.http_requests;
    http::request<http::empty_body> req = parser_->release();
    const std::string_view target = sv(req.target());
    const std::string_view path = target.substr(0, target.find_first_of("?#"));
    const auto host_it = req.find(http::field::host);
    if (host_it != req.end() && !hostAllowed(sv(host_it->value()), server_->opt.allowed_origins)) {
      ++server_->counters.http_refused;
      return sendSimple(http::status::forbidden, "host not allowed\n", req.version(), false);
    }
    if (!server_->opt.token.empty()) {
      const auto auth = req.find(http::field::authorization);
      const auto cookie = req.find(http::field::cookie);
      const std::string given = requestToken(target, auth == req.end() ? std::string_view() : sv(auth->value()),
                                             cookie == req.end() ? std::string_view() : sv(cookie->value()));
      if (!tokenEqual(given, server_->opt.token)) {
        ++server_->counters.token_refused;
        return sendSimple(http::status::unauthorized, "token required: open the URL the ground station printed\n",
                          req.version(), false);
      }
      // the page's own requests (scripts, /api/state, /ws) then carry it as a cookie
      if (cookie == req.end() || requestToken("", "", sv(cookie->value())) != given)
        set_cookie_ = std::string(kTokenCookie) + "=" + given + "; Path=/; HttpOnly; SameSite=Strict";
    }

    if (websocket::is_upgrade(req)) {
      if (path != "/ws") return sendSimple(http::status::not_found, "not found\n", req.version(), false);
      const auto origin_it = req.find(http::field::origin);
      const std::string_view origin = origin_it == req.end() ? std::string_view() : sv(origin_it->value());
      if (!originAllowed(origin, server_->opt.allowed_origins)) {
        ++server_->counters.ws_refused_origin;
        return sendSimple(http::status::forbidden, "origin not allowed\n", req.version(), false);
      }
      if (!server_->reserveClient()) {
        ++server_->counters.ws_refused_full;
        return sendSimple(http::status::service_unavailable, "too many clients\n", req.version(), false);
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), server_, slot_)->run(std::move(req));
      return;
    }

    const bool keep = req.keep_alive();
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return sendSimple(http::status::method_not_allowed, "only GET and HEAD\n", req.version(), keep);
    }
    const bool head = req.method() == http::verb::head;
    if (path == "/ws") {
      return sendSimple(http::status::upgrade_required, "WebSocket only\n", req.version(), keep);
    }
    if (path == "/api/state") {
      http::response<http::string_body> res{http::status::ok, req.version()};
      res.set(http::field::server, kServerName);
      res.set(http::field::content_type, "application/json; charset=utf-8");
      res.set(http::field::cache_control, "no-store");
      res.keep_alive(keep);
      res.body() = server_->state_fn();
      res.prepare_payload();
      if (head) res.body().clear();
      return send(std::move(res));
    }
    std::string file, why;
    if (!resolveStaticPath(server_->opt.www_root, target, &file, &why)) {
      ++server_->counters.http_refused;
      return sendSimple(http::status::not_found, "not found\n", req.version(), keep);
    }
    http::file_body::value_type body;
    beast::error_code fec;
    body.open(file.c_str(), beast::file_mode::scan, fec);
    if (fec) return sendSimple(http::status::not_found, "not found\n", req.version(), keep);
    const auto size = body.size();
    const std::string_view mime = mimeType(file);
    if (head) {
      http::response<http::empty_body> res{http::status::ok, req.version()};
      res.set(http::field::server, kServerName);
      res.set(http::field::content_type, beast::string_view(mime.data(), mime.size()));
      res.content_length(size);
      res.keep_alive(keep);
      return send(std::move(res));
    }
    http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                        std::make_tuple(http::status::ok, req.version())};
    res.set(http::field::server, kServerName);
    res.set(http::field::content_type, beast::string_view(mime.data(), mime.size()));
    res.set(http::field::cache_control, "no-cache");
    res.content_length(size);
    res.keep_alive(keep);
    send(std::move(res));
  }

  void sendSimple(http::status status, const char* text, unsigned version, bool keep) {
    http::response<http::string_body> res{status, version};
    res.set(http::field::server, kServerName);
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.keep_alive(keep);
    res.body() = text;
    res.prepare_payload();
    send(std::move(res));
  }

  template <class Body>
  void send(http::response<Body>&& msg) {
    setSecurityHeaders(msg);
    if (!set_cookie_.empty()) msg.set(http::field::set_cookie, set_cookie_);
    set_cookie_.clear();
    if (msg.result() == http::status::unauthorized) msg.set(http::field::www_authenticate, "Bearer");
    auto sp = std::make_shared<http::response<Body>>(std::move(msg));
    response_ = sp;
    stream_.expires_after(std::chrono::seconds(30));
    http::async_write(stream_, *sp,
                      [self = shared_from_this(), close = sp->need_eof()](beast::error_code ec, std::size_t n) {
                        self->onWrite(close, ec, n);
                      });
  }

  void onWrite(bool close, beast::error_code ec, std::size_t n) {
    response_.reset();
    if (ec) return;
    server_->counters.bytes_sent += n;
    if (close) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    doRead();
  }

  beast::tcp_stream stream_;
  std::shared_ptr<Server::Impl> server_;
  std::shared_ptr<AddressSlot> slot_;
  std::string set_cookie_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
  std::shared_ptr<void> response_;
};

// --------------------------------------------------------------- server

void Server::Impl::doAccept() {
  acceptor.async_accept(net::make_strand(ioc), [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      beast::error_code rec;
      const auto remote = socket.remote_endpoint(rec);
      std::shared_ptr<AddressSlot> slot;
      if (self->http_connections.load() >= self->opt.max_http_connections) {
        ++self->counters.http_refused;
      } else if (rec || !(slot = AddressSlot::take(self, remote.address()))) {
        ++self->counters.refused_per_address;  // one host's flood leaves room for the others
      }
      if (slot) {
        std::make_shared<HttpSession>(std::move(socket), self, std::move(slot))->run();
      } else {
        beast::error_code ignored;
        socket.close(ignored);  // too many at once: refuse rather than queue
      }
    }
    self->doAccept();
  });
}

void Server::Impl::drain() {
  std::deque<std::string> batch;
  {
    std::lock_guard<std::mutex> lock(pending_mutex);
    batch.swap(pending);
    drain_posted = false;
  }
  std::vector<std::shared_ptr<WsSession>> live;
  for (auto it = sessions.begin(); it != sessions.end();) {
    if (auto s = it->lock()) {
      live.push_back(std::move(s));
      ++it;
    } else {
      it = sessions.erase(it);
    }
  }
  for (const std::string& m : batch)
    for (auto& s : live) s->enqueue(m);
}

Server::Server(ServerOptions options, StateFn state, CommandFn command, RecordFn record)
    : impl_(std::make_shared<Impl>()) {
  impl_->opt = std::move(options);
  impl_->state_fn = std::move(state);
  impl_->command_fn = std::move(command);
  impl_->record_fn = std::move(record);
}

Server::~Server() { stop(); }

bool Server::start(std::string* error) {
  if (impl_->opt.token.empty() && !isLoopbackAddress(impl_->opt.bind_address)) impl_->opt.token = makeToken();
  beast::error_code ec;
  const auto address = net::ip::make_address(impl_->opt.bind_address, ec);
  if (ec) {
    *error = "bad bind address '" + impl_->opt.bind_address + "': " + ec.message();
    return false;
  }
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->opt.port));
  tcp::acceptor& a = impl_->acceptor;
  a.open(endpoint.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    *error = "cannot listen on " + impl_->opt.bind_address + ":" + std::to_string(impl_->opt.port) + ": " +
             ec.message();
    return false;
  }
  bound_port_ = a.local_endpoint().port();
  impl_->doAccept();
  impl_->thread = std::thread([impl = impl_] { impl->ioc.run(); });
  return true;
}

void Server::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->ioc.stop();
  impl_->thread.join();
}

void Server::broadcast(std::string message) {
  bool post = false;
  {
    std::lock_guard<std::mutex> lock(impl_->pending_mutex);
    if (impl_->pending.size() >= kMaxBroadcastPending) {
      impl_->pending.pop_front();
      ++impl_->counters.messages_dropped;
    }
    impl_->pending.push_back(std::move(message));
    if (!impl_->drain_posted) {
      impl_->drain_posted = true;
      post = true;
    }
  }
  if (post) net::post(impl_->ioc, [impl = impl_] { impl->drain(); });
}

const ServerCounters& Server::counters() const { return impl_->counters; }

const std::string& Server::token() const { return impl_->opt.token; }

}  // namespace ground_station
