"""Hypothesis (iii), tested: the normal and shear components at a control point are independent.

Over the ensemble's cells (one per packing: independent between packings), the Pearson correlation
of a normal and a shear component (11–13 in the fixed principal frame, zz–xz in x–z axes) with its
Fisher interval (scipy.stats.pearsonr), Spearman's ρ, and the correlation of the normal component
with the shear's magnitude |Σ_s − E Σ_s|, which sees a dependence that leaves the sign-symmetric
shear uncorrelated (a shear whose spread grows with the normal stress)."""

import warnings

import numpy as np
from scipy import stats

from granular.physics import continuum
from granular.stats.correlation import unit_bootstrap

NAN = float("nan")

NORMAL_SHEAR_PAIRS = (("11", "13"), ("33", "13"), ("zz", "xz"), ("xx", "xz"))


# ---------------------------------------------------------------------------------------------- #
# hypothesis (iii): normal and shear components at a point
# ---------------------------------------------------------------------------------------------- #
def _pearson(name, x, y, level):
    """{name, name_ci, name_pvalue}: Pearson's r of (x, y), its Fisher interval at `level`, its p."""
    r = stats.pearsonr(x, y)
    ci = r.confidence_interval(level)
    return {name: float(r.statistic), f"{name}_ci": [float(ci.low), float(ci.high)], f"{name}_pvalue": float(r.pvalue)}


def weighted_pearson(a, b, w):
    """Pearson's r of (a, b) under every row of weights w (R, n) at once: (R,)."""
    with np.errstate(all="ignore"):
        total = w.sum(1, keepdims=True)
        da = a[None, :] - np.einsum("rn,n->r", w, a)[:, None] / total  # einsum: see correlation.correlations
        db = b[None, :] - np.einsum("rn,n->r", w, b)[:, None] / total
        return (w * da * db).sum(1) / np.sqrt((w * da * da).sum(1) * (w * db * db).sum(1))


def unit_correlations(a, b, mag, units, n_units, level, n_resamples, seed):
    """Pearson (a, b), Spearman (ranks of the whole sample) and Pearson (a, mag) with SEs, t intervals
    and p-values (t = r/SE with U − 1 degrees of freedom) from correlation.unit_bootstrap over the
    resampling units: the samples of one unit (a packing, or a block of adjacent grains of one
    packing) are resampled together. For the packing sample, whose neighbouring grains share force
    chains: Fisher's interval and a bootstrap over grains take its grains as independent."""
    ra, rb = stats.rankdata(a), stats.rankdata(b)
    pairs = {"pearson": (a, b), "spearman": (ra, rb), "pearson_abs": (a, mag)}

    def stat(W):
        w = W[:, units]
        return np.stack([weighted_pearson(x, y, w) for x, y in pairs.values()], 1)

    boot = unit_bootstrap(stat, n_units, n_resamples, level, seed, batched=True)
    out = {}
    for j, name in enumerate(pairs):
        r = float(stat(np.ones((1, n_units)))[0, j])
        lo, hi, se = (float(v[j]) for v in boot) if boot else (NAN, NAN, NAN)
        p = float(2 * stats.t.sf(abs(r) / se, n_units - 1)) if boot and se > 0 else NAN
        out.update({name: r, f"{name}_ci": [lo, hi], f"{name}_se": se, f"{name}_pvalue": p})
    return out


def normal_shear(T, theta, expected, level=0.95, n_resamples=1000, seed=0, units=None):
    """Correlations between a normal and a shear component of the sample tensors T (n, 2, 2) at
    one point, frame θ (the analysis' fixed frame); expected: {component: expected ensemble mean}
    (the shear's centre for its magnitude). One entry per NORMAL_SHEAR_PAIRS. units: (unit of every
    sample, number of units) to resample samples by units (unit_correlations: the packing sample's
    grains by blocks or packings, correlation.unit_ids), else samples are independent (one per packing)."""
    comps = continuum.components(np.asarray(T, float), theta)
    alpha = 1.0 - level
    out = {}
    for normal, shear in NORMAL_SHEAR_PAIRS:
        a, b = comps[normal], comps[shear]
        good = np.isfinite(a) & np.isfinite(b)
        a, b = a[good], b[good]
        n = int(len(a))
        entry = {"normal": normal, "shear": shear, "n": n}
        keys = (
            "pearson",
            "pearson_ci",
            "pearson_pvalue",
            "spearman",
            "spearman_ci",
            "spearman_pvalue",
            "pearson_abs",
            "pearson_abs_ci",
            "pearson_abs_pvalue",
        )
        entry.update({k: ([NAN, NAN] if k.endswith("_ci") else NAN) for k in keys})
        if units is not None and units[1] >= 2 and n >= 4 and np.std(a) > 0 and np.std(b) > 0:
            mag = np.abs(b - expected.get(shear, 0.0))
            entry.update(unit_correlations(a, b, mag, np.asarray(units[0])[good], units[1], level, n_resamples, seed))
            entry["resampled"] = "units"
        elif n >= 4 and np.std(a) > 0 and np.std(b) > 0:
            mag = np.abs(b - expected.get(shear, 0.0))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                entry.update(_pearson("pearson", a, b, level))
                sp = stats.spearmanr(a, b)
                entry.update(spearman=float(sp.statistic), spearman_pvalue=float(sp.pvalue))
                if n >= 8 and n_resamples > 0:
                    res = stats.bootstrap(
                        (a, b),
                        lambda u, v: stats.spearmanr(u, v).statistic,
                        paired=True,
                        vectorized=False,
                        n_resamples=n_resamples,
                        confidence_level=level,
                        method="percentile",
                        rng=np.random.default_rng(seed),
                    )
                    entry["spearman_ci"] = [float(res.confidence_interval.low), float(res.confidence_interval.high)]
                if np.std(mag) > 0:
                    entry.update(_pearson("pearson_abs", a, mag, level))
        if n >= 4 and np.std(a) > 0 and np.std(b) > 0:
            entry["independent"] = bool(
                entry["pearson_pvalue"] >= alpha
                and entry["spearman_pvalue"] >= alpha
                and not entry["pearson_abs_pvalue"] < alpha
            )
        else:
            entry["independent"] = None
        out[f"{normal}-{shear}"] = entry
    return out
