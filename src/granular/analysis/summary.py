"""The study's tables from the scenes' analyses: convergence rows, b–P points, the study summary, and the
component, scene and rotation rows of the report."""

import numpy as np

from granular.analysis.footing import footing_state_columns
from granular.analysis.k0_structure import structure_columns
from granular.analysis.scene import ok_runs, tensors
from granular.io.outputs import with_interval
from granular.physics import continuum
from granular.stats import sample_stats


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
        comps = continuum.components(T_all[good, k], res.get("frame_theta", res["continuum"]["theta"]["expected"]))
        for c, x in comps.items():
            m = np.arange(1, len(x) + 1)
            mean = np.cumsum(x) / m
            var = np.maximum(np.cumsum(x * x) / m - mean**2, 0.0) * m / np.maximum(m - 1, 1)
            se = np.where(m > 1, np.sqrt(var / m), np.nan)
            err = np.abs(mean - res["components"][c]["expected"])
            for j in range(len(x)):
                rows.append(
                    {
                        "point": name,
                        "component": c,
                        "M": int(m[j]),
                        "cpu_time": float(cum[good][j]),
                        "mean": float(mean[j]),
                        "standard_error": float(se[j]),
                        "abs_error": float(err[j]),
                    }
                )
    return rows


# ---------------------------------------------------------------------------------------------- #
# the study
# ---------------------------------------------------------------------------------------------- #
def bp_points(scene_results):
    """(scene, point, P with its SE and Student-t interval over the n packings, b with its SE and exact
    interval) for every analysed point that is neither pooled nor a
    duplicate (mirrors count: they are separate cells of the packings)."""
    rows = []
    for scene, res in scene_results.items():
        for name, p in res["points"].items():
            if p.get("pooled") or "b_P" not in p:
                continue
            bp = p["b_P"]
            rows.append(
                {
                    "scene": scene,
                    "case": res["case"],
                    "point": name,
                    "P": bp["P"],
                    "P_se": bp["P_se"],
                    "P_lo": bp["P_ci"][0],
                    "P_hi": bp["P_ci"][1],
                    "n": bp["n"],
                    **with_interval("b", bp["b"], bp["b_ci"]),
                    # b's SE: b/√n, the SD of Σ|Σ₁₃|/n ~ Gamma(n, b)/n (its exact interval's law); the errors
                    # of b and P taken as uncorrelated (the point's b_P may give b_se, b_P_cov instead)
                    "b_se": bp.get("b_se", bp["b"] / np.sqrt(bp["n"])),
                    "b_P_cov": bp.get("b_P_cov", 0.0),
                    "b_xz": bp["b_xz"],
                }
            )
    return rows


def study_summary(scene_results, application_rows, level=0.95):
    """results/<study>/summary.json: scene → per-scene values and point → component; the b–P line (York's
    errors-in-variables fit with each point's SEs of P and b and their covariance: least squares ignore
    the error of P and are biased low, sample_stats.york_regression); the application's table."""
    bp = bp_points(scene_results)
    regression = sample_stats.york_regression(
        [r["P"] for r in bp],
        [r["b"] for r in bp],
        [r["P_se"] for r in bp],
        [r["b_se"] for r in bp],
        [r["b_P_cov"] for r in bp],
        level,
    )
    return {"scenes": scene_results, "b_P": {"points": bp, "regression": regression}, "application": application_rows}


