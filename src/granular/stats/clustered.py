"""Errors of a sample whose draws come in correlated units (sample_stats' functions with `units`,
which call this module; it calls none of them).

Two of the analysis' samples are not independent draws: the packing sample (~280 grains of ONE
packing, which share force chains; units: blocks of adjacent grains, correlation.sample_units) and a
pooled point + mirror pair (two cells of each packing; units: the packings). Every error here is
computed over the U units, taken as independent draws, with Student's t at U − 1 degrees of freedom:

* means (a component's sample mean, a Laplace diversity E|x − loc|, a paired difference) have the
  cluster-robust closed form Var(x̄) = U/(U − 1) Σ_u (S_u − n_u x̄)² / n² (S_u, n_u: the sum and the
  count of unit u), exact for units of equal size (the pair: the SD of the packings' pair means / √M)
  and the limit of the unit bootstrap (correlation.unit_bootstrap) otherwise;
* the Laplace location (the median) has the interval of the sign test with the cluster-robust
  variance Σ_u (Σ_{i∈u} sign(x_i − m))², inverted against z (median_interval);
* the Gamma fit is bootstrapped over the units (unit_bootstrap: SE and the estimate ± t_{U−1} SE; for
  a pair the Fisher information's, which calibrates there), the mean tensor's rotation has Fieller's
  interval with the cluster-robust variance (rotation_interval);
* the KS p-values come from the unit bootstrap of the KS process F_n − F_θ̂ (ks_pvalue), whose null
  distribution sees the units' correlation, where the plain KS and the parametric bootstrap of
  sample_stats take the draws as independent; for units of a few samples each (a pair: two), whose
  count is too small for that bootstrap, from the sub-samples of independent draws (the points, the
  mirrors) tested apart and combined by Bonferroni (split_ks).

units: the unit of every sample (any integer labels); empty units do not count.
"""

import numpy as np
from scipy import special, stats

from granular.physics.continuum import symmetrise
from granular.stats.correlation import unit_bootstrap


def labels(units):
    """(units relabelled 0..U − 1, U) of the units present."""
    ids, inverse = np.unique(np.asarray(units, int), return_inverse=True)
    return inverse.ravel(), len(ids)


def t_quantile(level, n_units):
    """Student's t quantile of a two-sided `level` interval over n_units units (NaN below 2)."""
    return float(stats.t.ppf(0.5 + level / 2, n_units - 1)) if n_units > 1 else float("nan")


def mean_covariance(values, units):
    """(means (k,), cluster-robust covariance (k, k) of the means) of the rows of values (k, n)."""
    v = np.atleast_2d(np.asarray(values, float))
    u, U = labels(units)
    n = v.shape[1]
    means = v.mean(1)
    dev = np.stack([np.bincount(u, row, U) for row in v]) - np.bincount(u, minlength=U)[None, :] * means[:, None]
    cov = dev @ dev.T / n**2 * (U / (U - 1)) if U > 1 else np.full((len(v), len(v)), np.nan)
    return means, cov


def log_scale_interval(m, se, n_units, level=0.95):
    """[m·exp(−t·SE/m), m·exp(t·SE/m)], t at n_units − 1: the interval of a positive mean on the log
    scale (NaN when m is not positive)."""
    factor = np.exp(t_quantile(level, n_units) * se / m) if m > 0 else np.nan
    return [float(m / factor), float(m * factor)]


def mean(x, units, level=0.95):
    """sample_stats.sample_mean's keys with the SE and the t interval over the units."""
    (m,), cov = mean_covariance([x], units)
    U = labels(units)[1]
    se = float(np.sqrt(cov[0, 0]))
    half = t_quantile(level, U) * se
    sd = float(np.std(x, ddof=1)) if len(x) > 1 else float("nan")
    return {"n": len(x), "mean": float(m), "sd": sd, "se": se, "ci": [m - half, m + half], "units": U}


