"""K₀ and the structure that carries it, over a scene's packings (physics/fabric.py measures each
packing): the per-packing means of K₀'s parts by contact orientation, the fabric and H/W with their
intervals over the packings, and what sets K₀'s scatter between packings: its correlation with the
lattice angle, the hexatic order, the horizontal contacts' share, H/W and the coordination.

The correlations are Pearson's r over the packings with the Fisher-z interval
(scipy.stats.pearsonr(...).confidence_interval), exact for bivariate normal data
(tests/test_k0_structure.py calibrates it at M = 12)."""

import numpy as np
from scipy import stats

from granular.io.ensemble_dataset import FABRIC_VARIABLES
from granular.io.outputs import with_interval
from granular.stats import sample_stats

# per-packing numbers of the scenes table: K₀'s parts, the fabric, H/W and the order
STRUCTURE_KEYS = (
    "K0_horizontal",
    "K0_diagonal",
    "K0_rest",
    "H_over_W",
    "K0_lattice",
    "K0_sff",
    "fabric_xx",
    "force_fabric_xx",
    "horizontal_contact_share",
    "coordination",
    "hexatic_order",
    "psi6_shared",
    "lattice_angle",
)
# what K₀'s scatter between packings is set against (abs_lattice_angle: the rows' tilt either way)
DRIVERS = (
    "lattice_angle",
    "abs_lattice_angle",
    "hexatic_order",
    "horizontal_contact_share",
    "H_over_W",
    "coordination",
)
MIN_PACKINGS = 4  # fewer: no correlation


def per_packing(ds, ok):
    """{key: values over the ok packings} of K₀ and STRUCTURE_KEYS (keys the dataset lacks: absent)."""
    out = {k: np.asarray(ds[k].values[ok], float) for k in ("K0",) + STRUCTURE_KEYS if k in ds}
    if "lattice_angle" in out:
        out["abs_lattice_angle"] = np.abs(out["lattice_angle"])
    return out


def correlation(x, y, level=0.95):
    """Pearson's r of y on x over the finite pairs, its Fisher-z interval and p-value, and n."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    good = np.isfinite(x) & np.isfinite(y)
    n = int(good.sum())
    nan = {"r": float("nan"), "ci": [float("nan")] * 2, "p": float("nan"), "n": n}
    if n < MIN_PACKINGS or np.ptp(x[good]) == 0 or np.ptp(y[good]) == 0:
        return nan
    res = stats.pearsonr(x[good], y[good])
    ci = res.confidence_interval(confidence_level=level)
    return {"r": float(res.statistic), "ci": [float(ci.low), float(ci.high)], "p": float(res.pvalue), "n": n}


def scene_k0_structure(ds, ok, level=0.95):
    """The scene's analysis.json entry: per-packing means of STRUCTURE_KEYS (sample_stats.sample_mean:
    SE over the packings, t interval) and K₀'s correlation with each driver. None for a dataset
    written before the fabric variables."""
    if not all(k in ds for k in FABRIC_VARIABLES):
        return None
    values = per_packing(ds, ok)
    return {
        "means": {k: sample_stats.sample_mean(values[k], level) for k in STRUCTURE_KEYS if k in values},
        "drivers": {k: correlation(values[k], values["K0"], level) for k in DRIVERS if k in values},
    }


def structure_columns(entry):
    """The scenes table's columns of one scene's entry: <key> (mean), <key>_lo, <key>_hi."""
    means = (entry or {}).get("means", {})
    out = {}
    for k in STRUCTURE_KEYS:
        m = means.get(k, {"mean": float("nan"), "ci": [float("nan")] * 2})
        out.update(with_interval(k, m["mean"], m["ci"]))
    return out


def driver_rows(scene_results):
    """One row per scene and driver: K₀'s correlation with it over the packings."""
    rows = []
    for scene, res in scene_results.items():
        for driver, c in ((res.get("k0_structure") or {}).get("drivers") or {}).items():
            rows.append(
                {
                    "scene": scene,
                    "case": res["case"],
                    "driver": driver,
                    "n_packings": c["n"],
                    **with_interval("r", c["r"], c["ci"]),
                    "p": c["p"],
                }
            )
    return rows
