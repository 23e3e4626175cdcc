// The altitude node's ROS wiring: parameters into the core's configuration,
// sensor topics into the core, Altitude messages and diagnostics out. The
// estimation lives in the ROS-free core (altitude_estimator.h).
#ifndef BARO_ALTITUDE_BARO_ALTITUDE_ROS_H
#define BARO_ALTITUDE_BARO_ALTITUDE_ROS_H

#include <limits>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/Temperature.h>

#include <imu_stack_msgs/Altitude.h>
#include <imu_stack_msgs/GeoidSeparation.h>
#include <imu_stack_msgs/SetReference.h>

#include "baro_altitude/altitude_estimator.h"

namespace baro_altitude {

using imu_stack_msgs::Altitude;

struct NodeParams {
  AltitudeEstimatorConfig<double> core;
  bool gps_altitude_is_ellipsoidal = true;  // ~gps_altitude_reference: ellipsoid|msl
  // MSL = ellipsoidal - this. NaN (the default): from gps/geoid_separation; a number
  // overrides the topic (a surveyed field, or a GPS driver without that topic).
  double geoid_separation_m = std::numeric_limits<double>::quiet_NaN();
  double gps_uere_m = 4.0;                  // HDOP = horizontal sigma / UERE (hdop mode)
  double gravity_mps2 = 9.80665;
  std::string frame_id;                     // empty: the triggering message's frame
};

// Reads every ~parameter (documented in README.md); false with a message on a bad value.
bool loadParams(const ros::NodeHandle& pnh, NodeParams& params, std::string& error);

class BaroAltitudeRos {
 public:
  BaroAltitudeRos(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeParams& params);

 private:
  void onPressure(const sensor_msgs::FluidPressure::ConstPtr& msg);
  void onTemperature(const sensor_msgs::Temperature::ConstPtr& msg);
  void onFix(const sensor_msgs::NavSatFix::ConstPtr& msg);
  void onImu(const sensor_msgs::Imu::ConstPtr& msg);
  void onGeoidSeparation(const imu_stack_msgs::GeoidSeparation::ConstPtr& msg);
  // ~set_reference: re-reference before take-off (known altitude, QNH or the GPS).
  bool onSetReference(imu_stack_msgs::SetReference::Request& req, imu_stack_msgs::SetReference::Response& res);
  // Restart the estimator (time jump, re-reference) and what was published from it.
  void restartEstimator();
  // The separation to subtract from gps/fix altitude; false when none is known.
  bool geoidSeparation(double& separation_m) const;
  const char* geoidSourceName() const;
  // Common handling of a core result: time jumps reset, errors counted and warned.
  bool handle(InputError e, const char* what);
  void publishIfNew(const std_msgs::Header& trigger);
  void fill(const AltitudeSolution<double>& s, const std_msgs::Header& trigger, Altitude& out) const;
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  static int64_t toMicroseconds(const ros::Time& t) { return static_cast<int64_t>(t.toNSec() / 1000); }

  NodeParams params_;
  AltitudeEstimator<double> estimator_;
  ros::Subscriber pressure_sub_, temperature_sub_, fix_sub_, imu_sub_, geoid_sub_;
  ros::Publisher altitude_pub_, baro_pub_;
  ros::ServiceServer set_reference_srv_;
  ros::Time last_gps_used_time_;        // last fix that reached the core (MSL known)
  double last_gps_variance_m2_ = -1.0;  // its vertical variance (< 0: unknown)
  unsigned references_set_ = 0, references_refused_ = 0;
  std::string last_reference_answer_;
  diagnostic_updater::Updater updater_;
  ros::Timer diagnostics_timer_;
  unsigned published_seq_ = 0, published_baro_seq_ = 0;
  Source last_source_ = Source::kNone;
  bool announced_source_ = false;
  unsigned rejected_pressure_ = 0, rejected_temperature_ = 0, rejected_gps_ = 0, rejected_imu_ = 0;
  unsigned resets_ = 0, fixes_without_fix_ = 0, fixes_without_geoid_ = 0;
  bool have_geoid_msg_ = false;
  imu_stack_msgs::GeoidSeparation geoid_msg_;  // the bridge's last
  std::string last_error_;
  ros::Time last_output_time_;
};

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_BARO_ALTITUDE_ROS_H
