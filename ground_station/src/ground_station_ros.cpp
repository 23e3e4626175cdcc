#include "ground_station_ros.h"

#include <imu_stack_msgs/SendFrame.h>
#include <ros/package.h>

#include <cmath>

#include "ground_station/http_util.h"

namespace ground_station {

namespace {

constexpr std::size_t kWorkQueueMax = 8;

std::optional<Vec3> finiteVec(double x, double y, double z) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return std::nullopt;
  return Vec3{x, y, z};
}

const char* levelName(uint8_t level) {
  switch (level) {
    case rosgraph_msgs::Log::DEBUG: return "debug";
    case rosgraph_msgs::Log::INFO: return "info";
    case rosgraph_msgs::Log::WARN: return "warn";
    case rosgraph_msgs::Log::ERROR: return "error";
    case rosgraph_msgs::Log::FATAL: return "fatal";
    default: return "info";
  }
}

std::string stripSlashes(std::string s) {
  while (!s.empty() && s.front() == '/') s.erase(s.begin());
  while (!s.empty() && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

GroundStationRos::GroundStationRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

GroundStationRos::~GroundStationRos() { stop(); }

bool GroundStationRos::start() {
  pnh_.param<std::string>("bind_address", bind_address_, "127.0.0.1");
  pnh_.param("port", port_, 8080);
  pnh_.param<std::string>("www_root", www_root_, "");
  pnh_.param("allow_commands", allow_commands_, false);
  pnh_.param("allow_record", allow_record_, false);
  pnh_.param("record_max_size_mb", record_limits_.max_size_mb, 2048.0);
  pnh_.param("record_max_duration_s", record_limits_.max_duration_s, 3600.0);
  pnh_.param("record_min_free_mb", record_limits_.min_free_mb, 1024.0);
  pnh_.param("max_connections_per_address", max_connections_per_address_, 16);
  pnh_.param<std::string>("allowed_origins", allowed_origins_, "");
  pnh_.param("max_clients", max_clients_, 8);
  pnh_.param<std::string>("driver_ns", driver_ns_, "/imu_board_driver");
  // The node name the driver's log lines carry on /rosout: its own, or the nodelet
  // manager's when the driver runs as a nodelet (roscpp names every line of a process
  // after the process's node). Empty: the driver's <driver_ns>/log_node_name, which it
  // sets at start-up (looked up once a second until found), else driver_ns.
  pnh_.param<std::string>("driver_log_name", driver_log_name_, "");
  driver_log_name_fixed_ = !driver_log_name_.empty();
  pnh_.param<std::string>("record_dir", record_dir_, "~/.ros/ground_station");
  // /rosout itself (every node publishes there), not /rosout_agg: the latter needs the
  // rosout node, which rostest does not start
  pnh_.param<std::string>("rosout_topic", rosout_topic_, "/rosout");
  pnh_.param("service_timeout_s", service_timeout_s_, 2.0);
  pnh_.param("console_rate_limit_hz", console_rate_limit_hz_, 50.0);
  pnh_.param("frame_rate_limit_hz", frame_rate_limit_hz_, 20.0);
  if (!(frame_rate_limit_hz_ >= 0.0 && frame_rate_limit_hz_ <= 1000.0)) {
    ROS_WARN("~frame_rate_limit_hz must be in 0..1000, not %g; using 20", frame_rate_limit_hz_);
    frame_rate_limit_hz_ = 20.0;
  }
  // The raw angles' yaw needs the declination; by default the AHRS's own (config/fusion.yaml,
  // overridden for the virtual board by config/virtual_board_site.yaml).
  double ahrs_declination = 0.0;
  nh_.param("ahrs/declination", ahrs_declination, 0.0);
  pnh_.param("declination_rad", declination_rad_, ahrs_declination);
  if (!pnh_.getParam("record_topics", record_topics_)) {
    record_topics_ = {"imu/data_raw", "imu/mag", "pressure", "temperature", "gps/nmea_sentence", "diagnostics"};
  }
  if (port_ < 0 || port_ > 65535) {
    ROS_FATAL("~port must be in 0..65535, not %d", port_);
    return false;
  }
  if (max_clients_ < 1 || max_clients_ > 64) {
    ROS_WARN("~max_clients must be in 1..64, not %d; using 8", max_clients_);
    max_clients_ = 8;
  }
  if (!(service_timeout_s_ > 0.0)) service_timeout_s_ = 2.0;
  if (max_connections_per_address_ < 1) {
    ROS_WARN("~max_connections_per_address must be at least 1, not %d; using 16", max_connections_per_address_);
    max_connections_per_address_ = 16;
  }
  recorder_.setLimits(record_limits_);
  if (www_root_.empty()) www_root_ = ros::package::getPath("ground_station") + "/www";
  for (std::string& t : record_topics_) t = nh_.resolveName(t);
  driver_ns_ = nh_.resolveName(driver_ns_);
  driver_name_ = driver_ns_;
  driver_log_name_ = driver_log_name_.empty() ? driver_name_ : nh_.resolveName(driver_log_name_);
  console_tokens_ = console_rate_limit_hz_;
  console_last_ = ros::WallTime::now();

  ServerOptions so;
  so.bind_address = bind_address_;
  so.port = port_;
  so.www_root = www_root_;
  so.allowed_origins = allowedOrigins(allowed_origins_, bind_address_, port_);
  so.max_clients = max_clients_;
  so.max_connections_per_address = max_connections_per_address_;
  so.allow_commands = allow_commands_;
  so.allow_record = allow_record_;
  server_ = std::make_unique<Server>(
      so, [this] { return snapshot(); },
      [this](const std::string& f, Server::CommandDone d) { command(f, std::move(d)); },
      [this](bool on, Server::RecordDone d) { record(on, std::move(d)); });
  std::string error;
  if (!server_->start(&error)) {
    ROS_FATAL("ground station: %s", error.c_str());
    return false;
  }
  worker_ = std::thread([this] { workerLoop(); });

  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  subs_.push_back(nh_.subscribe("imu/data", 20, &GroundStationRos::onImu, this, hints));
  subs_.push_back(nh_.subscribe("imu/data_raw", 20, &GroundStationRos::onImuRaw, this, hints));
  subs_.push_back(nh_.subscribe("imu/mag", 20, &GroundStationRos::onMag, this, hints));
  subs_.push_back(nh_.subscribe("gps/fix", 10, &GroundStationRos::onFix, this, hints));
  subs_.push_back(nh_.subscribe("gps/vel", 10, &GroundStationRos::onVel, this, hints));
  subs_.push_back(nh_.subscribe("gps/nmea_sentence", 50, &GroundStationRos::onNmea, this, hints));
  subs_.push_back(nh_.subscribe("odometry/filtered", 10, &GroundStationRos::onOdometry, this, hints));
  subs_.push_back(nh_.subscribe("altitude", 10, &GroundStationRos::onAltitude, this, hints));
  subs_.push_back(nh_.subscribe("altitude/baro", 10, &GroundStationRos::onBaroAltitude, this, hints));
  subs_.push_back(nh_.subscribe("diagnostics", 10, &GroundStationRos::onDiagnostics, this));
  subs_.push_back(nh_.subscribe("board/attitude", 20, &GroundStationRos::onBoardAttitude, this, hints));
  subs_.push_back(nh_.subscribe("board/euler_raw", 10, &GroundStationRos::onBoardEulerRaw, this, hints));
  subs_.push_back(nh_.subscribe("board/altitude", 20, &GroundStationRos::onBoardAltitude, this, hints));
  subs_.push_back(nh_.subscribe("board/fix", 10, &GroundStationRos::onBoardFix, this, hints));
  subs_.push_back(nh_.subscribe("board/velocity", 10, &GroundStationRos::onBoardVelocity, this, hints));
  subs_.push_back(nh_.subscribe("board/frames", 1000, &GroundStationRos::onBoardFrame, this, hints));
  subs_.push_back(nh_.subscribe(rosout_topic_, 100, &GroundStationRos::onRosout, this));
  recorder_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &GroundStationRos::onCheckRecorder, this);
  if (!driver_log_name_fixed_)
    driver_name_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &GroundStationRos::onLookUpDriverLogName, this);

  // Beyond loopback every request needs the token: the URL to open carries it.
  const std::string token = server_->token().empty() ? "" : "?token=" + server_->token();
  ROS_INFO("ground station on http://%s:%d/%s (www_root %s, commands %s, recording %s, max %d clients)",
           bind_address_.c_str(), server_->port(), token.c_str(), www_root_.c_str(),
           allow_commands_ ? "allowed" : "refused", allow_record_ ? "allowed" : "refused", max_clients_);
  if (!token.empty())
    ROS_WARN("ground station: bound beyond loopback (%s): open the URL above, with its token; the ROS side "
             "(master, topics, services) has no such gate: see the README (ROS_IP, firewall)",
             bind_address_.c_str());
  return true;
}

void GroundStationRos::stop() {
  subs_.clear();
  recorder_timer_.stop();
  driver_name_timer_.stop();
  if (server_) server_->stop();
  {
    std::lock_guard<std::mutex> lock(work_mutex_);
    work_stop_ = true;
  }
  work_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  std::lock_guard<std::mutex> lock(recorder_mutex_);
  if (recorder_.running()) {
    std::string m;
    recorder_.stop(&m);
    // roscpp's logging may already be shut down here
    std::fprintf(stderr, "ground station: %s\n", m.c_str());
  }
}

void GroundStationRos::touch(const ros::Time& stamp) {
  const double s = stamp.toSec();
  if (s > state_.stamp_s) state_.stamp_s = s;
}

void GroundStationRos::onImu(const sensor_msgs::Imu::ConstPtr& m) {
  const auto& q = m->orientation;
  if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.orientation = Quat{q.w, q.x, q.y, q.z};
  touch(m->header.stamp);
}

void GroundStationRos::onImuRaw(const sensor_msgs::Imu::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& a = m->linear_acceleration;
  const auto& g = m->angular_velocity;
  if (auto v = finiteVec(a.x, a.y, a.z)) state_.accel_mps2 = v;
  if (auto v = finiteVec(g.x, g.y, g.z)) state_.gyro_rads = v;
  touch(m->header.stamp);
}

void GroundStationRos::onMag(const sensor_msgs::MagneticField::ConstPtr& m) {
  const auto& f = m->magnetic_field;
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto v = finiteVec(f.x, f.y, f.z)) state_.mag_t = v;
}

