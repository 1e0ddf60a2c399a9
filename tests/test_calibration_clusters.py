"""Monte Carlo calibration of the errors analysis.point_analysis gives the samples that are not
independent draws (stats/clustered.py): the packing sample (~280 grains of ONE packing along a band,
neighbours correlated; units: blocks of 25 grains) and a pooled point + mirror pair (two cells of each
of M packings, which share the packing's offset; units: the packings); and, beside them, single
cells of M packings (independent draws: a Case 2 point at the default's M = 8, a Case 1 point).

Synthetic samples with a known truth and the variation real data have: for the packing sample, bands
of 280 jittered grains with fields correlated along x (ℓ = 1.5 D) whose marginals are exponential
(Σ₁₁), heavy-tailed (Σ₃₃: part correlated, part independent exponential) and Laplace (Σ₁₃); for the
pair, M = 8 and 16 packings with a packing factor shared by the point and its mirror (the normal
components' scale, Gamma with CV 0.5; a shear offset), half of it in the packing's continuum; for
single cells, the study's hypothesis (exponential normal components of each packing's expected mean,
a Laplace shear) with expected means that vary between packings (CV 0.1).
Criterion (tests/test_calibration.calibration): √mean(SE²) within ±10 % of the spread of the estimates
over the replicates and 95 % intervals covering the truth within 3 binomial SEs; the same check fails
with the SE and interval scaled by 0.7 and by 1.4. The grain-independent errors the analysis gave
these samples before fail it (test_*_old_errors_*). Fixed seeds.
"""

import numpy as np
import pytest
from scipy import stats

from granular import analysis
from granular.stats import correlation as co
from granular.stats import sample_stats
from test_calibration import calibration, coverage_ok, exponential_fields, positions

REPLICATES = 400
GRAINS, ELL, BLOCK = 280, 1.5, 25  # the packing sample: its band's grains, correlation length (D), block
MU = {"11": 2.0, "33": 1.0}  # true means of the normal components
B13 = 0.5  # the shear's Laplace diversity
HEAVY = 0.6  # Σ₃₃'s correlated share of variance (the rest an independent exponential: not exponential)
PACKING_CV, EXPLAINED, SHEAR_OFFSET = 0.5, 0.5, 0.5  # the pair: packing factor, its share in E, shear offset
CELL_CV = 0.1  # single cells: the packings' expected values' spread (Case 2 O at the default: 0.05–0.1)
# the grain- or cell-independent errors that fail the check (assert_old_fail)
OLD_FAILS = ("mean 11 (exponential interval)", "mean test 13", "b (Laplace diversity)", "P (b–P)")
OLD_FAILS_PAIR = ("mean 11 (exponential interval)", "expected mean 11", "b (Laplace diversity)", "P (b–P)")
# Not calibrated, measured with these seeds (strict: each must fail, assert_all_calibrated). Over 8
# cells or pairs the median's interval (Hettmansperger-Sheather's over cells: 94.8 %; the sign test's
# over pairs) and the Gamma shape's (94 % over cells) cover their level but their ×1.4 widening only
# 98 %, too coarse to fail, and so is the rotation's interval over 8 pairs, which is every angle in
# 58 % of them (the Gamma shape's Fisher SE, 0.75-0.90 of the spread over cells, is not checked here:
# bootstrapped_over_units): all in analysis.json, none printed by the report.
# Calibrated since sample_stats.mean_ratio_test,
# positive_mean_interval and Fieller's rotation interval: a pair's P and Σ₁₁ mean test (the symmetric
# t covered 90-91 %; now 92-94 %, at M = 8 at the edge of the tolerance) and its rotation (the delta
# method's SE was 1.15-1.44 of the spread; Fieller's interval has no SE and covers 95-95.5 %).
KNOWN = {
    "band": (),
    8: ("Laplace location interval (passes scaled)", "rotation interval (passes scaled)"),
    16: ("Laplace location interval (passes scaled)",),
}
KNOWN_CELLS = {
    8: ("gamma shape 11 interval (passes scaled)", "Laplace location interval (passes scaled)"),
    16: (),
}
CFG = {"level": 0.95, "ks_mc": 00, "correlation": {"bootstrap": 200}}


