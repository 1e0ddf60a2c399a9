"""Error against cost of the numerical knobs (rule knob_study, config/knobs.yaml).

Each scene moves one knob away from the scene `knob_default`. For every knob, the settings are that
knob's scenes plus the default; the reference is the tightest setting (the smallest value: safety
factor, unbalanced-force and kinetic-energy thresholds, damping). For porosity, K0 and Σ_zz at O:
|Δ| = |ensemble mean − reference mean| in units of the standard error of that difference,
sqrt(SE² + SE_ref²) with SE = std/√M of each ensemble, against the mean CPU time per run (failed
runs included, from their Snakemake benchmark: they were paid for).
"""

import numpy as np

KNOBS = {  # knob → (block, key) of the simulation config
    "safety_factor": ("time_step", "safety_factor"),
    "unbalanced_force": ("equilibrium", "unbalanced_force"),
    "kinetic_energy": ("equilibrium", "kinetic_energy"),
    "damping": ("deposition", "damping"),
}
QUANTITIES = {"porosity": "porosity n", "K0": "K₀ (at-rest stress ratio)", "sigma_zz_O": "Σ_zz at O (vertical, J/m)"}


def knob_values(sim):
    """knob → value of one scene's simulation config."""
    return {knob: sim[block][key] for knob, (block, key) in KNOBS.items()}


def scene_stats(ds, failed_cpu):
    """Mean and SE of each quantity over the ok runs of one ensemble, the runs' mean CPU time and
    steps. `failed_cpu`: seed → CPU time of a failed run (its benchmark), which has no cpu_time."""
    ok = ds["status"].values == "ok"
    seeds = [int(seed) for seed in ds["run"].values]
    cpu = np.where(ok, ds["cpu_time"].values, [failed_cpu.get(seed, np.nan) for seed in seeds])
    values = {
        "porosity": ds["porosity"].values[ok],
        "K0": ds["K0"].values[ok],
        "sigma_zz_O": ds["extensive_stress"].sel(point="O", component="zz").values[ok],
    }
    out = {
        "n_ok": int(ok.sum()),
        "n_failed": int((~ok).sum()),
        "cpu_mean": float(np.mean(cpu)),
        "steps_mean": float(np.nanmean(ds["iterations"].values[ok])) if ok.any() else np.nan,
    }
    for name, v in values.items():
        out[f"{name}_mean"] = float(np.mean(v)) if len(v) else np.nan
        out[f"{name}_se"] = float(np.std(v, ddof=1) / np.sqrt(len(v))) if len(v) > 1 else np.nan
    return out


def knob_rows(settings, stats, default_scene):
    """One row per (knob, setting) of every knob that has a variant: the setting's stats and |Δ|/SE
    against the tightest setting. `settings`: scene → knob_values; `stats`: scene → scene_stats."""
    default = settings[default_scene]
    rows = []
    for knob in KNOBS:
        group = [s for s, v in settings.items() if all(v[k] == default[k] for k in KNOBS if k != knob)]
        if len(group) < 2:
            continue
        group.sort(key=lambda s: settings[s][knob])
        reference = group[0]
        ref = stats[reference]
        for scene in group:
            row = {
                "knob": knob,
                "value": settings[scene][knob],
                "scene": scene,
                "reference": reference,
                "is_default": scene == default_scene,
                **stats[scene],
            }
            for q in QUANTITIES:
                delta = stats[scene][f"{q}_mean"] - ref[f"{q}_mean"]
                row[f"{q}_delta"] = delta
                se = np.hypot(stats[scene][f"{q}_se"], ref[f"{q}_se"])
                row[f"{q}_delta_over_se"] = abs(delta) / se if scene != reference else 0.0
            rows.append(row)
    return rows
