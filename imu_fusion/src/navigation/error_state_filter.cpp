#include "imu_fusion/navigation/error_state_filter.h"

#include <cmath>

namespace imu_fusion {
namespace navigation {

Quat quatExp(const Vec3& theta) {
  const double angle = theta.norm();
  if (angle < 1e-12) {
    // Second-order series keeps the unit norm to rounding for tiny steps.
    Quat q(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
    q.normalize();
    return q;
  }
  const Vec3 axis = theta / angle;
  const double s = std::sin(0.5 * angle);
  return Quat(std::cos(0.5 * angle), axis.x() * s, axis.y() * s, axis.z() * s);
}

Vec3 quatLog(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

void ErrorStateFilter::initialise(const NominalState& x, const ErrorCovariance& P) {
  x_ = x;
  x_.orientation.normalize();
  P_ = 0.5 * (P + P.transpose());
  pending_ = PendingTransition();  // P is the covariance at the filter time
  last_rate_body_rps_.setZero();
  last_accel_world_mps2_.setZero();
  last_force_body_mps2_ = -(x_.orientation.conjugate() * gravityVector());  // at rest until the first step
}

void ErrorStateFilter::predict(const Vec3& f_meas, const Vec3& w_meas, double dt) {
  const Vec3 f = f_meas - x_.accel_bias_mps2;
  const Vec3 w = w_meas - x_.gyro_bias_rps;
  const Mat3 R = x_.orientation.toRotationMatrix();
  const Vec3 a_world = R * f + gravityVector();
  const Quat dq = quatExp(w * dt);

  // Nominal state, at every sample: position with the constant-acceleration term,
  // attitude by the exact exponential of the (assumed constant) rate over the step.
  x_.position_m += x_.velocity_mps * dt + 0.5 * a_world * dt * dt;
  x_.velocity_mps += a_world * dt;
  x_.orientation = (x_.orientation * dq).normalized();
  last_rate_body_rps_ = w;
  last_accel_world_mps2_ = a_world;
  last_force_body_mps2_ = f;
  const double gm_phi = std::exp(-dt / std::max(noise_.gps_bias_time_constant_s, 1e-3));
  x_.gps_bias_m *= gm_phi;

  // Error-state transition of this step, F = I + A dt (first order), multiplied into the
  // pending product: Phi <- F Phi. Of F only these blocks differ from I:
  //   pos <- vel: dt I;  vel <- att: -R [f]x dt;  vel <- ba: -R dt;
  //   att <- att: Exp(w dt)';  att <- bg: -dt I;  GPS error <- itself: gm_phi.
  // Why the product and not one F of the interval's mean specific force and rate: the
  // product is the per-sample propagation exactly (the covariance after N steps is the
  // same as before, up to where the process noise enters, below), while a mean would drop
  // the attitude's change within the interval against the specific force (turns,
  // vibration) at first order; and it costs six 3x3 products per sample.
  const Mat3 F_va = -R * skew(f) * dt;
  const Mat3 F_aa = dq.toRotationMatrix().transpose();
  PendingTransition& T = pending_;
  // Row order matters: position reads the old velocity rows, velocity the old attitude rows.
  T.pa += dt * T.va;
  T.pbg += dt * T.vbg;
  T.pba += dt * T.vba;
  T.va += F_va * T.aa;
  T.vbg += F_va * T.abg;
  T.vba -= R * dt;                         // ba row of Phi is I
  T.aa = (F_aa * T.aa).eval();
  T.abg = (F_aa * T.abg).eval() - dt * Mat3::Identity();  // bg row of Phi is I
  T.gm_phi *= gm_phi;
  T.dt_s += dt;
  ++T.steps;
  // Half a step of tolerance: jittered stamps still give N steps per interval, not N+1.
  if (T.dt_s + 0.5 * dt >= cov_interval_s_) syncCovariance();
}

void ErrorStateFilter::syncCovariance() const {
  PendingTransition& T = pending_;
  if (T.steps == 0) return;
  const double dt = T.dt_s;
  // P <- Phi P Phi' by blocks. C = position, velocity, attitude (the rows Phi mixes),
  // U = the rest (Phi there is I, the GPS error scaled by gm_phi). Then
  //   M = Phi P: only the C rows change (and the GPS rows scale);
  //   P'[C,U] = M[C,U] D_U, P'[U,U] = D_U P[U,U] D_U: the GPS columns of M scaled;
  //   P'[U,C] = P'[C,U]';  P'[C,C] = M[C,:] Phi_C' (9x9), from M's C rows alone.
  // About 2/3 of the two full passes F (F P)' would cost.
  constexpr int kC = 9;  // kPos, kVel, kAtt are the first nine states
  static_assert(kPos == 0 && kVel == 3 && kAtt == 6, "C block must be the leading nine states");
  // Left multiplication by Phi's C rows, in place on the C rows of any matrix whose rows
  // are indexed by the error state (reads rows bg and ba, not changed by Phi).
  auto leftMultiplyPhiC = [&](auto& X) {
    // Row order matters: each block row uses rows that are not yet overwritten.
    X.template middleRows<3>(kPos) += dt * X.template middleRows<3>(kVel) + T.pa * X.template middleRows<3>(kAtt) +
                                      T.pbg * X.template middleRows<3>(kGyroBias) +
                                      T.pba * X.template middleRows<3>(kAccelBias);
    X.template middleRows<3>(kVel) += T.va * X.template middleRows<3>(kAtt) +
                                      T.vbg * X.template middleRows<3>(kGyroBias) +
                                      T.vba * X.template middleRows<3>(kAccelBias);
    X.template middleRows<3>(kAtt) = T.aa * X.template middleRows<3>(kAtt) + T.abg * X.template middleRows<3>(kGyroBias);
  };
  // One step pending (IMU at or below covariance_rate_hz, or a sync right after one
  // step): Phi = F, whose pos <- att, bg, ba and vel <- bg blocks are zero and att <- bg
  // is -dt I.
  auto leftMultiplyF = [&](auto& X) {
    X.template middleRows<3>(kPos) += dt * X.template middleRows<3>(kVel);
    X.template middleRows<3>(kVel) += T.va * X.template middleRows<3>(kAtt) + T.vba * X.template middleRows<3>(kAccelBias);
    X.template middleRows<3>(kAtt) = T.aa * X.template middleRows<3>(kAtt) - dt * X.template middleRows<3>(kGyroBias);
  };
  const bool single = T.steps == 1;
  if (single) leftMultiplyF(P_); else leftMultiplyPhiC(P_);  // C rows of M
  P_.middleRows<3>(kGpsBias) *= T.gm_phi;            // GPS rows of M
  P_.middleCols<3>(kGpsBias) *= T.gm_phi;            // M[:,U] D_U (C rows and U rows)
  P_.bottomLeftCorner<kErrorStates - kC, kC>() = P_.topRightCorner<kC, kErrorStates - kC>().transpose();
  // P'[C,C]' = Phi_C M[C,:]': the same row operations on M[C,:]' (19 x 9), C rows kept.
  Eigen::Matrix<double, kErrorStates, kC> N = P_.topRows<kC>().transpose();
  if (single) leftMultiplyF(N); else leftMultiplyPhiC(N);
  const Eigen::Matrix<double, kC, kC> Pcc = N.topRows<kC>();
  P_.topLeftCorner<kC, kC>() = 0.5 * (Pcc + Pcc.transpose());
  // Process noise of the interval, Q = Qc * (sum dt), added once at its end. Exactly,
  // each step's noise would also pass through the later steps' F; that part is third
  // order in the interval (gyro noise into velocity: g^2 qg T^3 / 3 = 3e-11 m^2/s^2 per
  // 10 ms against accelerometer noise qa T = 1.6e-7), far below anything measurable.
  addMarkovNoise(dt, T.gm_phi);
  const double qa = noise_.accel_noise_density_mps2_rthz * noise_.accel_noise_density_mps2_rthz * dt;
  const double qg = noise_.gyro_noise_density_rps_rthz * noise_.gyro_noise_density_rps_rthz * dt;
  const double qbg = noise_.gyro_bias_random_walk_rps2_rthz * noise_.gyro_bias_random_walk_rps2_rthz * dt;
  const double qba = noise_.accel_bias_random_walk_mps3_rthz * noise_.accel_bias_random_walk_mps3_rthz * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kVel + i, kVel + i) += qa;  // R qa I R' = qa I (isotropic)
    P_(kAtt + i, kAtt + i) += qg;
    P_(kGyroBias + i, kGyroBias + i) += qbg;
    P_(kAccelBias + i, kAccelBias + i) += qba;
  }
  // Symmetric by construction: C x C symmetrised above, the rest copied or scaled alike.
  T = PendingTransition();
}

void ErrorStateFilter::bridgeGap(double dt) {
  syncCovariance();
  x_.position_m += x_.velocity_mps * dt;
  ErrorCovariance F = ErrorCovariance::Identity();
  F.block<3, 3>(kPos, kVel) = Mat3::Identity() * dt;
  F.block<3, 3>(kAtt, kGyroBias) = -Mat3::Identity() * dt;
  const double gm_phi = std::exp(-dt / std::max(noise_.gps_bias_time_constant_s, 1e-3));
  F.block<3, 3>(kGpsBias, kGpsBias) = Mat3::Identity() * gm_phi;
  x_.gps_bias_m *= gm_phi;
  P_ = F * P_ * F.transpose();
  addMarkovNoise(dt, gm_phi);
  // Without IMU data the motion over the gap is unknown: allow 2 m/s^2 and 0.3 rad/s
  // of unmodelled acceleration and rotation (an RC aircraft manoeuvring), additively.
  const double a_sd = 2.0 * dt, w_sd = 0.3 * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kPos + i, kPos + i) += 0.25 * a_sd * a_sd * dt * dt;
    P_(kVel + i, kVel + i) += a_sd * a_sd;
    P_(kAtt + i, kAtt + i) += w_sd * w_sd;
  }
  P_ = (0.5 * (P_ + P_.transpose())).eval();  // eval: no aliasing with the transpose
}

