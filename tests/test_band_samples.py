"""The pooled band samples (stats/band_samples.py, stats/band_tests.py, analysis/bands.py,
io/band_dataset.py) on hand-made packings whose answers are known: a grain stressed exactly as its
continuum is a ratio of 1 and a shear of 0 in any field; regions by |x|; the dataset's CF attributes
and round trip; the planning rows. The intervals' calibration is tests/test_calibration_bands.py."""

import numpy as np
import pytest
import xarray as xr

from granular.analysis import bands
from granular.io import band_dataset
from granular.physics import continuum
from granular.stats import band_samples, band_tests
from granular.studies import ensemble_planning

BOX = {"x_min": -0.5, "x_max": 0.5, "floor_h": 0.0}
CASE2 = {"H": 0.47, "gamma": 2.1e4, "K0": 0.6, "p": 4.44e4, "x0": 0.0, "h_base": 0.46}
A = 0.0225
BAND = {"h": 0.35, "half_height": 0.01, "wall_clearance": 0.05}


def grains_as_continuum(params, n=400, seed=1):
    """Grains on the band whose Σᵐ is exactly the continuum tensor × their cell area."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.5, 0.5, n)
    h = BAND["h"] + rng.uniform(-0.02, 0.02, n)
    area = rng.uniform(0.6e-4, 1.0e-4, n)
    E = continuum.packing_tensors(x, h, {k: np.full(n, v) for k, v in params.items()}, A)
    return {"x": x, "h": h, "cell_area": area, "stress": E * area[:, None, None]}


@pytest.mark.quick
def test_a_grain_stressed_as_its_continuum_is_one_in_the_principal_frame():
    g = grains_as_continuum(CASE2)
    s = band_samples.packing_sample(7, g, CASE2, A, "surface", BAND, BOX, [0.1, 0.2])
    assert len(s["x"]) > 50 and np.all(np.abs(s["h"] - BAND["h"]) <= BAND["half_height"])
    assert np.all(np.abs(s["x"]) < 0.45)  # wall clearance
    np.testing.assert_allclose(s["ratio_11"], 1.0, rtol=1e-12)
    np.testing.assert_allclose(s["ratio_33"], 1.0, rtol=1e-12)
    np.testing.assert_allclose(s["shear_13"], 0.0, atol=1e-12)
    assert np.all(s["E_11"] >= s["E_33"]) and np.all(s["seed"] == 7)
    # the footing's field rotates the frame beside it; its share of the pressure falls with |x|
    beside = s["region"] == "beside"
    assert np.abs(s["theta"][beside]).max() > 0.05
    under, far = s["load_share"][s["region"] == "under"], s["load_share"][s["region"] == "far"]
    assert 0 < far.max() < under.min() < 1


@pytest.mark.quick
def test_the_frame_is_the_continuums_not_the_grains():
    """A grain whose stress is the continuum's plus a shear in the continuum's frame reads that shear."""
    g = grains_as_continuum(CASE2, n=200)
    e1, e3, theta = continuum.principal_stresses(
        continuum.packing_tensors(g["x"], g["h"], {k: np.full(200, v) for k, v in CASE2.items()}, A)
    )
    bump = 0.3 * 0.5 * (e1 + e3)
    shear_xz = np.zeros((200, 2, 2))
    # solve for the x–z tensor whose (11, 33, 13) in frame θ are (0, 0, 1)
    for i in range(200):
        basis = [np.array([[1.0, 0], [0, 0]]), np.array([[0, 0], [0, 1.0]]), np.array([[0, 1.0], [1.0, 0]])]
        m = np.array([continuum.rotate(b, theta[i]) for b in basis]).T
        coef = np.linalg.solve(m, [0.0, 0.0, 1.0])
        shear_xz[i] = sum(k * b for k, b in zip(coef, basis, strict=True))
    g["stress"] = g["stress"] + (bump[:, None, None] * shear_xz) * g["cell_area"][:, None, None]
    out = band_samples.packing_sample(1, g, CASE2, A, "surface", BAND, BOX, [0.1, 0.2])
    np.testing.assert_allclose(out["shear_13"], 0.3, rtol=1e-9)
    np.testing.assert_allclose(out["ratio_11"], 1.0, rtol=1e-9)


@pytest.mark.quick
def test_regions_by_abs_x():
    x = np.array([0.0, -0.02, 0.0225, 0.03, -0.1, 0.1001, -0.2, 0.25])
    got = band_samples.regions(x, A, [0.1, 0.2], loaded=True)
    assert list(got) == ["under", "under", "under", "beside", "beside", "far", "far", "outer"]
    assert set(band_samples.regions(x, 0.0, [0.1, 0.2], loaded=False)) == {"band"}


@pytest.mark.quick
def test_case1_has_one_region_and_no_load_share():
    params = {"H": 0.5, "gamma": 2.1e4, "K0": 0.78}
    g = grains_as_continuum(params)
    s = band_samples.packing_sample(1, g, params, 0.0, "surface", BAND, BOX, [0.1, 0.2])
    assert set(s["region"]) == {"band"} and np.all(s["load_share"] == 0)
    np.testing.assert_allclose(s["theta"], 0.0, atol=1e-12)


@pytest.mark.quick
def test_the_dataset_round_trips_with_cf_attributes(tmp_path):
    samples = [
        band_samples.packing_sample(k, grains_as_continuum(CASE2, seed=k), CASE2, A, "surface", BAND, BOX, [0.1, 0.2])
        for k in (1, 2)
    ]
    sample = band_samples.pooled(samples)
    path = tmp_path / "bands.nc"
    band_dataset.write(sample, path, {"scene": "case2", "case": 2, "config_hash": "abc"}, {"region_edges": [0.1, 0.2]})
    back, attrs = band_dataset.read(path)
    for k in band_samples.VARIABLES:
        np.testing.assert_array_equal(back[k], sample[k])
    assert list(back["region"]) == list(sample["region"])
    assert attrs["Conventions"] == "CF-1.8" and attrs["scene"] == "case2" and attrs["config_hash"] == "abc"
    assert attrs["region_edges"] == "[0.1, 0.2]" and attrs["workflow_commit"] and attrs["created"]
    with xr.open_dataset(path) as ds:
        for name, var in ds.variables.items():
            assert var.attrs.get("long_name"), name
            assert ("units" in var.attrs) == (name != "region"), name


def quantile_sample(law, n=1200, seed=5):
    """n values at the law's quantiles (i + ½)/n in random order: a sample exactly on its law."""
    return np.random.default_rng(seed).permutation(law.ppf((np.arange(n) + 0.5) / n))


