"""The Case 2 protocol study on run files written by bench/footing_protocols.py (variants of one
plan continue from one deposited packing per seed, so they are paired), through the workflow's
own extraction, gather, scene analysis and protocol table (src/granular/studies/protocols.py): the same numbers
rule protocol_study computes for config/case2_protocols.yaml.

    .venv/bin/python bench/protocol_study.py <out dir> <plan.json> [<out dir> <plan.json> ...] --to <dir>
        [--points <json>] [--compare <variant>:<variant>[,...]]

--compare a:b compares two variants of the same footing protocol on different depositions, paired by
seed (the same start packing): the deposited packing (porosity, H, K₀, hexatic order), Σ at the
points at the stop and the deposition's CPU time, as b − a in units of the SE of the paired
difference (the faithfulness of a faster deposition b against the reference a).

Writes <dir>/protocols.csv, protocol_steps.csv, protocols.png and <dir>/<variant>/ensemble.nc,
analysis.json, seeds.csv (one row per packing: keep it, bench/data/); prints one markdown row per variant and the speed steps."""

import json
import sys
from pathlib import Path

import numpy as np
import xarray as xr
import yaml
from plan import merged

from granular import analysis
from granular.figures.protocols import protocol_figure
from granular.io.ensemble_dataset import FORMAT, gather, scene_attrs
from granular.io.outputs import write_json, write_table
from granular.io.runfile import read_run
from granular.physics.extraction import extract_run
from granular.scene import control_points
from granular.studies import protocols

ROOT = Path(__file__).resolve().parents[1]
MEASUREMENT = {
    "control_volume": 2.5e-5,
    "points": {"O": [0.0, 0.35], "A": [0.08, 0.35], "B": [0.15, 0.35]},
    "mirror": True,
    "profile": {"bin_height": 0.01, "wall_clearance": 0.05, "floor_clearance": 0.02, "surface_clearance": 0.03},
}


def analysis_config():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "analysis.schema.yaml").read_text())
    cfg = {k: v["default"] for k, v in schema["properties"].items() if "default" in v}
    cfg["application"] = {k: v["default"] for k, v in schema["properties"]["application"]["properties"].items()}
    return cfg


def variant_simulation(plan, spec):
    raw = merged(merged(plan["base"], plan["depositions"][spec["deposition"]]), {"loading": spec.get("loading", {})})
    raw.pop("progress_interval_s", None)
    return raw


def ensemble(variant, runs, simulation, out):
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for f in runs:
        extract = extract_run(read_run(f), MEASUREMENT, simulation)
        path = out / f"extract_{f.stem}.json"
        path.write_text(json.dumps(extract))
        paths.append(path)
    attrs = scene_attrs(FORMAT, "bench_protocols", variant, 2, simulation, MEASUREMENT)
    gather(paths, out / "ensemble.nc", control_points(MEASUREMENT), attrs)
    for p in paths:
        p.unlink()
    with xr.open_dataset(out / "ensemble.nc") as ds:
        ds.load()
    return ds


DEPOSITION_QUANTITIES = ("porosity", "H", "K0", "hexatic_order")


def per_seed(ds, name):
    ok = analysis.ok_runs(ds)
    return dict(zip((int(r) for r in ds["run"].values[ok]), np.asarray(ds[name].values[ok], float), strict=True))


def compare(a, b, ens, values):
    """Lines of the paired comparison of variant b against a (module docstring)."""
    lines = []
    for q in DEPOSITION_QUANTITIES + ("deposition_cpu",):
        if q == "deposition_cpu":
            da = {
                s: v - f
                for (s, v), f in zip(
                    per_seed(ens[a], "cpu_time").items(), per_seed(ens[a], "footing_cpu_time").values(), strict=True
                )
            }
            db = {
                s: v - f
                for (s, v), f in zip(
                    per_seed(ens[b], "cpu_time").items(), per_seed(ens[b], "footing_cpu_time").values(), strict=True
                )
            }
        else:
            da, db = per_seed(ens[a], q), per_seed(ens[b], q)
        d, se, n = protocols.paired_difference(da, db)
        ma = np.mean([da[k] for k in sorted(set(da) & set(db))]) if n else float("nan")
        lines.append(
            f"{b} - {a}: {q:14s} {ma:.5g} {d:+.4g} ± {se:.2g} ({d / se if se > 0 else float('nan'):+.2f} SE, M={n})"
        )
    for point in sorted(set(values[a]) & set(values[b])):
        for c in protocols.COMPONENTS:
            i, j = protocols.COMPONENT_INDEX[c]
            da = {k: t[i, j] for k, t in values[a][point].items()}
            db = {k: t[i, j] for k, t in values[b][point].items()}
            d, se, n = protocols.paired_difference(da, db)
            lines.append(
                f"{b} - {a}: Σ_{c}({point})      {d:+.4g} ± {se:.2g} ({d / se if se > 0 else float('nan'):+.2f} SE, M={n})"
            )
    return lines


