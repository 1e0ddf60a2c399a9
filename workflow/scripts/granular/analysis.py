"""Analysis of one scene's ensemble.nc and of the whole study (the cores of the analysis scripts).

Conventions and choices (the report's captions point here):

* Only runs with status "ok" and finite stresses are samples.
* Continuum parameters come from the same packings: H, γ, K₀ are the means over the runs of the
  per-run gravity regressions; their uncertainty (the sd fed to continuum.expected_extensive) is that
  of one packing: sqrt(between-run variance + mean squared regression standard error), i.e. the
  interval says where the continuum value of one packing of the ensemble lies. K₀ has no regression
  error, only its between-run spread. Case 2 adds the footing's actual load p = F/(2a), centre x₀ and
  base height (the load is applied there), each with its between-run spread.
* Components: xx, zz, xz of Σ in x–z axes (Σ_xz = stress[..., 0, 1], branch index first, as stored),
  and 11, 33, 13 in the principal frame of the central continuum solution at the point, after
  symmetrising each sample tensor (continuum module docstring).
* A sample mean is "inside" when its 95 % interval (mean ± z·se) overlaps the expected interval.
* Mirror points are analysed on their own (their expected value is evaluated at x → −x, where the
  continuum σ_xz has the opposite sign) and, pooled with their original after reflection
  (continuum.mirror), as "<point>+<point>_m".
* b–P: b = E|Σ₁₃| (Laplace diversity about 0 in the principal frame), P = ½(mean Σ₁₁ + mean Σ₃₃).
"""
import json
import warnings

import numpy as np

from . import continuum, statistics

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
    return np.stack([np.stack([s[..., idx["xx"]], s[..., idx["xz"]]], -1),
                     np.stack([s[..., idx["zx"]], s[..., idx["zz"]]], -1)], -2)


def ok_runs(ds):
    return np.asarray(ds["status"].values == "ok")


def _spread(values, se=None):
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return float("nan"), float("nan")
    var = np.var(v, ddof=1) if len(v) > 1 else 0.0
    if se is not None:
        se = np.asarray(se, float)
        se = se[np.isfinite(se)]
        var += np.mean(se ** 2) if len(se) else 0.0
    return float(np.mean(v)), float(np.sqrt(var))


def continuum_parameters(ds):
    """(mean, sd, footing half-width a) of the continuum parameters, from the ok runs."""
    ok = ok_runs(ds)
    mean, sd = {}, {}
    for k, se in (("H", "H_se"), ("gamma", "gamma_se"), ("K0", None)):
        mean[k], sd[k] = _spread(ds[k].values[ok], ds[se].values[ok] if se else None)
    a = 0.0
    if "footing_width" in ds.attrs:
        a = 0.5 * float(ds.attrs["footing_width"])
        mean["p"], sd["p"] = _spread(np.abs(ds["footing_force"].values[ok]) / (2 * a))
        mean["x0"], sd["x0"] = _spread(ds["footing_x"].values[ok])
        mean["h_load"], sd["h_load"] = _spread(ds["footing_bottom_h"].values[ok])
    return mean, sd, a


