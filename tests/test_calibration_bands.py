"""Monte Carlo calibration of the pooled band sample's tests (stats/band_tests.py), on synthetic bands
with a known law, correlated along x, and packings that differ.

Each synthetic packing is a band of jittered grains (one per D) whose normalised value is a field of
correlation length ELL (σ_xx's measured 0.74 D, the longest of the three components in the default
report's tables/correlation.csv) times a packing factor (Gamma, mean 1, CV PACKING_CV: what is left
of the packing-to-packing spread after each grain is divided by its own packing's continuum):
an exponential field for the normal components, a Laplace field (the difference of two) for the
shear. The truths are the functionals of that marginal (mean 1; the Gamma shape the pooled MLE
converges to; P(< 0.1); MAD/SD), from 2 × 10⁶ independent draws.

Sizes: the default run's per region (Case 2, 8 packings: about 10 grains a packing under the
footing and 40 far out; Case 1, 16 packings of about 180 grains in the h_O ± D band).
Criterion (tests/test_calibration.calibration): √mean(SE²) within ±10 % of the estimates' spread and
95 % intervals covering the truth within 3 binomial SEs; the same check fails at ×0.7 and ×1.4.
KNOWN: the intervals measured not to meet it (each must fail it: strict). The KS tests, whose null
comes from the unit bootstrap, are checked for their type-I error on exactly Exp(1) and Laplace
bands, and for power against a Gamma of shape 2 and a lognormal (CV 1) at the default's pooled sizes.
Fixed seeds; print with -s."""

import numpy as np
import pytest

from granular.stats import band_tests, clustered
from test_calibration import calibration, exponential_fields, ou_fields, positions

REPLICATES = 400
N_BOOT = 400
ELL = 0.75  # D
PACKING_CV = 0.1
SIZES = {"case2 under": (8, 10), "case2 far": (8, 40), "case1": (16, 180)}
# measured with these seeds: not calibrated, each must fail (strict)
KNOWN = {
    "case2 under": ("MAD/SD",),
    "case2 far": (),
    "case1": (),
}


def factor(rng, shape):
    return rng.gamma(1 / PACKING_CV**2, PACKING_CV**2, shape)


def bands(rng, reps, M, n, law, packing_factor=True):
    """(reps, M·n) values of `law` along bands of n grains in M packings, and the units."""
    x = positions(rng, (reps, M, n))
    if law == "exponential":
        v = exponential_fields(rng, x, ELL, 1)[0]
    elif law == "laplace":
        e = exponential_fields(rng, x, ELL, 2)
        v = e[0] - e[1]
    elif law == "gamma2":
        v = exponential_fields(rng, x, ELL, 2).mean(0)
    elif law == "lognormal":  # CV 1, mean 1
        sigma = np.sqrt(np.log(2.0))
        v = np.exp(sigma * ou_fields(rng, x, ELL, x.shape) - sigma**2 / 2)
    else:
        raise ValueError(law)
    if packing_factor:
        v = v * factor(rng, (reps, M, 1))
    return v.reshape(reps, M * n), np.repeat(np.arange(M), n)


def truths():
    """The functionals of the synthetic marginals (module docstring)."""
    rng = np.random.default_rng(4401)
    f = factor(rng, 2_000_000)
    e, lap = rng.exponential(1.0, f.size) * f, rng.laplace(0.0, 1.0, f.size) * f
    return {
        "mean": 1.0,
        "shape": float(clustered.gamma_shape(np.log(e.mean()) - np.log(e).mean())),
        "p_below": float(np.mean(e < 0.1)),
        "shear mean": 0.0,
        "mad_sd": float(np.mean(np.abs(lap - lap.mean())) / lap.std()),
    }


def calibration_rows(size):
    M, n = SIZES[size]
    rng = np.random.default_rng(4402 + M * n)
    x, units = bands(rng, REPLICATES, M, n, "exponential")
    s, _ = bands(rng, REPLICATES, M, n, "laplace")
    normal = [band_tests.normal_tests(x[i], units, 0.95, N_BOOT, i, gof=False) for i in range(REPLICATES)]
    shear = [band_tests.shear_tests(s[i], units, 0.95, N_BOOT, i, gof=False) for i in range(REPLICATES)]
    return {"mean": (normal, "mean"), "shape": (normal, "shape"), "p_below": (normal, "p_below")} | {
        "shear mean": (shear, "mean"),
        "MAD/SD": (shear, "mad_sd"),
    }