def tensor(s11, s33, s13):
    """Tensors (..., 2, 2) whose components in the frame θ = 0 are Σ₁₁ = zz, Σ₃₃ = xx, Σ₁₃ = xz."""
    return np.stack([np.stack([s33, s13], -1), np.stack([s13, s11], -1)], -2)


def band_samples(rng, reps):
    """reps packing samples: (T (reps, n, 2, 2), E (reps, n, 2, 2), units (n,), U)."""
    x = positions(rng, (reps, GRAINS))
    e = exponential_fields(rng, x, ELL, 4)
    white = rng.exponential(1.0, x.shape)
    s11 = MU["11"] * e[0]
    s33 = MU["33"] * (1.0 + np.sqrt(HEAVY) * (e[1] - 1.0) + np.sqrt(1 - HEAVY) * (white - 1.0))
    s13 = B13 * (e[2] - e[3])
    E = np.broadcast_to(tensor(MU["11"], MU["33"], 0.0), x.shape + (2, 2))
    units, U = co.sample_units(x[0], np.zeros(GRAINS, int), BLOCK, 8)  # x sorted: blocks in grain order
    return tensor(s11, s33, s13), E, units, U


def pair_samples(rng, reps, M):
    """reps pooled point + mirror samples of M packings: (T (reps, 2M, 2, 2), E, units (2M,), M). A
    packing's factor g (Gamma, mean 1) scales both cells' normal components, half of it is in the
    packing's continuum E; its shear offset is shared by both cells (the mirror's already reflected)."""
    g = rng.gamma(1 / PACKING_CV**2, PACKING_CV**2, (reps, M))
    offset = rng.normal(0.0, SHEAR_OFFSET, (reps, M))
    cells = lambda v: np.concatenate([v, v], axis=1)  # noqa: E731  (point, mirror)
    s11 = MU["11"] * cells(g) * rng.exponential(1.0, (reps, 2 * M))
    s33 = MU["33"] * cells(g) * rng.exponential(1.0, (reps, 2 * M))
    s13 = B13 * (rng.laplace(0.0, 1.0, (reps, 2 * M)) + cells(offset))
    e = cells(1.0 + EXPLAINED * (g - 1.0))
    E = tensor(MU["11"] * e, MU["33"] * e, np.zeros_like(e))
    return tensor(s11, s33, s13), E, np.tile(np.arange(M), 2), M


def cell_samples(rng, reps, M):
    """reps samples of one cell of each of M packings (a Case 2 point without its mirror, a Case 1
    point), under the study's hypothesis: each normal component exponential with its own packing's
    expected mean E_i, which varies between packings (a factor g of CV CELL_CV), the shear Laplace
    about 0 with diversity B13·g; independent between packings: (T, E, None, M)."""
    g = rng.gamma(1 / CELL_CV**2, CELL_CV**2, (reps, M))
    s11 = MU["11"] * g * rng.exponential(1.0, (reps, M))
    s33 = MU["33"] * g * rng.exponential(1.0, (reps, M))
    s13 = B13 * g * rng.laplace(0.0, 1.0, (reps, M))
    return tensor(s11, s33, s13), tensor(MU["11"] * g, MU["33"] * g, np.zeros_like(g)), None, M