void ErrorStateFilter::addMarkovNoise(double dt, double gm_phi) const {
  const double qbb = noise_.baro_bias_random_walk_m_rthz * noise_.baro_bias_random_walk_m_rthz * dt;
  P_(kBaroBias, kBaroBias) += qbb;
  // Discrete Gauss-Markov: keeps the stationary variance sigma^2.
  const double k = 1.0 - gm_phi * gm_phi;
  const double sh = noise_.gps_bias_stddev_h_m, sv = noise_.gps_bias_stddev_v_m;
  P_(kGpsBias + 0, kGpsBias + 0) += sh * sh * k;
  P_(kGpsBias + 1, kGpsBias + 1) += sh * sh * k;
  P_(kGpsBias + 2, kGpsBias + 2) += sv * sv * k;
}

void ErrorStateFilter::seedBaroBias(double b, double var) {
  syncCovariance();
  x_.baro_bias_m = b;
  P_.row(kBaroBias).setZero();
  P_.col(kBaroBias).setZero();
  P_(kBaroBias, kBaroBias) = var;
}

double ErrorStateFilter::settleBaroLevel(double offset_var_m2) {
  syncCovariance();
  constexpr int kG = kGpsBias + 2;
  const double level_var = P_(kBaroBias, kBaroBias);
  // A principal submatrix and a positive diagonal: still positive semi-definite.
  for (int i : {static_cast<int>(kBaroBias), kG}) {
    P_.row(i).setZero();
    P_.col(i).setZero();
  }
  P_(kBaroBias, kBaroBias) = offset_var_m2;
  P_(kG, kG) = noise_.gps_bias_stddev_v_m * noise_.gps_bias_stddev_v_m;
  return level_var;
}