void GroundStationRos::onFix(const sensor_msgs::NavSatFix::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  GpsState& g = state_.gps;
  switch (m->status.status) {
    case sensor_msgs::NavSatStatus::STATUS_FIX: g.status = "fix"; break;
    case sensor_msgs::NavSatStatus::STATUS_SBAS_FIX: g.status = "sbas_fix"; break;
    case sensor_msgs::NavSatStatus::STATUS_GBAS_FIX: g.status = "gbas_fix"; break;
    default: g.status = "no_fix";
  }
  const bool good = m->status.status >= sensor_msgs::NavSatStatus::STATUS_FIX && std::isfinite(m->latitude) &&
                    std::isfinite(m->longitude) && std::isfinite(m->altitude);
  if (!good) return;  // keep the last position; status says it is stale
  g.lat_deg = m->latitude;
  g.lon_deg = m->longitude;
  // the track's origin: the first good fix
  if (!gps_origin_) gps_origin_ = std::array<double, 3>{m->latitude, m->longitude, m->altitude};
  state_.gps_enu_m = geodeticToLocalEnu(m->latitude, m->longitude, m->altitude, (*gps_origin_)[0],
                                        (*gps_origin_)[1], (*gps_origin_)[2]);
}

void GroundStationRos::onVel(const geometry_msgs::TwistStamped::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (have_rmc_) return;  // RMC says what the receiver itself reported
  const double e = m->twist.linear.x, n = m->twist.linear.y;
  if (!std::isfinite(e) || !std::isfinite(n)) return;
  state_.gps.speed_mps = std::hypot(e, n);
  double c = std::atan2(e, n) * kRadToDeg;
  if (c < 0) c += 360.0;
  state_.gps.course_deg = c;
}