def truth(kind):
    """The true values the estimates aim at, from 2·10⁶ draws of the same marginals: the means, the
    shear diversity b = E|Σ₁₃|, the Gamma fit's limit (shape of the positive values' MLE), θ = 0."""
    rng = np.random.default_rng(3899)
    n = 2_000_000
    if kind == "band":
        s33 = MU["33"] * (
            1.0 + np.sqrt(HEAVY) * (rng.exponential(1, n) - 1) + np.sqrt(1 - HEAVY) * (rng.exponential(1, n) - 1)
        )
        s11, b = MU["11"] * rng.exponential(1.0, n), B13
    elif kind == "cells":
        g = rng.gamma(1 / CELL_CV**2, CELL_CV**2, n)
        s11, s33 = MU["11"] * g * rng.exponential(1.0, n), MU["33"] * g * rng.exponential(1.0, n)
        b = B13 * np.mean(g)
    else:
        g = rng.gamma(1 / PACKING_CV**2, PACKING_CV**2, n)
        s11, s33 = MU["11"] * g * rng.exponential(1.0, n), MU["33"] * g * rng.exponential(1.0, n)
        b = B13 * np.mean(np.abs(rng.laplace(0.0, 1.0, n) + rng.normal(0.0, SHEAR_OFFSET, n)))
    shape = {c: stats.gamma.fit(v[v > 0], floc=0)[0] for c, v in (("11", s11), ("33", s33))}
    return {"11": MU["11"], "33": MU["33"], "13": 0.0, "b": b, "shape": shape, "P": 0.5 * (MU["11"] + MU["33"])}


def analyse(kind, M=None, seed=3810):
    """point_analysis of REPLICATES synthetic samples of one kind, with their units (new) and as
    independent draws (old): {"new": [...], "old": [...], "truth": ..., "U": U}."""
    rng = np.random.default_rng(seed + (M or 0))
    samples = {"band": lambda: band_samples(rng, REPLICATES), "pair": lambda: pair_samples(rng, REPLICATES, M)}
    T, E, units, U = samples.get(kind, lambda: cell_samples(rng, REPLICATES, M))()
    out = {"new": [], "old": [], "truth": truth(kind), "U": U}
    for k in range(REPLICATES):
        old = analysis.point_analysis(T[k], {"surface": E[k]}, "surface", CFG, k)
        out["old"].append(old)  # for cells, independent draws: their errors are the new ones
        out["new"].append(
            old if units is None else analysis.point_analysis(T[k], {"surface": E[k]}, "surface", CFG, k, (units, U))
        )
    return out


def quantities(results, truth):
    """name → (estimates, SEs, lows, highs, truth) of every error point_analysis reports."""
    comp = lambda c: [r["components"][c] for r in results]  # noqa: E731
    q = {}
    for c in ("11", "33"):
        e = comp(c)
        q[f"mean {c} (exponential interval)"] = (
            [v["sample_mean"] for v in e],
            [v["standard_error"] for v in e],
            [v["fit"]["fitted"]["scale_ci"][0] for v in e],
            [v["fit"]["fitted"]["scale_ci"][1] for v in e],
            truth[c],
        )
        if bootstrapped_over_units(e[0]["gamma"]):  # else its interval alone: intervals()
            q[f"gamma shape {c}"] = (
                [v["gamma"]["shape"] for v in e],
                [v["gamma"]["shape_se"] for v in e],
                [v["gamma"]["shape_ci"][0] for v in e],
                [v["gamma"]["shape_ci"][1] for v in e],
                truth["shape"][c],
            )
    e = comp("11")
    expected = np.array([v["expected"] for v in e])
    if np.std(expected) > 0:  # the pair: each packing's own continuum (the band's is one packing's)
        se = np.array([v["expected_se"] for v in e])
        half = stats.t.ppf(0.975, [v["mean_test"]["df"] for v in e]) * se
        q["expected mean 11"] = (expected, se, expected - half, expected + half, truth["11"])
    for c in ("11", "13"):
        t = [v["mean_test"] for v in comp(c)]
        if "log_ratio_se" in t[0]:  # a normal component's: log(mean Σ / mean E), its truth 0
            r = np.log([v["ratio"] for v in t])
            ci = np.log([v["ratio_ci"] for v in t])
            q[f"mean test {c}"] = (r, [v["log_ratio_se"] for v in t], ci[:, 0], ci[:, 1], 0.0)
            continue
        half = [stats.t.ppf(0.975, v["df"]) * v["se_difference"] for v in t]
        d = np.array([v["mean_difference"] for v in t])
        q[f"mean test {c}"] = (d, [v["se_difference"] for v in t], d - half, d + half, 0.0)
    fits = [v["fit"] for v in comp("13")]
    p = [f["predicted"] for f in fits]
    q["b (Laplace diversity)"] = (
        [v["scale"] for v in p],
        [v.get("scale_se", v["scale"] / np.sqrt(f["n"])) for v, f in zip(p, fits, strict=True)],
        [v["scale_ci"][0] for v in p],
        [v["scale_ci"][1] for v in p],
        truth["b"],
    )
    rot = [r["rotation"] for r in results]
    if "measured_se_deg" in rot[0]:
        q["rotation"] = (
            [v["measured_deg"] for v in rot],
            [v["measured_se_deg"] for v in rot],
            [v["measured_ci_deg"][0] for v in rot],
            [v["measured_ci_deg"][1] for v in rot],
            0.0,
        )
    bp = [r["b_P"] for r in results]
    q["P (b–P)"] = (
        [v["P"] for v in bp],
        [v["P_se"] for v in bp],
        [v["P_ci"][0] for v in bp],
        [v["P_ci"][1] for v in bp],
        truth["P"],
    )
    return q


