// Explicit instantiations of the portable altitude core: float (as on the MCU)
// and double (host). Compiling them here also proves every template member
// builds, and the Cortex-M4F check (cmake/targets.cmake) compiles this file.
#include "baro_altitude/altitude_estimator.h"
#include "baro_altitude/vertical_acceleration.h"

namespace baro_altitude {

template class KalmanAltitude<float>;
template class KalmanAltitude<double>;
template class HdopWeightedBlend<float>;
template class HdopWeightedBlend<double>;
template class BaroReference<float>;
template class BaroReference<double>;
template class AltitudeEstimator<float>;
template class AltitudeEstimator<double>;
template bool verticalAccelerationEnu<float>(float, float, float, float, float, float, float, float, float&);
template bool verticalAccelerationEnu<double>(double, double, double, double, double, double, double, double,
                                              double&);

}  // namespace baro_altitude
