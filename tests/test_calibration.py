"""Monte Carlo calibration of errors the report prints: the b–P line with Φ*
(stats/sample_stats/regression.py, york_regression on the analysis' b and P), the correlation
module's (stats/correlation.py) and the measured frame's (studies/measured_frame.py). The per-scene
ones are calibrated beside their modules (tests/test_sample_stats.py: the gravity fits, the
rotation, the Laplace location; tests/test_application.py: the frame's Monte Carlo).

Synthetic studies with a known truth and the variation real data have (heavy-tailed exponential
normal components and Laplace shear, M packings per point as in the default report). Calibrated means:
the root mean square of the reported SE (the variance is what an SE estimates) within ±10 % of the
spread of the estimates over the replicates, and the 95 % intervals covering the truth 95 % of the
time within a binomial tolerance. Fixed seeds.
"""

import numpy as np
import pytest
from scipy import stats

from granular.stats import correlation as co
from granular.stats import normal_shear, sample_stats
from granular.stats.grain_bands import COMPONENTS
from granular.studies import measured_frame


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


def bp_replicate(rng, fit=sample_stats.york_regression):
    """b and P of every pair from a synthetic ensemble: Σ₁₁ ~ Exp(1.4 P), Σ₃₃ ~ Exp(0.6 P),
    Σ₁₃ ~ Laplace(0, tan Φ·P), as the analysis computes them (b = mean |Σ₁₃| with SE b/√n, P = mean
    ½(Σ₁₁ + Σ₃₃) with SE sd/√n), through the study's line (analysis.summary.study_summary's York fit)."""
    P, P_se, b, b_se = [], [], [], []
    for p, m in zip(P_TRUE, M_POINT, strict=True):
        level = 0.5 * (rng.exponential(1.4 * p, m) + rng.exponential(0.6 * p, m))
        P.append(np.mean(level))
        P_se.append(np.std(level, ddof=1) / np.sqrt(m))
        b.append(np.mean(np.abs(rng.laplace(0.0, np.tan(np.radians(PHI)) * p, m))))
        b_se.append(b[-1] / np.sqrt(m))
    if fit is sample_stats.linear_regression:
        return fit(P, b)
    return fit(P, b, P_se, b_se)


@pytest.mark.quick
def test_bp_regression_and_phi_star_are_calibrated():
    """2000 synthetic studies with the default report's pairs and M: the York line's slope unbiased,
    slope_se within ±10 % of the slope's spread, and slope_ci and phi_star_ci_deg covering the true
    slope and Φ* 95 % of the time; the same checks reject the SE and intervals scaled by 0.7 and 1.4,
    and the least-squares line it replaced (32 % low, 90 % coverage)."""
    rng = np.random.default_rng(38)
    fits = [bp_replicate(rng) for _ in range(2000)]
    slope = np.array([f["slope"] for f in fits])
    truth = np.tan(np.radians(PHI))
    assert abs(np.mean(slope) - truth) < 0.1 * np.std(slope)  # the line is where the points are
    ses = [f["slope_se"] for f in fits]
    lows, highs = [f["slope_ci"][0] for f in fits], [f["slope_ci"][1] for f in fits]
    assert_calibrated("b–P slope (York)", slope, ses, lows, highs, truth)
    phi = np.degrees(np.arctan(slope))
    phi_lo, phi_hi = [f["phi_star_ci_deg"][0] for f in fits], [f["phi_star_ci_deg"][1] for f in fits]
    hits = [lo <= PHI <= hi for lo, hi in zip(phi_lo, phi_hi, strict=True)]
    assert coverage_ok(hits), np.mean(hits)
    print(f"\nCALIBRATION phi_star (York): mean {phi.mean():.2f}° (true {PHI}°), coverage {np.mean(hits):.3f}")
    rng = np.random.default_rng(38)
    ols = [bp_replicate(rng, sample_stats.linear_regression) for _ in range(2000)]
    o_slope = np.array([f["slope"] for f in ols])
    o_hits = [f["slope_ci"][0] <= truth <= f["slope_ci"][1] for f in ols]
    print(
        f"CALIBRATION b–P slope (OLS, replaced): mean/true {o_slope.mean() / truth:.3f}, coverage {np.mean(o_hits):.3f}"
    )
    assert abs(np.mean(o_slope) - truth) > 0.25 * np.std(o_slope) and not coverage_ok(o_hits)