def mean_test(d, units, level=0.95):
    """sample_stats.mean_difference_test's keys for clustered differences: t = d̄ / SE over the
    units, U − 1 degrees of freedom (for the pair, the t test of the packings' pair means)."""
    m = mean(d, units, level)
    U = m["units"]
    out = {
        "n": int(m["n"]),
        "mean_difference": m["mean"],
        "se_difference": m["se"],
        "t": float("nan"),
        "df": int(max(U - 1, 0)),
        "pvalue": float("nan"),
        "size": round(1.0 - level, 12),
        "pass": None,
        "resampled": f"{U} units",
    }
    if U > 1 and m["se"] > 0:
        t = m["mean"] / m["se"]
        p = float(2 * stats.t.sf(abs(t), U - 1))
        out.update(t=float(t), pvalue=p, **{"pass": bool(p >= 1 - level)})
    return out


def median_interval(x, units, level=0.95):
    """Interval of the median: the sample values m where the clustered sign statistic
    |Σ sign(x_i − m)| / √(Σ_u (Σ_{i∈u} sign(x_i − m))²) is within the normal quantile z (its
    inversion; for single-sample units it is the sign test's normal approximation). NaN when no value
    qualifies. The score's variance is taken at each candidate m, under its null, not estimated
    around the estimate, so z and not t_{U−1} is its reference: with t the band's interval (U = 11)
    covered 98.5 %, with z 95 % (pairs of M = 8, 16: 92 %, 94 %; tests/test_calibration_clusters.py)."""
    x = np.asarray(x, float)
    u, U = labels(units)
    m = np.sort(x)
    sign = np.sign(x[None, :] - m[:, None])  # (candidates, samples)
    per_unit = np.stack([np.bincount(u, row, U) for row in sign])
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.abs(sign.sum(1)) / np.sqrt((per_unit**2).sum(1))
    inside = np.flatnonzero(np.nan_to_num(z, nan=0.0) <= stats.norm.ppf(0.5 + level / 2))
    if U < 2 or len(inside) == 0:
        return [float("nan"), float("nan")]
    return [float(m[inside[0]]), float(m[inside[-1]])]


def weighted_median(x, w):
    """Median of x under each row of weights w (R, n): the first sorted value whose cumulative
    weight reaches half the total."""
    order = np.argsort(x)
    cum = np.cumsum(w[:, order], axis=1)
    k = np.argmax(cum >= 0.5 * cum[:, -1:], axis=1)
    return np.asarray(x, float)[order][k]


# ---------------------------------------------------------------------------------------------- #
# bootstraps over units
# ---------------------------------------------------------------------------------------------- #
def gamma_shape(s, iterations=30):
    """The Gamma MLE's shape k from s = log(mean x) − mean(log x) (any array): Newton on
    log k − ψ(k) = s from Minka's start."""
    s = np.asarray(s, float)
    k = (3 - s + np.sqrt((s - 3) ** 2 + 24 * s)) / (12 * s)
    for _ in range(iterations):
        k = np.maximum(k - (np.log(k) - special.digamma(k) - s) / (1 / k - special.polygamma(1, k)), 1e-8)
    return k


def gamma_mle(x, w, iterations=30):
    """Gamma (loc 0) MLE (shape, scale) of the positive x under each row of weights w (R, n), rows
    at once (gamma_shape)."""
    w = w / w.sum(1, keepdims=True)
    m = w @ x
    k = gamma_shape(np.log(m) - w @ np.log(x), iterations)
    return k, m / k


def gamma_fit(x, units, level=0.95, n_boot=1000, seed=0):
    """sample_stats.gamma_fit's keys for the positive x with their SEs bootstrapped over the units
    and shape_ci the estimate ± t_{U−1} SE. For units of a few samples each (a pooled pair,
    rank_split) this bootstrap overstates the errors, and sample_stats.gamma_fit takes the samples'
    own errors instead."""
    x = np.asarray(x, float)
    keep = x > 0
    x, (u, U) = x[keep], labels(np.asarray(units)[keep])
    k, theta = (float(v[0]) for v in gamma_mle(x, np.ones((1, len(x)))))
    boot = unit_bootstrap(lambda W: np.stack(gamma_mle(x, W[:, u]), 1), U, n_boot, level, seed, batched=True)
    lo, hi, se = boot if boot else ([np.nan] * 2, [np.nan] * 2, [np.nan] * 2)
    return {
        "shape": k,
        "shape_se": float(se[0]),
        "shape_ci": [float(lo[0]), float(hi[0])],
        "scale": theta,
        "scale_se": float(se[1]),
        "n": int(len(x)),
        "resampled": f"{U} units",
    }