# ---------------------------------------------------------------------------------------------- #
# one point
# ---------------------------------------------------------------------------------------------- #
def point_analysis(T, expected, cfg, seed=0):
    """All statistics of the sample tensors T (n, 2, 2) at one point, against `expected` (from
    continuum.expected_extensive). Returns {"components": {c: {...}}, "rotation": {...}, "b_P": {...}}."""
    level, n_mc = cfg["level"], cfg["ks_mc"]
    T = T[np.all(np.isfinite(T), axis=(-2, -1))]
    comps = continuum.components(T, expected["theta"]["expected"])
    z = statistics._z(level)
    out = {}
    for j, c in enumerate(ALL_COMPONENTS):
        x = comps[c]
        m = statistics.sample_mean(x, level)
        e = expected[c]
        lo, hi = e["interval"]
        entry = {"expected": e["expected"], "interval": e["interval"], "sample_mean": m["mean"],
                 "standard_error": m["se"], "sd": m["sd"], "n": m["n"],
                 "inside": bool(m["mean"] + z * m["se"] >= lo and m["mean"] - z * m["se"] <= hi)}
        if m["n"] >= 5:
            if c in NORMAL:
                entry["fit"] = statistics.exponential_analysis(x, e["expected"], level, n_mc, seed + j)
                entry["gamma"] = statistics.gamma_fit(x, level)
                entry["families"] = statistics.compare_families(x, "normal")
            else:
                entry["fit"] = statistics.laplace_analysis(x, e["expected"], level, n_mc, seed + j)
                entry["families"] = statistics.compare_families(x, "shear")
        out[c] = entry
    res = {"components": out}
    if len(T) >= 5:
        res["rotation"] = statistics.mean_tensor_rotation(T, expected["theta"]["expected"],
                                                          cfg["rotation_bootstrap"], seed, level)
        b = out["13"]["fit"]["predicted"]
        P = 0.5 * (comps["11"] + comps["33"])
        res["b_P"] = {"b": b["scale"], "b_ci": b["scale_ci"], "P": float(np.mean(P)),
                      "P_se": float(np.std(P, ddof=1) / np.sqrt(len(P))),
                      "b_xz": float(np.mean(np.abs(comps["xz"] - expected["xz"]["expected"])))}
    return res


# ---------------------------------------------------------------------------------------------- #
# one scene
# ---------------------------------------------------------------------------------------------- #
def scene_analysis(ds, cfg):
    """Everything for one scene (an xarray Dataset laid out as workflow/DATASET.md)."""
    ok = ok_runs(ds)
    vc = float(ds.attrs["control_volume"])
    mean, sd, a = continuum_parameters(ds)
    measurement = json.loads(ds.attrs.get("measurement_config", "{}"))
    seed = int(cfg["seed"])
    out = {"scene": str(ds.attrs.get("scene", "")), "case": int(ds.attrs.get("case", 0)),
           "n_runs": int(ds.sizes["run"]), "n_ok": int(ok.sum()),
           "failed_seeds": json.loads(ds.attrs.get("failed_seeds", "[]")),
           "control_volume": vc, "parameters": {"mean": mean, "sd": sd, "footing_half_width": a},
           "per_run": {k: _summary(ds[k].values[ok]) for k in ("H", "gamma", "porosity", "porosity_disks", "r2", "K0")
                       if k in ds},
           "points": {}}
    out["H"], out["porosity"], out["K0"] = mean["H"], out["per_run"]["porosity"]["mean"], mean["K0"]
    out["r2"] = out["per_run"]["r2"]["mean"]
    out["profile"] = _profile(ds, ok, measurement, mean)
    p_actual = mean.get("p", 0.0)
    out["boundary_check"] = continuum.boundary_load_ratio(float(ds.attrs["box_width"]), mean["H"], p_actual, a,
                                                          mean.get("x0", 0.0))
    samples = collect_samples(ds, measurement)
    for i, (name, (x, h, T)) in enumerate(samples.items()):
        exp = continuum.expected_extensive(x, h, vc, mean, sd, a, cfg["expected_mc"], seed + 1000 * i, cfg["level"])
        entry = {"x": x, "h": h, "pooled": "+" in name, "packing_sample": name.endswith("_packing"),
                 "continuum": {k: exp[k] for k in ("theta", "sigma1", "sigma3", "s")}}
        entry.update(point_analysis(T, exp, cfg, seed + 1000 * i))
        out["points"][name] = entry
    return out


