// The attitude imu/data carries (README "AHRS node", "GPS-aided attitude"): the AHRS's
// own, or, while the navigation filter offers its GPS-aided attitude, the AHRS's turned
// onto it. ROS-free, host only (Eigen).
//
// The navigation filter offers its attitude at a lower rate than the AHRS publishes
// (odometry's 50 Hz against 400 Hz) and a few samples late. So the offer is kept as a
// world-frame correction C = q_aid * conj(q_ahrs), both taken at the offer's instant,
// and the output is C * q_ahrs at every AHRS sample: between offers the AHRS's own
// rotation carries the aided attitude (both integrate the same gyro), and at an offer's
// instant the output is the offered attitude itself.
//
// Switching: the output follows the AHRS alone (C = identity) until an offer arrives,
// the aided attitude while offers keep coming, and the AHRS alone again once none came
// for `timeout_s` (GPS lost, navigation stopped or not trusting its attitude). Each
// switch moves C from where it was to its new target over `blend_s` (spherical
// interpolation), so the output has no jump, in yaw or anywhere, where the two sources
// disagree. The covariance is the one of the source followed (the navigation filter's
// attitude covariance, or the AHRS's) plus r r' for the rotation r still left between the
// output and that source during a blend: the output's error is the source's plus r.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace imu_fusion {

struct AidedAttitudeParams {
  /// No offer for this long (s, by the stamps): back to the AHRS alone. Longer than the
  /// navigation's output period (1 / publish_rate_hz).
  double timeout_s = 0.5;
  /// Each switch is spread over this long (s); 0: at once.
  double blend_s = 2.0;
};

class AidedAttitude {
 public:
  using Quat = Eigen::Quaterniond;
  using Mat3 = Eigen::Matrix3d;
  using Vec3 = Eigen::Vector3d;

  enum class Source { kAhrs, kAided };
  enum class OfferResult { kAccepted, kRejectedInvalid, kRejectedOutOfOrder };

  struct Output {
    Quat orientation = Quat::Identity();  ///< sensor -> world
    Mat3 covariance = Mat3::Zero();       ///< about the world axes, rad^2
    Source source = Source::kAhrs;        ///< the source the output follows (or blends to)
    bool blending = false;                ///< a switch is still being blended
    bool switched_to_ahrs = false;        ///< this call ended the aided attitude (timeout)
    double correction_rad = 0.0;          ///< angle of C: output vs the AHRS alone
  };

  explicit AidedAttitude(const AidedAttitudeParams& params = AidedAttitudeParams());

  const AidedAttitudeParams& params() const { return params_; }
  void setParams(const AidedAttitudeParams& params) { params_ = params; }

  /// An offered attitude of the sensor (sensor -> world) at t_s, its covariance about the
  /// world axes (rad^2), and the AHRS's orientation at the same instant. Refused: a
  /// non-finite or non-unit quaternion, a covariance that is not finite, symmetric and
  /// non-negative on its diagonal; an offer older than the last one.
  OfferResult offer(double t_s, const Quat& q_aid, const Mat3& covariance_aid, const Quat& q_ahrs_at_t);

  /// The output at t_s for the AHRS's orientation and covariance of that instant.
  Output output(double t_s, const Quat& q_ahrs, const Mat3& covariance_ahrs);

  /// The source followed now (the last output's, or an offer's since).
  Source source() const { return target_; }
  /// The AHRS alone at once, no blend: after the AHRS re-aligned (its old orientation,
  /// and so every correction, means nothing on its new time line).
  void reset();

  std::uint64_t switchesToAided() const { return switches_to_aided_; }
  std::uint64_t switchesToAhrs() const { return switches_to_ahrs_; }
  /// Stamp of the last accepted offer (< 0: none since the last reset).
  double lastOfferTime() const { return have_offer_ ? last_offer_t_s_ : -1.0; }

 private:
  // Correction at t_s: from where the last switch left it towards the current target.
  Quat correctionAt(double t_s) const;
  void switchTo(Source target, double t_s);

  AidedAttitudeParams params_;
  Source target_ = Source::kAhrs;
  Quat c_target_ = Quat::Identity();  // target correction (identity for the AHRS)
  Quat c_from_ = Quat::Identity();    // correction when the last switch began
  double t_switch_s_ = 0.0;
  bool switched_ = false;             // a switch happened since the reset (else no blend)
  Mat3 covariance_aid_ = Mat3::Zero();
  bool have_offer_ = false;
  double last_offer_t_s_ = 0.0;
  std::uint64_t switches_to_aided_ = 0, switches_to_ahrs_ = 0;
};

/// When the navigation filter offers its attitude (imu/data_nav): while it is GPS-aided
/// and sure of it.
struct AttitudeOfferGate {
  /// The last accepted GPS fix at most this old (s): "with GPS". Through a short outage
  /// the filter's attitude is inertial, still far better than the AHRS's, which in a
  /// turn has lost the speed its centripetal removal needs (10 s outages of make eval:
  /// 1.1-1.8 deg against 3-4 deg); the sigma gate below still applies.
  double max_gps_age_s = 15.0;
  /// Every axis' attitude sigma at most this (rad): no unknown yaw offered.
  double max_stddev_rad = 0.1;
};

/// `last_gps_t_s` < 0: never had GPS.
bool attitudeOffered(const AttitudeOfferGate& gate, double t_s, double last_gps_t_s,
                     const Eigen::Matrix3d& attitude_covariance_world);

}  // namespace imu_fusion
