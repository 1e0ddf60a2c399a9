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


def normal_shear(T, theta, expected, level=0.95, n_resamples=1000, seed=0):
    """Correlations between a normal and a shear component of the sample tensors T (n, 2, 2) at
    one point, frame θ (the analysis' fixed frame); expected: {component: expected ensemble mean}
    (the shear's centre for its magnitude). One entry per NORMAL_SHEAR_PAIRS."""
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
        if n >= 4 and np.std(a) > 0 and np.std(b) > 0:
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
            entry["independent"] = bool(
                entry["pearson_pvalue"] >= alpha
                and entry["spearman_pvalue"] >= alpha
                and not entry["pearson_abs_pvalue"] < alpha
            )
        else:
            entry["independent"] = None
        out[f"{normal}-{shear}"] = entry
    return out
