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
  for a normal law; the delete-one-unit jackknife's bias-corrected estimate ± t_{U−1} SE
  (mad_sd_jackknife);
* the KS distance to the Laplace law of location 0 and fitted diversity b = mean |shear|, its null
  as above.
A law "holds" where every interval covers its value and the KS test does not reject at 1 − level;
`fails_in` names what does not. Calibration: tests/test_calibration_bands.py.

Memory: every resampled statistic is computed from per-unit sums (UnitSums: counts, Σx, Σ log x,
Σ|x|, and per-unit ECDF counts on a grid), so a bootstrap costs O(resamples × units) and
O(units × grid), never O(resamples × grains): at the study's 5 324 packings of ~100 band grains the
per-grain weight matrices of clustered.gamma_fit and clustered.ks_pvalue (250 resamples × 5·10⁵
grains a batch, several such arrays at once) would pass 4 GiB. The numbers equal theirs (the KS
test's, up to MAX_GRID values: tests/test_band_samples.py)."""

import numpy as np
from scipy import stats

from granular.stats import clustered
from granular.stats.correlation import unit_bootstrap

MAX_GRID = 4096  # the KS statistic's evaluation points: every value up to this many, else quantiles

LAPLACE_MAD_SD = 1.0 / np.sqrt(2.0)
NORMAL_MAD_SD = float(np.sqrt(2.0 / np.pi))
NO_KS = {"ks_statistic": float("nan"), "ks_pvalue": float("nan"), "ks_pvalue_method": "not computed"}
CCDF_GRID = np.linspace(0.0, 6.0, 61)  # the normalised value (or |shear|/b) of the figure's CCDFs


def exp_below(below):
    """P(X < below) of Exp(1)."""
    return float(-np.expm1(-below))


def covers(ci, value):
    return bool(np.all(np.isfinite(ci)) and ci[0] <= value <= ci[1])


class UnitSums:
    """Per-unit sums of the values x with their units: n (U,), Σx, Σ|x|, Σ log x over x > 0 and the
    count of x > 0, and the ECDF counts of every unit on the evaluation grid (ks_grid)."""

    def __init__(self, x, units):
        self.x = np.asarray(x, float)
        self.u, self.U = clustered.labels(units)
        count = lambda w: np.bincount(self.u, w, self.U)  # noqa: E731
        self.n = count(None).astype(float)
        self.sum, self.abs = count(self.x), count(np.abs(self.x))
        pos = self.x > 0
        self.n_pos = count(pos.astype(float))
        self.sum_pos, self.sum_log = count(np.where(pos, self.x, 0.0)), count(np.log(np.where(pos, self.x, 1.0)))

    def ecdf_counts(self, grid):
        """(right, left) (U, G): per unit, the values ≤ grid[g] and < grid[g]."""
        G = len(grid)
        out = []
        for side in ("left", "right"):  # x ≤ t_g ⟺ searchsorted(grid, x, "left") ≤ g
            idx = np.searchsorted(grid, self.x, side)
            hist = np.bincount(self.u * (G + 1) + idx, minlength=self.U * (G + 1)).reshape(self.U, G + 1)
            out.append(np.cumsum(hist, 1)[:, :G].astype(float))
        return out[0], out[1]


def resample_counts(U, n_boot, seed):
    """(n_boot, U) unit counts of the bootstrap, drawn as clustered.ks_pvalue draws them."""
    rng = np.random.default_rng(seed)
    return np.stack([np.bincount(rng.integers(0, U, U), minlength=U) for _ in range(int(n_boot))]).astype(float)


def ks_grid(sums, cdf, fit, n_boot, seed):
    """(KS statistic, p-value) of clustered.ks_pvalue (the unit bootstrap of the KS process, the
    parameters refitted on each resample, D* scaled by √(U/(U − 1))) from per-unit sums: the
    statistic on the sorted values (MAX_GRID quantiles of them beyond MAX_GRID values); cdf(t (G,),
    params (R, k)) → (R, G); fit(counts (R, U), sums) → params (R, k). NaN p-value below 2 units."""
    xs = np.sort(sums.x)
    grid = xs if len(xs) <= MAX_GRID else np.quantile(xs, (np.arange(MAX_GRID) + 0.5) / MAX_GRID)
    right, left = sums.ecdf_counts(grid)
    one = np.ones((1, sums.U))
    F_hat = cdf(grid, fit(one, sums))[0]
    F_n, F_left = (one @ right)[0] / len(xs), (one @ left)[0] / len(xs)
    D = float(np.maximum(np.abs(F_n - F_hat), np.abs(F_left - F_hat)).max())
    if sums.U < 2:
        return D, float("nan")
    d_star = []
    for c in np.array_split(resample_counts(sums.U, n_boot, seed), max(1, int(n_boot) // 250)):
        total = (c @ sums.n)[:, None]
        shift = cdf(grid, fit(c, sums)) - F_hat
        d = np.maximum(np.abs(c @ right / total - F_n - shift), np.abs(c @ left / total - F_left - shift))
        d_star.append(d.max(1))
    d_star = np.concatenate(d_star) * np.sqrt(sums.U / (sums.U - 1))
    return D, float((1 + np.sum(d_star >= D)) / (1 + len(d_star)))


def ks_entry(sums, cdf, fit, n_boot, seed, fitted=""):
    D, p = ks_grid(sums, cdf, fit, n_boot, seed)
    refit = f"; refitted: {fitted}" if fitted else ""
    method = f"unit bootstrap of the KS process ({sums.U} units, {int(n_boot)} resamples{refit})"
    return {"ks_statistic": D, "ks_pvalue": p, "ks_pvalue_method": method}


def exponential_cdf(t, params):
    return stats.expon.cdf(t[None, :], scale=params[:, :1])


def ks_exponential(sums, mean, n_boot, seed):
    """KS entries against Exp(mean) (mean None: fitted, refitted on each resample)."""
    if mean is None:
        fit = lambda c, su: ((c @ su.sum) / (c @ su.n))[:, None]  # noqa: E731
        return ks_entry(sums, exponential_cdf, fit, n_boot, seed, "scale")
    fixed = lambda c, su: np.full((len(c), 1), float(mean))  # noqa: E731
    return ks_entry(sums, exponential_cdf, fixed, n_boot, seed)


def gamma_shapes(c, sums):
    """Gamma MLE shape k of the positive values under unit counts c (R, U) (clustered.gamma_mle's
    numbers from the unit sums)."""
    n = c @ sums.n_pos
    return clustered.gamma_shape(np.log((c @ sums.sum_pos) / n) - (c @ sums.sum_log) / n)


def gamma_interval(sums, level, n_boot, seed):
    """(k, SE, interval) of clustered.gamma_fit over units: the MLE, the SE bootstrapped over the
    units and the estimate ± t_{U−1} SE (NaN below 2 units)."""
    k = float(gamma_shapes(np.ones((1, sums.U)), sums)[0])
    boot = unit_bootstrap(lambda c: gamma_shapes(c, sums)[:, None], sums.U, n_boot, level, seed, batched=True)
    if boot is None:
        return k, float("nan"), [float("nan")] * 2
    return k, float(boot[2][0]), [float(boot[0][0]), float(boot[1][0])]


def mean_entry(m):
    """The sample's size and units and its mean's keys, from clustered.mean's result."""
    return {
        "n": int(m["n"]),
        "units": int(m["units"]),
        "mean": m["mean"],
        "mean_se": m["se"],
        "mean_ci": [float(c) for c in m["ci"]],
    }


def normal_tests(x, units, level=0.95, n_boot=1000, seed=0, below=0.1, gof=True):
    """The normal component's tests (module docstring) of the values x (n,) with their units
    (gof False: no KS test, its keys NaN)."""
    x = np.asarray(x, float)
    sums = UnitSums(x, units)
    m = clustered.mean(x, units, level)
    p = clustered.mean((x < below).astype(float), units, level)
    k, k_se, k_ci = gamma_interval(sums, level, n_boot, seed)
    ks = ks_exponential(sums, 1.0, n_boot, seed) if gof else NO_KS
    ks_fit = ks_exponential(sums, None, n_boot, seed) if gof else NO_KS
    out = mean_entry(m) | {
        "shape": k,
        "shape_se": k_se,
        "shape_ci": k_ci,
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
    return out | verdict(checks, out["units"])


def abs_deviation_sums(sorted_s, prefix, c):
    """Σ_i |s_i − c| over the whole sample for each c (sorted values and their prefix sums)."""
    k = np.searchsorted(sorted_s, c)
    return c * k - prefix[k] + (prefix[-1] - prefix[k]) - c * (len(sorted_s) - k)


def mad_sd_jackknife(s, units):
    """(MAD/SD, its delete-one-unit jackknife: bias-corrected estimate, SE): MAD the mean absolute
    deviation about the mean. θ_(−u) of each unit left out exactly, from the sorted values' prefix
    sums and the unit's own values (O(n log n), no (U, n) array); U θ̂ − (U − 1) mean θ_(−u) and
    √((U − 1)/U Σ (θ_(−u) − mean)²) (NaN SE below 2 units). The unit bootstrap's estimate ± t SE
    covered 89–90 % over 8 packings of 40 grains (its estimate biased up by 0.27 SE); this one 93 %
    (tests/test_calibration_bands.py)."""
    s = np.asarray(s, float)
    u, U = clustered.labels(units)
    n = len(s)
    order = np.sort(s)
    prefix = np.concatenate([[0.0], np.cumsum(order)])
    m = s.mean()
    theta = float(abs_deviation_sums(order, prefix, np.array([m]))[0] / n / s.std())
    if U < 2:
        return theta, theta, float("nan")
    n_u, sum_u, sq_u = (np.bincount(u, w, U) for w in (None, s, s * s))
    rest = n - n_u
    m_loo = (s.sum() - sum_u) / rest
    var_loo = (np.sum(s * s) - sq_u) / rest - m_loo**2
    own = np.bincount(u, np.abs(s - m_loo[u]), U)  # the left-out unit's part of Σ|s − m_(−u)|
    mad_loo = (abs_deviation_sums(order, prefix, m_loo) - own) / rest
    loo = mad_loo / np.sqrt(var_loo)
    est = float(U * theta - (U - 1) * loo.mean())
    return theta, est, float(np.sqrt((U - 1) / U * np.sum((loo - loo.mean()) ** 2)))


def laplace_cdf(t, params):
    return stats.laplace.cdf(t[None, :], loc=0.0, scale=params[:, :1])


def shear_tests(s, units, level=0.95, n_boot=1000, seed=0, gof=True):
    """The shear's tests (module docstring) of the values s (n,) with their units (gof: as
    normal_tests)."""
    s = np.asarray(s, float)
    m = clustered.mean(s, units, level)
    plain, ratio, se = mad_sd_jackknife(s, units)
    half = clustered.t_quantile(level, m["units"]) * se
    lo, hi = ratio - half, ratio + half
    fit = lambda c, su: ((c @ su.abs) / (c @ su.n))[:, None]  # noqa: E731
    ks = ks_entry(UnitSums(s, units), laplace_cdf, fit, n_boot, seed, "scale") if gof else NO_KS
    out = mean_entry(m) | {
        "b": float(np.mean(np.abs(s))),
        "mad_sd": ratio,
        "mad_sd_plain": plain,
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
    return out | verdict(checks, out["units"])


def verdict(checks, units):
    """{"holds", "fails_in"} from {check: passed}; with fewer than 2 units no interval exists:
    holds None and fails_in names why."""
    if units < 2:
        return {"holds": None, "fails_in": [f"untested: {units} resampling unit"]}
    failed = [k for k, ok in checks.items() if not ok]
    return {"holds": not failed, "fails_in": failed}


def ccdf_band(x, units, level=0.95, n_boot=1000, seed=0, grid=CCDF_GRID):
    """(CCDF, low, high) of x on grid: P(X > t) and its interval resampled over the units
    (estimate ± t_{U−1} SE, clipped to [0, 1]; NaN with fewer than 2 units)."""
    sums = UnitSums(x, units)
    right = sums.ecdf_counts(np.asarray(grid, float))[0]
    above = sums.n[:, None] - right  # (U, G): per unit, the values > t
    est = above.sum(0) / sums.n.sum()
    boot = unit_bootstrap(lambda c: (c @ above) / (c @ sums.n)[:, None], sums.U, n_boot, level, seed, batched=True)
    if boot is None:
        return est, np.full_like(est, np.nan), np.full_like(est, np.nan)
    return est, np.clip(boot[0], 0.0, 1.0), np.clip(boot[1], 0.0, 1.0)
