"""Fits and tests (granular/sample_stats.py) on synthetic samples with known parameters, and the
ensemble profile's gravity regression (granular/gravity_fit.py)."""

import numpy as np
import pytest

from granular import gravity_fit
from granular import sample_stats as st


@pytest.fixture
def rng():
    return np.random.default_rng(20240501)


def test_sample_mean(rng):
    x = rng.normal(3.0, 2.0, 4000)
    m = st.sample_mean(x)
    assert m["n"] == 4000 and m["se"] == pytest.approx(2.0 / np.sqrt(4000), rel=0.05)
    assert abs(m["mean"] - 3.0) < 4 * m["se"]
    assert m["ci"][1] - m["ci"][0] == pytest.approx(2 * 1.96 * m["se"], rel=1e-3)


def test_exponential_recovers_mean_and_tests(rng):
    hits = 0
    for _ in range(40):  # the 95 % interval covers the true mean about 38 times in 40
        x = rng.exponential(2.5, 300)
        res = st.exponential_analysis(x, 2.5, n_mc=0)
        hits += res["predicted_in_ci"]
    assert hits >= 33
    x = rng.exponential(2.5, 2000)
    res = st.exponential_analysis(x, 2.5, n_mc=99, seed=1)
    lo, hi = res["fitted"]["scale_ci"]
    assert abs(res["fitted"]["scale"] - 2.5) < 2 * (hi - lo)  # 4 standard errors
    assert res["predicted"]["ks_pvalue"] > 0.01 and res["fitted"]["ks_pvalue"] > 0.01
    # a wrong predicted mean (20 % off) is rejected at this size
    assert st.exponential_analysis(x, 3.0, n_mc=0)["predicted"]["ks_pvalue"] < 0.01


def test_ks_rejects_gamma_as_exponential(rng):
    # Gamma with shape 2 is not exponential: the fitted-exponential KS (Lilliefors-corrected) rejects
    x = rng.gamma(2.0, 1.0, 1000)
    res = st.exponential_analysis(x, 2.0, n_mc=199, seed=2)
    assert res["fitted"]["ks_pvalue"] < 0.01 and res["predicted"]["ks_pvalue"] < 0.01
    assert "goodness_of_fit" in res["fitted"]["ks_pvalue_method"]


def test_laplace_recovers_diversity(rng):
    x = rng.laplace(0.0, 1.7, 3000)
    res = st.laplace_analysis(x, 0.0, n_mc=99, seed=3)
    lo, hi = res["predicted"]["scale_ci"]
    assert abs(res["predicted"]["scale"] - 1.7) < 2 * (hi - lo)
    lo, hi = res["fitted"]["loc_ci"]
    assert abs(res["fitted"]["loc"]) < 2 * (hi - lo)
    assert res["predicted"]["ks_pvalue"] > 0.01 and res["fitted"]["ks_pvalue"] > 0.01
    # Gaussian shear is rejected as Laplace
    g = rng.normal(0.0, 1.7, 3000)
    assert st.laplace_analysis(g, 0.0, n_mc=199, seed=4)["fitted"]["ks_pvalue"] < 0.01


def test_gamma_fit_shape_within_ci(rng):
    x = rng.gamma(1.6, 2.0, 5000)
    res = st.gamma_fit(x)
    assert abs(res["shape"] - 1.6) < 4 * res["shape_se"]
    assert res["shape_ci"][0] < res["shape"] < res["shape_ci"][1]
    assert res["scale"] == pytest.approx(2.0, rel=0.1)


@pytest.mark.parametrize(
    "family, draw, kind",
    [
        ("exponential", lambda r: r.exponential(1.0, 3000), "normal"),
        ("gamma", lambda r: r.gamma(2.5, 1.0, 3000), "normal"),
        ("gaussian", lambda r: r.normal(10.0, 1.0, 3000), "normal"),
        ("laplace", lambda r: r.laplace(0.0, 1.0, 3000), "shear"),
        ("gaussian", lambda r: r.normal(0.0, 1.0, 3000), "shear"),
    ],
)
def test_aic_picks_generating_family(rng, family, draw, kind):
    res = st.compare_families(draw(rng), kind)
    if family == "exponential":
        # Gamma nests the exponential: it can only win by < 2 AIC units (its extra parameter)
        assert res["best"] in ("exponential", "gamma")
        assert res["families"]["exponential"]["delta_aic"] < 2.0 + 1e-9
    else:
        assert res["best"] == family


