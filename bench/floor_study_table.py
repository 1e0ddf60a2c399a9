"""The paired floor study's tables (docs/measurements/floor.md), from the run files of
bench/floor_study/run.sh, through the workflow's own extraction, gather and analysis.

    .venv/bin/python bench/floor_study_table.py <study out dir> --to <dir>

Per case and arm: mean ± SE over the packings of K₀ (three definitions) and its parts by contact
orientation, H/W, the fabric, the porosity (fitted and geometric), H, |ψ₆|, the shared order and the
lattice angle by height band, the deposition's steps and CPU-s; Case 2 also the response at the
default's protocol: the centre bin's ratio to the strip solution at h_O and 0.25 m (per packing, and
of the ensemble means with the t interval), the shoulders' position (the |x| of the largest
ensemble-mean Δσ_zz at h_O), the load fraction across h_O, Σ at O, A and B (mirrors pooled) and
Σ_xx at O. Then each arm against the flat floor, paired by seed: the mean difference, its SE and
the difference in SE. Writes <dir>/<case>_<arm>.csv (one row per packing) and prints markdown."""

import json
import sys
from pathlib import Path

import numpy as np
import xarray as xr
import yaml
from protocol_study import MEASUREMENT as CASE2_MEASUREMENT  # bench/, the script's folder
from protocol_study import analysis_config, variant_simulation

from granular import analysis
from granular.analysis import response
from granular.io.ensemble_dataset import FORMAT, gather, scene_attrs
from granular.io.outputs import write_table
from granular.io.runfile import read_run
from granular.physics import crystal_order
from granular.physics import response as physics_response
from granular.physics.extraction import extract_run
from granular.scene import control_points
from granular.studies import protocols

HERE = Path(__file__).resolve().parent / "floor_study"  # the study's plans and configs
ROOT = HERE.parents[1]


def response_defaults():
    """The measurement schema's `response` defaults (the workflow's validation fills them)."""
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "measurement.schema.yaml").read_text())
    return {k: v["default"] for k, v in schema["properties"]["response"]["properties"].items() if "default" in v}


CASE2_MEASUREMENT = dict(CASE2_MEASUREMENT, response=response_defaults())
CASE1_MEASUREMENT = dict(CASE2_MEASUREMENT, points={"O": [0.0, 0.10]}, mirror=False)
ORDER_BANDS = ((0.03, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.4))  # h ranges (m) of the shared order
FIT_KEYS = ("K0", "K0_band_mean", "K0_slope", "porosity", "porosity_disks", "H", "hexatic_order")
FIT_KEYS += ("psi6_shared", "lattice_angle", "K0_horizontal", "K0_diagonal", "K0_rest", "H_over_W", "K0_lattice")
FIT_KEYS += ("K0_sff", "fabric_xx", "force_fabric_xx", "coordination")
H_O, H_DIP = 0.35, 0.25


def ensemble(runs, measurement, simulation, case, name):
    """The pipeline's ensemble.nc of these run files, in memory."""
    out = Path("/tmp") / f"floor_table_{name}"
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for f in runs:
        path = out / f"extract_{f.stem}.json"
        path.write_text(json.dumps(extract_run(read_run(f), measurement, simulation)))
        paths.append(path)
    h_o = physics_response.control_height(measurement["points"])
    lay = physics_response.layout(
        h_o, simulation["mean_diameter"], simulation["box_width"] / 2, measurement["response"]
    )
    attrs = scene_attrs(FORMAT, "floor", name, case, simulation, measurement)
    gather(paths, out / "ensemble.nc", control_points(measurement), attrs, lay)
    with xr.open_dataset(out / "ensemble.nc") as ds:
        ds.load()
    return ds


def order_by_band(run):
    """{band label: (|⟨ψ₆⟩|, lattice angle °)} of the unloaded packing's interior grains by height band."""
    state, box = run.unloaded, run.meta["box"]
    psi = crystal_order.bond_order(state.x, state.h)
    inside = crystal_order.interior(state.x, state.h, run.r, box["x_min"], box["x_max"], box["floor_h"], 0.02)
    inside &= np.isfinite(psi)
    out = {}
    for lo, hi in ORDER_BANDS:
        sel = inside & (state.h >= lo) & (state.h < hi)
        m = np.mean(psi[sel]) if sel.sum() > 20 else np.nan
        out[f"shared_{lo:g}_{hi:g}"] = float(abs(m))
        out[f"angle_{lo:g}_{hi:g}"] = float(np.degrees(np.angle(m)) / 6) if np.isfinite(m) else np.nan
    return out


def deposition_cost(meta):
    steps = sum(s["iterations"] for s in meta["stages"] if s["name"] == "deposition")
    return {
        "deposition_steps": steps,
        "deposition_cpu_s": meta.get("deposition_cpu_s", meta["timing"]["total"]["cpu_s"]),
    }