def covered(lows, highs, truth):
    """Whether each interval covers the truth."""
    return (np.asarray(lows, float) <= truth) & (truth <= np.asarray(highs, float))


def bootstrapped_over_units(gamma):
    """Whether a Gamma fit's SE and interval come from a bootstrap over units (the packing sample's
    blocks); else the samples are taken as independent draws: a parametric bootstrap's interval and
    the Fisher information's SE, asymptotic (0.75–0.90 of the spread over 8 and 16 cells, where the
    MLE is far from normal: tests/test_sample_stats.py checks that shortfall), not checked here."""
    return gamma.get("resampled", "").endswith(" units")


def intervals(results, truth):
    """name → (estimates, lows, highs, truth) of the intervals that come without a calibrated SE: the
    Laplace location (the median), the mean tensor's rotation (its SE, when given, is in quantities)
    and the Gamma shape of samples taken as independent draws (parametric bootstrap)."""
    loc = [r["components"]["13"]["fit"]["fitted"] for r in results]
    rot = [r["rotation"] for r in results]
    shapes = {}
    for c in ("11", "33"):
        g = [r["components"][c]["gamma"] for r in results]
        if not bootstrapped_over_units(g[0]):
            shapes[f"gamma shape {c}"] = (
                [v["shape"] for v in g],
                [v["shape_ci"][0] for v in g],
                [v["shape_ci"][1] for v in g],
                truth["shape"][c],
            )
    return shapes | {
        "Laplace location": (
            [v["loc"] for v in loc],
            [v["loc_ci"][0] for v in loc],
            [v["loc_ci"][1] for v in loc],
            0.0,
        ),
        "rotation": (
            [v["measured_deg"] for v in rot],
            [v["measured_ci_deg"][0] for v in rot],
            [v["measured_ci_deg"][1] for v in rot],
            0.0,
        ),
    }


def scaled_coverage(est, lo, hi, truth, scale):
    """Coverage of the intervals with their distances from the estimate scaled by `scale`."""
    est = np.asarray(est, float)
    return covered(est + scale * (np.asarray(lo) - est), est + scale * (np.asarray(hi) - est), truth)