@pytest.mark.quick
def test_the_tests_tell_an_exponential_from_a_gamma_of_shape_2():
    units = np.repeat(np.arange(12), 100)
    st = band_tests.stats
    exp = band_tests.normal_tests(quantile_sample(st.expon()), units, n_boot=199, seed=1)
    gam = band_tests.normal_tests(quantile_sample(st.gamma(2.0, scale=0.5)), units, n_boot=199, seed=1)
    assert exp["holds"] and exp["shape_ci"][0] < 1 < exp["shape_ci"][1], exp["fails_in"]
    assert not gam["holds"] and {"shape", "P(below)", "KS"} <= set(gam["fails_in"])
    assert gam["shape_ci"][0] < 2 < gam["shape_ci"][1]
    assert exp["p_below_exponential"] == pytest.approx(1 - np.exp(-0.1))
    lap = band_tests.shear_tests(quantile_sample(st.laplace(0.0, 0.4)), units, n_boot=199, seed=1)
    nor = band_tests.shear_tests(quantile_sample(st.norm(0.0, 0.4)), units, n_boot=199, seed=1)
    assert lap["holds"] and lap["normal_excluded"], lap["fails_in"]
    assert not nor["holds"] and "MAD/SD" in nor["fails_in"] and not nor["normal_excluded"]