# ---------------------------------------------------------------------------------------------- #
# the correlation module (stats/correlation.py) and the measured frame (studies/measured_frame.py)
# ---------------------------------------------------------------------------------------------- #
CORR_CFG = {
    "bin_width_D": 0.5,
    "max_distance_D": 20.0,
    "max_lag": 20,
    "block_grains": 25,
    "min_units": 8,
    "bootstrap": 200,
}
D = 0.01
PACKINGS, GRAINS = 12, 90  # an ensemble of Case 1's size, its band at h_O (0.9 m of a 1 m box)
REPLICATES = 400
WINDOWS = (5, 20)  # frames of 𝒩 grains, the measured one and the N_eff prediction
LENGTH = {"zz": 1.0, "xx": 2.5, "xz": 0.6}  # correlation lengths of the synthetic field, in D
AMPLITUDE = {"zz": 1.0, "xx": 0.6, "xz": 1.0}
OFFSET_SD = 0.1  # packing-to-packing offset of the ratio (zz, xx; xz's offset in units of P)


def ou_fields(rng, x, ell, shape):
    """Standard Gaussian fields along the positions x (..., n) (in D) with correlation exp(−r/ℓ):
    the Ornstein–Uhlenbeck recursion, exact at any spacing; shape (F, ...) independent fields."""
    z = rng.normal(size=shape)
    phi = np.exp(-np.diff(x, axis=-1) / ell)
    for i in range(1, x.shape[-1]):
        z[..., i] = phi[..., i - 1] * z[..., i - 1] + np.sqrt(1 - phi[..., i - 1] ** 2) * z[..., i]
    return z


def exponential_fields(rng, x, ell, count):
    """`count` independent Exp(1) fields with correlation exp(−r/ℓ): (z₁² + z₂²)/2 of two Gaussian
    fields of correlation exp(−r/2ℓ) is χ²₂/2 = Exp(1), and its correlation is the square of theirs."""
    z = ou_fields(rng, x, 2.0 * ell, (2, count) + x.shape)
    return 0.5 * (z[0] ** 2 + z[1] ** 2)


def synthetic_residuals(rng, x):
    """Residuals of the three components at positions x (P, n), with the marginals of the hypotheses
    and packing-to-packing offsets: zz an exponential field (ratio = Exp(1) + δ_p); xx an exponential
    field of amplitude 0.6 (√0.6 of a correlated, √0.4 of an independent exponential: heavy-tailed,
    not exponential) + δ_p; xz a Laplace field (the difference of two exponential fields) + δ_p."""
    P = x.shape[0]
    e_zz = exponential_fields(rng, x, LENGTH["zz"], 1)[0]
    e_xx = exponential_fields(rng, x, LENGTH["xx"], 1)[0]
    white = rng.exponential(1.0, x.shape)
    lap = exponential_fields(rng, x, LENGTH["xz"], 2)
    offset = rng.normal(0.0, OFFSET_SD, (3, P, 1))
    a = AMPLITUDE["xx"]
    return {
        "zz": e_zz - 1.0 + offset[0],
        "xx": np.sqrt(a) * (e_xx - 1.0) + np.sqrt(1 - a) * (white - 1.0) + offset[1],
        "xz": (lap[0] - lap[1]) / np.sqrt(2.0) + offset[2],
    }


def positions(rng, shape):
    """Grain centres ≈ one per D, jittered, in D (sorted: the jitter is below half a spacing)."""
    return np.arange(shape[-1]) + rng.uniform(-0.3, 0.3, shape)


def model_correlation(component, r):
    """The synthetic field's correlation at distance r (D), packing offsets included."""
    variance = 1.0 + OFFSET_SD**2
    return (AMPLITUDE[component] * np.exp(-np.asarray(r) / LENGTH[component]) + OFFSET_SD**2) / variance