def assert_all_calibrated(data, label, known=()):
    """Every error of the new (by units) results is calibrated, and the same check rejects it scaled by
    0.7 and by 1.4, but for the `known` entries, which must fail so (a strict xfail each: one that
    starts to pass fails the test too, so its entry goes). Printed: run with -s."""
    failing = []
    for name, q in quantities(data["new"], data["truth"]).items():
        if q[1] is None:
            continue
        ratio, cover, ok = calibration(*q)
        scaled = {s: calibration(*q, s) for s in (0.7, 1.4)}
        print(
            f"\nCALIBRATION {label} {name}: SE/spread {ratio:.3f}, coverage {cover:.3f} (n = {len(q[0])}); "
            + "; ".join(f"×{s}: {r:.3f}, {c:.3f}, {'passes' if o else 'fails'}" for s, (r, c, o) in scaled.items())
            + ("" if ok else " NOT CALIBRATED")
        )
        failing += ([] if ok else [name]) + (
            [f"{name} (passes scaled)"] if any(o for _, _, o in scaled.values()) else []
        )
    for name, (est, lo, hi, truth) in intervals(data["new"], data["truth"]).items():
        cover = {s: scaled_coverage(est, lo, hi, truth, s) for s in (1.0, 0.7, 1.4)}
        ok = coverage_ok(cover[1.0])
        print(f"\nCALIBRATION {label} {name}: coverage " + ", ".join(f"×{s}: {v.mean():.3f}" for s, v in cover.items()))
        failing += [] if ok else [f"{name} interval"]
        failing += [f"{name} interval (passes scaled)"] if coverage_ok(cover[0.7]) or coverage_ok(cover[1.4]) else []
    assert sorted(failing) == sorted(known), (label, "not calibrated:", failing, "known:", known)


def assert_old_fail(data, label, expected_failures):
    """The grain-independent errors (no units) fail the criterion for every quantity named."""
    q = quantities(data["old"], data["truth"])
    for name in expected_failures:
        ratio, cover, ok = calibration(*q[name])
        print(f"\nCALIBRATION {label} {name} (as independent draws): SE/spread {ratio:.3f}, coverage {cover:.3f}")
        assert not ok, (name, ratio, cover)


@pytest.fixture(scope="module")
def band():
    """REPLICATES packing samples (bands of 280 grains of one packing) through point_analysis."""
    return analyse("band")


@pytest.fixture(scope="module", params=[8, 16])
def pair(request):
    """REPLICATES pooled point + mirror samples of M = 8 and 16 packings through point_analysis."""
    return analyse("pair", request.param)


@pytest.fixture(scope="module", params=[8, 16])
def cells(request):
    """REPLICATES samples of one cell of each of M = 8 and 16 packings through point_analysis."""
    return analyse("cells", request.param)


@pytest.mark.slow
def test_single_cell_errors_are_calibrated(cells):
    """One cell of each of M packings (a Case 2 point at the default's M = 8, a Case 1 point at 16):
    independent draws, skewed (exponential cells of a Gamma packing factor), the same errors as the
    pair's. The t test of the differences that the normal components' mean test replaced covered
    89.8 % at M = 8 on exponential cells (sample_stats.mean_ratio_test)."""
    assert_all_calibrated(cells, f"cells M={cells['U']}", KNOWN_CELLS[cells["U"]])


@pytest.mark.slow
def test_packing_sample_errors_are_calibrated_by_blocks(band):
    """The packing sample's errors by blocks of 25 grains (11 units): the means of Σ₁₁ and Σ₃₃ with
    the fitted exponential's interval, the mean tests of Σ₁₁ and Σ₁₃, the Laplace diversity b, the
    Gamma shapes, P of the b–P point and the rotation (SE and interval), the Laplace location's
    interval; and the grain-independent errors they replace fail the same check."""
    assert band["U"] == 11
    assert_all_calibrated(band, "packing sample", KNOWN["band"])
    assert_old_fail(band, "packing sample", OLD_FAILS)


@pytest.mark.slow
def test_pooled_pair_errors_are_calibrated_over_packings(pair):
    """A pooled point + mirror pair's errors over its M packings (8 and 16), the same quantities as the
    packing sample's, and its expected ensemble mean's SE; the errors over 2M independent cells they
    replace fail the same check. The scene's units of a pooled set are its packings."""
    M = pair["U"]
    runs = np.arange(M)
    units, n_units = analysis.scene.sample_set_units(None, {}, "A+A_m", {"parts": [(0, 0, runs, False)] * 2})
    assert n_units == M and np.array_equal(units, np.tile(runs, 2))
    assert_all_calibrated(pair, f"pair M={M}", KNOWN[M])
    assert_old_fail(pair, f"pair M={M}", OLD_FAILS_PAIR)


