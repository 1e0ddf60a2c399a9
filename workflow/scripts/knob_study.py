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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular.benchmark import simulate_benchmark  # noqa: E402
from granular.smk import start  # noqa: E402

KNOBS = {  # knob → (block, key) of the simulation config
    "safety_factor": ("time_step", "safety_factor"),
    "unbalanced_force": ("equilibrium", "unbalanced_force"),
    "kinetic_energy": ("equilibrium", "kinetic_energy"),
    "damping": ("deposition", "damping"),
}
QUANTITIES = {"porosity": "porosity", "K0": "K0", "sigma_zz_O": "Σ_zz at O"}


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

    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(5 * len(QUANTITIES), 4.2))
    markers = dict(zip(KNOBS, "osD^"))
    for ax, (q, label) in zip(axes, QUANTITIES.items()):
        for knob in KNOBS:
            sel = [r for r in rows if r["knob"] == knob]
            if not sel:
                continue
            x = [r["cpu_mean"] for r in sel]
            y = [r[f"{q}_delta_over_se"] for r in sel]
            ax.plot(x, y, marker=markers[knob], ls="-", label=knob)
            for r, xi, yi in zip(sel, x, y):
                failed = f" ({r['n_failed']}/{r['n_failed'] + r['n_ok']} failed)" if r["n_failed"] else ""
                if not np.isfinite(yi):  # no finished run: marked below the axis at its cost
                    ax.plot(xi, -0.5, "rx")
                    yi = -0.5
                ax.annotate(f"{r['value']:g}{failed}", (xi, yi), textcoords="offset points", xytext=(4, 4),
                            fontsize=7, color="red" if failed else "black")
        for level in (1.0, 2.0):
            ax.axhline(level, color="grey", lw=0.8, ls=":" if level == 1 else "--")
        ax.set_xscale("log")
        finite = [r[f"{q}_delta_over_se"] for r in rows if np.isfinite(r[f"{q}_delta_over_se"])]
        ax.set_ylim(-1.0, max(3.0, 1.15 * max(finite, default=0.0)))
        ax.set_xlabel("mean CPU time per run (s)")
        ax.set_title(f"{label}: |Δ| vs tightest setting")
    axes[0].set_ylabel("|Δ| / standard error of Δ")
    axes[0].legend(fontsize=8)
    m = max(stats[s]["n_ok"] + stats[s]["n_failed"] for s in stats)
    fig.suptitle(f"Numerical knobs, one at a time around the defaults (M = {m} seeds per setting, "
                 "value labels; reference at 0)", fontsize=10)
    fig.tight_layout()
    fig.savefig(sm.output.figure, dpi=120)


main(sm=snakemake)  # noqa: F821