void GroundStationRos::onNmea(const imu_stack_msgs::NmeaSentence::ConstPtr& m) {
  if (m->sentence.size() > 256) return;  // NMEA sentences are at most 82 characters
  std::lock_guard<std::mutex> lock(mutex_);
  gps_nmea::Sentence s;
  if (nmea_.parse(m->sentence, &s) != gps_nmea::ParseOutcome::kDecoded) return;
  GpsState& g = state_.gps;
  switch (s.type) {
    case gps_nmea::SentenceType::kGGA:
      if (s.gga.time_s) g.time_utc_s = s.gga.time_s;
      g.fix_quality = s.gga.quality;
      g.sats = s.gga.sats_used;
      if (s.gga.hdop) g.hdop = s.gga.hdop;
      g.alt_msl_m = s.gga.alt_msl_m;
      state_.gps_alt_m = s.gga.alt_msl_m;
      break;
    case gps_nmea::SentenceType::kGSA:
      g.fix_mode = s.gsa.fix_type;
      g.vdop = s.gsa.vdop;
      if (s.gsa.hdop) g.hdop = s.gsa.hdop;
      break;
    case gps_nmea::SentenceType::kRMC:
      have_rmc_ = true;
      if (s.rmc.time_s) g.time_utc_s = s.rmc.time_s;
      g.speed_mps = s.rmc.speed_knots ? std::optional<double>(*s.rmc.speed_knots * 1852.0 / 3600.0) : std::nullopt;
      g.course_deg = s.rmc.course_deg;
      break;
    default:
      break;
  }
}

