"""Did rviz render? Judged from a screenshot of the whole X screen (numpy RGB array).

rviz's 3D view has the background colour of config/view.rviz (48, 48, 48). It rendered
when (1) the screen has many distinct colours (the Qt window with its panels, not a blank
or single-colour screen), (2) a large region of the 3D background is there and is not
uniform, and (3) each display of view.rviz shows in it in its own colour (hue, so that
shading does not matter): the fused Path cyan, the Odometry arrows orange, the GPS fixes
magenta, the tf/IMU axes red and blue. rviz's splash screen (grey letters, a blue ring)
and the empty grid pass none of the display checks.
"""
import numpy as np
from matplotlib.colors import rgb_to_hsv

BACKGROUND = (48, 48, 48)
MIN_COLOURS = 256
MIN_VIEW_FRACTION = 0.15      # of the screen: the 3D view is the largest part of the window

# display -> (hue range in degrees, minimum pixels in the 3D view)
SIGNATURES = {
    "path (cyan)": ((180.0, 196.0), 150),
    "odometry (orange)": ((28.0, 42.0), 40),
    "gps fixes (magenta)": ((300.0, 325.0), 20),
    "axes (red)": ((-8.0, 8.0), 20),
    "axes (blue)": ((232.0, 248.0), 20),
}


def hue_counts(rgb):
    """Pixels per display signature among the saturated, bright pixels of rgb."""
    hsv = rgb_to_hsv(np.clip(rgb, 0, 255) / 255.0)
    vivid = (hsv[..., 1] > 0.6) & (hsv[..., 2] > 0.45)
    hue = hsv[..., 0][vivid] * 360.0
    hue = np.where(hue > 352.0, hue - 360.0, hue)   # red both sides of 0
    return {name: int(((hue >= lo) & (hue <= hi)).sum()) for name, ((lo, hi), _) in SIGNATURES.items()}


def analyse(rgb):
    """Figures of the screenshot (dict); 'rendered' is the verdict, 'why' the reason."""
    rgb = np.asarray(rgb)[..., :3].astype(np.int32)
    h, w = rgb.shape[:2]
    packed = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    out = {"width": int(w), "height": int(h), "colours": int(len(np.unique(packed)))}
    bg = np.all(np.abs(rgb - np.array(BACKGROUND)) <= 2, axis=2)
    out["background_pixels"] = int(bg.sum())
    # Rows and columns mostly of background: the 3D view, not the small colour swatch of
    # the background property in the Displays panel.
    rows = np.nonzero(bg.mean(axis=1) > 0.2)[0]
    cols = np.nonzero(bg.mean(axis=0) > 0.2)[0]
    if not len(rows) or not len(cols):
        out.update(rendered=False, why="no large region of the 3D view's background colour")
        return out
    y0, y1, x0, x1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    view = rgb[y0:y1, x0:x1]
    out["view_box"] = [int(x0), int(y0), int(x1), int(y1)]
    out["view_fraction"] = float((y1 - y0) * (x1 - x0)) / (h * w)
    out["view_non_background_fraction"] = float(1.0 - bg[y0:y1, x0:x1].mean())
    out["display_pixels"] = hue_counts(view)
    checks = [
        (out["colours"] >= MIN_COLOURS, "only %d distinct colours" % out["colours"]),
        (out["view_fraction"] >= MIN_VIEW_FRACTION,
         "the 3D view background covers only %.0f %% of the screen" % (100 * out["view_fraction"])),
        (0.005 < out["view_non_background_fraction"] < 0.98, "the 3D view is uniform"),
    ]
    for name, (_, least) in sorted(SIGNATURES.items()):
        n = out["display_pixels"][name]
        checks.append((n >= least, "%s: %d px < %d" % (name, n, least)))
    failed = [why for ok, why in checks if not ok]
    out["rendered"] = not failed
    out["why"] = "; ".join(failed) if failed else "rendered"
    return out
