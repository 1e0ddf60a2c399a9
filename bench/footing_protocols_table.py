"""Table of the footing-protocol comparison written by bench/footing_protocols.py.

    .venv/bin/python bench/footing_protocols_table.py <out dir> <reference variant> [points.json]

Per variant: mean ± standard error over its packings of the settlement, the footing's final
forces, the pre-load fit (porosity, H, K₀, through the pipeline's own extraction) and Σ at the
control points (mirrors pooled after reflection), the footing-stage steps and CPU-s. Against the
reference: the difference in units of its standard error, paired (same seeds, same deposition:
SE of the mean paired difference) over the seeds whose pre-load packing is identical to the
reference's (at least 3), unpaired (combined SE) otherwise.
"""

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from granular.io.runfile import read_run
from granular.physics.extraction import extract_run
from granular.scene import is_mirror, pooled_with_mirror

SIMULATION = {"mean_diameter": 0.01, "density": 2600.0, "gravity": 9.81}
PROFILE = {"bin_height": 0.02, "wall_clearance": 0.05, "floor_clearance": 0.02, "surface_clearance": 0.04}


def measurement(points):
    return {"control_volume": 2.5e-5, "points": points, "mirror": True, "profile": PROFILE}


def quantities(run, meas):
    e = extract_run(run, meas, SIMULATION)
    foot = run.meta["footing"]
    stages = {s["name"]: s for s in run.meta["stages"]}
    out = {
        "settlement_mm": 1e3 * foot["settlement"],
        "force_z": foot["force"][1],
        "force_x": foot["force"][0],
        "porosity": e["fit"]["porosity"],
        "H": e["fit"]["H"],
        "K0": e["fit"]["K0"],
        "footing_steps": stages["footing"]["iterations"],
        "deposition_steps": stages["deposition"]["iterations"],
        "footing_cpu_s": run.meta["timing"]["footing"]["cpu_s"],
        "deposition_cpu_s": run.meta.get("deposition_cpu_s", run.meta["timing"]["deposition"]["cpu_s"]),
    }
    cells = {name: p["extensive_stress"] for name, p in e["points"].items()}
    for name in [p for p in cells if not is_mirror(p)]:
        pooled = pooled_with_mirror(name, cells)
        for comp, (i, j) in (("zz", (1, 1)), ("xx", (0, 0)), ("xz", (0, 1))):
            out[f"S{comp}({name})"] = float(pooled[i, j])
    return out


def load(out_dir, meas):
    table = {}
    for vdir in sorted(Path(out_dir).iterdir()):
        if not vdir.is_dir():
            continue
        rows = {}
        for f in sorted(vdir.glob("*.npz"), key=lambda p: int(p.stem)):
            run = read_run(f)
            # the deposition's identity: its pre-load packing (the same name made with other code
            # differs, e.g. runs made before and after a change of the start packing)
            rows[int(f.stem)] = (quantities(run, meas), hashlib.sha1(run.preload.x.tobytes()).hexdigest())
        table[vdir.name] = rows
    return table


def main(out_dir, reference, points_path=None):
    points = (
        json.loads(Path(points_path).read_text())
        if points_path
        else {"O": [0.0, 0.095], "A": [0.08, 0.095], "B": [0.15, 0.095]}
    )
    table = load(out_dir, measurement(points))
    ref = table[reference]
    keys = list(next(iter(ref.values()))[0])
    print(
        f"# {out_dir}: reference {reference}; mean ± SE (M packings); Δ/SE against the reference "
        "(p = paired on shared depositions, u = unpaired)"
    )
    for variant, rows in table.items():
        seeds = sorted(rows)
        if not seeds:
            continue
        paired = [s for s in seeds if s in ref and rows[s][1] == ref[s][1]]
        print(f"\n## {variant} (M = {len(seeds)}, seeds {seeds}; paired with the reference on {paired})")
        for k in keys:
            v = np.array([rows[s][0][k] for s in seeds], float)
            se = v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")
            line = f"  {k:18s} {v.mean():12.5g} ± {se:.3g}"
            if variant != reference:
                if len(paired) >= 3:
                    d = np.array([rows[s][0][k] - ref[s][0][k] for s in paired])
                    dse = d.std(ddof=1) / np.sqrt(len(d)) if len(d) > 1 else float("nan")
                    line += (
                        f"   Δ = {d.mean():+.4g} ({d.mean() / dse if dse > 0 else float('nan'):+.2f} SE p, M={len(d)})"
                    )
                else:
                    r = np.array([ref[s][0][k] for s in ref], float)
                    cse = np.hypot(se, r.std(ddof=1) / np.sqrt(len(r)))
                    line += f"   Δ = {v.mean() - r.mean():+.4g} ({(v.mean() - r.mean()) / cse:+.2f} SE u)"
            print(line)


def markdown(
    out_dir,
    reference,
    keys=(
        "settlement_mm",
        "force_x",
        "porosity",
        "H",
        "K0",
        "Szz(O)",
        "Sxz(A)",
        "footing_steps",
        "deposition_steps",
        "footing_cpu_s",
        "deposition_cpu_s",
    ),
):
    """One markdown row per variant: mean ± SE, and Δ/SE against the reference (p paired, u unpaired)."""
    table = load(out_dir, measurement({"O": [0.0, 0.095], "A": [0.08, 0.095], "B": [0.15, 0.095]}))
    ref = table[reference]
    print("| variant | M (paired) | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 2) + "|")
    for variant, rows in table.items():
        seeds = sorted(rows)
        if not seeds:
            continue
        paired = [s for s in seeds if s in ref and rows[s][1] == ref[s][1]]
        cells = []
        for k in keys:
            v = np.array([rows[s][0][k] for s in seeds], float)
            se = v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")
            cell = f"{v.mean():.4g} ± {se:.2g}"
            if variant != reference and len(v) > 1:
                if len(paired) >= 3:
                    d = np.array([rows[s][0][k] - ref[s][0][k] for s in paired])
                    dse = d.std(ddof=1) / np.sqrt(len(d))
                    cell += f" ({d.mean() / dse:+.1f} p)" if dse > 0 else " (= p)"
                else:
                    r = np.array([ref[s][0][k] for s in ref], float)
                    cse = np.hypot(se, r.std(ddof=1) / np.sqrt(len(r)))
                    cell += f" ({(v.mean() - r.mean()) / cse:+.1f} u)"
            cells.append(cell)
        print(f"| {variant} | {len(seeds)} ({len(paired) if len(paired) >= 3 else 0}) | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    if sys.argv[1] == "--markdown":
        markdown(*sys.argv[2:])
    else:
        main(*sys.argv[1:])
