"""What sets K₀: Case 1 deposition variants and K₀'s definition.

    .venv/bin/python bench/k0_table.py <dir>      # <dir>/<variant>/<seed>.npz, made by yade/scene.py

Per variant (a folder of run files of the same geometry and seeds), through the pipeline's own
extraction (cells, bands, fit): mean ± SE over the packings of K₀ by its three definitions
(granular.physics.gravity_fit.fit_gravity_profile), porosity, H and the steps; against the variant "default"
the difference in units of the combined SE. Then, on the "default" runs, K₀ (ratio of band sums)
at several wall clearances and fitted depth ranges.
"""

import sys
from pathlib import Path

import numpy as np

from granular.io.runfile import read_run
from granular.physics.extraction import extract_run

SIMULATION = {"mean_diameter": 0.01, "density": 2600.0, "gravity": 9.81}
PROFILE = {"bin_height": 0.02, "wall_clearance": 0.05, "floor_clearance": 0.03, "surface_clearance": 0.05}
KEYS = ("K0", "K0_band_mean", "K0_slope", "porosity", "porosity_disks", "H", "surface_mean_top")


def fit(run, **profile):
    meas = {"control_volume": 2.5e-5, "points": {"O": [0.0, 0.1]}, "profile": dict(PROFILE, **profile)}
    return extract_run(run, meas, SIMULATION)["fit"]


def mean_se(v):
    v = np.asarray(v, float)
    return v.mean(), v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")


def main(root):
    runs = {
        d.name: [read_run(f) for f in sorted(d.glob("*.npz"), key=lambda p: int(p.stem))]
        for d in sorted(Path(root).iterdir())
        if d.is_dir() and list(d.glob("*.npz"))
    }
    fits = {v: [fit(r) for r in rs] for v, rs in runs.items()}
    ref = fits.get("default")
    print(f"# {root}: mean ± SE over M packings; Δ/SE against 'default' (combined SE)")
    for v, fs in fits.items():
        steps = [sum(s["iterations"] for s in r.meta["stages"]) for r in runs[v]]
        cpu = [r.meta["timing"]["total"]["cpu_s"] for r in runs[v]]
        print(
            f"\n## {v} (M = {len(fs)}, seeds {[r.meta['seed'] for r in runs[v]]}; "
            f"steps {np.mean(steps):.0f}, CPU {np.mean(cpu):.1f} s)"
        )
        for k in KEYS:
            m, se = mean_se([f[k] for f in fs])
            line = f"  {k:14s} {m:.4f} ± {se:.4f}"
            if ref is not None and v != "default":
                mr, ser = mean_se([f[k] for f in ref])
                line += f"   Δ = {m - mr:+.4f} ({(m - mr) / np.hypot(se, ser):+.2f} SE)"
            print(line)
    if "default" in runs:
        print("\n## default: K₀ (ratio of band sums) against the bands it is taken over")
        for label, prof in (
            ("wall clearance 0.05 m (pipeline default)", {}),
            ("wall clearance 0.10 m", {"wall_clearance": 0.10}),
            ("wall clearance 0.20 m", {"wall_clearance": 0.20}),
            ("floor clearance 0.10 m", {"floor_clearance": 0.10}),
            ("surface clearance 0.15 m", {"surface_clearance": 0.15}),
        ):
            m, se = mean_se([fit(r, **prof)["K0"] for r in runs["default"]])
            print(f"  {label:42s} {m:.4f} ± {se:.4f}")


if __name__ == "__main__":
    main(sys.argv[1])