# ---------------------------------------------------------------------------------------------- #
# the KS p-values: their type-I error rate on clustered samples of the hypothesised laws
# ---------------------------------------------------------------------------------------------- #
KS_MC = 199


def null_samples(rng, kind, reps):
    """(Exp(1) samples, Laplace(0, 1) samples, units) of exactly the hypothesised marginals, clustered:
    bands of 280 grains with fields of ℓ = 1.5 D, or M point + mirror pairs whose two cells correlate
    0.64 ((z₁² + z₂²)/2 of Gaussians correlated 0.8 is Exp(1); a Laplace is the difference of two)."""
    if kind == "band":
        x = positions(rng, (reps, GRAINS))
        e = exponential_fields(rng, x, ELL, 3)
        return e[0], e[1] - e[2], co.sample_units(x[0], np.zeros(GRAINS, int), BLOCK, 8)[0]
    z = rng.normal(size=(4, reps, kind))
    both = np.concatenate([z, 0.8 * z + 0.6 * rng.normal(size=z.shape)], axis=2)  # (point, mirror)
    e = 0.5 * (both[0::2] ** 2 + both[1::2] ** 2)
    return e[0], e[0] - e[1], np.tile(np.arange(kind), 2)


def ks_pvalues(rng, kind, units=True):
    """The four KS p-values (exponential predicted/fitted, Laplace predicted/fitted) of REPLICATES
    null samples, with their units (KS_MC unit resamples) or as independent draws (plain kstest)."""
    ex, lap, u = null_samples(rng, kind, REPLICATES)
    p = {k: [] for k in ("exponential predicted", "exponential fitted", "Laplace predicted", "Laplace fitted")}
    for k in range(REPLICATES):
        a = sample_stats.exponential_analysis(ex[k], 1.0, 0.95, KS_MC if units else 0, k, u if units else None)
        b = sample_stats.laplace_analysis(lap[k], 0.0, 0.95, KS_MC if units else 0, k, u if units else None)
        for name, fit in (("exponential", a), ("Laplace", b)):
            p[f"{name} predicted"].append(fit["predicted"]["ks_pvalue"])
            p[f"{name} fitted"].append(fit["fitted"]["ks_pvalue"])
    return {k: np.asarray(v) for k, v in p.items()}


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["band", 8, 16])
def test_ks_pvalues_of_clustered_samples_are_calibrated(kind):
    """On clustered samples of the hypothesised laws the KS p-values reject at 5 % at most at their
    nominal rate within 3 binomial SEs: the band's unit bootstrap at it (the Laplace fit's, location
    and diversity refitted, at most: conservative, its output says so), a pair's Bonferroni over the
    points and the mirrors at most at it (conservative by construction). On the band the plain kstest,
    which takes the draws as independent, rejects the true exponential too often."""
    rng = np.random.default_rng(3820 + (0 if kind == "band" else kind))
    p = ks_pvalues(rng, kind)
    tol = 3 * np.sqrt(0.05 * 0.95 / REPLICATES)
    for name, v in p.items():
        print(f"\nCALIBRATION KS {name} ({kind}, by units): type-I {np.mean(v < 0.05):.3f} at 5 %")
        if name == "Laplace fitted" or kind != "band":
            assert np.mean(v < 0.05) < 0.05 + tol, name
        else:
            assert abs(np.mean(v < 0.05) - 0.05) < tol, name
    plain = ks_pvalues(np.random.default_rng(3820 + (0 if kind == "band" else kind)), kind, units=False)
    for name, v in plain.items():
        print(f"CALIBRATION KS {name} ({kind}, draws independent): type-I {np.mean(v < 0.05):.3f} at 5 %")
    if kind == "band":
        assert np.mean(plain["exponential predicted"] < 0.05) > 0.05 + tol