def correlation_truth():
    """What band_correlation estimates, for the synthetic field: ρ(r) per bin and ρ_k per lag are the
    model's correlation averaged over the pairs of the band's geometry (from 2000 bands of positions,
    pair-weighted, as the estimator weights them); ℓ and c the module's fit of that ρ(r); the integral
    scale its sum; f(𝒩) and the N_eff prediction from that ρ_k, the ratio's mean 1 and variance."""
    rng = np.random.default_rng(3801)
    x = positions(rng, (2000, GRAINS))
    B, K = int(CORR_CFG["max_distance_D"] / CORR_CFG["bin_width_D"]), CORR_CFG["max_lag"]
    centres = (np.arange(B) + 0.5) * CORR_CFG["bin_width_D"]
    d_r, b_r, d_k, k_k = [], [], [], []
    for k in range(1, GRAINS):
        dx = (x[:, k:] - x[:, :-k]).ravel()
        if k > K and dx.min() >= CORR_CFG["max_distance_D"]:
            break
        near = dx < CORR_CFG["max_distance_D"]
        d_r.append(dx[near])
        b_r.append(np.minimum((dx[near] / CORR_CFG["bin_width_D"]).astype(int), B - 1))
        if k <= K:
            d_k.append(dx)
            k_k.append(np.full(len(dx), k - 1))
    d_r, b_r, d_k, k_k = map(np.concatenate, (d_r, b_r, d_k, k_k))
    npairs = np.bincount(b_r, minlength=B).astype(float)
    truth = {}
    for c in COMPONENTS:
        rho_r = np.bincount(b_r, model_correlation(c, d_r), B) / npairs
        rho_k = np.bincount(k_k, model_correlation(c, d_k), K) / np.bincount(k_k, minlength=K)
        amp, ell = co.exponential_fits(centres, rho_r[None, :], npairs, CORR_CFG["max_distance_D"])[0]
        f = co.variance_inflation(rho_k, WINDOWS)
        truth[c] = {
            "rho_r": rho_r,
            "rho_lag": rho_k,
            "length_D": ell,
            "amplitude": amp,
            "integral_scale_D": rho_r.sum() * CORR_CFG["bin_width_D"],
            "inflation": f,
            "n_eff": np.asarray(WINDOWS) / f,
        }
    truth["predicted_cv95"] = co.gamma_cv(1.0, 1.0 + OFFSET_SD**2, np.asarray(WINDOWS), truth["zz"]["inflation"])
    # the measured frame's CV₉₅: the window means of 4000 packings of the same field
    x = positions(rng, (4000, GRAINS))
    ratio = 1.0 + synthetic_residuals(rng, x)["zz"]
    truth["cv95_windows"] = [
        measured_frame.cv_quantile(np.concatenate([measured_frame.window_means(r, n) for r in ratio])) for n in WINDOWS
    ]
    return truth


@pytest.fixture(scope="module")
def correlation_replicates():
    """REPLICATES synthetic ensembles of PACKINGS bands of GRAINS grains (fixed seed), each through
    band_correlation and the measured frame as the report runs them: estimates, SEs and intervals."""
    rng = np.random.default_rng(3802)
    out = []
    for rep in range(REPLICATES):
        x = positions(rng, (PACKINGS, GRAINS))
        res = synthetic_residuals(rng, x)
        bands = [
            {
                "x": x[p] * D,
                "residual": {c: res[c][p] for c in COMPONENTS},
                "ratio": {c: 1.0 + res[c][p] for c in COMPONENTS},
            }
            for p in range(PACKINGS)
        ]
        corr = co.band_correlation(bands, D, CORR_CFG, WINDOWS, seed=rep)
        frames = [
            measured_frame.measured_frame([b["ratio"]["zz"] for b in bands], n, CORR_CFG, seed=rep) for n in WINDOWS
        ]
        out.append((corr, frames, fit_bootstrap(bands, rep)))
    return {"replicates": out, "truth": correlation_truth()}


def correlation_bootstrap(bands, statistic, seed):
    """(estimate, low, high, se) of statistic(ρ(r) (R, C, B), pairs per bin (R, B)) → (R, ...) over the
    bands' packings, with the analysis' settings (CORR_CFG): a statistic band_correlation does not
    report, bootstrapped as it bootstraps its own (to show why it is not reported)."""
    units, n_units = co.unit_ids([len(b["x"]) for b in bands], CORR_CFG["block_grains"], CORR_CFG["min_units"])
    cfg = (CORR_CFG["bin_width_D"], CORR_CFG["max_distance_D"], CORR_CFG["max_lag"])
    s = co.pair_sums(bands, units, n_units, D, *cfg)

    def stat(w):
        rho_r, _, _, _, np_r, _ = co.correlations(s, w)
        return np.reshape(statistic(rho_r, np_r), (len(rho_r), -1))

    return (stat(np.ones((1, n_units)))[0], *co.unit_bootstrap(stat, n_units, CORR_CFG["bootstrap"], 0.95, seed, True))


