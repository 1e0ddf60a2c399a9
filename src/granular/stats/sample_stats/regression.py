"""Straight lines through points: ordinary least squares with t intervals, and York's
errors-in-variables line for points with known errors (the b–P line of the application), each with
the mobilised friction angle Φ* = arctan(slope)."""

import numpy as np
from scipy import stats


def _z(level):
    return stats.norm.ppf(0.5 + level / 2)


def linear_regression(x, y, level=0.95):
    """OLS y = intercept + slope·x with t-intervals (n − 2 degrees of freedom), r², and the
    mobilised friction angle Φ* = arctan(slope) (deg) with the interval mapped through arctan."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = len(x)
    out = {"n": int(n)}
    if n < 3:
        return {**out, "intercept": float("nan"), "slope": float("nan"), "note": "fewer than 3 points"}
    fit = stats.linregress(x, y)
    t = stats.t.ppf(0.5 + level / 2, n - 2)
    s_ci = [fit.slope - t * fit.stderr, fit.slope + t * fit.stderr]
    i_ci = [fit.intercept - t * fit.intercept_stderr, fit.intercept + t * fit.intercept_stderr]
    return {
        **out,
        "slope": float(fit.slope),
        "slope_se": float(fit.stderr),
        "slope_ci": [float(v) for v in s_ci],
        "intercept": float(fit.intercept),
        "intercept_se": float(fit.intercept_stderr),
        "intercept_ci": [float(v) for v in i_ci],
        "intercept_zero_in_ci": bool(i_ci[0] <= 0 <= i_ci[1]),
        "r2": float(fit.rvalue**2),
        "pvalue": float(fit.pvalue),
        "phi_star_deg": float(np.degrees(np.arctan(fit.slope))),
        "phi_star_ci_deg": [float(np.degrees(np.arctan(v))) for v in s_ci],
    }


def york_regression(x, y, sx, sy, sxy=None, level=0.95, max_iterations=200):
    """Errors-in-variables line y = intercept + slope·x through points with known errors: each point's
    SEs sx, sy and the covariance sxy of its x and y errors (York et al. 2004, "Unified equations for
    the slope, intercept, and standard errors of the best straight line", Am. J. Phys. 72, 367: the
    maximum-likelihood line, weights W_i = 1/(sy² + slope² sx² − 2 slope sxy), iterated to a relative
    1e-12). OLS on such points is biased towards 0 by the errors of x (attenuation: on the b–P line
    of the default report, 32 % low; tests/test_calibration.py).

    The SE is York's, times the Birge ratio √(χ²/(n − 2)) when the points scatter more than their
    errors allow (χ² = Σ W_i (y_i − intercept − slope x_i)² > n − 2: a scatter of the line itself,
    which York's SE cannot see), and the interval then uses Student's t with n − 2 degrees of
    freedom, else the normal quantile. Same keys as linear_regression (r² is the points' squared
    Pearson correlation, pvalue that of slope = 0), plus chi2, dof and method; Φ* = arctan(slope)
    with the interval mapped through arctan. Points without finite positive errors are left out."""
    x, y, sx, sy = (np.asarray(v, float) for v in (x, y, sx, sy))
    sxy = np.zeros_like(x) if sxy is None else np.nan_to_num(np.asarray(sxy, float))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(sx) & np.isfinite(sy) & (sx >= 0) & (sy >= 0) & (sx + sy > 0)
    x, y, vx, vy, cxy = x[ok], y[ok], sx[ok] ** 2, sy[ok] ** 2, sxy[ok]
    n = len(x)
    out = {"n": int(n), "method": "York (errors in P and b)"}
    if n < 3:
        return {**out, "intercept": float("nan"), "slope": float("nan"), "note": "fewer than 3 points"}

    def centred(b):
        W = 1.0 / (vy + b * b * vx - 2.0 * b * cxy)
        xb, yb = np.sum(W * x) / W.sum(), np.sum(W * y) / W.sum()
        U, V = x - xb, y - yb
        return W, xb, yb, U, V, W * (U * vy + b * V * vx - (b * U + V) * cxy)

    b = float(stats.linregress(x, y).slope)
    for _ in range(max_iterations):
        W, xb, yb, U, V, beta = centred(b)
        b_new = float(np.sum(W * beta * V) / np.sum(W * beta * U))
        done = abs(b_new - b) <= 1e-12 * max(1.0, abs(b))
        b = b_new
        if done:
            break
    W, xb, yb, U, V, beta = centred(b)
    a = yb - b * xb
    x_adj = xb + beta  # the points' fitted x
    x_adj_mean = np.sum(W * x_adj) / W.sum()
    se_b = float(np.sqrt(1.0 / np.sum(W * (x_adj - x_adj_mean) ** 2)))
    se_a = float(np.sqrt(1.0 / W.sum() + x_adj_mean**2 * se_b**2))
    dof = n - 2
    chi2 = float(np.sum(W * (y - a - b * x) ** 2))
    if chi2 > dof:
        birge = np.sqrt(chi2 / dof)
        se_b, se_a, q = se_b * birge, se_a * birge, stats.t.ppf(0.5 + level / 2, dof)
        p = 2 * stats.t.sf(abs(b) / se_b, dof)
    else:
        q = _z(level)
        p = 2 * stats.norm.sf(abs(b) / se_b)
    s_ci = [b - q * se_b, b + q * se_b]
    i_ci = [a - q * se_a, a + q * se_a]
    return {
        **out,
        "slope": float(b),
        "slope_se": se_b,
        "slope_ci": [float(v) for v in s_ci],
        "intercept": float(a),
        "intercept_se": se_a,
        "intercept_ci": [float(v) for v in i_ci],
        "intercept_zero_in_ci": bool(i_ci[0] <= 0 <= i_ci[1]),
        "r2": float(np.corrcoef(x, y)[0, 1] ** 2),
        "pvalue": float(p),
        "chi2": chi2,
        "dof": int(dof),
        "phi_star_deg": float(np.degrees(np.arctan(b))),
        "phi_star_ci_deg": [float(np.degrees(np.arctan(v))) for v in s_ci],
    }
