"""The Case 2 protocol study: every arm on paired seeds, against the reference.

    .venv/bin/python bench/case2_protocol_study.py <runs dir> <reference arm> [<csv dir>]

<runs dir>/<arm>/<seed>.npz are run files of bench/footing_protocols.py (on the deposits of
bench/rest_chain.py). Per arm: mean ± SE over its packings of what the study asks to move toward
the study's state, and its cost:
- the load fraction at h_O = 0.35 m and at 0.25 m (granular.physics.response: the footing's added
  vertical force across a 5 D slab over the footing's own force);
- the band profile at h_O: the mean over |x| < 0.05 m of the band's ΔΣ_zz bins (Pa) over the strip
  solution's σ_zz there (the footing's actual load F/2a and centre, the depth below the pre-load
  fit's H: the study's surface level), per packing;
- the pre-load state: K₀, porosity, H (the pipeline's own extraction) and, under the footing,
  mean |ψ₆|, the lattice angle, the coordination number and the rattlers' share;
- Σ_zz, Σ_xx, Σ_xz at O, A, B (mirrors pooled; bench/footing_protocols_table.py's quantities);
- settlement, the grains' kinetic energy at the end, the footing's and the deposition's steps and CPU-s.
Against the reference: the mean paired difference over the seeds both arms have (at least 3), in
units of its SE; unpaired (combined SE) otherwise. With
<csv dir>, one CSV per arm with the per-seed rows (bench/data/)."""

import csv
import sys
from pathlib import Path

import numpy as np
from footing_protocols_table import measurement, quantities

from granular.io.runfile import read_run
from granular.physics import continuum, response

POINTS = {"O": [0.0, 0.35], "A": [0.08, 0.35], "B": [0.15, 0.35]}
H_O, D = 0.35, 0.01
CENTRAL = 0.05  # m: the band's bins whose ratio to the strip solution is summarised
REPORTED = (
    "load_fraction(0.35)",
    "load_fraction(0.25)",
    "profile_ratio",
    "K0",
    "porosity",
    "H",
    "psi6_under",
    "lattice_deg",
    "coordination",
    "rattlers",
    "Szz(O)",
    "Szz(A)",
    "Szz(B)",
    "Sxx(O)",
    "Sxz(A)",
    "settlement_mm",
    "ke_end",
    "footing_steps",
    "deposition_steps",
    "footing_cpu_s",
    "deposition_cpu_s",
)


def response_quantities(run, fit_H):
    r = response.run_response(run, D, H_O)
    slab = dict(zip(r["slab"]["h"], r["slab"]["load_fraction"], strict=True))
    band = r["band"]
    b = band["h"].index(H_O)
    x = np.array(band["x"])
    dzz = np.array(band["delta_stress"])[b, :, 3]
    foot = run.meta["footing"]
    a = 0.5 * foot["width"]
    p = foot["force"][1] / foot["width"]
    # folded bins: the strip solution averaged over the two sides, as the data are
    cont = 0.5 * sum(continuum.strip_load_stress(s * x, fit_H - H_O, p, a, foot["x_center"])[1] for s in (1, -1))
    central = x < CENTRAL
    pre = r["structure"]["preload"]
    return {
        "load_fraction(0.35)": slab[H_O],
        "load_fraction(0.25)": slab[0.25],
        "profile_ratio": float(dzz[central].mean() / cont[central].mean()),
        "psi6_under": pre["psi6"],
        "lattice_deg": pre["lattice_angle"],
        "coordination": pre["coordination"],
        "rattlers": pre["rattler_fraction"],
    }


def row(run):
    q = quantities(run, measurement(POINTS))
    q.update(response_quantities(run, q["H"]))
    q["ke_end"] = run.meta["kinetic_energy"]
    wave = run.meta["footing"].get("wave") or {}
    q["crossing_ms"] = 1e3 * wave["crossing_time"] if wave.get("crossing_time") else float("nan")
    return q


def load(runs_dir):
    table = {}
    for arm in sorted(p for p in Path(runs_dir).iterdir() if p.is_dir()):
        rows = {}
        for f in sorted(arm.glob("*.npz"), key=lambda p: int(p.stem)):
            run = read_run(f)
            rows[int(f.stem)] = (row(run), None)
        if rows:
            table[arm.name] = rows
    return table


def cell(rows, ref, key):
    """mean ± SE over the arm's packings, and (against the reference) the mean paired difference
    over the seeds both have, in units of its SE ("p": paired by seed, which for an arm of the
    same deposition is the same pre-load packing, for a deposition arm the same start); "u":
    unpaired, with fewer than 3 shared seeds."""
    seeds = sorted(rows)
    v = np.array([rows[s][0][key] for s in seeds], float)
    se = v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")
    text = f"{v.mean():.4g} ± {se:.2g}"
    if ref is None or len(v) < 2:
        return text
    paired = [s for s in seeds if s in ref]
    if len(paired) >= 3:
        d = np.array([rows[s][0][key] - ref[s][0][key] for s in paired])
        dse = d.std(ddof=1) / np.sqrt(len(d))
        same = dse <= 1e-9 * max(np.abs(d).max(), np.abs(v).max())  # equal up to rounding: one deposition
        return text + (" (= p)" if same else f" ({d.mean() / dse:+.1f} p)")
    r = np.array([ref[s][0][key] for s in ref], float)
    cse = np.hypot(se, r.std(ddof=1) / np.sqrt(len(r)))
    return text + (f" ({(v.mean() - r.mean()) / cse:+.1f} u)" if cse > 0 else "")


def main(runs_dir, reference, csv_dir=None):
    table = load(runs_dir)
    ref = table.get(reference)
    arms = list(table)
    print(f"mean ± SE over packings; (Δ/SE against {reference}: p paired by seed, u unpaired)\n")
    print("| quantity | " + " | ".join(f"{a} (M = {len(table[a])})" for a in arms) + " |")
    print("|---" * (len(arms) + 1) + "|")
    for key in REPORTED + ("crossing_ms",):
        cells = [cell(table[a], None if a == reference else ref, key) for a in arms]
        print(f"| {key} | " + " | ".join(cells) + " |")
    print("\nseeds: " + "; ".join(f"{a} {sorted(table[a])}" for a in arms))
    if csv_dir:
        Path(csv_dir).mkdir(parents=True, exist_ok=True)
        for arm, rows in table.items():
            keys = ["seed", *next(iter(rows.values()))[0]]
            with open(Path(csv_dir) / f"case2_study_{arm}.csv", "w", newline="") as handle:
                writer = csv.DictWriter(handle, keys)
                writer.writeheader()
                for seed, (values, _) in sorted(rows.items()):
                    writer.writerow({"seed": seed, **values})


if __name__ == "__main__":
    main(*sys.argv[1:])
