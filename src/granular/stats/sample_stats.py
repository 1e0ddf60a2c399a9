"""Fits and tests of the stress samples (scipy.stats), see docs/science.md, "Statistics".

Every function takes plain arrays and returns JSON-ready dicts (floats, lists). Confidence level
`level` (default 0.95) everywhere.

Goodness of fit. "Predicted" means the parameters the hypothesis gives: an exponential with the
continuum mean (fully specified: scipy.stats.kstest, exact p-value), and a Laplace with the
continuum location (0 in principal axes) whose diversity b is not predicted by the continuum and is
estimated as b = E|Σ − loc|. "Fitted" means maximum-likelihood parameters. Whenever a parameter is
estimated from the same sample, the plain KS p-value is too large (Lilliefors); those p-values come
from scipy.stats.goodness_of_fit (parametric bootstrap of the KS statistic with the fit redone on
each synthetic sample, `n_mc` samples, seeded). `n_mc = 0` falls back to the plain kstest value.
"""

import numpy as np
from scipy import special, stats

from granular.stats import clustered


def _clean(x):
    x = np.asarray(x, float).ravel()
    return x[np.isfinite(x)]


def _clean_units(x, units):
    """(finite values of x, their units) for a sample with units (clustered.py)."""
    x = np.asarray(x, float).ravel()
    keep = np.isfinite(x)
    return x[keep], np.asarray(units, int).ravel()[keep]


def _z(level):
    return stats.norm.ppf(0.5 + level / 2)


def mean_and_spread(values, se=None):
    """(mean, sd) of the finite values; with `se` (each value's own standard error, e.g. of a fit),
    the sd also carries their mean square: sqrt(var + mean(se²)). NaN, NaN for no finite value."""
    v = _clean(values)
    if len(v) == 0:
        return float("nan"), float("nan")
    var = np.var(v, ddof=1) if len(v) > 1 else 0.0
    if se is not None:
        se = _clean(se)
        var += np.mean(se**2) if len(se) else 0.0
    return float(np.mean(v)), float(np.sqrt(var))


def sample_mean(x, level=0.95, units=None):
    """Sample mean with standard error sd/√n and its Student-t interval (n − 1 degrees of freedom:
    at M = 16 it is ~8 % wider than the normal one, which undercovers at small M). units (the unit of
    every sample): the SE and the t interval over the units instead (clustered.mean)."""
    if units is not None:
        return clustered.mean(*_clean_units(x, units), level)
    x = _clean(x)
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
        return clustered.mean_test(*_clean_units(d, units), level)
    d = _clean(d)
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


def _ks(x, dist, args, fitted_names=(), known=None, n_mc=0, seed=0):
    """KS statistic and p-value; Monte-Carlo corrected when parameters were fitted."""
    res = stats.kstest(x, dist.cdf, args=args)
    out = {"ks_statistic": float(res.statistic), "ks_pvalue": float(res.pvalue), "ks_pvalue_method": "kstest"}
    if fitted_names and n_mc:
        try:
            gof = stats.goodness_of_fit(
                dist,
                x,
                known_params=known or {},
                statistic="ks",
                n_mc_samples=int(n_mc),
                rng=np.random.default_rng(seed),
            )
        except ValueError as err:  # e.g. negative values under an exponential: no MLE
            out["ks_pvalue_method"] = f"kstest (no bootstrap: {type(err).__name__})"
            return out
        out.update(
            ks_statistic=float(gof.statistic),
            ks_pvalue=float(gof.pvalue),
            ks_pvalue_method=f"goodness_of_fit (parametric bootstrap, {int(n_mc)} samples; "
            f"fitted: {', '.join(fitted_names)})",
        )
    return out


def exponential_analysis(x, predicted_mean, level=0.95, n_mc=199, seed=0, units=None):
    """Normal component: exponential (loc 0). Fitted mean (MLE = sample mean) with its exact interval
    (2n x̄/μ ~ χ²(2n)), whether the predicted mean lies in it, and KS against the predicted and the
    fitted exponential. Negative values (possible from tangential forces) count as observations
    with CDF 0. units (the unit of every sample): the interval and the KS p-values over the units
    instead (clustered.exponential_errors; `n_mc` resamples of the units)."""
    if units is not None:
        x, units = _clean_units(x, units)
        out = exponential_analysis(x, predicted_mean, level, 0, seed)
        return clustered.exponential_errors(out, x, units, predicted_mean, level, n_mc, seed)
    x = _clean(x)
    n = len(x)
    mean = float(np.mean(x))
    q = [(1 + level) / 2, (1 - level) / 2]
    ci = [2 * n * mean / stats.chi2.ppf(qq, 2 * n) for qq in q]
    out = {
        "family": "exponential",
        "n": n,
        "n_negative": int(np.sum(x < 0)),
        "predicted": {"scale": float(predicted_mean)},
        "fitted": {"scale": mean, "scale_ci": [float(c) for c in ci]},
        "predicted_in_ci": bool(ci[0] <= predicted_mean <= ci[1]),
    }
    if predicted_mean > 0:
        out["predicted"].update(_ks(x, stats.expon, (0.0, predicted_mean)))
    else:
        out["predicted"].update(ks_statistic=float("nan"), ks_pvalue=float("nan"), ks_pvalue_method="none")
    out["fitted"].update(_ks(x, stats.expon, (0.0, mean), ("scale",), {"loc": 0.0}, n_mc, seed))
    return out


