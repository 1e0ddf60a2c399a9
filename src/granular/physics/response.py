"""The footing's load in one packing: how much of it has come down to each depth, and how it is
spread across a band (docs/science.md, "The response to the footing").

* Load by depth. A slab of thickness t centred at h_s, all x: (1/t) Σ_{grains in the slab} Σ^m_zz ≈
  (1/t) ∫_slab σ_zz dA, the vertical force carried across the slab's lines (N/m), their mean over
  the slab: the force across its mid-line where it varies linearly. Each term −(h^c − h^m) F^c_z of
  a grain's Σ^m_zz is counted with the share of its branch segment (centre to contact point) inside
  the slab (slab_forces), which makes it exact. The footing's share is the stop state's minus the
  pre-load state's, over the footing's actual vertical force F. A slab must lie inside the packing
  (above the floor, below the lowest column of the free surface), else NaN.
* Band profile. The grains with centre at h_b ± half_height, all x, in bins of |x| (x < 0 folded
  onto x > 0, its σ_xz and σ_zx sign-flipped as a mirror sample is, granular.scene.reflected): the bin's
  mean stress Σ_{grains in bin} Σ^m / (bin width × 2 half_height × 2), a stress in Pa (the 2: both
  sides are pooled). Stop state and stop minus pre-load.

`run_response` gives these and the structure under the footing (physics/structure.py) of one run
file; Case 1 (no footing, no pre-load) gets the stop state's totals only, the rest NaN."""

import numpy as np

from granular.physics import cells, structure

COMPONENTS = ("xx", "xz", "zx", "zz")  # the flattened (2, 2) tensor, ensemble.nc's component order
# the measurement schema's `response` defaults (workflow/schemas/measurement.schema.yaml; a test
# keeps them equal): heights in m beside the control height, widths in mean diameters D
DEFAULTS = {
    "slab_heights": [0.15, 0.25, 0.40],
    "slab_thickness_D": 5.0,
    "band_heights": [0.25, 0.40],
    "band_half_height_D": 1.0,
    "bin_width_D": 1.0,
    "region_half_width": 0.12,
    "region_min_h": 0.30,
}


def options(response=None):
    """The `response` block with the defaults filled in (a caller outside the workflow may give none)."""
    return {**DEFAULTS, **(response or {})}


def control_height(points):
    """h_O: the height of control point O, else of the first point (m); points: name → (x, h)."""
    return float(points["O"][1] if "O" in points else next(iter(points.values()))[1])


def layout(control_height, mean_diameter, half_width, response=None):
    """The measured heights and bins of a scene (one per scene, the datasets' dimensions): slab and
    band centres (the control height and the block's extra heights, sorted, without repeats), slab
    thickness t, band half-height and the |x| bin edges from 0 in steps of the bin width up to the
    last whole bin inside the half-box (half_width = L/2), all in m."""
    opt, D = options(response), float(mean_diameter)

    def heights(extra):
        return sorted({round(float(h), 12) for h in [control_height, *extra]})

    width = opt["bin_width_D"] * D
    return {
        "slab_h": heights(opt["slab_heights"]),
        "thickness": opt["slab_thickness_D"] * D,
        "band_h": heights(opt["band_heights"]),
        "half_height": opt["band_half_height_D"] * D,
        "edges": width * np.arange(int(np.floor(half_width / width + 1e-9)) + 1),
        "region": {"half_width": float(opt["region_half_width"]), "min_h": float(opt["region_min_h"])},
        "force_edges": structure.FORCE_EDGES,
    }


def surface_bottom(state, mean_diameter):
    """The lowest column top of the free surface (m): a slab or band must stay below it."""
    box = state.meta["box"]
    _, zs = cells.free_surface(state.x, state.h, state.r, box["x_min"], box["x_max"], mean_diameter)
    return float(np.min(zs))


def branch_terms(state):
    """Every grain end of every contact: (h of the grain's centre, h of the contact point, its term
    −(h^c − h^m) F^c_z of Σ^m_zz); the ends on a boundary (walls, floor, footing) have no centre."""
    c = state.contacts
    h_m, h_c, term = [], [], []
    for col, sign in ((1, 1.0), (0, -1.0)):  # the force on id2, and its opposite on id1
        k, grain = state.grain_rows(c.id[:, col])
        h_m.append(state.h[k[grain]])
        h_c.append(c.point[grain, 1])
        term.append(-(c.point[grain, 1] - state.h[k[grain]]) * sign * c.force[grain, 1])
    return np.concatenate(h_m), np.concatenate(h_c), np.concatenate(term)


