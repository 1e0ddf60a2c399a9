"""Fits and tests (src/granular/stats/sample_stats/) on synthetic samples with known parameters, and the
ensemble profile's gravity regression (src/granular/physics/gravity_fit.py)."""

import numpy as np
import pytest
from scipy import stats

from granular.physics import gravity_fit
from granular.stats import sample_stats as st

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)


@pytest.fixture
def rng():
    return np.random.default_rng(20240501)


def test_sample_mean(rng):
    x = rng.normal(3.0, 2.0, 4000)
    m = st.sample_mean(x)
    assert m["n"] == 4000 and m["se"] == pytest.approx(2.0 / np.sqrt(4000), rel=0.05)
    assert abs(m["mean"] - 3.0) < 4 * m["se"]
    assert m["ci"] == pytest.approx(stats.t.interval(0.95, 3999, loc=m["mean"], scale=m["se"]), rel=1e-12)


def test_sample_mean_interval_is_students_and_covers_at_small_m(rng):
    """At M = 5 the t interval covers a normal mean 95 % of the time; the normal one would
    cover ~88 % (so the test tells them apart: 4000 draws, SE of the coverage 0.0035)."""
    x = rng.normal(1.0, 2.0, 5)
    m = st.sample_mean(x, 0.9)
    assert m["ci"] == pytest.approx(stats.t.interval(0.9, 4, loc=np.mean(x), scale=stats.sem(x)), rel=1e-12)
    hits = [lo <= 1.0 <= hi for lo, hi in (st.sample_mean(rng.normal(1.0, 2.0, 5))["ci"] for _ in range(4000))]
    assert abs(np.mean(hits) - 0.95) < 0.012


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


@pytest.mark.parametrize("n", [8, 16, 60])
def test_laplace_location_interval_is_calibrated(n):
    """The fitted Laplace location's interval (median_ci: order statistics interpolated as
    Hettmansperger and Sheather's) covers the true median 95 % of the time on Laplace samples of an
    ensemble's size (4000 of them, within 4 binomial SEs both ways); the plain order statistics it
    interpolates from cover what their ranks give, 1 − 2 P(Binomial(n, ½) < k) (99.2 % at n = 8), and the
    asymptotic median ± 1.96·b/√n it replaced covers 85 % at n = 8."""
    rng = np.random.default_rng([38, n])
    x = rng.laplace(2.0, 1.3, (4000, n))
    cis = np.array([st.median_ci(v) for v in x])
    hits = (cis[:, 0] <= 2.0) & (2.0 <= cis[:, 1])
    k = int(stats.binom.ppf(0.025, n, 0.5))
    exact = 1 - 2 * stats.binom.cdf(k - 1, n, 0.5)
    s = np.sort(x, axis=1)
    plain = (s[:, k - 1] <= 2.0) & (2.0 <= s[:, n - k])
    print(
        f"\nCALIBRATION Laplace location n={n}: coverage {hits.mean():.3f} (the plain order statistics {plain.mean():.3f}, their ranks give {exact:.3f})"
    )
    assert st.laplace_analysis(x[0], 2.0, n_mc=0)["fitted"]["loc_ci"] == st.median_ci(x[0])
    assert coverage_within(hits) and coverage_within(plain, exact)
    assert np.all((s[:, k - 1] <= cis[:, 0]) & (cis[:, 1] <= s[:, n - k]))  # inside the plain interval
    assert (
        np.isnan(st.median_ci(x[0, :5])).all()
        and st.laplace_analysis(x[0, :5], 2.0, n_mc=0)["predicted_loc_in_ci"] is None
    )


def coverage_within(hits, level=0.95, reps=None):
    """Whether a coverage (or rejection) rate from `reps` repetitions is `level` within 4 binomial
    SEs, both ways: too narrow an interval (or too liberal a test) fails, and so does too wide a one
    (or too conservative a test)."""
    hits = np.asarray(hits, float)
    reps = reps or len(hits)
    return abs(hits.mean() - level) < 4 * np.sqrt(level * (1 - level) / reps)