def test_linear_regression_ci(rng):
    x = np.linspace(1, 10, 30)
    y = 0.0 + np.tan(np.radians(20)) * x + rng.normal(0, 0.05, x.size)
    res = st.linear_regression(x, y)
    assert abs(res["slope"] - np.tan(np.radians(20))) < 4 * res["slope_se"]
    assert abs(res["intercept"]) < 4 * res["intercept_se"]
    assert res["phi_star_deg"] == pytest.approx(20, abs=0.5)
    assert res["phi_star_ci_deg"][0] < res["phi_star_deg"] < res["phi_star_ci_deg"][1]


def test_mean_tensor_rotation(rng):
    th = np.radians(12.0)
    e1, e3 = np.array([-np.sin(th), np.cos(th)]), np.array([np.cos(th), np.sin(th)])
    mean = 3.0 * np.outer(e1, e1) + 1.0 * np.outer(e3, e3)
    T = mean + rng.normal(0, 0.3, (2000, 2, 2))
    res = st.mean_tensor_rotation(T, th, n_boot=300, seed=5)
    lo, hi = res["measured_ci_deg"]
    assert lo < res["measured_deg"] < hi and abs(res["difference_deg"]) < 2 * (hi - lo)
    assert not st.mean_tensor_rotation(T, 0.0, n_boot=300, seed=5)["predicted_in_ci"]


def test_mean_and_spread_adds_the_values_own_errors():
    mean, sd = st.mean_and_spread([1.0, 3.0, np.nan], se=[0.5, 0.5, np.nan])
    assert mean == 2.0 and sd == pytest.approx(np.sqrt(2.0 + 0.25))
    assert st.mean_and_spread([4.0]) == (4.0, 0.0)
    assert all(np.isnan(st.mean_and_spread([np.nan])))


def test_ensemble_profile(rng):
    h = np.linspace(0.0125, 0.4375, 18)
    gamma, H, K0 = 2.1e4, 0.46, 0.55
    szz = gamma * (H - h) + rng.normal(0, 50, (6, h.size))
    sxx = K0 * gamma * (H - h) + rng.normal(0, 50, (6, h.size))
    res = gravity_fit.ensemble_profile(h, szz, sxx, 2600.0, 9.81)
    assert res["H"] == pytest.approx(H, abs=4 * res["H_se"] + 1e-4)
    assert res["gamma"] == pytest.approx(gamma, abs=4 * res["gamma_se"])
    assert res["K0"] == pytest.approx(K0, rel=0.02) and res["r2"] > 0.99
    assert res["porosity"] == pytest.approx(1 - gamma / (2600 * 9.81), abs=0.01)


def test_mean_difference_test_has_its_stated_size_and_power(rng):
    """Paired differences d_i = Σ_i − E_i with Σ_i ~ Exp(E_i) (the hypothesis, each packing its own
    expected value E_i): the one-sample t test rejects mean(d) = 0 at size α = 0.05. 2000 ensembles of
    400 packings: the rejection rate's binomial SE is sqrt(0.05·0.95/2000) = 0.0049; the t test is a
    little liberal on skewed differences (0.051 seen here), so allow 4 SE around 0.05."""
    reps, n = 2000, 400
    rejected = 0
    for _ in range(reps):
        E = 0.3 * (1 + rng.normal(0, 0.05, n))
        res = st.mean_difference_test(rng.exponential(E) - E, level=0.95)
        rejected += not res["pass"]
    assert abs(rejected / reps - 0.05) < 4 * np.sqrt(0.05 * 0.95 / reps)
    # a mean 20 % above the expected values is found at this n (the test has power); the report gives t, p
    E = np.full(n, 0.3)
    res = st.mean_difference_test(rng.exponential(1.2 * E) - E)
    assert res["pass"] is False and res["t"] > 0 and res["size"] == pytest.approx(0.05)
    assert res["mean_difference"] == pytest.approx(0.06, abs=4 * res["se_difference"])
    # undefined: too few values or no spread
    assert st.mean_difference_test([1.0])["pass"] is None
    assert st.mean_difference_test(np.zeros(5))["pass"] is None