void ErrorStateFilter::reseedPositionVelocity(const Vec3& p, const Mat3& Pp, const Vec3* v, const Mat3* Pv) {
  syncCovariance();
  x_.position_m = p;
  P_.block<3, kErrorStates>(kPos, 0).setZero();
  P_.block<kErrorStates, 3>(0, kPos).setZero();
  P_.block<3, 3>(kPos, kPos) = Pp;
  x_.gps_bias_m.setZero();
  P_.block<3, kErrorStates>(kGpsBias, 0).setZero();
  P_.block<kErrorStates, 3>(0, kGpsBias).setZero();
  P_(kGpsBias + 0, kGpsBias + 0) = noise_.gps_bias_stddev_h_m * noise_.gps_bias_stddev_h_m;
  P_(kGpsBias + 1, kGpsBias + 1) = noise_.gps_bias_stddev_h_m * noise_.gps_bias_stddev_h_m;
  P_(kGpsBias + 2, kGpsBias + 2) = noise_.gps_bias_stddev_v_m * noise_.gps_bias_stddev_v_m;
  if (v && Pv) {
    x_.velocity_mps = *v;
    P_.block<3, kErrorStates>(kVel, 0).setZero();
    P_.block<kErrorStates, 3>(0, kVel).setZero();
    P_.block<3, 3>(kVel, kVel) = *Pv;
  }
}