void GroundStationRos::onOdometry(const nav_msgs::Odometry::ConstPtr& m) {
  const auto& p = m->pose.pose.position;
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto v = finiteVec(p.x, p.y, p.z)) state_.fused_enu_m = v;
}

void GroundStationRos::onAltitude(const imu_stack_msgs::Altitude::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::isfinite(m->altitude_msl_m)) state_.fused_alt_m = m->altitude_msl_m;
}

void GroundStationRos::onBaroAltitude(const imu_stack_msgs::Altitude::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::isfinite(m->altitude_msl_m)) state_.baro_alt_m = m->altitude_msl_m;
}

void GroundStationRos::onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
  // diagnostic_updater names a node's statuses "<node name without leading slash>: <task>"
  const std::string prefix = stripSlashes(driver_name_) + ": ";
  std::vector<std::pair<std::string, std::string>> counters;
  std::string message;
  int level = -1;
  for (const auto& st : m->status) {
    if (st.name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string task = st.name.substr(prefix.size());
    level = std::max(level, static_cast<int>(st.level));
    if (!message.empty()) message += "; ";
    message += task + ": " + st.message;
    for (const auto& kv : st.values) {
      if (counters.size() >= kMaxCounters) break;
      const std::string k = truncateUtf8(kv.key, kMaxKeyLength);
      bool dup = false;
      for (const auto& c : counters) dup = dup || c.first == k;
      if (!dup) counters.emplace_back(k, truncateUtf8(kv.value, kMaxValueLength));
    }
  }
  if (level < 0) return;  // another node's diagnostics
  std::lock_guard<std::mutex> lock(mutex_);
  state_.have_driver = true;
  state_.driver_level = std::min(level, 3);
  state_.driver_message = truncateUtf8(message, kMaxTextLength);
  // the driver publishes its tasks in one array; keep counters of tasks it sent before
  for (auto& c : counters) {
    bool found = false;
    for (auto& old : state_.driver_counters)
      if (old.first == c.first) { old.second = c.second; found = true; break; }
    if (!found && state_.driver_counters.size() < kMaxCounters) state_.driver_counters.push_back(std::move(c));
  }
}

void GroundStationRos::touchBoard(const ros::Time& stamp) {
  const double s = stamp.toSec();
  if (!state_.board.stamp_s || s > *state_.board.stamp_s) state_.board.stamp_s = s;
}

void GroundStationRos::onBoardAttitude(const geometry_msgs::QuaternionStamped::ConstPtr& m) {
  const auto& q = m->quaternion;
  if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.board.orientation = Quat{q.w, q.x, q.y, q.z};
  touchBoard(m->header.stamp);
}

void GroundStationRos::onBoardEulerRaw(const geometry_msgs::Vector3Stamped::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto v = finiteVec(m->vector.x, m->vector.y, m->vector.z)) state_.board.raw_rpy_rad = v;
  touchBoard(m->header.stamp);
}

