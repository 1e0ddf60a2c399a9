"""K₀ from the contacts: the at-rest stress of the gravity fit's bands split by contact orientation,
the fabric and the force-weighted fabric, and the horizontal force per grain against the lattice
relation (docs/science.md, "K₀ from the contacts").

Σ^m = −Σ_c (x^c − x^m) ⊗ F^c is a sum over the grain's contacts, so the band stress σ = ΣΣ^m / ΣV^m
of the gravity fit splits exactly into the parts carried by contacts of each orientation θ (the
branch vector x^c − x^m, modulo 180°; 0° horizontal). So does K₀ = Σ_bands σ_xx / Σ_bands σ_zz, the
ratio of band sums of gravity_fit: K₀ = Σ_θ K₀(θ), K₀(θ) = Σ_bands σ_xx(θ) / Σ_bands σ_zz.

The orientation bins are 30° wide, centred on 0°, 30°, …, 150°. A triangular lattice with rows
parallel to the floor has its bonds at 0°, 60° and 120°: the classes "horizontal" (0°), "diagonal"
(60°, 120°) and "rest" (30°, 90°, 150°). In that lattice, with normal forces H on the two
horizontal contacts of a grain and F on its four inclined ones, Σ_xx = r(2H + F) and Σ_zz = 3rF,
so K₀ = 1/3 + 2H/(3F) = 1/3 + 2H/(√3 W), W = √3 F the vertical load a grain passes down its two
lower contacts: every bit of K₀ above 1/3 is carried by the horizontal contacts.

Fabric φ_ij = ⟨n_i n_j⟩ over the band grains' grain–grain contacts, once per band grain they touch
(n the unit vector between centres); force-weighted χ_ij = Σ f_n n_i n_j / Σ f_n. The stress–force–fabric
relation for normal forces and equal branch lengths gives K₀ ≈ χ_xx / χ_zz."""

import numpy as np

from granular.io.ensemble_dataset import FABRIC_VARIABLES

BIN_DEG = 30.0
BIN_CENTRES_DEG = np.arange(0.0, 180.0, BIN_DEG)  # 0, 30, …, 150
CLASSES = {"horizontal": (0,), "diagonal": (2, 4), "rest": (1, 3, 5)}  # indices into BIN_CENTRES_DEG
RATTLER_CONTACTS = 2  # fewer contacts: a rattler (as physics/structure.py)


def band_grains(h, away, bin_height, fit_band):
    """(band index, mask) of the grains whose centre is in a band the gravity fit used (gravity_fit.band_profile's bands)."""
    k = np.floor(np.asarray(h, float) / bin_height).astype(int)
    inside = (k >= 0) & (k < len(fit_band))
    use = np.asarray(away, bool) & inside
    use[use] = np.asarray(fit_band, bool)[k[use]]
    return k, use


def contact_ends(state):
    """Every grain end of every contact: (grain row, branch vector (E, 2), force on the grain (E, 2))."""
    c = state.contacts
    rows, branch, force = [], [], []
    for col, sign in ((1, 1.0), (0, -1.0)):  # the force on id2, and its opposite on id1
        k, grain = state.grain_rows(c.id[:, col])
        rows.append(k[grain])
        branch.append(c.point[grain] - np.column_stack([state.x, state.h])[k[grain]])
        force.append(sign * c.force[grain])
    return np.concatenate(rows), np.concatenate(branch), np.concatenate(force)


def orientation_bin(vectors):
    """Bin index (into BIN_CENTRES_DEG) of each vector's direction modulo 180°."""
    angle = np.degrees(np.arctan2(vectors[:, 1], vectors[:, 0])) % 180.0
    return np.round(angle / BIN_DEG).astype(int) % len(BIN_CENTRES_DEG)


