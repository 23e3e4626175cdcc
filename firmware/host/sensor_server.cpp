// sensor_server: the I2C bus of the emulated board. Connects to QEMU's USART2 (a unix
// socket chardev), answers the firmware's register transactions from the chip models
// fed by the virtual board's sensor models, and reconnects when QEMU restarts.
//
// usage: sensor_server --socket PATH [--control FIFO] [--unit N] [--seed N]
//   --control: a FIFO taking lines "silence <accel|gyro|mag|baro>" / "answer <...>"
// Prints its counters to stderr every 10 s and on exit.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sensor_service.h"

namespace {

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

int connectTo(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void printCounters(const firmware::model::SensorService& s) {
  const auto& c = s.counters();
  const auto& p = s.parserCounters();
  std::fprintf(stderr,
               "sensor_server: requests %llu, refused %llu (bad crc %u, bad header %u, skipped bytes %u), "
               "nacked %llu, samples %llu\n",
               static_cast<unsigned long long>(c.requests), static_cast<unsigned long long>(c.refused), p.bad_crc,
               p.bad_header, p.skipped_bytes, static_cast<unsigned long long>(c.nacked),
               static_cast<unsigned long long>(c.samples));
}

}  // namespace

int main(int argc, char** argv) {
  std::string socket_path, control_path;
  firmware::model::ServiceConfig config;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i)
    if (std::strstr(argv[i], ":=") == nullptr) args.push_back(argv[i]);  // roslaunch's __name:= ...
  for (size_t i = 0; i + 1 < args.size(); i += 2) {
    const std::string k = args[i], v = args[i + 1];
    if (k == "--socket") socket_path = v;
    else if (k == "--control") control_path = v;
    else if (k == "--unit") config.unit = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--seed") config.seed = std::strtoull(v.c_str(), nullptr, 10);
    else {
      std::fprintf(stderr, "sensor_server: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (socket_path.empty()) {
    std::fprintf(stderr, "usage: sensor_server --socket PATH [--control FIFO] [--unit N] [--seed N]\n");
    return 2;
  }
  signal(SIGTERM, onSignal);
  signal(SIGINT, onSignal);
  signal(SIGPIPE, SIG_IGN);

  int control_fd = -1;
  if (!control_path.empty()) {
    if (::mkfifo(control_path.c_str(), 0600) != 0 && errno != EEXIST) {
      std::fprintf(stderr, "sensor_server: cannot create %s: %s\n", control_path.c_str(), std::strerror(errno));
      return 1;
    }
    control_fd = ::open(control_path.c_str(), O_RDWR | O_NONBLOCK);  // RDWR: never EOF
  }

  firmware::model::SensorService service(config);
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  double next_print = 10.0;
  std::string control_line;
  std::vector<uint8_t> out;
  int fd = -1;
  while (!g_stop) {
    // (Re)connect to QEMU's USART2.
    if (fd < 0) {
      fd = connectTo(socket_path);
      if (fd < 0) {
        ::usleep(50000);
        continue;
      }
      std::fprintf(stderr, "sensor_server: connected to %s\n", socket_path.c_str());
    }
    pollfd fds[2] = {{fd, POLLIN, 0}, {control_fd, POLLIN, 0}};
    if (::poll(fds, control_fd >= 0 ? 2 : 1, 200) < 0 && errno != EINTR) break;
    if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      uint8_t buf[512];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) {
        std::fprintf(stderr, "sensor_server: QEMU closed the link, waiting for it again\n");
        ::close(fd);
        fd = -1;
        continue;
      }
      out.clear();
      service.receive(buf, static_cast<size_t>(n), seconds(), out);
      for (size_t off = 0; off < out.size();) {
        const ssize_t w = ::write(fd, out.data() + off, out.size() - off);
        if (w <= 0) break;
        off += static_cast<size_t>(w);
      }
    }
    if (control_fd >= 0 && (fds[1].revents & POLLIN)) {
      char buf[256];
      const ssize_t n = ::read(control_fd, buf, sizeof buf);
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] != '\n') {
          control_line += buf[i];
          continue;
        }
        std::fprintf(stderr, "sensor_server: %s: %s\n", control_line.c_str(),
                     service.control(control_line) ? "done" : "unknown command");
        control_line.clear();
      }
    }
    if (seconds() >= next_print) {
      printCounters(service);
      next_print += 10.0;
    }
  }
  printCounters(service);
  if (fd >= 0) ::close(fd);
  return 0;
}
