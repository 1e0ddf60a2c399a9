"""The band of grains a buried frame at h_b touches, and its normalised stresses (stats/correlation.py's input).

**The band.** The grains of one packing whose centres lie at h_b ± Δh (Δh ≈ D/2: one row of grains,
the row a frame lying at h_b touches) and farther than a clearance from the side walls, ordered by x.

**Normalisation.** The cell stress σ^m = Σ^m / V^m of each grain is divided by the local continuum
value at that grain's own (x, h), evaluated with its packing's own parameters
(continuum.packing_tensors: γ(H − h) in Case 1, plus the strip load in Case 2), so that neither the
gravity gradient across the band nor the packing-to-packing spread of γ and H (nor the footing's
field) reads as correlation:

    ratio_zz = σ_zz / σ^c_zz,   ratio_xx = σ_xx / σ^c_xx,   ratio_xz = σ_xz / P^c,  P^c = ½(σ^c_xx + σ^c_zz),

and the residual u = ratio − σ^c/scale (σ^c_xz/P^c for xz, 1 for the normal components). For
Σ_zz this is Σ_zz/(γ(H − h)V^c) (Σ = σ^m V^c). u is then centred on its mean pooled over the band
of every packing (the field is taken as stationary along the band once normalised)."""

import numpy as np

from granular.physics import continuum

COMPONENTS = ("zz", "xx", "xz")


INDEX = {"zz": (1, 1), "xx": (0, 0), "xz": (0, 1)}


# ---------------------------------------------------------------------------------------------- #
# the band of one packing
# ---------------------------------------------------------------------------------------------- #
def scene_bands(measurement, mean_diameter, cfg):
    """One band per distinct control-point height of a scene: [{"h", "half_height",
    "wall_clearance", "points", "packing_sample"}]. A height that carries the scene's packing sample
    takes the sample's band (its band_half_height and wall_clearance); another takes
    cfg["band_half_height_D"] · D and cfg["wall_clearance"] (default: the profile's)."""
    sample = measurement.get("packing_sample")
    sample_h = measurement["points"][sample["point"]][1] if sample else None
    clearance = cfg.get("wall_clearance", measurement.get("profile", {}).get("wall_clearance", 0.05))
    bands = {}
    for name, (_, h) in measurement["points"].items():
        band = bands.setdefault(
            float(h),
            {
                "h": float(h),
                "half_height": cfg["band_half_height_D"] * mean_diameter,
                "wall_clearance": float(clearance),
                "points": [],
                "packing_sample": False,
            },
        )
        band["points"].append(name)
        if sample and h == sample_h:
            band.update(
                half_height=float(sample["band_half_height"]),
                wall_clearance=float(sample["wall_clearance"]),
                packing_sample=True,
            )
    return sorted(bands.values(), key=lambda b: b["h"])


def band_mask(x, h, h_band, half_height, x_min, x_max, wall_clearance):
    """Grains whose centre lies at h_band ± half_height, farther than wall_clearance from the walls."""
    x, h = np.asarray(x, float), np.asarray(h, float)
    return (np.abs(h - h_band) <= half_height) & (x - x_min > wall_clearance) & (x_max - x > wall_clearance)


def normalise(stress, area, E):
    """Ratios and residuals (module docstring) of grains with extensive stress (n, 2, 2) (J/m), cell
    area (n,) (m²) and continuum tensor E (n, 2, 2) (Pa) at each grain. Returns ({c: ratio},
    {c: residual}) over COMPONENTS."""
    sigma = np.asarray(stress, float) / np.asarray(area, float)[:, None, None]
    E = np.asarray(E, float)
    scale = {"zz": E[:, 1, 1], "xx": E[:, 0, 0], "xz": 0.5 * (E[:, 0, 0] + E[:, 1, 1])}
    ratio, residual = {}, {}
    for c, (i, j) in INDEX.items():
        ratio[c] = sigma[:, i, j] / scale[c]
        residual[c] = ratio[c] - E[:, i, j] / scale[c]
    return ratio, residual


def packing_band(x, h, stress, area, params, a, load_level, h_band, half_height, box, wall_clearance):
    """The band of one packing, x-sorted: {"x", "h", "ratio": {c}, "residual": {c}}; params: that
    packing's continuum parameters (scalars over continuum.PARAMETERS)."""
    sel = band_mask(x, h, h_band, half_height, box["x_min"], box["x_max"], wall_clearance)
    order = np.argsort(np.asarray(x)[sel], kind="stable")
    xs, hs = np.asarray(x)[sel][order], np.asarray(h)[sel][order]
    n = len(xs)
    E = continuum.packing_tensors(xs, hs, {k: np.full(n, v, float) for k, v in params.items()}, a, load_level)
    ratio, residual = normalise(np.asarray(stress)[sel][order], np.asarray(area)[sel][order], E)
    return {"x": xs, "h": hs, "ratio": ratio, "residual": residual}