def fit_bootstrap(bands, seed):
    """(estimate, low, high, se) of the exponential fit's (c, log ℓ) (the estimate (C·2,), the rest
    (C, 2)): the unit bootstrap's t interval and SE, which band_correlation does not use (checked
    here to be uncalibrated)."""

    def fits(rho_r, np_r):
        R, C, B = rho_r.shape
        centres = (np.arange(B) + 0.5) * CORR_CFG["bin_width_D"]
        f = co.exponential_fits(centres, rho_r.reshape(R * C, B), np.repeat(np_r, C, 0), CORR_CFG["max_distance_D"])
        f = f.reshape(R, C, 2)
        return np.stack([f[..., 0], np.log(f[..., 1])], -1)

    est, *boot = correlation_bootstrap(bands, fits, seed)
    return est, *(np.reshape(v, (len(COMPONENTS), 2)) for v in boot)


def calibration(estimates, ses, lows, highs, truth, scale=1.0, level=0.95, k=3.0):
    """(ratio of √mean(SE²) to the spread of the estimates, coverage of the truth, passes): the SEs
    and the intervals' distances from their estimate scaled by `scale` (1: as reported; 0.7 and 1.4
    must fail). Passes: the ratio within ±10 % of 1 and the coverage within k binomial SEs of the level."""
    est, se = np.asarray(estimates, float), scale * np.asarray(ses, float)
    lo, hi = est + scale * (np.asarray(lows, float) - est), est + scale * (np.asarray(highs, float) - est)
    ratio = float(np.sqrt(np.mean(se**2)) / np.std(est, ddof=1))
    cover = float(np.mean((lo <= truth) & (truth <= hi)))
    tol = k * np.sqrt(level * (1 - level) / len(est))
    return ratio, cover, bool(abs(ratio - 1) < 0.1 and abs(cover - level) < tol)


def assert_calibrated(name, estimates, ses, lows, highs, truth):
    """The quantity is calibrated as reported, and the same check rejects its SE and interval scaled
    by 0.7 and by 1.4 (printed for docs/measurements/calibration.md: run with -s)."""
    ratio, cover, ok = calibration(estimates, ses, lows, highs, truth)
    scaled = {s: calibration(estimates, ses, lows, highs, truth, s) for s in (0.7, 1.4)}
    print(
        f"\nCALIBRATION {name}: SE/spread {ratio:.3f}, coverage {cover:.3f} (n = {len(estimates)}); "
        + "; ".join(f"×{s}: {r:.3f}, {c:.3f}, {'passes' if o else 'fails'}" for s, (r, c, o) in scaled.items())
    )
    assert not any(o for _, _, o in scaled.values()), (name, scaled)
    assert ok, (name, ratio, cover)


def assert_covers(name, estimates, lows, highs, truth, widened_fails=True):
    """An interval given without an SE: it covers the truth as it says, and the same check rejects
    it with its distances from the estimate scaled by 0.7 and by 1.4 (widened_fails false: by 0.7
    only, where a few estimates lie far from the truth, as for a pooled quantile)."""
    est = np.asarray(estimates, float)
    hits = {
        s: (est + s * (np.asarray(lows) - est) <= truth) & (truth <= est + s * (np.asarray(highs) - est))
        for s in (1.0, 0.7, 1.4)
    }
    print(f"\nCALIBRATION {name}: " + "; ".join(f"×{s}: {h.mean():.3f}" for s, h in hits.items()))
    assert not coverage_ok(hits[0.7]) and (not coverage_ok(hits[1.4]) or not widened_fails), name
    assert coverage_ok(hits[1.0]), (name, hits[1.0].mean())