def collect_samples(ds, measurement=None):
    """name → (x, h, sample tensors (n, 2, 2)) of the ok runs: every point, every pooled
    point + mirror pair (the mirror's tensors reflected) and the packing sample, if any."""
    if measurement is None:
        measurement = json.loads(ds.attrs.get("measurement_config", "{}"))
    ok = ok_runs(ds)
    comp_names = [str(c) for c in ds["component"].values]
    points = [str(p) for p in ds["point"].values]
    T_all = tensors(ds["extensive_stress"].values, comp_names)
    samples = {}
    for k, name in enumerate(points):
        x, h = float(ds["point_x"].values[k]), float(ds["point_h"].values[k])
        samples[name] = (x, h, T_all[ok, k])
    for name in points:
        if name.endswith("_m") and name[:-2] in samples:
            x, h, T = samples[name[:-2]]
            samples[f"{name[:-2]}+{name}"] = (x, h, np.concatenate([T, continuum.mirror(samples[name][2])]))
    sample_point = measurement.get("packing_sample", {}).get("point")
    if sample_point and ds.sizes.get("sample", 0) > 0 and sample_point in samples:
        x, h, _ = samples[sample_point]
        samples[f"{sample_point}_packing"] = (x, h, tensors(ds["sample_stress"].values, comp_names))
    return samples


def _summary(v):
    v = np.asarray(v, float)
    v = v[np.isfinite(v)]
    return {"mean": float(np.mean(v)) if len(v) else float("nan"),
            "sd": float(np.std(v, ddof=1)) if len(v) > 1 else float("nan"), "n": int(len(v))}


def _profile(ds, ok, measurement, mean):
    prof = measurement.get("profile", {})
    h = ds["profile_h"].values
    half = 0.5 * prof.get("bin_height", np.median(np.diff(h)) if len(h) > 1 else 0.0)
    use = ((h - half >= prof.get("floor_clearance", 0.0)) & (h + half <= mean["H"] - prof.get("surface_clearance", 0.0)))
    szz, sxx = ds["profile_sigma_zz"].values[ok], ds["profile_sigma_xx"].values[ok]
    use &= np.isfinite(np.nanmean(szz, axis=0)) if len(szz) else False
    try:
        fit = statistics.ensemble_profile(h, szz, sxx, float(ds.attrs["density"]), float(ds.attrs["gravity"]), use)
    except ValueError as err:
        return {"error": str(err)}
    if "loaded_profile_sigma_zz" in ds and np.isfinite(ds["loaded_profile_sigma_zz"].values[ok]).any():
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)      # all-NaN bands above the surface
            fit["loaded"] = {c: np.nanmean(ds[f"loaded_profile_sigma_{c}"].values[ok], axis=0).tolist()
                             for c in ("zz", "xx")}
    return fit


# ---------------------------------------------------------------------------------------------- #
# convergence with the ensemble size
# ---------------------------------------------------------------------------------------------- #
def convergence_rows(ds, scene_result):
    """Rows (point, component, M, cumulative CPU time, running mean, se, |mean − expected|) as the
    ensemble grows in run order. CPU time of failed runs counts (they were paid for); their
    stresses do not. Pooled and packing-sample entries are left out."""
    ok = ok_runs(ds)
    cpu = np.nan_to_num(ds["cpu_time"].values.astype(float))
    cum = np.cumsum(cpu)
    comp_names = [str(c) for c in ds["component"].values]
    T_all = tensors(ds["extensive_stress"].values, comp_names)
    rows = []
    for k, name in enumerate(str(p) for p in ds["point"].values):
        res = scene_result["points"][name]
        good = ok & np.all(np.isfinite(T_all[:, k]), axis=(-2, -1))
        comps = continuum.components(T_all[good, k], res["continuum"]["theta"]["expected"])
        for c, x in comps.items():
            m = np.arange(1, len(x) + 1)
            mean = np.cumsum(x) / m
            var = np.maximum(np.cumsum(x * x) / m - mean ** 2, 0.0) * m / np.maximum(m - 1, 1)
            se = np.where(m > 1, np.sqrt(var / m), np.nan)
            err = np.abs(mean - res["components"][c]["expected"])
            for j in range(len(x)):
                rows.append({"point": name, "component": c, "M": int(m[j]), "cpu_time": float(cum[good][j]),
                             "mean": float(mean[j]), "standard_error": float(se[j]), "abs_error": float(err[j])})
    return rows


