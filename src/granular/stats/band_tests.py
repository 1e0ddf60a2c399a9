"""Hypothesis (iv) tested on a pooled band sample (stats/band_samples.py), with every interval and
null distribution resampled over the packings (units: the grains of one packing share its force
chains; one wide packing: blocks of adjacent grains, correlation.sample_units).

Normal components (ratio_11, ratio_33; Exp(1) under (iv)):
* the mean ratio (1): the cluster-robust mean and t_{U−1} interval (clustered.mean);
* the Gamma shape k of the positive values (1: exponential; k > 1: a peak below the mean, the
  q-model's crystal signature): the MLE, bootstrapped over the units (clustered.gamma_fit);
* P(ratio < below) (1 − e^{−below}, 0.095 at 0.1: "no deviation below the mean"): the
  cluster-robust mean of the indicator and its t interval on the log scale, p·exp(±t SE/p)
  (clustered.log_scale_interval: the symmetric one covered 91 % over 8 packings of 40 grains, a
  rare indicator's mean being skewed);
* goodness of fit: the KS distance to Exp(1) and to the fitted exponential, its null from the unit
  bootstrap of the KS process (clustered.ks_pvalue; a plain KS p-value on correlated grains is not
  valid).
Shear (shear_13; Laplace about 0 under (iv)):
* its mean (0), as above;
* MAD/SD, the mean absolute deviation about the mean over the SD: 1/√2 for a Laplace law, √(2/π)
  for a normal law; the delete-one-unit jackknife's bias-corrected estimate ± t_{U−1} SE (jackknife);
* the KS distance to the Laplace law of location 0 and fitted diversity b = mean |shear|, its null
  as above.
A law "holds" where every interval covers its value and the KS test does not reject at 1 − level;
`fails_in` names what does not. Calibration: tests/test_calibration_bands.py."""

import numpy as np
from scipy import stats

from granular.stats import clustered
from granular.stats.correlation import unit_bootstrap

LAPLACE_MAD_SD = 1.0 / np.sqrt(2.0)
NORMAL_MAD_SD = float(np.sqrt(2.0 / np.pi))
NO_KS = {"ks_statistic": float("nan"), "ks_pvalue": float("nan"), "ks_pvalue_method": "not computed"}
CCDF_GRID = np.linspace(0.0, 6.0, 61)  # the normalised value (or |shear|/b) of the figure's CCDFs


def exp_below(below):
    """P(X < below) of Exp(1)."""
    return float(-np.expm1(-below))


def covers(ci, value):
    return bool(np.all(np.isfinite(ci)) and ci[0] <= value <= ci[1])


def ks_exponential(x, units, mean, n_boot, seed):
    """KS entries against Exp(mean) (mean None: fitted, refitted on each resample)."""

    def cdf(xs, params):
        return stats.expon.cdf(xs[None, :], scale=params[:, :1])

    if mean is None:
        return clustered.ks_entry(x, units, cdf, clustered.weighted_mean(lambda v: v), n_boot, seed, ("scale",))
    fixed = lambda xs, w: np.full((len(w), 1), float(mean))  # noqa: E731
    return clustered.ks_entry(x, units, cdf, fixed, n_boot, seed)


def normal_tests(x, units, level=0.95, n_boot=1000, seed=0, below=0.1, gof=True):
    """The normal component's tests (module docstring) of the values x (n,) with their units
    (gof False: no KS test, its keys NaN)."""
    x = np.asarray(x, float)
    m = clustered.mean(x, units, level)
    p = clustered.mean((x < below).astype(float), units, level)
    g = clustered.gamma_fit(x, units, level, n_boot, seed)
    ks = ks_exponential(x, units, 1.0, n_boot, seed) if gof else NO_KS
    ks_fit = ks_exponential(x, units, None, n_boot, seed) if gof else NO_KS
    out = {
        "n": int(len(x)),
        "units": int(m["units"]),
        "mean": m["mean"],
        "mean_se": m["se"],
        "mean_ci": [float(c) for c in m["ci"]],
        "shape": g["shape"],
        "shape_se": g["shape_se"],
        "shape_ci": g["shape_ci"],
        "n_nonpositive": int(np.sum(x <= 0)),
        "below": float(below),
        "p_below": p["mean"],
        "p_below_se": p["se"],
        "p_below_ci": clustered.log_scale_interval(p["mean"], p["se"], p["units"], level),
        "p_below_exponential": exp_below(below),
        "ks_statistic": ks["ks_statistic"],
        "ks_pvalue": ks["ks_pvalue"],
        "ks_fitted_statistic": ks_fit["ks_statistic"],
        "ks_fitted_pvalue": ks_fit["ks_pvalue"],
        "ks_method": ks["ks_pvalue_method"],
    }
    checks = {
        "mean": covers(out["mean_ci"], 1.0),
        "shape": covers(out["shape_ci"], 1.0),
        "P(below)": covers(out["p_below_ci"], out["p_below_exponential"]),
        "KS": not out["ks_pvalue"] < 1 - level,
    }
    return out | verdict(checks)


