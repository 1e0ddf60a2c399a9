"""The pooled band sample of a scene: every grain of each control-height band, normalised by the
continuum tensor at that grain in that tensor's principal frame (hypothesis (iv) in one large sample).

**The band.** stats/grain_bands.scene_bands' bands (one per distinct control-point height h_b: the
grains with centre at h_b ± Δh, farther than a clearance from the side walls), with Δh =
analysis.bands.band_half_height_D · D (a packing sample's own band at its height).

**Normalisation.** E = continuum.packing_tensors at the grain's own (x, h) with its packing's own
parameters (the strip load in Case 2), principal stresses E₁ ≥ E₃ and frame θ; the grain's cell
stress σ^m = Σ^m / V^m rotated into that frame (continuum.rotate):

    ratio_11 = σ₁₁ / E₁,   ratio_33 = σ₃₃ / E₃,   shear_13 = σ₁₃ / P^c,   P^c = ½(E₁ + E₃).

Under (iv) ratio_11 and ratio_33 are Exp(1) wherever the grain is (Σ^c/E^c V^c = σ^m/σ^c), and
shear_13 is Laplace about 0 (the continuum's shear is 0 in its own principal frame); grain_bands.py
scales the shear by P^c in the same way.

**Regions.** Case 1: one region, `band`. Case 2: by |x| (the footing centred at 0), `under`
(|x| ≤ a), `beside` (a < |x| ≤ region_edges[0]), `far` (region_edges[0] < |x| ≤ region_edges[1]),
and `outer` beyond (kept in the dataset, not tested). load_share: the strip load's share of the
continuum's mean pressure P^c at the grain (0 in Case 1), so a region where the load is small is
reported as such."""

import numpy as np

from granular.physics import continuum
from granular.stats.grain_bands import band_mask

REGIONS_CASE2 = ("under", "beside", "far")
OUTER = "outer"
BAND = "band"
VARIABLES = ("seed", "x", "h", "band_h", "ratio_11", "ratio_33", "shear_13", "E_11", "E_33", "theta", "load_share")


def regions(x, a, edges, loaded):
    """Region name of every grain (module docstring): `band` when not loaded."""
    ax = np.abs(np.asarray(x, float))
    if not loaded:
        return np.full(ax.shape, BAND, dtype=object)
    out = np.full(ax.shape, OUTER, dtype=object)
    bounds = [(-np.inf, a), (a, edges[0]), (edges[0], edges[1])]
    for name, (lo, hi) in zip(REGIONS_CASE2, bounds, strict=True):
        out[(ax > lo) & (ax <= hi)] = name
    return out


def normalised(stress, area, E):
    """(ratio_11, ratio_33, shear_13, E₁, E₃, θ) of grains with extensive stress (n, 2, 2) (J/m),
    cell area (n,) (m²) and continuum tensor E (n, 2, 2) (Pa) (module docstring)."""
    sigma = np.asarray(stress, float) / np.asarray(area, float)[:, None, None]
    e1, e3, theta = continuum.principal_stresses(E)
    t11, t33, t13 = continuum.rotate(sigma, theta)
    return t11 / e1, t33 / e3, t13 / (0.5 * (e1 + e3)), e1, e3, theta


def packing_sample(seed, grains, params, a, load_level, band, box, edges):
    """The band grains of one packing: {variable: (n,)} over VARIABLES plus `region`. grains: the
    packing's x, h, stress, cell_area (grain_dataset.iter_runs); params: its continuum parameters
    (scalars over continuum.PARAMETERS)."""
    x, h = np.asarray(grains["x"], float), np.asarray(grains["h"], float)
    sel = band_mask(x, h, band["h"], band["half_height"], box["x_min"], box["x_max"], band["wall_clearance"])
    xs, hs, n = x[sel], h[sel], int(sel.sum())
    per = {k: np.full(n, v, float) for k, v in params.items()}
    E = continuum.packing_tensors(xs, hs, per, a, load_level)
    r11, r33, s13, e1, e3, theta = normalised(
        np.asarray(grains["stress"])[sel], np.asarray(grains["cell_area"])[sel], E
    )
    loaded = bool(np.isfinite(params.get("p", np.nan)) and params.get("p", 0.0) != 0)
    if loaded:
        Eg = continuum.packing_tensors(xs, hs, {k: v for k, v in per.items() if k != "p"}, a, load_level)
        share = 1.0 - np.trace(Eg, axis1=1, axis2=2) / np.trace(E, axis1=1, axis2=2)
    else:
        share = np.zeros(n)
    return {
        "seed": np.full(n, int(seed), np.int64),
        "x": xs,
        "h": hs,
        "band_h": np.full(n, float(band["h"])),
        "ratio_11": r11,
        "ratio_33": r33,
        "shear_13": s13,
        "E_11": e1,
        "E_33": e3,
        "theta": theta,
        "load_share": share,
        "region": regions(xs, a, edges, loaded),
    }


def pooled(samples):
    """One sample from a list of packing_sample dicts (concatenated variable by variable)."""
    keys = VARIABLES + ("region",)
    if not samples:
        return {k: np.zeros(0, object if k == "region" else float) for k in keys}
    return {k: np.concatenate([s[k] for s in samples]) for k in keys}