def per_component(replicates, c, key, index=None):
    """(estimates, SEs, lows, highs) of one component's key over the replicates (index: a bin/lag/𝒩)."""
    pick = (lambda v: v) if index is None else (lambda v: v[index])
    keys = {
        "length_D": ("length_D", "length_se_D", "length_ci_D"),
        "amplitude": ("amplitude", "amplitude_se", "amplitude_ci"),
        "integral_scale_D": ("integral_scale_D", "integral_scale_se_D", "integral_scale_ci_D"),
        "rho_r": ("rho_r", "rho_r_se", "rho_r_ci"),
        "rho_lag": ("rho_lag", "rho_lag_se", "rho_lag_ci"),
        "inflation": ("inflation", "inflation_se", "inflation_ci"),
    }[key]
    e = [r[0]["components"][c] for r in replicates]
    return (
        [pick(v[keys[0]]) for v in e],
        [pick(v[keys[1]]) for v in e],
        [pick(v[keys[2]][0]) for v in e],
        [pick(v[keys[2]][1]) for v in e],
    )


@pytest.mark.slow
def test_fitted_length_and_amplitude_get_no_interval(correlation_replicates):
    """band_correlation gives the fit's ℓ and c without an interval or SE, because the unit
    bootstrap's would not be calibrated over the 400 synthetic ensembles: the SE of log ℓ for zz and
    xz (1.4 and 1.16 of the spread), the t interval of log ℓ for xx (89.7 %; log ℓ̂ is right-skewed at
    12 packings), and c's t interval for zz and xz (c is bounded to [0, 1] and traded against ℓ)."""
    reps, truth = correlation_replicates["replicates"], correlation_replicates["truth"]
    gone = ("length_ci_D", "length_se_D", "amplitude_ci", "amplitude_se")
    assert not any(k in r[0]["components"][c] for r in reps for c in COMPONENTS for k in gone)
    for i, c in enumerate(COMPONENTS):
        fitted = np.array([r[2][0].reshape(-1, 2)[i] for r in reps])
        assert np.allclose(fitted[:, 0], [r[0]["components"][c]["amplitude"] for r in reps])
        assert np.allclose(np.exp(fitted[:, 1]), [r[0]["components"][c]["length_D"] for r in reps])
        for k, name, true in (
            (0, "amplitude", truth[c]["amplitude"]),
            (1, "log length_D", np.log(truth[c]["length_D"])),
        ):
            lo, hi, se = (np.array([r[2][j][i, k] for r in reps]) for j in (1, 2, 3))
            ratio, cover, ok = calibration(fitted[:, k], se, lo, hi, true)
            print(
                f"\nCALIBRATION {name} {c}, the bootstrap's (not reported): SE/spread {ratio:.3f}, coverage {cover:.3f}"
            )
            assert ok == (name == "amplitude" and c == "xx"), (name, c, ratio, cover)  # xx's amplitude alone passes


@pytest.mark.slow
@pytest.mark.parametrize("c", COMPONENTS)
def test_integral_scale_is_calibrated(correlation_replicates, c):
    """integral_scale_se_D and integral_scale_ci_D over 400 synthetic ensembles of 12 packings
    (exponential, heavy-tailed and Laplace fields with packing offsets): the SE as the bootstrap gives
    it, the interval on the cube-root scale of the design effect (correlation_intervals.design_effect_interval).
    The symmetric t interval it replaced is short for zz and xx, the truth above it 8.7 and 10.5 % of
    the time, and the log scale of the design effect used before it for xx (90.7 %): checked here."""
    reps, truth = correlation_replicates["replicates"], correlation_replicates["truth"][c]
    est, se, lo, hi = (np.asarray(v, float) for v in per_component(reps, c, "integral_scale_D"))
    t = stats.t.ppf(0.975, PACKINGS - 1)
    sym_lo, sym_hi = est - t * se, est + t * se
    above = np.mean(truth["integral_scale_D"] > sym_hi)
    print(f"\nCALIBRATION integral_scale_D {c}, symmetric t (replaced): truth above it {above:.3f}")
    if c != "xz":  # xz's symmetric interval covered 92.0 %, at the tolerance's edge
        assert above > 0.05 and not calibration(est, se, sym_lo, sym_hi, truth["integral_scale_D"])[2]
    spacing = np.array([1.0 / r[0]["grains_per_D"] for r in reps])
    scale, half = spacing + 2 * est, t * 2 * se / (spacing + 2 * est)
    log_lo, log_hi = (scale * np.exp(-half) - spacing) / 2, (scale * np.exp(half) - spacing) / 2
    log_cover = np.mean((log_lo <= truth["integral_scale_D"]) & (truth["integral_scale_D"] <= log_hi))
    print(f"CALIBRATION integral_scale_D {c}, log of the design effect (replaced): coverage {log_cover:.3f}")
    if c == "xx":
        assert not calibration(est, se, log_lo, log_hi, truth["integral_scale_D"])[2]
    assert_calibrated(f"integral_scale_D {c}", est, se, lo, hi, truth["integral_scale_D"])


