"""Rule knob_study: error against cost of the numerical knobs (issue 6).

Each scene moves one knob away from the scene `knob_default`. For every knob, the settings are that
knob's scenes plus the default; the reference is the tightest setting (the smallest value: safety
factor, unbalanced-force and kinetic-energy thresholds, damping). For porosity, K0 and Σ_zz at O:
|Δ| = |ensemble mean − reference mean| in units of the standard error of that difference,
sqrt(SE² + SE_ref²) with SE = std/√M of each ensemble, against the mean CPU time per run (failed runs included, from their Snakemake benchmark:
they were paid for).
"""
import csv
import sys
from pathlib import Path

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular import figures  # noqa: E402
from granular.benchmark import simulate_benchmark  # noqa: E402
from granular.smk import start  # noqa: E402

KNOBS = {  # knob → (block, key) of the simulation config
    "safety_factor": ("time_step", "safety_factor"),
    "unbalanced_force": ("equilibrium", "unbalanced_force"),
    "kinetic_energy": ("equilibrium", "kinetic_energy"),
    "damping": ("deposition", "damping"),
}
QUANTITIES = {"porosity": "porosity n", "K0": "K₀ (at-rest stress ratio)", "sigma_zz_O": "Σ_zz at O (vertical, J/m)"}


def knob_values(sim):
    return {knob: sim[block][key] for knob, (block, key) in KNOBS.items()}


def scene_stats(scene_dir, ds):
    ok = ds["status"].values == "ok"
    cpu = np.where(ok, ds["cpu_time"].values,
                   [simulate_benchmark(scene_dir, int(seed))["cpu_s"] for seed in ds["run"].values])
    values = {"porosity": ds["porosity"].values[ok], "K0": ds["K0"].values[ok],
              "sigma_zz_O": ds["extensive_stress"].sel(point="O", component="zz").values[ok]}
    out = {"n_ok": int(ok.sum()), "n_failed": int((~ok).sum()),
           "cpu_mean": float(np.mean(cpu)),
           "steps_mean": float(np.nanmean(ds["iterations"].values[ok])) if ok.any() else np.nan}
    for name, v in values.items():
        out[f"{name}_mean"] = float(np.mean(v)) if len(v) else np.nan
        out[f"{name}_se"] = float(np.std(v, ddof=1) / np.sqrt(len(v))) if len(v) > 1 else np.nan
    return out


def main(sm):
    log = start(sm)
    settings = {scene: knob_values(sim) for scene, sim in sm.params.scenes.items()}
    default = settings[sm.params.default_scene]
    stats = {}
    for path in sm.input.ensembles:
        with xr.open_dataset(path) as ds:
            stats[Path(path).parent.name] = scene_stats(Path(path).parent, ds)
    rows = []
    for knob in KNOBS:
        group = [s for s, v in settings.items()
                 if all(v[k] == default[k] for k in KNOBS if k != knob)]
        if len(group) < 2:
            continue
        group.sort(key=lambda s: settings[s][knob])
        ref = stats[group[0]]
        for scene in group:
            row = {"knob": knob, "value": settings[scene][knob], "scene": scene,
                   "reference": group[0], "is_default": scene == sm.params.default_scene, **stats[scene]}
            for q in QUANTITIES:
                delta = stats[scene][f"{q}_mean"] - ref[f"{q}_mean"]
                row[f"{q}_delta"] = delta
                se = np.hypot(stats[scene][f"{q}_se"], ref[f"{q}_se"])
                row[f"{q}_delta_over_se"] = abs(delta) / se if scene != group[0] else 0.0
            rows.append(row)
            log.info("%s", row)
    with open(sm.output.table, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows({k: f"{v:.6g}" if isinstance(v, float) else v for k, v in r.items()} for r in rows)

    figures.knob_figure(rows, QUANTITIES, sm.output.figure)


main(sm=snakemake)  # noqa: F821