@pytest.mark.quick
def test_ccdf_band_brackets_the_estimate():
    rng = np.random.default_rng(6)
    x, units = rng.exponential(1.0, 800), np.repeat(np.arange(8), 100)
    est, lo, hi = band_tests.ccdf_band(x, units, n_boot=199, seed=2)
    assert est[0] == 1.0 and np.all(np.diff(est) <= 0)
    assert np.all(lo <= est + 1e-12) and np.all(est <= hi + 1e-12)
    single = band_tests.ccdf_band(x, np.zeros(800, int), n_boot=199, seed=2)
    assert np.all(np.isnan(single[1]))
    # one unit: no interval, no verdict (not a pass)
    for test in (band_tests.normal_tests, band_tests.shear_tests):
        one = test(x, np.zeros(800, int), n_boot=99, seed=2)
        assert one["holds"] is None and one["fails_in"] == ["untested: 1 resampling unit"]


@pytest.mark.quick
def test_packings_needed_scales_with_the_variance():
    # an interval of ±t₇·SE over 8 packings: half of it needs 4 × 8 × (t₂₄/t₇)² ≈ 24.5 → 25 packings
    se = 0.05
    now = band_tests.stats.t.ppf(0.975, 7) * se
    assert ensemble_planning.packings_needed(se, 8, now) == 8
    assert ensemble_planning.packings_needed(se, 8, now / 2) == 25
    assert np.isnan(ensemble_planning.packings_needed(float("nan"), 8, 0.1))


def clustered_sample(seed=7, U=9):
    rng = np.random.default_rng(seed)
    sizes = rng.integers(20, 60, U)
    units = np.repeat(np.arange(U) * 3 + 1, sizes)  # labels need not be 0..U − 1
    return rng.exponential(1.0, units.size) * np.repeat(rng.gamma(20, 0.05, U), sizes), units


@pytest.mark.quick
def test_unit_sums_give_the_per_grain_weights_numbers():
    """band_tests' statistics from per-unit sums equal stats/clustered.py's per-grain ones: the
    Gamma shape's SE and interval, the KS p-values (same resamples), and a brute-force jackknife
    of MAD/SD and bootstrap of the CCDF."""
    from granular.stats import clustered, correlation

    x, units = clustered_sample()
    sums = band_tests.UnitSums(x, units)
    k, k_se, k_ci = band_tests.gamma_interval(sums, 0.95, 300, 3)
    ref = clustered.gamma_fit(x, units, 0.95, 300, 3)
    assert k == pytest.approx(ref["shape"], rel=1e-10) and k_se == pytest.approx(ref["shape_se"], rel=1e-8)
    np.testing.assert_allclose(k_ci, ref["shape_ci"], rtol=1e-8)

    def cdf(xs, params):
        return band_tests.stats.expon.cdf(xs[None, :], scale=params[:, :1])

    fixed = lambda xs, w: np.ones((len(w), 1))  # noqa: E731
    for mine, theirs in (
        (band_tests.ks_exponential(sums, 1.0, 300, 4), clustered.ks_pvalue(x, units, cdf, fixed, 300, 4)),
        (
            band_tests.ks_exponential(sums, None, 300, 4),
            clustered.ks_pvalue(x, units, cdf, clustered.weighted_mean(lambda v: v), 300, 4),
        ),
    ):
        assert mine["ks_statistic"] == pytest.approx(theirs[0], rel=1e-12)
        assert mine["ks_pvalue"] == pytest.approx(theirs[1], abs=1e-12)
    s = x - 1.0
    u, U = clustered.labels(units)

    def mad_sd(w):
        w = w / w.sum(1, keepdims=True)
        dev = s[None, :] - (w @ s)[:, None]
        return (w * np.abs(dev)).sum(1) / np.sqrt((w * dev**2).sum(1))

    loo = mad_sd(1.0 - np.eye(U)[:, u])
    plain, est, se = band_tests.mad_sd_jackknife(s, units)
    assert plain == pytest.approx(mad_sd(np.ones((1, len(s))))[0], rel=1e-12)
    assert est == pytest.approx(U * plain - (U - 1) * loo.mean(), rel=1e-10)
    assert se == pytest.approx(np.sqrt((U - 1) / U * np.sum((loo - loo.mean()) ** 2)), rel=1e-8)
    grid = band_tests.CCDF_GRID
    above = (x[:, None] > grid[None, :]).astype(float)
    lo, hi, _ = correlation.unit_bootstrap(
        lambda W: (W[:, u] @ above) / W[:, u].sum(1, keepdims=True), U, 300, 0.95, 5, batched=True
    )
    est_c, lo_c, hi_c = band_tests.ccdf_band(x, units, 0.95, 300, 5)
    np.testing.assert_allclose(est_c, above.mean(0), rtol=1e-12)
    np.testing.assert_allclose(lo_c, np.clip(lo, 0, 1), atol=1e-12)
    np.testing.assert_allclose(hi_c, np.clip(hi, 0, 1), atol=1e-12)