ROTATION_GRID = np.radians(np.linspace(-90.0, 90.0, 3601))  # rotation_interval's candidates: 0.05° apart


def rotation_interval(T, units, level=0.95):
    """(θ, low, high) in radians: the rotation θ of the mean tensor of T (n, 2, 2) and Fieller's interval
    for it, the angles whose frame's mean shear is not significantly ≠ 0.

    θ = ½ atan2(v̄, ū) of the means of u_i = S₁₁ − S₀₀ and v_i = −2 S₀₁ (continuum.rotation_angle), so
    in the frame of a candidate φ/2 the mean shear is proportional to w(φ) = ū sin φ − v̄ cos φ, linear
    in the tensors. The interval keeps the candidates where the t test of w = 0 does not reject,
    w(φ)² ≤ t²_{U−1} Var(w(φ)) with the cluster-robust variance over the units (mean_covariance; for
    independent draws every sample its own unit), on a grid 0.05° apart: the connected set around θ.
    It reaches θ ± 90° (every angle: the interval is [θ − 90°, θ + 90°]) when the mean tensor's deviator
    (ū, v̄) is not itself significant, the case where θ's delta-method SE (a ratio's, heavy-tailed) was
    1.15–1.44 of its spread and the bootstrap interval covered 87 % over 8 exponential cells. This one
    covered 94–95.5 % over 8 and 16 cells or pairs and the band's 11 blocks
    (tests/test_calibration_clusters.py). Fieller, J. R. Stat. Soc. B 16, 175 (1954)."""
    S = symmetrise(np.asarray(T, float))
    (u, v), cov = mean_covariance([S[:, 1, 1] - S[:, 0, 0], -2.0 * S[:, 0, 1]], units)
    theta = float(0.5 * np.arctan2(v, u))
    n_units = labels(units)[1]
    if n_units < 2:
        return theta, float("nan"), float("nan")
    phi = 2.0 * (theta + ROTATION_GRID)
    a, b = np.sin(phi), -np.cos(phi)
    w = a * u + b * v
    var = cov[0, 0] * a**2 + 2.0 * cov[0, 1] * a * b + cov[1, 1] * b**2
    accepted = w**2 <= t_quantile(level, n_units) ** 2 * var
    mid = len(ROTATION_GRID) // 2
    rejected_below = np.flatnonzero(~accepted[:mid])
    rejected_above = np.flatnonzero(~accepted[mid:])
    lo = ROTATION_GRID[rejected_below[-1] + 1] if len(rejected_below) else -np.pi / 2
    hi = ROTATION_GRID[mid + rejected_above[0] - 1] if len(rejected_above) else np.pi / 2
    return theta, float(theta + lo), float(theta + hi)


def ks_distances(xs, F_n, F_n_left, F):
    """KS distance sup |F_n − F| of sorted values from the ECDF's values at and just below each
    value and the model's F there (rows at once)."""
    return np.maximum(np.abs(F_n - F), np.abs(F_n_left - F)).max(-1)


def ks_pvalue(x, units, cdf, fit, n_boot=1000, seed=0):
    """(KS statistic, p-value, U): the statistic D = sup |F_n − F(·; fit(x))| against the unit
    bootstrap of the KS process, D* = sup |F*_n − F(·; fit*) − (F_n − F(·; fit(x)))| over resamples of
    the units (the parameters refitted on each: Babu & Rao 2004, J. Multivar. Anal. 91, 275, here
    over units), scaled by √(U/(U − 1)) as unit_bootstrap's SEs; p = (1 + #{D* ≥ D})/(1 + R).
    cdf(xs, params (R, k)) → (R, n); fit(xs, w (R, n)) → params (R, k), fixed ones included."""
    order = np.argsort(x)
    xs = np.asarray(x, float)[order]
    u, U = labels(np.asarray(units)[order])
    one = np.ones((1, len(xs)))
    F_hat = cdf(xs, fit(xs, one))[0]
    F_n, F_left = np.arange(1, len(xs) + 1) / len(xs), np.arange(len(xs)) / len(xs)
    D = float(ks_distances(xs, F_n, F_left, F_hat))

    def stat(W):
        w = W[:, u]
        cum = np.cumsum(w, 1) / w.sum(1, keepdims=True)
        shift = cdf(xs, fit(xs, w)) - F_hat
        return ks_distances(xs, cum - F_n, cum - w / w.sum(1, keepdims=True) - F_left, shift)[:, None]

    if U < 2:
        return D, float("nan"), U
    rng = np.random.default_rng(seed)
    counts = np.stack([np.bincount(rng.integers(0, U, U), minlength=U) for _ in range(int(n_boot))]).astype(float)
    d_star = np.concatenate([stat(counts[i : i + 250])[:, 0] for i in range(0, len(counts), 250)])
    d_star *= np.sqrt(U / (U - 1))
    return D, float((1 + np.sum(d_star >= D)) / (1 + len(d_star))), U


