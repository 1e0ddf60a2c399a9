"""The study's independence hypotheses, tested, and the buried frame as it really is.

The study treats the extensive stresses of different cells as independent, and the normal and shear
components at a point as independent (hypothesis iii). Its buried-frame application (application.py)
therefore averages 𝒩 independent draws. This module measures both assumptions on the per-grain data
(grains.nc) and the frame without them.

**The band** and its **normalisation**: stats/grain_bands.py.

**Correlation function.** Over the pairs (i, j) of grains of the same packing in the band whose
horizontal distance r = |x_i − x_j| falls in a bin of width `bin_width` (in D) up to `max_distance`:

    ρ(r) = Σ_pairs (u_i − ū)(u_j − ū) / (n_pairs · s²),   ū, s² the pooled mean and variance of u.

Along the band's grain order, ρ_k is the same for the pairs (i, i + k) of x-neighbours (lags in
grains, up to `max_lag`). Reported, in D:

* the **correlation length** ℓ and amplitude c of a fit ρ(r) = c exp(−r/ℓ), c in [0, 1] (scipy
  curve_fit over the bins with at least MIN_PAIRS pairs, each weighted by its pair count; c < 1 is
  the uncorrelated part of neighbouring cells; c → 0, where ℓ means nothing, when ρ turns negative
  right after the first bins);
* the **zero crossing** r₀, where ρ(r) first reaches 0;
* the **integral scale** ℓ_I = ∫₀^{max_distance} ρ(r) dr (model-free; c ℓ for an exponential
  kernel; negative lobes count);
* a **white-noise test**: χ² = Σ_b (ρ_b / SE_b)² over the bins against χ² with as many degrees of
  freedom ("correlated" when p < 1 − level).

**Effective number of independent cells** under a frame of width L_f = 𝒩 D touching 𝒩 adjacent
grains: the variance of the mean of 𝒩 values of a stationary sequence is f(𝒩)·s²/𝒩 = s²/N_eff with
the variance inflation

    f(𝒩) = 1 + 2 Σ_{k=1}^{min(𝒩−1, max_lag)} (1 − k/𝒩) ρ_k,   N_eff = 𝒩/f

(lags beyond max_lag taken as 0; an estimated f ≤ 0, from anticorrelation, means a variance below
what the lags resolve: N_eff = ∞). Its frame: the window mean of 𝒩 ratios, approximated by a Gamma
law with the measured mean μ and variance f s²/𝒩 (shape κ = 𝒩 μ²/(f s²)), gives the predicted
CV₉₅ = F⁻¹_Γ(κ, 1/κ)(q) − 1 (0 where f ≤ 0): the Erlang law when the grains are independent
exponentials (κ = 𝒩), larger when they are positively correlated (N_eff < 𝒩). The **design effect**
of the band's mean, deff = n SE²(ū)/s² from the bootstrap, is the same factor for the whole band.

**The frame measured** (studies/measured_frame.py) and **hypothesis (iii)** (stats/normal_shear.py)
have their own modules.

**Errors.** Bootstrap (scipy.stats.bootstrap, expanded percentile intervals at `level`, unit_bootstrap) over resampling
units: the packings when the band has at least `min_units` of them (an ensemble), else
consecutive blocks of `block` grains of the band (one wide packing: the packing sample), a block
being far longer than the correlation length. Sums over grains and pairs are additive over units,
so a resample re-weights per-unit sums. A window belongs to the unit of its first grain, and for
windows the blocks are max(block, 𝒩) grains long (so that one block's windows do not overlap the
next block's). Fewer than `min_units` units: no interval (NaN), the estimate is still given.
"""

import warnings

import numpy as np
from scipy import stats

from granular.stats.grain_bands import COMPONENTS
from granular.stats.sample_stats import expanded_level

NAN = float("nan")


