"""Means of a sample and their tests: the mean with its Student-t interval, the interval of a
positive mean on the log scale, and the t tests of a paired difference and of a mean ratio. With
`units` (the unit of every sample) each error is over the units instead (stats/clustered.py)."""

import numpy as np
from scipy import stats

from granular.stats import clustered
from granular.stats.sample_stats.finite import finite, finite_with_units


def mean_and_spread(values, se=None):
    """(mean, sd) of the finite values; with `se` (each value's own standard error, e.g. of a fit),
    the sd also carries their mean square: sqrt(var + mean(se²)). NaN, NaN for no finite value."""
    v = finite(values)
    if len(v) == 0:
        return float("nan"), float("nan")
    var = np.var(v, ddof=1) if len(v) > 1 else 0.0
    if se is not None:
        se = finite(se)
        var += np.mean(se**2) if len(se) else 0.0
    return float(np.mean(v)), float(np.sqrt(var))


def sample_mean(x, level=0.95, units=None):
    """Sample mean with standard error sd/√n and its Student-t interval (n − 1 degrees of freedom:
    at M = 16 it is ~8 % wider than the normal one, which undercovers at small M). units (the unit of
    every sample): the SE and the t interval over the units instead (clustered.mean)."""
    if units is not None:
        return clustered.mean(*finite_with_units(x, units), level)
    x = finite(x)
    n = len(x)
    mean = float(np.mean(x)) if n else float("nan")
    sd = float(np.std(x, ddof=1)) if n > 1 else float("nan")
    se = sd / np.sqrt(n) if n > 1 else float("nan")
    half = stats.t.ppf(0.5 + level / 2, n - 1) * se if n > 1 else float("nan")
    return {"n": n, "mean": mean, "sd": sd, "se": float(se), "ci": [mean - half, mean + half]}


def positive_mean_interval(m, level=0.95):
    """The interval of a positive quantity's mean on the log scale, mean·exp(±t·SE/mean), from a
    sample_mean result m (t at n − 1, or U − 1 with units); m's own t interval when the mean is not
    positive. A mean of a few skewed positive values (a b–P point's P over 8 or 16 packings) has its
    SE grow with it: the symmetric t interval covered 90 % and 91 % there, this one 92 % and 94 %
    (tests/test_calibration_clusters.py), as the exact χ² interval of an exponential mean is
    multiplicative too."""
    if not (m["mean"] > 0 and np.isfinite(m["se"])):
        return [float(c) for c in m["ci"]]
    return clustered.log_scale_interval(m["mean"], m["se"], m.get("units", m["n"]), level)


def mean_difference_test(d, level=0.95, units=None):
    """One-sample t test (scipy.stats.ttest_1samp, two-sided) of mean(d) = 0, of size α = 1 − level.

    d: paired differences d_i = Σ_i − E_i (a sample minus the expected value of its own packing).
    Returns {"n", "mean_difference", "se_difference", "t", "df", "pvalue", "size", "pass"}; "pass"
    is p ≥ α (None when the test is undefined: fewer than 2 values or zero spread). units (the unit
    of every sample): the t test over the units (clustered.mean_test)."""
    if units is not None:
        return clustered.mean_test(*finite_with_units(d, units), level)
    d = finite(d)
    n = len(d)
    out = {
        "n": int(n),
        "mean_difference": float(np.mean(d)) if n else float("nan"),
        "se_difference": float(np.std(d, ddof=1) / np.sqrt(n)) if n > 1 else float("nan"),
        "t": float("nan"),
        "df": int(max(n - 1, 0)),
        "pvalue": float("nan"),
        "size": round(1.0 - level, 12),
        "pass": None,
    }
    if n > 1 and np.std(d) > 0:
        res = stats.ttest_1samp(d, 0.0)
        out.update(t=float(res.statistic), pvalue=float(res.pvalue), **{"pass": bool(res.pvalue >= 1 - level)})
    return out


def mean_ratio_test(x, e, level=0.95, units=None):
    """Test of mean(Σ) = mean(E) for a positive component on the log scale, of size α = 1 − level.

    x: the samples Σ_i, e: each sample's expected value E_i (its own packing's). The statistic is
    r = log(x̄/ē) over its delta-method SE, √(V_xx/x̄² + V_ee/ē² − 2V_xe/(x̄ē)) with (V) the covariance
    of the two means (over the samples, or over the units: clustered.mean_covariance), against
    Student's t at n − 1 (U − 1) degrees of freedom. A mean of a few skewed positive values has its SE
    grow with it, so the t test of the differences d_i = Σ_i − E_i is liberal there: on exponential
    cells it covered 89.8 % at M = 8 and 91.3 % at M = 16, the log ratio 93 % and 93 %
    (docs/measurements/calibration.md); under the study's hypothesis the log ratio covered 94.8 % and
    94.5 % (tests/test_calibration_clusters.py, test_single_cell_errors_are_calibrated). Returns mean_difference_test's keys (the difference and
    its SE as there) with t, p and pass from the ratio, and "ratio" x̄/ē, "ratio_ci" (ratio ×
    exp(∓t·SE)), "log_ratio_se", "method"; when x̄ or ē is not positive, mean_difference_test's result."""
    x, e = np.asarray(x, float).ravel(), np.asarray(e, float).ravel()
    keep = np.isfinite(x) & np.isfinite(e)
    x, e = x[keep], e[keep]
    u = np.arange(len(x)) if units is None else np.asarray(units, int).ravel()[keep]
    out = mean_difference_test(x - e, level, None if units is None else u)
    out["method"] = "t test of the differences"
    if len(x) < 2 or not (np.mean(x) > 0 and np.mean(e) > 0):
        return out
    (mx, me), cov = clustered.mean_covariance([x, e], u)
    n_units = clustered.labels(u)[1]
    var = cov[0, 0] / mx**2 + cov[1, 1] / me**2 - 2 * cov[0, 1] / (mx * me)
    if n_units < 2 or not var > 0:
        return out
    se, r = float(np.sqrt(var)), float(np.log(mx / me))
    p = float(2 * stats.t.sf(abs(r / se), n_units - 1))
    out.update(
        t=r / se,
        pvalue=p,
        df=int(n_units - 1),
        ratio=float(mx / me),
        ratio_ci=clustered.log_scale_interval(mx / me, mx / me * se, n_units, level),  # ratio·exp(∓t·SE)
        log_ratio_se=se,
        method="t test of log(mean Σ / mean E), delta-method SE",
        **{"pass": bool(p >= 1 - level)},
    )
    return out
