"""Analysis of one scene's ensemble.nc and of the whole study (the cores of the analysis scripts).

Conventions and choices (the report's captions point here):

* Only runs with status "ok" and finite stresses are samples.
* The continuum is evaluated PER PACKING, with that packing's own parameters (continuum.packing_tensors):
  its gravity fit H, γ, K₀ and, in Case 2, its footing's load p = |F|/(2a), centre x₀ and base height.
  No parameter is drawn at random: the parameters' joint spread between packings (corr(H, γ) is strongly
  negative, γH is fixed by the weight) is carried by the packings themselves. Every sample i (one cell
  of one packing) has its own expected tensor E_i; a mirror sample's E_i is that packing's continuum at
  the mirror point, reflected like the sample.
* Two expected quantities per point and component (continuum.expected_summary):
  - "interval": where ONE packing's expected value lies (central `level` quantiles over the packings
    of E_i), "sd_expected" its spread;
  - "expected": the expected ENSEMBLE mean, mean_i E_i, with "expected_se" = sd(E_i)/√n.
  A per-packing fit error is not added on top: it is part of the between-packing spread of the fitted
  parameters, so it is already in the spread of E_i.
* The test of the mean ("mean_test", mean_test): whether the ensemble's mean stress equals the
  continuum's expected mean given each packing's parameters, of size α = 1 − `level`, "pass" when
  p ≥ α. A normal component (positive): the t test of log(mean Σ / mean E) with the delta method's
  SE (sample_stats.mean_ratio_test; the t test of the differences covered 90 % on 8 exponential
  cells); the shear: the paired differences d_i = Σ_i − E_i (sample minus its own packing's expected
  value, the same component in the same frame), a one-sample t test of mean(d) = 0
  (scipy.stats.ttest_1samp). Both assume the samples independent, which holds between packings (one
  cell per packing and point).
* Samples that are not independent draws: the packing sample (neighbouring grains of one packing are
  correlated, correlation.py measures it; units: blocks of adjacent grains) and a pooled point + mirror
  pair (two cells of one packing; units: the packings). Their SEs, intervals and tests (the mean and
  its test, expected_se, the fits' intervals and KS p-values, the Gamma fit, the rotation, b–P) are
  computed over the units (stats/clustered.py, Student's t with U − 1 degrees of freedom), each entry
  saying so ("resampled": "U units"); tests/test_calibration_clusters.py calibrates them.
* Load level (Case 2; analysis key `load_level`, default "surface"): the strip load sits at each
  packing's free surface H ("surface", what the study does) or at its footing's base ("base").
  Both are evaluated side by side for every point ("levels"); the selected one gives "expected",
  "interval", the frame, the mean test, the predicted distributions, b–P and the rotation test. The
  other level's components are given in the same fixed frame (its own θ, σ₁, σ₃ under
  "continuum_by_level"), so both compare with the same sample means.
* Components: xx, zz, xz of Σ in x–h axes (Σ_xz = stress[..., 0, 1], branch index first, as stored;
  h up, the continuum module's frame), and 11, 33, 13 in ONE FIXED FRAME per point: the principal frame
  θ̄ of the expected ensemble-mean tensor Ē = mean_i E_i (selected load level), after symmetrising each
  sample tensor (continuum module docstring). Not the per-packing frames: a pooled sample rotated
  into frames that differ per packing would mix directions, and the mean tensor would have no single
  frame to test. In the fixed frame mean_i E_i,13 = 0 exactly, though one packing's E_i,13 need not
  be 0; the paired differences use E_i in the same frame.
* Distribution fits of the pooled sample (KS against the predicted and the fitted exponential,
  Laplace): the predicted mean (normal components) and location (shear) are the expected ensemble
  mean in that frame.
* Mirror points are analysed on their own (their expected value is evaluated at x → −x, where the
  continuum σ_xz has the opposite sign) and, pooled with their original after reflection
  (granular.scene.reflected), as "<point>+<point>_m".
* b–P: b = E|Σ₁₃| in the fixed frame (Laplace diversity about the expected mean, 0), P = ½(mean Σ₁₁ +
  mean Σ₃₃). Rotation test: the measured mean tensor's principal rotation against θ̄.
* Settlement (Case 2, when ensemble.nc has `settlement` and `footing_start_h`): mean, sd and quantiles
  over the ok runs; absent variables give `settlement: null`.
"""

