// imu/data's attitude (README "AHRS node", "GPS-aided attitude"): the AidedAttitude
// selection and blend on its own, then the cores of both nodes (the default AHRS filter
// with config/fusion.yaml's aircraft settings, the navigation filter with the node's
// defaults) wired as the nodes wire them, on simulated fixed-wing flights with
// coordinated turns: with GPS, through a 10 s outage, and without GPS.
#include "imu_fusion/aided_attitude.h"
#include "imu_fusion/navigation/navigator.h"
#include "imu_fusion/orientation/orientation_filter.h"
#include "test_navigation_flight_sim.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

namespace nav = imu_fusion::navigation;
using imu_fusion::AidedAttitude;
using imu_fusion::AidedAttitudeParams;
using imu_fusion::AttitudeOfferGate;
using nav::Mat3;
using nav::Quat;
using nav::Vec3;
using nav_sim::Event;
using nav_sim::EventType;

namespace {

constexpr double kDeg = M_PI / 180.0;

double angleBetween(const Quat& a, const Quat& b) { return 2.0 * std::asin(std::min(1.0, (a.conjugate() * b).vec().norm())); }

Quat aboutAxis(double angle_rad, const Vec3& axis) { return Quat(Eigen::AngleAxisd(angle_rad, axis.normalized())); }

Mat3 diag(double a, double b, double c) { return Vec3(a, b, c).asDiagonal(); }

// ---------------------------------------------------------------------------------------
// The selection and blend alone.

TEST(AidedAttitude, FollowsTheAhrsUntilAnOfferThenTheOfferedAttitude) {
  AidedAttitudeParams p;
  p.blend_s = 0.0;
  AidedAttitude a(p);
  const Quat q_ahrs = aboutAxis(0.3, Vec3(1, 2, 3));
  const Mat3 P_ahrs = diag(1e-4, 1e-4, 1e-3);
  AidedAttitude::Output o = a.output(0.0, q_ahrs, P_ahrs);
  EXPECT_EQ(o.source, AidedAttitude::Source::kAhrs);
  EXPECT_LT(angleBetween(o.orientation, q_ahrs), 1e-12);
  EXPECT_TRUE(o.covariance.isApprox(P_ahrs));

  // Offered: 5 deg off the AHRS about a tilted axis, with its own covariance.
  const Quat q_aid = aboutAxis(5 * kDeg, Vec3(0.3, -1, 0.2)) * q_ahrs;
  const Mat3 P_aid = diag(2e-5, 3e-5, 9e-5);
  ASSERT_EQ(a.offer(0.01, q_aid, P_aid, q_ahrs), AidedAttitude::OfferResult::kAccepted);
  o = a.output(0.01, q_ahrs, P_ahrs);
  EXPECT_EQ(o.source, AidedAttitude::Source::kAided);
  EXPECT_LT(angleBetween(o.orientation, q_aid), 1e-9);
  EXPECT_TRUE(o.covariance.isApprox(P_aid, 1e-12));
  EXPECT_NEAR(o.correction_rad, 5 * kDeg, 1e-9);

  // Between offers the AHRS's rotation carries the correction: the sensor turns by 10 deg
  // about its own axis, the output turns by the same body rotation.
  const Quat turn = aboutAxis(10 * kDeg, Vec3(0.1, 0.2, 1));
  o = a.output(0.02, q_ahrs * turn, P_ahrs);
  EXPECT_LT(angleBetween(o.orientation, q_aid * turn), 1e-9);
  EXPECT_EQ(a.switchesToAided(), 1u);
}

TEST(AidedAttitude, TimeoutFallsBackToTheAhrsAndSaysSo) {
  AidedAttitudeParams p;
  p.timeout_s = 0.5;
  p.blend_s = 0.0;
  AidedAttitude a(p);
  const Quat q = Quat::Identity();
  const Mat3 P_ahrs = diag(1e-4, 1e-4, 1e-3), P_aid = diag(1e-5, 1e-5, 4e-5);
  a.offer(1.0, aboutAxis(0.1, Vec3::UnitX()), P_aid, q);
  EXPECT_EQ(a.output(1.5, q, P_ahrs).source, AidedAttitude::Source::kAided);  // 0.5 s: still
  const AidedAttitude::Output o = a.output(1.5025, q, P_ahrs);
  EXPECT_TRUE(o.switched_to_ahrs);
  EXPECT_EQ(o.source, AidedAttitude::Source::kAhrs);
  EXPECT_LT(angleBetween(o.orientation, q), 1e-12);
  EXPECT_TRUE(o.covariance.isApprox(P_ahrs));
  EXPECT_FALSE(a.output(1.505, q, P_ahrs).switched_to_ahrs);  // said once
  EXPECT_EQ(a.switchesToAhrs(), 1u);
  // A new offer switches back.
  a.offer(2.0, aboutAxis(0.1, Vec3::UnitX()), P_aid, q);
  EXPECT_EQ(a.output(2.0, q, P_ahrs).source, AidedAttitude::Source::kAided);
  EXPECT_EQ(a.switchesToAided(), 2u);
}

TEST(AidedAttitude, SwitchesAreBlendedWithoutAJumpAndTheCovarianceCoversWhatIsLeft) {
  AidedAttitudeParams p;
  p.timeout_s = 0.5;
  p.blend_s = 2.0;
  AidedAttitude a(p);
  const Quat q_ahrs = aboutAxis(0.2, Vec3(0, 1, 1));
  const Mat3 P_ahrs = diag(1e-4, 1e-4, 1e-3), P_aid = diag(1e-5, 1e-5, 4e-5);
  // The sources disagree by 8 deg of yaw.
  const Quat q_aid = aboutAxis(8 * kDeg, Vec3::UnitZ()) * q_ahrs;
  const double dt = 0.0025;
  Quat prev = a.output(0.0, q_ahrs, P_ahrs).orientation;
  double max_step = 0.0;
  for (int k = 1; k <= 2000; ++k) {  // 5 s: offers for 3 s, then none
    const double t = k * dt;
    if (t <= 3.0 && k % 8 == 0) a.offer(t, q_aid, P_aid, q_ahrs);
    const AidedAttitude::Output o = a.output(t, q_ahrs, P_ahrs);
    max_step = std::max(max_step, angleBetween(prev, o.orientation));
    prev = o.orientation;
    // The output's departure from the followed source is inside the covariance.
    const Quat& followed = o.source == AidedAttitude::Source::kAided ? q_aid : q_ahrs;
    const double left = angleBetween(o.orientation, followed);
    const Mat3 P_source = o.source == AidedAttitude::Source::kAided ? P_aid : P_ahrs;
    EXPECT_NEAR(o.covariance.trace() - P_source.trace(), left * left, 1e-9) << "t " << t;
    if (t > 0.02 + 2.0 && t < 3.0) {  // blended in
      EXPECT_FALSE(o.blending);
      EXPECT_LT(left, 1e-9);
      EXPECT_TRUE(o.covariance.isApprox(P_aid, 1e-9));
    }
    if (t > 3.5 + 2.0) {  // timed out at 3.5 s, blended out
      EXPECT_EQ(o.source, AidedAttitude::Source::kAhrs);
      EXPECT_LT(left, 1e-9);
      EXPECT_TRUE(o.covariance.isApprox(P_ahrs, 1e-9));
    }
  }
  // 8 deg over 2 s at 400 Hz: 0.01 deg per sample; a switch at once would jump 8 deg.
  EXPECT_LT(max_step, 8 * kDeg * dt / 2.0 * 1.01);
  EXPECT_EQ(a.switchesToAided(), 1u);
  EXPECT_EQ(a.switchesToAhrs(), 1u);
}

TEST(AidedAttitude, InvalidOrOutOfOrderOffersAreRefusedAndChangeNothing) {
  AidedAttitude a;
  const Quat q = Quat::Identity();
  const Mat3 P = diag(1e-5, 1e-5, 1e-5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(a.offer(1.0, Quat(nan, 0, 0, 0), P, q), AidedAttitude::OfferResult::kRejectedInvalid);
  EXPECT_EQ(a.offer(1.0, Quat(2, 0, 0, 0), P, q), AidedAttitude::OfferResult::kRejectedInvalid);
  EXPECT_EQ(a.offer(1.0, q, diag(-1e-5, 1e-5, 1e-5), q), AidedAttitude::OfferResult::kRejectedInvalid);
  Mat3 asym = P;
  asym(0, 1) = 1e-6;
  EXPECT_EQ(a.offer(1.0, q, asym, q), AidedAttitude::OfferResult::kRejectedInvalid);
  EXPECT_EQ(a.offer(1.0, q, diag(nan, 1e-5, 1e-5), q), AidedAttitude::OfferResult::kRejectedInvalid);
  EXPECT_EQ(a.offer(1.0, q, P, Quat(0, 0, 0, 0)), AidedAttitude::OfferResult::kRejectedInvalid);
  EXPECT_EQ(a.offer(nan, q, P, q), AidedAttitude::OfferResult::kRejectedInvalid);
  EXPECT_EQ(a.source(), AidedAttitude::Source::kAhrs);
  EXPECT_EQ(a.switchesToAided(), 0u);
  EXPECT_EQ(a.offer(2.0, q, P, q), AidedAttitude::OfferResult::kAccepted);
  EXPECT_EQ(a.offer(1.9, aboutAxis(1.0, Vec3::UnitX()), P, q), AidedAttitude::OfferResult::kRejectedOutOfOrder);
  const AidedAttitude::Output o = a.output(2.0, q, P);
  EXPECT_TRUE(o.orientation.coeffs().allFinite());
  EXPECT_TRUE(o.covariance.allFinite());
  // A reset (the AHRS re-aligned) forgets the offers at once.
  a.reset();
  EXPECT_EQ(a.source(), AidedAttitude::Source::kAhrs);
  EXPECT_LT(a.lastOfferTime(), 0.0);
  EXPECT_EQ(a.offer(1.0, q, P, q), AidedAttitude::OfferResult::kAccepted);  // new time line
}

TEST(AidedAttitude, OfferGateWantsRecentGpsAndAKnownAttitude) {
  EXPECT_EQ(AttitudeOfferGate().max_gps_age_s, 15.0);  // the default: through a short outage
  AttitudeOfferGate g;
  g.max_gps_age_s = 2.5;  // the figures below; 0.1 rad
  const Mat3 good = diag(1e-4, 1e-4, 4e-4);
  EXPECT_TRUE(imu_fusion::attitudeOffered(g, 10.0, 9.0, good));
  EXPECT_TRUE(imu_fusion::attitudeOffered(g, 10.0, 7.5, good));
  EXPECT_FALSE(imu_fusion::attitudeOffered(g, 10.0, 7.4, good));   // GPS lost
  EXPECT_FALSE(imu_fusion::attitudeOffered(g, 10.0, -1.0, good));  // never had one
  EXPECT_FALSE(imu_fusion::attitudeOffered(g, 10.0, 9.0, diag(1e-4, 1e-4, M_PI * M_PI)));  // yaw unknown
  Mat3 tilted = good;  // large variance about a diagonal axis only
  tilted(0, 1) = tilted(1, 0) = 9e-3;
  tilted(0, 0) = tilted(1, 1) = 9e-3;  // 0.095 rad on x and y, 0.134 about (1, 1, 0)
  EXPECT_FALSE(imu_fusion::attitudeOffered(g, 10.0, 9.0, tilted));
  EXPECT_FALSE(imu_fusion::attitudeOffered(g, 10.0, 9.0, diag(std::nan(""), 1e-4, 1e-4)));
}

// ---------------------------------------------------------------------------------------
// Both nodes' cores on simulated flights.

// The AHRS node's core: the default filter with config/fusion.yaml's aircraft settings,
// the forward speed from gps/vel as AhrsRos::velCallback gives it, the declination applied
// to the output, and its covariance as AhrsRos::publish writes it.
class AhrsCore {
 public:
  explicit AhrsCore(double declination_rad) : declination_rad_(declination_rad) {
    filter_ = imu_fusion::orientation::makeOrientationFilter(imu_fusion::orientation::defaultOrientationFilterName());
    filter_->setParam("turn_rate_threshold_rad_s", 0.1);  // config/fusion.yaml
  }
  void imu(const nav::ImuSample& s, double dt) {
    const double g[3] = {s.gyro_rps.x(), s.gyro_rps.y(), s.gyro_rps.z()};
    const double a[3] = {s.accel_mps2.x(), s.accel_mps2.y(), s.accel_mps2.z()};
    filter_->update(g, a, started_ ? dt : 0.01);
    started_ = true;
  }
  void mag(const nav::MagSample& m) {
    const double b[3] = {m.field_t.x(), m.field_t.y(), m.field_t.z()};
    if (started_) filter_->updateMag(b);
  }
  void velocity(const nav::GpsVelocity& v) {
    if (!started_) return;
    const auto x = filter_->quaternion().rotate(imu_fusion::orientation::Vec3<double>(1, 0, 0));
    filter_->setForwardSpeed(v.velocity_enu_mps.x() * x.x + v.velocity_enu_mps.y() * x.y + v.velocity_enu_mps.z() * x.z);
  }
  /// Sensor -> true ENU.
  Quat orientation() const {
    const auto q = filter_->quaternion();
    return aboutAxis(-declination_rad_, Vec3::UnitZ()) * Quat(q.w, q.x, q.y, q.z);
  }
  Mat3 covariance() const {
    const double t = filter_->tiltStd(), h = filter_->headingStd();
    return diag(t * t, t * t, h * h);
  }

 private:
  std::unique_ptr<imu_fusion::orientation::OrientationFilter> filter_;
  double declination_rad_;
  bool started_ = false;
};

struct FlightResult {
  double rms_out_deg = 0, rms_ahrs_deg = 0, rms_nav_deg = 0;  // scored from score_after_s
  double turn_rms_out_deg = 0, turn_rms_ahrs_deg = 0;         // samples banked > 15 deg
  double max_switch_step_deg = 0;  // largest output step beyond the truth's rotation at a switch
  std::vector<double> switch_times_s;
  std::uint64_t to_aided = 0, to_ahrs = 0;
  // Per IMU sample after the navigation filter runs.
  struct Sample {
    double t_s;
    AidedAttitude::Source source;
    bool blending;
    bool covariance_is_ahrs, covariance_is_nav, orientation_is_ahrs;
    double err_out_deg, err_ahrs_deg;
  };
  std::vector<Sample> samples;
};

struct FlightOptions {
  double score_after_s = 10.0;
  double outage_start_s = -1, outage_end_s = -1;  // GPS fixes and velocities dropped within
  bool no_gps = false;
  AidedAttitudeParams blend;
  // The navigation node offers at its publish_rate_hz (50), the offer reaching the AHRS
  // this many IMU samples after its instant (another process, or later in one queue).
  int offer_every_samples = 8, offer_latency_samples = 4;
};

// The navigation filter as the node runs it: defaults, the site's declination (a user
// sets it), datum from the first fix. It does not know the simulator's GPS antenna
// lever arm, its GPS latency or its noise figures beyond the defaults.
nav::NavigatorConfig nodeDefaults(double declination_rad) {
  nav::NavigatorConfig c;
  c.declination_rad = declination_rad;
  return c;
}

FlightResult fly(const nav_sim::FlightSim& sim, const FlightOptions& opt) {
  const double declination = 0.1;  // the simulator's field
  // Told the simulator's vertical GPS model, as test_navigation_sim is: the shipped 3 m
  // correlated vertical error gates some of this simulator's mostly white fixes, and the
  // offer's switch counts here isolate the selection, not the gate.
  nav::NavigatorConfig config = nodeDefaults(declination);
  config.process_noise.gps_bias_stddev_v_m = sim.config().gps_gm_v_m;
  nav::Navigator navr(config);
  AhrsCore ahrs(declination);
  AidedAttitude aided(opt.blend);
  const AttitudeOfferGate gate;
  struct Pending {
    double t_s;
    Quat q;
    Mat3 P;
  };
  std::deque<Pending> offers;                    // published, not yet received
  std::deque<std::pair<double, Quat>> history;  // the AHRS's orientation per sample
  FlightResult r;
  double sq_out = 0, sq_ahrs = 0, sq_nav = 0, sq_turn_out = 0, sq_turn_ahrs = 0;
  int n = 0, n_turn = 0, imu_count = 0;
  double last_t = -1;
  Mat3 last_offer_P = Mat3::Zero();
  bool have_offer_P = false;
  Quat prev_out = Quat::Identity(), prev_truth = Quat::Identity();
  AidedAttitude::Source prev_source = AidedAttitude::Source::kAhrs;
  Quat c_offered = Quat::Identity(), prev_followed = Quat::Identity();  // the last accepted offer's correction
  bool have_prev = false;
  for (const Event& e : sim.events()) {
    const bool gps = e.type == EventType::kGpsFix || e.type == EventType::kGpsVel;
    if (gps && (opt.no_gps || (e.t_s >= opt.outage_start_s && e.t_s < opt.outage_end_s))) continue;
    switch (e.type) {
      case EventType::kImu: break;
      case EventType::kMag: ahrs.mag(e.mag); navr.addMag(e.mag); continue;
      case EventType::kBaro: navr.addBaro(e.baro); continue;
      case EventType::kGpsFix: navr.addGpsFix(e.fix); continue;
      case EventType::kGpsVel: ahrs.velocity(e.vel); navr.addGpsVelocity(e.vel); continue;
    }
    // One IMU sample: the AHRS, then the navigation filter (each on its own subscription).
    ahrs.imu(e.imu, last_t < 0 ? 0.0025 : e.t_s - last_t);
    last_t = e.t_s;
    history.emplace_back(e.t_s, ahrs.orientation());
    if (history.size() > 256) history.pop_front();
    navr.addImu(e.imu);
    ++imu_count;
    // The navigation node's offer: its imu-frame attitude while GPS-aided.
    nav::NavOutput o;
    if (navr.running()) {
      o = navr.output(/*sync_covariance=*/false);
      if (imu_count % opt.offer_every_samples == 0) {
        o = navr.output();
        const Mat3 P = o.attitudeCovarianceWorld();
        if (imu_fusion::attitudeOffered(gate, e.t_s, navr.lastGpsTime(), P))
          offers.push_back({e.t_s, o.state.orientation * navr.config().body_from_imu, P});
      }
    }
    // Offers that reached the AHRS by now, each against the AHRS's orientation of its stamp.
    const double latency = opt.offer_latency_samples / sim.config().imu_rate_hz;
    while (!offers.empty() && offers.front().t_s + latency <= e.t_s + 1e-9) {
      const Pending& p = offers.front();
      for (const auto& h : history) {
        if (std::fabs(h.first - p.t_s) > 1e-9) continue;
        if (aided.offer(p.t_s, p.q, p.P, h.second) == AidedAttitude::OfferResult::kAccepted) {
          last_offer_P = p.P;
          have_offer_P = true;
          c_offered = p.q * h.second.conjugate();
        }
      }
      offers.pop_front();
    }
    const AidedAttitude::Output out = aided.output(e.t_s, ahrs.orientation(), ahrs.covariance());

    const Quat& truth = sim.truth()[e.truth_index].q;
    const AidedAttitude::Source prev_followed_source = prev_source;
    if (out.source != prev_source) {
      r.switch_times_s.push_back(e.t_s);
      prev_source = out.source;
    }
    // Around a switch (from it to just after its blend): the output's step beyond both the
    // truth's own rotation and the followed source's own step (the navigation filter's
    // corrections at its GPS updates are its own, not the switch's).
    const Quat followed = (out.source == AidedAttitude::Source::kAided ? c_offered : Quat::Identity()) * ahrs.orientation();
    const bool near_switch = !r.switch_times_s.empty() && e.t_s < r.switch_times_s.back() + opt.blend.blend_s + 0.5;
    if (have_prev && near_switch) {
      double own = angleBetween(prev_truth, truth);
      if (out.source == prev_followed_source) own = std::max(own, angleBetween(prev_followed, followed));
      const double step = angleBetween(prev_out, out.orientation) - own;
      r.max_switch_step_deg = std::max(r.max_switch_step_deg, step / kDeg);
    }
    prev_followed = followed;
    prev_out = out.orientation;
    prev_truth = truth;
    have_prev = true;
    const double err_out = angleBetween(out.orientation, truth), err_ahrs = angleBetween(ahrs.orientation(), truth);
    FlightResult::Sample s;
    s.t_s = e.t_s;
    s.source = out.source;
    s.blending = out.blending;
    s.covariance_is_ahrs = out.covariance.isApprox(ahrs.covariance(), 1e-12);
    s.covariance_is_nav = have_offer_P && out.covariance.isApprox(last_offer_P, 1e-12);
    s.orientation_is_ahrs = angleBetween(out.orientation, ahrs.orientation()) < 1e-9;
    s.err_out_deg = err_out / kDeg;
    s.err_ahrs_deg = err_ahrs / kDeg;
    r.samples.push_back(s);
    if (e.t_s < opt.score_after_s) continue;
    ++n;
    sq_out += err_out * err_out;
    sq_ahrs += err_ahrs * err_ahrs;
    if (navr.running()) {
      const double err_nav = angleBetween(o.state.orientation, truth);
      sq_nav += err_nav * err_nav;
    }
    // Banked: the body y axis more than 15 deg out of the horizontal.
    if (std::fabs((truth * Vec3::UnitY()).z()) > std::sin(15 * kDeg)) {
      ++n_turn;
      sq_turn_out += err_out * err_out;
      sq_turn_ahrs += err_ahrs * err_ahrs;
    }
  }
  r.rms_out_deg = std::sqrt(sq_out / n) / kDeg;
  r.rms_ahrs_deg = std::sqrt(sq_ahrs / n) / kDeg;
  r.rms_nav_deg = std::sqrt(sq_nav / n) / kDeg;
  r.turn_rms_out_deg = n_turn ? std::sqrt(sq_turn_out / n_turn) / kDeg : 0;
  r.turn_rms_ahrs_deg = n_turn ? std::sqrt(sq_turn_ahrs / n_turn) / kDeg : 0;
  r.to_aided = aided.switchesToAided();
  r.to_ahrs = aided.switchesToAhrs();
  return r;
}

// What the estimators do not know: a receiver 0.15 s late (the node assumes 0.05), a GPS
// antenna 0.2 m ahead of the IMU (assumed at it), an NMEA velocity without vertical part.
nav_sim::SimConfig flightConfig(unsigned seed) {
  nav_sim::SimConfig c;
  c.seed = seed;
  c.gps_latency_s = 0.15;
  c.gps_velocity_vertical = false;
  c.initial_heading_rad = 0.5 + 0.7 * seed;
  // The biases left after the project's calibration (a gyro offset measured at rest, then
  // drifting with temperature; six-position accelerometer), different per seed.
  std::mt19937 rng(1000 + seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  c.gyro_bias_rps = Vec3(n01(rng), n01(rng), n01(rng)) * (0.1 * kDeg);
  c.accel_bias_mps2 = Vec3(n01(rng), n01(rng), n01(rng)) * 0.05;
  return c;
}

constexpr unsigned kSeeds = 5;

TEST(AidedAttitudeFlight, WithGpsImuDataCarriesTheAidedAttitudeWithinTargets) {
  double sum = 0, worst = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const nav_sim::FlightSim sim(flightConfig(seed), nav_sim::defaultCircuit(3));
    const FlightResult r = fly(sim, FlightOptions());
    std::printf("seed %u: imu/data %.2f deg RMS (banked %.2f), AHRS alone %.2f (banked %.2f), navigation %.2f; "
                "aided from %.2f s, largest step beyond the truth's there %.3f deg; switches to aided %llu, to AHRS %llu\n",
                seed, r.rms_out_deg, r.turn_rms_out_deg, r.rms_ahrs_deg, r.turn_rms_ahrs_deg, r.rms_nav_deg,
                r.switch_times_s.empty() ? -1.0 : r.switch_times_s[0], r.max_switch_step_deg, static_cast<unsigned long long>(r.to_aided),
                static_cast<unsigned long long>(r.to_ahrs));
    sum += r.rms_out_deg;
    worst = std::max(worst, r.rms_out_deg);
    EXPECT_LT(r.rms_out_deg, r.rms_ahrs_deg) << "seed " << seed;
    EXPECT_EQ(r.to_aided, 1u) << "seed " << seed;  // aided once, before take-off, for good
    EXPECT_EQ(r.to_ahrs, 0u) << "seed " << seed;
    EXPECT_LT(r.max_switch_step_deg, 0.2) << "seed " << seed;
    // Once flying, the output is the aided attitude with the navigation filter's covariance.
    // Aided on the ground, before the take-off run (8 s); then the output is the aided
    // attitude with the navigation filter's covariance.
    ASSERT_EQ(r.switch_times_s.size(), 1u);
    EXPECT_LT(r.switch_times_s[0] + FlightOptions().blend.blend_s, 8.0) << "seed " << seed;
    for (const FlightResult::Sample& s : r.samples) {
      if (s.t_s < r.switch_times_s[0] + FlightOptions().blend.blend_s) continue;
      ASSERT_EQ(s.source, AidedAttitude::Source::kAided) << "t " << s.t_s;
      ASSERT_TRUE(s.covariance_is_nav) << "t " << s.t_s;
      ASSERT_FALSE(s.covariance_is_ahrs) << "t " << s.t_s;
    }
  }
  const double mean = sum / kSeeds;
  std::printf("imu/data over %u seeds: mean %.2f deg RMS, worst %.2f (targets 1.5 / 2.0)\n", kSeeds, mean, worst);
  EXPECT_LE(mean, 1.5);
  EXPECT_LE(worst, 2.0);
}

TEST(AidedAttitudeFlight, InAnOutageImuDataFallsBackToTheAhrsAndItsCovarianceAndReturns) {
  const nav_sim::FlightSim sim(flightConfig(1), nav_sim::defaultCircuit(3));
  FlightOptions opt;
  // Longer than the offer's GPS age (15 s): a shorter outage keeps the aided attitude.
  opt.outage_start_s = 100.0;
  opt.outage_end_s = 125.0;
  const FlightResult r = fly(sim, opt);
  const double max_age_s = AttitudeOfferGate().max_gps_age_s;
  // GPS age over 15 s after the last fix (t 99 + latency), the AHRS's timeout 0.5 s:
  // the AHRS from ~114.7 s; blended out 2 s later; back at the first fix after 125 s.
  double t_ahrs = -1, t_back = -1;
  int ahrs_settled = 0;
  for (const FlightResult::Sample& s : r.samples) {
    if (t_ahrs < 0 && s.t_s > 100.0 && s.source == AidedAttitude::Source::kAhrs) t_ahrs = s.t_s;
    if (t_ahrs > 0 && t_back < 0 && s.source == AidedAttitude::Source::kAided) t_back = s.t_s;
    if (s.t_s > 95.0 && s.t_s < 100.0) {  // before: aided, the navigation filter's covariance
      EXPECT_EQ(s.source, AidedAttitude::Source::kAided);
      EXPECT_TRUE(s.covariance_is_nav);
      EXPECT_FALSE(s.covariance_is_ahrs);
      EXPECT_FALSE(s.orientation_is_ahrs);
    }
    if (t_ahrs > 0 && t_back < 0 && s.t_s > t_ahrs + opt.blend.blend_s) {  // AHRS alone
      ++ahrs_settled;
      EXPECT_TRUE(s.covariance_is_ahrs) << "t " << s.t_s;
      EXPECT_FALSE(s.covariance_is_nav) << "t " << s.t_s;
      EXPECT_TRUE(s.orientation_is_ahrs) << "t " << s.t_s;
    }
    if (t_back > 0 && s.t_s > t_back + opt.blend.blend_s && s.t_s < t_back + 10.0) {  // aided again
      EXPECT_EQ(s.source, AidedAttitude::Source::kAided);
      EXPECT_TRUE(s.covariance_is_nav) << "t " << s.t_s;
    }
  }
  std::printf("outage 100-125 s: imu/data from the AHRS alone at %.2f s, aided again at %.2f s; "
              "%d samples AHRS alone; whole flight %.2f deg RMS (AHRS alone %.2f); largest step beyond "
              "the truth's %.3f deg\n", t_ahrs, t_back, ahrs_settled, r.rms_out_deg, r.rms_ahrs_deg,
              r.max_switch_step_deg);
  EXPECT_NEAR(t_ahrs, 99.15 + max_age_s + 0.5, 0.1);
  EXPECT_GT(t_back, 125.0);
  EXPECT_LT(t_back, 126.5);
  EXPECT_GT(ahrs_settled, 400 * 5);
  EXPECT_EQ(r.to_aided, 2u);
  EXPECT_EQ(r.to_ahrs, 1u);
  EXPECT_LT(r.max_switch_step_deg, 0.2);  // both switches blended
  EXPECT_LE(r.rms_out_deg, 2.0);
}

TEST(AidedAttitudeFlight, SwitchingAtOnceWouldJump) {
  // The same outage with blend_s 0: the output jumps by the sources' disagreement at
  // each switch, which the blend above spreads over 2 s.
  const nav_sim::FlightSim sim(flightConfig(1), nav_sim::defaultCircuit(3));
  FlightOptions opt;
  opt.outage_start_s = 100.0;
  opt.outage_end_s = 110.0;
  opt.blend.blend_s = 0.0;
  const FlightResult r = fly(sim, opt);
  std::printf("without the blend: largest step beyond the truth's %.3f deg\n", r.max_switch_step_deg);
  EXPECT_GT(r.max_switch_step_deg, 0.2);
}

TEST(AidedAttitudeFlight, WithoutGpsImuDataIsTheAhrsAlone) {
  const nav_sim::FlightSim sim(flightConfig(2), nav_sim::defaultCircuit(1));
  FlightOptions opt;
  opt.no_gps = true;
  const FlightResult r = fly(sim, opt);
  for (const FlightResult::Sample& s : r.samples) {
    ASSERT_EQ(s.source, AidedAttitude::Source::kAhrs) << "t " << s.t_s;
    ASSERT_TRUE(s.covariance_is_ahrs) << "t " << s.t_s;
    ASSERT_TRUE(s.orientation_is_ahrs) << "t " << s.t_s;
  }
  EXPECT_EQ(r.to_aided, 0u);
  std::printf("no GPS: imu/data = AHRS alone, %.2f deg RMS\n", r.rms_out_deg);
}

}  // namespace
