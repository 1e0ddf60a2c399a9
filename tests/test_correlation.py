"""The correlation estimator and the window-mean frame (src/granular/stats/correlation.py) on synthetic fields
whose answer is known: an exponential kernel of known length, independent draws, iid exponential
grains (the Erlang law) and a correlated exponential field (a larger CV₉₅, as its N_eff predicts);
the continuum normalisation removes the gravity gradient; hypothesis (iii) sees a shear whose spread
follows the normal stress though the two are uncorrelated."""

import numpy as np
import pytest
from scipy import stats

from granular.stats import correlation as co
from granular.stats import grain_bands, normal_shear
from granular.studies import application, measured_frame

D = 0.01
CFG = {"bin_width_D": 0.5, "max_distance_D": 20.0, "max_lag": 20, "block_grains": 25, "min_units": 8, "bootstrap": 300}
APP = {"quantile": 0.95, "trials": 4000}


def ou_field(rng, n, ell):
    """Gaussian field on jittered positions ≈ one grain per D with correlation exp(−r/ℓ) (r in D):
    the Ornstein–Uhlenbeck recursion, exact for any spacing. ℓ = 0: independent."""
    x = np.sort(np.arange(n) + rng.uniform(-0.3, 0.3, n))
    z = rng.normal(size=n)
    if ell > 0:
        for i in range(1, n):
            phi = np.exp(-(x[i] - x[i - 1]) / ell)
            z[i] = phi * z[i - 1] + np.sqrt(1 - phi**2) * z[i]
    return x * D, z


def band(x, values):
    """A packing_band-like dict whose three components all carry `values` (a ratio of mean 1)."""
    return {
        "x": x,
        "ratio": {c: values for c in grain_bands.COMPONENTS},
        "residual": {c: values - 1.0 for c in grain_bands.COMPONENTS},
    }


def exponential_field(rng, n, ell):
    """Exponential marginal of mean 1 through a Gaussian copula of the OU field: correlated grains
    with the hypothesis' own marginal."""
    x, z = ou_field(rng, n, ell)
    return band(x, -np.log(stats.norm.sf(z)))


@pytest.mark.quick
@pytest.mark.parametrize("packings,grains,rel", [(20, 300, 0.1), (1, 3000, 0.3)], ids=["ensemble", "one wide packing"])
def test_recovers_the_length_of_an_exponential_kernel(packings, grains, rel):
    """rel: the fit's tolerance, an ensemble's bins against one record's (whose ℓ̂ varies between
    seeds, 13 % over 12 of them: the fit of one band of 3000 grains)."""
    rng = np.random.default_rng([1, packings])
    ell = 3.0
    bands = [band(*(lambda x, z: (x, 1.0 + 0.3 * z))(*ou_field(rng, grains, ell))) for _ in range(packings)]
    res = co.band_correlation(bands, D, CFG, [1, 10, 100], seed=2)
    zz = res["components"]["zz"]
    assert res["resampling"] == ("packings" if packings > 1 else "blocks of 25 grains (fewer than 8 packings)")
    assert zz["length_D"] == pytest.approx(ell, rel=rel)  # the fit has no interval (correlation.py)
    assert "length_se_D" not in zz and "amplitude_ci" not in zz
    assert zz["amplitude"] == pytest.approx(1.0, abs=0.1)
    assert zz["correlated"] and zz["white_noise_pvalue"] < 1e-6
    # the integral scale of c exp(−r/ℓ) up to 20 D is cℓ(1 − e^{−20/ℓ})
    assert abs(zz["integral_scale_D"] - ell * (1 - np.exp(-20 / ell))) < 3 * zz["integral_scale_se_D"]


@pytest.mark.quick
def test_independent_draws_give_no_correlation():
    rng = np.random.default_rng(7)
    bands = [band(np.sort(rng.uniform(0, 3.0, 300)), rng.exponential(1.0, 300)) for _ in range(20)]
    res = co.band_correlation(bands, D, CFG, [10, 100], seed=3)
    zz = res["components"]["zz"]
    rho, se = np.array(zz["rho_r"]), np.array(zz["rho_r_se"])
    assert np.all(np.abs(rho) < 4 * se)
    assert zz["white_noise_pvalue"] > 0.01 and not zz["correlated"]
    lo, hi = zz["integral_scale_ci_D"]
    assert lo < 0 < hi
    for i in range(2):  # f(𝒩) = 1: N_eff = 𝒩
        assert zz["inflation_ci"][0][i] < 1 < zz["inflation_ci"][1][i]
    assert abs(zz["rho_lag"][0]) < 4 * zz["rho_lag_se"][0]