import json
import warnings

import numpy as np

from granular.analysis.footing import footing_state, settlement_summary
from granular.analysis.k0_structure import scene_k0_structure
from granular.physics import continuum, gravity_fit
from granular.scene import (
    Scene,
    correlation_defaults,
    is_mirror,
    is_packing_sample,
    is_pooled,
    packing_sample_name,
    pooled_name,
    reflected,
    unmirrored,
)
from granular.stats import clustered, sample_stats

NORMAL = ("xx", "zz", "11", "33")
SHEAR = ("xz", "13")
ALL_COMPONENTS = ("xx", "zz", "xz", "11", "33", "13")


# ---------------------------------------------------------------------------------------------- #
# reading
# ---------------------------------------------------------------------------------------------- #
def tensors(stress, component_names):
    """(..., 4) component array in the file's component order → (..., 2, 2) tensors (x, z)."""
    idx = {c: i for i, c in enumerate(component_names)}
    s = np.asarray(stress, float)
    return np.stack(
        [np.stack([s[..., idx["xx"]], s[..., idx["xz"]]], -1), np.stack([s[..., idx["zx"]], s[..., idx["zz"]]], -1)], -2
    )


def ok_runs(ds):
    return np.asarray(ds["status"].values == "ok")


def continuum_parameters(ds):
    """(mean, sd, footing half-width a) of the continuum parameters over the ok runs: a description
    of the ensemble (and the central solution of the application's frame and of the box check), not
    the source of the expected values, which are evaluated per packing (packing_parameters)."""
    ok = ok_runs(ds)
    mean, sd = {}, {}
    for k, se in (("H", "H_se"), ("gamma", "gamma_se"), ("K0", None)):
        mean[k], sd[k] = sample_stats.mean_and_spread(ds[k].values[ok], ds[se].values[ok] if se else None)
    footing = Scene.of_dataset(ds).footing
    a = footing.half_width if footing else 0.0
    if footing:
        mean["p"], sd["p"] = sample_stats.mean_and_spread(footing_pressure(ds, ok, a))
        mean["x0"], sd["x0"] = sample_stats.mean_and_spread(ds["footing_x"].values[ok])
        mean["h_base"], sd["h_base"] = sample_stats.mean_and_spread(ds["footing_bottom_h"].values[ok])
    return mean, sd, a


def footing_pressure(ds, ok, a):
    """p = F/(2a) of the ok runs. The run file stores the force by the grains on the footing, F > 0
    (yade/FORMAT.md); a negative one means a file of another convention: refuse it, do not abs()."""
    force = np.asarray(ds["footing_force"].values[ok], float)
    if np.any(force[np.isfinite(force)] <= 0):
        bad = np.asarray(ds["run"].values[ok])[np.isfinite(force) & (force <= 0)]
        raise ValueError(
            f"footing_force must be > 0 (the grains push the footing up; yade/FORMAT.md), "
            f"got {force[np.isfinite(force) & (force <= 0)][:3].tolist()} in runs {bad[:10].tolist()}"
        )
    return force / (2 * a)


def packing_parameters(ds):
    """Per-packing continuum parameters of the ok runs (arrays over continuum.PARAMETERS, in ok-run
    order) and the footing half-width a (0 in Case 1)."""
    ok = ok_runs(ds)
    params = {k: np.asarray(ds[k].values[ok], float) for k in ("H", "gamma", "K0")}
    footing = Scene.of_dataset(ds).footing
    a = footing.half_width if footing else 0.0
    if footing:
        params["p"] = footing_pressure(ds, ok, a)
        params["x0"] = np.asarray(ds["footing_x"].values[ok], float)
        params["h_base"] = np.asarray(ds["footing_bottom_h"].values[ok], float)
    return params, a