@pytest.mark.quick
def test_the_ks_statistic_on_a_grid_beyond_max_grid_values():
    """Beyond MAX_GRID values the KS distance is taken at MAX_GRID quantiles: within 1/MAX_GRID of
    the exact one (clustered.ks_pvalue's, on every value)."""
    from granular.stats import clustered

    x, units = clustered_sample(U=150)
    fixed = lambda xs, w: np.ones((len(w), 1))  # noqa: E731
    exact = clustered.ks_pvalue(x, units, band_tests.exponential_cdf, fixed, 20, 1)[0]
    coarse = band_tests.ks_exponential(band_tests.UnitSums(x, units), 1.0, 20, 1)["ks_statistic"]
    assert len(x) > band_tests.MAX_GRID and exact - 1 / band_tests.MAX_GRID <= coarse <= exact


@pytest.mark.quick
def test_scene_tests_and_planning_rows_per_region():
    """A Case 2 sample of 8 packings whose grains are their continuum times Exp(1) factors: every
    tested region gets rows; the planning rows need more packings for a narrower interval, and a
    one-packing band (blocks) gets none."""
    rng = np.random.default_rng(8)
    samples = []
    for k in range(1, 9):
        g = grains_as_continuum(CASE2, n=3000, seed=k)
        g["stress"] = g["stress"] * rng.exponential(1.0, (3000, 1, 1))
        samples.append(band_samples.packing_sample(k, g, CASE2, A, "surface", BAND, BOX, [0.1, 0.2]))
    sample = band_samples.pooled(samples)
    cfg = {"bootstrap": 99, "below": 0.1}
    results = bands.scene_tests(sample, True, cfg, {"block_grains": 25, "min_units": 8}, 0.95, 1)
    assert [r["region"] for r in results] == ["under", "beside", "far", "all"]
    assert all(r["packings"] == r["units"] == 8 for r in results)
    rows = bands.table_rows("case2", results)
    assert len(rows) == 12 and {r["component"] for r in rows} == {"11", "33", "13"}
    small = {r["region"]: r["load_small"] for r in rows}
    assert small["under"] is False and small["far"] == (results[2]["load_share"] < bands.LOAD_SMALL)
    plan = ensemble_planning.band_rows("case2", 2, {"results": results}, 100.0, [0.1, 0.05])
    assert len(plan) == 16 and all(r["M_pm0.05"] >= r["M_pm0.1"] for r in plan)
    one = [r | {"units": 3} for r in results]
    assert all(np.isnan(r["M_pm0.1"]) for r in ensemble_planning.band_rows("p", 1, {"results": one}, 1.0, [0.1]))


def test_the_bench_runs_at_a_small_size(tmp_path):
    """bench/band_samples.py writes its synthetic grains.nc and runs both rules' work in a worker:
    one line per size, with the band grains of every Case 2 region."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[1] / "bench" / "band_samples.py"
    out = subprocess.run(
        [sys.executable, str(bench), "--workdir", str(tmp_path), "--sizes", "case2:9,case1:9"],
        capture_output=True,
        text=True,
        check=True,
    )
    lines = out.stdout.splitlines()
    assert [line.split(":")[0] for line in lines] == ["case2 M=9", "case1 M=9"], out.stdout
    rows = [json.loads(line[line.index("{") :]) for line in lines]
    assert set(rows[0]["regions"]) == {"under", "beside", "far", "all"} and rows[1]["regions"].keys() == {"band"}
    assert all(r["peak_mb"] > 0 and r["band_samples_cpu_s"] > 0 for r in rows)