SEED_COLUMNS = ("iterations", "cpu_time", "footing_steps", "footing_cpu_time", "settlement", "footing_force")
SEED_COLUMNS += ("kinetic_energy", "porosity", "H", "K0", "hexatic_order")


def seed_rows(ds, point_values):
    """One row per ok packing: its costs, pre-load fit, stop state and Σ at each point (mirrors
    pooled): the per-seed record to keep (bench/data/), from which any paired comparison can be redone."""
    rows = []
    for k, seed in enumerate(int(s) for s in ds["run"].values):
        if str(ds["status"].values[k]) != "ok":
            continue
        row = {"seed": seed, **{name: float(ds[name].values[k]) for name in SEED_COLUMNS}}
        for point, per_seed in point_values.items():
            for c in protocols.COMPONENTS:
                i, j = protocols.COMPONENT_INDEX[c]
                row[f"S{c}_{point}"] = float(per_seed[seed][i, j])
        rows.append(row)
    return rows


def main(args):
    to = Path(args[args.index("--to") + 1])
    if "--points" in args:
        MEASUREMENT["points"] = json.loads(args[args.index("--points") + 1])
    pairs = args[: args.index("--to")]
    cfg = analysis_config()
    rows, values, points, ens = [], {}, [], {}
    for out_dir, plan_path in zip(pairs[::2], pairs[1::2], strict=True):
        plan = json.loads(Path(plan_path).read_text())
        for variant, spec in plan["variants"].items():
            runs = sorted(Path(out_dir, variant).glob("[0-9]*.npz"), key=lambda p: int(p.stem))
            if len(runs) < 2:
                continue
            ds = ens[variant] = ensemble(variant, runs, variant_simulation(plan, spec), to / variant)
            result = analysis.scene_analysis(ds, cfg)
            write_json(result, to / variant / "analysis.json")
            row = protocols.scene_row(variant, ds, result)
            row["deposition"] = spec["deposition"]
            rows.append(row)
            values[variant] = protocols.point_values(ds)
            points = points or list(values[variant])
            write_table(seed_rows(ds, values[variant]), to / variant / "seeds.csv")
    # the speed steps within one deposition only (pairs share packings)
    steps = []
    for dep in sorted({r["deposition"] for r in rows}):
        group = [r for r in rows if r["deposition"] == dep]
        steps += [dict(s, deposition=dep) for s in protocols.speed_steps(values, group)]
    write_table(rows, to / "protocols.csv")
    write_table(steps or [{"from": ""}], to / "protocol_steps.csv")
    protocol_figure([r for r in rows if r["deposition"] == rows[0]["deposition"]], points, 0.01, to / "protocols.png")
    cols = ["n_ok", "settlement_mm", "settlement_median_mm", "load_over_target", "kinetic_energy", "footing_steps"]
    cols += ["footing_cpu_s"] + [f"{p}_{c}" for p in points for c in ("zz", "xx", "xz")]
    cols += ["preload_porosity", "preload_H", "preload_K0", "hexatic_order"]
    print("| variant | deposition | v (m/s) | " + " | ".join(cols) + " |")
    print("|---" * (len(cols) + 3) + "|")
    for r in rows:
        cells = []
        for c in cols:
            if f"{c}_se" in r and np.isfinite(r[f"{c}_se"]):
                cells.append(f"{r[c]:.3g} ± {r[f'{c}_se']:.2g}")
            elif c in r:
                cells.append(f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]))
        print(f"| {r['scene']} | {r['deposition']} | {r['push_speed']:.3g} | " + " | ".join(cells) + " |")
    print()
    for r in rows:
        expected = ", ".join(
            f"{p}_{c} exp {r[f'{p}_{c}_expected']:.3g} p={r[f'{p}_{c}_p']:.2g}"
            for p in points
            for c in ("zz", "xx", "xz")
        )
        print(f"{r['scene']}: {expected}")
    print()
    for s in steps:
        print(
            f"{s['deposition']}: {s['from']} -> {s['to']}: max|z| {s['max_abs_z']:.2f}, "
            f"{s['n_beyond_1se']} of {s['n_compared']} beyond 1 SE, chi2 p {s['chi2_p']:.3g}, same within 1 SE: {s['same_within_1se']}"
        )
    if "--compare" in args:
        for pair in args[args.index("--compare") + 1].split(","):
            a, b = pair.split(":")
            if a in ens and b in ens:
                print()
                print("\n".join(compare(a, b, ens, values)))


if __name__ == "__main__":
    main(sys.argv[1:])
