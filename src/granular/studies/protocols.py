"""The Case 2 protocol study: scenes that differ only in their footing protocol (approach, push
speed, what follows the first reach of 2a·p), compared on the same deposited packings (scenes of one
deposition share them, workflow/rules/scenes.smk).

One row per scene: what the footing stage cost, the state it stopped in (settlement, actual load,
kinetic energy), and per control point (mirrors pooled per packing) the mean Σ_zz, Σ_xx, Σ_xz
against the continuum (the per-packing test of analysis.json); then the plateau: between
neighbouring push speeds, the paired difference (same seeds) of every per-packing mean in units of
its standard error. A plateau is a run of speeds over which no such difference exceeds 1 SE."""

import numpy as np
from scipy import stats

from granular import analysis
from granular.physics import continuum
from granular.scene import Scene, base_point, is_mirror, pooled_name, pooled_with_mirror, stops_at_first_reach
from granular.stats import sample_stats

COMPONENTS = ("zz", "xx", "xz")
COMPONENT_INDEX = {"xx": (0, 0), "xz": (0, 1), "zz": (1, 1)}


def protocol(footing):
    """(approach, push speed m/s or NaN, after_first_reach or "") of a scene's footing (its scene
    model: the schema's defaults filled in)."""
    speed = footing.push_speed if footing.until_force else float("nan")
    return footing.approach, speed, footing.after_first_reach or ""


def stopped_at_first_reach(row):
    """Whether a table row's scene measures the state at the first reach of 2a·p (the speed chain)."""
    return stops_at_first_reach(row["approach"], row["after_first_reach"])


def speed_chain(rows):
    """The rows stopped at the first reach (stopped_at_first_reach), by push speed."""
    return sorted((r for r in rows if stopped_at_first_reach(r)), key=lambda r: r["push_speed"])


def point_values(ds):
    """base point name → {seed: per-packing tensor (2, 2)}: the point's cell, averaged with its
    mirror's (reflected) when the scene has one."""
    ok = analysis.ok_runs(ds)
    seeds = [int(s) for s in np.asarray(ds["run"].values)[ok]]
    comps = [str(c) for c in ds["component"].values]
    T = analysis.tensors(ds["extensive_stress"].values, comps)[ok]
    cells = {str(p): T[:, k] for k, p in enumerate(ds["point"].values)}
    return {
        name: dict(zip(seeds, pooled_with_mirror(name, cells), strict=True)) for name in cells if not is_mirror(name)
    }


def _mean_se(values):
    m = sample_stats.sample_mean(np.asarray(values, float))
    return m["mean"], m["se"]


def scene_row(scene, ds, result):
    """The table row of one scene from its dataset and analysis.json."""
    footing = Scene.of_dataset(ds).footing
    approach, speed, after = protocol(footing)
    ok = analysis.ok_runs(ds)
    a = footing.half_width
    row = {"scene": scene, "approach": approach, "push_speed": speed, "after_first_reach": after}
    row["n_ok"], row["n_runs"] = int(ok.sum()), int(ds.sizes["run"])
    per_run = {
        "footing_steps": ds["footing_steps"].values[ok],
        "footing_cpu_s": ds["footing_cpu_time"].values[ok],
        "settlement_mm": 1e3 * ds["settlement"].values[ok],
        "load_kpa": 1e-3 * analysis.footing_pressure(ds, ok, a),
        "load_over_target": ds["footing_force"].values[ok] / footing.target_force,
        "kinetic_energy": ds["kinetic_energy"].values[ok],
        "unbalanced_force": ds["unbalanced_force"].values[ok],
        # the deposited packing (the same in every scene of one deposition)
        "preload_porosity": ds["porosity"].values[ok],
        "preload_H": ds["H"].values[ok],
        "preload_K0": ds["K0"].values[ok],
        "hexatic_order": ds["hexatic_order"].values[ok],
    }
    for key, values in per_run.items():
        row[key], row[f"{key}_se"] = _mean_se(values)
    row["settlement_median_mm"] = float(np.median(per_run["settlement_mm"])) if ok.any() else float("nan")
    for name, entry in result["points"].items():
        base = base_point(name)
        if entry["packing_sample"] or (not entry["pooled"] and pooled_name(base) in result["points"]):
            continue
        if is_mirror(name):
            continue
        for c in COMPONENTS:
            e = entry["components"][c]
            row[f"{base}_{c}"], row[f"{base}_{c}_se"] = e["sample_mean"], e["standard_error"]
            row[f"{base}_{c}_expected"] = e["expected"]
            row[f"{base}_{c}_p"] = e["mean_test"]["pvalue"]
        row[f"{base}_s_expected"] = entry["continuum"]["s"]["expected"]
        row[f"{base}_s"] = measured_shear_ratio(entry["components"])
        rot = entry.get("rotation", {})
        row[f"{base}_rotation_deg"] = rot.get("measured_deg", float("nan"))
        row[f"{base}_rotation_expected_deg"] = rot.get("predicted_deg", float("nan"))
    return row


