"""The planning table: for every scene and quantity, the packings M and the core-hours
that a relative standard error of 10 %, 5 %, 2 % and 1 % of the ensemble mean needs, from the
measured coefficient of variation and the measured CPU time per packing.

Quantity: a control point's normal extensive-stress component, one value per packing (with a
mirror, the mean of the point's and its mirror's cells: granular.stats.stopping). For SE = CV/√M, a
relative SE s needs M = ⌈(CV/s)²⌉ ok packings (at least 2, for an SE at all). The cost of an ok packing is the CPU time of every
simulate job of the scene (Snakemake benchmarks; failed runs included, they were paid for) over the
number of ok packings, so core-hours = M × that / 3600. CV and cost are estimates from the M
packings measured: with few packings the table is a first sizing, not a bound.
"""

import math

import numpy as np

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