def test_gamma_fit_shape_within_ci(rng):
    x = rng.gamma(1.6, 2.0, 5000)
    res = st.gamma_fit(x)
    assert abs(res["shape"] - 1.6) < 4 * res["shape_se"]
    lo, hi = res["shape_ci"]  # a large sample: the bootstrap's interval is the normal one, ± z·SE
    assert lo < res["shape"] < hi and (hi - lo) == pytest.approx(2 * 1.96 * res["shape_se"], rel=0.1)
    assert res["scale"] == pytest.approx(2.0, rel=0.1)
    assert st.gamma_fit(x, n_boot=200, seed=4)["shape_ci"] == st.gamma_fit(x, n_boot=200, seed=4)["shape_ci"]
    assert np.isnan(st.gamma_fit(x[:3])["shape_ci"]).all()


def test_gamma_fit_standard_errors_are_calibrated(rng):
    """Repeated samples (600 of 400 draws, shape 1.6): shape_se and scale_se match the spread of the
    estimates (within ±10 %), and shape_ci covers the true shape 95 % of the time, both ways."""
    fits = [st.gamma_fit(rng.gamma(1.6, 2.0, 400), n_boot=400, seed=k) for k in range(600)]
    shapes, scales = np.array([f["shape"] for f in fits]), np.array([f["scale"] for f in fits])
    assert np.mean([f["shape_se"] for f in fits]) == pytest.approx(np.std(shapes, ddof=1), rel=0.1)
    assert np.mean([f["scale_se"] for f in fits]) == pytest.approx(np.std(scales, ddof=1), rel=0.1)
    assert coverage_within([f["shape_ci"][0] <= 1.6 <= f["shape_ci"][1] for f in fits])


@pytest.mark.parametrize("n, k", [(8, 1.0), (8, 2.5), (16, 1.0), (16, 2.5)])
def test_gamma_shape_interval_is_calibrated_over_few_samples(n, k):
    """Over 800 Gamma samples of an ensemble's size, shape_ci (the parametric bootstrap of k̂/k at the
    bias-corrected shape) covers the true shape 95 % of the time, and its ×0.7 version fails. The
    interval k ± z·SE_Fisher it replaced covered 96–96.5 %, symmetric about a right-skewed MLE with an
    SE short of its spread (0.82–0.92 here: why gamma_fit calls that SE asymptotic)."""
    rng = np.random.default_rng([3839, n, int(10 * k)])
    fits = [st.gamma_fit(rng.gamma(k, 2.0, n), n_boot=400, seed=j) for j in range(800)]
    est = np.array([f["shape"] for f in fits])
    lo, hi = np.array([f["shape_ci"] for f in fits]).T
    hits = {s: (est + s * (lo - est) <= k) & (k <= est + s * (hi - est)) for s in (1.0, 0.7)}
    se = np.array([f["shape_se"] for f in fits])
    fisher = np.mean(np.abs(est - k) <= 1.96 * se)
    print(
        f"\nCALIBRATION gamma shape n={n} k={k}: coverage {hits[1.0].mean():.3f} (×0.7 {hits[0.7].mean():.3f}); "
        f"± z·SE_Fisher {fisher:.3f}, Fisher SE/spread {se_ratio(est, se):.3f}"
    )
    assert coverage_within(hits[1.0]) and not coverage_within(hits[0.7])
    assert se_ratio(est, se) < 0.95


def test_ks_pvalues_reject_a_true_exponential_at_their_nominal_rate(rng):
    """1000 exponential samples (n = 100) against their true mean: the KS p-value against the
    predicted exponential and the parametric-bootstrap (Lilliefors) one against the fitted exponential
    are ≤ 0.05 for 5 % of them, both ways: a plain kstest against the fitted exponential (no
    bootstrap) rejects far less often than that, and would fail here."""
    reps = 1000
    rejected = {"predicted": [], "fitted": []}
    for k in range(reps):
        res = st.exponential_analysis(rng.exponential(2.0, 100), 2.0, n_mc=99, seed=k)
        for which in rejected:
            rejected[which].append(res[which]["ks_pvalue"] <= 0.05)
    for which, hits in rejected.items():
        assert coverage_within(hits, level=0.05), (which, np.mean(hits))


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
    assert res["phi_star_ci_deg"] == pytest.approx(list(np.degrees(np.arctan(res["slope_ci"]))))


