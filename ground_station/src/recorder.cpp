#include "ground_station/recorder.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <thread>

namespace ground_station {

std::string expandHome(const std::string& path) {
  if (path == "~" || path.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    return std::string(home ? home : "") + path.substr(1);
  }
  return path;
}

std::string recordFileName(const std::string& dir, long long unix_time_s) {
  const std::time_t t = static_cast<std::time_t>(unix_time_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "ground_station_%Y-%m-%d-%H-%M-%S.bag", &tm);
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  return d + "/" + buf;
}

namespace {

bool makeDirs(const std::string& dir, std::string* error) {
  std::string cur;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!cur.empty() && ::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) {
        *error = "cannot create " + cur + ": " + std::strerror(errno);
        return false;
      }
    }
    if (i < dir.size()) cur.push_back(dir[i]);
  }
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    *error = dir + " is not a folder";
    return false;
  }
  return true;
}

// In the child between fork and exec: every descriptor above stderr closed. close_range
// when the kernel has it (5.9+), else one by one up to the limit.
void closeInheritedDescriptors() {
#ifdef SYS_close_range
  if (::syscall(SYS_close_range, 3u, ~0u, 0u) == 0) return;
#endif
  const long max_fd = ::sysconf(_SC_OPEN_MAX);
  for (long fd = 3; fd < (max_fd > 0 ? max_fd : 65536); ++fd) ::close(static_cast<int>(fd));
}

std::string megabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  return buf;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

long long freeBytes(const std::string& path) {
  struct statvfs st;
  if (::statvfs(path.c_str(), &st) != 0) return -1;
  return static_cast<long long>(st.f_bavail) * static_cast<long long>(st.f_frsize);
}

bool Recorder::start(const std::string& dir_in, const std::vector<std::string>& topics, long long unix_time_s,
                     std::string* file, std::string* error) {
  std::string why;
  poll(&why);
  if (pid_ > 0) {
    *error = "already recording to " + file_;
    return false;
  }
  if (topics.empty()) {
    *error = "no topics to record";
    return false;
  }
  const std::string dir = expandHome(dir_in);
  if (dir.empty()) {
    *error = "no record folder";
    return false;
  }
  if (!makeDirs(dir, error)) return false;
  const long long free_bytes = freeBytes(dir);
  if (limits_.min_free_mb > 0 && free_bytes >= 0 && free_bytes < limits_.min_free_mb * 1e6) {
    *error = "only " + megabytes(static_cast<double>(free_bytes)) + " free in " + dir + " (record_min_free_mb is " +
             number(limits_.min_free_mb) + "): not recording";
    return false;
  }
  std::string base = recordFileName(dir, unix_time_s);
  base.resize(base.size() - 4);  // without ".bag"
  std::string name = base + ".bag";
  // two recordings in the same second: keep both
  for (int k = 1; ::access(name.c_str(), F_OK) == 0 || ::access((name + ".active").c_str(), F_OK) == 0; ++k)
    name = base + "_" + std::to_string(k) + ".bag";

  std::vector<std::string> args = {program_, "record", "-O", name};
  for (const std::string& t : topics) args.push_back(t);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    return false;
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGINT);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
    // default dispositions for the signals the recorder relies on
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    closeInheritedDescriptors();
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent: no race with the first kill()
  pid_ = pid;
  file_ = name;
  dir_ = dir;
  started_ = std::chrono::steady_clock::now();
  *file = name;
  return true;
}

long long Recorder::bagBytes() const {
  struct stat st;
  if (::stat((file_ + ".active").c_str(), &st) == 0 || ::stat(file_.c_str(), &st) == 0)
    return static_cast<long long>(st.st_size);
  return 0;
}

bool Recorder::checkLimits(std::string* why) const {
  if (pid_ <= 0) return true;
  const double bytes = static_cast<double>(bagBytes());
  if (limits_.max_size_mb > 0 && bytes >= limits_.max_size_mb * 1e6) {
    *why = "the bag reached " + megabytes(bytes) + " (record_max_size_mb is " + number(limits_.max_size_mb) + ")";
    return false;
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  if (limits_.max_duration_s > 0 && elapsed_s >= limits_.max_duration_s) {
    *why = "recorded for " + std::to_string(static_cast<long long>(elapsed_s)) + " s (record_max_duration_s is " +
           number(limits_.max_duration_s) + ")";
    return false;
  }
  const long long free_bytes = freeBytes(dir_);
  if (limits_.min_free_mb > 0 && free_bytes >= 0 && free_bytes < limits_.min_free_mb * 1e6) {
    *why = "only " + megabytes(static_cast<double>(free_bytes)) + " left free in " + dir_ + " (record_min_free_mb is " +
           number(limits_.min_free_mb) + ")";
    return false;
  }
  return true;
}

bool Recorder::poll(std::string* why) {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  if (r == pid_) {
    if (WIFEXITED(status)) *why = "recorder exited with status " + std::to_string(WEXITSTATUS(status));
    else if (WIFSIGNALED(status)) *why = "recorder killed by signal " + std::to_string(WTERMSIG(status));
    else *why = "recorder ended";
  } else {
    *why = "recorder lost";
  }
  ::kill(-pid_, SIGINT);  // anything left in its group
  pid_ = -1;
  return false;
}

bool Recorder::stop(std::string* message, double timeout_s) {
  if (pid_ <= 0) {
    *message = "not recording";
    return false;
  }
  ::kill(-pid_, SIGINT);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  bool clean = false;
  for (;;) {
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_ || r < 0) {
      clean = r == pid_;
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid_, SIGTERM);
      std::this_thread::sleep_for(std::chrono::seconds(2));
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      *message = "recorder did not stop on SIGINT within " + std::to_string(static_cast<int>(timeout_s)) +
                 " s: killed (the bag may be left as .bag.active)";
      pid_ = -1;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pid_ = -1;
  // the python front end exits when its recorder child has closed the bag; give the file
  // system a moment in case the child is still renaming .active
  for (int i = 0; i < 50 && ::access(file_.c_str(), F_OK) != 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (::access(file_.c_str(), F_OK) == 0) {
    *message = "recorded " + file_;
    return clean;
  }
  *message = "recorder stopped but " + file_ + " is missing (nothing recorded, or the bag is still .active)";
  return false;
}

}  // namespace ground_station