def parameter_correlation(params):
    """Pearson correlation between runs of every pair of per-packing parameters (finite runs)."""
    keys = [k for k in continuum.PARAMETERS if k in params]
    out = {}
    for i, k in enumerate(keys):
        for m in keys[i + 1 :]:
            u, v = np.asarray(params[k], float), np.asarray(params[m], float)
            good = np.isfinite(u) & np.isfinite(v)
            if good.sum() > 2 and np.std(u[good]) > 0 and np.std(v[good]) > 0:
                out[f"{k}-{m}"] = float(np.corrcoef(u[good], v[good])[0, 1])
            else:
                out[f"{k}-{m}"] = float("nan")
    return out


# ---------------------------------------------------------------------------------------------- #
# one point
# ---------------------------------------------------------------------------------------------- #
def point_analysis(T, E_by_level, selected, cfg, seed=0, units=None):
    """All statistics of the sample tensors T (n, 2, 2) at one point against their per-sample
    continuum tensors E_by_level {level: (n, 2, 2) extensive, aligned with T} (module docstring);
    `selected` names the level the tests use. Returns {"continuum", "continuum_by_level",
    "components": {c: {...}}, "rotation", "b_P", "n_no_continuum"}. units: (unit of every sample, number
    of units) for samples that are not independent draws: the grains of one packing (the packing
    sample; blocks of adjacent grains, correlation.sample_units) or a pooled point + mirror pair (the
    packings). Every SE, interval and test is then computed over the units (stats/clustered.py) and
    says so ("resampled": "U units")."""
    level = cfg["level"]
    T = np.asarray(T, float)
    E_sel = np.asarray(E_by_level[selected], float)
    finite_T = np.all(np.isfinite(T), axis=(-2, -1))
    good = finite_T & np.all(np.isfinite(E_sel), axis=(-2, -1))
    T, E = T[good], E_sel[good]
    u = np.asarray(units[0])[good] if units is not None and units[1] >= 2 else None
    exp_sel, e_comps, frame = continuum.expected_summary(E, level)
    by_level = {selected: (exp_sel, e_comps)}
    for name, E_l in E_by_level.items():
        if name != selected:
            summary, comps_l, _ = continuum.expected_summary(np.asarray(E_l, float)[good], level, theta=frame)
            by_level[name] = (summary, comps_l)
    comps = continuum.components(T, frame)
    out = {c: component_entry(c, comps[c], by_level, selected, cfg, seed + j, u) for j, c in enumerate(ALL_COMPONENTS)}
    keys = ("theta", "sigma1", "sigma3", "s")
    res = {
        "continuum": {k: exp_sel[k] for k in keys},
        "continuum_by_level": {name: {k: summ[k] for k in keys} for name, (summ, _) in by_level.items()},
        "frame_theta": frame,
        "components": out,
        "n_no_continuum": int(np.sum(finite_T & ~good)),
    }
    if len(T) >= 5:
        res["rotation"] = sample_stats.mean_tensor_rotation(T, frame, level, u)
        res["b_P"] = bp_point(comps, out, level, u)
    return res


def mean_test(c, x, per_sample, level, units):
    """The test of the mean of component c: a normal component's (positive) on the log scale
    (sample_stats.mean_ratio_test), a shear component's on the differences (mean_difference_test)."""
    if c in NORMAL:
        return sample_stats.mean_ratio_test(x, per_sample, level, units)
    return sample_stats.mean_difference_test(x - per_sample, level, units) | {"method": "t test of the differences"}


