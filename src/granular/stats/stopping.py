"""When an adaptive ensemble stops: the decision after each batch of packings.

A scene with a `target:` block (workflow/schemas/target.schema.yaml) runs `seeds.count` packings,
then after each batch the decision reads the runs made so far (their extracts) and either stops or
asks for the next `batch` seeds. The decision is a pure function of those runs and of the target:
the same runs give the same decision, whatever happened before (a kill, a rerun, another history of
targets).

The stopping quantity of a (point, component): the per-packing value y_i of packing i is the
extensive stress Σ^c_c of the cell at the point; with a mirror (measurement.mirror), the mean of the
point's and its mirror's cells, the mirror reflected (granular.scene.pooled_with_mirror): the analysis' pooled point
"<p>+<p>_m", whose sample mean this is. Averaging the two cells of one packing first makes the
standard error account for their correlation (one value per packing). Over the M ok packings with a
finite value: mean ȳ, sd s, SE = s/√M (sample_stats.sample_mean), relative SE r = SE/|ȳ|.

The rule: stop when r ≤ target.relative_se for every target quantity ("target met"); else stop
when the runs made (failed runs included: they were paid for) reach target.max_count ("max_count
reached"); else run the next batch: min(batch, max_count − runs made) seeds, following the last.
A failed run (status other than "ok") gives no value; its seed counts towards max_count.
"""

import math

import numpy as np

from granular.physics import continuum
from granular.scene import mirror_name, pooled_with_mirror
from granular.stats import sample_stats

STOP_TARGET = "target met"
STOP_MAX_COUNT = "max_count reached"
CONTINUE = "continue"


def run_record(extract):
    """{"seed", "ok", "cause", "stress": {point: (2, 2) extensive stress}} of one extract
    (granular.physics.extraction's JSON); a failed run has no stress."""
    ok = extract["status"] == "ok"
    stress = {}
    if ok:
        stress = {name: np.asarray(p["extensive_stress"], float) for name, p in extract["points"].items()}
    return {"seed": int(extract["seed"]), "ok": ok, "cause": extract.get("cause", ""), "stress": stress}


def packing_values(runs, point, component):
    """y_i of every run (module docstring), in run order: NaN for a failed run and where neither cell
    is finite."""
    out = []
    for run in runs:
        if point not in run["stress"]:  # a failed run
            out.append(math.nan)
            continue
        out.append(float(continuum.components(pooled_with_mirror(point, run["stress"]), 0.0)[component]))
    return np.asarray(out, float)


def quantity(values, target):
    """Mean, sd, SE, relative SE of one quantity's per-packing values against the target relative SE;
    `projected_count`: the packings the measured CV asks for, ⌈(CV/target)²⌉ (None if undefined)."""
    m = sample_stats.sample_mean(values)
    rel = m["se"] / abs(m["mean"]) if m["n"] > 1 and m["mean"] != 0 else math.nan
    cv = m["sd"] / abs(m["mean"]) if m["n"] > 1 and m["mean"] != 0 else math.nan
    return {
        "n": m["n"],
        "mean": m["mean"],
        "sd": m["sd"],
        "standard_error": m["se"],
        "relative_se": rel,
        "cv": cv,
        "met": bool(np.isfinite(rel) and rel <= target),
        "projected_count": math.ceil((cv / target) ** 2) if np.isfinite(cv) else None,
    }


def runs_from_dataset(ds):
    """The run records (run_record) of an ensemble.nc (xarray Dataset, workflow/DATASET.md), in its
    run (seed) order."""
    comps = [str(c) for c in ds["component"].values]
    idx = {c: i for i, c in enumerate(comps)}
    points = [str(p) for p in ds["point"].values]
    stress = np.asarray(ds["extensive_stress"].values, float)
    runs = []
    for i, (seed, status) in enumerate(zip(ds["run"].values, ds["status"].values, strict=True)):
        ok = str(status) == "ok"
        tensors = {}
        if ok:
            for k, name in enumerate(points):
                s = stress[i, k]
                tensors[name] = np.array([[s[idx["xx"]], s[idx["xz"]]], [s[idx["zx"]], s[idx["zz"]]]])
        runs.append({"seed": int(seed), "ok": ok, "cause": "", "stress": tensors})
    return runs


def has_mirror(runs, point):
    return any(mirror_name(point) in run["stress"] for run in runs)


def quantities(runs, points, components, target):
    """[{point, component, pooled, n, mean, sd, standard_error, relative_se, cv, met,
    projected_count}] of every target (point, component), point by point."""
    rows = []
    for point in points:
        for component in components:
            row = {"point": point, "component": component, "pooled": has_mirror(runs, point)}
            row.update(quantity(packing_values(runs, point, component), target))
            rows.append(row)
    return rows


def check_seeds(runs, first):
    """The runs must be seeds first, first + 1, … in order: the batches are contiguous."""
    seeds = [run["seed"] for run in runs]
    want = list(range(first, first + len(runs)))
    if seeds != want:
        raise ValueError(f"the runs so far are seeds {seeds[:10]}…, not {first}…{first + len(runs) - 1} in order")


def decide(runs, target, first_seed, batch):
    """The decision after batch `batch` (0: the first) from the runs of batches 0…batch, in seed
    order. `target`: the scene's target block with its defaults (batch, points filled in)."""
    check_seeds(runs, first_seed)
    n_runs = len(runs)
    failed = [run["seed"] for run in runs if not run["ok"]]
    rows = quantities(runs, target["points"], target["components"], target["relative_se"])
    worst = max(rows, key=lambda r: r["relative_se"] if np.isfinite(r["relative_se"]) else math.inf)
    if all(r["met"] for r in rows):
        stop, reason = True, STOP_TARGET
    elif n_runs >= target["max_count"]:
        stop, reason = True, STOP_MAX_COUNT
    else:
        stop, reason = False, CONTINUE
    next_batch = None
    if not stop:
        next_batch = {"first": first_seed + n_runs, "count": min(target["batch"], target["max_count"] - n_runs)}
    return {
        "batch": int(batch),
        "n_runs": n_runs,
        "n_ok": n_runs - len(failed),
        "n_failed": len(failed),
        "failed_seeds": failed,
        "seeds": [first_seed, first_seed + n_runs - 1],
        "target": dict(target),
        "quantities": rows,
        "worst": {k: worst[k] for k in ("point", "component", "relative_se")},
        "stop": stop,
        "reason": reason,
        "next_batch": next_batch,
    }


def running_relative_se(values):
    """Relative SE after each run (M = 1…n, in seed order) of per-run values (packing_values): the
    ensemble's precision when it held the first M runs; NaN before two finite values."""
    x = np.asarray(values, float)
    good = np.isfinite(x)
    n = np.cumsum(good)
    s1 = np.cumsum(np.where(good, x, 0.0))
    s2 = np.cumsum(np.where(good, x * x, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = s1 / n
        var = np.maximum(s2 - n * mean**2, 0.0) / (n - 1)
        rel = np.sqrt(var / n) / np.abs(mean)
    return np.where(n > 1, rel, np.nan)