# ---------------------------------------------------------------------------------------------- #
# resampling units
# ---------------------------------------------------------------------------------------------- #
def unit_ids(lengths, block, min_units):
    """Resampling unit of every grain: (list of arrays, one per packing, and the number of units).
    One unit per packing when at least min_units packings have grains; else consecutive blocks of
    `block` grains along each packing's band (a last block shorter than half a block joins the one
    before it)."""
    lengths = [int(n) for n in lengths]
    out, next_id = [], 0
    by_packing = sum(n > 0 for n in lengths) >= min_units
    for n in lengths:
        if n == 0:
            out.append(np.zeros(0, int))
            continue
        if by_packing:
            ids = np.zeros(n, int)
        else:
            k = max(1, int(round(n / block)))
            ids = np.minimum(np.arange(n) // block, k - 1)
        out.append(ids + next_id)
        next_id += int(ids.max()) + 1
    return out, next_id


def unit_bootstrap(statistic, n_units, n_resamples, level, seed):
    """scipy.stats.bootstrap over unit indices: (low, high, standard error) of the vector
    statistic(counts per unit); None with fewer than 2 units. The intervals are expanded percentile
    intervals (sample_stats.expanded_level) and the SE is the bootstrap's times √(U/(U − 1)): over
    U = 12 packings the plain percentile intervals of ρ(r), ρ_k, the integral scale, f(𝒩) and the
    frame's CV₉₅ covered 83–93 % (typically 88 %) at a stated 95 %, and the plain bootstrap SE was
    0.84–1.0 of the spread (100 synthetic ensembles, tests/test_calibration.py's field)."""
    if n_units < 2 or n_resamples < 1:
        return None
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        res = stats.bootstrap(
            (np.arange(n_units),),
            lambda idx: statistic(np.bincount(idx.astype(int), minlength=n_units)),
            vectorized=False,
            n_resamples=n_resamples,
            confidence_level=expanded_level(level, n_units),
            method="percentile",
            rng=np.random.default_rng(seed),
        )
    se = res.standard_error * np.sqrt(n_units / (n_units - 1))
    return res.confidence_interval.low, res.confidence_interval.high, se


# ---------------------------------------------------------------------------------------------- #
# pair sums, additive over units
# ---------------------------------------------------------------------------------------------- #
def pair_sums(bands, units, n_units, mean_diameter, bin_width, max_distance, max_lag):
    """Per-unit sums over grains and pairs of the residuals of COMPONENTS (module docstring).
    bands: list of packing_band dicts; units: unit_ids' arrays. Distances in D."""
    C, B, K = len(COMPONENTS), int(np.ceil(max_distance / bin_width - 1e-9)), int(max_lag)
    s = {
        "n": np.zeros(n_units),
        "su": np.zeros((C, n_units)),
        "suu": np.zeros((C, n_units)),
        "np_r": np.zeros((n_units, B)),
        "sp_r": np.zeros((C, n_units, B)),
        "ss_r": np.zeros((C, n_units, B)),
        "sd_r": np.zeros((n_units, B)),
        "np_k": np.zeros((n_units, K)),
        "sp_k": np.zeros((C, n_units, K)),
        "ss_k": np.zeros((C, n_units, K)),
        "sd_k": np.zeros((n_units, K)),
    }
    for band, uid in zip(bands, units, strict=True):
        x = band["x"] / mean_diameter
        n = len(x)
        if n == 0:
            continue
        u = np.stack([band["residual"][c] for c in COMPONENTS])
        np.add.at(s["n"], uid, 1.0)
        for ci in range(C):
            np.add.at(s["su"][ci], uid, u[ci])
            np.add.at(s["suu"][ci], uid, u[ci] ** 2)
        for k in range(1, n):
            dx = x[k:] - x[:-k]
            if k > K and dx.min() >= max_distance:
                break
            prod, tot, left = u[:, :-k] * u[:, k:], u[:, :-k] + u[:, k:], uid[:-k]
            near = dx < max_distance
            if near.any():
                b = np.minimum((dx[near] / bin_width).astype(int), B - 1)
                np.add.at(s["np_r"], (left[near], b), 1.0)
                np.add.at(s["sd_r"], (left[near], b), dx[near])
                for ci in range(C):
                    np.add.at(s["sp_r"][ci], (left[near], b), prod[ci, near])
                    np.add.at(s["ss_r"][ci], (left[near], b), tot[ci, near])
            if k <= K:
                np.add.at(s["np_k"][:, k - 1], left, 1.0)
                np.add.at(s["sd_k"][:, k - 1], left, dx)
                for ci in range(C):
                    np.add.at(s["sp_k"][ci, :, k - 1], left, prod[ci])
                    np.add.at(s["ss_k"][ci, :, k - 1], left, tot[ci])
    return s


def correlations(s, w=None):
    """(ρ(r) (C, B), ρ_k (C, K), mean (C,), variance (C,), pairs per bin (B,), pairs per lag (K,))
    from per-unit sums s (pair_sums), each unit counted w times (default once).

    Centring on the pooled mean ū biases every covariance and the variance by −V, V = Var(ū) (for
    grains of equal weight, Cov(u_i, ū) = V), so ρ̂ = (C − V)/(σ² − V). Both are corrected with V
    estimated between the units (the variance of the mean of independent clusters, U/(U − 1)
    Σ_u (S_u − n_u ū)²/n²): ρ = (ρ̂ s² + V)/(s² + V). The bias is small per bin (−V/σ², 0.004 at 12
    packings of 90 grains) but the integral scale sums 40 bins and f(𝒩) 𝒩 lags: uncorrected, the
    integral scale's interval covered the truth 65 % of the time at 95 % (tests/test_calibration.py)."""
    w = np.ones(len(s["n"])) if w is None else np.asarray(w, float)
    n = w @ s["n"]
    with np.errstate(all="ignore"):
        m = (s["su"] @ w) / n
        v = (s["suu"] @ w) / n - m**2
        # the centring bias: the residuals are centred on the pooled mean, whose variance V (between
        # units, packings or blocks, each an independent draw) every pair product and s² lose
        units = w.sum()
        dev = s["su"] - m[:, None] * s["n"][None, :]  # (C, U): a unit's sum about the pooled mean
        V = np.where(units > 1, (dev**2 @ w) / n**2 * units / max(units - 1, 1), 0.0)
        V = np.nan_to_num(V)
        out = []
        for tag in ("r", "k"):
            npairs = w @ s[f"np_{tag}"]
            sp = np.einsum("u,cub->cb", w, s[f"sp_{tag}"])
            ss = np.einsum("u,cub->cb", w, s[f"ss_{tag}"])
            num = sp - m[:, None] * ss + npairs[None, :] * m[:, None] ** 2
            rho = (num / npairs[None, :] + V[:, None]) / (v + V)[:, None]
            out.append(np.where(npairs > 0, rho, np.nan))
    return out[0], out[1], m, v + V, w @ s["np_r"], w @ s["np_k"]


MIN_PAIRS = 20  # a distance bin with fewer pairs is reported but not fitted


def exponential_fit(r, rho, npairs, max_distance):
    """(c, ℓ) of ρ(r) = c exp(−r/ℓ) fitted by weighted least squares (weights ∝ pair counts) over the
    bins with at least MIN_PAIRS pairs; c in [0, 1] (the decay of a positive short-range
    correlation: a negative lobe drives c to 0, where ℓ means nothing), ℓ in [0.02, max_distance];
    NaN when fewer than 3 bins can be fitted. One component; exponential_fits does several."""
    return tuple(float(v) for v in exponential_fits(r, np.asarray(rho, float)[None, :], npairs, max_distance)[0])


def exponential_fits(r, rho, npairs, max_distance, grid_points=65, refinements=4):
    """exponential_fit of every row of rho (C, B) at once: (C, 2) array of (c, ℓ).

    The least squares are profiled: for a given ℓ the best c is linear (clipped to [0, 1]), so the
    fit is a one-dimensional search over ℓ, on a logarithmic grid refined around its minimum
    (`refinements` times, ℓ to a relative 1e-5). This is the global minimum within the bounds (scipy's
    curve_fit, used before, finds a local one and was 95 % of the bootstrap's time)."""
    r, rho, npairs = np.asarray(r, float), np.atleast_2d(np.asarray(rho, float)), np.asarray(npairs, float)
    out = np.full((len(rho), 2), np.nan)
    good = np.isfinite(rho) & (npairs >= MIN_PAIRS)[None, :]
    fit = good.sum(1) >= 3
    if not fit.any():
        return out
    w = np.where(good, npairs[None, :], 0.0)[fit]  # a bin left out weighs 0
    y = np.where(good, rho, 0.0)[fit]
    lmin, lmax = np.log(0.02), np.log(max(max_distance, 0.02))
    lo, hi = np.full(len(y), lmin), np.full(len(y), lmax)
    rows = np.arange(len(y))
    for _ in range(refinements):
        grid = np.exp(lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, grid_points)[None, :])  # (C, G)
        e = np.exp(-r[None, None, :] / grid[:, :, None])  # (C, G, B)
        we = w[:, None, :] * e
        ee = (we * e).sum(2)
        c = np.clip((we * y[:, None, :]).sum(2) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
        ssr = (w[:, None, :] * (y[:, None, :] - c[:, :, None] * e) ** 2).sum(2)
        i = np.argmin(ssr, axis=1)
        best_c, best_l = c[rows, i], grid[rows, i]
        step = (hi - lo) / (grid_points - 1)
        lo, hi = np.maximum(np.log(best_l) - step, lmin), np.minimum(np.log(best_l) + step, lmax)
    out[fit, 0], out[fit, 1] = best_c, best_l
    return out


def zero_crossing(r, rho, npairs):
    """First distance where ρ(r) reaches 0 (linear between bin centres with at least MIN_PAIRS
    pairs); 0 when the first such bin is already ≤ 0, NaN when ρ stays positive."""
    good = np.isfinite(rho) & (npairs >= MIN_PAIRS)
    r, rho = r[good], rho[good]
    if len(r) == 0:
        return NAN
    below = np.flatnonzero(rho <= 0)
    if len(below) == 0:
        return NAN
    i = below[0]
    if i == 0:
        return 0.0
    return float(r[i - 1] + (r[i] - r[i - 1]) * rho[i - 1] / (rho[i - 1] - rho[i]))


def variance_inflation(rho_k, n_values):
    """f(𝒩) = 1 + 2 Σ_{k<𝒩, k≤K} (1 − k/𝒩) ρ_k: the variance of the mean of 𝒩 adjacent values over
    s²/𝒩 (NaN lags count as 0). N_eff = 𝒩/f; f ≤ 0 (an estimate, when strong anticorrelation
    cancels the variance) means a variance below what the lags resolve."""
    rho_k = np.asarray(rho_k, float)
    if not np.isfinite(rho_k).any():
        return np.full(len(n_values), np.nan)  # no pairs at all: nothing measured
    rho_k = np.nan_to_num(rho_k)
    k = np.arange(1, len(rho_k) + 1)
    return np.array([1.0 + 2.0 * np.sum((1.0 - k[k < n] / n) * rho_k[k < n]) for n in np.asarray(n_values, float)])


def n_effective(rho_k, n_values):
    """N_eff(𝒩) = 𝒩 / f(𝒩) (variance_inflation); inf where f ≤ 0."""
    f = variance_inflation(rho_k, n_values)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isnan(f), np.nan, np.where(f > 0, np.asarray(n_values, float) / f, np.inf))


