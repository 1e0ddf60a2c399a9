"""The hypothesised laws fitted to a sample and tested, see docs/science.md, "Statistics": the
exponential of a normal component, the Laplace of a shear component, the Gamma fit, and the
families compared by AIC.

Goodness of fit. "Predicted" means the parameters the hypothesis gives: an exponential with the
continuum mean (fully specified: scipy.stats.kstest, exact p-value), and a Laplace with the
continuum location (0 in principal axes) whose diversity b is not predicted by the continuum and is
estimated as b = E|Σ − loc|. "Fitted" means maximum-likelihood parameters. Whenever a parameter is
estimated from the same sample, the plain KS p-value is too large (Lilliefors); those p-values come
from scipy.stats.goodness_of_fit (parametric bootstrap of the KS statistic with the fit redone on
each synthetic sample, `n_mc` samples, seeded). `n_mc = 0` falls back to the plain kstest value.

With `units` (the unit of every sample) the errors are over the units (stats/clustered.py); for
units of a few samples each (a pooled pair, clustered.rank_split) the fits of each rank's
sub-sample, independent draws, are made here and handed to clustered, which combines their KS
p-values."""

import numpy as np
from scipy import special, stats

from granular.stats import clustered
from granular.stats.sample_stats.finite import finite, finite_with_units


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


def _over_units(analysis, errors, x, units, predicted, level, n_mc, seed):
    """A distribution fit (exponential_analysis, laplace_analysis) of a sample with units: the fit of
    its finite values with their errors over the units (errors: clustered.exponential_errors,
    laplace_errors, `n_mc` resamples of the units). For units of a few samples each (a pooled pair,
    clustered.rank_split) the KS p-values come from the fits of each rank's sub-sample, independent
    draws, made here and combined by clustered (split_ks)."""
    x, units = finite_with_units(x, units)
    out = analysis(x, predicted, level, 0, seed)
    parts = clustered.rank_split(units)
    split = None if parts is None else [analysis(x[i], predicted, level, n_mc, seed + j) for j, i in enumerate(parts)]
    return errors(out, x, units, predicted, level, n_mc, seed, split)


def exponential_analysis(x, predicted_mean, level=0.95, n_mc=199, seed=0, units=None):
    """Normal component: exponential (loc 0). Fitted mean (MLE = sample mean) with its exact interval
    (2n x̄/μ ~ χ²(2n)), whether the predicted mean lies in it, and KS against the predicted and the
    fitted exponential. Negative values (possible from tangential forces) count as observations
    with CDF 0. units (the unit of every sample): the interval and the KS p-values over the units
    instead (clustered.exponential_errors; `n_mc` resamples of the units)."""
    if units is not None:
        return _over_units(
            exponential_analysis, clustered.exponential_errors, x, units, predicted_mean, level, n_mc, seed
        )
    x = finite(x)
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
    x = np.sort(finite(x))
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
        return _over_units(laplace_analysis, clustered.laplace_errors, x, units, predicted_loc, level, n_mc, seed)
    x = finite(x)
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
        x, units = finite_with_units(x, units)
        if clustered.rank_split(units) is None:
            return clustered.gamma_fit(x, units, level, n_boot, seed)
        # units of a few samples each (a pooled pair): the samples' own errors, Fisher SEs and the
        # parametric bootstrap's interval: over M = 8 and 16 packings the Fisher SE was 0.92–0.96 of
        # the shape's spread and the bootstrap over the packings 1.75 and 1.13
        # (tests/test_calibration_clusters.py)
        fit = gamma_fit(x, level, n_boot=n_boot, seed=seed)
        return fit | {"resampled": f"{clustered.labels(units)[1]} units: the samples as independent draws"}
    x = finite(x)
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
    x = finite(x)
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
