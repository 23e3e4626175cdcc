// Error-state Kalman filter (ESKF) for strapdown INS aided by position, velocity, height
// and attitude measurements. Nominal state: position and velocity in the world frame
// (ENU, m and m/s), orientation q (body FLU -> world), gyroscope and accelerometer biases
// in the body frame, the barometer offset (baro altitude - map up, m) and the GPS
// position error (m, ENU, Gauss-Markov). Error state (19): [dp dv dtheta dbg dba dbb dgps],
// dtheta a small rotation in the body frame (q_true = q * Exp(dtheta)). Math in the style of Sola, "Quaternion
// kinematics for the error-state Kalman filter" (2017), written from the equations.
#pragma once

#include "imu_fusion/navigation/nav_types.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "imu_fusion/gravity.h"

namespace imu_fusion {
namespace navigation {

/// Continuous-time noise densities of the strapdown model.
struct ProcessNoise {
  double accel_noise_density_mps2_rthz = 0.004;       ///< velocity random walk
  double gyro_noise_density_rps_rthz = 0.001;         ///< angle random walk
  double accel_bias_random_walk_mps3_rthz = 2.0e-4;   ///< accel bias instability
  double gyro_bias_random_walk_rps2_rthz = 2.0e-5;    ///< gyro bias instability
  double baro_bias_random_walk_m_rthz = 0.05;         ///< weather and heating drift
  double gps_bias_stddev_h_m = 0.7;                   ///< correlated GPS error, horizontal
  /// Correlated GPS error, vertical: a consumer receiver's vertical error is a few metres
  /// and mostly slow (atmosphere, geometry, multipath), 1.5-2x the horizontal.
  double gps_bias_stddev_v_m = 3.0;
  double gps_bias_time_constant_s = 60.0;
};

struct NominalState {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  Quat orientation = Quat::Identity();  ///< world <- body
  Vec3 gyro_bias_rps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  double baro_bias_m = 0.0;             ///< baro altitude (MSL) - map up
  Vec3 gps_bias_m = Vec3::Zero();       ///< GPS position error, ENU
};

/// Result of one Kalman update.
struct UpdateOutcome {
  bool accepted = false;
  bool numerical_failure = false;
  double mahalanobis2 = 0.0;  ///< y' S^-1 y
};

class ErrorStateFilter {
 public:
  enum Block { kPos = 0, kVel = 3, kAtt = 6, kGyroBias = 9, kAccelBias = 12, kBaroBias = 15, kGpsBias = 16 };

  void setProcessNoise(const ProcessNoise& n) { noise_ = n; }
  void setGravity(double g_mps2) { gravity_mps2_ = g_mps2; }
  double gravity() const { return gravity_mps2_; }

  /// Interval over which the covariance is propagated in one step (s); <= 0: at every
  /// predict. The nominal state is integrated at every predict regardless.
  void setCovarianceInterval(double interval_s) { cov_interval_s_ = interval_s; }
  double covarianceInterval() const { return cov_interval_s_; }

  void initialise(const NominalState& x, const ErrorCovariance& P);

  /// Strapdown step. Inputs are the body-frame specific force (lever-arm term already
  /// removed) and angular rate, both still containing the sensor biases. The error-state
  /// transition of the step is multiplied into a pending one; the covariance itself is
  /// propagated once the pending interval reaches covarianceInterval(), or earlier when
  /// anything needs it (see covariance()).
  void predict(const Vec3& specific_force_body_mps2, const Vec3& angular_rate_body_rps, double dt_s);

  /// Applies the pending transition and process noise to the covariance now.
  void syncCovariance() const;
  /// IMU steps whose transition is pending (not yet in the covariance).
  int pendingSteps() const { return pending_.steps; }

  /// Grow the covariance over a gap without IMU data (the state moves at constant
  /// velocity, attitude held).
  void bridgeGap(double dt_s);