void GroundStationRos::onBoardAltitude(const geometry_msgs::PointStamped::ConstPtr& m) {
  if (!std::isfinite(m->point.z)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.board.baro_alt_m = m->point.z;
  touchBoard(m->header.stamp);
}

void GroundStationRos::onBoardFix(const sensor_msgs::NavSatFix::ConstPtr& m) {
  if (m->status.status < sensor_msgs::NavSatStatus::STATUS_FIX || !std::isfinite(m->latitude) ||
      !std::isfinite(m->longitude) || !std::isfinite(m->altitude))
    return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.board.lat_deg = m->latitude;
  state_.board.lon_deg = m->longitude;
  state_.board.alt_m = m->altitude;
  touchBoard(m->header.stamp);
}

void GroundStationRos::onBoardVelocity(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
  const auto& v = m->twist.twist.linear;
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto e = finiteVec(v.x, v.y, v.z)) state_.board.velocity_enu_mps = e;
  touchBoard(m->header.stamp);
}

// Every frame of the board to the page's frame console (rate-limited per code), and the
// D frame answering the page's last R1..R3 as its command_answer (never rate-limited).
void GroundStationRos::onBoardFrame(const std_msgs::String::ConstPtr& m) {
  const std::string& text = m->data;
  if (text.size() < 5 || text.size() > 300 || text[0] != '$') return;  // not a frame of the driver's
  const char code = text[3];
  const double stamp_s = ros::WallTime::now().toSec();
  bool answer = false, pass = false;
  int request = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::WallTime now = ros::WallTime::now();
    if (code == 'D' && pending_request_ != 0) {
      if (now > pending_until_) {
        pending_request_ = 0;
      } else if (answeredRequest(std::string_view(text).substr(4), pending_request_) != 0) {
        request = pending_request_;
        pending_request_ = 0;
        answer = true;
      }
    }
    FrameBucket& b = frame_buckets_[code];
    b.tokens = b.last.isZero() ? frame_rate_limit_hz_
                               : std::min(frame_rate_limit_hz_, b.tokens + (now - b.last).toSec() * frame_rate_limit_hz_);
    b.last = now;
    if (b.tokens >= 1.0) {
      b.tokens -= 1.0;
      pass = true;
    } else {
      ++frames_suppressed_;
    }
  }
  if (answer) server_->broadcast(encodeCommandAnswer("R" + std::to_string(request), text, stamp_s));
  if (pass) server_->broadcast(encodeFrame(code, text, stamp_s));
}

void GroundStationRos::onRosout(const rosgraph_msgs::Log::ConstPtr& m) {
  static const std::string kBoard = "board: ";
  const bool from_driver = m->name == driver_name_ || m->name == driver_log_name_;
  const bool board = from_driver && m->msg.compare(0, kBoard.size(), kBoard) == 0;
  if (!board && m->level < rosgraph_msgs::Log::WARN) return;
  {
    // a token bucket: a flood of log lines must not become a flood of frames
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::WallTime now = ros::WallTime::now();
    console_tokens_ = std::min(console_rate_limit_hz_,
                               console_tokens_ + (now - console_last_).toSec() * console_rate_limit_hz_);
    console_last_ = now;
    if (console_tokens_ < 1.0) {
      ++console_suppressed_;
      return;
    }
    console_tokens_ -= 1.0;
  }
  const std::string text = board ? m->msg.substr(kBoard.size()) : "[" + m->name + "] " + m->msg;
  server_->broadcast(encodeConsole(board ? "board" : "rosout", levelName(m->level), text, m->header.stamp.toSec()));
}

std::string GroundStationRos::snapshot() {
  State copy;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    copy = state_;
  }
  return encodeState(copy, declination_rad_);
}

bool GroundStationRos::post(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(work_mutex_);
    if (work_stop_ || work_.size() >= kWorkQueueMax) return false;
    work_.push_back(std::move(job));
  }
  work_cv_.notify_one();
  return true;
}

void GroundStationRos::workerLoop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(work_mutex_);
      work_cv_.wait(lock, [this] { return work_stop_ || !work_.empty(); });
      if (work_stop_) return;
      job = std::move(work_.front());
      work_.pop_front();
    }
    job();
  }
}

// A request R1..R3 (short or framed form): its kind, else 0.
static int requestKind(const std::string& frame) {
  std::string f = frame;
  if (f.size() >= 5 && f.compare(0, 3, "$CP") == 0 && f.back() == '*') f = f.substr(3, f.size() - 4);
  if (f.size() == 2 && f[0] == 'R' && f[1] >= '1' && f[1] <= '3') return f[1] - '0';
  return 0;
}