def test_linear_regression_intervals_are_calibrated(rng):
    """1000 repetitions: slope_ci and phi_star_ci_deg (the slope's interval mapped through arctan)
    cover the true slope and Φ* = 20° 95 % of the time, both ways."""
    x = np.linspace(1, 10, 12)
    fits = [st.linear_regression(x, np.tan(np.radians(20)) * x + rng.normal(0, 0.3, x.size)) for _ in range(1000)]
    assert coverage_within([f["slope_ci"][0] <= np.tan(np.radians(20)) <= f["slope_ci"][1] for f in fits])
    assert coverage_within([f["phi_star_ci_deg"][0] <= 20.0 <= f["phi_star_ci_deg"][1] for f in fits])


def test_mean_tensor_rotation(rng):
    th = np.radians(12.0)
    e1, e3 = np.array([-np.sin(th), np.cos(th)]), np.array([np.cos(th), np.sin(th)])
    mean = 3.0 * np.outer(e1, e1) + 1.0 * np.outer(e3, e3)
    T = mean + rng.normal(0, 0.3, (2000, 2, 2))
    res = st.mean_tensor_rotation(T, th)
    lo, hi = res["measured_ci_deg"]
    assert abs(res["difference_deg"]) < 2 * (hi - lo) and res["bounded"]
    assert not st.mean_tensor_rotation(T, 0.0)["predicted_in_ci"]
    # the predicted frame is compared modulo 180°: θ + 180° is the same frame
    turned = st.mean_tensor_rotation(T, th + np.pi)
    assert turned["predicted_in_ci"] == res["predicted_in_ci"]
    assert turned["difference_deg"] == pytest.approx(res["difference_deg"])


def principal_ensemble(rng, m, theta):
    """m tensors drawn as the hypothesis has them in the principal frame of angle θ (Σ₁₁ ~ Exp(3),
    Σ₃₃ ~ Exp(1), Σ₁₃ ~ Laplace(0, 0.6)) and rotated to x–h: the mean tensor's frame is θ exactly."""
    e1, e3 = np.array([-np.sin(theta), np.cos(theta)]), np.array([np.cos(theta), np.sin(theta)])
    R = np.stack([e3, e1], 1)
    P = np.zeros((m, 2, 2))
    P[:, 0, 0], P[:, 1, 1] = rng.exponential(1.0, m), rng.exponential(3.0, m)
    P[:, 0, 1] = P[:, 1, 0] = rng.laplace(0.0, 0.6, m)
    return np.einsum("ij,mjk,lk->mil", R, P, R)


@pytest.mark.parametrize("m", [8, 16])
def test_mean_tensor_rotation_interval_is_calibrated(m):
    """The rotation's interval (Fieller's) over M = 8 and 16 packings of heavy-tailed (exponential,
    Laplace) stresses covers the true θ 95 % of the time (within 4 binomial SEs of 600 ensembles, both
    ways). The expanded percentile bootstrap it replaced covered 94 % here, and 87 % over 8 cells whose
    deviator is weaker (tests/test_calibration_clusters.py)."""
    rng = np.random.default_rng([38, m])
    th = np.radians(12.0)
    hits = [st.mean_tensor_rotation(principal_ensemble(rng, m, th), th)["predicted_in_ci"] for k in range(600)]
    print(f"\nCALIBRATION rotation (Fieller) M={m}: coverage {np.mean(hits):.3f}")
    assert coverage_within(hits), np.mean(hits)


def shear_t(T, theta):
    """scipy's one-sample t statistic of the runs' shear stress in the frame of angle θ, the frame
    rotated here by its own matrix: e₁ = (−sin θ, cos θ) the major axis, e₃ = (cos θ, sin θ)."""
    e1, e3 = np.array([-np.sin(theta), np.cos(theta)]), np.array([np.cos(theta), np.sin(theta)])
    S = (T + np.swapaxes(T, 1, 2)) / 2
    return stats.ttest_1samp(np.einsum("i,nij,j->n", e1, S, e3), 0.0).statistic