  /// Generic update with innovation y = z - h(x), Jacobian H (w.r.t. the error state)
  /// and noise R. `gate_m2` is the chi-square threshold on y' S^-1 y (<= 0: no gate).
  template <int M>
  UpdateOutcome update(const Eigen::Matrix<double, M, 1>& y,
                       const Eigen::Matrix<double, M, kErrorStates>& H,
                       const Eigen::Matrix<double, M, M>& R, double gate_m2);

  /// Overwrite position/velocity (e.g. GPS re-acquisition), resetting their covariance
  /// and cross-correlations; the GPS error state restarts at zero.
  void reseedPositionVelocity(const Vec3& p_m, const Mat3& Pp, const Vec3* v_mps, const Mat3* Pv);
  /// Start the baro offset at `b_m` with variance `var_m2`, uncorrelated with the rest.
  void seedBaroBias(double b_m, double var_m2);
  /// Take the height level as set: the baro offset keeps its value with variance
  /// `offset_var_m2`, the vertical GPS error state its value with its stationary
  /// variance, both uncorrelated with the rest. Returns the variance the level had
  /// (the offset's), which the absolute height still carries.
  double settleBaroLevel(double offset_var_m2);

  const NominalState& state() const { return x_; }
  /// The covariance at the filter time: the pending transition is applied first, so it
  /// is always exact in timing (every update, seed and reseed goes through here too).
  /// Not thread-safe even though const (it may propagate); the filter has one user.
  const ErrorCovariance& covariance() const {
    if (pending_.steps > 0) syncCovariance();
    return P_;
  }
  /// The covariance as last propagated, without the pending IMU steps.
  const ErrorCovariance& propagatedCovariance() const { return P_; }
  Vec3 gravityVector() const { return Vec3(0.0, 0.0, -gravity_mps2_); }
  /// Bias-corrected angular rate of the last prediction, body frame.
  const Vec3& lastAngularRate() const { return last_rate_body_rps_; }
  /// World-frame acceleration (gravity removed) of the last prediction.
  const Vec3& lastAccelerationWorld() const { return last_accel_world_mps2_; }
  /// Bias-corrected specific force of the last prediction, body frame.
  const Vec3& lastSpecificForce() const { return last_force_body_mps2_; }

 private:
  /// Product Phi = F_k ... F_1 of the first-order transitions F = I + A dt of the pending
  /// IMU steps. F only changes the position, velocity, attitude and GPS-error rows, and
  /// the product keeps F's pattern: Phi = I except pos <- vel ((sum dt) I), the blocks
  /// below and the GPS error's scalar decay. Extending it costs six 3x3 products per
  /// step instead of the 19x19 F P F'.
  struct PendingTransition {
    int steps = 0;
    double dt_s = 0.0;      ///< sum of the steps' dt (pos <- vel block is dt_s I)
    Mat3 pa = Mat3::Zero(), pbg = Mat3::Zero(), pba = Mat3::Zero();  ///< pos <- att, bg, ba
    Mat3 va = Mat3::Zero(), vbg = Mat3::Zero(), vba = Mat3::Zero();  ///< vel <- att, bg, ba
    Mat3 aa = Mat3::Identity(), abg = Mat3::Zero();                  ///< att <- att, bg
    double gm_phi = 1.0;    ///< GPS error <- GPS error (scalar decay)
  };
  void addMarkovNoise(double dt_s, double gm_phi) const;
  void inject(const Eigen::Matrix<double, kErrorStates, 1>& dx);
  bool finite() const;

