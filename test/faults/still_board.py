"""A still, level board on the ground at the virtual board's field, as sensor_msgs:
the input of the time and bad-value tests (no driver needed)."""
import math

from sensor_msgs.msg import FluidPressure, Imu, MagneticField, NavSatFix, NavSatStatus

G = 9.80665
FIELD_T = (20.3e-6, 0.0, -45.7e-6)  # 50 uT, 66 deg down, x to magnetic north
ALT_MSL_M = 220.0
GEOID_M = 40.0
P0_PA = 101325.0 * (1.0 - 2.25577e-5 * ALT_MSL_M) ** 5.25588
LAT0, LON0 = 50.0614, 19.9366


def imu(stamp):
    m = Imu()
    m.header.stamp, m.header.frame_id = stamp, "imu_link"
    m.orientation_covariance[0] = -1.0
    m.linear_acceleration.z = G
    for i in (0, 4, 8):
        m.linear_acceleration_covariance[i] = 0.04 ** 2
        m.angular_velocity_covariance[i] = 0.007 ** 2
    return m


def mag(stamp):
    m = MagneticField()
    m.header.stamp, m.header.frame_id = stamp, "imu_link"
    m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z = FIELD_T
    for i in (0, 4, 8):
        m.magnetic_field_covariance[i] = 3e-7 ** 2
    return m


def pressure(stamp):
    m = FluidPressure()
    m.header.stamp, m.header.frame_id = stamp, "imu_link"
    m.fluid_pressure, m.variance = P0_PA, 9.0
    return m


def fix(stamp):
    m = NavSatFix()
    m.header.stamp, m.header.frame_id = stamp, "gps"
    m.status.status, m.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
    m.latitude, m.longitude, m.altitude = LAT0, LON0, ALT_MSL_M + GEOID_M
    m.position_covariance = [(1.2 * 4.0) ** 2 / 2, 0, 0, 0, (1.2 * 4.0) ** 2 / 2, 0, 0, 0, (2.0 * 4.0) ** 2]
    m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_APPROXIMATED
    return m


def messages(k, stamp):
    """Sample k of a 100 Hz stream: [(topic, message)]; mag 50 Hz, pressure 20 Hz, fix 1 Hz."""
    out = [("imu/data_raw", imu(stamp))]
    if k % 2 == 0:
        out.append(("imu/mag", mag(stamp)))
    if k % 5 == 0:
        out.append(("pressure", pressure(stamp)))
    if k % 100 == 0:
        out.append(("gps/fix", fix(stamp)))
    return out


def non_finite(msg, path="msg"):
    if isinstance(msg, float):
        if not math.isfinite(msg):
            yield path
        return
    if isinstance(msg, (list, tuple)):
        for i, v in enumerate(msg):
            yield from non_finite(v, "%s[%d]" % (path, i))
        return
    for s in getattr(msg, "__slots__", []):
        yield from non_finite(getattr(msg, s), path + "." + s)


def quat_angle_deg(a, b):
    d = abs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z)
    return math.degrees(2.0 * math.acos(min(1.0, d)))