def test_mean_tensor_rotation_interval_inverts_scipys_t_test(rng):
    """The interval is the set of frames whose mean shear scipy's t test does not reject: at its ends
    |t| is the t quantile (within the 0.05° grid), inside it below, just outside above; its centre θ
    is the frame of the mean tensor by the closed form; a weak deviator gives every angle, and fewer
    than two runs no interval."""
    th = np.radians(30.0)
    e1, e3 = np.array([-np.sin(th), np.cos(th)]), np.array([np.cos(th), np.sin(th)])
    T = 2.0 * np.outer(e1, e1) + np.outer(e3, e3) + rng.normal(0, 0.4, (16, 2, 2))
    res = st.mean_tensor_rotation(T, th)
    s = T.mean(0) + T.mean(0).T
    assert res["measured_deg"] == pytest.approx(np.degrees(0.5 * np.arctan2(-s[0, 1], (s[1, 1] - s[0, 0]) / 2)))
    lo, hi = np.radians(res["measured_ci_deg"])
    q = stats.t.ppf(0.975, 15)
    step = np.radians(0.05)
    for end, outward in ((lo, -1), (hi, 1)):
        assert abs(shear_t(T, end)) <= q < abs(shear_t(T, end + outward * step))
    assert all(abs(shear_t(T, a)) < q for a in np.linspace(lo + step, hi - step, 50))
    weak = rng.normal(0, 1.0, (8, 2, 2)) + np.eye(2)  # an isotropic mean: no frame is preferred
    w = st.mean_tensor_rotation(weak, 0.0)
    assert not w["bounded"] and w["measured_ci_deg"][1] - w["measured_ci_deg"][0] == pytest.approx(180.0)
    assert np.isnan(st.mean_tensor_rotation(T[:1], th)["measured_ci_deg"]).all()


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


def se_ratio(values, ses):
    """√mean(SE²) over the spread of the estimates: 1 when the SE is calibrated (the root mean square,
    since the variance is what an SE estimates without bias; the mean SE is c₄ ≈ 0.95 of it at M = 6
    even for an exact t theory)."""
    return float(np.sqrt(np.mean(np.asarray(ses) ** 2)) / np.std(values, ddof=1))


def test_gravity_fit_per_packing_standard_errors_are_calibrated(rng):
    """One packing's band profile with heavy-tailed (Laplace) band noise, 1500 times: H_se, gamma_se
    and porosity_se match the spread of the fits (√mean SE² within ±10 %), and H ± t·H_se, γ ± t·gamma_se
    (t of n_bands − 2 degrees of freedom) cover the truth 95 % of the time, both ways."""
    h = np.linspace(0.0125, 0.4375, 18)
    gamma, H, K0 = 2.1e4, 0.46, 0.55
    fits = []
    for _ in range(1500):
        szz = gamma * (H - h) + rng.laplace(0, 60, h.size)
        fits.append(gravity_fit.fit_gravity_profile(h, szz, K0 * szz, 2600.0, 9.81))
    t = stats.t.ppf(0.975, h.size - 2)
    for key, truth in (("H", H), ("gamma", gamma), ("porosity", 1 - gamma / (2600 * 9.81))):
        values, ses = np.array([f[key] for f in fits]), np.array([f[f"{key}_se"] for f in fits])
        cover = np.abs(values - truth) <= t * ses
        print(
            f"\nCALIBRATION gravity fit per packing {key}: SE/spread {se_ratio(values, ses):.3f}, coverage {cover.mean():.3f}"
        )
        assert se_ratio(values, ses) == pytest.approx(1.0, abs=0.1), key
        assert coverage_within(cover), key