  NominalState x_;
  // mutable: covariance() const brings the covariance up to date on demand.
  mutable ErrorCovariance P_ = ErrorCovariance::Identity();
  mutable PendingTransition pending_;
  double cov_interval_s_ = 0.0;
  ProcessNoise noise_;
  double gravity_mps2_ = kStandardGravityMps2;
  Vec3 last_rate_body_rps_ = Vec3::Zero();
  Vec3 last_accel_world_mps2_ = Vec3::Zero();
  Vec3 last_force_body_mps2_ = Vec3::Zero();
};

/// Skew-symmetric (cross-product) matrix: skew(a) * b = a x b.
inline Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

/// Quaternion of the rotation vector `theta` (exponential map).
Quat quatExp(const Vec3& theta);
/// Rotation vector of a unit quaternion (logarithm map), shortest way.
Vec3 quatLog(const Quat& q);

/// Joseph-form covariance update, P <- (I - K H) P (I - K H)' + K R K', valid for any
/// gain K and positive semi-definite by construction (a sum of two such products). The
/// factor I - K H is applied as it acts, (I - K H) X = X - K (H X), on the left and then
/// on the right, instead of being formed as a 19 x 19 matrix: the same products, grouped
/// so that each costs 19 x 19 x M. Rounding leaves the result slightly asymmetric; the
/// mean with its transpose makes P exactly symmetric, as the reset and the next update
/// expect.
template <int M>
void josephUpdate(ErrorCovariance& P, const Eigen::Matrix<double, kErrorStates, M>& K,
                  const Eigen::Matrix<double, M, kErrorStates>& H, const Eigen::Matrix<double, M, M>& R) {
  // (lazyProduct: coefficient-wise, not Eigen's blocked path, which costs more at this size.)
  const Eigen::Matrix<double, M, kErrorStates> HP = H.lazyProduct(P);
  const ErrorCovariance A = P - K.lazyProduct(HP);                    // (I - K H) P
  const Eigen::Matrix<double, kErrorStates, M> AHt = A.lazyProduct(H.transpose());
  const ErrorCovariance B = A - AHt.lazyProduct(K.transpose());       // (I - K H) P (I - K H)'
  const ErrorCovariance P_new = B + K.lazyProduct(R).lazyProduct(K.transpose());  // + K R K'
  P = 0.5 * (P_new + P_new.transpose());
}

/// Error-state reset after an injection with attitude correction `dtheta`: P <- G P G'
/// with G = I except its attitude block, I - skew(dtheta / 2). Only the three attitude
/// rows and columns change (3 x 19 products instead of two 19 x 19 x 19); P must be
/// exactly symmetric and stays so (the attitude rows are computed once and mirrored).
void resetAttitudeError(ErrorCovariance& P, const Vec3& dtheta);

template <int M>
UpdateOutcome ErrorStateFilter::update(const Eigen::Matrix<double, M, 1>& y,
                                       const Eigen::Matrix<double, M, kErrorStates>& H,
                                       const Eigen::Matrix<double, M, M>& R, double gate_m2) {
  UpdateOutcome out;
  // 1. The covariance at the measurement's time.
  syncCovariance();
  // 2. Innovation covariance S = H P H' + R, factored (Cholesky).
  const Eigen::Matrix<double, kErrorStates, M> PHt = P_ * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) {
    out.numerical_failure = true;
    return out;
  }
  // 3. Gate: the squared Mahalanobis distance y' S^-1 y against the chi-square threshold.
  out.mahalanobis2 = y.dot(llt.solve(y));
  if (!std::isfinite(out.mahalanobis2)) {
    out.numerical_failure = true;
    return out;
  }
  if (gate_m2 > 0.0 && out.mahalanobis2 > gate_m2) return out;
  // 4. Kalman gain K = P H' S^-1.
  const Eigen::Matrix<double, kErrorStates, M> K = llt.solve(PHt.transpose()).transpose();
  // 5. Error-state estimate dx = K y.
  const Eigen::Matrix<double, kErrorStates, 1> dx = K * y;
  // 6. Covariance in the Joseph form, P = (I - K H) P (I - K H)' + K R K'.
  const NominalState x_before = x_;
  const ErrorCovariance P_before = P_;
  josephUpdate<M>(P_, K, H, R);
  // 7. Inject dx into the nominal state and reset the error state about it.
  inject(dx);
  // 8. A non-finite result (gross ill-conditioning) is refused and the filter restored.
  if (!finite()) {
    x_ = x_before;
    P_ = P_before;
    out.numerical_failure = true;
    return out;
  }
  out.accepted = true;
  return out;
}

}  // namespace navigation
}  // namespace imu_fusion