def k0_by_orientation(state, area, k, use):
    """K₀(θ) per orientation bin over the used grains' bands, and the K₀ of the stress itself (their
    sum, to rounding): ({bin index: K₀(θ)}, K₀)."""
    n_bands = int(k[use].max()) + 1 if use.any() else 1
    band_area = np.bincount(k[use], area[use], n_bands)
    szz = np.bincount(k[use], state.stress[use, 1, 1], n_bands)
    sxx = np.bincount(k[use], state.stress[use, 0, 0], n_bands)
    filled = band_area > 0
    total_zz = np.sum(szz[filled] / band_area[filled])
    rows, branch, force = contact_ends(state)
    on = use[rows]
    term_xx = -branch[on, 0] * force[on, 0]
    bins = orientation_bin(branch[on])
    parts = {}
    for b in range(len(BIN_CENTRES_DEG)):
        sel = bins == b
        part = np.bincount(k[rows[on][sel]], term_xx[sel], n_bands)
        parts[b] = float(np.sum(part[filled] / band_area[filled]) / total_zz)
    return parts, float(np.sum(sxx[filled] / band_area[filled]) / total_zz)


def band_contacts(state, use):
    """(unit normals (E, 2), normal force magnitudes (E,)) of the grain–grain contacts of the used
    grains, once per used grain they touch (a contact between two used grains twice, as the band's
    stress sums it); n from the grain's centre to the other's."""
    c = state.contacts
    rows = []
    for col in (0, 1):
        k, grain = state.grain_rows(c.id[:, col])
        rows.append(np.where(grain, k, -1))
    pair = (rows[0] >= 0) & (rows[1] >= 0)
    centres = np.column_stack([state.x, state.h])
    normals, forces = [], []
    for own, other in ((rows[0], rows[1]), (rows[1], rows[0])):
        keep = pair & use[np.maximum(own, 0)]
        d = centres[other[keep]] - centres[own[keep]]
        normals.append(d / np.linalg.norm(d, axis=1)[:, None])
        forces.append(np.linalg.norm(c.normal_force[keep], axis=1))
    return np.concatenate(normals), np.concatenate(forces)


def decomposition(state, area, h_band_args):
    """Every number of the module for one unloaded state (a runfile.Run with contacts), over the
    bands of its gravity fit: h_band_args = (away, bin_height, fit_band). JSON-ready; NaN entries
    for a state without contacts (run-file version 2)."""
    away, bin_height, fit_band = h_band_args
    if state.contacts is None:
        return dict.fromkeys(KEYS, float("nan"))
    k, use = band_grains(state.h, away, bin_height, fit_band)
    parts, k0 = k0_by_orientation(state, area, k, use)
    n, fn = band_contacts(state, use)
    bins = orientation_bin(n)
    mean_f = {
        name: float(np.mean(fn[np.isin(bins, idx)])) if np.isin(bins, idx).any() else float("nan")
        for name, idx in CLASSES.items()
    }
    h_over_w = mean_f["horizontal"] / (np.sqrt(3.0) * mean_f["diagonal"])
    nc = np.asarray(state.n_contacts)[use]
    out = {
        "K0_contacts": k0,
        **{f"K0_{name}": float(sum(parts[b] for b in idx)) for name, idx in CLASSES.items()},
        **{f"K0_bin{int(c)}": parts[b] for b, c in enumerate(BIN_CENTRES_DEG)},
        "fabric_xx": float(np.mean(n[:, 0] ** 2)),
        "fabric_xz": float(np.mean(n[:, 0] * n[:, 1])),
        "force_fabric_xx": float(np.sum(fn * n[:, 0] ** 2) / np.sum(fn)),
        "force_fabric_xz": float(np.sum(fn * n[:, 0] * n[:, 1]) / np.sum(fn)),
        "horizontal_contact_share": float(np.mean(np.isin(bins, CLASSES["horizontal"]))),
        "H_over_W": float(h_over_w),
        "coordination": float(np.mean(nc[nc >= RATTLER_CONTACTS])) if (nc >= RATTLER_CONTACTS).any() else float("nan"),
    }
    out["K0_lattice"] = 1.0 / 3.0 + 2.0 * out["H_over_W"] / np.sqrt(3.0)
    out["K0_sff"] = out["force_fabric_xx"] / (1.0 - out["force_fabric_xx"])
    return out


# the names it fills are the dataset's (io.ensemble_dataset.FABRIC_VARIABLES, units and long names)
KEYS = tuple(FABRIC_VARIABLES)
