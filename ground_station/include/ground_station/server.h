// The ground station's HTTP + WebSocket server (Boost.Beast on one boost::asio thread of
// its own; ROS-free). Static files from www_root, GET /api/state, the /ws stream.
// Nothing here blocks the caller: the state comes from a callback that copies a
// snapshot, commands and recordings are handed to callbacks that must return at once and
// answer later (from any thread) through the `done` functions, console lines are queued.
// Every queue is bounded: a slow client gets state frames skipped, not a growing queue.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ground_station {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  int port = 8080;  // 0: any free port (see Server::port())
  std::string www_root;
  std::vector<std::string> allowed_origins;  // see allowedOrigins()
  int max_clients = 8;                       // WebSocket sessions, reserved at the handshake
  int max_http_connections = 32;             // plain HTTP connections open at once
  int max_connections_per_address = 16;      // HTTP + WebSocket connections from one remote address
  double header_timeout_s = 5.0;             // a request's headers must be complete this soon
  bool allow_commands = false;
  bool allow_record = false;
  // Required on every request when not empty (README "Safety"); start() makes one up
  // when the server is bound beyond loopback and none is given.
  std::string token;
  std::size_t max_queued_messages = 64;  // per session, console/results (oldest dropped)
  double write_timeout_s = 10.0;         // a client that takes no data for this long is dropped
};

// Sent on every HTTP response, refusals and the WebSocket handshake's included: the page
// loads only its own scripts, styles and connections, and is never framed by another site.
constexpr const char* kContentSecurityPolicy =
    "default-src 'self'; connect-src 'self'; frame-ancestors 'none'; object-src 'none'; base-uri 'none'";

struct ServerCounters {
  std::atomic<uint64_t> http_requests{0}, http_refused{0}, ws_sessions{0}, ws_refused_origin{0},
      ws_refused_full{0}, state_frames_sent{0}, state_frames_skipped{0}, messages_dropped{0},
      protocol_errors{0}, bytes_sent{0}, refused_per_address{0}, header_timeouts{0}, token_refused{0};
  std::atomic<int> clients{0};  // WebSocket sessions, counted from the handshake on
};

class Server {
 public:
  using StateFn = std::function<std::string()>;  // encoded state snapshot; called on the server thread
  using CommandDone = std::function<void(bool ok, const std::string& message)>;
  using CommandFn = std::function<void(const std::string& frame, CommandDone done)>;
  using RecordDone = std::function<void(bool on, bool ok, const std::string& message, const std::string& file)>;
  using RecordFn = std::function<void(bool on, RecordDone done)>;

  Server(ServerOptions options, StateFn state, CommandFn command, RecordFn record);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds, listens and starts the server thread. false with the reason on failure.
  bool start(std::string* error);
  void stop();
  // The port actually bound (useful with port 0).
  int port() const { return bound_port_; }
  // The token every request must carry; empty when none is required.
  const std::string& token() const;
  // Thread-safe, never blocks on the network: queues an encoded console message for
  // every client (at most 256 waiting; the oldest are dropped).
  void broadcast(std::string message);
  const ServerCounters& counters() const;

  struct Impl;  // public only so that the sessions in server.cpp can name it

 private:
  std::shared_ptr<Impl> impl_;
  int bound_port_ = 0;
};

}  // namespace ground_station
