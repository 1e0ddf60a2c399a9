"""The study's independence tables (rule independence): correlation lengths and N_eff per scene and
band, hypothesis (iii) at every control point, the measured frame against 𝒩, and the packing
sample against the ensemble with a standard error that counts its correlation.
Estimators: correlation.py."""

import numpy as np

from granular import analysis
from granular.io.outputs import with_interval
from granular.scene import packing_sample_name
from granular.stats import normal_shear
from granular.stats.correlation import sample_units as sample_units_of

NAN = float("nan")
FRAME_N = 100  # the 𝒩 the study's application asks about (its Erlang p95 ≈ 1.2 p̄): columns at it


def _at(values, n_values, n):
    n_values = list(n_values)
    return values[n_values.index(n)] if n in n_values else NAN


def correlation_rows(corr_by_scene):
    """One row per (scene, band, component): sizes, the correlation length ℓ and amplitude c of the
    exponential fit (no interval: correlation.py), the zero crossing, the integral scale, the
    white-noise test, the design effect of the band mean, and the variance inflation f and N_eff
    under a frame of 𝒩 = 100 grains (L_f = 100 D), with their intervals."""
    rows = []
    for scene, res in corr_by_scene.items():
        for band in res["bands"]:
            corr = band["correlation"]
            for c, e in corr["components"].items():
                n_vals = corr["n_values"]
                rows.append(
                    {
                        "scene": scene,
                        "case": res["case"],
                        "h": band["h"],
                        "half_height": band["half_height"],
                        "points": " ".join(band["points"]),
                        "packing_sample": band["packing_sample"],
                        "component": c,
                        "n_packings": corr["n_packings"],
                        "n_grains": corr["n_grains"],
                        "grains_per_D": corr["grains_per_D"],
                        "resampling": corr["resampling"],
                        "n_units": corr["n_units"],
                        "rho_first_bin": e["rho_r"][0] if e["rho_r"] else NAN,
                        **with_interval("rho_lag1", e["rho_lag"][0], [ci[0] for ci in e["rho_lag_ci"]]),
                        "length_D": e["length_D"],  # the fit's: described, no interval (correlation.py)
                        "amplitude": e["amplitude"],
                        **with_interval("zero_crossing", e["zero_crossing_D"], e["zero_crossing_ci_D"], "_D"),
                        **with_interval("integral_scale", e["integral_scale_D"], e["integral_scale_ci_D"], "_D"),
                        "white_noise_pvalue": e["white_noise_pvalue"],
                        "correlated": e["correlated"],
                        "design_effect_band_mean": e["design_effect"],
                        **with_interval(
                            f"inflation_{FRAME_N}",
                            _at(e["inflation"], n_vals, FRAME_N),
                            [_at(bound, n_vals, FRAME_N) for bound in e["inflation_ci"]],
                        ),
                        **with_interval(
                            f"n_eff_{FRAME_N}",
                            _at(e["n_eff"], n_vals, FRAME_N),
                            [_at(bound, n_vals, FRAME_N) for bound in e["n_eff_ci"]],
                        ),
                    }
                )
    return rows


def frame_rows(corr_by_scene):
    """The measured frame (measured_frame.frame_table) of every scene and band, one row per 𝒩."""
    rows = []
    for scene, res in corr_by_scene.items():
        for band in res["bands"]:
            for r in band["frame"]:
                row = {
                    "scene": scene,
                    "case": res["case"],
                    "h": band["h"],
                    "packing_sample": band["packing_sample"],
                    "n_packings": band["correlation"]["n_packings"],
                    "n_grains": band["correlation"]["n_grains"],
                }
                for k, v in r.items():
                    if isinstance(v, list):
                        row[f"{k[:-3]}_lo" if k.endswith("_ci") else f"{k}_lo"] = v[0]
                        row[f"{k[:-3]}_hi" if k.endswith("_ci") else f"{k}_hi"] = v[1]
                    else:
                        row[k] = v
                rows.append(row)
    return rows


def sample_units(ds, cfg):
    """Resampling unit of every packing-sample grain of ds (in its sample order) and their number
    (correlation.sample_units on sample_x and sample_seed; cfg: analysis.correlation)."""
    x = np.asarray(ds["sample_x"].values, float)
    seeds = ds["sample_seed"].values if "sample_seed" in ds else np.zeros(len(x), int)
    return sample_units_of(x, seeds, cfg["block_grains"], cfg["min_units"])