def case2_response(ds):
    """Per seed: the centre bin's Δσ_zz over the strip solution at h_O and H_DIP, the load fraction
    across h_O; and the arm's ensemble numbers (the ratio of the means with its interval, the shoulders)."""
    tables = response.scene_tables(ds)
    arr = tables["arrays"]
    params, a = analysis.packing_parameters(ds)
    bins = (arr["band_h"], arr["half_height"], arr["xbin_x"], arr["bin_width"])
    delta, _ = response.continuum_bins(params, a, *bins)
    per_seed = {}
    for name, hb in (("centre_ratio_hO", H_O), ("centre_ratio_dip", H_DIP)):
        b = int(np.argmin(np.abs(arr["band_h"] - hb)))
        zz = response.PROFILE_COMPONENTS["zz"]
        per_seed[name] = arr["band_delta_stress"][:, b, 0, zz] / delta[:, b, 0, zz]
    s = int(np.argmin(np.abs(arr["slab_h"] - H_O)))
    per_seed["load_fraction_hO"] = arr["load_fraction"][:, s]
    ens = {}
    for r in tables["profile"]:
        if r["quantity"] == "delta" and r["component"] == "zz" and r["x"] == min(arr["xbin_x"]):
            key = "hO" if abs(r["band_h"] - H_O) < 1e-9 else ("dip" if abs(r["band_h"] - H_DIP) < 1e-9 else None)
            if key:
                ens[f"ensemble_centre_ratio_{key}"] = (r["ratio"], r["ratio_lo"], r["ratio_hi"])
    prof = [
        r
        for r in tables["profile"]
        if r["quantity"] == "delta" and r["component"] == "zz" and abs(r["band_h"] - H_O) < 1e-9
    ]
    ens["shoulder_x"] = max(prof, key=lambda r: r["mean_Pa"])["x"]
    return dict(
        zip(
            (int(s) for s in arr["seed"]),
            [dict(zip(per_seed, v, strict=True)) for v in zip(*per_seed.values(), strict=True)],
            strict=True,
        )
    ), ens


def arm_rows(runs, measurement, simulation, case, name):
    ds = ensemble(runs, measurement, simulation, case, name)
    ok = analysis.ok_runs(ds)
    seeds = [int(s) for s in np.asarray(ds["run"].values)[ok]]
    rows = {s: {"seed": s} for s in seeds}
    for k in FIT_KEYS:
        for s, v in zip(seeds, np.asarray(ds[k].values[ok], float), strict=True):
            rows[s][k] = float(v)
    for f in runs:
        run = read_run(f)
        if run.ok:
            rows[run.meta["seed"]].update(deposition_cost(run.meta), **order_by_band(run))
    ens = {}
    if case == 2:
        per_seed, ens = case2_response(ds)
        for s, v in per_seed.items():
            rows[s].update(v)
        for point, values in protocols.point_values(ds).items():
            for s, t in values.items():
                rows[s][f"Szz_{point}"], rows[s][f"Sxx_{point}"] = float(t[1, 1]), float(t[0, 0])
    result = analysis.scene_analysis(ds, analysis_config())
    return [rows[s] for s in seeds], ens, result


def mean_se(values):
    v = np.asarray([x for x in values if np.isfinite(x)], float)
    return (v.mean(), v.std(ddof=1) / np.sqrt(len(v)), len(v)) if len(v) > 1 else (np.nan, np.nan, len(v))


def markdown(case, arms, ens):
    names = list(arms)
    keys = [k for k in arms[names[0]][0] if k != "seed"]
    lines = [
        f"### Case {case}",
        "",
        "| quantity | "
        + " | ".join(f"{n} (M)" for n in names)
        + " | "
        + " | ".join(f"{n} − {names[0]} (paired, SE)" for n in names[1:])
        + " |",
    ]
    lines.append("|---" * (1 + 2 * len(names) - 1) + "|")
    for k in keys:
        cells = []
        for n in names:
            m, se, c = mean_se([r.get(k, np.nan) for r in arms[n]])
            cells.append(f"{m:.4g} ± {se:.2g} ({c})")
        base = {r["seed"]: r.get(k, np.nan) for r in arms[names[0]]}
        for n in names[1:]:
            other = {r["seed"]: r.get(k, np.nan) for r in arms[n]}
            d, se, c = protocols.paired_difference(
                {s: v for s, v in base.items() if np.isfinite(v)}, {s: v for s, v in other.items() if np.isfinite(v)}
            )
            cells.append(f"{d:+.3g} ± {se:.2g} ({d / se:+.1f} SE, {c} pairs)" if se > 0 else f"{d:+.3g} ({c} pairs)")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    for n, e in ens.items():
        if e:
            lines.append("")
            lines.append(
                f"{n}: "
                + "; ".join(
                    f"{k} {v[0]:.3f} [{v[1]:.3f}, {v[2]:.3f}]" if isinstance(v, tuple) else f"{k} {v:.3f}"
                    for k, v in e.items()
                )
            )
    return "\n".join(lines)


def main(args):
    root, to = Path(args[0]), Path(args[args.index("--to") + 1])
    to.mkdir(parents=True, exist_ok=True)
    out = []
    case1 = {}
    for floor in ("flat", "rough"):
        runs = sorted((root / "case1" / floor).glob("[0-9]*.npz"), key=lambda p: int(p.stem))
        if len(runs) >= 2:
            sim = json.loads((HERE / f"case1_{floor}.json").read_text())
            case1[floor], _, _ = arm_rows(runs, CASE1_MEASUREMENT, sim, 1, f"case1_{floor}")
            write_table(case1[floor], to / f"case1_{floor}.csv")
    if len(case1) == 2:
        out.append(markdown(1, case1, {}))
    case2, ens = {}, {}
    for plan_name in ("floor", "spread"):
        plan = json.loads((HERE / f"case2_{plan_name}_plan.json").read_text())
        for variant, spec in plan["variants"].items():
            runs = sorted((root / "case2" / variant).glob("[0-9]*.npz"), key=lambda p: int(p.stem))
            if len(runs) >= 2:
                sim = variant_simulation(plan, spec)
                case2[variant], ens[variant], _ = arm_rows(runs, CASE2_MEASUREMENT, sim, 2, variant)
                write_table(case2[variant], to / f"case2_{variant}.csv")
    if "flat_hold" in case2:
        out.append(markdown(2, case2, ens))
    print("\n\n".join(out))


if __name__ == "__main__":
    main(sys.argv[1:])
