"""Monte Carlo calibration of errors the report prints across scenes: the b–P regression with Φ*
(stats/sample_stats.linear_regression on the analysis' b and P). The per-scene ones are calibrated
beside their modules (tests/test_sample_stats.py: the gravity fits, the rotation, the Laplace
location; tests/test_application.py: the frame's Monte Carlo).

Synthetic studies with a known truth and the variation real data have (heavy-tailed exponential
normal components and Laplace shear, M packings per point as in the default report). Calibrated means:
the root mean square of the reported SE (the variance is what an SE estimates) within ±10 % of the
spread of the estimates over the replicates, and the 95 % intervals covering the truth 95 % of the
time within a binomial tolerance. Fixed seeds.
"""

import numpy as np
import pytest

from granular.stats import sample_stats


def calibrated_se(values, ses, tolerance=0.1):
    """√mean(SE²) within ±tolerance of the spread of the estimates."""
    return abs(np.sqrt(np.nanmean(np.asarray(ses) ** 2)) / np.nanstd(values, ddof=1) - 1) < tolerance


def coverage_ok(hits, level=0.95, k=3.0):
    """Coverage within k binomial SEs of the level (3 SEs: an interval 1.4× too wide, 99.4 %, fails
    from 400 replicates on; one 0.7× too narrow, 83 %, from 50)."""
    hits = np.asarray(hits, float)
    return abs(hits.mean() - level) < k * np.sqrt(level * (1 - level) / len(hits))


# ---------------------------------------------------------------------------------------------- #
# the b–P regression and Φ*
# ---------------------------------------------------------------------------------------------- #
P_TRUE = np.array([0.9, 2.2, 2.6, 3.1, 3.5, 2.9, 3.3])  # (scene, point) pairs of the default report, J/m
M_POINT = np.array([16, 280, 8, 8, 8, 8, 8])  # case1 O, its packing sample, case2 O, A, B, A_m, B_m
PHI = 17.0


def bp_replicate(rng):
    """b and P of every pair from a synthetic ensemble: Σ₁₁ ~ Exp(1.4 P), Σ₃₃ ~ Exp(0.6 P),
    Σ₁₃ ~ Laplace(0, tan Φ·P), as the analysis computes them (b = mean |Σ₁₃|, P = mean ½(Σ₁₁ + Σ₃₃))."""
    P, b = [], []
    for p, m in zip(P_TRUE, M_POINT, strict=True):
        P.append(np.mean(0.5 * (rng.exponential(1.4 * p, m) + rng.exponential(0.6 * p, m))))
        b.append(np.mean(np.abs(rng.laplace(0.0, np.tan(np.radians(PHI)) * p, m))))
    return sample_stats.linear_regression(P, b)


@pytest.mark.xfail(
    strict=True,
    reason="issue 38, open: the OLS b–P line ignores the error of P (and of b): with the default "
    "report's M the slope is 32 % low (attenuation) and its 95 % interval covers Φ* 90 % of the time; "
    "an errors-in-variables fit (York's, with each point's P_se and b interval) is the fix",
)
def test_bp_regression_and_phi_star_are_calibrated():
    """2000 synthetic studies with the default report's pairs and M: slope_se within ±10 % of the
    slope's spread, and slope_ci and phi_star_ci_deg covering the true slope and Φ* 95 % of the time."""
    rng = np.random.default_rng(38)
    fits = [bp_replicate(rng) for _ in range(2000)]
    slope = np.array([f["slope"] for f in fits])
    se = np.array([f["slope_se"] for f in fits])
    truth = np.tan(np.radians(PHI))
    assert abs(np.mean(slope) - truth) < 0.25 * np.std(slope)  # the line is where the points are
    assert calibrated_se(slope, se)
    assert coverage_ok([f["slope_ci"][0] <= truth <= f["slope_ci"][1] for f in fits])
    assert coverage_ok([f["phi_star_ci_deg"][0] <= PHI <= f["phi_star_ci_deg"][1] for f in fits])