def expected_entry(summary, per_sample, level, units):
    """expected, expected_se and interval of one component at one load level; with units, the SE of
    the expected ensemble mean over them (a packing's point and mirror share its parameters)."""
    se = summary["expected_se"] if units is None else sample_stats.sample_mean(per_sample, level, units)["se"]
    return {"expected": summary["expected"], "expected_se": se, "interval": summary["interval"]}


def component_entry(c, x, by_level, selected, cfg, seed, units=None):
    """One component's statistics (point_analysis) from its sample values x and the expected values
    by load level {level: (summary, per-sample components)}; units: clustered.py's errors."""
    level, n_mc = cfg["level"], cfg["ks_mc"]
    m = sample_stats.sample_mean(x, level, units)
    summ, per_sample = by_level[selected]
    e = summ[c]
    entry = {
        **expected_entry(e, per_sample[c], level, units),
        "sd_expected": e["sd"],
        "sample_mean": m["mean"],
        "standard_error": m["se"],
        "sd": m["sd"],
        "n": m["n"],
        "load_level": selected if len(by_level) > 1 else None,
        "mean_test": mean_test(c, x, per_sample[c], level, units),
    }
    if units is not None:
        entry["resampled"] = f"{m['units']} units"
    if len(by_level) > 1:
        entry["levels"] = {
            name: {
                **expected_entry(sm[c], cl[c], level, units),
                "mean_test": mean_test(c, x, cl[c], level, units),
            }
            for name, (sm, cl) in by_level.items()
        }
    if m["n"] >= 5:
        if c in NORMAL:
            entry["fit"] = sample_stats.exponential_analysis(x, e["expected"], level, n_mc, seed, units)
            n_boot = {**correlation_defaults(), **cfg.get("correlation", {})}["bootstrap"]
            entry["gamma"] = sample_stats.gamma_fit(x, level, units, n_boot, seed)
            entry["families"] = sample_stats.compare_families(x, "normal")
        else:
            entry["fit"] = sample_stats.laplace_analysis(x, e["expected"], level, n_mc, seed, units)
            entry["families"] = sample_stats.compare_families(x, "shear")
    return entry


def bp_point(comps, out, level, units=None):
    """The b–P point: b = E|Σ₁₃ − expected| (the Laplace diversity with its interval), P = ½(mean Σ₁₁ +
    mean Σ₃₃) with its SE and interval over the n samples (M packings; on the log scale, P·exp(±t·SE/P),
    sample_stats.positive_mean_interval); with units, P's and
    b's SEs, their covariance (York's line reads them, summary.bp_points) and P's interval over the
    units (cluster-robust closed form, clustered.mean_covariance)."""
    b = out["13"]["fit"]["predicted"]
    p_i = 0.5 * (comps["11"] + comps["33"])
    P = sample_stats.sample_mean(p_i, level, units)
    bp = {
        "b": b["scale"],
        "b_ci": b["scale_ci"],
        "P": P["mean"],
        "P_se": P["se"],
        "P_ci": sample_stats.positive_mean_interval(P, level),  # P·exp(±t·SE/P), t at n − 1 (or U − 1)
        "n": P["n"],
        "b_xz": float(np.mean(np.abs(comps["xz"] - out["xz"]["expected"]))),
    }
    if units is not None:  # not independent draws: their errors by units
        abs_13 = np.abs(comps["13"] - out["13"]["expected"])
        _, cov = clustered.mean_covariance(np.stack([p_i, abs_13]), units)
        bp.update(b_se=float(np.sqrt(cov[1, 1])), b_P_cov=float(cov[0, 1]), resampled=f"{P['units']} units")
    return bp


# ---------------------------------------------------------------------------------------------- #
# one scene
# ---------------------------------------------------------------------------------------------- #
def _sample_units(ds, cfg):
    """The packing sample's resampling units (correlation.sample_units with analysis.correlation's
    block_grains and min_units), None without its positions or that config."""
    from granular.stats.correlation import sample_units

    if not cfg.get("correlation") or "sample_x" not in ds:
        return None
    corr = {**correlation_defaults(), **cfg["correlation"]}
    seeds = ds["sample_seed"].values if "sample_seed" in ds else np.zeros(ds.sizes["sample"], int)
    return sample_units(ds["sample_x"].values, seeds, corr["block_grains"], corr["min_units"])