# ---------------------------------------------------------------------------------------------- #
# the distribution fits' errors (sample_stats.exponential_analysis, laplace_analysis with units)
# ---------------------------------------------------------------------------------------------- #
def ks_entry(x, units, cdf, fit, n_boot, seed, fitted=(), note=""):
    """The KS keys of a fit (ks_statistic, ks_pvalue, ks_pvalue_method) from ks_pvalue, `note`
    appended to the method; with n_boot = 0 the plain kstest's p-value (cdf at fit(x)), marked as
    not calibrated for units."""
    if not n_boot:
        params = fit(np.sort(x), np.ones((1, len(x))))[0]
        res = stats.kstest(x, lambda v: cdf(np.asarray(v, float), params[None, :])[0])
        method = "kstest (draws taken as independent: not calibrated for clustered samples)"
        return {"ks_statistic": float(res.statistic), "ks_pvalue": float(res.pvalue), "ks_pvalue_method": method}
    D, p, U = ks_pvalue(x, units, cdf, fit, n_boot, seed)
    refit = f"; refitted: {', '.join(fitted)}" if fitted else ""
    method = f"unit bootstrap of the KS process ({U} units, {int(n_boot)} resamples{refit}){note}"
    return {"ks_statistic": D, "ks_pvalue": p, "ks_pvalue_method": method}


def weighted_mean(v):
    """fit function (ks_pvalue) of the weighted mean of v (n,) under each row of w, as (R, 1)."""
    return lambda xs, w: ((w @ v(xs)) / w.sum(1))[:, None]


def exponential_errors(out, x, units, predicted_mean, level, n_boot, seed, split_fits=None):
    """exponential_analysis' errors over the units, in place: the fitted mean's SE and interval
    (mean; the interval on the log scale, x̄·exp(±t_{U−1} SE/x̄), multiplicative as the exact χ²
    one of independent draws is: the t interval covered 88 % at M = 8 on a pair's skewed sample),
    predicted_in_ci, and both KS p-values: ks_entry, or for units of a few samples each split_ks of
    `split_fits`, exponential_analysis of each rank_split sub-sample (independent draws)."""
    m = mean(x, units, level)
    ci = log_scale_interval(m["mean"], m["se"], m["units"], level)
    out["fitted"].update(scale_se=m["se"], scale_ci=ci)
    out["predicted_in_ci"] = bool(ci[0] <= predicted_mean <= ci[1])
    out["resampled"] = f"{m['units']} units"
    if split_fits is not None:
        for which in ("predicted", "fitted"):
            out[which].update(split_ks([s[which] for s in split_fits], split_fits[0]["n"]))
        return out

    def cdf(xs, params):
        return stats.expon.cdf(xs[None, :], scale=params[:, :1])

    if predicted_mean > 0:
        fixed = lambda xs, w: np.full((len(w), 1), float(predicted_mean))  # noqa: E731
        out["predicted"].update(ks_entry(x, units, cdf, fixed, n_boot, seed))
    out["fitted"].update(ks_entry(x, units, cdf, weighted_mean(lambda xs: xs), n_boot, seed, ("scale",)))
    return out


# measured in tests/test_calibration_clusters.py (the median refitted on each resample jumps)
LAPLACE_FIT_NOTE = "; conservative: type-I error 0.5–2 % at 5 % on clustered Laplace samples"