@pytest.mark.quick
def test_window_mean_of_independent_exponential_grains_is_erlang():
    rng = np.random.default_rng(11)
    bands = [band(np.arange(500) * D, rng.exponential(1.0, 500)) for _ in range(40)]
    corr = co.band_correlation(bands, D, CFG, [1, 5, 10, 20, 50], seed=4)
    rows = measured_frame.frame_table(bands, corr, CFG, APP, seed=4)
    for r in rows:
        lo, hi = r["cv95_windows_ci"]
        assert lo < r["cv95_erlang"] < hi, r
        assert r["cv95_windows"] == pytest.approx(r["cv95_erlang"], rel=0.1)
        assert abs(r["cv95_independent"] - r["cv95_erlang"]) < 4 * r["cv95_independent_se"] + 0.01
        lo, hi = r["cv95_predicted_ci"]
        assert lo < r["cv95_erlang"] < hi, r


@pytest.mark.quick
def test_window_mean_of_a_correlated_field_follows_its_effective_n():
    rng = np.random.default_rng(12)
    bands = [exponential_field(rng, 500, 2.0) for _ in range(40)]
    corr = co.band_correlation(bands, D, CFG, [5, 10, 20, 50], seed=5)
    rows = measured_frame.frame_table(bands, corr, CFG, APP, seed=5)
    for r in rows:
        lo, hi = r["cv95_windows_ci"]
        assert lo > 1.3 * r["cv95_erlang"], r  # larger than the Erlang law, clearly
        assert abs(r["cv95_independent"] - r["cv95_erlang"]) < 4 * r["cv95_independent_se"] + 0.01
        assert r["n_eff"] < 0.6 * r["N"]
        # the N_eff prediction lies within the measured interval, and the windows' own N_eff agrees
        assert lo < r["cv95_predicted"] < hi, r
        assert r["n_eff_windows"] == pytest.approx(r["n_eff"], rel=0.2)


@pytest.mark.quick
def test_windows_slide_over_adjacent_grains_and_never_across_packings():
    assert np.allclose(measured_frame.window_means([1, 2, 3, 4], 2), [1.5, 2.5, 3.5])
    assert len(measured_frame.window_means([1, 2], 3)) == 0
    cfg = dict(CFG, min_units=2, bootstrap=0)
    out = measured_frame.measured_frame([np.ones(10), np.full(10, 3.0)], 5, cfg)
    assert out["n_windows"] == 12 and out["n_disjoint_windows"] == 4
    # every window lies inside one packing: means 1 and 3 only, the 95 % quantile is 3 and p̄ = 2
    assert out["cv95_windows"] == pytest.approx(0.5)


@pytest.mark.quick
def test_normalisation_by_the_local_continuum_removes_the_gravity_gradient():
    """Independent exponential grains of mean γ(H − h), in a band whose grains wander in height along x
    (nearby grains at nearby depths) and in packings of different H: divided by one band-wide
    γ(H − h_b) they look correlated (neighbours share a depth, a packing shares its H); divided by
    each grain's own continuum value they are independent again."""
    rng = np.random.default_rng(13)
    gamma, n, h_b = 2.0e4, 1000, 0.1
    normalised, raw = [], []
    for k in range(16):
        H = 0.5 + rng.normal(0.0, 0.03)
        x = rng.uniform(-0.5, 0.5, n)
        h = h_b + 0.04 * np.sin(2 * np.pi * x / 0.3 + k)
        szz = gamma * (H - h) * rng.exponential(1.0, n)
        stress = np.zeros((n, 2, 2))
        stress[:, 1, 1], stress[:, 0, 0] = szz * 1e-4, 0.5 * szz * 1e-4
        normalised.append(
            grain_bands.packing_band(
                x,
                h,
                stress,
                np.full(n, 1e-4),
                {"H": H, "gamma": gamma, "K0": 0.5},
                0.0,
                "surface",
                h_b,
                0.05,
                {"x_min": -0.5, "x_max": 0.5, "floor_h": 0.0},
                0.0,
            )
        )
        order = np.argsort(x)
        raw.append(band(x[order], szz[order] / (gamma * (0.5 - h_b))))
    norm = co.band_correlation(normalised, D, CFG, [10], seed=6)["components"]["zz"]
    plain = co.band_correlation(raw, D, CFG, [10], seed=6)["components"]["zz"]
    assert norm["white_noise_pvalue"] > 0.01 and not norm["correlated"]
    # the raw ratio's net correlation lies above the normalised one's interval (its own expanded
    # bootstrap interval over 16 packings reaches 0: the packings' shared H is one draw each)
    assert plain["white_noise_pvalue"] < 1e-6 and plain["integral_scale_D"] > norm["integral_scale_ci_D"][1]
    assert np.allclose(normalised[0]["ratio"]["zz"] - normalised[0]["residual"]["zz"], 1.0)
    assert len(normalised[0]["x"]) == n and np.all(np.diff(normalised[0]["x"]) >= 0)


