"""Buried frame: Monte Carlo CV₉₅ against the Erlang law computed here as a χ² quantile, and the
Monte Carlo's own error bars calibrated by repeating it over seeds."""

import numpy as np
import pytest
from scipy import stats

from granular.studies import application as app

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)


def erlang_cv95(n, q=0.95):
    """The oracle, independent of the module's gamma.ppf: 2 Σ of n iid Exp(1) is χ² with 2n degrees
    of freedom, so the mean of n of them has the q quantile χ²_q(2n)/(2n) (mean 1)."""
    return stats.chi2.ppf(q, 2 * n) / (2 * n) - 1.0


def quantile_se_bound(n, trials, q=0.95):
    """An upper bound of the SD of the Monte Carlo CV_q = p̂_q/p̄ − 1 over `trials` Erlang frames, from
    the asymptotic variance of a sample quantile, q(1 − q)/(trials f(ξ_q)²), and of the sample mean,
    ξ_q²/(n trials) (their covariance is positive for this right-skewed law, so the sum bounds)."""
    xi = 1.0 + erlang_cv95(n, q)
    f = 2 * n * stats.chi2.pdf(2 * n * xi, 2 * n)  # the density of χ²(2n)/(2n) at ξ_q
    return np.sqrt(q * (1 - q) / (trials * f**2) + xi**2 / (n * trials))


def test_erlang_closed_form_limits():
    # 𝒩 = 1: exponential, p95 = −ln 0.05 · mean
    assert app.erlang_cv95(1) == pytest.approx(-np.log(0.05) - 1)
    # large 𝒩: Gaussian limit z/√𝒩
    assert app.erlang_cv95(10_000) == pytest.approx(app.gaussian_cv95(10_000), rel=0.01)
    for n in (1, 2, 5, 10, 50, 200):
        assert app.erlang_cv95(n) == pytest.approx(erlang_cv95(n), rel=1e-12)


def test_monte_carlo_agrees_with_erlang_within_mc_error():
    trials = 10_000
    rows = app.application_table([1, 2, 5, 10, 50, 200], trials=trials, seed=7)
    for row in rows:
        n = row["N"]
        assert row["cv95_erlang"] == pytest.approx(erlang_cv95(n), rel=1e-12)
        assert abs(row["cv95_mc"] - erlang_cv95(n)) < 4 * quantile_se_bound(n, trials), row
        assert row["cv_mc"] == pytest.approx(1 / np.sqrt(n), rel=0.05)


@pytest.mark.parametrize("n", [1, 5, 50])
def test_the_monte_carlo_error_bars_are_calibrated(n):
    """Repeated over 400 seeds: the spread of CV₉₅ matches the reported cv95_mc_se (√mean SE² within
    ±10 %: 1.09, 1.04, 1.04 at 𝒩 = 1, 5, 50; the quantile's interval alone, before the delta method, was
    26–55 % too wide), and the interval covers the true CV₉₅ (the χ² oracle) about 95 % of the time, checked
    both ways: not too narrow (< 0.95 − 4 SE), not too wide (> 0.95 + 4 SE, which an interval twice
    too wide would reach: it covers 99.99 %)."""
    reps, trials = 400, 2_000
    truth = erlang_cv95(n)
    rows = [app.application_table([n], trials=trials, seed=1000 + k)[0] for k in range(reps)]
    estimates = np.array([r["cv95_mc"] for r in rows])
    ses = np.array([r["cv95_mc_se"] for r in rows])
    assert abs(np.sqrt(np.mean(ses**2)) / np.std(estimates, ddof=1) - 1) < 0.1  # √mean SE², as everywhere
    # the sample quantile's O(1/trials) bias is small next to one estimate's error
    assert abs(np.mean(estimates) - truth) < 0.25 * np.mean(ses)
    coverage = np.mean([r["cv95_mc_ci"][0] <= truth <= r["cv95_mc_ci"][1] for r in rows])
    rms = np.sqrt(np.mean(ses**2)) / np.std(estimates, ddof=1)
    print(
        f"\nCALIBRATION frame Monte Carlo CV95 N={n}: SE/spread {rms:.3f} (mean SE {np.mean(ses) / np.std(estimates, ddof=1):.3f}), coverage {coverage:.3f}"
    )
    binomial_se = np.sqrt(0.95 * 0.05 / reps)
    assert abs(coverage - 0.95) < 4 * binomial_se, coverage


def test_measured_sample_bootstrap():
    rng = np.random.default_rng(3)
    measured = rng.exponential(5.0, 4000)
    rows = app.application_table([1, 10], trials=10_000, seed=1, empirical=measured)
    for row in rows:
        # an exponential measured sample gives the Erlang value up to its own sampling error
        assert row["cv95_measured"] == pytest.approx(erlang_cv95(row["N"]), abs=4 * row["cv95_measured_se"] + 0.03)
    # a narrower measured distribution (Gamma shape 4) gives a smaller CV₉₅ than the exponential
    narrow = app.application_table([10], trials=5_000, seed=2, empirical=rng.gamma(4.0, 1.0, 4000))[0]
    assert narrow["cv95_measured"] < 0.75 * erlang_cv95(10)


def test_seeded():
    a = app.application_table([3], trials=2000, seed=11)
    b = app.application_table([3], trials=2000, seed=11)
    c = app.application_table([3], trials=2000, seed=12)
    assert a == b
    assert a[0]["cv95_mc"] != c[0]["cv95_mc"] and a[0]["mean_mc"] != c[0]["mean_mc"]  # the seed is used
