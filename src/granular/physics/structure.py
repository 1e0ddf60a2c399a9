"""The structure of a packing under its footing: the region |x| < half_width, h > min_h (up to the
free surface) of one recorded state (docs/science.md, "The response to the footing").

* Order: the hexatic order ψ₆ of each grain (crystal_order.bond_order, the whole packing's Voronoi
  neighbours), over the region's grains that are also interior (crystal_order.interior: 2 D from
  the walls, the floor and the free surface, as hexatic_order). Mean |ψ₆| (1: a perfect triangular
  crystal), the shared order |⟨ψ₆⟩| (1: one crystal of one orientation) and the lattice angle
  arg⟨ψ₆⟩/6 in degrees, in (−30°, 30°]: 0 when the rows are parallel to the floor, positive when
  they are turned counter-clockwise (from +x towards +h).
* Contacts: a rattler is a grain of the region with fewer than RATTLER_CONTACTS real contacts
  (grains, walls and the footing: the run file's n_contacts); it carries no force chain. The
  coordination number is the mean n_contacts of the region's other grains.
* Forces: f = |normal force| of the grain–grain contacts whose contact point lies in the region;
  P(f/⟨f⟩) is their histogram density in bins of FORCE_BIN from 0 to FORCE_MAX (the contacts above
  FORCE_MAX ⟨f⟩ count in the normalisation, not in a bin).
"""

import numpy as np

from granular.physics import crystal_order

RATTLER_CONTACTS = 2
FORCE_BIN = 0.25
FORCE_MAX = 6.0
FORCE_EDGES = np.arange(0.0, FORCE_MAX + FORCE_BIN / 2, FORCE_BIN)
INTERIOR_MARGIN_D = 2.0


def in_region(x, h, region):
    return (np.abs(np.asarray(x)) < region["half_width"]) & (np.asarray(h) > region["min_h"])


def order(state, region, mean_diameter):
    """(mean |ψ₆|, |⟨ψ₆⟩|, lattice angle in degrees, grains averaged) of the region's interior grains."""
    box = state.meta["box"]
    inside = crystal_order.interior(
        state.x, state.h, state.r, box["x_min"], box["x_max"], box["floor_h"], INTERIOR_MARGIN_D * mean_diameter
    )
    use = in_region(state.x, state.h, region) & inside
    if not use.any():
        return np.nan, np.nan, np.nan, 0
    psi = crystal_order.bond_order(state.x, state.h)
    use &= np.isfinite(psi)
    shared = np.mean(psi[use])
    return float(np.mean(np.abs(psi[use]))), float(abs(shared)), float(np.degrees(np.angle(shared)) / 6), int(use.sum())


def force_distribution(state, region):
    """(density of f/⟨f⟩ over FORCE_EDGES, ⟨f⟩ in N/m, contacts) of the region's grain–grain contacts."""
    c = state.contacts
    if c is None:
        return np.full(len(FORCE_EDGES) - 1, np.nan), np.nan, 0
    grain_pair = np.isin(c.id, state.id).all(axis=1)  # not a wall, the footing or a rough floor's disk
    use = grain_pair & in_region(c.point[:, 0], c.point[:, 1], region)
    f = np.hypot(c.normal_force[use, 0], c.normal_force[use, 1])
    mean = float(np.mean(f)) if len(f) else np.nan
    if not len(f) or mean <= 0:
        return np.full(len(FORCE_EDGES) - 1, np.nan), mean, int(len(f))
    counts, _ = np.histogram(f / mean, FORCE_EDGES)
    return counts / (len(f) * FORCE_BIN), mean, int(len(f))


def region_structure(state, region, mean_diameter):
    """Every structure number of the region in one state (a `runfile.Run`), JSON-ready."""
    grains = in_region(state.x, state.h, region)
    nc = np.asarray(state.n_contacts)[grains]
    rattler = nc < RATTLER_CONTACTS
    psi6, shared, angle, n_order = order(state, region, mean_diameter)
    pdf, mean_f, n_f = force_distribution(state, region)
    return {
        "n_grains": int(grains.sum()),
        "psi6": psi6,
        "psi6_shared": shared,
        "lattice_angle": angle,
        "n_order_grains": n_order,
        "coordination": float(np.mean(nc[~rattler])) if (~rattler).any() else np.nan,
        "rattler_fraction": float(np.mean(rattler)) if len(nc) else np.nan,
        "mean_normal_force": mean_f,
        "n_force_contacts": n_f,
        "force_pdf": pdf.tolist(),
    }