@pytest.mark.quick
def test_scene_bands_one_per_control_height():
    measurement = {
        "points": {"O": [0.0, 0.35], "A": [0.08, 0.35], "C": [0.0, 0.1]},
        "profile": {"wall_clearance": 0.05},
        "packing_sample": {"point": "C", "band_half_height": 0.004, "wall_clearance": 0.2},
    }
    bands = grain_bands.scene_bands(measurement, D, {"band_half_height_D": 0.5})
    assert [(b["h"], b["points"], b["half_height"], b["wall_clearance"], b["packing_sample"]) for b in bands] == [
        (0.1, ["C"], 0.004, 0.2, True),
        (0.35, ["O", "A"], 0.005, 0.05, False),
    ]


@pytest.mark.quick
def test_normal_shear_sees_a_dependence_that_leaves_the_shear_uncorrelated():
    rng = np.random.default_rng(14)
    n = 2000
    s11, s33 = rng.exponential(2.0, n), rng.exponential(1.0, n)

    def tensors(s13):
        return np.stack([np.stack([s33, s13], -1), np.stack([s13, s11], -1)], -2)  # θ = 0: 1 = z, 3 = x

    independent = normal_shear.normal_shear(
        tensors(rng.laplace(0.0, 0.5, n)), 0.0, {"13": 0.0, "xz": 0.0}, n_resamples=200
    )
    assert independent["11-13"]["independent"] and independent["zz-xz"]["independent"]
    scaled = normal_shear.normal_shear(
        tensors(rng.laplace(0.0, 1.0, n) * s11 * 0.3), 0.0, {"13": 0.0, "xz": 0.0}, n_resamples=200
    )
    e = scaled["11-13"]
    assert e["spearman_ci"][0] < 0 < e["spearman_ci"][1]  # uncorrelated (ranks) ...
    assert e["pearson_abs_ci"][0] > 0.3 and not e["independent"]  # ... but not independent
    assert scaled["33-13"]["independent"]  # Σ₃₃ does not set the shear here


@pytest.mark.quick
def test_independent_draws_of_the_application_agree_with_erlang():
    """The frame's independent-draw column is application.py's Monte Carlo from the band marginal."""
    rng = np.random.default_rng(15)
    p = application.frame_pressures(application.empirical_sampler(rng.exponential(1.0, 20000)), 10, 4000, rng)
    assert application.cv95_monte_carlo(p)["cv95"] == pytest.approx(application.erlang_cv95(10), abs=0.04)


@pytest.mark.quick
def test_batched_bootstrap_is_the_resample_by_resample_one():
    """unit_bootstrap's batched statistic (every resample at once) gives what calling it per resample
    gives, and the measured frame's weighted quantile is np.quantile of the repeated windows."""
    rng = np.random.default_rng(16)
    bands = [exponential_field(rng, 80, 1.5) for _ in range(10)]
    units, n_units = co.unit_ids([80] * 10, 25, 8)
    s = co.pair_sums(bands, units, n_units, D, 0.5, 20.0, 20)

    def one(w):
        rho_r, rho_k, m, v, np_r, _ = co.correlations(s, w)
        fits = co.exponential_fits((np.arange(40) + 0.5) * 0.5, rho_r, np_r, 20.0)
        return np.concatenate(
            [rho_r.ravel(), rho_k.ravel(), fits.ravel(), co.variance_inflation(rho_k, [5, 20]).ravel()]
        )

    def batch(W):
        return np.stack([one(w) for w in W])  # the batched call's contract, row by row

    a = co.unit_bootstrap(one, n_units, 60, 0.95, 3)
    b = co.unit_bootstrap(batch, n_units, 60, 0.95, 3, batched=True)
    for x, y in zip(a, b, strict=True):
        assert np.allclose(x, y, equal_nan=True)
    # the vectorised correlations over a (R, U) matrix equal one weighting at a time
    W = rng.integers(0, 3, (4, n_units)).astype(float)
    for got, want in zip(co.correlations(s, W), zip(*[co.correlations(s, w) for w in W], strict=True), strict=True):
        assert np.allclose(got, np.stack(want), equal_nan=True)
    p = np.sort(rng.exponential(1.0, 50))
    counts = rng.integers(0, 3, (5, 50)).astype(float)
    want = [measured_frame.cv_quantile(np.repeat(p, c.astype(int))) for c in counts]
    assert np.allclose(measured_frame.weighted_cv_quantile(p, counts), want)


