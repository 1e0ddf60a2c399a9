"""The planning table: for every scene and quantity, the packings M and the core-hours
that a relative standard error of 10 %, 5 %, 2 % and 1 % of the ensemble mean needs, from the
measured coefficient of variation and the measured CPU time per packing.

Quantity: a control point's normal extensive-stress component, one value per packing (with a
mirror, the mean of the point's and its mirror's cells: granular.stats.stopping). For SE = CV/√M, a
relative SE s needs M = ⌈(CV/s)²⌉ ok packings (at least 2, for an SE at all). The cost of an ok packing is the CPU time of every
simulate job of the scene (Snakemake benchmarks; failed runs included, they were paid for) over the
number of ok packings, so core-hours = M × that / 3600. CV and cost are estimates from the M
packings measured: with few packings the table is a first sizing, not a bound.

The band rows (band_rows, tables/band_planning.csv): for the pooled band samples' mean ratio and
Gamma shape k (analysis/bands.py) of every scene, band, region and normal component, the packings
whose 95 % interval ±t_{M−1}·SE_M would reach a half-width w, with SE_M² = SE²·M_measured/M from the
SE measured over the packings (the between-packing variance of the estimate).
"""

import math

import numpy as np
from scipy import stats

from granular.stats import stopping

PRECISIONS = (0.10, 0.05, 0.02, 0.01)
COMPONENTS = ("zz", "xx")


def label(s):
    return f"{round(100 * s)}pct"


def scene_rows(scene, case, points, runs, cpu_s):
    """Rows of one scene: runs (stopping.run_record list, seed order), cpu_s: each run's CPU-s."""
    n_ok = sum(run["ok"] for run in runs)
    total = float(np.nansum(np.asarray(cpu_s, float)))
    per_packing = total / n_ok if n_ok else math.nan
    rows = []
    for point in points:
        for component in COMPONENTS:
            q = stopping.quantity(stopping.packing_values(runs, point, component), PRECISIONS[0])
            row = {
                "scene": scene,
                "case": case,
                "point": point,
                "pooled_with_mirror": stopping.has_mirror(runs, point),
                "component": component,
                "M_measured": q["n"],
                "n_runs": len(runs),
                "n_failed": len(runs) - n_ok,
                "mean": q["mean"],
                "sd": q["sd"],
                "cv": q["cv"],
                "relative_se": q["relative_se"],
                "cpu_s_per_packing": per_packing,
            }
            for s in PRECISIONS:
                m = max(2, math.ceil((q["cv"] / s) ** 2)) if np.isfinite(q["cv"]) else math.nan
                row[f"M_{label(s)}"] = m
                row[f"core_hours_{label(s)}"] = m * per_packing / 3600.0 if np.isfinite(m) else math.nan
            rows.append(row)
    return rows


def packings_needed(se, packings, half_width, level=0.95):
    """The fewest packings M ≥ 2 whose interval ±t_{M−1}·SE·√(packings/M) is within half_width,
    from the SE measured over `packings` (NaN if that SE is not finite or positive)."""
    if not np.isfinite(se) or se <= 0 or packings < 2:
        return math.nan
    var = se**2 * packings
    q = 0.5 + level / 2
    m = max(2, math.ceil(var * (stats.norm.ppf(q) / half_width) ** 2))
    while stats.t.ppf(q, m - 1) * math.sqrt(var / m) > half_width:
        m += 1
    return m


BAND_QUANTITIES = {"mean ratio": ("mean", "mean_se", "mean_ci"), "k": ("shape", "shape_se", "shape_ci")}


def band_rows(scene, case, result, cpu_per_packing, targets, level=0.95):
    """Rows of one scene's band_tests.json result: per band, region, normal component and quantity
    (mean ratio, k), the estimate, its interval now and the packings (and core-hours) for each
    half-width in targets. A band resampled in blocks of one packing has no between-packing
    variance: NaN."""
    rows = []
    for r in result["results"]:
        for c in ("11", "33"):
            e = r["components"][c]
            for name, (key, se_key, ci_key) in BAND_QUANTITIES.items():
                se = e[se_key] if e[se_key] is not None else math.nan
                by_packing = r["units"] == r["packings"]
                row = {
                    "scene": scene,
                    "case": case,
                    "band_h": r["band_h"],
                    "region": r["region"],
                    "component": c,
                    "quantity": name,
                    "estimate": e[key],
                    "ci_lo": e[ci_key][0],
                    "ci_hi": e[ci_key][1],
                    "M_measured": r["packings"],
                    "grains_per_packing": r["grains_per_packing"],
                    "se": se,
                    "cpu_s_per_packing": cpu_per_packing,
                }
                for w in targets:
                    m = packings_needed(se, r["packings"], w, level) if by_packing else math.nan
                    row[f"M_pm{w:g}"] = m
                    row[f"core_hours_pm{w:g}"] = m * cpu_per_packing / 3600.0 if np.isfinite(m) else math.nan
                rows.append(row)
    return rows