def sample_set_units(ds, cfg, name, smp):
    """The resampling units of a sample set (sample_sets) whose samples are not independent draws:
    the packing sample's (_sample_units) and a pooled point + mirror pair's, its packings (every
    part's ok-run index: a packing's point and mirror are one unit); None for a point."""
    if is_packing_sample(name):
        return _sample_units(ds, cfg)
    if is_pooled(name):
        runs = np.concatenate([np.asarray(part[2], int) for part in smp["parts"]])
        return runs, int(len(np.unique(runs)))
    return None


def scene_analysis(ds, cfg):
    """Everything for one scene (an xarray Dataset laid out as workflow/DATASET.md)."""
    ok = ok_runs(ds)
    vc = float(ds.attrs["control_volume"])
    mean, sd, a = continuum_parameters(ds)
    params, _ = packing_parameters(ds)
    scene = Scene.of_dataset(ds)
    loaded, selected = scene.loaded, scene.load_level(cfg["load_level"])
    levels = list(continuum.LOAD_LEVELS) if loaded else [selected]
    measurement = json.loads(ds.attrs.get("measurement_config", "{}"))
    seed = int(cfg["seed"])
    out = {
        "scene": scene.name,
        "case": scene.case,
        "n_runs": int(ds.sizes["run"]),
        "n_ok": int(ok.sum()),
        "failed_seeds": json.loads(ds.attrs.get("failed_seeds", "[]")),
        "control_volume": vc,
        "load_level": selected if loaded else None,
        "load_levels": levels if loaded else [],
        "parameters": {"mean": mean, "sd": sd, "footing_half_width": a, "correlation": parameter_correlation(params)},
        "per_run": {
            k: sample_stats.sample_mean(ds[k].values[ok], cfg["level"])
            for k in ("H", "gamma", "porosity", "porosity_disks", "r2", "K0", "K0_band_mean", "K0_slope")
            if k in ds
        },
        "k0_structure": scene_k0_structure(ds, ok, cfg["level"]),
        "settlement": settlement_summary(ds, ok, cfg["level"]),
        "footing_state": footing_state(ds, ok, cfg["level"]) if loaded else None,
        "points": {},
    }
    out["H"], out["porosity"], out["K0"] = mean["H"], out["per_run"]["porosity"]["mean"], mean["K0"]
    out["r2"] = out["per_run"]["r2"]["mean"]
    out["profile"] = _profile(ds, ok, measurement, mean)
    p_actual = mean.get("p", 0.0)
    out["boundary_check"] = continuum.boundary_load_ratio(
        float(ds.attrs["box_width"]), mean["H"], p_actual, a, mean.get("x0", 0.0)
    )
    for i, (name, smp) in enumerate(sample_sets(ds, measurement).items()):
        E_by_level = {lvl: expected_tensors(smp, params, a, lvl) * vc for lvl in levels}
        entry = {"x": smp["x"], "h": smp["h"], "pooled": is_pooled(name), "packing_sample": is_packing_sample(name)}
        units = sample_set_units(ds, cfg, name, smp)
        entry.update(point_analysis(smp["T"], E_by_level, selected, cfg, seed + 1000 * i, units))
        out["points"][name] = entry
    return out


def expected_tensors(smp, params, a, load_level):
    """Per-sample continuum tensors (n, 2, 2) (Pa) of a sample set (sample_sets): each part's point
    evaluated with the parameters of the sample's packing, reflected for a mirror part; NaN for a
    sample whose packing is not among the ok runs."""
    out = []
    n_ok = len(params["H"])
    for px, ph, runs, reflect in smp["parts"]:
        E = continuum.packing_tensors(px, ph, params, a, load_level)
        runs = np.asarray(runs, int)
        got = np.full((len(runs), 2, 2), np.nan)
        have = (runs >= 0) & (runs < n_ok)
        got[have] = E[runs[have]]
        out.append(reflected(got) if reflect else got)
    return np.concatenate(out) if out else np.zeros((0, 2, 2))