def offset_ensemble(rng, m, h, gamma=2.1e4, H=0.46, K0=0.55, sd_H=0.003, noise=40.0):
    """Band profiles of m packings whose H differ (sd 3 mm; γ = γH/H_k·(1 + 0.3 %): the weight fixes
    γH), K₀ differs by 0.01, and Laplace band noise: the packing-to-packing offsets real ensembles have."""
    Hk = H + rng.normal(0, sd_H, m)
    gk = gamma * H / Hk * (1 + rng.normal(0, 0.003, m))
    Kk = K0 + rng.normal(0, 0.01, m)
    szz = gk[:, None] * (Hk[:, None] - h) + rng.laplace(0, noise, (m, h.size))
    sxx = (Kk * gk)[:, None] * (Hk[:, None] - h) + rng.laplace(0, noise, (m, h.size))
    return szz, sxx


@pytest.mark.parametrize("m", [6, 16])
def test_ensemble_profile_standard_errors_are_calibrated(m):
    """The ensemble-mean profile's fit over M = 6 and 16 packings with packing-to-packing offsets in
    H, γ and K₀ (offset_ensemble), 800 ensembles: its jackknife-over-packings SEs match the spread of
    the fits (√mean SE² within ±10 %) and the t(M − 1) intervals cover the population's values 95 %
    of the time, both ways. The OLS residual SE of the mean profile's regression, which the fit gave
    before, is less than 0.6 of the spread here (measured 0.4): it cannot see the offsets."""
    rng = np.random.default_rng([38, m])
    h = np.linspace(0.0125, 0.4375, 18)
    big = np.random.default_rng(0)  # the population's mean profile: E[γ_k](H* − h) with E[γ_k H_k] = γH
    Hk = 0.46 + big.normal(0, 0.003, 2_000_000)
    gk = 2.1e4 * 0.46 / Hk * (1 + big.normal(0, 0.003, Hk.size))
    truth = {"gamma": gk.mean(), "H": (gk * Hk).mean() / gk.mean(), "K0": 0.55}
    truth["porosity"] = 1 - truth["gamma"] / (2600 * 9.81)
    fits, ols = [], []
    for _ in range(800):
        szz, sxx = offset_ensemble(rng, m, h)
        fits.append(gravity_fit.ensemble_profile(h, szz, sxx, 2600.0, 9.81))
        ols.append(gravity_fit.fit_gravity_profile(h, szz.mean(0), sxx.mean(0), 2600.0, 9.81)["H_se"])
    t = stats.t.ppf(0.975, m - 1)
    for key in ("H", "gamma", "porosity", "K0"):
        values, ses = np.array([f[key] for f in fits]), np.array([f[f"{key}_se"] for f in fits])
        cover = np.abs(values - truth[key]) <= t * ses
        print(
            f"\nCALIBRATION ensemble profile M={m} {key}: SE/spread {se_ratio(values, ses):.3f}, coverage {cover.mean():.3f}"
        )
        assert se_ratio(values, ses) == pytest.approx(1.0, abs=0.1), key
        assert coverage_within(cover), key
    assert se_ratio([f["H"] for f in fits], ols) < 0.6
    assert fits[0]["se_method"] == f"jackknife over the {m} packings" and fits[0]["n_packings"] == m


@pytest.mark.parametrize("m", [6, 16])
def test_per_packing_means_are_calibrated(m):
    """The scenes table's H, γ, n and K₀: the mean of the per-packing fits with sample_mean's SE over
    the M packings (SD/√M) and its t interval, over 800 ensembles with packing-to-packing offsets
    (offset_ensemble): the SE within ±10 % of the spread of the means (√mean SE²), the interval covering
    the population's mean of the fits 95 % of the time, both ways."""
    rng = np.random.default_rng([3838, m])
    h = np.linspace(0.0125, 0.4375, 18)
    population = [
        gravity_fit.fit_gravity_profile(h, *p, 2600.0, 9.81) for p in zip(*offset_ensemble(rng, 20000, h), strict=True)
    ]
    keys = ("H", "gamma", "porosity", "K0")
    truth = {k: np.mean([f[k] for f in population]) for k in keys}
    means = {k: [] for k in keys}
    for _ in range(800):
        fits = [
            gravity_fit.fit_gravity_profile(h, *p, 2600.0, 9.81) for p in zip(*offset_ensemble(rng, m, h), strict=True)
        ]
        for k in keys:
            means[k].append(st.sample_mean([f[k] for f in fits]))
    for k in keys:
        values, ses = np.array([v["mean"] for v in means[k]]), np.array([v["se"] for v in means[k]])
        cover = [v["ci"][0] <= truth[k] <= v["ci"][1] for v in means[k]]
        print(
            f"\nCALIBRATION per-packing mean M={m} {k}: SE/spread {se_ratio(values, ses):.3f}, coverage {np.mean(cover):.3f}"
        )
        assert se_ratio(values, ses) == pytest.approx(1.0, abs=0.1), k
        assert coverage_within(cover), k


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