def mad_sd(s, w):
    """MAD/SD of s (n,) under each row of weights w (R, n)."""
    w = w / w.sum(1, keepdims=True)
    dev = s[None, :] - (w @ s)[:, None]
    return (w * np.abs(dev)).sum(1) / np.sqrt((w * dev**2).sum(1))


def jackknife(statistic, units):
    """(bias-corrected estimate, SE) of statistic(weights (R, n)) → (R,) by the delete-one-unit
    jackknife: U θ̂ − (U − 1) mean θ̂_(−u) and √((U − 1)/U Σ (θ̂_(−u) − mean)²) (NaN below 2 units).
    For MAD/SD the unit bootstrap's estimate ± t SE covered 89–90 % over 8 packings (its estimate
    biased up by 0.27 SE); this one 91 % (tests/test_calibration_bands.py)."""
    u, U = clustered.labels(units)
    theta = float(statistic(np.ones((1, len(u))))[0])
    if U < 2:
        return theta, float("nan")
    loo = statistic(1.0 - np.eye(U)[:, u])
    return float(U * theta - (U - 1) * loo.mean()), float(np.sqrt((U - 1) / U * np.sum((loo - loo.mean()) ** 2)))


def shear_tests(s, units, level=0.95, n_boot=1000, seed=0, gof=True):
    """The shear's tests (module docstring) of the values s (n,) with their units (gof: as
    normal_tests)."""
    s = np.asarray(s, float)
    m = clustered.mean(s, units, level)
    ratio, se = jackknife(lambda w: mad_sd(s, w), units)
    half = clustered.t_quantile(level, m["units"]) * se
    lo, hi = ratio - half, ratio + half

    def cdf(xs, params):
        return stats.laplace.cdf(xs[None, :], loc=0.0, scale=params[:, :1])

    ks = clustered.ks_entry(s, units, cdf, clustered.weighted_mean(np.abs), n_boot, seed, ("scale",)) if gof else NO_KS
    out = {
        "n": int(len(s)),
        "units": int(m["units"]),
        "mean": m["mean"],
        "mean_se": m["se"],
        "mean_ci": [float(c) for c in m["ci"]],
        "b": float(np.mean(np.abs(s))),
        "mad_sd": ratio,
        "mad_sd_se": se,
        "mad_sd_ci": [lo, hi],
        "mad_sd_laplace": LAPLACE_MAD_SD,
        "mad_sd_normal": NORMAL_MAD_SD,
        "normal_excluded": bool(np.isfinite(hi) and not covers([lo, hi], NORMAL_MAD_SD)),
        "ks_statistic": ks["ks_statistic"],
        "ks_pvalue": ks["ks_pvalue"],
        "ks_method": ks["ks_pvalue_method"],
    }
    checks = {
        "mean": covers(out["mean_ci"], 0.0),
        "MAD/SD": covers(out["mad_sd_ci"], LAPLACE_MAD_SD),
        "KS": not out["ks_pvalue"] < 1 - level,
    }
    return out | verdict(checks)


def verdict(checks):
    """{"holds", "fails_in"} from {check: passed} (holds None when no check could be made)."""
    failed = [k for k, ok in checks.items() if not ok]
    return {"holds": not failed, "fails_in": failed}


def ccdf_band(x, units, level=0.95, n_boot=1000, seed=0, grid=CCDF_GRID):
    """(CCDF, low, high) of x on grid: P(X > t) and its interval resampled over the units
    (estimate ± t_{U−1} SE, clipped to [0, 1]; NaN with fewer than 2 units)."""
    x = np.asarray(x, float)
    u, U = clustered.labels(units)
    above = (x[:, None] > grid[None, :]).astype(float)  # (n, G)
    est = above.mean(0)

    def stat(W):
        w = W[:, u]
        return (w @ above) / w.sum(1, keepdims=True)

    boot = unit_bootstrap(stat, U, n_boot, level, seed, batched=True)
    if boot is None:
        return est, np.full_like(est, np.nan), np.full_like(est, np.nan)
    return est, np.clip(boot[0], 0.0, 1.0), np.clip(boot[1], 0.0, 1.0)
