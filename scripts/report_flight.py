"""The arrays scripts/report plots, taken once from a BagData (report_data.py): orientation
as Euler angles, raw accelerometer/magnetometer angles, fixes, altitudes, odometry, truth,
and the local ENU datum that puts GPS fixes, the fused track and the truth on one map."""

import numpy as np

import demo_summary as ds
import report_angles as ra
import report_data as rd
import report_geo


class Truth(object):
    """The virtual board's truth: nav_msgs/Odometry in map ENU around the start point."""

    def __init__(self, msgs):
        self.t, self.p, self.q = rd.odom_arrays(msgs)
        # Stamped when its batch was written: the sampling instants, as demo_summary scores.
        self.t = ds.regular_stamps(self.t) if hasattr(ds, "regular_stamps") else self.t
        order = np.argsort(self.t, kind="stable")
        self.t, self.p, self.q = self.t[order], self.p[order], self.q[order]
        self.euler = ds.euler_xyz(self.q)

    def euler_at(self, t):
        return ds.euler_xyz(ds.interp_quat(self.t, self.q, np.asarray(t, dtype=float)))

    def position_at(self, t):
        return ds.interp_vec(self.t, self.p, np.asarray(t, dtype=float))


class Fixes(object):
    def __init__(self, msgs):
        self.t, self.llh, self.alt_sigma = rd.fix_arrays(msgs)


class Odom(object):
    def __init__(self, msgs):
        self.t, self.p, self.q = rd.odom_arrays(msgs)
        keep = rd.finite_rows(self.p, self.q)
        self.t, self.p, self.q = self.t[keep], self.p[keep], self.q[keep]


def pressure_altitude_m(p_pa, sea_level_pa=101325.0):
    """International standard atmosphere altitude (m) of static pressures (Pa)."""
    return 44330.77 * (1.0 - np.power(np.asarray(p_pa, dtype=float) / sea_level_pa, 0.190263))


class Flight(object):
    def __init__(self, data, geoid_separation_m=40.0, skip_start_s=5.0, declination_rad=0.0):
        self.data = data
        self.t0 = data.t0
        self.geoid_separation_m = geoid_separation_m
        self.skip_start_s = skip_start_s
        self.declination_rad = declination_rad
        self.notes = []

        self.imu_t, self.imu_euler = None, None
        if data.has("imu"):
            t, q, _, _ = rd.imu_arrays(data.msgs("imu"))
            norm = np.linalg.norm(q, axis=1)
            keep = rd.finite_rows(q) & (np.abs(norm - 1.0) < 0.1)
            if keep.any():
                self.imu_t = t[keep]
                self.imu_euler = ds.euler_xyz(q[keep] / norm[keep, None])
            if (~keep).any():
                self.notes.append("%d of %d %s messages without a valid orientation left out" %
                                  ((~keep).sum(), len(keep), data.topic("imu")))

        self.raw_angles = self._raw_angles()
        self.truth = Truth(data.msgs("truth")) if data.has("truth") else None
        self.gps = self._fixes("gps_fix")
        self.nav_fix = self._fixes("gps_filtered")
        self.odom = Odom(data.msgs("odom")) if data.has("odom") else None
        self.naive = Odom(data.msgs("odom_naive")) if data.has("odom_naive") else None
        if self.odom is not None and not len(self.odom.t):
            self.odom = None
        if self.naive is not None and not len(self.naive.t):
            self.naive = None
        self.alt_baro = self._altitude("altitude_baro")
        self.alt_fused = self._altitude("altitude")
        self.pressure_alt = None
        if data.has("pressure"):
            t = data.times("pressure")
            p = np.array([m.fluid_pressure for _, m in data.msgs("pressure")], dtype=float)
            keep = np.isfinite(p) & (p > 0)
            if keep.any():
                self.pressure_alt = (t[keep], pressure_altitude_m(p[keep]))
        self.datum, self.datum_source = self._datum()

    # -- helpers ------------------------------------------------------------------------------
    def topic(self, role):
        return self.data.topic(role) or rd.ROLE_TEXT[role]

    def role_text(self, role):
        return rd.ROLE_TEXT[role]

    def enu(self, llh):
        # Exact WGS 84 (demo_summary's flat-earth scale is 0.1-0.3 % off: metres per km).
        return report_geo.geodetic_to_enu(llh[:, 0], llh[:, 1], llh[:, 2], *self.datum)

    def truth_msl(self):
        """(t, truth altitude above MSL) when the truth's geodetic origin is known."""
        if self.truth is None or self.datum_source != "truth":
            return None
        return self.truth.t, self.truth.p[:, 2] + self.datum[2] - self.geoid_separation_m

    def _fixes(self, role):
        if not self.data.has(role):
            return None
        f = Fixes(self.data.msgs(role))
        if not len(f.t):
            self.notes.append("%s has no message with a fix" % self.data.topic(role))
            return None
        return f

    def _altitude(self, role):
        if not self.data.has(role):
            return None
        t = self.data.times(role)
        a = np.array([m.altitude_msl_m for _, m in self.data.msgs(role)], dtype=float)
        keep = np.isfinite(a)
        return (t[keep], a[keep]) if keep.any() else None

    def _raw_angles(self):
        # The accelerometer of imu/data_raw, or of imu/data when a bag has only that.
        acc_role = "imu_raw" if self.data.has("imu_raw") else ("imu" if self.data.has("imu") else None)
        if acc_role is None:
            return None
        t, _, _, f = rd.imu_arrays(self.data.msgs(acc_role))
        keep = rd.finite_rows(f) & (np.linalg.norm(f, axis=1) > 1e-6)
        t, f = t[keep], f[keep]
        if not len(t):
            return None
        if acc_role == "imu":
            self.notes.append("raw angles from the accelerometer in %s (no raw IMU topic)" %
                              self.data.topic("imu"))
        t_m, m = None, None
        if self.data.has("mag"):
            t_m, m = rd.mag_arrays(self.data.msgs("mag"))
            keep = rd.finite_rows(m) & (np.linalg.norm(m, axis=1) > 0)
            t_m, m = t_m[keep], m[keep]
        return ra.raw_angles(t, f, t_m, m, self.declination_rad)

    def _datum(self):
        """Geodetic origin of the local map: the truth's origin (from the first truth fix
        and the truth position at its stamp, as demo_summary does), else the first fix."""
        if self.truth is not None and self.data.has("truth_fix"):
            tf = Fixes(self.data.msgs("truth_fix"))
            if len(tf.t):
                # The point at -p0 from the first truth fix (p0: the truth position then).
                p0 = self.truth.position_at(tf.t[:1])[0]
                return report_geo.enu_to_geodetic(-p0, *tf.llh[0]), "truth"
        for fixes in (self.gps, self.nav_fix):
            if fixes is not None:
                return tuple(fixes.llh[0]), "first fix"
        return None, None