def laplace_scale_ci(b, n, level=0.95):
    """Interval for the Laplace diversity with known location: Σ|x − loc| ~ Gamma(n, b)."""
    return [float(n * b / stats.gamma.ppf((1 + level) / 2, n)), float(n * b / stats.gamma.ppf((1 - level) / 2, n))]


def median_ci(x, level=0.95):
    """Interval for the median (the Laplace location's MLE) from the order statistics: x_(k),
    x_(n+1−k) with k the largest rank whose interval covers with probability γ_k = 1 − 2 P(B ≤ k − 1)
    ≥ level (B ~ Binomial(n, ½)), interpolated towards the next pair x_(k+1), x_(n−k) (γ_{k+1} < level)
    with Hettmansperger and Sheather's (1986) weight λ = (n − k) I/(k + (n − 2k) I) on that pair,
    I = (γ_k − level)/(γ_k − γ_{k+1}): its coverage is the level for a symmetric law (the Laplace of the
    hypothesis), where the plain order statistics give γ_k (99.2 % at n = 8). The asymptotic median
    ± z·b/√n it replaced covered 85 % at n = 8 and 88 % at n = 16 (the M of an ensemble). NaN for
    n < 2 or when no rank reaches the level (n ≤ 5 at 95 %)."""
    x = np.sort(_clean(x))
    n = len(x)
    k = int(stats.binom.ppf((1 - level) / 2, n, 0.5)) if n else 0  # P(B ≤ k − 1) ≤ α/2 < P(B ≤ k)
    if n < 2 or k < 1 or stats.binom.cdf(k - 1, n, 0.5) > (1 - level) / 2:
        return [float("nan"), float("nan")]
    gamma_k, gamma_next = (1 - 2 * stats.binom.cdf(j - 1, n, 0.5) for j in (k, k + 1))
    if k + 1 > n - k or gamma_k <= level:  # no inner pair, or the level met exactly
        return [float(x[k - 1]), float(x[n - k])]
    share = (gamma_k - level) / (gamma_k - gamma_next)
    lam = (n - k) * share / (k + (n - 2 * k) * share)  # the inner pair's weight
    return [float((1 - lam) * x[k - 1] + lam * x[k]), float((1 - lam) * x[n - k] + lam * x[n - k - 1])]


def laplace_analysis(x, predicted_loc=0.0, level=0.95, n_mc=199, seed=0, units=None):
    """Shear component: Laplace. Predicted: loc = the continuum shear (0 in principal axes),
    b = E|Σ − loc| (its MLE given loc) with its exact interval. Fitted: MLE loc (median, with the
    interpolated order-statistic interval of median_ci) and scale (mean absolute deviation from the
    median). KS for both. units (the unit of every sample): the intervals and the KS p-values over the units
    instead (clustered.laplace_errors; `n_mc` resamples of the units)."""
    if units is not None:
        x, units = _clean_units(x, units)
        out = laplace_analysis(x, predicted_loc, level, 0, seed)
        return clustered.laplace_errors(out, x, units, predicted_loc, level, n_mc, seed)
    x = _clean(x)
    n = len(x)
    b = float(np.mean(np.abs(x - predicted_loc)))
    loc_f, scale_f = (float(v) for v in stats.laplace.fit(x))
    out = {
        "family": "laplace",
        "n": n,
        "predicted": {"loc": float(predicted_loc), "scale": b, "scale_ci": laplace_scale_ci(b, n, level)},
        "fitted": {
            "loc": loc_f,
            "loc_ci": median_ci(x, level),
            "scale": scale_f,
            "scale_ci": laplace_scale_ci(scale_f, n, level),
        },
    }
    lo, hi = out["fitted"]["loc_ci"]
    out["predicted_loc_in_ci"] = bool(lo <= predicted_loc <= hi) if np.isfinite([lo, hi]).all() else None
    out["predicted"].update(_ks(x, stats.laplace, (predicted_loc, b), ("scale",), {"loc": predicted_loc}, n_mc, seed))
    out["fitted"].update(_ks(x, stats.laplace, (loc_f, scale_f), ("loc", "scale"), None, n_mc, seed))
    return out