@pytest.mark.quick
def test_packing_sample_units_follow_each_packing_along_x():
    """The packing sample's resampling units (independence_tests.sample_units): blocks of adjacent
    grains in x order within one packing, whatever order the samples are stored in; whole packings
    when there are enough of them."""
    import xarray as xr

    from granular.studies import independence_tests

    rng = np.random.default_rng(17)
    x = rng.permutation(np.arange(100) * D)
    ds = xr.Dataset({"sample_x": ("sample", x), "sample_seed": ("sample", np.full(100, 3))})
    units, n_units = independence_tests.sample_units(ds, {"block_grains": 25, "min_units": 8})
    assert n_units == 4
    assert np.array_equal(units, (np.argsort(np.argsort(x)) // 25))  # the rank along x sets the block
    seeds = np.repeat(np.arange(10), 10)
    ds = xr.Dataset({"sample_x": ("sample", rng.uniform(0, 1, 100)), "sample_seed": ("sample", seeds)})
    units, n_units = independence_tests.sample_units(ds, {"block_grains": 25, "min_units": 8})
    assert n_units == 10 and np.array_equal(units, seeds)


@pytest.mark.quick
def test_packing_sample_bp_point_errors_count_its_correlation():
    """The packing sample's b–P point (analysis.point_analysis with units): grains of one packing
    correlated along x have a P and b whose SEs, by blocks of 25 grains, exceed the SEs over
    independent grains by about √(design effect); York's line reads them (summary.bp_points)."""
    from granular import analysis

    rng = np.random.default_rng(18)
    n = 600
    x = np.sort(np.arange(n) + rng.uniform(-0.3, 0.3, n))
    z = np.zeros((3, n))
    e = rng.normal(size=(3, n))
    z[:, 0] = e[:, 0]
    for i in range(1, n):  # Ornstein–Uhlenbeck fields of length 3 grains
        phi = np.exp(-(x[i] - x[i - 1]) / 3.0)
        z[:, i] = phi * z[:, i - 1] + np.sqrt(1 - phi**2) * e[:, i]
    s11, s33, s13 = 2.0 + 0.5 * z[0], 1.0 + 0.3 * z[1], 0.4 * z[2]
    T = np.stack([np.stack([s33, s13], -1), np.stack([s13, s11], -1)], -2)  # θ = 0: 1 = z, 3 = x
    E = np.broadcast_to(np.array([[1.0, 0.0], [0.0, 2.0]]), (n, 2, 2))
    cfg = {"level": 0.95, "ks_mc": 0, "correlation": {"bootstrap": 300}}
    units = co.sample_units(x * D, np.zeros(n, int), 25, 8)
    plain = analysis.point_analysis(T, {"surface": E}, "surface", cfg)["b_P"]
    blocks = analysis.point_analysis(T, {"surface": E}, "surface", cfg, units=units)["b_P"]
    assert blocks["resampled"] == "24 units" and "b_se" not in plain
    assert blocks["P"] == pytest.approx(plain["P"])
    assert blocks["P_se"] > 1.8 * plain["P_se"]  # f = 1 + 2Σρ_k ≈ 6 for ℓ = 3 grains: √f ≈ 2.4
    assert blocks["b_se"] > 1.3 * np.std(np.abs(s13), ddof=1) / np.sqrt(n)  # |z| correlates as ~ρ²
    assert blocks["P_ci"][1] - blocks["P_ci"][0] > 1.8 * (plain["P_ci"][1] - plain["P_ci"][0])


@pytest.mark.quick
def test_zero_crossing_interval_inverts_the_band_by_hand():
    """Hand-made bands of ρ(r) at bin centres 0.25, 0.75, …: the interval runs from where the lower
    curve first reaches 0 (linear between centres) to where the upper one does; an upper curve that
    stays positive gives inf, a lower one already ≤ 0 in its first bin gives 0."""
    r = np.arange(6) * 0.5 + 0.25
    pairs = np.full(6, 100)
    low = np.array([0.6, 0.2, -0.2, -0.3, -0.1, 0.0])  # 0 between 0.75 and 1.25: at 1.0
    high = np.array([0.9, 0.7, 0.4, 0.1, -0.3, 0.2])  # 0 between 1.75 and 2.25: at 1.75 + 0.5·0.25
    assert co.zero_crossing_interval(r, low, high, pairs) == pytest.approx([1.0, 1.875])
    assert co.zero_crossing_interval(r, low, np.full(6, 0.5), pairs)[1] == np.inf
    assert co.zero_crossing_interval(r, -np.ones(6), high, pairs)[0] == 0.0
    few = pairs.copy()
    few[1] = 5  # a bin with fewer than MIN_PAIRS pairs is stepped over: low reaches 0 from 0.25 to 1.25
    assert co.zero_crossing_interval(r, low, high, few)[0] == pytest.approx(0.25 + 1.0 * 0.6 / 0.8)
    assert co.zero_crossing_interval(r, np.full(6, np.nan), high, pairs) == [pytest.approx(np.nan, nan_ok=True)] * 2


@pytest.mark.quick
def test_design_effect_interval_is_near_the_exact_chi2_interval_of_a_variance():
    """The integral scale's interval maps the design effect Δ + 2ℓ_I through its cube-root scale. For
    a variance estimated on 11 degrees of freedom (12 units) with its usual SE s·√(2/11), the exact
    interval is s·11/χ²₁₁(0.975) to s·11/χ²₁₁(0.025) (scipy), 0.50–2.88 s: the cube-root one
    (0.44–3.08 s) is within 15 % of both ends and nearer than the log scale's s·exp(∓t·SE/s)
    (0.39–2.56 s), whose ends are 22 % and 11 % short."""
    spacing, scale, df = 1.0, 4.0, 11
    ell = (scale - spacing) / 2
    se_scale = scale * np.sqrt(2 / df)
    lo, hi = co.design_effect_interval(ell, se_scale / 2, spacing, np.nan, np.nan, df + 1, 0.95)
    got = np.array([spacing + 2 * lo, spacing + 2 * hi])
    exact = scale * df / stats.chi2.ppf([0.975, 0.025], df)
    t = stats.t.ppf(0.975, df)
    log_scale = scale * np.exp(np.array([-1, 1]) * t * se_scale / scale)
    assert np.all(np.abs(got / exact - 1) < 0.15), (got, exact)
    assert np.all(np.abs(got / exact - 1) < np.abs(log_scale / exact - 1)), (got, log_scale, exact)
    assert log_scale[0] / exact[0] < 0.8 and log_scale[1] / exact[1] < 0.9
    # near ℓ_I = 0 (independent cells) it is near the symmetric t interval (a 2 % SE of Δ: within 5 %)
    lo0, hi0 = co.design_effect_interval(0.0, 0.01, spacing, np.nan, np.nan, df + 1, 0.95)
    assert lo0 == pytest.approx(-t * 0.01, rel=0.05) and hi0 == pytest.approx(t * 0.01, rel=0.05)


def test_bootstrap_bench_runs_old_against_new():
    """bench/correlation_bootstrap.py loads the old modules with the package they imported then (it
    broke when sample_stats.expanded_level went) and prints both rows with their ratio. In a clone
    whose history lacks the bench's old commit, HEAD stands in for it: the same extraction and worker."""
    import subprocess
    import sys
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    bench = repo / "bench" / "correlation_bootstrap.py"
    old = next(line.split('"')[1] for line in bench.read_text().splitlines() if line.startswith("OLD = "))
    if subprocess.run(["git", "-C", str(repo), "cat-file", "-e", f"{old}^{{commit}}"]).returncode:
        old = "HEAD"
    out = subprocess.run(
        [sys.executable, str(bench), "--repeat", "1", "--old", old], capture_output=True, text=True, check=True
    )
    rows = [line.split() for line in out.stdout.splitlines() if line.startswith(("band_correlation", "measured_frame"))]
    assert len(rows) == 2 and all(float(v) > 0 for row in rows for v in row[-3:]), out.stdout