def normal_shear_rows(scene, ds, scene_result, level, n_resamples, seed, correlation_cfg=None):
    """Hypothesis (iii) at every analysed point of one scene (analysis.sample_sets: points, pooled
    mirrors, the packing sample), in the analysis' fixed frame of that point. With correlation_cfg
    (analysis.correlation), the packing sample's intervals and p-values resample its grains by units
    (sample_units, normal_shear.unit_correlations): by grains, its Fisher interval covered 87 % at a
    stated 95 % on a band of 280 correlated grains, by blocks 95 % (tests/test_calibration.py)."""
    rows = []
    for i, (name, smp) in enumerate(analysis.sample_sets(ds).items()):
        point = scene_result["points"].get(name)
        if point is None:
            continue
        expected = {c: e["expected"] for c, e in point["components"].items()}
        units = None
        if point.get("packing_sample") and correlation_cfg is not None and "sample_x" in ds:
            units = sample_units(ds, correlation_cfg)
        res = normal_shear.normal_shear(smp["T"], point["frame_theta"], expected, level, n_resamples, seed + i, units)
        for pair, e in res.items():
            rows.append(
                {
                    "scene": scene,
                    "case": scene_result["case"],
                    "point": name,
                    "packing_sample": point.get("packing_sample", False),
                    "pooled": point.get("pooled", False),
                    "pair": pair,
                    "n": e["n"],
                    "resampled": (f"{units[1]} units" if units is not None else "samples"),
                    **with_interval("pearson", e["pearson"], e["pearson_ci"]),
                    "pearson_pvalue": e["pearson_pvalue"],
                    **with_interval("spearman", e["spearman"], e["spearman_ci"]),
                    "spearman_pvalue": e["spearman_pvalue"],
                    **with_interval("pearson_abs_shear", e["pearson_abs"], e["pearson_abs_ci"]),
                    "pearson_abs_shear_pvalue": e["pearson_abs_pvalue"],
                    "independent": e["independent"],
                }
            )
    return rows


def _point_at(measurement, where):
    """Name of the scene's control point at (x, h) = where, or None."""
    return next((p for p, xy in measurement["points"].items() if [float(v) for v in xy] == where), None)


def packing_sample_rows(scene_results, corr_by_scene, measurements):
    """The packing sample against the ensemble mean and the expected value (x–z components), with the
    sample's standard error counted with its correlation: SE·√deff, deff the design effect of its
    band's mean (block-bootstrap variance of the band mean over s²/n, correlation.band_correlation;
    N_eff = n/deff). The ensemble is
    the first other scene of the same case, without a packing sample, with a control point at the
    sample point's (x, h)."""
    rows = []
    for scene, meas in measurements.items():
        sample, res = meas.get("packing_sample"), scene_results.get(scene)
        if not sample or res is None or packing_sample_name(sample["point"]) not in res["points"]:
            continue
        where = [float(v) for v in meas["points"][sample["point"]]]
        point = res["points"][packing_sample_name(sample["point"])]
        band = next((b for b in corr_by_scene.get(scene, {}).get("bands", []) if b["packing_sample"]), None)
        ensemble = next(
            (
                (other, r["points"][_point_at(measurements[other], where)])
                for other, r in scene_results.items()
                if other != scene
                and r["case"] == res["case"]
                and not measurements[other].get("packing_sample")
                and _point_at(measurements[other], where) in r["points"]
            ),
            (None, None),
        )
        for c in ("zz", "xx", "xz"):
            e = point["components"][c]
            deff = band["correlation"]["components"][c]["design_effect"] if band is not None else NAN
            se_i = e["sd"] / np.sqrt(e["n"])  # the grains as independent draws (its standard_error is by blocks)
            se_c = se_i * np.sqrt(deff)
            row = {
                "scene": scene,
                "point": sample["point"],
                "component": c,
                "n_grains": e["n"],
                "sample_mean": e["sample_mean"],
                "se_independent": se_i,
                "design_effect": deff,
                "n_eff": e["n"] / deff if deff > 0 else NAN,
                "se_correlated": se_c,
                "expected": e["expected"],
                "expected_se": e["expected_se"],
                "z_expected": (e["sample_mean"] - e["expected"]) / np.hypot(se_c, e["expected_se"]),
                "ensemble_scene": ensemble[0] or "",
                "ensemble_M": NAN,
                "ensemble_mean": NAN,
                "ensemble_se": NAN,
                "ensemble_expected": NAN,
                "z_ensemble": NAN,
            }
            if ensemble[1] is not None:
                o = ensemble[1]["components"][c]
                row.update(
                    ensemble_M=o["n"],
                    ensemble_mean=o["sample_mean"],
                    ensemble_se=o["standard_error"],
                    ensemble_expected=o["expected"],
                    z_ensemble=(e["sample_mean"] - o["sample_mean"]) / np.hypot(se_c, o["standard_error"]),
                )
            rows.append(row)
    return rows


def none_to_nan(o):
    """JSON null (a NaN written by smk.write_json) back to NaN, everywhere in o."""
    if isinstance(o, dict):
        return {k: none_to_nan(v) for k, v in o.items()}
    if isinstance(o, list):
        return [none_to_nan(v) for v in o]
    return NAN if o is None else o