def sample_sets(ds, measurement=None):
    """name → {"x", "h", "T" (n, 2, 2), "parts": [(point x, point h, ok-run index per sample,
    reflected)]} of the ok runs: every point, every pooled point + mirror pair (the mirror's tensors
    reflected) and the packing sample, if any (its grains' packing found by sample_seed)."""
    if measurement is None:
        measurement = json.loads(ds.attrs.get("measurement_config", "{}"))
    ok = ok_runs(ds)
    comp_names = [str(c) for c in ds["component"].values]
    points = [str(p) for p in ds["point"].values]
    T_all = tensors(ds["extensive_stress"].values, comp_names)
    runs_ok = np.arange(int(ok.sum()))
    sets = {}
    for k, name in enumerate(points):
        x, h = float(ds["point_x"].values[k]), float(ds["point_h"].values[k])
        sets[name] = {"x": x, "h": h, "T": T_all[ok, k], "parts": [(x, h, runs_ok, False)]}
    for name in points:
        if is_mirror(name) and unmirrored(name) in sets:
            orig, mir = sets[unmirrored(name)], sets[name]
            sets[pooled_name(unmirrored(name))] = {
                "x": orig["x"],
                "h": orig["h"],
                "T": np.concatenate([orig["T"], reflected(mir["T"])]),
                "parts": [(orig["x"], orig["h"], runs_ok, False), (mir["x"], mir["h"], runs_ok, True)],
            }
    sample_point = measurement.get("packing_sample", {}).get("point")
    if sample_point and ds.sizes.get("sample", 0) > 0 and sample_point in sets:
        x, h = sets[sample_point]["x"], sets[sample_point]["h"]
        ok_seeds = {int(s): i for i, s in enumerate(np.asarray(ds["run"].values)[ok])}
        seeds = np.asarray(ds["sample_seed"].values if "sample_seed" in ds else np.full(ds.sizes["sample"], -1), int)
        runs = np.array([ok_seeds.get(int(s), -1) for s in seeds], int)
        sets[packing_sample_name(sample_point)] = {
            "x": x,
            "h": h,
            "T": tensors(ds["sample_stress"].values, comp_names),
            "parts": [(x, h, runs, False)],
        }
    return sets


def collect_samples(ds, measurement=None):
    """name → (x, h, sample tensors (n, 2, 2)) of the ok runs (sample_sets without the packings)."""
    return {name: (s["x"], s["h"], s["T"]) for name, s in sample_sets(ds, measurement).items()}


def _profile(ds, ok, measurement, mean):
    prof = measurement.get("profile", {})
    h = ds["profile_h"].values
    half = 0.5 * prof.get("bin_height", np.median(np.diff(h)) if len(h) > 1 else 0.0)
    use = (h - half >= prof.get("floor_clearance", 0.0)) & (h + half <= mean["H"] - prof.get("surface_clearance", 0.0))
    szz, sxx = ds["profile_sigma_zz"].values[ok], ds["profile_sigma_xx"].values[ok]
    use &= np.isfinite(np.nanmean(szz, axis=0)) if len(szz) else False
    try:
        fit = gravity_fit.ensemble_profile(h, szz, sxx, float(ds.attrs["density"]), float(ds.attrs["gravity"]), use)
    except ValueError as err:
        return {"error": str(err)}
    if "loaded_profile_sigma_zz" in ds and np.isfinite(ds["loaded_profile_sigma_zz"].values[ok]).any():
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN bands above the surface
            fit["loaded"] = {
                c: np.nanmean(ds[f"loaded_profile_sigma_{c}"].values[ok], axis=0).tolist() for c in ("zz", "xx")
            }
    return fit
