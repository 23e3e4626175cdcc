// Linear regression of pressure on temperature; ISA sea-level pressure.
#include "imu_fusion/calibration/barometer_calibration.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace imu_fusion {
namespace calibration {
namespace {
// ISA troposphere: p = p0 (1 - L h / T0)^(g M / (R L)).
constexpr double kLapseRateKPerM = 0.0065;
constexpr double kSeaLevelTemperatureK = 288.15;
constexpr double kExponent = 5.25588;  // g M / (R L)
}  // namespace

BaroTemperatureFit fitBaroTemperatureCoefficient(const std::vector<double>& p, const std::vector<double>& t,
                                                 double reference, double min_span_degc,
                                                 std::size_t min_samples) {
  BaroTemperatureFit f;
  f.reference_temperature_degc = reference;
  if (p.size() != t.size()) {
    f.error = "pressure and temperature series differ in length";
    return f;
  }
  if (p.size() < min_samples) {
    f.error = "too few barometer samples: " + std::to_string(p.size()) + " < " + std::to_string(min_samples);
    return f;
  }
  double tmin = INFINITY, tmax = -INFINITY, tm = 0, pm = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i]) || !std::isfinite(t[i])) {
      f.error = "a barometer sample is not finite at row " + std::to_string(i);
      return f;
    }
    tmin = std::min(tmin, t[i]);
    tmax = std::max(tmax, t[i]);
    tm += t[i];
    pm += p[i];
  }
  const double n = static_cast<double>(p.size());
  tm /= n;
  pm /= n;
  f.temperature_span_degc = tmax - tmin;
  f.samples = p.size();
  if (!(f.temperature_span_degc >= min_span_degc)) {
    std::ostringstream s;
    s << "the temperature changed by only " << f.temperature_span_degc << " degC (need " << min_span_degc
      << "): record from a cold start while the board warms up";
    f.error = s.str();
    return f;
  }
  double stt = 0, stp = 0, spp = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    stt += (t[i] - tm) * (t[i] - tm);
    stp += (t[i] - tm) * (p[i] - pm);
    spp += (p[i] - pm) * (p[i] - pm);
  }
  f.coefficient_pa_per_degc = stp / stt;
  f.pressure_at_reference_pa = pm + f.coefficient_pa_per_degc * (reference - tm);
  const double sse = std::max(0.0, spp - f.coefficient_pa_per_degc * stp);
  f.r_squared = spp > 0 ? 1.0 - sse / spp : 1.0;
  f.residual_std_pa = std::sqrt(sse / n);
  f.ok = true;
  return f;
}

BaroTemperatureFit fitBaroTemperatureAndTrend(const std::vector<double>& p, const std::vector<double>& t,
                                              const std::vector<double>& time, double reference,
                                              double min_span_degc, double max_correlation,
                                              std::size_t min_samples) {
  // The checks (lengths, finiteness, samples, span) and the means of the line fit.
  BaroTemperatureFit f = fitBaroTemperatureCoefficient(p, t, reference, min_span_degc, min_samples);
  if (!f.ok) return f;
  if (time.size() != p.size()) {
    f.ok = false;
    f.error = "time and pressure series differ in length";
    return f;
  }
  const double n = static_cast<double>(p.size());
  double tm = 0, pm = 0, sm = 0;
  for (std::size_t i = 0; i < p.size(); ++i) tm += t[i], pm += p[i], sm += time[i];
  tm /= n, pm /= n, sm /= n;
  // Normal equations of the centred two-regressor fit.
  double stt = 0, sss = 0, sts = 0, stp = 0, ssp = 0, spp = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dt = t[i] - tm, ds = time[i] - sm, dp = p[i] - pm;
    stt += dt * dt, sss += ds * ds, sts += dt * ds, stp += dt * dp, ssp += ds * dp, spp += dp * dp;
  }
  const double corr = sts / std::sqrt(stt * sss);
  if (!(std::fabs(corr) <= max_correlation)) {
    std::ostringstream s;
    s << "the temperature rose in step with time (correlation " << corr << "): the warm-up cannot be told from "
      << "the weather; record longer, until the temperature settles";
    f.ok = false;
    f.error = s.str();
    return f;
  }
  const double det = stt * sss - sts * sts;
  f.coefficient_pa_per_degc = (stp * sss - ssp * sts) / det;
  f.trend_pa_per_s = (ssp * stt - stp * sts) / det;
  f.pressure_at_reference_pa = pm + f.coefficient_pa_per_degc * (reference - tm);
  const double sse = std::max(0.0, spp - f.coefficient_pa_per_degc * stp - f.trend_pa_per_s * ssp);
  f.r_squared = spp > 0 ? 1.0 - sse / spp : 1.0;
  f.residual_std_pa = std::sqrt(sse / n);
  return f;
}

double seaLevelPressurePa(double p_pa, double altitude_m) {
  if (!(p_pa >= 10000.0 && p_pa <= 120000.0) || !(altitude_m >= -500.0 && altitude_m <= 11000.0)) return NAN;
  return p_pa / std::pow(1.0 - kLapseRateKPerM * altitude_m / kSeaLevelTemperatureK, kExponent);
}

double pressureAltitudeM(double p_pa, double sea_level_pa) {
  if (!(p_pa > 0) || !(sea_level_pa > 0)) return NAN;
  return kSeaLevelTemperatureK / kLapseRateKPerM * (1.0 - std::pow(p_pa / sea_level_pa, 1.0 / kExponent));
}

}  // namespace calibration
}  // namespace imu_fusion