void GroundStationRos::command(const std::string& frame, Server::CommandDone done) {
  const std::string service = driver_ns_ + "/send_frame";
  const double timeout_s = service_timeout_s_;
  auto job = [this, frame, done, service, timeout_s] {
    if (!ros::service::waitForService(service, ros::Duration(timeout_s))) {
      done(false, "the driver's service " + service + " is not available");
      return;
    }
    // The board may answer before the service call returns: wait for it from now on.
    const int kind = requestKind(frame);
    if (kind != 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_request_ = kind;
      pending_until_ = ros::WallTime::now() + ros::WallDuration(2.0);
    }
    imu_stack_msgs::SendFrame srv;
    srv.request.frame = frame;
    if (!ros::service::call(service, srv)) {
      done(false, "the call to " + service + " failed");
      return;
    }
    ROS_INFO("ground station: command '%s': %s%s", frame.c_str(), srv.response.success ? "sent " : "refused: ",
             srv.response.message.c_str());
    done(srv.response.success, srv.response.message);
  };
  if (!post(job)) done(false, "busy: too many commands waiting");
}

void GroundStationRos::record(bool on, Server::RecordDone done) {
  auto job = [this, on, done] {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    if (on) {
      std::string file, error;
      if (!recorder_.start(record_dir_, record_topics_, static_cast<long long>(ros::WallTime::now().sec), &file,
                           &error)) {
        ROS_WARN("ground station: record: %s", error.c_str());
        done(recorder_.running(), false, error, recorder_.file());
        return;
      }
      setRecording(true, file);
      ROS_INFO("ground station: recording %zu topics to %s", record_topics_.size(), file.c_str());
      done(true, true, "recording to " + file, file);
    } else {
      const std::string file = recorder_.file();
      std::string message;
      const bool ok = recorder_.stop(&message);
      setRecording(false, "");
      ROS_INFO("ground station: record off: %s", message.c_str());
      done(false, ok, message, file);
    }
  };
  if (!post(job)) done(!on, false, "busy: too many requests waiting", "");
}

void GroundStationRos::setRecording(bool on, const std::string& file) {
  // the state's copy, so that snapshots never wait for the recorder (stopping takes seconds)
  std::lock_guard<std::mutex> lock(mutex_);
  state_.recording = on;
  state_.recording_file = truncateUtf8(file, kMaxTextLength);
}

void GroundStationRos::onLookUpDriverLogName(const ros::WallTimerEvent&) {
  // Same (spinner) thread as onRosout: no lock needed for driver_log_name_.
  std::string log_name;
  if (ros::param::get(driver_ns_ + "/log_node_name", log_name) && !log_name.empty()) {
    driver_log_name_ = log_name;
    driver_name_timer_.stop();
  }
}

void GroundStationRos::onCheckRecorder(const ros::WallTimerEvent&) {
  std::unique_lock<std::mutex> lock(recorder_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // the worker is starting or stopping it
  std::string why;
  if (!recorder_.running()) return;
  if (!recorder_.poll(&why)) {
    setRecording(false, "");
    ROS_ERROR("ground station: recording stopped by itself: %s", why.c_str());
    server_->broadcast(encodeRecordResult(false, false, "the recorder stopped by itself: " + why, recorder_.file()));
  } else if (!recorder_.checkLimits(&why)) {
    lock.unlock();
    stopRecordingFor(why);
  }
}

void GroundStationRos::stopRecordingFor(const std::string& why) {
  if (limit_stop_posted_.exchange(true)) return;  // already on its way
  const bool posted = post([this, why] {
    limit_stop_posted_ = false;
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    if (!recorder_.running()) return;
    const std::string file = recorder_.file();
    std::string message;
    recorder_.stop(&message);
    setRecording(false, "");
    ROS_WARN("ground station: recording stopped: %s; %s", why.c_str(), message.c_str());
    server_->broadcast(encodeRecordResult(false, false, "recording stopped: " + why + "; " + message, file));
  });
  if (!posted) limit_stop_posted_ = false;  // the queue is full: the next check tries again
}

}  // namespace ground_station