def component_rows(scene_results):
    """Flat table: one row per (scene, point, component). The expected ensemble mean and the
    one-packing interval are those of the load level the tests use (`load_level`); Case 2 rows also
    carry both levels side by side (expected_surface, expected_base, with their SE, interval and
    mean-test p-value)."""
    rows = []
    for scene, res in scene_results.items():
        for name, p in res["points"].items():
            for c, e in p["components"].items():
                t = e["mean_test"]
                row = {
                    "scene": scene,
                    "case": res["case"],
                    "point": name,
                    "component": c,
                    "load_level": res.get("load_level") or "",
                    "expected": e["expected"],
                    "expected_se": e["expected_se"],
                    "interval_lo": e["interval"][0],
                    "interval_hi": e["interval"][1],
                    "sample_mean": e["sample_mean"],
                    "standard_error": e["standard_error"],
                    "n": e["n"],
                    "mean_difference": t["mean_difference"],
                    "se_difference": t["se_difference"],
                    "mean_ratio": t.get("ratio", float("nan")),
                    "mean_ratio_lo": t.get("ratio_ci", [float("nan")] * 2)[0],
                    "mean_ratio_hi": t.get("ratio_ci", [float("nan")] * 2)[1],
                    "test_method": t.get("method", ""),
                    "t": t["t"],
                    "t_pvalue": t["pvalue"],
                    "t_size": t["size"],
                    "t_pass": t["pass"],
                }
                for lvl in ("surface", "base"):
                    v = e.get("levels", {}).get(lvl)
                    row[f"expected_{lvl}"] = v["expected"] if v else float("nan")
                    row[f"expected_se_{lvl}"] = v["expected_se"] if v else float("nan")
                    row[f"interval_lo_{lvl}"] = v["interval"][0] if v else float("nan")
                    row[f"interval_hi_{lvl}"] = v["interval"][1] if v else float("nan")
                    row[f"t_pvalue_{lvl}"] = v["mean_test"]["pvalue"] if v else float("nan")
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
    """One row per scene. H, γ, n, K₀ are the means of the per-packing fits with their SE over the
    packings (sd/√M) and their SD over the packings (the study's "±"); ensemble_* is the fit of the
    ensemble-mean profile (the profile figure), its SE a jackknife over the packings."""
    rows = []
    for scene, res in scene_results.items():
        prof = res.get("profile", {})
        settle = (res.get("settlement") or {}).get("settlement") or {}
        bearing = (res.get("settlement") or {}).get("bearing")
        rows.append(
            {
                "scene": scene,
                "case": res["case"],
                "n_runs": res["n_runs"],
                "n_ok": res["n_ok"],
                **{
                    f"{k}{tail}": res["per_run"].get(k, {}).get(field, float("nan"))
                    for k in ("H", "gamma", "porosity", "K0")
                    for tail, field in (("", "mean"), ("_se", "se"), ("_sd", "sd"))
                },
                "r2": res["r2"],
                "corr_H_gamma": res["parameters"].get("correlation", {}).get("H-gamma", float("nan")),
                **{
                    f"ensemble_{k}": prof.get(k)
                    for k in ("H", "H_se", "gamma", "gamma_se", "porosity", "porosity_se", "K0", "K0_se")
                },
                "ensemble_r2": prof.get("r2"),
                "boundary_max_over_p": res["boundary_check"]["max"],
                "boundary_ok": res["boundary_check"]["ok"],
                "load_level": res.get("load_level") or "",
                "settlement_mean": settle.get("mean", float("nan")),
                "settlement_sd": settle.get("sd", float("nan")),
                "settlement_lo": (settle.get("interval") or [float("nan")] * 2)[0],
                "settlement_hi": (settle.get("interval") or [float("nan")] * 2)[1],
                "load_over_bearing_capacity": (bearing or {}).get("load_over_q_ult_surface", float("nan")),
                **footing_state_columns(res.get("footing_state")),
                **{
                    f"{k}_per_run": res["per_run"].get(k, {}).get("mean", float("nan"))
                    for k in ("K0_band_mean", "K0_slope")
                },
                **structure_columns(res.get("k0_structure")),
            }
        )
    return rows


def rotation_rows(scene_results):
    rows = []
    for scene, res in scene_results.items():
        for name, p in res["points"].items():
            if "rotation" in p:
                r = p["rotation"]
                rows.append(
                    {
                        "scene": scene,
                        "point": name,
                        "predicted_deg": r["predicted_deg"],
                        **with_interval("measured", r["measured_deg"], r["measured_ci_deg"], "_deg"),
                        "measured_bounded": r.get("bounded", True),
                        "predicted_in_ci": r["predicted_in_ci"],
                        "s_expected": p["continuum"]["s"]["expected"],
                    }
                )
    return rows