def slab_forces(state, slab_h, thickness, top):
    """(1/t) ∫_slab F(h') dh' for each slab (N/m), F(h') the vertical force the contact network
    carries across the line h': the grains' Σ^m_zz split by where their branch segments (centre to
    contact point) lie, each term weighted by the share of its segment inside the slab (exact, where
    the sum over the grains with centre in the slab errs by the half-branches across the faces: by up
    to 13 % in the smoke run's Case 2 packings). A state without contacts (run-file version 2) gets
    that grain sum. NaN for a slab not inside [floor, top]."""
    floor = state.meta["box"]["floor_h"]
    if state.contacts is not None:
        h_m, h_c, term = branch_terms(state)
        low, high = np.minimum(h_m, h_c), np.maximum(h_m, h_c)
        length = np.where(high > low, high - low, 1.0)
    out = []
    for hs in slab_h:
        lo, hi = hs - thickness / 2, hs + thickness / 2
        if not (lo >= floor and hi <= top):
            out.append(np.nan)
        elif state.contacts is not None:
            share = np.clip(np.minimum(high, hi) - np.maximum(low, lo), 0.0, None) / length
            out.append(float(np.sum(term * share) / thickness))
        else:
            inside = (state.h >= lo) & (state.h < hi)
            out.append(float(state.stress[inside, 1, 1].sum() / thickness))
    return np.array(out)


def folded(stress, x):
    """Σ^m with σ_xz, σ_zx sign-flipped where x < 0 (the mirror side folded onto x > 0)."""
    out = np.array(stress, float, copy=True)
    left = np.asarray(x) < 0
    out[left, 0, 1] *= -1.0
    out[left, 1, 0] *= -1.0
    return out


def band_stress(state, band_h, half_height, edges, top):
    """Bin-mean stress (bands, bins, 4) (Pa) and grain counts (bands, bins) of the |x| bins `edges`
    of each band h_b ± half_height (module docstring); NaN for a band not inside [floor, top]."""
    floor = state.meta["box"]["floor_h"]
    ax = np.abs(state.x)
    k = np.searchsorted(edges, ax, side="right") - 1
    n_bins = len(edges) - 1
    in_x = (k >= 0) & (k < n_bins)
    area = np.diff(edges) * 2 * half_height * 2
    S = folded(state.stress, state.x).reshape(-1, 4)
    sigma = np.full((len(band_h), n_bins, 4), np.nan)
    count = np.zeros((len(band_h), n_bins), int)
    for b, hb in enumerate(band_h):
        sel = in_x & (np.abs(state.h - hb) <= half_height)
        count[b] = np.bincount(k[sel], minlength=n_bins)
        if hb - half_height >= floor and hb + half_height <= top:
            sums = np.stack([np.bincount(k[sel], S[sel, c], n_bins) for c in range(4)], -1)
            sigma[b] = sums / area[:, None]
    return sigma, count


def run_response(run, mean_diameter, control_height, response=None):
    """Items 1–3 of one run file (`runfile.Run`, format yade/FORMAT.md): the load by depth, the band
    profile and the structure under the footing, as a JSON-ready dict. mean_diameter: D (m);
    control_height: h_O (m), the height every list adds to; response: the measurement's `response`
    block (DEFAULTS where absent). For run files of any origin, e.g. the bench's:
    run_response(read_run(path), 0.01, 0.35)."""
    D = float(mean_diameter)
    box = run.meta["box"]
    lay = layout(control_height, D, min(-box["x_min"], box["x_max"]), response)
    slab_h, t, band_h, half, edges = (lay[k] for k in ("slab_h", "thickness", "band_h", "half_height", "edges"))
    stop, pre = run, run.preload
    footing = run.meta.get("footing")
    loaded = footing is not None and pre is not None
    top = surface_bottom(stop, D)
    total = slab_forces(stop, slab_h, t, top)
    sigma, count = band_stress(stop, band_h, half, edges, top)
    force = float(footing["force"][1]) if footing else np.nan
    if loaded:
        pre_top = surface_bottom(pre, D)
        delta = total - slab_forces(pre, slab_h, t, pre_top)
        delta_sigma = sigma - band_stress(pre, band_h, half, edges, pre_top)[0]
    else:
        delta, delta_sigma = np.full(len(slab_h), np.nan), np.full_like(sigma, np.nan)
    region = lay["region"]
    states = {"stop": stop, "preload": pre} if loaded else {}
    return {
        "footing": {k: footing[k] for k in ("force", "x_center", "bottom_h", "width")} if footing else None,
        "slab": {
            "h": slab_h,
            "thickness": t,
            "total_force": total.tolist(),
            "force": delta.tolist(),
            "load_fraction": (delta / force).tolist(),
        },
        "band": {
            "h": band_h,
            "half_height": half,
            "x": (0.5 * (edges[:-1] + edges[1:])).tolist(),
            "bin_width": float(edges[1] - edges[0]) if len(edges) > 1 else np.nan,
            "stress": sigma.tolist(),
            "delta_stress": delta_sigma.tolist(),
            "count": count.tolist(),
        },
        "structure": {
            "region": region,
            **{name: structure.region_structure(s, region, D) for name, s in states.items()},
        },
    }