def gamma_fit(x, level=0.95, units=None, n_boot=1000, seed=0):
    """Gamma (loc 0) MLE with standard errors from the inverse Fisher information (per observation:
    I_kk = ψ'(k), I_kθ = 1/θ, I_θθ = k/θ²), and the shape's interval from a parametric bootstrap
    (gamma_shape_interval). units (the unit of every sample): SEs and interval bootstrapped over the
    units, `n_boot` resamples (clustered.gamma_fit).

    The Fisher SEs are asymptotic: calibrated at n = 400, 0.83–0.94 of the MLE's spread at n ≤ 16
    (0.75–0.90 over 8 and 16 cells), where the MLE is far from normal (at n = 8 its mean is 1.45 for a
    shape of 1). The report prints the shape alone, as a description."""
    if units is not None:
        return clustered.gamma_fit(*_clean_units(x, units), level, n_boot, seed)
    x = _clean(x)
    x = x[x > 0]
    k, _, theta = stats.gamma.fit(x, floc=0)
    info = len(x) * np.array([[special.polygamma(1, k), 1 / theta], [1 / theta, k / theta**2]])
    cov = np.linalg.inv(info)
    se_k, se_t = np.sqrt(np.diag(cov))
    return {
        "shape": float(k),
        "shape_se": float(se_k),
        "shape_ci": gamma_shape_interval(k, len(x), level, n_boot, seed),
        "scale": float(theta),
        "scale_se": float(se_t),
        "n": int(len(x)),
    }


def gamma_shape_interval(k, n, level=0.95, n_boot=1000, seed=0):
    """The Gamma shape's interval from n independent samples with the MLE k: k̂/k is nearly pivotal
    (its law depends little on k), so its quantiles are drawn by a parametric bootstrap at the
    nearly unbiased k̃ = (n − 3)/n·k + 2/(3n) (Anderson and Ray's correction of the MLE's bias):
    [k·q_lo(k̃/k*), k·q_hi(k̃/k*)] over `n_boot` samples of n Gamma(k̃) draws, k* their MLEs. Over
    800–1000 Gamma samples of shape 1 and 2.5 it covers 92–95 % at n = 8, 16 and 60, and over
    single cells and pairs of 8 and 16 packings, 92–96 % (the interval k ± z·SE_Fisher, before: 96–98 %,
    symmetric about a right-skewed MLE with an SE short of its spread; the basic bootstrap interval
    86–93 %; tests/test_sample_stats.py, tests/test_calibration_clusters.py).
    NaN with fewer than 4 samples or no bootstrap."""
    if n < 4 or n_boot < 1 or not np.isfinite(k):
        return [float("nan")] * 2
    rng = np.random.default_rng(seed)
    k_tilde = max((n - 3) / n * k + 2 / (3 * n), 1e-3)
    draws = rng.gamma(k_tilde, 1.0, (int(n_boot), n))
    k_star = clustered.gamma_shape(np.log(draws.mean(1)) - np.log(draws).mean(1))
    lo, hi = np.quantile(k_tilde / k_star, [0.5 - level / 2, 0.5 + level / 2])
    return [float(k * lo), float(k * hi)]


NORMAL_FAMILIES = ("exponential", "gamma", "gaussian")
SHEAR_FAMILIES = ("laplace", "gaussian")


def compare_families(x, kind):
    """Log-likelihood and AIC = 2k − 2 ln L of the candidate families, fitted by maximum likelihood.

    kind "normal": exponential (loc 0; k = 1), Gamma (loc 0, fitted shape; k = 2), Gaussian (k = 2),
    all on the strictly positive values (the support of the first two; the count dropped is
    reported), so that the likelihoods are of the same data. kind "shear": Laplace (k = 2) and
    Gaussian (k = 2) on all values. Returns {"families": {name: {params, loglik, aic, delta_aic}},
    "best": name, "n": n, "n_dropped": m}."""
    x = _clean(x)
    n_all = len(x)
    if kind == "normal":
        x = x[x > 0]
        fits = {
            "exponential": (stats.expon, stats.expon.fit(x, floc=0), 1),
            "gamma": (stats.gamma, stats.gamma.fit(x, floc=0), 2),
            "gaussian": (stats.norm, stats.norm.fit(x), 2),
        }
    elif kind == "shear":
        fits = {"laplace": (stats.laplace, stats.laplace.fit(x), 2), "gaussian": (stats.norm, stats.norm.fit(x), 2)}
    else:
        raise ValueError(f"kind must be 'normal' or 'shear', not {kind!r}")
    fam = {}
    for name, (dist, params, k) in fits.items():
        ll = float(np.sum(dist.logpdf(x, *params)))
        fam[name] = {"params": [float(p) for p in params], "n_params": k, "loglik": ll, "aic": 2 * k - 2 * ll}
    best = min(fam, key=lambda f: fam[f]["aic"])
    for f in fam.values():
        f["delta_aic"] = f["aic"] - fam[best]["aic"]
    return {"families": fam, "best": best, "n": int(len(x)), "n_dropped": int(n_all - len(x))}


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
