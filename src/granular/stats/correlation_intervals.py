"""Intervals of the correlation module (stats/correlation.py) that are not its estimate ± t·SE:
the integral scale's on the cube-root scale of the design effect it sets, and the zero crossing's
from the band of ρ(r)'s intervals. Each was chosen by the Monte Carlo calibration of
tests/test_calibration.py."""

import numpy as np
from scipy import stats

from granular.stats.correlation_fits import zero_crossings

NAN = float("nan")


def design_effect_interval(estimate, se, spacing, low, high, n_units, level):
    """The integral scale's interval, on the scale of the design effect it sets: a long window's mean
    has its variance inflated by deff ≈ 1 + 2 ℓ_I/Δ (Δ the mean grain spacing, in D), a ratio of a
    variance between the units to the variance s². A variance estimated on U − 1 degrees of freedom
    is a scaled χ², whose pivot is near normal on Wilson and Hilferty's cube-root scale. So the t
    interval of g = (Δ + 2 ℓ_I)^(−1/3), with the delta method's SE (2/3)·SE·(Δ + 2 ℓ_I)^(−4/3), mapped
    back (its upper end inf when g − t·SE(g) ≤ 0). For a variance on 11 degrees of freedom with the SE
    s·√(2/11) this gives 0.44–3.08 times the estimate, against the exact χ² interval's 0.50–2.88 and
    a log scale's 0.39–2.56 (tests/test_correlation.py). Near ℓ_I = 0 (independent cells) it is the
    symmetric t interval. When Δ + 2 ℓ_I ≤ 0 or Δ is unknown, the bootstrap's t interval (low, high).

    Over 400 synthetic ensembles of 12 packings (tests/test_calibration.py) it covers correlated
    fields 92–95.5 % and independent cells 94.5–96 %. The symmetric interval covered correlated fields
    88.5–92 %, the truth above it 7–10.5 % of the time (the estimate's correlation with its SE
    0.64–0.71, its skewness 0.6–0.9); the log of Δ + 2 ℓ_I, used until 2026-12-24, 90.7–95.8 %; a plain
    log scale (ℓ_I × exp(∓t·SE/ℓ_I)) 93–95.5 % but independent cells 46–53 %, since it cannot reach 0."""
    ok = np.isfinite(estimate) and np.isfinite(se) and np.isfinite(spacing) and spacing > 0
    scale = spacing + 2.0 * estimate if ok else NAN
    if not (np.isfinite(scale) and scale > 0):
        return [float(low), float(high)]
    g = scale ** (-1.0 / 3.0)
    half = stats.t.ppf(0.5 + level / 2, n_units - 1) * (2.0 / 3.0) * se * scale ** (-4.0 / 3.0)
    top = (g - half) ** -3.0 if g - half > 0 else float("inf")
    return [float(((g + half) ** -3.0 - spacing) / 2.0), float((top - spacing) / 2.0)]


def zero_crossing_interval(r, rho_low, rho_high, npairs):
    """The zero crossing's interval, by inverting the band of ρ(r)'s pointwise intervals: where
    the lower curve first reaches 0, to where the upper one does (inf when it stays positive out
    to max_distance; NaN without intervals). Where ρ ≥ its lower bound at the true crossing r₀,
    the lower curve is ≤ 0 there and reaches 0 first; where ρ ≤ its upper bound below r₀, the upper
    curve stays positive up to r₀. So it misses when a bin's interval misses near r₀, about as
    often as the pointwise level says.

    The bootstrap's own interval of r₀ covered 91–93.5 % over 400 synthetic ensembles of 12
    packings (tests/test_calibration.py), its SE 1.33–1.46 of the spread in root mean square: r₀
    jumps between bins, and to 0 when a resample's first bin is ≤ 0, a statistic not smooth in the
    data, where a bootstrap's variance is unstable. This interval covers them 96–98 %, its ×0.7 and ×1.4
    versions 87.5–91 % and 99–99.8 %; no SE is given."""
    rho_low, rho_high = np.asarray(rho_low, float), np.asarray(rho_high, float)
    if not (np.isfinite(rho_low).any() and np.isfinite(rho_high).any()):
        return [NAN, NAN]
    low, high = zero_crossings(r, np.stack([rho_low, rho_high]), npairs)
    return [float(low), float(high) if np.isfinite(high) else float("inf")]