def measured_shear_ratio(components):
    """s = (σ₁ − σ₃)/(σ₁ + σ₃) of the mean measured tensor (symmetrised) at a point."""
    m = {c: components[c]["sample_mean"] for c in ("xx", "zz", "xz")}
    s1, s3, _ = continuum.principal_stresses(continuum.tensor(m["xx"], m["zz"], m["xz"]))
    return float(continuum.shear_ratio(s1, s3))


def paired_difference(a, b):
    """(mean difference b − a, its SE, n) over the seeds both have (the paired difference)."""
    seeds = sorted(set(a) & set(b))
    d = np.array([b[s] - a[s] for s in seeds], float)
    if len(d) < 2:
        return float("nan"), float("nan"), len(d)
    return float(d.mean()), float(d.std(ddof=1) / np.sqrt(len(d))), len(d)


def speed_steps(values_by_scene, rows):
    """Between neighbouring speeds of the until_force/stop scenes: per (point, component), the
    paired difference of the per-packing means in SE. values_by_scene: scene → point_values."""
    chain = speed_chain(rows)
    steps = []
    for lo, hi in zip(chain[:-1], chain[1:], strict=True):
        a, b = values_by_scene[lo["scene"]], values_by_scene[hi["scene"]]
        step = {"from": lo["scene"], "to": hi["scene"], "v_from": lo["push_speed"], "v_to": hi["push_speed"]}
        worst = 0.0
        for point in sorted(set(a) & set(b)):
            for c in COMPONENTS:
                i, j = COMPONENT_INDEX[c]
                da = {s: t[i, j] for s, t in a[point].items()}
                db = {s: t[i, j] for s, t in b[point].items()}
                d, se, n = paired_difference(da, db)
                z = d / se if se > 0 else (0.0 if d == 0 else float("nan"))  # identical runs: z = 0
                step[f"{point}_{c}_diff"], step[f"{point}_{c}_z"] = d, z
                step["n_paired"] = n
                if np.isfinite(z):
                    worst = max(worst, abs(z))
        zs = np.array([v for k, v in step.items() if k.endswith("_z") and np.isfinite(v)])
        step["max_abs_z"] = worst
        step["same_within_1se"] = bool(len(zs) and worst <= 1.0)
        # beside the 1-SE rule (which 9 independent comparisons pass together only 3 % of the time
        # when nothing changes): sum of z² against χ²(k), approximate (the components correlate)
        step["n_beyond_1se"], step["n_compared"] = int(np.sum(np.abs(zs) > 1)), len(zs)
        step["chi2_p"] = float(stats.chi2.sf(np.sum(zs**2), len(zs))) if len(zs) else float("nan")
        steps.append(step)
    return steps


def plateaus(steps):
    """Runs of neighbouring speeds whose every step stays within 1 SE: [(v_low, v_high), ...]."""
    out, start = [], None
    for step in steps:
        if step["same_within_1se"]:
            start = step["v_from"] if start is None else start
            end = step["v_to"]
        elif start is not None:
            out.append((start, end))
            start = None
    if start is not None:
        out.append((start, end))
    return out
