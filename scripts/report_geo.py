"""WGS 84 geodetic <-> local ENU (east, north, up) through ECEF, for the report and the
rviz helper: exact at any distance, unlike a flat-earth scale (0.1-0.3 % off in
mid latitudes, metres over a kilometre)."""
import numpy as np

A_M = 6378137.0                 # WGS 84 semi-major axis
F = 1.0 / 298.257223563         # flattening
E2 = F * (2.0 - F)              # first eccentricity squared


def geodetic_to_ecef(lat_deg, lon_deg, alt_m):
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = A_M / np.sqrt(1.0 - E2 * np.sin(lat) ** 2)
    x = (n + alt_m) * np.cos(lat) * np.cos(lon)
    y = (n + alt_m) * np.cos(lat) * np.sin(lon)
    z = (n * (1.0 - E2) + alt_m) * np.sin(lat)
    return np.stack([x, y, z], axis=-1)


def geodetic_to_enu(lat_deg, lon_deg, alt_m, lat0_deg, lon0_deg, alt0_m):
    """ENU (N x 3, m) of geodetic points (deg, deg, m above the ellipsoid) around a datum."""
    lat_deg, lon_deg, alt_m = (np.asarray(v, dtype=float) for v in (lat_deg, lon_deg, alt_m))
    d = geodetic_to_ecef(lat_deg, lon_deg, alt_m) - geodetic_to_ecef(lat0_deg, lon0_deg, alt0_m)
    lat0, lon0 = np.radians(lat0_deg), np.radians(lon0_deg)
    sl, cl, sp, cp = np.sin(lon0), np.cos(lon0), np.sin(lat0), np.cos(lat0)
    east = -sl * d[..., 0] + cl * d[..., 1]
    north = -sp * cl * d[..., 0] - sp * sl * d[..., 1] + cp * d[..., 2]
    up = cp * cl * d[..., 0] + cp * sl * d[..., 1] + sp * d[..., 2]
    return np.stack([east, north, up], axis=-1)


def enu_to_geodetic(enu, lat0_deg, lon0_deg, alt0_m, iterations=4):
    """Inverse of geodetic_to_enu for one point (3,), by fixed-point iteration."""
    enu = np.asarray(enu, dtype=float)
    lat, lon, alt = float(lat0_deg), float(lon0_deg), float(alt0_m)
    for _ in range(iterations):
        err = enu - geodetic_to_enu(lat, lon, alt, lat0_deg, lon0_deg, alt0_m)
        n = A_M / np.sqrt(1.0 - E2 * np.sin(np.radians(lat)) ** 2)
        lat += np.degrees(err[1] / n)
        lon += np.degrees(err[0] / (n * np.cos(np.radians(lat))))
        alt += err[2]
    return lat, lon, alt
