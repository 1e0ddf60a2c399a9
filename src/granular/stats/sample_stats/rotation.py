"""The rotation of the principal axes of a sample's mean stress tensor, with Fieller's interval
(stats/clustered.py, rotation_interval), against the predicted rotation."""

import numpy as np

from granular.stats import clustered


def mean_tensor_rotation(T, predicted_theta, level=0.95, units=None):
    """Rotation θ of the principal axes of the measured mean (symmetrised) tensor, with Fieller's
    interval (clustered.rotation_interval: the angles whose frame's mean shear a t test does not
    reject), against the predicted θ. Angles in degrees; the difference is taken modulo 180° into
    (−90°, 90°]. units (the unit of every tensor): the variance over the units (for independent
    runs, each its own unit). "bounded" is False when the interval is every angle (θ ± 90°)."""
    T = np.asarray(T, float)
    good = np.all(np.isfinite(T), axis=(-2, -1))
    T = T[good]
    n = len(T)
    u = np.arange(n) if units is None else np.asarray(units)[good]
    if n == 0:
        return rotation_result(0, float("nan"), float("nan"), float("nan"), predicted_theta)
    theta, lo, hi = clustered.rotation_interval(T, u, level)
    out = rotation_result(n, theta, lo, hi, predicted_theta)
    out["bounded"] = bool(np.isfinite(lo) and hi - lo < np.pi - 1e-9)
    out["interval_method"] = "Fieller: t test of the mean shear in each candidate frame"
    if units is not None:
        out["resampled"] = f"{clustered.labels(u)[1]} units"
    return out


def rotation_result(n, theta, lo, hi, predicted_theta):
    """mean_tensor_rotation's dict from θ, its interval and the predicted θ (radians)."""
    diff = (theta - predicted_theta + np.pi / 2) % np.pi - np.pi / 2
    return {
        "n": int(n),
        "measured_deg": float(np.degrees(theta)),
        "measured_ci_deg": [float(np.degrees(lo)), float(np.degrees(hi))],
        "predicted_deg": float(np.degrees(predicted_theta)),
        "difference_deg": float(np.degrees(diff)),
        "predicted_in_ci": bool(lo <= theta - diff <= hi),  # the predicted frame's angle nearest θ
    }