def gamma_cv(mean, variance, n, f, q=0.95):
    """CV_q of a Gamma law with the window mean's mean and variance f·variance/𝒩; 0 where f ≤ 0."""
    n, f = np.asarray(n, float), np.asarray(f, float)
    with np.errstate(all="ignore"):
        kappa = n * mean**2 / (f * variance)
        cv = stats.gamma.ppf(q, kappa, scale=1.0 / kappa) - 1.0
    return np.where(f <= 0, 0.0, np.where(np.isfinite(kappa) & (kappa > 0), cv, np.nan))


def band_correlation(bands, mean_diameter, cfg, n_values, q=0.95, level=0.95, seed=0):
    """Correlation function, lengths, N_eff and the N_eff-predicted frame of the bands of one scene
    (list of packing_band dicts) with their bootstrap intervals. cfg: analysis.correlation."""
    units, n_units = unit_ids([len(b["x"]) for b in bands], cfg["block_grains"], cfg["min_units"])
    bw, rmax, K = cfg["bin_width_D"], cfg["max_distance_D"], cfg["max_lag"]
    s = pair_sums(bands, units, n_units, mean_diameter, bw, rmax, K)
    B = s["np_r"].shape[1]
    centres = (np.arange(B) + 0.5) * bw
    n_values = np.asarray(n_values, int)
    zz = COMPONENTS.index("zz")

    def summarise(w):
        rho_r, rho_k, m, v, np_r, _ = correlations(s, w)
        fits = exponential_fits(centres, rho_r, np_r, rmax)
        r0 = np.array([zero_crossing(centres, rho_r[c], np_r) for c in range(len(COMPONENTS))])
        integral = np.nansum(rho_r, axis=1) * bw
        f = np.stack([variance_inflation(rho_k[c], n_values) for c in range(len(COMPONENTS))])
        pred = gamma_cv(1.0 + m[zz], v[zz], n_values, f[zz], q)  # ratio_zz = 1 + residual_zz
        return rho_r, rho_k, fits, r0, integral, f, pred, m, v

    parts = summarise(None)
    shapes = [np.shape(p) for p in parts]
    flat = lambda w: np.concatenate([np.ravel(p) for p in summarise(w)])  # noqa: E731
    boot = unit_bootstrap(flat, n_units, cfg["bootstrap"], level, seed) if n_units >= cfg["min_units"] else None

    def unflat(v):
        out, i = [], 0
        for sh in shapes:
            size = int(np.prod(sh))
            out.append(np.reshape(v[i : i + size], sh))
            i += size
        return out

    lo, hi, se = (unflat(b) for b in boot) if boot else ([np.full(sh, np.nan) for sh in shapes],) * 3
    rho_r, rho_k, fits, r0, integral, f, pred, m, v = parts
    with np.errstate(all="ignore"):
        mean_r = np.where(s["np_r"].sum(0) > 0, s["sd_r"].sum(0) / s["np_r"].sum(0), np.nan)
        mean_k = np.where(s["np_k"].sum(0) > 0, s["sd_k"].sum(0) / s["np_k"].sum(0), np.nan)
    n_grains = int(s["n"].sum())
    out = {
        "n_packings": int(sum(len(b["x"]) > 0 for b in bands)),
        "n_grains": n_grains,
        "grains_per_packing": [int(len(b["x"])) for b in bands if len(b["x"])],
        "n_units": int(n_units),
        "resampling": _resampling_words(bands, cfg),
        "grains_per_D": _line_density(bands, mean_diameter),
        "r_D": centres.tolist(),
        "r_mean_D": mean_r.tolist(),
        "pairs_r": s["np_r"].sum(0).astype(int).tolist(),
        "lag": list(range(1, K + 1)),
        "lag_mean_distance_D": mean_k.tolist(),
        "pairs_lag": s["np_k"].sum(0).astype(int).tolist(),
        "n_values": n_values.tolist(),
        "components": {},
    }
    for c, name in enumerate(COMPONENTS):
        with np.errstate(divide="ignore", invalid="ignore"):
            deff = n_grains * se[7][c] ** 2 / v[c]
            n_eff_ci = [
                np.where(np.isnan(b), np.nan, np.where(b > 0, n_values / b, np.inf)).tolist()
                for b in (hi[5][c], lo[5][c])
            ]
        entry = {
            "mean_residual": float(m[c]),
            "mean_residual_se": float(se[7][c]),
            "variance": float(v[c]),
            "design_effect": float(deff),
            "rho_r": rho_r[c].tolist(),
            "rho_r_ci": [lo[0][c].tolist(), hi[0][c].tolist()],
            "rho_r_se": se[0][c].tolist(),
            "rho_lag": rho_k[c].tolist(),
            "rho_lag_ci": [lo[1][c].tolist(), hi[1][c].tolist()],
            "rho_lag_se": se[1][c].tolist(),
            "amplitude": float(fits[c, 0]),
            "amplitude_ci": [float(lo[2][c, 0]), float(hi[2][c, 0])],
            "length_D": float(fits[c, 1]),
            "length_ci_D": [float(lo[2][c, 1]), float(hi[2][c, 1])],
            "length_se_D": float(se[2][c, 1]),
            "zero_crossing_D": float(r0[c]),
            "zero_crossing_ci_D": [float(lo[3][c]), float(hi[3][c])],
            "integral_scale_D": float(integral[c]),
            "integral_scale_ci_D": [float(lo[4][c]), float(hi[4][c])],
            "integral_scale_se_D": float(se[4][c]),
            "inflation": f[c].tolist(),
            "inflation_ci": [lo[5][c].tolist(), hi[5][c].tolist()],
            "n_eff": n_effective(rho_k[c], n_values).tolist(),
            "n_eff_ci": n_eff_ci,
        }
        entry["white_noise_chi2"], entry["white_noise_pvalue"] = white_noise_test(rho_r[c], se[0][c])
        entry["correlated"] = bool(entry["white_noise_pvalue"] < 1.0 - level)
        out["components"][name] = entry
    out["predicted_cv95"] = pred.tolist()
    out["predicted_cv95_ci"] = [lo[6].tolist(), hi[6].tolist()]
    return out


def white_noise_test(rho, se):
    """(χ², p): Σ_b (ρ_b / se_b)² over the bins with a bootstrap standard error, against χ² with
    that many degrees of freedom (the bins of an uncorrelated field are nearly independent);
    NaN without standard errors."""
    rho, se = np.asarray(rho, float), np.asarray(se, float)
    good = np.isfinite(rho) & np.isfinite(se) & (se > 0)
    if not good.any():
        return NAN, NAN
    chi2 = float(np.sum((rho[good] / se[good]) ** 2))
    return chi2, float(stats.chi2.sf(chi2, int(good.sum())))


def _line_density(bands, mean_diameter):
    """Grains of the band per D of its length (pooled over packings)."""
    n = sum(len(b["x"]) for b in bands)
    length = sum(float(b["x"][-1] - b["x"][0]) for b in bands if len(b["x"]) > 1)
    return n / (length / mean_diameter) if length > 0 else NAN


def _resampling_words(bands, cfg):
    if sum(len(b["x"]) > 0 for b in bands) >= cfg["min_units"]:
        return "packings"
    return f"blocks of {cfg['block_grains']} grains (fewer than {cfg['min_units']} packings)"
