// `rosbag record` as a child process (ROS-free: fork/exec and signals only).
// Started in its own process group so that SIGINT reaches rosbag's recorder (the python
// front end runs the C++ `record` as its child): on SIGINT the recorder closes the bag
// properly (the .bag.active file is renamed to .bag). The child also gets SIGINT when
// this process dies (PR_SET_PDEATHSIG), so a crash does not leave a recorder behind, and
// closes every descriptor it inherited but stdin/stdout/stderr before exec (the server's
// listening and client sockets must not live on in rosbag).
// A recording is bounded (RecordLimits): start() refuses below the free-space floor, and
// checkLimits() says when the bag has grown too large, run too long or the disk is
// nearly full, for the caller to stop it.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace ground_station {

// "~" or "~/..." -> $HOME/...
std::string expandHome(const std::string& path);
// "<dir>/ground_station_YYYY-MM-DD-HH-MM-SS.bag" (UTC) for the given time.
std::string recordFileName(const std::string& dir, long long unix_time_s);

struct RecordLimits {
  double max_size_mb = 2048;      // bag size (MB = 1e6 bytes); <= 0: no limit
  double max_duration_s = 3600;   // <= 0: no limit
  double min_free_mb = 1024;      // free space left on the record folder's file system
};

// Bytes available to this user on the file system holding path; -1 when unknown.
long long freeBytes(const std::string& path);

class Recorder {
 public:
  // program: "rosbag" (found on PATH); extra_args go before the topics.
  explicit Recorder(std::string program = "rosbag") : program_(std::move(program)) {}
  ~Recorder() { std::string m; stop(&m); }
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Creates dir (and parents), starts `rosbag record -O <file> topics...`. false with the
  // reason when already recording, the folder cannot be made, the topic list is empty or
  // fork/exec fails (an exec failure shows as an early exit, see poll()).
  bool start(const std::string& dir, const std::vector<std::string>& topics, long long unix_time_s,
             std::string* file, std::string* error);
  // SIGINT to the recorder's group, waits up to timeout_s for it to exit, then SIGTERM,
  // then SIGKILL. true when the recorder exited by itself on SIGINT (the bag is closed).
  bool stop(std::string* message, double timeout_s = 10.0);
  // Reaps a recorder that ended by itself; returns false (and why) when it is gone.
  bool poll(std::string* why);
  // false with the reason when the recording reached a limit (the caller stops it).
  bool checkLimits(std::string* why) const;
  void setLimits(const RecordLimits& limits) { limits_ = limits; }
  const RecordLimits& limits() const { return limits_; }
  // Size of the bag so far (the .active file while recording), bytes.
  long long bagBytes() const;
  bool running() const { return pid_ > 0; }
  const std::string& file() const { return file_; }

 private:
  std::string program_;
  pid_t pid_ = -1;
  std::string file_, dir_;
  RecordLimits limits_;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace ground_station