# ---------------------------------------------------------------------------------------------- #
# the study
# ---------------------------------------------------------------------------------------------- #
def bp_points(scene_results):
    """(scene, point, P, P_se, b, b_ci) for every analysed point that is neither pooled nor a
    duplicate (mirrors count: they are separate cells of the packings)."""
    rows = []
    for scene, res in scene_results.items():
        for name, p in res["points"].items():
            if p.get("pooled") or "b_P" not in p:
                continue
            bp = p["b_P"]
            rows.append({"scene": scene, "case": res["case"], "point": name, "P": bp["P"], "P_se": bp["P_se"],
                         "b": bp["b"], "b_lo": bp["b_ci"][0], "b_hi": bp["b_ci"][1], "b_xz": bp["b_xz"]})
    return rows


def study_summary(scene_results, application_rows, level=0.95):
    """results/summary.json: scene → per-scene values and point → component; the b–P regression;
    the application's table."""
    bp = bp_points(scene_results)
    regression = statistics.linear_regression([r["P"] for r in bp], [r["b"] for r in bp], level)
    return {"scenes": scene_results, "b_P": {"points": bp, "regression": regression},
            "application": application_rows}


def component_rows(scene_results):
    """Flat table: one row per (scene, point, component)."""
    rows = []
    for scene, res in scene_results.items():
        for name, p in res["points"].items():
            for c, e in p["components"].items():
                row = {"scene": scene, "case": res["case"], "point": name, "component": c,
                       "expected": e["expected"], "interval_lo": e["interval"][0], "interval_hi": e["interval"][1],
                       "sample_mean": e["sample_mean"], "standard_error": e["standard_error"], "n": e["n"],
                       "inside": e["inside"]}
                fit = e.get("fit")
                if fit:
                    for which in ("predicted", "fitted"):
                        row[f"{which}_loc"] = fit[which].get("loc", 0.0)
                        row[f"{which}_scale"] = fit[which]["scale"]
                        row[f"ks_{which}_statistic"] = fit[which]["ks_statistic"]
                        row[f"ks_{which}_pvalue"] = fit[which]["ks_pvalue"]
                    row["gamma_shape"] = e.get("gamma", {}).get("shape", float("nan"))
                    fam = e["families"]
                    row["best_family"] = fam["best"]
                    for f, v in fam["families"].items():
                        row[f"aic_{f}"] = v["aic"]
                rows.append(row)
    return rows


def scene_rows(scene_results):
    rows = []
    for scene, res in scene_results.items():
        prof = res.get("profile", {})
        rows.append({"scene": scene, "case": res["case"], "n_runs": res["n_runs"], "n_ok": res["n_ok"],
                     "H": res["H"], "H_sd": res["parameters"]["sd"]["H"], "porosity": res["porosity"],
                     "K0": res["K0"], "r2": res["r2"], "ensemble_H": prof.get("H"), "ensemble_gamma": prof.get("gamma"),
                     "ensemble_porosity": prof.get("porosity"), "ensemble_r2": prof.get("r2"),
                     "ensemble_K0": prof.get("K0"), "boundary_max_over_p": res["boundary_check"]["max"],
                     "boundary_ok": res["boundary_check"]["ok"]})
    return rows


def rotation_rows(scene_results):
    rows = []
    for scene, res in scene_results.items():
        for name, p in res["points"].items():
            if "rotation" in p:
                r = p["rotation"]
                rows.append({"scene": scene, "point": name, "predicted_deg": r["predicted_deg"],
                             "measured_deg": r["measured_deg"], "measured_lo_deg": r["measured_ci_deg"][0],
                             "measured_hi_deg": r["measured_ci_deg"][1], "predicted_in_ci": r["predicted_in_ci"],
                             "s_expected": p["continuum"]["s"]["expected"]})
    return rows