def test_york_regression_reduces_to_least_squares_without_errors_in_x(rng):
    """With no error in x and equal errors in y, York's line is the least-squares one, with York's SE
    (scaled by the Birge ratio when the points scatter more than their errors) equal to OLS's when
    the stated errors are the residual scatter; an error in x steepens the line by undoing attenuation."""
    x = np.linspace(0.0, 5.0, 12)
    y = 0.3 * x + rng.normal(0.0, 0.2, x.size)
    ols = st.linear_regression(x, y)
    york = st.york_regression(x, y, np.zeros_like(x), np.full_like(x, 0.2))
    assert york["slope"] == pytest.approx(ols["slope"], rel=1e-9)
    assert york["intercept"] == pytest.approx(ols["intercept"], rel=1e-9)
    resid = np.sqrt(np.sum((y - ols["intercept"] - ols["slope"] * x) ** 2) / (x.size - 2))
    york_s = st.york_regression(x, y, np.zeros_like(x), np.full_like(x, resid * 0.999))
    assert york_s["slope_se"] == pytest.approx(ols["slope_se"], rel=1e-6)  # χ²/(n − 2) just above 1
    xn = x + rng.normal(0.0, 0.8, x.size)  # x measured with an error of its own
    assert (
        st.york_regression(xn, y, np.full_like(x, 0.8), np.full_like(x, 0.2))["slope"]
        > st.linear_regression(xn, y)["slope"]
    )


def test_mean_ratio_test_against_its_closed_form(rng):
    """With one expected value c for every sample, the log ratio's delta-method SE is s/(√n·x̄), so
    t = √n·x̄·log(x̄/c)/s and p = 2·P(T₍ₙ₋₁₎ > |t|) (scipy's t law); the interval of the ratio is
    (x̄/c)·exp(∓t₀.₉₇₅·SE); the differences, as mean_difference_test has them. A mean 30 % above the
    expected values is found at n = 400; a component whose mean is not positive falls back to the
    t test of the differences."""
    x, c = rng.exponential(2.0, 12), 1.7
    res = st.mean_ratio_test(x, np.full(12, c))
    se = np.std(x, ddof=1) / (np.sqrt(12) * x.mean())
    assert res["log_ratio_se"] == pytest.approx(se)
    assert res["t"] == pytest.approx(np.log(x.mean() / c) / se)
    assert res["pvalue"] == pytest.approx(2 * stats.t.sf(abs(res["t"]), 11))
    q = stats.t.ppf(0.975, 11)
    assert res["ratio_ci"] == pytest.approx([x.mean() / c * np.exp(-q * se), x.mean() / c * np.exp(q * se)])
    assert res["mean_difference"] == pytest.approx(x.mean() - c) and res["df"] == 11
    assert res["pass"] == (res["ratio_ci"][0] <= 1.0 <= res["ratio_ci"][1])
    E = 0.3 * (1 + rng.normal(0, 0.05, 400))
    assert st.mean_ratio_test(rng.exponential(1.3 * E), E)["pass"] is False
    shear = st.mean_ratio_test(rng.laplace(-1.0, 0.5, 12), np.zeros(12))
    assert shear["method"] == "t test of the differences" and "ratio" not in shear