def laplace_errors(out, x, units, predicted_loc, level, n_boot, seed, split_fits=None):
    """laplace_analysis' errors over the units, in place: the diversities' SEs and t intervals
    (mean of |x − loc|), the location's interval (median_interval) and the KS p-values: ks_entry, or
    for units of a few samples each split_ks of `split_fits`, laplace_analysis of each rank_split
    sub-sample (independent draws)."""
    pred, fitted = out["predicted"], out["fitted"]
    b = mean(np.abs(x - predicted_loc), units, level)
    s = mean(np.abs(x - fitted["loc"]), units, level)
    pred.update(scale_se=b["se"], scale_ci=[float(c) for c in b["ci"]])
    fitted.update(scale_se=s["se"], scale_ci=[float(c) for c in s["ci"]], loc_ci=median_interval(x, units, level))
    lo, hi = fitted["loc_ci"]
    out["predicted_loc_in_ci"] = bool(lo <= predicted_loc <= hi) if np.isfinite([lo, hi]).all() else None
    out["resampled"] = f"{b['units']} units"

    def cdf(xs, params):
        return stats.laplace.cdf(xs[None, :], loc=params[:, :1], scale=params[:, 1:])

    def known_loc(xs, w):
        return np.hstack(
            [np.full((len(w), 1), float(predicted_loc)), weighted_mean(lambda v: np.abs(v - predicted_loc))(xs, w)]
        )

    def both(xs, w):
        loc = weighted_median(xs, w)[:, None]
        return np.hstack([loc, (w * np.abs(xs[None, :] - loc)).sum(1, keepdims=True) / w.sum(1, keepdims=True)])

    if split_fits is not None:
        pred.update(split_ks([s["predicted"] for s in split_fits], split_fits[0]["n"]))
        fitted.update(split_ks([s["fitted"] for s in split_fits], split_fits[0]["n"]))
        return out
    pred.update(ks_entry(x, units, cdf, known_loc, n_boot, seed, ("scale",)))
    fitted.update(ks_entry(x, units, cdf, both, n_boot, seed, ("loc", "scale"), LAPLACE_FIT_NOTE))
    return out


# ---------------------------------------------------------------------------------------------- #
# units of a few samples each (a pooled pair): the KS test split by the samples' rank in their unit
# ---------------------------------------------------------------------------------------------- #
MAX_SPLIT = 4  # units of at most this many samples each, all of one size, are split (split_ks)


def rank_split(units):
    """Index arrays of the sub-samples by rank in their unit (the first sample of every unit, the
    second, ...) when every unit holds the same k ≤ MAX_SPLIT samples (a pooled pair: each packing's
    point and mirror, k = 2); None otherwise. Inside one sub-sample the draws are independent."""
    u, U = labels(units)
    counts = np.bincount(u, minlength=U)
    k = int(counts[0]) if U else 0
    if U < 2 or not (2 <= k <= MAX_SPLIT and np.all(counts == k)):
        return None
    rank = np.empty(len(u), int)
    rank[np.argsort(u, kind="stable")] = np.tile(np.arange(k), U)
    return [np.flatnonzero(rank == j) for j in range(k)]


def split_ks(fits, n_each):
    """One KS entry from the k sub-samples' own (independent-draw) KS entries: the largest statistic,
    and the Bonferroni p-value min(1, k·min p_j), valid at any correlation between the sub-samples
    (a packing's point and mirror share its chains) and conservative. The unit bootstrap of the KS
    process, at U = 8 packings, rejected a true exponential 9.5 % of the time at 5 %
    (tests/test_calibration_clusters.py)."""
    fits = [f for f in fits if "ks_pvalue" in f]
    if not fits:
        return {}
    k = len(fits)
    p = min(1.0, k * min(f["ks_pvalue"] for f in fits))
    method = (
        f"Bonferroni over the {k} cells of each packing, each {n_each} independent draws: {fits[0]['ks_pvalue_method']}"
    )
    return {"ks_statistic": max(f["ks_statistic"] for f in fits), "ks_pvalue": float(p), "ks_pvalue_method": method}
