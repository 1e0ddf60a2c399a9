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

* the **correlation length** ℓ and amplitude c of a fit ρ(r) = c exp(−r/ℓ), c in [0, 1] (least
  squares over the bins with at least MIN_PAIRS pairs, each weighted by its pair count; c < 1 is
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

**Errors.** Bootstrap (unit_bootstrap: SE and the estimate ± t_{U−1} SE; the integral scale's on
the cube-root scale of the design effect it sets, design_effect_interval; the zero crossing's from
the band of ρ(r)'s intervals, zero_crossing_interval, without an SE) over resampling units: the
packings when the band has at least `min_units` of them (an ensemble), else consecutive blocks of
`block` grains of the band (one wide packing: the packing sample), a block being far longer than the
correlation length. Sums over grains and pairs are additive over units, so a resample re-weights
per-unit sums. A window belongs to the unit of its first grain, and for windows the blocks are
max(block, 𝒩) grains long (so that one block's windows do not overlap the next block's). Fewer than
`min_units` units: no interval (NaN), the estimate is still given.

The fit's ℓ and c have no interval: they describe the curve. Their bootstrap's is not calibrated
(tests/test_calibration.py: over 400 synthetic ensembles of 12 packings, log ℓ's SE 1.0–1.4× its
spread and its interval covering 89.7–94.8 %, 90.5 % for Σ_zz at 24 packings; c's 85.5–95 %): at
12 packings log ℓ̂ is right-skewed (skewness 0.8–2.6), its median below the truth, and the fit
trades c against ℓ. The integral scale, c·ℓ for an exponential kernel, is the length with an
interval.
"""

import warnings

import numpy as np
from scipy import stats

from granular.stats.correlation_fits import (  # noqa: F401 (exponential_fit, zero_crossing: the module's API)
    MIN_PAIRS,
    exponential_fit,
    exponential_fits,
    zero_crossing,
    zero_crossings,
)
from granular.stats.correlation_intervals import design_effect_interval, zero_crossing_interval
from granular.stats.grain_bands import COMPONENTS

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


def sample_units(x, seeds, block, min_units):
    """Resampling unit of every grain of a sample pooled from one or more packings (its packing in
    seeds, its position x, in any order) and their number: unit_ids on each packing's grains in x
    order (whole packings when at least min_units have grains, else blocks of `block` adjacent
    grains). Grains of one packing share force chains: an interval over them resamples units."""
    x, seeds = np.asarray(x, float), np.asarray(seeds, int)
    orders = [np.flatnonzero(seeds == p)[np.argsort(x[seeds == p], kind="stable")] for p in np.unique(seeds)]
    ids, n_units = unit_ids([len(o) for o in orders], block, min_units)
    units = np.zeros(len(x), int)
    for order, uid in zip(orders, ids, strict=True):
        units[order] = uid
    return units, n_units


BATCH = 250  # resamples per call of a batched statistic


def unit_bootstrap(statistic, n_units, n_resamples, level, seed, batched=False):
    """Bootstrap over resampling units: (low, high, standard error) of the vector statistic(counts
    per unit); None with fewer than 2 units.

    The SE is the bootstrap's SD times √(U/(U − 1)) (the plain one was 0.84–1.0 of the spread), and the
    interval is the estimate ± t_{U−1} SE, Student's t over the U units. Over 400 synthetic ensembles
    of 12 packings (tests/test_calibration.py) the percentile intervals used before covered ρ(r), ρ_k
    and f(𝒩) 90–95 % at a stated 95 % even as expanded percentile intervals or bias-corrected
    and accelerated (BCa): the bootstrap distribution sits 0.1–0.2 SE below the estimate (a resample's
    repeated packings shrink the between-packing variance that the centring correction adds back),
    while the SE itself is 0.93–1.04 of the spread; the t interval on it covers 92–97 %.

    The resamples are scipy.stats.bootstrap's (one rng.integers(0, U, (n_resamples, U)) draw from
    default_rng(seed)). batched: statistic takes a (R, U) count matrix at once and returns (R, ...)
    (band_correlation's and measured_frame's do: ~10× faster than one call per resample,
    bench/correlation_bootstrap.py); else it is called once per count vector."""
    if n_units < 2 or n_resamples < 1:
        return None
    R = int(n_resamples)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n_units, (R, n_units))
    counts = np.zeros((R + 1, n_units))
    np.add.at(counts, (np.arange(R)[:, None], idx), 1.0)
    counts[-1] = 1.0  # the estimate
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        if batched:  # in chunks of BATCH count vectors: the exponential fit's arrays grow with them
            theta = np.concatenate(
                [
                    np.asarray(statistic(counts[i : i + BATCH]), float).reshape(len(counts[i : i + BATCH]), -1)
                    for i in range(0, len(counts), BATCH)
                ]
            )
        else:
            theta = np.stack([np.ravel(np.asarray(statistic(c), float)) for c in counts])
        boot, est = theta[:R], theta[-1]
        se = np.std(boot, axis=0, ddof=1) * np.sqrt(n_units / (n_units - 1))  # NaN where a resample is NaN
        half = stats.t.ppf(0.5 + level / 2, n_units - 1) * se
    return est - half, est + half, se


# ---------------------------------------------------------------------------------------------- #
# pair sums, additive over units
# ---------------------------------------------------------------------------------------------- #
def pair_sums(bands, units, n_units, mean_diameter, bin_width, max_distance, max_lag):
    """Per-unit sums over grains and pairs of the residuals of COMPONENTS (module docstring).
    bands: list of packing_band dicts; units: unit_ids' arrays. Distances in D. The pairs (i, i + k)
    of a band, every lag k up to max_lag and as far as max_distance reaches, are built at once and
    summed by one np.bincount per quantity (a pair belongs to the unit of its left grain)."""
    C, B, K = len(COMPONENTS), int(np.ceil(max_distance / bin_width - 1e-9)), int(max_lag)
    uid_all, u_all = [], []
    near = {"cell": [], "dx": [], "prod": [], "tot": []}  # pairs closer than max_distance: cell unit·B + bin
    lags = {"cell": [], "dx": [], "prod": [], "tot": []}  # pairs (i, i + k), k ≤ K: cell unit·K + k − 1
    for band, uid in zip(bands, units, strict=True):
        x = band["x"] / mean_diameter
        n = len(x)
        if n == 0:
            continue
        u = np.stack([band["residual"][c] for c in COMPONENTS])
        uid_all.append(uid)
        u_all.append(u)
        reach = int(np.max(np.searchsorted(x, x + max_distance, side="left") - np.arange(n) - 1))
        kmax = min(n - 1, max(K, reach))  # sorted x: a longer lag is never nearer
        if kmax < 1:
            continue
        i = np.repeat(np.arange(n), kmax)
        k = np.tile(np.arange(1, kmax + 1), n)
        keep = i + k < n
        i, k = i[keep], k[keep]
        j = i + k
        dx, left = x[j] - x[i], uid[i]
        prod, tot = u[:, i] * u[:, j], u[:, i] + u[:, j]
        close = dx < max_distance
        b = np.minimum((dx[close] / bin_width).astype(int), B - 1)
        lag = k <= K
        for pairs, sel, cell in ((near, close, left[close] * B + b), (lags, lag, left[lag] * K + k[lag] - 1)):
            pairs["cell"].append(cell)
            pairs["dx"].append(dx[sel])
            pairs["prod"].append(prod[:, sel])
            pairs["tot"].append(tot[:, sel])

    def summed(cells, values, size):  # Σ of values (C, pairs) per cell → (C, size)
        return np.stack([np.bincount(cells, weights=v, minlength=size) for v in values])

    s = {}
    uid = np.concatenate(uid_all) if uid_all else np.zeros(0, int)
    u = np.concatenate(u_all, axis=1) if u_all else np.zeros((C, 0))
    s["n"] = np.bincount(uid, minlength=n_units).astype(float)
    s["su"], s["suu"] = summed(uid, u, n_units), summed(uid, u**2, n_units)

    def cat(parts, empty):
        return np.concatenate(parts, axis=-1) if parts else empty

    for tag, pairs, width in (("r", near, B), ("k", lags, K)):
        size = n_units * width
        cells = cat(pairs["cell"], np.zeros(0, int))
        s[f"np_{tag}"] = np.bincount(cells, minlength=size).astype(float).reshape(n_units, width)
        s[f"sd_{tag}"] = np.bincount(cells, weights=cat(pairs["dx"], np.zeros(0)), minlength=size).reshape(
            n_units, width
        )
        s[f"sp_{tag}"] = summed(cells, cat(pairs["prod"], np.zeros((C, 0))), size).reshape(C, n_units, width)
        s[f"ss_{tag}"] = summed(cells, cat(pairs["tot"], np.zeros((C, 0))), size).reshape(C, n_units, width)
    return s


def correlations(s, w=None):
    """(ρ(r) (C, B), ρ_k (C, K), mean (C,), variance (C,), pairs per bin (B,), pairs per lag (K,))
    from per-unit sums s (pair_sums), each unit counted w times (default once). w may also be a
    (R, U) matrix of R weightings (a bootstrap's resamples): every output then has a leading R axis.

    Centring on the pooled mean ū biases every covariance and the variance by −V, V = Var(ū) (for
    grains of equal weight, Cov(u_i, ū) = V), so ρ̂ = (C − V)/(σ² − V). Both are corrected with V
    estimated between the units (the variance of the mean of independent clusters, U/(U − 1)
    Σ_u (S_u − n_u ū)²/n²): ρ = (ρ̂ s² + V)/(s² + V). The bias is small per bin (−V/σ², 0.004 at 12
    packings of 90 grains) but the integral scale sums 40 bins and f(𝒩) 𝒩 lags: uncorrected, the
    integral scale's interval covered the truth 65 % of the time at 95 % (tests/test_calibration.py)."""
    single = w is None or np.ndim(w) == 1
    W = np.atleast_2d(np.ones(len(s["n"])) if w is None else np.asarray(w, float))  # (R, U)
    # einsum, not @, for these small products: on a loaded machine OpenBLAS's threads made them 15–25×
    # slower than einsum's own loops
    n = np.einsum("ru,u->r", W, s["n"])  # (R,)
    with np.errstate(all="ignore"):
        m = np.einsum("ru,cu->rc", W, s["su"]) / n[:, None]  # (R, C)
        v = np.einsum("ru,cu->rc", W, s["suu"]) / n[:, None] - m**2
        # the centring bias: the residuals are centred on the pooled mean, whose variance V (between
        # units, packings or blocks, each an independent draw) every pair product and s² lose
        units = W.sum(1)  # (R,)
        dev = s["su"][None, :, :] - m[:, :, None] * s["n"][None, None, :]  # (R, C, U): a unit's sum about ū
        V = np.einsum("rcu,ru->rc", dev**2, W) / n[:, None] ** 2 * (units / np.maximum(units - 1, 1))[:, None]
        V = np.nan_to_num(np.where((units > 1)[:, None], V, 0.0))
        out = []
        for tag in ("r", "k"):
            npairs = np.einsum("ru,ub->rb", W, s[f"np_{tag}"])  # (R, B)
            sp = np.einsum("ru,cub->rcb", W, s[f"sp_{tag}"])
            ss = np.einsum("ru,cub->rcb", W, s[f"ss_{tag}"])
            num = sp - m[:, :, None] * ss + npairs[:, None, :] * m[:, :, None] ** 2
            rho = (num / npairs[:, None, :] + V[:, :, None]) / (v + V)[:, :, None]
            out.append(np.where(npairs[:, None, :] > 0, rho, np.nan))
        res = (out[0], out[1], m, v + V, np.einsum("ru,ub->rb", W, s["np_r"]), np.einsum("ru,ub->rb", W, s["np_k"]))
    return tuple(r[0] for r in res) if single else res


def variance_inflation(rho_k, n_values):
    """f(𝒩) = 1 + 2 Σ_{k<𝒩, k≤K} (1 − k/𝒩) ρ_k: the variance of the mean of 𝒩 adjacent values over
    s²/𝒩 (NaN lags count as 0). N_eff = 𝒩/f; f ≤ 0 (an estimate, when strong anticorrelation
    cancels the variance) means a variance below what the lags resolve. rho_k (K,) gives (len(n_values),);
    rho_k (..., K), several at once, gives (..., len(n_values))."""
    rho_k = np.asarray(rho_k, float)
    n = np.asarray(n_values, float)
    k = np.arange(1, rho_k.shape[-1] + 1)
    A = np.where(k[None, :] < n[:, None], 1.0 - k[None, :] / n[:, None], 0.0)  # (N, K)
    f = 1.0 + 2.0 * np.einsum("...k,nk->...n", np.nan_to_num(rho_k), A)
    return np.where(np.isfinite(rho_k).any(-1)[..., None], f, np.nan)  # no pairs at all: nothing measured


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

    def summarise(w):  # w: (R, U) weightings → {name: (R, ...)}
        rho_r, rho_k, m, v, _, _ = correlations(s, np.atleast_2d(w))
        f = variance_inflation(rho_k, n_values)  # (R, C, N)
        return {
            "rho_r": rho_r,
            "rho_k": rho_k,
            "integral": np.nansum(rho_r, axis=2) * bw,
            "f": f,
            "pred": gamma_cv(1.0 + m[:, zz, None], v[:, zz, None], n_values[None, :], f[:, zz], q),  # ratio_zz = 1 + u
            "m": m,
            "v": v,
        }

    est = {k: p[0] for k, p in summarise(np.ones((1, n_units))).items()}

    def flat(w):
        return np.concatenate([p.reshape(len(p), -1) for p in summarise(w).values()], axis=1)

    boot = (
        unit_bootstrap(flat, n_units, cfg["bootstrap"], level, seed, batched=True)
        if n_units >= cfg["min_units"]
        else None
    )

    def unflat(vector):
        out, i = {}, 0
        for k, p in est.items():
            out[k] = np.reshape(vector[i : i + p.size], p.shape)
            i += p.size
        return out

    lo, hi, se = (unflat(b) for b in boot) if boot else ({k: np.full(p.shape, np.nan) for k, p in est.items()},) * 3
    rho_r, rho_k, integral, f, pred, m, v = (est[k] for k in ("rho_r", "rho_k", "integral", "f", "pred", "m", "v"))
    pairs = s["np_r"].sum(0)
    fits = exponential_fits(centres, rho_r, pairs, rmax)  # (C, 2): (c, ℓ), a description: no interval
    r0 = zero_crossings(centres, rho_r, pairs)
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
            deff = n_grains * se["m"][c] ** 2 / v[c]
            n_eff_ci = [
                np.where(np.isnan(b), np.nan, np.where(b > 0, n_values / b, np.inf)).tolist()
                for b in (hi["f"][c], lo["f"][c])
            ]
        entry = {
            "mean_residual": float(m[c]),
            "mean_residual_se": float(se["m"][c]),
            "variance": float(v[c]),
            "design_effect": float(deff),
            "rho_r": rho_r[c].tolist(),
            "rho_r_ci": [lo["rho_r"][c].tolist(), hi["rho_r"][c].tolist()],
            "rho_r_se": se["rho_r"][c].tolist(),
            "rho_lag": rho_k[c].tolist(),
            "rho_lag_ci": [lo["rho_k"][c].tolist(), hi["rho_k"][c].tolist()],
            "rho_lag_se": se["rho_k"][c].tolist(),
            "amplitude": float(fits[c, 0]),
            "length_D": float(fits[c, 1]),
            "zero_crossing_D": float(r0[c]),
            "zero_crossing_ci_D": zero_crossing_interval(centres, lo["rho_r"][c], hi["rho_r"][c], pairs),
            "integral_scale_D": float(integral[c]),
            "integral_scale_ci_D": design_effect_interval(
                integral[c],
                se["integral"][c],
                1.0 / out["grains_per_D"],
                lo["integral"][c],
                hi["integral"][c],
                n_units,
                level,
            ),
            "integral_scale_se_D": float(se["integral"][c]),
            "inflation": f[c].tolist(),
            "inflation_ci": [lo["f"][c].tolist(), hi["f"][c].tolist()],
            "inflation_se": se["f"][c].tolist(),
            "n_eff": n_effective(rho_k[c], n_values).tolist(),
            "n_eff_ci": n_eff_ci,
        }
        entry["white_noise_chi2"], entry["white_noise_pvalue"] = white_noise_test(rho_r[c], se["rho_r"][c])
        entry["correlated"] = bool(entry["white_noise_pvalue"] < 1.0 - level)
        out["components"][name] = entry
    out["predicted_cv95"] = pred.tolist()
    out["predicted_cv95_ci"] = [lo["pred"].tolist(), hi["pred"].tolist()]
    out["predicted_cv95_se"] = se["pred"].tolist()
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