@pytest.mark.slow
def test_integral_scale_of_independent_cells_is_calibrated():
    """The same interval where the cells are independent (400 ensembles of 12 packings of 90
    exponential grains, no offsets: every integral scale is 0): a scale that cannot reach 0, such
    as a plain log ℓ_I, would fail here (it covered 0 in 46–53 % of them)."""
    rng = np.random.default_rng(3804)
    est = {c: [] for c in COMPONENTS}
    se, lo, hi = ({c: [] for c in COMPONENTS} for _ in range(3))
    for rep in range(REPLICATES):
        x = positions(rng, (PACKINGS, GRAINS))
        bands = [
            {"x": x[p] * D, "residual": {c: rng.exponential(1.0, GRAINS) - 1.0 for c in COMPONENTS}}
            for p in range(PACKINGS)
        ]
        corr = co.band_correlation(bands, D, CORR_CFG, WINDOWS, seed=rep)["components"]
        for c in COMPONENTS:
            est[c].append(corr[c]["integral_scale_D"])
            se[c].append(corr[c]["integral_scale_se_D"])
            lo[c].append(corr[c]["integral_scale_ci_D"][0])
            hi[c].append(corr[c]["integral_scale_ci_D"][1])
    for c in COMPONENTS:
        assert_calibrated(f"integral_scale_D {c}, independent cells", est[c], se[c], lo[c], hi[c], 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("c", COMPONENTS)
def test_correlation_function_is_calibrated(correlation_replicates, c):
    """rho_r_se and rho_r_ci at distances 0.75, 1.25, 2.25 D and rho_lag_se and rho_lag_ci at lags 1,
    2, 5 (the bins and lags where the synthetic fields' correlation is far from 0 and where it is not)."""
    reps, truth = correlation_replicates["replicates"], correlation_replicates["truth"][c]
    for b in (1, 2, 4):
        assert_calibrated(f"rho_r {c} bin {b}", *per_component(reps, c, "rho_r", b), truth["rho_r"][b])
    for k in (0, 1, 4):
        assert_calibrated(f"rho_lag {c} lag {k + 1}", *per_component(reps, c, "rho_lag", k), truth["rho_lag"][k])


@pytest.mark.slow
def test_effective_number_and_predicted_frame_are_calibrated(correlation_replicates):
    """f(𝒩) (inflation_se, inflation_ci) and so N_eff's interval (n_eff_ci: 𝒩/f of f's bounds), and the
    N_eff-predicted CV₉₅ (predicted_cv95_se, predicted_cv95_ci) at 𝒩 = 5 and 20, Σ_zz."""
    reps, truth = correlation_replicates["replicates"], correlation_replicates["truth"]
    for i, n in enumerate(WINDOWS):
        assert_calibrated(
            f"inflation zz N={n}", *per_component(reps, "zz", "inflation", i), truth["zz"]["inflation"][i]
        )
        e = [r[0]["components"]["zz"] for r in reps]
        hits = [v["n_eff_ci"][0][i] <= truth["zz"]["n_eff"][i] <= v["n_eff_ci"][1][i] for v in e]
        assert coverage_ok(hits), ("n_eff", n, np.mean(hits))
        print(f"\nCALIBRATION n_eff zz N={n}: coverage {np.mean(hits):.3f} (the interval of f, mapped)")
        pred = [r[0] for r in reps]
        assert_calibrated(
            f"predicted_cv95 N={n}",
            [p["predicted_cv95"][i] for p in pred],
            [p["predicted_cv95_se"][i] for p in pred],
            [p["predicted_cv95_ci"][0][i] for p in pred],
            [p["predicted_cv95_ci"][1][i] for p in pred],
            truth["predicted_cv95"][i],
        )


@pytest.mark.slow
def test_measured_frame_cv95_is_calibrated(correlation_replicates):
    """The measured frame's CV₉₅ of sliding windows (cv95_windows_ci, given without an SE) at 𝒩 = 5
    and 20 against the CV₉₅ of the same field's windows over 4000 packings. At 𝒩 = 20 its ×1.4
    widening still covers 96.8 % (3 % of the ensembles have the truth far above the interval: a pooled
    tail quantile of 12 packings, whose bootstrap SE grows with it, correlation 0.5); a log
    scale (95.0 %, ×1.4 97.3 %), log(1 + CV₉₅), the percentile and basic intervals and a MAD SE were no
    better (docs/measurements/calibration.md)."""
    reps, truth = correlation_replicates["replicates"], correlation_replicates["truth"]
    for i, n in enumerate(WINDOWS):
        f = [r[1][i] for r in reps]
        assert all(v["enough_windows"] for v in f) and not any("cv95_windows_se" in v for v in f)
        assert_covers(
            f"cv95_windows N={n}",
            [v["cv95_windows"] for v in f],
            [v["cv95_windows_ci"][0] for v in f],
            [v["cv95_windows_ci"][1] for v in f],
            truth["cv95_windows"][i],
            widened_fails=n < 20,
        )


LOBE = {"length": 1.5, "shift": 2.5}  # a field with a negative lobe: ρ crosses 0 near 1.7 D


def lobe_correlation(r):
    """Correlation of (g(x) − g(x + s))/√(2(1 − e^{−s/L})) for g of correlation e^{−r/L}, with the
    packing offsets: positive up to about 1.7 D, negative beyond (its minimum −0.41 at r = s)."""
    L, s = LOBE["length"], LOBE["shift"]
    C = lambda d: np.exp(-np.abs(d) / L)  # noqa: E731
    rho = (2 * C(r) - C(np.asarray(r) - s) - C(np.asarray(r) + s)) / (2 * (1 - C(s)))
    return (rho + OFFSET_SD**2) / (1 + OFFSET_SD**2)


def lobe_fields(rng, x):
    """Standard fields at positions x (P, n) with lobe_correlation (offsets included): a Gaussian
    field g on the merged positions x and x + s (the Ornstein–Uhlenbeck recursion is exact at any
    spacing), differenced."""
    L, s = LOBE["length"], LOBE["shift"]
    y = np.concatenate([x, x + s], axis=-1)
    order = np.argsort(y, axis=-1, kind="stable")
    g_sorted = ou_fields(rng, np.take_along_axis(y, order, -1), L, y.shape)
    g = np.empty_like(g_sorted)
    np.put_along_axis(g, order, g_sorted, -1)
    n = x.shape[-1]
    u = (g[..., :n] - g[..., n:]) / np.sqrt(2 * (1 - np.exp(-s / L)))
    return (u + rng.normal(0.0, OFFSET_SD, (x.shape[0], 1))) / np.sqrt(1 + OFFSET_SD**2)


@pytest.mark.slow
def test_zero_crossing_is_calibrated():
    """zero_crossing_ci_D (the band of ρ(r)'s pointwise intervals inverted:
    correlation.zero_crossing_interval) over 400 synthetic ensembles of 12 packings whose three
    components are independent fields with a negative lobe (lobe_correlation), against the crossing
    of the model's correlation averaged over the band's pairs (as correlation_truth does). The
    bootstrap's own SE of r₀, replaced, was 1.33–1.46 of its spread: checked here."""
    rng = np.random.default_rng(3805)
    x = positions(rng, (2000, GRAINS))
    B = int(CORR_CFG["max_distance_D"] / CORR_CFG["bin_width_D"])
    centres = (np.arange(B) + 0.5) * CORR_CFG["bin_width_D"]
    d = np.concatenate([(x[:, k:] - x[:, :-k]).ravel() for k in range(1, 25)])
    d = d[d < CORR_CFG["max_distance_D"]]
    b = (d / CORR_CFG["bin_width_D"]).astype(int)
    npairs = np.bincount(b, minlength=B).astype(float)
    truth = co.zero_crossings(centres, (np.bincount(b, lobe_correlation(d), B) / npairs)[None, :], npairs)[0]
    assert 1.4 < truth < 2.0, truth

    def crossings(rho_r, np_r):  # the bootstrap's own r₀ of every component, to show its SE
        R, C, _ = rho_r.shape
        return co.zero_crossings(centres, rho_r.reshape(R * C, B), np.repeat(np_r, C, 0)).reshape(R, C)

    est, lo, hi, boot_se = ({c: [] for c in COMPONENTS} for _ in range(4))
    for rep in range(REPLICATES):
        x = positions(rng, (PACKINGS, GRAINS))
        fields = {c: lobe_fields(rng, x) for c in COMPONENTS}
        bands = [{"x": x[p] * D, "residual": {c: fields[c][p] for c in COMPONENTS}} for p in range(PACKINGS)]
        corr = co.band_correlation(bands, D, CORR_CFG, WINDOWS, seed=rep)
        boot = correlation_bootstrap(bands, crossings, rep)[1:]
        for i, c in enumerate(COMPONENTS):
            e = corr["components"][c]
            est[c].append(e["zero_crossing_D"])
            lo[c].append(e["zero_crossing_ci_D"][0])
            hi[c].append(e["zero_crossing_ci_D"][1])
            boot_se[c].append(boot[2][i])
    for c in COMPONENTS:
        ratio = np.sqrt(np.mean(np.square(boot_se[c]))) / np.std(est[c], ddof=1)
        print(f"\nCALIBRATION zero_crossing_D ({c} field), the bootstrap's SE (replaced): SE/spread {ratio:.3f}")
        assert abs(ratio - 1) > 0.1
        assert_covers(f"zero_crossing_D ({c} field)", est[c], lo[c], hi[c], truth)


# ---------------------------------------------------------------------------------------------- #
# the packing sample: grains of one packing, resampled by blocks (stats/normal_shear.unit_correlations)
# ---------------------------------------------------------------------------------------------- #
@pytest.mark.slow
def test_packing_sample_correlation_is_calibrated_by_blocks():
    """Hypothesis (iii) at the packing sample: Pearson's r of a normal and a shear component over the
    ~280 grains of one packing's band, neighbours correlated along x (ℓ = 1.5 D in both) and the two
    components correlated r = 0.3 at each grain. Resampled by blocks of 25 grains (11 units, as
    correlation.unit_ids makes them), r's SE and t interval are calibrated over 400 bands; Fisher's
    interval, which takes the grains as independent, is too short (checked: it fails the same test)."""
    rng = np.random.default_rng(3803)
    n, r_true, reps = 280, 0.3, 400
    x = positions(rng, (reps, n))
    z = ou_fields(rng, x, 1.5, (3, reps, n))
    a, b = z[0], r_true * z[0] + np.sqrt(1 - r_true**2) * z[1]
    units, n_units = co.unit_ids([n], CORR_CFG["block_grains"], CORR_CFG["min_units"])
    T = lambda s11, s13: np.stack([np.stack([np.zeros(n), s13], -1), np.stack([s13, s11], -1)], -2)  # noqa: E731
    est, se, lo, hi, f_lo, f_hi = [], [], [], [], [], []
    for k in range(reps):
        e = normal_shear.normal_shear(T(a[k], b[k]), 0.0, {}, n_resamples=200, seed=k, units=(units[0], n_units))
        e = e["11-13"]
        est.append(e["pearson"])
        se.append(e["pearson_se"])
        lo.append(e["pearson_ci"][0])
        hi.append(e["pearson_ci"][1])
        f = normal_shear.normal_shear(T(a[k], b[k]), 0.0, {}, n_resamples=0)["11-13"]
        f_lo.append(f["pearson_ci"][0])
        f_hi.append(f["pearson_ci"][1])
    assert_calibrated("packing sample Pearson r (blocks)", est, se, lo, hi, r_true)
    ratio, cover, ok = calibration(est, (np.array(f_hi) - np.array(f_lo)) / 3.92, f_lo, f_hi, r_true)
    print(
        f"CALIBRATION packing sample Pearson r (Fisher, grains independent): SE/spread {ratio:.3f}, coverage {cover:.3f}"
    )
    assert not ok