@pytest.mark.quick
@pytest.mark.parametrize("size", list(SIZES))
def test_band_intervals_are_calibrated(size):
    truth = truths()
    failing = []
    for name, (rows, key) in calibration_rows(size).items():
        q = (
            [r[key] for r in rows],
            [r[f"{key}_se"] for r in rows],
            [r[f"{key}_ci"][0] for r in rows],
            [r[f"{key}_ci"][1] for r in rows],
            truth.get(name, truth.get(key)),
        )
        ratio, cover, ok = calibration(*q)
        scaled = {f: calibration(*q, f) for f in (0.7, 1.4)}
        print(
            f"\nCALIBRATION band {size} {name}: SE/spread {ratio:.3f}, coverage {cover:.3f}; "
            + "; ".join(f"×{f}: {r:.3f}, {c:.3f}, {'passes' if o else 'fails'}" for f, (r, c, o) in scaled.items())
        )
        assert not any(o for _, _, o in scaled.values()), (size, name, scaled)
        failing += [] if ok else [name]
    assert sorted(failing) == sorted(KNOWN[size]), (size, "not calibrated:", failing, "known:", KNOWN[size])


KS_REPLICATES, KS_MC = 200, 199
# measured with these seeds: the Laplace KS over 8 packings rejects a true Laplace 8.5-9 % of the
# time at 5 % (10 % with 400 resamples), inside the 3-SE tolerance of 200 replicates but above its
# level (the unit bootstrap of 8 units is narrow, as clustered.split_ks says of 8 pairs); the report's
# caption says so


@pytest.mark.slow
@pytest.mark.parametrize("size", list(SIZES))
def test_band_ks_nulls_hold_their_size(size):
    """On bands of exactly Exp(1) and Laplace(0, 1) marginals (correlated along x, no packing
    factor) the unit-bootstrap KS tests reject at 5 % at most at their nominal rate (3 binomial
    SEs)."""
    M, n = SIZES[size]
    rng = np.random.default_rng(4403 + M * n)
    x, units = bands(rng, KS_REPLICATES, M, n, "exponential", packing_factor=False)
    s, _ = bands(rng, KS_REPLICATES, M, n, "laplace", packing_factor=False)
    p = {"exponential (predicted)": [], "exponential (fitted)": [], "Laplace": []}
    for i in range(KS_REPLICATES):
        a = band_tests.normal_tests(x[i], units, 0.95, KS_MC, i)
        b = band_tests.shear_tests(s[i], units, 0.95, KS_MC, i)
        p["exponential (predicted)"].append(a["ks_pvalue"])
        p["exponential (fitted)"].append(a["ks_fitted_pvalue"])
        p["Laplace"].append(b["ks_pvalue"])
    tol = 3 * np.sqrt(0.05 * 0.95 / KS_REPLICATES)
    for name, v in p.items():
        rate = float(np.mean(np.asarray(v) < 0.05))
        print(f"\nCALIBRATION band KS {size} {name}: type-I {rate:.3f} at 5 %")
        assert rate < 0.05 + tol, (size, name, rate)


POWER_SIZES = {"case2 band": (8, 80), "case1": (16, 180)}
POWER_REPLICATES = 50


@pytest.mark.quick
@pytest.mark.parametrize("size", list(POWER_SIZES))
@pytest.mark.parametrize("law", ["gamma2", "lognormal"])
def test_band_tests_reject_gamma2_and_lognormal(size, law):
    """At the default run's pooled sizes the exponential is rejected (its KS test against the fitted
    exponential at 5 %, or k's or P(< 0.1)'s interval off the exponential's value) for at least 90 %
    of the bands of a Gamma of shape 2 or of a lognormal of CV 1."""
    M, n = POWER_SIZES[size]
    rng = np.random.default_rng(4404 + M * n + len(law))
    x, units = bands(rng, POWER_REPLICATES, M, n, law)
    rows = [band_tests.normal_tests(x[i], units, 0.95, KS_MC, i) for i in range(POWER_REPLICATES)]
    ks = np.mean([r["ks_fitted_pvalue"] < 0.05 for r in rows])
    k = np.mean([not band_tests.covers(r["shape_ci"], 1.0) for r in rows])
    below = np.mean([not band_tests.covers(r["p_below_ci"], r["p_below_exponential"]) for r in rows])
    rejected = np.mean([not r["holds"] for r in rows])
    print(
        f"\nPOWER band {size} {law}: KS (fitted) {ks:.2f}, k interval {k:.2f}, P(<0.1) interval {below:.2f}, "
        f"any {rejected:.2f}"
    )
    assert rejected >= 0.9, (size, law, ks, k, below)
    assert max(ks, k, below) >= 0.9, (size, law, ks, k, below)
