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
  double gravity_mps2_ = 9.80665;
  Vec3 last_rate_body_rps_ = Vec3::Zero();
  Vec3 last_accel_world_mps2_ = Vec3::Zero();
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

/// Joseph-form covariance update for any gain K, (I - K H) P (I - K H)' + K R K', as
///   P - K (H P) - (K (H P))' + K S K',   S = H P H' + R,
/// from PHt = P H' (19 x M) and S alone: 2 M products per entry of one triangle,
/// O(19^2 M), instead of the two dense 19 x 19 x 19 products of the factored form (the
/// same matrix algebraically, for any K, hence just as insensitive to errors in K: they
/// enter at second order). P must be symmetric (then H P = PHt'); only its upper triangle
/// is read, the result is written there and mirrored, so P comes out exactly symmetric.
template <int M>
void josephUpdate(ErrorCovariance& P, const Eigen::Matrix<double, kErrorStates, M>& K,
                  const Eigen::Matrix<double, kErrorStates, M>& PHt, const Eigen::Matrix<double, M, M>& S) {
  // With D = P H' - K S (S symmetric):  - K (H P) - (P H') K' + K S K' = - K D' - (P H') K'.
  // For the optimal gain D is zero to rounding: K D' is all the Joseph form adds to the
  // short form P - K H P, and what keeps the result right when K is not quite optimal.
  const Eigen::Matrix<double, kErrorStates, M> D = PHt - K.lazyProduct(S);
  for (int j = 0; j < kErrorStates; ++j) {
    for (int i = 0; i <= j; ++i) {
      double s = 0.0;
      for (int k = 0; k < M; ++k) s += K(i, k) * D(j, k) + PHt(i, k) * K(j, k);
      P(i, j) -= s;
    }
  }
  for (int j = 0; j < kErrorStates; ++j)
    for (int i = j + 1; i < kErrorStates; ++i) P(i, j) = P(j, i);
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
  syncCovariance();  // the update acts on the covariance at the measurement's time
  // The states the measurement sees (H's nonzero columns: baro 2, magnetometer 3, GPS
  // position 6-12 of 19): P H' and H P H' from those columns of P only.
  int seen[kErrorStates];
  int n_seen = 0;
  for (int j = 0; j < kErrorStates; ++j) {
    if ((H.col(j).array() != 0.0).any()) seen[n_seen++] = j;
  }
  Eigen::Matrix<double, kErrorStates, M> PHt = Eigen::Matrix<double, kErrorStates, M>::Zero();
  for (int c = 0; c < n_seen; ++c) PHt.noalias() += P_.col(seen[c]) * H.col(seen[c]).transpose();
  Eigen::Matrix<double, M, M> S = R;
  for (int c = 0; c < n_seen; ++c) S.noalias() += H.col(seen[c]) * PHt.row(seen[c]);
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) {
    out.numerical_failure = true;
    return out;
  }
  const Eigen::Matrix<double, M, 1> Sinv_y = llt.solve(y);
  out.mahalanobis2 = y.dot(Sinv_y);
  if (!std::isfinite(out.mahalanobis2)) {
    out.numerical_failure = true;
    return out;
  }
  if (gate_m2 > 0.0 && out.mahalanobis2 > gate_m2) return out;

  // K = P H' S^-1 through S^-1 (M x M): a 19 x M x M product instead of the blocked
  // triangular solves of a 19-column right-hand side.
  const Eigen::Matrix<double, M, M> Sinv = llt.solve(Eigen::Matrix<double, M, M>::Identity());
  const Eigen::Matrix<double, kErrorStates, M> K = PHt.lazyProduct(Sinv);
  const Eigen::Matrix<double, kErrorStates, 1> dx = K * y;
  const NominalState x_before = x_;
  const ErrorCovariance P_before = P_;
  // Joseph form (exactly symmetric, and right to second order in K's rounding), then the
  // reset of the error state about the corrected attitude.
  josephUpdate<M>(P_, K, PHt, S);
  inject(dx);
  // The factored Joseph form was a sum of two PSD products; its expanded form is not, so
  // a negative variance (only under gross ill-conditioning) is refused like a NaN.
  if (!finite() || (P_.diagonal().array() < 0.0).any()) {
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