void ErrorStateFilter::inject(const Eigen::Matrix<double, kErrorStates, 1>& dx) {
  x_.position_m += dx.segment<3>(kPos);
  x_.velocity_mps += dx.segment<3>(kVel);
  const Vec3 dtheta = dx.segment<3>(kAtt);
  x_.orientation = (x_.orientation * quatExp(dtheta)).normalized();
  x_.gyro_bias_rps += dx.segment<3>(kGyroBias);
  x_.accel_bias_mps2 += dx.segment<3>(kAccelBias);
  x_.baro_bias_m += dx(kBaroBias);
  x_.gps_bias_m += dx.segment<3>(kGpsBias);
  // Reset of the error state: the attitude error is now expressed about the corrected
  // nominal attitude (P exactly symmetric here: josephUpdate symmetrises it).
  resetAttitudeError(P_, dtheta);
}

void resetAttitudeError(ErrorCovariance& P, const Vec3& dtheta) {
  constexpr int kAtt = ErrorStateFilter::kAtt;
  const Mat3 G = Mat3::Identity() - skew(0.5 * dtheta);
  // G P G' changes only the attitude rows (G P[att, :]) and columns (their transpose);
  // the attitude block gets G on both sides, symmetrised (3 x 3).
  // lazyProduct: coefficient-wise, not Eigen's blocked GEMM path (packing costs more
  // than the 171 products themselves).
  const Eigen::Matrix<double, 3, kErrorStates> rows = G.lazyProduct(P.middleRows<3>(kAtt));
  const Mat3 Paa = rows.middleCols<3>(kAtt) * G.transpose();
  P.middleRows<3>(kAtt) = rows;
  P.middleCols<3>(kAtt) = rows.transpose();
  P.block<3, 3>(kAtt, kAtt) = 0.5 * (Paa + Paa.transpose());
}

bool ErrorStateFilter::finite() const {
  return x_.position_m.allFinite() && x_.velocity_mps.allFinite() &&
         x_.orientation.coeffs().allFinite() && x_.gyro_bias_rps.allFinite() &&
         x_.accel_bias_mps2.allFinite() && std::isfinite(x_.baro_bias_m) && x_.gps_bias_m.allFinite() &&
         // A NaN or infinity anywhere makes the sum non-finite: one vectorised pass instead
         // of a test and branch per entry (a quarter of an update's time). Finite entries
         // can only overflow it beyond 1e306, where the covariance is broken anyway.
         std::isfinite(P_.sum());
}

}  // namespace navigation
}  // namespace imu_fusion
